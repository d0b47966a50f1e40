//! The structure of one SOCP instance: which wrench components of which
//! contact are variables, held constants, eliminated free components or
//! multiples of a sliding contact's one variable, and how many rows of each
//! cone there are. Two instances with equal layouts have the same sparsity
//! pattern (what [`super::MetricSolver`] reuses).
//!
//! Contact modes (docs/contact-modes.md) are structure: a `sliding` contact has one
//! column (`f_n`, whose wrench is `f_n d` with `d` its sliding direction:
//! data, not structure) and non-negative rows only; a `separating` contact
//! has no column and no row (its force bounds are dropped). A `blocked`
//! contact never reaches the layout (the solve stops before).

use crate::contact::{Component, Contact, ContactModel};
use crate::contact_mode::ContactMode;
use crate::problem::GraspProblem;
use clarabel::solver::{NonnegativeConeT, SecondOrderConeT, SupportedConeT, ZeroConeT};

/// How one wrench component of one contact enters the SOCP.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Slot {
    /// Always zero in this model.
    Zero,
    /// An SOCP variable in this column.
    Var(usize),
    /// Held at the value the contact's model gives (see [`held_value`]); the
    /// value is data, not structure.
    Held,
    /// Eliminated free component: index into the free list.
    Free(usize),
    /// A sliding contact's component: `d_k` times the variable in this
    /// column (`f_n`; `d` is the contact's sliding direction, data).
    Along(usize),
}

impl Slot {
    /// The column of a variable this component is (a multiple of).
    pub(super) fn column(self) -> Option<usize> {
        match self {
            Slot::Var(col) | Slot::Along(col) => Some(col),
            _ => None,
        }
    }
}

/// Which non-negative rows a contact has, beyond what its slots say: equal
/// counts of rows with different owners are different sparsity patterns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct ContactRows {
    /// `f_n >= f_n_min`.
    pub(super) fn_min: bool,
    /// `f_n <= f_n_max`.
    pub(super) fn_max: bool,
    /// The torsion cap `|m_n| <= sigma f_n` (two rows; sticking `sfce` only).
    pub(super) torsion_cap: bool,
}

/// The structure of the SOCP: equal structures share a sparsity pattern.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Layout {
    /// Task columns (1 for the metric: `eta`).
    pub(super) n_task: usize,
    /// Per contact (fingers then environment) and component.
    pub(super) slots: Vec<[Slot; 6]>,
    /// Per contact, its optional non-negative rows.
    pub(super) rows: Vec<ContactRows>,
    /// `(contact, component)` of each eliminated free component.
    pub(super) free: Vec<(usize, usize)>,
    /// Columns: the task columns, then every contact's variables.
    pub(super) n_vars: usize,
    /// Equality rows: 6 until the assembly projects out the free span.
    pub(super) n_eq: usize,
    /// Non-negative rows.
    pub(super) n_nonneg: usize,
    /// The dimension of each second-order cone.
    pub(super) socs: Vec<usize>,
    /// `(finger, finite upper bound per joint, finite lower bound per joint)`
    /// of each manipulator: which torque rows exist, so that two problems
    /// with different bounded joints have different structures.
    manipulators: Vec<(usize, Vec<bool>, Vec<bool>)>,
}

