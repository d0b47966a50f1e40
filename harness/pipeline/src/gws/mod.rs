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
//! (directions where the set is unbounded are reported and skipped). When no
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

use grasp_metric::{MetricSettings, MetricSolver, WRENCH_AXES};
use grasp_scene::{compile_pose, Scenario};
use nalgebra::Vector6;

use crate::error::PipelineError;

pub use boundary::{BoundaryPoint, GwsBoundary, GwsMethod, GwsSlice, TaskOnBoundary, Verification};
pub use connectivity::polygon_order;
pub use request::{axis_index, GwsRequest, MIN_DIRECTIONS};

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
    let problem = compile_pose(model, &model.tasks[case.task], pose).map_err(|e| {
        PipelineError::request(scenario.path.display().to_string(), format!("{}: {}", e.field, e.message))
    })?;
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
    let tasks = points
        .iter()
        .filter_map(|p| {
            p.task.as_ref().map(|t| TaskOnBoundary { task: t.clone(), wrench: p.coords.clone(), eta: p.value })
        })
        .collect();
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
    })
}
