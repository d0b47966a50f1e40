//! Gradients of `eta`: how the metric changes with every datum of the
//! problem, at an optimum, from the solver's own multipliers.
//!
//! [`MetricSolver::solve_with_gradients`] solves as [`MetricSolver::solve`]
//! does and then differentiates the optimal value by the envelope theorem
//! (`formulas`): with respect to each contact's position (in `{b}`), its
//! normal and tangent directions (along the tangent plane of the unit
//! sphere), its friction coefficients (`mu`, each `e`, a torsion cap's
//! `sigma`), its force limits, a `fixed` support's held values and boxes,
//! the external wrench, the task screw (direction, point, pitch) and a
//! manipulator's limits, gravity torques and Jacobian.
//!
//! The envelope theorem needs a unique primal and a unique dual optimum in
//! strict complementarity. `degeneracy` checks all three; where one fails
//! the [`Gradients`] say why ([`Degeneracy`]) and give no number (`None`)
//! for what the failure leaves undetermined: nothing at all when a
//! constraint is weakly active (the derivatives may be one-sided) or the
//! equilibrium's multiplier is not unique; the derivatives through a
//! multiplier that is not unique; the derivatives through the forces of a
//! contact that can change without changing `eta` (position, direction,
//! friction, its manipulator's Jacobian). Two-sided derivatives are given
//! only where they exist.
//!
//! Modes are held (a sliding contact's slip is data in its frame): a mode
//! derived from a motion twist sits on a knife edge (`u . n = 0`) that any
//! displacement off the motion changes, so no derivative exists with the
//! modes derived anew.
//!
//! # Files
//! `report` (the public types), `formulas` (the derivatives), `sliding`
//! (a sliding contact's direction differentiated), `degeneracy` (the
//! checks), `check` (every derivative against central differences of the
//! solver). This file holds the entry point and what a finding withholds.

mod check;
mod degeneracy;
mod formulas;
mod lu;
mod polish;
mod report;
mod sliding;

pub use check::{finite_differences, FdSolve, FiniteDifference};
pub use report::{ContactGradient, Degeneracy, Gradients, ManipulatorGradient, NoGradients, TaskGradient};

use std::time::Instant;

use crate::contact::{Contact, ContactModel};
use crate::contact_mode::ContactMode;
use crate::error::MetricError;
use crate::problem::GraspProblem;
use crate::socp::{KktPoint, MetricSolver, RowTag};
use crate::solution::Solution;

use degeneracy::{classify, uniqueness, ActiveSystem, Finding};
use sliding::sliding_derivatives;

impl MetricSolver {
    /// [`MetricSolver::solve`], and at an optimum the derivatives of `eta`
    /// (see the module doc). A status other than optimal, or an optimum
    /// that clarabel reached at reduced accuracy only, has no gradients:
    /// [`NoGradients`] says which.
    pub fn solve_with_gradients(
        &mut self,
        problem: &GraspProblem,
    ) -> Result<(Solution, Result<Gradients, NoGradients>), MetricError> {
        let (solution, kept) = self.solve_keeping(problem)?;
        let start = Instant::now();
        let gradients = match kept {
            None => Err(NoGradients::NotOptimal(solution.status().kind())),
            Some(mut optimum) => match optimum.kkt() {
                None => Err(NoGradients::ReducedAccuracy),
                Some(mut kkt) => {
                    let mut g = gradients(problem, &mut kkt);
                    g.gradients_us = start.elapsed().as_secs_f64() * 1e6;
                    Ok(g)
                }
            },
        };
        Ok((solution, gradients))
    }
}

/// Below this ratio of the smallest to the largest pivot of the first-order
/// conditions (gradients scaled to unit length) the uniqueness checks run
/// to say what is not unique.
const SUSPECT_PIVOT_RATIO: f64 = 1e-9;

/// What the findings leave undetermined.
#[derive(Default)]
struct Withheld {
    /// Nothing is determined.
    all: bool,
    /// Contacts whose forces are not unique.
    forces: Vec<usize>,
    /// Contacts whose friction multipliers (cone) are not unique.
    cones: Vec<usize>,
    /// Non-negative rows whose multipliers are not unique.
    rows: Vec<RowTag>,
}

