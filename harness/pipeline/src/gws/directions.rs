//! The directions a boundary is probed along: spread evenly over the free
//! axes (even angles in 2D, a Fibonacci sphere in 3D), plus every task
//! wrench of the scenario that lies in the subspace, so that it is a vertex
//! of the computed boundary.

use grasp_metric::even_directions;
use grasp_scene::{task_in_body, MotionPose, SceneModel};

/// A unit direction in the free axes, and the task whose wrench it is.
pub(super) type Direction = (Vec<f64>, Option<String>);

/// `n` even directions in the free axes, then the tasks' wrench directions
/// that lie in the subspace (only without a slice away from the origin).
pub(super) fn directions(
    model: &SceneModel,
    pose: &MotionPose,
    free: &[usize],
    slice_value: f64,
    n: usize,
) -> Vec<Direction> {
    let mut dirs: Vec<Direction> = even_directions(free.len(), n).into_iter().map(|d| (d, None)).collect();
    for t in &model.tasks {
        let u = task_in_body(model, t, pose).unit_wrench().to_vector();
        let outside: f64 = (0..6).filter(|a| !free.contains(a)).map(|a| u[a].abs()).sum();
        let inside: Vec<f64> = free.iter().map(|&a| u[a]).collect();
        let n = inside.iter().map(|v| v * v).sum::<f64>().sqrt();
        if outside < 1e-9 && n > 1e-9 && slice_value == 0.0 {
            dirs.push((inside.iter().map(|v| v / n).collect(), Some(t.name.clone())));
        }
    }
    dirs
}
