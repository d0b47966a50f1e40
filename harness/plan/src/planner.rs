//! Each candidate along the scenario's whole motion, every task: the scene
//! with the candidate's fingers placed through parry
//! ([`grasp_scene::place_finger`]), then the very loop `harness run` uses
//! ([`grasp_scene::evaluate_case_in`]), so a candidate's `eta*` is the run's
//! `eta*` of the same placement.

use grasp_metric::{MetricSettings, MetricSolver, StatusKind};
use grasp_scene::{Case, PlacementError, Scenario, SceneModel};
use nalgebra::{Unit, Vector3};
use rayon::prelude::*;
use serde::Serialize;

use crate::candidate::Candidate;
use crate::error::PlanError;

/// A candidate's outcome for one task: the run's global status where it was
/// solved (the solve status, not repeated), or the placement's own where not.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CandidateStatus {
    /// Solved: `eta*`'s status as `harness run` gives it (optimal, or the
    /// status of the pose that decides: the first infeasible one first).
    Solved(StatusKind),
    /// A fingertip is farther from the surface, or deeper in it, than the
    /// scenario's contact tolerance: not solved.
    OffSurface,
    /// A finger cannot be placed there for another reason (no surface normal
    /// at an edge without `approach`, an `approach` out of the object): not solved.
    BadPlacement,
}

impl CandidateStatus {
    /// Every status, in the order of the table's counters: the solve
    /// statuses in their own order, then the placement's.
    pub const ALL: [CandidateStatus; 8] = {
        let k = StatusKind::ALL;
        [
            CandidateStatus::Solved(k[0]),
            CandidateStatus::Solved(k[1]),
            CandidateStatus::Solved(k[2]),
            CandidateStatus::Solved(k[3]),
            CandidateStatus::Solved(k[4]),
            CandidateStatus::Solved(k[5]),
            CandidateStatus::OffSurface,
            CandidateStatus::BadPlacement,
        ]
    };

    /// Solved, optimal: `eta*` is the minimum.
    pub const OPTIMAL: CandidateStatus = CandidateStatus::Solved(StatusKind::Optimal);

    /// The run's status.
    #[must_use]
    pub fn from_run(s: StatusKind) -> Self {
        CandidateStatus::Solved(s)
    }

    /// `optimal`, ..., `off_surface`, `bad_placement`, as written in the outputs.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            CandidateStatus::Solved(s) => s.as_str(),
            CandidateStatus::OffSurface => "off_surface",
            CandidateStatus::BadPlacement => "bad_placement",
        }
    }
}

impl Serialize for CandidateStatus {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

/// One task's global result for a candidate (`global` of `results.json`, reduced).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TaskOutcome {
    /// The task's name.
    pub task: String,
    /// `eta*` over the whole motion (`None` unless every pose is optimal).
    pub eta: Option<f64>,
    /// The status.
    pub status: CandidateStatus,
    /// The pose of the minimum.
    pub argmin: Option<usize>,
    /// Its motion coordinate, rad or m.
    pub argmin_s: Option<f64>,
    /// The pose that decides a non-optimal status.
    pub first_not_optimal: Option<usize>,
}

/// A finger as a candidate placed it: what a scenario file says to put it
/// there (`at`, `approach`, `tangent`), and the contact parry found.
#[derive(Clone, Debug, PartialEq)]
pub struct PlacedFinger {
    /// Index into the scene's fingers.
    pub finger: usize,
    /// The finger's name.
    pub name: String,
    /// True when the candidate moved it (false: the scenario's placement).
    pub moved: bool,
    /// The point asked for, `{b}`, m.
    pub at_m: Vector3<f64>,
    /// The direction it pushes, into the object (the surface's inward normal
    /// when the candidate gave none).
    pub approach: Unit<Vector3<f64>>,
    /// The tangent hint used (the scenario's, or `None` where it was along the normal).
    pub tangent_hint: Option<Vector3<f64>>,
    /// The contact point parry found, `{b}`, m.
    pub contact_m: Vector3<f64>,
    /// The contact's inward normal, `{b}`.
    pub normal: Vector3<f64>,
}

/// A candidate evaluated.
#[derive(Clone, Debug)]
pub struct CandidateOutcome {
    /// Its position in the candidate list.
    pub index: usize,
    /// Its id.
    pub id: String,
    /// Every finger of the scene where this candidate puts it (the ones it
    /// does not name where the scenario has them); empty when a placement failed.
    pub fingers: Vec<PlacedFinger>,
    /// Per task, in the scenario's order.
    pub tasks: Vec<TaskOutcome>,
    /// Why a placement failed (`off_surface`, `bad_placement`).
    pub message: Option<String>,
}

/// One variant of a scenario, ready to evaluate candidates: its poses
/// computed once, its cases (one per task).
pub struct Planner<'a> {
    /// The scenario.
    pub scenario: &'a Scenario,
    /// The variant planned.
    pub variant: usize,
    cases: Vec<&'a Case>,
    poses: Vec<grasp_scene::MotionPose>,
    settings: MetricSettings,
}

impl<'a> Planner<'a> {
    /// A planner for `variant` of `scenario`.
    #[must_use]
    pub fn new(scenario: &'a Scenario, variant: usize, settings: MetricSettings) -> Self {
        let cases = scenario.cases.iter().filter(|c| c.variant == variant).collect();
        Planner { scenario, variant, cases, poses: scenario.poses(variant), settings }
    }

