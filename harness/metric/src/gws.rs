//! The grasp wrench space `W` (the paper's set of every wrench the grasp,
//! the environment and the external wrench can produce together), probed
//! along directions in a subspace of wrench coordinates in `{b}`.
//!
//! Three probes, all on the same SOCP as the metric:
//! - [`MetricSolver::ray`]: the largest `t` with `origin + t d` in `W`
//!   (ray shooting; the boundary point when `origin` is inside `W`);
//! - [`MetricSolver::support`]: the support point of `W` restricted to
//!   `offset + span(basis)` in an objective direction (valid whether or not
//!   the origin is inside);
//! - [`MetricSolver::contains`]: whether a wrench is in `W` (a feasibility solve).
//!
//! Wrench coordinates are indexed `0..6` as `[f_x, f_y, f_z, tau_x, tau_y, tau_z]`.
//!
//! Contact modes apply as in the metric (a sliding contact's friction is
//! fixed against its slip, a separating contact contributes nothing); a
//! problem with a `blocked` contact has no wrench space under its motion and
//! every probe refuses it (an error at the contact's `mode`).

use nalgebra::Vector6;

use crate::contact_mode::ContactMode;
use crate::error::MetricError;
use crate::problem::GraspProblem;
use crate::socp::{blocked_contacts, MetricSolver, Outcome, TaskSpec};

/// Names of the six wrench coordinates, for axes and slices (`fx`, ..., `tz`).
pub const WRENCH_AXES: [&str; 6] = ["fx", "fy", "fz", "tx", "ty", "tz"];

/// The outcome of one probe of the wrench space.
#[derive(Clone, Debug, PartialEq)]
pub enum Probe {
    /// Optimal: the value (`t` for a ray, the support value for a support
    /// probe) and the wrench reached, in `{b}`.
    Optimal {
        /// `t` (ray) or `objective . c` (support).
        value: f64,
        /// The wrench at the optimum.
        wrench: Vector6<f64>,
    },
    /// No wrench of `W` lies on the ray's line or in the affine subspace.
    Empty,
    /// `W` extends without limit in this direction (supports named).
    Unbounded(Vec<String>),
    /// Numerical trouble (clarabel's status).
    Failure(String),
}

impl MetricSolver {
    /// Ray shooting: the largest `t` with `origin + t direction` in `W`.
    /// The problem's task screw is ignored.
    pub fn ray(
        &mut self,
        problem: &GraspProblem,
        origin: &Vector6<f64>,
        direction: &Vector6<f64>,
    ) -> Result<Probe, MetricError> {
        let shifted = shifted(problem, origin)?;
        let task = TaskSpec { basis: vec![*direction], objective: vec![1.0] };
        let (outcome, ..) = self.run_task(&shifted, &task)?;
        Ok(match outcome {
            Outcome::Optimal(x, ..) => Probe::Optimal { value: x[0], wrench: origin + direction * x[0] },
            Outcome::Infeasible => Probe::Empty,
            Outcome::Unbounded(s) => Probe::Unbounded(s),
            Outcome::Failure(s) => Probe::Failure(s),
        })
    }

    /// Support probe: maximises `objective . c` over the wrenches
    /// `offset + sum_j c_j basis_j` in `W`.
    pub fn support(
        &mut self,
        problem: &GraspProblem,
        offset: &Vector6<f64>,
        basis: &[Vector6<f64>],
        objective: &[f64],
    ) -> Result<Probe, MetricError> {
        if basis.len() != objective.len() {
            return Err(MetricError::Settings("support: one objective weight per basis wrench".into()));
        }
        let shifted = shifted(problem, offset)?;
        let task = TaskSpec { basis: basis.to_vec(), objective: objective.to_vec() };
        let (outcome, ..) = self.run_task(&shifted, &task)?;
        Ok(match outcome {
            Outcome::Optimal(x, ..) => {
                let c = &x[..basis.len()];
                let value = c.iter().zip(objective).map(|(a, b)| a * b).sum();
                let wrench = basis.iter().zip(c).fold(*offset, |w, (b, cj)| w + b * *cj);
                Probe::Optimal { value, wrench }
            }
            Outcome::Infeasible => Probe::Empty,
            Outcome::Unbounded(s) => Probe::Unbounded(s),
            Outcome::Failure(s) => Probe::Failure(s),
        })
    }

    /// Whether `wrench` is in `W`: some admissible contact forces produce it.
    pub fn contains(&mut self, problem: &GraspProblem, wrench: &Vector6<f64>) -> Result<bool, MetricError> {
        let shifted = shifted(problem, wrench)?;
        let task = TaskSpec { basis: Vec::new(), objective: Vec::new() };
        let (outcome, ..) = self.run_task(&shifted, &task)?;
        match outcome {
            Outcome::Optimal(..) => Ok(true),
            Outcome::Infeasible => Ok(false),
            Outcome::Unbounded(_) => Ok(true),
            Outcome::Failure(s) => Err(MetricError::Solver(format!("membership test failed: {s}"))),
        }
    }
}

/// The problem with `target` moved into the external wrench: `G f + f_ext =
/// target + ...` becomes `G f + (f_ext - target) = ...`.
fn shifted(problem: &GraspProblem, target: &Vector6<f64>) -> Result<GraspProblem, MetricError> {
    if !target.iter().all(|v| v.is_finite()) {
        return Err(MetricError::Invalid { field: "wrench".into(), message: "must be finite".into() });
    }
    problem.validate()?;
    if let Some(i) = problem.environment.iter().position(|c| c.mode == ContactMode::Blocked) {
        let names = blocked_contacts(problem);
        return Err(MetricError::Invalid {
            field: format!("environment[{i}].mode"),
            message: format!(
                "{names:?} blocked: the task motion drives the object into them, so the wrench space under that \
                 motion is not defined (the metric's status is blocked); probe the sticking model instead"
            ),
        });
    }
    let mut p = problem.clone();
    p.external = crate::Wrench::from_vector(&(problem.net_external().to_vector() - target));
    p.inertial = crate::Wrench::zero();
    Ok(p)
}

/// `n` unit directions spread evenly: `+1, -1` (`dim = 1`), even angles on
/// the circle (`dim = 2`), a Fibonacci sphere (`dim = 3`); empty otherwise.
#[must_use]
pub fn even_directions(dim: usize, n: usize) -> Vec<Vec<f64>> {
    match dim {
        1 => vec![vec![1.0], vec![-1.0]],
        2 => (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                vec![a.cos(), a.sin()]
            })
            .collect(),
        3 => {
            let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
            (0..n)
                .map(|k| {
                    let z = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
                    let r = (1.0 - z * z).max(0.0).sqrt();
                    let phi = golden * k as f64;
                    vec![r * phi.cos(), r * phi.sin(), z]
                })
                .collect()
        }
        _ => Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fibonacci_directions_are_unit_and_balanced() {
        let d = even_directions(3, 500);
        assert_eq!(d.len(), 500);
        let mut mean = [0.0; 3];
        for v in &d {
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            assert!((n - 1.0).abs() < 1e-12);
            for k in 0..3 {
                mean[k] += v[k] / 500.0;
            }
        }
        assert!(mean.iter().all(|m| m.abs() < 1e-2), "{mean:?}");
        assert_eq!(even_directions(2, 8).len(), 8);
    }
}
