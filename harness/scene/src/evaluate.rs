//! The local `eta` at every pose of a case and the global `eta*` (SPEC
//! section 4): the minimum over the poses, where it is, and the first
//! infeasible pose, which makes the whole motion infeasible.

use std::collections::BTreeMap;

use grasp_metric::{
    ContactMotion, GraspProblem, MetricSettings, MetricSolver, MetricStatus, ModeReport, NoOptimum, Solution,
    StatusKind,
};

use crate::compile::{compile_pose_with_chains, ChainState, CompiledPose};
use crate::error::SceneError;
use crate::scenario::{Case, Scenario};

/// The result at one pose.
#[derive(Clone, Debug)]
pub struct PoseResult {
    /// Pose index.
    pub index: usize,
    /// Motion coordinate, rad or m, cumulative.
    pub s: f64,
    /// The compiled problem (what `--dump-problems` writes).
    pub problem: GraspProblem,
    /// The solve (its `modes` report every environment contact's mode;
    /// `unreachable`, without a solve, when a manipulator cannot reach its contact).
    pub solution: Solution,
    /// With `[contact_modes] model = "from_motion"`: how the task's motion
    /// twist moves each environment contact (normal velocity, slip) and the
    /// mode it gives; empty with the sticking model.
    pub contact_motion: Vec<ContactMotion>,
    /// Every finger's manipulator at the pose: its joint coordinates.
    pub chains: Vec<ChainState>,
    /// A timed motion's `t`, `s'`, `s''` and twists at the pose (the
    /// inertial wrench is `problem.inertial`); `None` when quasi-static.
    pub timing: Option<crate::timing::PoseTiming>,
}

/// The global outcome of a case (`global` in `results.json`).
#[derive(Clone, Debug, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct GlobalResult {
    /// `eta* = min_k eta_k` (`None` unless every pose is optimal).
    pub eta: Option<f64>,
    /// `optimal`, or the status of the first pose that is not (an infeasible one first).
    pub status: StatusKind,
    /// The pose of the minimum.
    pub argmin: Option<usize>,
    /// The pose that decides a non-optimal `status`: the first infeasible pose
    /// if any, else the first pose of any other non-optimal status.
    pub first_not_optimal: Option<usize>,
    /// Its motion coordinate.
    pub first_not_optimal_s: Option<f64>,
    /// Where `eta` first crosses zero from above, linearly interpolated, in the motion coordinate.
    pub zero_crossing_s: Option<f64>,
    /// A timed motion (SPEC section 12): `eta*` of the same problems with the
    /// inertial wrench zeroed (the quasi-static motion through the same
    /// poses); absent when the motion is quasi-static or a quasi-static pose
    /// is not optimal.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quasi_static_eta: Option<f64>,
    /// The pose of that minimum.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quasi_static_argmin: Option<usize>,
}

impl GlobalResult {
    /// Whether the timing, not the geometry, decides `eta*`: the timed
    /// `eta*` is below the quasi-static one by more than `1e-6 (1 + |eta*|)`.
    #[must_use]
    pub fn timing_decides(&self) -> bool {
        match (self.eta, self.quasi_static_eta) {
            (Some(timed), Some(quasi)) => timed < quasi - 1e-6 * (1.0 + quasi.abs()),
            _ => false,
        }
    }
}

/// Every pose of a case and its global result.
#[derive(Clone, Debug)]
pub struct CaseResult {
    /// The case id.
    pub id: String,
    /// The swept parameters' values.
    pub params: BTreeMap<String, f64>,
    /// The task's name.
    pub task: String,
    /// Per pose.
    pub poses: Vec<PoseResult>,
    /// Global.
    pub global: GlobalResult,
}

/// Solves every pose of a case with one solver (its clarabel structure is
/// reused between poses of equal structure).
pub fn evaluate_case(scenario: &Scenario, case: &Case, solver: &mut MetricSolver) -> Result<CaseResult, SceneError> {
    evaluate_case_in(scenario, scenario.model(case), case, &scenario.poses(case.variant), solver)
}

