//! The dual point of a solved instance and what it means in the problem's
//! terms (read by the gradients of `eta`, `crate::gradient`).
//!
//! Both solvers solve `min c^T x` subject to `A x = b` (multipliers `y`) and
//! `G x + s = h`, `s` in the cones (multipliers `z`), with `c + A^T y + G^T z
//! = 0` at the optimum. The equality rows are the equilibrium projected off
//! the free support components' span, `P (sum_i G_i f_i - eta w + f_ext) = 0`:
//! its multiplier on the full six rows is `P^T y`, orthogonal to the free
//! columns, and the twist `xi = -P^T y` is what `eta` gains per unit of
//! wrench added to the balance (`w . xi = 1` for the task's unit wrench).

use std::time::Instant;

use clarabel::solver::DefaultSolution;
use nalgebra::{DMatrix, DVector, Vector6};

use crate::ipm::ConeProblem;
use crate::problem::GraspProblem;

use super::assembly::{dense_problem, Assembled};
use super::recovery::recover;
use super::rows::RowTag;

/// The solver's dual point: `y` of the equality rows, `z` and the slacks
/// `s` of the inequality rows (non-negative rows, then the cones), and the
/// dense method's form of the instance when it was built.
pub(crate) struct Duals {
    pub(crate) y: Vec<f64>,
    pub(crate) z: Vec<f64>,
    pub(crate) s: Vec<f64>,
    pub(crate) program: Option<ConeProblem>,
}

impl Duals {
    /// Clarabel's solution: its `z` and `s` hold the equality rows first.
    pub(super) fn of_clarabel(solution: &DefaultSolution<f64>, n_eq: usize) -> Self {
        Self {
            y: solution.z[..n_eq].to_vec(),
            z: solution.z[n_eq..].to_vec(),
            s: solution.s[n_eq..].to_vec(),
            program: None,
        }
    }
}

/// An optimum as a solve found it: the point, the instance, the dual.
pub(crate) struct Optimum {
    pub(crate) x: Vec<f64>,
    pub(crate) asm: Box<Assembled>,
    pub(crate) duals: Option<Box<Duals>>,
}

/// The dual of one second-order cone and the contact it belongs to.
#[derive(Clone, Debug)]
pub(crate) struct ConeDual {
    pub(crate) contact: usize,
    /// `z` over the cone's rows `(mu f_n, f_t / e_t, f_o / e_o[, m_n / e_n])`.
    pub(crate) z: Vec<f64>,
}

/// The optimum in the problem's terms: the cone program both solvers
/// solved, a primal-dual point of it (the solver's, or a refined one), and
/// what each row and column belongs to.
pub(crate) struct KktPoint<'a> {
    optimum: &'a Optimum,
    /// The program `min c^T x`, `A x = b`, `G x + s = h`.
    pub(crate) program: ConeProblem,
    /// The point and its dual.
    pub(crate) x: Vec<f64>,
    pub(crate) duals: Duals,
    /// The contact whose variable each column is (`None` for the task columns).
    pub(crate) column_contact: Vec<Option<usize>>,
    /// Contacts with eliminated free components that are not unique (the
    /// free columns are linearly dependent): their recovered wrench is one
    /// of many.
    pub(crate) redundant_free: Vec<usize>,
    /// Contacts with eliminated free components (recovered from everything
    /// else's wrench, so not unique when any force is not).
    pub(crate) free_contacts: Vec<usize>,
}

/// The multipliers at a point, by constraint.
pub(crate) struct Multipliers {
    /// `eta` at the point.
    pub(crate) eta: f64,
    /// `xi = -P^T y`, a twist `[v; omega]` in `{b}`.
    pub(crate) xi: Vector6<f64>,
    /// Every non-negative row: its constraint and its multiplier `z >= 0`.
    pub(crate) nonneg: Vec<(RowTag, f64)>,
    /// Every cone's multiplier.
    pub(crate) cones: Vec<ConeDual>,
}

