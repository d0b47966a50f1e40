//! Local refinement of a ranked placement (`harness plan --refine`, docs/plan.md):
//! projected gradient ascent (`refine_gradient.rs`, the default), or a compass (pattern) search over the surface coordinates of
//! each finger the candidate moved. From the placement, each finger in turn
//! is tried a step `h` along the two tangent directions of its contact, both
//! ways, the point projected back onto the object's surface with parry (the
//! closest point of its boundary). The finger keeps its direction while the
//! point stays on the contact's tangent plane (a flat face, up to its edges,
//! where the surface's normal is ill-defined), and pushes along the surface's
//! inward normal where it does not (a curved surface, another face). The first trial that raises the task's `eta*` is kept and
//! the poll starts again from it; when none does, `h` halves, down to
//! [`RefineSettings::min_step_m`] or [`RefineSettings::max_evaluations`].
//! Every trial is a whole-motion evaluation ([`Planner::evaluate`]), so the
//! result is what `harness run` gives for that placement.

use grasp_metric::MetricSolver;
use grasp_scene::{from_parry_vec, to_parry_vec, ObjectModel};
use nalgebra::{Point3, Unit, Vector3};
use rayon::prelude::*;
use serde::Serialize;

use crate::candidate::{Candidate, FingerPlacement};
use crate::error::PlanError;
use crate::planner::{PlacedFinger, Planner};
use crate::rank::Ranked;
use grasp_scene::PlanFingerModel;

/// How `--refine` moves a placement.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RefineMethod {
    /// Projected gradient ascent on the object's surface from `d eta / d position` at the
    /// pose of the minimum (`refine_gradient.rs`).
    #[default]
    Gradient,
    /// The compass search of this module's doc (no derivatives).
    Compass,
}

/// The search's steps and budget. Every field's doc states its default.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RefineSettings {
    /// How the placement moves. Default [`RefineMethod::Gradient`].
    pub method: RefineMethod,
    /// The first step along the surface, m. Default 0.01.
    pub initial_step_m: f64,
    /// The search stops when the step falls below this, m. Default 5e-4.
    pub min_step_m: f64,
    /// At most this many whole-motion evaluations per placement. Default 300.
    pub max_evaluations: usize,
    /// Keep every finger the scenario's `[plan]` samples inside its region (its
    /// `within` box): what a plan sampled from `[plan]` does; a candidates file's
    /// placements move anywhere on the surface. Default false.
    pub in_plan_regions: bool,
}

impl Default for RefineSettings {
    fn default() -> Self {
        Self {
            method: RefineMethod::Gradient,
            initial_step_m: 0.01,
            min_step_m: 5e-4,
            max_evaluations: 300,
            in_plan_regions: false,
        }
    }
}

/// A placement refined for one task.
#[derive(Clone, Debug)]
pub struct Refined {
    /// The task (scenario order).
    pub task: usize,
    /// The ranked candidate it started from.
    pub from: Ranked,
    /// `eta*` of the refined placement.
    pub eta: f64,
    /// Its pose of the minimum.
    pub argmin: Option<usize>,
    /// Its motion coordinate.
    pub argmin_s: Option<f64>,
    /// Where every finger is.
    pub fingers: Vec<PlacedFinger>,
    /// Whole-motion evaluations spent (the start's included).
    pub evaluations: usize,
    /// Accepted moves.
    pub moves: usize,
    /// The step the search ended at, m.
    pub final_step_m: f64,
    /// Why it stopped: `step below min_step_m`, `budget`, `stationary` (the projected gradient
    /// vanishes), `no gradient at the pose of the minimum (...)`.
    pub stopped: String,
}

impl Refined {
    /// `eta*` gained over the sampled placement.
    #[must_use]
    pub fn gain(&self) -> f64 {
        self.eta - self.from.eta
    }
}

/// The placement a plan writes for a task (`best_<task>.toml`).
#[derive(Clone, Debug)]
pub struct BestPlacement<'a> {
    /// The candidate's id (`<id> refined` for a refined one).
    pub id: String,
    /// Its `eta*`.
    pub eta: f64,
    /// Where every finger is.
    pub fingers: &'a [PlacedFinger],
}

/// The best placement of a task: its best refined one (`refined`, best
/// first) where that beats its best sample (`best`, best first), else the
/// best sample; `None` without a sample.
#[must_use]
pub fn best_placement<'a>(best: &'a [Ranked], refined: Option<&'a [Refined]>) -> Option<BestPlacement<'a>> {
    let sample = best.first()?;
    Some(match refined.and_then(<[Refined]>::first).filter(|r| r.eta > sample.eta) {
        Some(r) => BestPlacement { id: format!("{} refined", r.from.id), eta: r.eta, fingers: &r.fingers },
        None => BestPlacement { id: sample.id.clone(), eta: sample.eta, fingers: &sample.fingers },
    })
}