impl Layout {
    /// The layout of `problem` with `n_task` task columns, before the free
    /// span is projected out (`n_eq` is 6).
    pub(super) fn new(problem: &GraspProblem, n_task: usize) -> Self {
        let contacts: Vec<&Contact> = problem.fingers.iter().chain(problem.environment.iter()).collect();
        let with_manipulator: Vec<usize> = problem.manipulators.iter().map(|m| m.finger).collect();
        let mut n_vars = n_task; // eta (or the task coefficients)
        let mut slots = Vec::with_capacity(contacts.len());
        let mut free = Vec::new();
        let mut n_nonneg = 0;
        let mut socs = Vec::new();
        let mut rows = Vec::with_capacity(contacts.len());
        for (ci, c) in contacts.iter().enumerate() {
            let mut s = [Slot::Zero; 6];
            let mut r = ContactRows { fn_min: c.fn_min_n.is_some(), fn_max: c.fn_max_n.is_some(), torsion_cap: false };
            let fn_bounds = usize::from(r.fn_min) + usize::from(r.fn_max);
            let sliding = matches!(c.mode, ContactMode::Sliding { .. });
            if c.mode == ContactMode::Separating {
                // no wrench: no column, no row, the bounds dropped
                slots.push(s);
                rows.push(ContactRows { fn_min: false, fn_max: false, torsion_cap: false });
                continue;
            }
            let mut var = |k: usize, s: &mut [Slot; 6]| {
                s[k] = Slot::Var(n_vars);
                n_vars += 1;
            };
            match &c.model {
                ContactModel::Sfce(_) | ContactModel::Pcwf(_) if sliding => {
                    // one column f_n >= 0: the wrench is f_n d
                    let comps: &[usize] =
                        if matches!(c.model, ContactModel::Sfce(_)) { &[0, 1, 2, 5] } else { &[0, 1, 2] };
                    for &k in comps {
                        s[k] = Slot::Along(n_vars);
                    }
                    n_vars += 1;
                    n_nonneg += 1 + fn_bounds;
                }
                ContactModel::Sfce(fr) => {
                    for k in [0, 1, 2, 5] {
                        var(k, &mut s);
                    }
                    socs.push(4);
                    r.torsion_cap = fr.sigma_m.is_some();
                    n_nonneg += fn_bounds + 2 * usize::from(r.torsion_cap);
                }
                ContactModel::Pcwf(_) => {
                    for k in [0, 1, 2] {
                        var(k, &mut s);
                    }
                    socs.push(3);
                    n_nonneg += fn_bounds;
                }
                ContactModel::Frictionless => {
                    var(2, &mut s);
                    n_nonneg += 1 + fn_bounds;
                }
                ContactModel::Fixed(components) => {
                    let pinned = with_manipulator.contains(&ci);
                    for (k, comp) in components.iter().enumerate() {
                        match *comp {
                            Component::Value(_) => s[k] = Slot::Held,
                            Component::Boxed { min, max } => {
                                var(k, &mut s);
                                n_nonneg += usize::from(min.is_finite()) + usize::from(max.is_finite());
                            }
                            Component::Free | Component::Helical { .. } if pinned || (k == 2 && fn_bounds > 0) => {
                                var(k, &mut s)
                            }
                            Component::Free | Component::Helical { .. } => {
                                s[k] = Slot::Free(free.len());
                                free.push((ci, k));
                            }
                        }
                    }
                    n_nonneg += fn_bounds;
                }
            }
            slots.push(s);
            rows.push(r);
        }
        let manipulators = problem
            .manipulators
            .iter()
            .map(|m| {
                let hi: Vec<bool> = m.torque_max_nm.iter().map(|v| v.is_finite()).collect();
                let lo: Vec<bool> = m.torque_min_nm.iter().map(|v| v.is_finite()).collect();
                n_nonneg += hi.iter().chain(lo.iter()).filter(|b| **b).count();
                (m.finger, hi, lo)
            })
            .collect();
        Self { n_task, slots, rows, free, n_vars, n_eq: 6, n_nonneg, socs, manipulators }
    }

    /// Rows of `A` (equality, non-negative, then cone rows).
    pub(super) fn n_rows(&self) -> usize {
        self.n_eq + self.n_nonneg + self.socs.iter().sum::<usize>()
    }

    /// The cones of the rows, for clarabel.
    pub(super) fn cones(&self) -> Vec<SupportedConeT<f64>> {
        let mut cones = Vec::with_capacity(2 + self.socs.len());
        if self.n_eq > 0 {
            cones.push(ZeroConeT(self.n_eq));
        }
        if self.n_nonneg > 0 {
            cones.push(NonnegativeConeT(self.n_nonneg));
        }
        cones.extend(self.socs.iter().map(|d| SecondOrderConeT(*d)));
        cones
    }
}

/// The value a `fixed` support holds component `k` at.
pub(super) fn held_value(c: &Contact, k: usize) -> f64 {
    match c.model {
        ContactModel::Fixed(comps) => match comps[k] {
            Component::Value(v) => v,
            _ => unreachable!("component {k} of {} is not held", c.name),
        },
        _ => unreachable!("{} is not a fixed support", c.name),
    }
}
