//! The SOCP of docs/metric.md, assembled for the dense interior-point method
//! of [`crate::ipm`] and for clarabel.
//!
//! # Formulation handed to the solver
//! Variables are `eta` followed by the *active* components of every contact:
//! `sfce` gives `(f_t, f_o, f_n, m_n)`, `pcwf` `(f_t, f_o, f_n)`,
//! `frictionless` `f_n`, and a `fixed` support one variable per boxed
//! component. An environment contact's mode (docs/contact-modes.md) changes that: a
//! `sliding` contact is one variable `f_n >= 0` whose column is `G_i d` (`d`
//! the sliding direction of [`crate::sliding_direction`]), a `separating` one
//! has no variable and no row, and a `blocked` one stops the solve before the
//! assembly (status `blocked`). Components held at a value are constants (they move to the
//! right-hand side). Free components of `fixed` supports that no other
//! constraint touches are eliminated: the equilibrium
//! `G_c f_c + G_e f_e + f_ext = eta w_S` is projected onto the orthogonal
//! complement of the span `F` of their columns, so a hinge with five free
//! components leaves one equality row. After the solve, the free components
//! are recovered by least squares on the full six rows.
//!
//! Rows: the projected equilibrium (zero cone), then the non-negative rows
//! (frictionless and sliding `f_n >= 0`, boxes, normal-force bounds, the
//! torsion cap `|m_n| <= sigma f_n` of sticking `sfce` contacts, joint
//! torques), then one second-order cone per sticking frictional contact.
//!
//! # Solvers
//! The dense method of [`crate::ipm`] runs first (unless
//! `MetricSettings::dense_ipm` is off); its answer is taken only with its
//! optimality certificate. Whatever it declines goes to clarabel, which
//! decides every non-optimal outcome.
//!
//! # Outcomes
//! The solve does not fail on a well-formed problem: the outcome is a
//! [`crate::MetricStatus`]. Clarabel's reduced-accuracy and slow-progress statuses
//! are never passed through as a value: a phase-one problem (minimise the
//! equilibrium residual over admissible forces and any `eta`) decides whether
//! the grasp can hold the object at all, and only a feasible problem on which
//! the solver still fails is a `solver_failure`.
//!
//! # Structure reuse
//! [`MetricSolver`] keeps the clarabel solver of the last problem. When the
//! next problem has the same structure (same contacts, models, modes, bounded
//! components, owners of the bound rows and projected row count), only the
//! values of `A` and `b` are updated (clarabel's data-update API) and the
//! symbolic factorisation is kept. A slip direction is data, a mode structure.
//!
//! # Files
//! One concept per file: `layout` (the structure of an instance: which
//! components are variables, held or eliminated, and the row counts),
//! `span` (the free components' span, its projection and pseudo-inverse),
//! `assembly` (the numbers: `A`, `b`, the objective, and the dense method's
//! form of them), `solver` ([`MetricSolver`]: the dense method, then clarabel
//! with its cache, and the classification of outcomes), `phase_one` (the
//! feasibility problem behind an inconclusive status), `recovery` (the
//! [`crate::Solution`] from an optimal point). This file holds what a task
//! is and how its solve ended.

mod assembly;
mod duals;
mod layout;
mod phase_one;
mod recovery;
mod rows;
mod solver;
mod span;

pub(crate) use assembly::Assembled;
pub(crate) use duals::{KktPoint, Multipliers};
pub(crate) use rows::RowTag;
pub(crate) use solver::blocked_contacts;
pub use solver::{solve, MetricSolver};

use crate::problem::GraspProblem;
use nalgebra::Vector6;

/// What is maximised: `objective . c` over wrenches `sum_j c_j basis_j`
/// that the grasp can produce. The metric is one basis wrench (the task's
/// unit wrench) with objective 1, so `c_0 = eta`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct TaskSpec {
    pub(crate) basis: Vec<Vector6<f64>>,
    pub(crate) objective: Vec<f64>,
}

impl TaskSpec {
    /// The metric's task: `eta` along the task screw's unit wrench.
    pub(super) fn metric(problem: &GraspProblem) -> Self {
        Self { basis: vec![problem.task.unit_wrench().to_vector()], objective: vec![1.0] }
    }
}

/// How one task solve ended.
pub(crate) enum Outcome {
    /// The optimal `x`, the instance it solves, and the solver's dual point
    /// (`None` when clarabel reached reduced accuracy only).
    Optimal(Vec<f64>, Box<Assembled>, Option<Box<duals::Duals>>),
    /// No admissible forces hold the object (clarabel's certificate or phase one).
    Infeasible,
    /// The task is unbounded; the supports that carry it.
    Unbounded(Vec<String>),
    /// A feasible problem clarabel could not solve (its status).
    Failure(String),
}
