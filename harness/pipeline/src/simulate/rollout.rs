//! The rollout of a case: the object released at the first pose with the
//! metric re-solved at every simulated pose (the finger wrenches follow the
//! motion), compared with the zero crossing of `eta` along the motion.

use grasp_metric::{MetricSettings, MetricSolver, Pitch};
use grasp_scene::{compile_pose, Case, CaseResult, MotionPose, SceneModel};
use grasp_sim::{rollout, RolloutSettings, RolloutSpec, SimSettings, TaskScrew, Verdict, VerdictKind};
use schemars::JsonSchema;
use serde::Serialize;

use super::check_record;
use super::mapping::{task_world, SimScene};
use super::timed_rollout::{self, TimedRolloutDetails};
use crate::error::PipelineError;

/// The contact tolerance of the problems re-solved at the simulated poses of
/// a rollout, m: rapier's soft contacts rest up to about a millimetre inside
/// a support, which the scenario's own tolerance (1 µm by default) would
/// reject as a penetration.
const ROLLOUT_CONTACT_TOLERANCE_M: f64 = 2e-3;

/// The status of a case's rollout.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RolloutStatus {
    /// Not run (turned off, or the case's motion cannot be compared with a rollout: `reason` says why).
    NotRun,
    /// The simulated stop agrees with the zero crossing of `eta`.
    Pass,
    /// It does not, or the rollout could not run (`reason`).
    Fail,
    /// A documented disagreement of the model with the physics.
    ModelDisagrees,
}

/// A case's rollout in `results.json`.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct RolloutEntry {
    /// What it found.
    pub status: RolloutStatus,
    /// Why it did not run (or could not).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// The rollout's figures, when it ran.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub report: Option<Box<RolloutDetails>>,
    /// A timed case's rollout along its profile (docs/timed-motions.md), when it ran.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub timed: Option<Box<TimedRolloutDetails>>,
}

impl RolloutEntry {
    fn not_run(reason: impl Into<String>) -> Self {
        Self { status: RolloutStatus::NotRun, reason: Some(reason.into()), report: None, timed: None }
    }

    /// The rollout's verdict, when it ran.
    #[must_use]
    pub fn verdict(&self) -> Option<&Verdict> {
        self.report.as_ref().map(|r| &r.report.verdict).or_else(|| self.timed.as_ref().map(|t| &t.report.verdict))
    }
}

/// A rollout's figures.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct RolloutDetails {
    /// grasp-sim's report.
    #[serde(flatten)]
    pub report: grasp_sim::RolloutReport,
    /// The contact tolerance of the re-solved problems, m.
    pub contact_tolerance_m: f64,
    /// The last pose that could not be compiled, when the rollout ended on one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub compile_error: Option<String>,
}

/// What the rollout adds to the case's check.
pub(crate) struct RolloutCheck {
    pub entry: RolloutEntry,
    pub record: Option<grasp_record::SimCheckRecord>,
    /// Its verdict is not acceptable.
    pub fails_run: bool,
    /// Its verdict is an acceptable non-pass.
    pub documented: bool,
}

/// Why a case's rollout cannot be compared with the metric, or `None` when it can.
fn rollout_obstacle(model: &SceneModel, task: &TaskScrew, result: &CaseResult) -> Option<String> {
    let [seg] = model.segments.as_slice() else {
        return Some(format!("the motion has {} segments; a rollout follows one constant screw", model.segments.len()));
    };
    let dir = seg.twist.direction.into_inner() * seg.magnitude.signum();
    let same_coordinate = match (task.pitch_m, seg.twist.pitch) {
        (None, Pitch::Finite(h)) => h == 0.0,
        (Some(h), Pitch::Infinite) => h == 0.0,
        _ => false,
    };
    if !same_coordinate || (task.direction - dir).norm() > 1e-9 {
        return Some(
            "the task's coordinate is not the motion's (the task screw does not drive the object along the scenario's motion), \
             so the zero crossing of eta along the motion is no stop of a motion along the task"
                .into(),
        );
    }
    if result.poses.first().is_none_or(|p| !p.solution.is_optimal()) {
        return Some("the first pose is not optimal".into());
    }
    // a timed rollout tracks its profile whether or not eta crosses zero
    if result.global.zero_crossing_s.is_none() && seg.timing.is_none() {
        return Some("eta does not cross zero along the motion: there is no predicted stop to compare with (the per-pose checks cover the motion)".into());
    }
    None
}

impl RolloutStatus {
    /// The status of a rollout that ran with this verdict.
    fn of(kind: VerdictKind) -> Self {
        match kind {
            VerdictKind::Pass => RolloutStatus::Pass,
            VerdictKind::Fail => RolloutStatus::Fail,
            VerdictKind::ModelDisagrees => RolloutStatus::ModelDisagrees,
        }
    }
}

impl RolloutCheck {
    /// A rollout not run, and why.
    fn not_run(reason: &str) -> Self {
        RolloutCheck { entry: RolloutEntry::not_run(reason), record: None, fails_run: false, documented: false }
    }

