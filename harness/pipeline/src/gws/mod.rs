//! The boundary of the grasp wrench space (docs/metric.md's set, external
//! wrench included) at one pose, restricted to a 2D or 3D subspace of wrench
//! coordinates in `{b}`.
//!
//! Method: ray shooting from the origin of the subspace (or the slice's
//! point) along directions spread evenly (even angles in 2D, a Fibonacci
//! sphere in 3D), one SOCP per direction, solved in parallel with the problem
//! structure reused per thread. When the origin is not inside the set (some
//! ray has `t <= 0`), the rays do not describe the boundary and the support
//! function is used instead: the support point of the set in each direction
//! (directions where the set is unbounded are reported and skipped). Where
//! the set is unbounded in every direction of the default axes (a hinge
//! carries forces without limit), axes along which it is bounded are chosen
//! instead; given axes along which it is unbounded are an error that names
//! the bounded ones. Each task's `eta` is the metric's at the pose (what
//! `harness run` reports), beside the boundary's value along it. When no
//! wrench of the subspace can be produced at all (the object cannot be held
//! there), that is the result. Every boundary point is verified: moved 0.1%
//! outward from the centre it is outside the set, 0.1% inward it is inside.

//!
//! The stages, one file each: `request.rs` (what to compute), `directions.rs`
//! (where to probe), `probe.rs` (rays or support points), `verify.rs` (the
//! 0.1% check), `connectivity.rs` (triangles or the polygon); the result in
//! `boundary.rs`, its files in `files.rs`.

mod boundary;
mod connectivity;
mod directions;
mod files;
mod probe;
mod request;
mod verify;

use std::time::Instant;

use grasp_metric::{MetricSettings, MetricSolver, Probe, WRENCH_AXES};
use grasp_scene::{compile_pose, Scenario};
use nalgebra::Vector6;

use crate::error::PipelineError;

pub use boundary::{BoundaryPoint, GwsBoundary, GwsMethod, GwsSlice, TaskOnBoundary, Verification};
pub use connectivity::polygon_order;
pub use request::{axis_index, GwsRequest, DEFAULT_AXES, MIN_DIRECTIONS};

/// Computes the boundary of a scenario's grasp wrench space at one pose.
pub fn gws_boundary(scenario: &Scenario, request: &GwsRequest) -> Result<GwsBoundary, PipelineError> {
    let Some(case) = scenario.cases.iter().find(|c| c.id == request.case) else {
        let ids: Vec<&str> = scenario.cases.iter().map(|c| c.id.as_str()).collect();
        return Err(PipelineError::request(
            "--case",
            format!("no case {:?} in {}; cases are {ids:?}", request.case, scenario.name),
        ));
    };
    let poses = scenario.poses(case.variant);
    let Some(pose) = poses.get(request.pose) else {
        return Err(PipelineError::request(
            "--pose",
            format!("{} is out of range 0..{}", request.pose, poses.len().saturating_sub(1)),
        ));
    };
    let model = scenario.model(case);
    let problem = compile(scenario, model, &model.tasks[case.task], pose)?;
    let free = request.free_axes();
    let (slice_axis, slice_value) = request.slice.map_or((None, 0.0), |(a, v)| (Some(a), v));
    let mut origin = Vector6::zeros();
    if let Some(a) = slice_axis {
        origin[a] = slice_value;
    }
    let dirs = directions::directions(model, pose, &free, slice_value, request.directions);
    let sub = probe::Subspace { free, origin };
    let start = Instant::now();
    let settings = MetricSettings::default();
    MetricSolver::new(settings.clone())?;
    let probed = probe::probe(&problem, &sub, &dirs, &settings)?;
    let solve_s = start.elapsed().as_secs_f64();
    let verified = verify::verify(&problem, &sub, probed.method, &probed.points, &settings)?;
    let total_s = start.elapsed().as_secs_f64();
    let points = probed.points;
    let free = sub.free;
    // The boundary's connectivity: triangles in 3D, the closed polygon in 2D.
    let faces = if free.len() == 3 { connectivity::triangulate(&points) } else { Vec::new() };
    let polygon = if free.len() == 2 { polygon_order(&points) } else { Vec::new() };
    if !probed.empty && points.is_empty() && probed.unbounded_directions > 0 {
        let along = bounded_along(&problem, &settings)?;
        let bounded: Vec<usize> = PREFERRED_AXES.into_iter().filter(|&a| along[a].is_none()).collect();
        let name = |v: &[usize]| v.iter().map(|&a| WRENCH_AXES[a]).collect::<Vec<_>>().join(", ");
        let unbounded: Vec<String> =
            (0..6).filter_map(|a| along[a].as_ref().map(|by| format!("{}{by}", WRENCH_AXES[a]))).collect();
        let why = format!("the set is unbounded along {} at this pose", unbounded.join(", "));
        if !request.axes_given && bounded.len() >= 2 && request.slice.is_none() {
            let chosen = &bounded[..bounded.len().min(3)];
            let mut again = request.clone();
            again.axes = chosen.to_vec();
            again.axes_given = true;
            let mut b = gws_boundary(scenario, &again)?;
            b.axes_note =
                Some(format!("{why}: the default axes ({DEFAULT_AXES}) see no boundary, using {}", name(chosen)));
            return Ok(b);
        }
        let advice = match bounded.len() {
            0 => "it is bounded along no axis: no boundary to draw".to_string(),
            1 => format!("it is bounded along {} only: a boundary needs 2 or 3 bounded axes", name(&bounded)),
            _ => format!("give --axes among {}", name(&bounded)),
        };
        return Err(PipelineError::request("--axes", format!("{}: no boundary point; {why}; {advice}", name(&free))));
    }
    let own = (model.tasks[case.task].name.as_str(), &problem);
    let tasks = tasks_on_boundary(scenario, model, pose, own, &points, &settings)?;
    Ok(GwsBoundary {
        scenario: scenario.name.clone(),
        case: case.id.clone(),
        pose: request.pose,
        s: pose.s,
        axes: free.iter().map(|&a| WRENCH_AXES[a]).collect(),
        slice: slice_axis.map(|a| GwsSlice { axis: WRENCH_AXES[a].to_string(), value: slice_value }),
        method: probed.method,
        origin_inside: probed.origin_inside,
        empty: probed.empty,
        directions: dirs.len(),
        points: points.len(),
        unbounded_directions: probed.unbounded_directions,
        solver_failures: probed.solver_failures,
        verified,
        solve_s,
        total_s,
        tasks,
        boundary: points,
        faces,
        polygon,
        axes_note: None,
    })
}

