//! The motion loop of the global metric: every pose of a case compiled and
//! solved in order with one solver (a pose a manipulator cannot reach is
//! `unreachable` without a solve), then the global `eta*` of the poses
//! (`eta_star.rs`); a timed case also gets its quasi-static `eta*`.

use grasp_metric::{GraspProblem, MetricSettings, MetricSolver, MetricStatus, ModeReport, NoOptimum, Solution};

use super::eta_star::global_result;
use super::result::{CaseResult, PoseResult};
use crate::compile::{compile_pose_with_chains, CompiledPose};
use crate::error::SceneError;
use crate::model::SceneModel;
use crate::motion::MotionPose;
use crate::scenario::{Case, Scenario};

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
    model: &SceneModel,
    case: &Case,
    motion: &[MotionPose],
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
                gradients: None,
            });
            continue;
        }
        let CompiledPose { problem, chains, contact_motion } = compiled;
        let solved = if solver.gradients() {
            solver.solve_with_gradients(&problem).map(|(s, g)| (s, g.ok()))
        } else {
            solver.solve(&problem).map(|s| (s, None))
        };
        let (solution, gradients) = solved.map_err(|e| match e {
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
            gradients,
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