    /// A rollout that could not run: a failure, and why.
    fn could_not_run(reason: String) -> Self {
        RolloutCheck {
            entry: RolloutEntry { status: RolloutStatus::Fail, reason: Some(reason), report: None, timed: None },
            record: None,
            fails_run: true,
            documented: false,
        }
    }
}

/// The rollout of a timed case along its profile (docs/timed-motions.md), on the
/// rollout's model `rollout_model`.
fn timed_check(
    scene: &SimScene<'_>,
    rollout_model: &SceneModel,
    case: &Case,
    result: &CaseResult,
    start: &MotionPose,
    task: TaskScrew,
    expected: Option<VerdictKind>,
) -> Result<RolloutCheck, PipelineError> {
    let details = match timed_rollout::run(scene, rollout_model, case, result, start, task, expected)? {
        None => {
            return Ok(RolloutCheck::not_run(
                "a timed motion of more than one segment: a timed rollout follows one profile",
            ))
        }
        Some(Err(e)) => return Ok(RolloutCheck::could_not_run(format!("the timed rollout could not run: {e}"))),
        Some(Ok(d)) => d,
    };
    let kind = details.report.verdict.kind;
    let as_expected = details.report.verdict.as_expected;
    let status = RolloutStatus::of(kind);
    let record = check_record(None, &details.report.trajectory, &details.report.verdict, &details);
    Ok(RolloutCheck {
        entry: RolloutEntry { status, reason: None, report: None, timed: Some(Box::new(details)) },
        record: Some(record),
        fails_run: !as_expected,
        documented: as_expected && kind != VerdictKind::Pass,
    })
}

/// The rollout of a case.
pub(crate) fn check(
    enabled: bool,
    scene: &SimScene<'_>,
    case: &Case,
    result: &CaseResult,
    motion: &[MotionPose],
    settings: &SimSettings,
    expected: Option<VerdictKind>,
) -> Result<RolloutCheck, PipelineError> {
    let not_run = RolloutCheck::not_run;
    let model = scene.model;
    if !enabled {
        return Ok(not_run("validation.rollout = false"));
    }
    let (Some(first), Some(start)) = (result.poses.first(), motion.first()) else {
        return Ok(not_run("no poses"));
    };
    let task = task_world(&first.problem.task, &start.world_from_body)?;
    if let Some(reason) = rollout_obstacle(model, &task, result) {
        return Ok(not_run(&reason));
    }
    // rapier's contacts rest slightly inside the ground: find the environment
    // contacts of the simulated pose within a simulation-sized tolerance
    let mut rollout_model = model.clone();
    rollout_model.contact_tolerance_m = model.contact_tolerance_m.max(ROLLOUT_CONTACT_TOLERANCE_M);
    if start.timing.is_some() {
        return timed_check(scene, &rollout_model, case, result, start, task, expected);
    }
    let task_model = &model.tasks[case.task];
    let spec = RolloutSpec {
        object: scene.object(start.world_from_body),
        supports: scene.supports(&start.world_from_body),
        task,
        s_start: start.s,
        predicted_stop_s: result.global.zero_crossing_s,
        expected,
    };
    let rs = RolloutSettings {
        gravity_world: model.gravity_mps2,
        tolerances: settings.tolerances,
        ..RolloutSettings::default()
    };
    let mut solver = MetricSolver::new(MetricSettings::default())?;
    let pose0 = start.world_from_body;
    let mut compile_error = None;
    let report = rollout(&spec, &rs, |pose, _coordinate| {
        let s = spec.s_start + spec.task.displacement(&pose0, pose);
        let mp = MotionPose { index: 0, s, segment: 0, world_from_body: *pose, timing: None };
        let problem = match compile_pose(&rollout_model, task_model, &mp) {
            Ok(p) => p,
            Err(e) => {
                compile_error = Some(format!("{}: {}", e.field, e.message));
                return None;
            }
        };
        let solution = solver.solve(&problem).ok()?;
        solution.eta()?;
        Some(scene.loads(&problem, &solution, 0, pose))
    });
    Ok(match report {
        Ok(mut r) => {
            let trajectory = std::mem::take(&mut r.trajectory);
            let kind = r.verdict.kind;
            let as_expected = r.verdict.as_expected;
            let status = RolloutStatus::of(kind);
            let details =
                RolloutDetails { report: r, contact_tolerance_m: rollout_model.contact_tolerance_m, compile_error };
            let record = check_record(None, &trajectory, &details.report.verdict, &details);
            RolloutCheck {
                entry: RolloutEntry { status, reason: None, report: Some(Box::new(details)), timed: None },
                record: Some(record),
                fails_run: !as_expected,
                documented: as_expected && kind != VerdictKind::Pass,
            }
        }
        Err(e) => RolloutCheck::could_not_run(format!("the rollout could not run: {e}")),
    })
}
