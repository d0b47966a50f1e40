//! The [`Solution`] from the solver's optimal `x`: every contact's wrench
//! (variables, held values, a sliding contact's `f_n d`, and the free
//! components recovered by least squares on the full equilibrium), in its
//! frame and in `{b}`, the joint torques and the environment's modes.

use std::time::Instant;

use crate::contact::{Component, Contact, ContactModel};
use crate::problem::GraspProblem;
use crate::solution::{ContactWrench, JointTorques, NoOptimum, Solution};
use nalgebra::Vector6;

use super::assembly::Assembled;
use super::layout::{held_value, Slot};

/// Builds the solution from the optimal `x`, recovering free components.
pub(super) fn recover(problem: &GraspProblem, asm: &Assembled, x: &[f64], iterations: u32, start: Instant) -> Solution {
    let l = &asm.layout;
    let eta = x[0];
    debug_assert_eq!(l.n_task, 1, "recover builds the metric's solution");
    let n_contacts = l.slots.len();
    let mut wrenches = vec![[0.0; 6]; n_contacts];
    let contacts: Vec<&Contact> = problem.fingers.iter().chain(problem.environment.iter()).collect();
    for (ci, s) in l.slots.iter().enumerate() {
        for (k, slot) in s.iter().enumerate() {
            wrenches[ci][k] = match *slot {
                Slot::Var(col) => x[col],
                Slot::Along(col) => asm.sliding[ci][k] * x[col],
                Slot::Held => held_value(contacts[ci], k),
                Slot::Zero | Slot::Free(_) => 0.0,
            };
        }
    }
    if !l.free.is_empty() {
        let mut residual = problem.task.unit_wrench().to_vector() * eta - problem.net_external().to_vector();
        for (ci, w) in wrenches.iter().enumerate() {
            residual -= asm.adjoints[ci] * Vector6::from_column_slice(w);
        }
        let coeffs = asm.span.as_ref().expect("free components have a span").coefficients(&residual);
        for (j, &(ci, k)) in l.free.iter().enumerate() {
            wrenches[ci][k] = coeffs[j];
        }
    }
    let names: Vec<&str> = problem.contacts().map(|(_, _, c)| c.name.as_str()).collect();
    let mut all: Vec<ContactWrench> = wrenches
        .iter()
        .enumerate()
        .map(|(ci, w)| {
            let generalized = Vector6::from_column_slice(w);
            let body = asm.adjoints[ci] * generalized;
            // the support frame's wrench: a helical f_z moves m_z with it
            let wrench_contact = match &contacts[ci].model {
                ContactModel::Fixed(comps) => Component::coupling(comps).map_or(*w, |k| (k * generalized).into()),
                _ => *w,
            };
            ContactWrench { name: names[ci].to_string(), wrench_contact, wrench_body: body.into() }
        })
        .collect();
    let environment = all.split_off(problem.fingers.len());
    let joint_torques = problem
        .manipulators
        .iter()
        .map(|m| JointTorques {
            finger: problem.fingers[m.finger].name.clone(),
            torque_nm: m.joint_torques(&all[m.finger].wrench_contact).iter().copied().collect(),
        })
        .collect();
    Solution::optimal(eta, all, environment, joint_torques, iterations, start.elapsed().as_secs_f64() * 1e6)
}

/// A solution without a point (every status but optimal).
pub(super) fn empty(why: NoOptimum, iterations: u32, start: Instant) -> Solution {
    Solution::not_optimal(why, iterations, start.elapsed().as_secs_f64() * 1e6)
}