    /// The scene planned (its fingers are the scenario's).
    #[must_use]
    pub fn model(&self) -> &'a SceneModel {
        &self.scenario.variants[self.variant]
    }

    /// The task names, in order.
    #[must_use]
    pub fn tasks(&self) -> Vec<String> {
        self.cases.iter().map(|c| self.model().tasks[c.task].name.clone()).collect()
    }

    /// The case of task `t` (the order of [`Planner::tasks`]).
    pub(crate) fn case(&self, t: usize) -> Option<&'a Case> {
        self.cases.get(t).copied()
    }

    /// Pose `k` of the motion.
    pub(crate) fn pose(&self, k: usize) -> Option<&grasp_scene::MotionPose> {
        self.poses.get(k)
    }

    /// Poses of the motion.
    #[must_use]
    pub fn pose_count(&self) -> usize {
        self.poses.len()
    }

    /// A solver with the planner's settings.
    pub fn solver(&self) -> Result<MetricSolver, PlanError> {
        Ok(MetricSolver::new(self.settings.clone())?)
    }

    /// The scene with the candidate's fingers placed, and where every finger is.
    pub fn place(&self, candidate: &Candidate) -> Result<(SceneModel, Vec<PlacedFinger>), PlacementError> {
        let base = self.model();
        let mut model = base.clone();
        for p in &candidate.fingers {
            let f = &base.fingers[p.finger];
            let approach = match p.approach {
                Some(a) => a,
                None => grasp_scene::default_approach(&base.object, &p.at_m).ok_or_else(|| {
                    PlacementError::Other(format!(
                        "finger {:?}: cannot tell the surface normal at {:?} (an edge or a corner?): give `approach`",
                        f.contact.name, p.at_m
                    ))
                })?,
            };
            model.fingers[p.finger] =
                grasp_scene::place_finger(f, &base.object, p.at_m, Some(approach), base.contact_tolerance_m)?;
        }
        let placed = model
            .fingers
            .iter()
            .enumerate()
            .map(|(i, f)| {
                let moved = candidate.fingers.iter().find(|p| p.finger == i);
                let (at_m, approach) = match moved {
                    Some(p) => (p.at_m, p.approach),
                    None => (f.contact.body_from_contact.translation.vector, None),
                };
                let normal = f.contact.body_from_contact.rotation * Vector3::z();
                PlacedFinger {
                    finger: i,
                    name: f.contact.name.clone(),
                    moved: moved.is_some(),
                    at_m,
                    approach: approach.unwrap_or_else(|| {
                        grasp_scene::default_approach(&base.object, &at_m).unwrap_or(Unit::new_normalize(normal))
                    }),
                    tangent_hint: f.tangent_hint,
                    contact_m: f.contact.body_from_contact.translation.vector,
                    normal,
                }
            })
            .collect();
        Ok((model, placed))
    }

    /// One candidate, every task, with `solver` (its structure reused from
    /// one pose and candidate to the next).
    pub fn evaluate(
        &self,
        index: usize,
        candidate: &Candidate,
        solver: &mut MetricSolver,
    ) -> Result<CandidateOutcome, PlanError> {
        let tasks = self.tasks();
        let (model, fingers) = match self.place(candidate) {
            Ok(m) => m,
            Err(e) => {
                let status = match e {
                    PlacementError::OffSurface { .. } => CandidateStatus::OffSurface,
                    _ => CandidateStatus::BadPlacement,
                };
                let tasks = tasks
                    .into_iter()
                    .map(|task| TaskOutcome {
                        task,
                        eta: None,
                        status,
                        argmin: None,
                        argmin_s: None,
                        first_not_optimal: None,
                    })
                    .collect();
                return Ok(CandidateOutcome {
                    index,
                    id: candidate.id.clone(),
                    fingers: Vec::new(),
                    tasks,
                    message: Some(e.message().to_string()),
                });
            }
        };
        let mut out = Vec::with_capacity(self.cases.len());
        for (case, task) in self.cases.iter().zip(tasks) {
            let r = grasp_scene::evaluate_case_in(self.scenario, &model, case, &self.poses, solver)?;
            let g = r.global;
            out.push(TaskOutcome {
                task,
                eta: g.eta,
                status: CandidateStatus::from_run(g.status),
                argmin: g.argmin,
                argmin_s: g.argmin.map(|k| self.poses[k].s),
                first_not_optimal: g.first_not_optimal,
            });
        }
        Ok(CandidateOutcome { index, id: candidate.id.clone(), fingers, tasks: out, message: None })
    }

    /// Every candidate, in parallel on rayon's pool (a solver per worker),
    /// handed to `sink` in order one chunk at a time: only a chunk's outcomes
    /// are held at once. The outcomes are the same whatever the number of threads.
    pub fn evaluate_streamed(
        &self,
        candidates: &[Candidate],
        mut sink: impl FnMut(CandidateOutcome) -> Result<(), PlanError>,
    ) -> Result<(), PlanError> {
        // the settings are checked once: every worker's solver is then made from accepted settings
        drop(self.solver()?);
        for (c, chunk) in candidates.chunks(CHUNK_CANDIDATES).enumerate() {
            let start = c * CHUNK_CANDIDATES;
            let outcomes: Vec<Result<CandidateOutcome, PlanError>> = chunk
                .par_iter()
                .enumerate()
                .map_init(
                    || self.solver().expect("the settings were accepted above"),
                    |solver, (k, cand)| self.evaluate(start + k, cand, solver),
                )
                .collect();
            for o in outcomes {
                sink(o?)?;
            }
        }
        Ok(())
    }
}

/// Candidates evaluated per chunk of [`Planner::evaluate_streamed`].
pub const CHUNK_CANDIDATES: usize = 2048;