impl Optimum {
    /// The optimum in the problem's terms (the dual point moves into it);
    /// `None` without a dual point.
    pub(crate) fn kkt(&mut self) -> Option<KktPoint<'_>> {
        let mut duals = *self.duals.take()?;
        let program = duals.program.take().unwrap_or_else(|| dense_problem(&self.asm));
        let this: &Optimum = self;
        let l = &this.asm.layout;
        let mut column_contact = vec![None; l.n_vars];
        for (ci, slots) in l.slots.iter().enumerate() {
            for col in slots.iter().filter_map(|s| s.column()) {
                column_contact[col] = Some(ci);
            }
        }
        Some(KktPoint {
            optimum: this,
            program,
            x: this.x.clone(),
            duals,
            column_contact,
            redundant_free: match &this.asm.span {
                // rank 6 - (rows of P) below the number of free columns: dependent
                Some(s) if 6 - s.projection.nrows() < s.f.ncols() => redundant_free(&s.f, &l.free),
                _ => Vec::new(),
            },
            free_contacts: {
                let mut v: Vec<usize> = l.free.iter().map(|&(ci, _)| ci).collect();
                v.dedup();
                v
            },
        })
    }
}

impl KktPoint<'_> {
    /// The multipliers at the point, by constraint.
    pub(crate) fn multipliers(&self) -> Multipliers {
        let asm = &self.optimum.asm;
        let l = &asm.layout;
        let y = DVector::from_column_slice(&self.duals.y);
        let xi: Vector6<f64> = match &asm.span {
            Some(span) => -Vector6::from_iterator((span.projection.transpose() * &y).iter().copied()),
            None => -Vector6::from_iterator(y.iter().copied()),
        };
        let z = &self.duals.z;
        let n_lp = l.n_nonneg;
        let nonneg = asm.owners.nonneg.iter().copied().zip(z[..n_lp].iter().copied()).collect();
        let mut start = n_lp;
        let cones = asm
            .owners
            .cones
            .iter()
            .zip(&l.socs)
            .map(|(&contact, &dim)| {
                start += dim;
                ConeDual { contact, z: z[start - dim..start].to_vec() }
            })
            .collect();
        Multipliers { eta: self.x[0], xi, nonneg, cones }
    }

    /// Every non-negative row's constraint, in row order.
    pub(crate) fn row_tags(&self) -> &[RowTag] {
        &self.optimum.asm.owners.nonneg
    }

    /// Every cone's contact, in cone order.
    pub(crate) fn cone_contacts(&self) -> &[usize] {
        &self.optimum.asm.owners.cones
    }

    /// Every contact's wrench in its frame at the point (fingers first; free
    /// components recovered as the solution's are).
    pub(crate) fn wrenches(&self, problem: &GraspProblem) -> Vec<[f64; 6]> {
        let s = recover(problem, &self.optimum.asm, &self.x, 0, Instant::now());
        s.fingers.iter().chain(s.environment.iter()).map(|w| w.wrench_contact).collect()
    }
}

/// The contacts whose free columns take part in a linear dependence among
/// the free columns `f` (`6 x k`; `free[j]` is column `j`'s contact and
/// component).
fn redundant_free(f: &DMatrix<f64>, free: &[(usize, usize)]) -> Vec<usize> {
    let k = f.ncols();
    if k == 0 {
        return Vec::new();
    }
    // unit columns, so the rank test does not depend on units (N vs N·m)
    let mut unit = f.clone();
    for mut c in unit.column_iter_mut() {
        let n = c.norm();
        if n > 0.0 {
            c /= n;
        }
    }
    let eig = (unit.transpose() * &unit).symmetric_eigen();
    let mut out = Vec::new();
    for (i, &lambda) in eig.eigenvalues.iter().enumerate() {
        if lambda > 1e-12 {
            continue;
        }
        let v = eig.eigenvectors.column(i);
        for (j, &(ci, _)) in free.iter().enumerate() {
            if v[j].abs() > 1e-6 && !out.contains(&ci) {
                out.push(ci);
            }
        }
    }
    out.sort_unstable();
    out
}
