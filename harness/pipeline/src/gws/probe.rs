//! Probing the set along each direction, in parallel with one solver per
//! thread (the problem's structure reused): rays from the subspace's origin
//! while the origin is inside the set (every ray of positive length), else
//! the support points of the set (directions where it is unbounded are
//! counted and skipped); no point at all when the subspace holds no wrench.

use grasp_metric::{GraspProblem, MetricError, MetricSettings, MetricSolver, Probe};
use nalgebra::Vector6;
use rayon::prelude::*;

use super::boundary::{BoundaryPoint, GwsMethod};
use super::directions::Direction;

/// One probe of the set along a direction of the free axes (a ray or a support point).
type ProbeFn<'a> = dyn Fn(&mut MetricSolver, &GraspProblem, &[f64]) -> Result<Probe, MetricError> + Sync + 'a;

/// A solver for a worker thread.
pub(super) fn solver_per_thread(settings: &MetricSettings) -> MetricSolver {
    // the settings were validated by the first MetricSolver::new of gws_boundary
    MetricSolver::new(settings.clone()).unwrap_or_else(|e| unreachable!("validated settings: {e}"))
}

/// The subspace probed: its free axes (indices of wrench coordinates) and its origin.
pub(super) struct Subspace {
    /// The axes that vary.
    pub free: Vec<usize>,
    /// The origin of the rays: zero but on the slice's axis.
    pub origin: Vector6<f64>,
}

impl Subspace {
    /// A direction of the free axes as a wrench.
    fn embed(&self, d: &[f64]) -> Vector6<f64> {
        let mut w = Vector6::zeros();
        for (k, &a) in self.free.iter().enumerate() {
            w[a] = d[k];
        }
        w
    }
}

/// What the probes found.
pub(super) struct Probed {
    /// Rays, support points, or nothing.
    pub method: GwsMethod,
    /// Every ray had a positive length.
    pub origin_inside: bool,
    /// No wrench of the subspace can be produced.
    pub empty: bool,
    /// The boundary points, in the directions' order.
    pub points: Vec<BoundaryPoint>,
    /// Directions in which the set is unbounded.
    pub unbounded_directions: usize,
    /// Rays whose solve failed.
    pub solver_failures: usize,
}

/// Probes `problem`'s set along every direction of `sub`.
pub(super) fn probe(
    problem: &GraspProblem,
    sub: &Subspace,
    dirs: &[Direction],
    settings: &MetricSettings,
) -> Result<Probed, MetricError> {
    let solve_all = |probe: &ProbeFn<'_>| {
        dirs.par_iter()
            .map_init(|| solver_per_thread(settings), |solver, (d, _)| probe(solver, problem, d))
            .collect::<Result<Vec<Probe>, _>>()
    };
    let rays = solve_all(&|solver, problem, d| solver.ray(problem, &sub.origin, &sub.embed(d)))?;
    let point = |d: &[f64], task: &Option<String>, value: f64, wrench: &Vector6<f64>| BoundaryPoint {
        direction: d.to_vec(),
        coords: sub.free.iter().map(|&a| wrench[a]).collect(),
        value,
        task: task.clone(),
    };
    let mut method = GwsMethod::RayShooting;
    let mut unbounded_directions = 0;
    let empty = rays.iter().any(|r| matches!(r, Probe::Empty));
    let origin_inside = rays.iter().all(|r| matches!(r, Probe::Optimal { value, .. } if *value > 1e-9));
    let mut points = Vec::new();
    if empty {
        method = GwsMethod::None;
    } else if origin_inside {
        for ((d, task), r) in dirs.iter().zip(&rays) {
            if let Probe::Optimal { value, wrench } = r {
                points.push(point(d, task, *value, wrench));
            }
        }
    } else {
        method = GwsMethod::SupportFunction;
        let basis: Vec<Vector6<f64>> = sub.free.iter().map(|&a| Vector6::ith(a, 1.0)).collect();
        let supports = solve_all(&|solver, problem, d| solver.support(problem, &sub.origin, &basis, d))?;
        for ((d, task), r) in dirs.iter().zip(&supports) {
            match r {
                Probe::Optimal { value, wrench } => points.push(point(d, task, *value, wrench)),
                Probe::Unbounded(_) => unbounded_directions += 1,
                _ => {}
            }
        }
    }
    let solver_failures = rays.iter().filter(|r| matches!(r, Probe::Failure(_))).count();
    Ok(Probed { method, origin_inside, empty, points, unbounded_directions, solver_failures })
}