/// The closest point of the object's surface to `p` (`{b}`).
pub(crate) fn project_onto_surface(object: &ObjectModel, p: &Vector3<f64>) -> Vector3<f64> {
    let local = (object.shape.owner_from_shape.inverse() * Point3::from(*p)).coords;
    let projected = object.shape.shape.project_local_point(to_parry_vec(&local), false);
    (object.shape.owner_from_shape * Point3::from(from_parry_vec(projected.point))).coords
}

/// Two unit tangents of a contact whose finger pushes along `approach`.
fn tangents(approach: &Unit<Vector3<f64>>) -> [Vector3<f64>; 2] {
    let a = approach.into_inner();
    let seed = if a.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let t1 = (seed - a * a.dot(&seed)).normalize();
    [t1, a.cross(&t1)]
}

/// A finger moved to `at_m` on the surface: the same direction while the point stays on
/// the contact's tangent plane (a flat face, up to its edge), else the surface's inward
/// normal there.
pub(crate) fn moved_to(object: &ObjectModel, from: &FingerPlacement, at_m: Vector3<f64>) -> FingerPlacement {
    let approach = from.approach.map(|a| {
        if (at_m - from.at_m).dot(&a).abs() <= 1e-9 {
            a
        } else {
            grasp_scene::default_approach(object, &at_m).unwrap_or(a)
        }
    });
    FingerPlacement { finger: from.finger, at_m, approach }
}

/// Whether the region of a sampled finger has no area to move in: a `within` box flat along an
/// axis in its face (with a face), or along two axes (without one: a flat box can still hold a
/// face lying in its plane).
#[must_use]
pub fn region_has_no_area(pf: &PlanFingerModel) -> bool {
    let Some([lo, hi]) = pf.within_m else { return false };
    let flat: Vec<usize> = (0..3).filter(|&k| hi[k] - lo[k] <= 1e-12).collect();
    match pf.face {
        Some(face) => flat.iter().any(|&k| k != face.axis),
        None => flat.len() >= 2,
    }
}