/// [`evaluate_case`] with the case's scene replaced by `model` (the same
/// scene with its fingers placed elsewhere: `harness plan`) and its poses
/// given (computed once per variant). Errors are located in `scenario`.
pub fn evaluate_case_in(
    scenario: &Scenario,
    model: &crate::model::SceneModel,
    case: &Case,
    motion: &[crate::motion::MotionPose],
    solver: &mut MetricSolver,
) -> Result<CaseResult, SceneError> {
    let task = &model.tasks[case.task];
    let mut poses = Vec::new();
    for pose in motion {
        let compiled = compile_pose_with_chains(model, task, pose)
            .map_err(|e| SceneError::File(scenario.error_at(e.field, e.message)))?;
        if let Some(c) = compiled.unreachable() {
            let why = NoOptimum::Unreachable {
                finger: c.finger.clone(),
                residual_m: c.unreachable_residual_m.unwrap_or(f64::NAN),
            };
            let mut solution = Solution::not_optimal(why, 0, 0.0);
            solution.modes = ModeReport::of_problem(&compiled.problem);
            poses.push(PoseResult {
                index: pose.index,
                s: pose.s,
                problem: compiled.problem,
                solution,
                contact_motion: compiled.contact_motion,
                chains: compiled.chains,
                timing: pose.timing,
            });
            continue;
        }
        let CompiledPose { problem, chains, contact_motion } = compiled;
        let solution = solver.solve(&problem).map_err(|e| match e {
            // a value the scenario produced (a spring's moment, a bound) that the metric refuses
            grasp_metric::MetricError::Invalid { field, message } => {
                let name = contact_name(&problem, &field).map(|n| format!(" (`{n}`)")).unwrap_or_default();
                SceneError::File(scenario.error_at(
                    "",
                    format!(
                        "case {} pose {} (s = {}): the compiled problem is out of range at {field}{name}: {message}",
                        case.id, pose.index, pose.s
                    ),
                ))
            }
            other => SceneError::Metric(other),
        })?;
        poses.push(PoseResult {
            index: pose.index,
            s: pose.s,
            problem,
            solution,
            contact_motion,
            chains,
            timing: pose.timing,
        });
    }
    let mut global = global_result(&poses);
    if poses.iter().any(|p| p.timing.is_some()) {
        (global.quasi_static_eta, global.quasi_static_argmin) = quasi_static_minimum(&poses, solver)?;
    }
    Ok(CaseResult { id: case.id.clone(), params: model.params.clone(), task: task.name.clone(), poses, global })
}

/// The quasi-static `eta*` of a timed case and its pose: every problem
/// solved again with its inertial wrench zeroed; `(None, None)` unless every
/// such solve is optimal (poses that were not solved stay unsolved).
fn quasi_static_minimum(
    poses: &[PoseResult],
    solver: &mut MetricSolver,
) -> Result<(Option<f64>, Option<usize>), SceneError> {
    let mut best: Option<(f64, usize)> = None;
    for p in poses {
        if matches!(p.solution.status(), MetricStatus::Unreachable { .. }) {
            return Ok((None, None));
        }
        let mut problem = p.problem.clone();
        problem.inertial = grasp_metric::Wrench::zero();
        let Some(eta) = solver.solve(&problem)?.eta() else {
            return Ok((None, None));
        };
        if best.is_none_or(|(b, _)| eta < b) {
            best = Some((eta, p.index));
        }
    }
    Ok((best.map(|b| b.0), best.map(|b| b.1)))
}