/// The order in which bounded axes are chosen where the defaults see none.
const PREFERRED_AXES: [usize; 6] = [0, 2, 4, 1, 3, 5];

/// For each wrench axis, `None` where the set is bounded along it both ways
/// (its support values at `+e` and `-e` on the line through the origin are
/// finite), else why not (` (by "hinge")`, naming the supports that make it
/// unbounded, or ` (no wrench on it)`).
fn bounded_along(
    problem: &grasp_metric::GraspProblem,
    settings: &MetricSettings,
) -> Result<Vec<Option<String>>, PipelineError> {
    let mut solver = MetricSolver::new(settings.clone())?;
    let mut along = Vec::new();
    for a in 0..6 {
        let basis = [Vector6::ith(a, 1.0)];
        let mut why = None;
        for sign in [1.0, -1.0] {
            match solver.support(problem, &Vector6::zeros(), &basis, &[sign])? {
                Probe::Optimal { .. } => {}
                Probe::Unbounded(by) if by.is_empty() => why = Some(String::new()),
                Probe::Unbounded(by) => {
                    why = Some(format!(" (by {})", by.iter().map(|b| format!("{b:?}")).collect::<Vec<_>>().join(", ")))
                }
                Probe::Empty => why = Some(" (no wrench on it)".to_string()),
                Probe::Failure(s) => why = Some(format!(" (the solver failed: {s})")),
            }
        }
        along.push(why);
    }
    Ok(along)
}

/// A task's problem at the pose, a compile error located in the scenario.
fn compile(
    scenario: &Scenario,
    model: &grasp_scene::SceneModel,
    task: &grasp_scene::TaskModel,
    pose: &grasp_scene::MotionPose,
) -> Result<grasp_metric::GraspProblem, PipelineError> {
    compile_pose(model, task, pose)
        .map_err(|e| PipelineError::request(scenario.path.display().to_string(), format!("{}: {}", e.field, e.message)))
}

/// The task wrenches on the boundary, each with its `eta` at the pose as
/// `harness run` computes it: its own problem solved (the case's task's,
/// `own`, already compiled).
fn tasks_on_boundary(
    scenario: &Scenario,
    model: &grasp_scene::SceneModel,
    pose: &grasp_scene::MotionPose,
    own: (&str, &grasp_metric::GraspProblem),
    points: &[BoundaryPoint],
    settings: &MetricSettings,
) -> Result<Vec<TaskOnBoundary>, PipelineError> {
    let mut solver = MetricSolver::new(settings.clone())?;
    let mut tasks = Vec::new();
    for p in points {
        let Some(name) = &p.task else { continue };
        let Some(task) = model.tasks.iter().find(|t| t.name == *name) else { continue };
        let solution = if task.name == own.0 {
            solver.solve(own.1)?
        } else {
            solver.solve(&compile(scenario, model, task, pose)?)?
        };
        tasks.push(TaskOnBoundary {
            task: name.clone(),
            wrench: p.coords.clone(),
            boundary_value: p.value,
            eta: solution.eta(),
            eta_status: solution.status().kind(),
        });
    }
    Ok(tasks)
}