fn gradients(problem: &GraspProblem, kkt: &mut KktPoint) -> Gradients {
    let contacts: Vec<&Contact> = problem.fingers.iter().chain(problem.environment.iter()).collect();
    let (reasons, withheld, refined) = findings(problem, &contacts, kkt);
    let wrenches = kkt.wrenches(problem);
    let multipliers = kkt.multipliers();
    let kkt = &multipliers;
    let mut all: Vec<_> = contacts
        .iter()
        .enumerate()
        .map(|(ci, c)| {
            let mut g = formulas::contact(problem, kkt, ci, c, &wrenches[ci]);
            withhold_contact(&mut g, ci, problem, &withheld);
            g
        })
        .collect();
    let environment = all.split_off(problem.fingers.len());
    let manipulators = (0..problem.manipulators.len())
        .map(|mi| {
            let finger = problem.manipulators[mi].finger;
            let mut g = formulas::manipulator(problem, kkt, mi, &wrenches[finger]);
            let rows_bad = withheld.rows.iter().any(|tag| {
                matches!(tag, RowTag::TorqueMax { manipulator, .. } | RowTag::TorqueMin { manipulator, .. } if *manipulator == mi)
            });
            if withheld.all || rows_bad {
                (g.torque_min, g.torque_max, g.gravity_torque, g.jacobian) = (None, None, None, None);
            } else if withheld.forces.contains(&finger) {
                g.jacobian = None;
            }
            g
        })
        .collect();
    let (mut task, external) = formulas::task(problem, kkt);
    if withheld.all {
        task = TaskGradient { direction: None, point: None, pitch: task.pitch.map(|_| None) };
    }
    Gradients {
        degenerate: Degeneracy { reasons },
        fingers: all,
        environment,
        task,
        external_wrench: (!withheld.all).then_some(external),
        manipulators,
        eta_refined: refined.then_some(multipliers.eta),
        gradients_us: 0.0,
    }
}

/// The reasons the optimum is degenerate and what they withhold.
/// The point is refined on its active set (`polish`) when the optimum is
/// non-degenerate.
fn findings(problem: &GraspProblem, contacts: &[&Contact], kkt: &mut KktPoint) -> (Vec<String>, Withheld, bool) {
    let name = |ci: usize| contacts[ci].name.as_str();
    let row_name = |tag: &RowTag| row_name(problem, contacts, tag);
    let mut reasons = Vec::new();
    let mut w = Withheld::default();
    let mut refined = false;
    let p = &kkt.program;
    let found = match classify(p, &kkt.duals.z, &kkt.duals.s) {
        Err(weak) => weak,
        Ok(active) => {
            let duals = (&kkt.duals.y[..], &kkt.duals.z[..], &kkt.duals.s[..]);
            let first = polish::polish(p, &active, &kkt.x, duals, false);
            let (found, point) = match first {
                Ok(point) if point.pivot_ratio > SUSPECT_PIVOT_RATIO => (Vec::new(), Ok(point)),
                // singular, or nearly: say what is not unique, if anything
                first => match uniqueness(&ActiveSystem::new(p, &active, duals.1, duals.2, true)) {
                    found if found.is_empty() => (found, first),
                    found => (found, polish::polish(p, &active, &kkt.x, duals, true)),
                },
            };
            match point {
                Ok(point) => {
                    kkt.x = point.x;
                    (kkt.duals.y, kkt.duals.z, kkt.duals.s) = (point.y, point.z, point.s);
                    refined = true;
                }
                // a degenerate optimum keeps the solver's point for what it determines
                Err(_) if !found.is_empty() => {}
                Err(why) => {
                    reasons.push(why.to_string());
                    w.all = true;
                }
            }
            found
        }
    };
    let (nonneg, cone_contact) = (kkt.row_tags(), kkt.cone_contacts());
    for f in found {
        match f {
            Finding::WeakRow(r) => {
                w.all = true;
                reasons.push(format!(
                    "{} is weakly active (it holds with equality at no cost to eta)",
                    row_name(&nonneg[r])
                ));
            }
            Finding::WeakCone(j, apex) => {
                w.all = true;
                let who = name(cone_contact[j]);
                reasons.push(if apex {
                    format!(
                        "the friction cone of {who} is at its apex with its multiplier on the boundary (weakly active)"
                    )
                } else {
                    format!("the friction cone of {who} is on its boundary with a zero multiplier (weakly active)")
                });
            }
            Finding::DualNotUnique { xi, rows, cones } => {
                w.all |= xi;
                let mut what: Vec<String> = Vec::new();
                if xi {
                    what.push("the equilibrium".into());
                }
                for r in rows {
                    what.push(row_name(&nonneg[r]));
                    w.rows.push(nonneg[r]);
                }
                for j in cones {
                    what.push(format!("the friction cone of {}", name(cone_contact[j])));
                    w.cones.push(cone_contact[j]);
                }
                reasons.push(format!(
                    "the multipliers of {} are not unique (more constraints are active than the optimum needs)",
                    what.join(", ")
                ));
            }
            Finding::PrimalNotUnique { columns } => {
                let mut who: Vec<usize> = columns.iter().filter_map(|&col| kkt.column_contact[col]).collect();
                who.dedup();
                w.all |= columns.iter().any(|&col| kkt.column_contact[col].is_none());
                let names: Vec<&str> = who.iter().map(|&ci| name(ci)).collect();
                reasons.push(format!(
                    "the optimum is not unique: the forces of {} can change without changing eta",
                    names.join(", ")
                ));
                w.forces.extend(who);
                // free components are recovered from the rest: they move too
                w.forces.extend(&kkt.free_contacts);
            }
        }
    }
    if !kkt.redundant_free.is_empty() {
        let names: Vec<&str> = kkt.redundant_free.iter().map(|&ci| name(ci)).collect();
        reasons
            .push(format!("the free components of {} are redundant: their reactions are not unique", names.join(", ")));
        w.forces.extend(&kkt.redundant_free);
    }
    for (ci, c) in contacts.iter().enumerate() {
        if let ContactMode::Sliding { slip } = c.mode {
            if sliding_derivatives(&c.model, &slip).is_some_and(|d| d.at_cap_switch) {
                reasons.push(format!(
                    "the sliding friction of {} is at its torsion cap's switch (its friction derivatives are one-sided)",
                    c.name
                ));
                w.cones.push(ci);
            }
        }
    }
    (reasons, w, refined)
}