/// The name of the contact a problem field such as `environment[0].mz` names.
fn contact_name<'a>(problem: &'a GraspProblem, field: &str) -> Option<&'a str> {
    let (section, rest) = field.split_once('[')?;
    let index: usize = rest.split_once(']')?.0.parse().ok()?;
    let list = match section {
        "finger" => &problem.fingers,
        "environment" => &problem.environment,
        _ => return None,
    };
    list.get(index).map(|c| c.name.as_str())
}

/// Every case of a scenario, in order, each with a solver of its own (so a
/// case's numbers do not depend on the cases before it): the metric part of
/// the pipeline (the simulation check and the reports are in `grasp-pipeline`).
pub fn evaluate_cases(scenario: &Scenario, settings: &MetricSettings) -> Result<Vec<CaseResult>, SceneError> {
    scenario.cases.iter().map(|c| evaluate_case(scenario, c, &mut MetricSolver::new(settings.clone())?)).collect()
}

/// Which way `eta` crosses zero along the motion.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Crossing {
    /// From `> 0` to `<= 0` (the grasp stops holding the task), or `<= 0` at the start.
    Down,
    /// From `<= 0` to `> 0` (it holds again).
    Up,
}

/// A zero crossing of `eta`: where (the motion coordinate, interpolated
/// linearly between the two poses around it) and which way.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ZeroCrossing {
    /// Motion coordinate, rad or m.
    pub s: f64,
    /// Which way.
    pub direction: Crossing,
}

/// Every zero crossing of `eta` along the motion, in order. A motion that
/// starts at `eta <= 0` starts with a `Down` at its first pose; a pose
/// without `eta` (not optimal) breaks the curve: no crossing over it. The
/// first `Down` is [`GlobalResult::zero_crossing_s`].
#[must_use]
pub fn zero_crossings(poses: &[PoseResult]) -> Vec<ZeroCrossing> {
    let mut out = Vec::new();
    if let Some(p) = poses.first().filter(|p| p.solution.eta().is_some_and(|e| e <= 0.0)) {
        out.push(ZeroCrossing { s: p.s, direction: Crossing::Down });
    }
    for w in poses.windows(2) {
        if let (Some(a), Some(b)) = (w[0].solution.eta(), w[1].solution.eta()) {
            let s = w[0].s + (w[1].s - w[0].s) * a / (a - b);
            if a > 0.0 && b <= 0.0 {
                out.push(ZeroCrossing { s, direction: Crossing::Down });
            } else if a <= 0.0 && b > 0.0 {
                out.push(ZeroCrossing { s, direction: Crossing::Up });
            }
        }
    }
    out
}

/// The global metric of a list of pose results.
#[must_use]
pub fn global_result(poses: &[PoseResult]) -> GlobalResult {
    let first_bad = |pred: &dyn Fn(&MetricStatus) -> bool| poses.iter().find(|p| pred(p.solution.status()));
    let zero_crossing_s = zero_crossings(poses).into_iter().find(|c| c.direction == Crossing::Down).map(|c| c.s);
    let not_optimal =
        first_bad(&|s| *s == MetricStatus::Infeasible).or_else(|| first_bad(&|s| *s != MetricStatus::Optimal));
    if let Some(p) = not_optimal {
        return GlobalResult {
            eta: None,
            status: p.solution.status().kind(),
            argmin: None,
            first_not_optimal: Some(p.index),
            first_not_optimal_s: Some(p.s),
            zero_crossing_s,
            quasi_static_eta: None,
            quasi_static_argmin: None,
        };
    }
    let best = poses
        .iter()
        .filter_map(|p| p.solution.eta().map(|e| (p.index, e)))
        .min_by(|a, b| a.1.partial_cmp(&b.1).unwrap_or(std::cmp::Ordering::Equal));
    GlobalResult {
        eta: best.map(|b| b.1),
        status: StatusKind::Optimal,
        argmin: best.map(|b| b.0),
        first_not_optimal: None,
        first_not_optimal_s: None,
        zero_crossing_s,
        quasi_static_eta: None,
        quasi_static_argmin: None,
    }
}
