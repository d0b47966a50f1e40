//! Every boundary point verified: moved 0.1% outward from the centre (the
//! rays' origin, or the points' mean for support points) it is outside the
//! set, 0.1% inward it is inside.

use grasp_metric::{GraspProblem, MetricError, MetricSettings};
use nalgebra::Vector6;
use rayon::prelude::*;

use super::boundary::{BoundaryPoint, GwsMethod, Verification};
use super::probe::{solver_per_thread, Subspace};

/// How many of `points` pass the verification.
pub(super) fn verify(
    problem: &GraspProblem,
    sub: &Subspace,
    method: GwsMethod,
    points: &[BoundaryPoint],
    settings: &MetricSettings,
) -> Result<Verification, MetricError> {
    let free = &sub.free;
    let origin = sub.origin;
    let centre: Vec<f64> = if method == GwsMethod::RayShooting || points.is_empty() {
        free.iter().map(|&a| origin[a]).collect()
    } else {
        (0..free.len()).map(|k| points.iter().map(|p| p.coords[k]).sum::<f64>() / points.len() as f64).collect()
    };
    let at = |p: &BoundaryPoint, scale: f64| {
        let mut w: Vector6<f64> = origin;
        for (k, &a) in free.iter().enumerate() {
            w[a] = centre[k] + scale * (p.coords[k] - centre[k]);
        }
        w
    };
    let checks: Vec<(bool, bool)> = points
        .par_iter()
        .map_init(
            || solver_per_thread(settings),
            |solver, p| {
                Ok::<_, MetricError>((
                    solver.contains(problem, &at(p, 0.999))?,
                    !solver.contains(problem, &at(p, 1.001))?,
                ))
            },
        )
        .collect::<Result<_, _>>()?;
    Ok(Verification {
        inside: checks.iter().filter(|c| c.0).count(),
        outside: checks.iter().filter(|c| c.1).count(),
        of: points.len(),
    })
}