/// A non-negative row's constraint, in words.
fn row_name(problem: &GraspProblem, contacts: &[&Contact], tag: &RowTag) -> String {
    let name = |ci: usize| contacts[ci].name.as_str();
    match *tag {
        RowTag::NormalForce { contact } => format!("f_n >= 0 of {}", name(contact)),
        RowTag::BoxMax { contact, component } => {
            format!("the upper bound of {} of {}", crate::COMPONENT_NAMES[component], name(contact))
        }
        RowTag::BoxMin { contact, component } => {
            format!("the lower bound of {} of {}", crate::COMPONENT_NAMES[component], name(contact))
        }
        RowTag::FnMax { contact } => format!("fn_max of {}", name(contact)),
        RowTag::FnMin { contact } => format!("fn_min of {}", name(contact)),
        RowTag::TorsionCap { contact, .. } => format!("the torsion cap of {}", name(contact)),
        RowTag::TorqueMax { manipulator, joint } => format!(
            "torque_max of joint {joint} of the manipulator on {}",
            name(problem.manipulators[manipulator].finger)
        ),
        RowTag::TorqueMin { manipulator, joint } => format!(
            "torque_min of joint {joint} of the manipulator on {}",
            name(problem.manipulators[manipulator].finger)
        ),
    }
}

/// Sets to `None` what `withheld` leaves undetermined for contact `ci`.
fn withhold_contact(g: &mut ContactGradient, ci: usize, problem: &GraspProblem, withheld: &Withheld) {
    let clear = |v: &mut Option<Option<f64>>| {
        if let Some(inner) = v {
            *inner = None;
        }
    };
    let forces = withheld.all || withheld.forces.contains(&ci);
    if forces {
        (g.position, g.normal, g.tangent, g.rotation) = (None, None, None, None);
    }
    let row = |tag: RowTag| withheld.all || withheld.rows.contains(&tag);
    if forces || withheld.cones.contains(&ci) {
        clear(&mut g.mu);
        if let Some(e) = &mut g.e {
            *e = None;
        }
    }
    if forces
        || withheld.cones.contains(&ci)
        || withheld.rows.iter().any(|t| matches!(t, RowTag::TorsionCap { contact, .. } if *contact == ci))
    {
        clear(&mut g.sigma);
    }
    if row(RowTag::FnMax { contact: ci }) {
        clear(&mut g.fn_max);
    }
    if row(RowTag::FnMin { contact: ci }) {
        clear(&mut g.fn_min);
    }
    let manipulator_rows = problem.manipulators.iter().position(|m| m.finger == ci).is_some_and(|mi| {
        withheld.rows.iter().any(|t| matches!(t, RowTag::TorqueMax { manipulator, .. } | RowTag::TorqueMin { manipulator, .. } if *manipulator == mi))
    });
    if withheld.all || manipulator_rows {
        for v in g.held.values_mut() {
            *v = None;
        }
    }
    if let ContactModel::Fixed(_) = problem.contacts().nth(ci).map(|(_, _, c)| &c.model).expect("contact ci") {
        for (name, v) in &mut g.bounds {
            let k = crate::COMPONENT_NAMES.iter().position(|n| n == name).expect("a component name");
            if row(RowTag::BoxMax { contact: ci, component: k }) || row(RowTag::BoxMin { contact: ci, component: k }) {
                *v = None;
            }
        }
    }
}