impl Planner<'_> {
    /// Whether `settings` can refine this plan: with [`RefineSettings::in_plan_regions`], a
    /// sampled finger's region without an area is bad input (there is nowhere to move it),
    /// named at its `within`.
    pub fn check_refine(&self, settings: &RefineSettings) -> Result<(), PlanError> {
        let Some(plan) = self.model().plan.as_ref().filter(|_| settings.in_plan_regions) else { return Ok(()) };
        match plan.fingers.iter().find(|pf| region_has_no_area(pf)) {
            Some(pf) => Err(self
                .scenario
                .error_at(
                    format!("{}.within", pf.field),
                    "the region has no area on the surface (`min` equals `max` along an axis of the face): \
                     --refine has nowhere to move the finger; widen `within`, or plan without --refine",
                )
                .into()),
            None => Ok(()),
        }
    }

    /// A finger moved from `from` to `at_m` on the surface ([`moved_to`]), kept in its
    /// `[plan]` region where `settings` says so: the point clamped into its `within` box and
    /// projected back onto the surface (on a flat face the clamped point is on it already).
    pub(crate) fn moved_in_region(
        &self,
        from: &FingerPlacement,
        at_m: Vector3<f64>,
        settings: &RefineSettings,
    ) -> FingerPlacement {
        let object = &self.model().object;
        let within = self
            .model()
            .plan
            .as_ref()
            .filter(|_| settings.in_plan_regions)
            .and_then(|p| p.fingers.iter().find(|pf| pf.finger == from.finger))
            .and_then(|pf| pf.within_m);
        let at_m = match within {
            Some([lo, hi]) => {
                let clamped = Vector3::from_fn(|k, _| at_m[k].clamp(lo[k], hi[k]));
                if clamped == at_m {
                    at_m
                } else {
                    project_onto_surface(object, &clamped)
                }
            }
            None => at_m,
        };
        moved_to(object, from, at_m)
    }

    /// Refines `start`, a ranked candidate of `task`, with `solver`: by
    /// projected gradient ascent or the compass search of the module doc, as
    /// `settings.method` says.
    pub fn refine(
        &self,
        start: &Ranked,
        task: usize,
        settings: &RefineSettings,
        solver: &mut MetricSolver,
    ) -> Result<Refined, PlanError> {
        match settings.method {
            RefineMethod::Gradient => self.refine_gradient(start, task, settings, solver),
            RefineMethod::Compass => self.refine_compass(start, task, settings, solver),
        }
    }

    /// The start of a refinement: the moved fingers of `start`, and the result so far.
    pub(crate) fn refine_start(
        start: &Ranked,
        task: usize,
        settings: &RefineSettings,
    ) -> (Vec<FingerPlacement>, Refined) {
        let current = start
            .fingers
            .iter()
            .filter(|f| f.moved)
            .map(|f| FingerPlacement { finger: f.finger, at_m: f.at_m, approach: Some(f.approach) })
            .collect();
        let refined = Refined {
            task,
            from: start.clone(),
            eta: start.eta,
            argmin: start.argmin,
            argmin_s: start.argmin_s,
            fingers: start.fingers.clone(),
            evaluations: 0,
            moves: 0,
            final_step_m: settings.initial_step_m,
            stopped: "step below min_step_m".into(),
        };
        (current, refined)
    }

    /// Evaluates `trial` over the whole motion (one more of `refined`'s
    /// evaluations) and, where its `eta*` for `refined`'s task is higher, makes
    /// it `refined`'s placement (its `eta*`, pose of the minimum and fingers, one
    /// more move). Whether it did.
    pub(crate) fn try_move(
        &self,
        start: &Ranked,
        trial: &[FingerPlacement],
        refined: &mut Refined,
        solver: &mut MetricSolver,
    ) -> Result<bool, PlanError> {
        let candidate = Candidate { id: format!("{}~refined", start.id), fingers: trial.to_vec() };
        let outcome = self.evaluate(start.index, &candidate, solver)?;
        refined.evaluations += 1;
        let Some(t) = outcome.tasks.get(refined.task) else { return Ok(false) };
        match t.eta {
            Some(eta) if eta > refined.eta + 1e-12 * refined.eta.abs().max(1.0) => {
                (refined.eta, refined.argmin, refined.argmin_s) = (eta, t.argmin, t.argmin_s);
                refined.fingers = outcome.fingers;
                refined.moves += 1;
                Ok(true)
            }
            _ => Ok(false),
        }
    }

    /// The compass search of the module doc.
    pub(crate) fn refine_compass(
        &self,
        start: &Ranked,
        task: usize,
        settings: &RefineSettings,
        solver: &mut MetricSolver,
    ) -> Result<Refined, PlanError> {
        let object = &self.model().object;
        let (mut current, mut refined) = Self::refine_start(start, task, settings);
        let mut h = settings.initial_step_m;
        'search: while h >= settings.min_step_m {
            for i in 0..current.len() {
                // every moved finger starts with the direction it was placed with
                let Some(approach) = current[i].approach else { continue };
                for t in tangents(&approach) {
                    for sign in [1.0, -1.0] {
                        if refined.evaluations >= settings.max_evaluations {
                            refined.stopped = "budget".into();
                            break 'search;
                        }
                        let at_m = project_onto_surface(object, &(current[i].at_m + t * (sign * h)));
                        if (at_m - current[i].at_m).norm() < 1e-3 * h {
                            continue; // the surface ends there: the projection comes back
                        }
                        let mut trial = current.clone();
                        trial[i] = self.moved_in_region(&current[i], at_m, settings);
                        if (trial[i].at_m - current[i].at_m).norm() < 1e-3 * h {
                            continue; // the finger's [plan] region ends there
                        }
                        if self.try_move(start, &trial, &mut refined, solver)? {
                            current = trial;
                            continue 'search;
                        }
                    }
                }
            }
            h *= 0.5;
        }
        refined.final_step_m = h;
        Ok(refined)
    }

    /// [`Planner::refine`] of every ranked candidate of every task
    /// (`best[task]`, best first), in parallel (a solver per worker); the
    /// results per task, best first. The same whatever the number of threads.
    /// Errs as [`Planner::check_refine`] does.
    pub fn refine_all(&self, best: &[Vec<Ranked>], settings: &RefineSettings) -> Result<Vec<Vec<Refined>>, PlanError> {
        drop(self.solver()?);
        self.check_refine(settings)?;
        let jobs: Vec<(usize, &Ranked)> =
            best.iter().enumerate().flat_map(|(t, list)| list.iter().map(move |r| (t, r))).collect();
        let done: Vec<Result<Refined, PlanError>> = jobs
            .par_iter()
            .map_init(
                || self.solver().expect("the settings were accepted above"),
                |solver, (t, r)| self.refine(r, *t, settings, solver),
            )
            .collect();
        let mut out = vec![Vec::new(); best.len()];
        for r in done {
            let r = r?;
            out[r.task].push(r);
        }
        for list in &mut out {
            // best first; ties keep the ranking's order
            list.sort_by(|a, b| b.eta.total_cmp(&a.eta));
        }
        Ok(out)
    }
}
