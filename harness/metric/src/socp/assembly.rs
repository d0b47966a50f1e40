//! The numbers of one SOCP instance: the equilibrium rows (projected off the
//! free span), the non-negative rows (force bounds, boxes, `f_n >= 0` of
//! frictionless and sliding contacts, torsion caps, joint torques) and the
//! friction cones of sticking contacts, as clarabel's `A x + s = b` and, for
//! the dense method, as its `A x = b, G x + s = h`. A sliding contact's one
//! column is the combination `G_i d` of its adjoint's columns.

use std::cell::OnceCell;

use crate::contact::{Component, Contact, ContactModel};
use crate::contact_mode::ContactMode;
use crate::ipm;
use crate::modes::sliding_direction;
use crate::problem::GraspProblem;
use crate::screw::wrench_adjoint;
use crate::settings::MetricSettings;
use clarabel::algebra::CscMatrix;
use nalgebra::{DMatrix, DVector, Matrix6, Vector6};

use super::layout::{held_value, ContactRows, Layout, Slot};
use super::rows::{RowOwners, RowTag};
use super::span::{free_matrix, FreeSpan};
use super::TaskSpec;

/// The numbers of one SOCP instance.
pub(crate) struct Assembled {
    pub(super) layout: Layout,
    /// Adjoint of every contact.
    pub(super) adjoints: Vec<Matrix6<f64>>,
    /// Every contact's sliding direction `d` (its wrench is `f_n d`), zero
    /// unless it is sliding.
    pub(super) sliding: Vec<[f64; 6]>,
    /// `-f_ext - sum of held components`, in `{b}`, unprojected.
    pub(super) rhs_body: Vector6<f64>,
    /// Objective weights of the task columns.
    objective: Vec<f64>,
    /// The eliminated free components' span, if any.
    pub(super) span: Option<FreeSpan>,
    /// `A` as triplets (what the dense method reads) and, built on first use
    /// (only when clarabel runs), as a CSC matrix.
    triplets: Triplets,
    n_rows: usize,
    csc: OnceCell<CscMatrix<f64>>,
    /// The right-hand side: `A x + s = b`, `s` in the cones of the layout.
    pub(super) b: Vec<f64>,
    /// Which constraint each non-negative row and cone is.
    pub(super) owners: RowOwners,
}

impl Assembled {
    /// `A` for clarabel.
    pub(super) fn a(&self) -> &CscMatrix<f64> {
        self.csc.get_or_init(|| {
            let t = &self.triplets;
            CscMatrix::new_from_triplets(
                self.n_rows,
                self.layout.n_vars,
                t.rows.clone(),
                t.cols.clone(),
                t.vals.clone(),
            )
        })
    }
}

/// Triplet collector with a fixed, value-independent order.
struct Triplets {
    rows: Vec<usize>,
    cols: Vec<usize>,
    vals: Vec<f64>,
}

impl Triplets {
    fn push(&mut self, row: usize, col: usize, val: f64) {
        self.rows.push(row);
        self.cols.push(col);
        self.vals.push(val);
    }
}

/// `A` and `b` row by row: the next row's index, its entries and right-hand side.
struct Rows {
    t: Triplets,
    b: Vec<f64>,
    row: usize,
    /// The owner of every non-negative row and cone written so far.
    owners: RowOwners,
}

impl Rows {
    /// One row `entries . x + s = rhs` (non-negative or cone), the next.
    fn push(&mut self, entries: &[(usize, f64)], rhs: f64) {
        for &(col, a) in entries {
            self.t.push(self.row, col, a);
        }
        self.b[self.row] = rhs;
        self.row += 1;
    }

    /// A non-negative row, tagged with the constraint it is.
    fn nonneg(&mut self, entries: &[(usize, f64)], rhs: f64, tag: RowTag) {
        self.owners.nonneg.push(tag);
        self.push(entries, rhs);
    }
}

/// Assembles `task` on `problem` (the formulation in the documentation of
/// [`super`]). The free span is taken from `span_cache` when its columns are
/// unchanged (the caller stores the instance's span back). `Err` when the
/// task lies along the free span (unbounded; the supports named), and then
/// the span stays in the cache.
pub(super) fn assemble(
    problem: &GraspProblem,
    settings: &MetricSettings,
    task: &TaskSpec,
    span_cache: &mut Option<FreeSpan>,
) -> Result<Assembled, Unbounded> {
    let mut layout = Layout::new(problem, task.basis.len());
    let contacts: Vec<&Contact> = problem.fingers.iter().chain(problem.environment.iter()).collect();
    let adjoints = contact_adjoints(&contacts);
    let sliding: Vec<[f64; 6]> = contacts
        .iter()
        .map(|c| match c.mode {
            ContactMode::Sliding { slip } if !matches!(c.model, ContactModel::Fixed(_)) => {
                sliding_direction(&c.model, &slip)
            }
            _ => [0.0; 6],
        })
        .collect();
    let span = free_span(&layout, &adjoints, &contacts, task, settings, span_cache)?;
    let projection = span.as_ref().map_or_else(|| DMatrix::identity(6, 6), |s| s.projection.clone());
    layout.n_eq = projection.nrows();

    let mut rhs_body = -problem.net_external().to_vector();
    for (ci, s) in layout.slots.iter().enumerate() {
        for (k, slot) in s.iter().enumerate() {
            if *slot == Slot::Held {
                rhs_body -= adjoints[ci].column(k) * held_value(contacts[ci], k);
            }
        }
    }

    let n_rows = layout.n_rows();
    let capacity = layout.n_eq * layout.n_vars + 2 * n_rows;
    let t = Triplets {
        rows: Vec::with_capacity(capacity),
        cols: Vec::with_capacity(capacity),
        vals: Vec::with_capacity(capacity),
    };
    let mut rows = Rows { t, b: vec![0.0; n_rows], row: 0, owners: RowOwners::default() };
    equilibrium_rows(&mut rows, &layout, task, (&projection, span.as_ref()), &adjoints, &sliding);
    let prhs = &projection * DVector::from_column_slice(rhs_body.as_slice());
    rows.b[..layout.n_eq].copy_from_slice(prhs.as_slice());
    rows.row = layout.n_eq;
    for (ci, c) in contacts.iter().enumerate() {
        contact_rows(&mut rows, ci, c, &layout.slots[ci], layout.rows[ci]);
    }
    joint_torque_rows(&mut rows, problem, &layout);
    debug_assert_eq!(rows.row, layout.n_eq + layout.n_nonneg);
    for (ci, c) in contacts.iter().enumerate() {
        cone_rows(&mut rows, ci, c, &layout.slots[ci]);
    }
    debug_assert_eq!(rows.row, n_rows);
    Ok(Assembled {
        layout,
        adjoints,
        sliding,
        rhs_body,
        objective: task.objective.clone(),
        span,
        triplets: rows.t,
        n_rows,
        csc: OnceCell::new(),
        b: rows.b,
        owners: rows.owners,
    })
}

/// Every contact's adjoint `Ad(body_from_contact)`; a helical support's `f_z`
/// column carries its `m_z` (`Component::coupling`).
fn contact_adjoints(contacts: &[&Contact]) -> Vec<Matrix6<f64>> {
    contacts
        .iter()
        .map(|c| {
            let ad = wrench_adjoint(&c.body_from_contact);
            match &c.model {
                ContactModel::Fixed(comps) => Component::coupling(comps).map_or(ad, |k| ad * k),
                _ => ad,
            }
        })
        .collect()
}

/// The span of the eliminated free components (from `span_cache` when its
/// columns are unchanged), `None` without any; `Err` naming the supports
/// when the task lies along it (the span then stays in the cache).
fn free_span(
    layout: &Layout,
    adjoints: &[Matrix6<f64>],
    contacts: &[&Contact],
    task: &TaskSpec,
    settings: &MetricSettings,
    span_cache: &mut Option<FreeSpan>,
) -> Result<Option<FreeSpan>, Unbounded> {
    if layout.free.is_empty() {
        return Ok(None);
    }
    // The direction tested against the free span: the metric's unit wrench,
    // or the objective's combination of the basis.
    let unit: Vector6<f64> = task.basis.iter().zip(&task.objective).map(|(b, d)| b * *d).sum();
    let f = free_matrix(layout, adjoints);
    let span = match span_cache.take() {
        Some(cached) if cached.f == f => cached,
        _ => FreeSpan::new(f, settings.rank_tolerance),
    };
    let pu = &span.projection * DVector::from_column_slice(unit.as_slice());
    if unit.norm() > 0.0 && pu.norm() <= 1e-9 * unit.norm() {
        let coeffs = span.coefficients(&unit);
        let mut names: Vec<String> = Vec::new();
        for (j, &(ci, _)) in layout.free.iter().enumerate() {
            if coeffs[j].abs() > 1e-9 && !names.contains(&contacts[ci].name) {
                names.push(contacts[ci].name.clone());
            }
        }
        *span_cache = Some(span);
        return Err(Unbounded { supports: names });
    }
    Ok(Some(span))
}

/// The projected equilibrium's entries: `P (G x - sum_j basis_j c_j)`, one
/// product `P G_i` per contact (`G_i` itself without a free span), a
/// sliding contact's one column `P G_i d`.
fn equilibrium_rows(
    rows: &mut Rows,
    layout: &Layout,
    task: &TaskSpec,
    (projection, span): (&DMatrix<f64>, Option<&FreeSpan>),
    adjoints: &[Matrix6<f64>],
    sliding: &[[f64; 6]],
) {
    let n_eq = layout.n_eq;
    let t = &mut rows.t;
    for (j, basis) in task.basis.iter().enumerate() {
        let pb = projection * DVector::from_column_slice(basis.as_slice());
        for r in 0..n_eq {
            t.push(r, j, -pb[r]);
        }
    }
    for (ci, s) in layout.slots.iter().enumerate() {
        // One product per contact: P G_i (n_eq x 6); without free components P = I.
        let pg: DMatrix<f64> = match span {
            Some(sp) => &sp.projection * DMatrix::from_column_slice(6, 6, adjoints[ci].as_slice()),
            None => DMatrix::from_column_slice(6, 6, adjoints[ci].as_slice()),
        };
        let mut along: Option<(usize, DVector<f64>)> = None;
        for (k, slot) in s.iter().enumerate() {
            match *slot {
                Slot::Var(col) => {
                    for r in 0..n_eq {
                        t.push(r, col, pg[(r, k)]);
                    }
                }
                // one column per sliding contact: P G_i d
                Slot::Along(col) => {
                    let (_, sum) = along.get_or_insert_with(|| (col, DVector::zeros(n_eq)));
                    sum.axpy(sliding[ci][k], &pg.column(k), 1.0);
                }
                _ => {}
            }
        }
        if let Some((col, sum)) = along {
            for r in 0..n_eq {
                t.push(r, col, sum[r]);
            }
        }
    }
}

/// One contact's non-negative rows `s = b - A x >= 0`: `f_n >= 0` of a
/// frictionless or sliding contact, a support's boxes, the normal-force
/// bounds, the torsion cap.
fn contact_rows(rows: &mut Rows, ci: usize, c: &Contact, s: &[Slot; 6], owned: ContactRows) {
    let fn_col = s[2].column();
    if matches!(s[2], Slot::Along(_)) || (c.model == ContactModel::Frictionless && fn_col.is_some()) {
        rows.nonneg(&[(fn_col.expect("f_n is a variable"), -1.0)], 0.0, RowTag::NormalForce { contact: ci });
    }
    if let ContactModel::Fixed(components) = &c.model {
        for (k, comp) in components.iter().enumerate() {
            if let (Component::Boxed { min, max }, Slot::Var(col)) = (comp, s[k]) {
                if max.is_finite() {
                    rows.nonneg(&[(col, 1.0)], *max, RowTag::BoxMax { contact: ci, component: k });
                }
                if min.is_finite() {
                    rows.nonneg(&[(col, -1.0)], -*min, RowTag::BoxMin { contact: ci, component: k });
                }
            }
        }
    }
    if let (true, Some(max)) = (owned.fn_max, c.fn_max_n) {
        let col = fn_col.expect("bounded f_n is a variable");
        rows.nonneg(&[(col, 1.0)], max, RowTag::FnMax { contact: ci });
    }
    if let (true, Some(min)) = (owned.fn_min, c.fn_min_n) {
        let col = fn_col.expect("bounded f_n is a variable");
        rows.nonneg(&[(col, -1.0)], -min, RowTag::FnMin { contact: ci });
    }
    if let (true, ContactModel::Sfce(fr), Some(m_col)) = (owned.torsion_cap, &c.model, s[5].column()) {
        // |m_n| <= sigma f_n: sigma f_n - m_n >= 0 and sigma f_n + m_n >= 0
        let sigma = fr.sigma_m.expect("a torsion-cap row has a cap");
        let f_col = fn_col.expect("a sticking sfce f_n is a variable");
        for sign in [1, -1] {
            rows.nonneg(&[(f_col, -sigma), (m_col, f64::from(sign))], 0.0, RowTag::TorsionCap { contact: ci, sign });
        }
    }
}

/// Joint torques: `tau_min <= J^T f + g <= tau_max`, a row per finite bound.
fn joint_torque_rows(rows: &mut Rows, problem: &GraspProblem, layout: &Layout) {
    for (mi, m) in problem.manipulators.iter().enumerate() {
        let s = &layout.slots[m.finger];
        for q in 0..m.joints() {
            let mut held = m.gravity_torque_nm[q];
            for (k, slot) in s.iter().enumerate() {
                if *slot == Slot::Held {
                    held += m.jacobian[(k, q)] * held_value(&problem.fingers[m.finger], k);
                }
            }
            for (sign, bound) in [(1.0, m.torque_max_nm[q]), (-1.0, m.torque_min_nm[q])] {
                if !bound.is_finite() {
                    continue;
                }
                for (k, slot) in s.iter().enumerate() {
                    if let Slot::Var(col) = slot {
                        rows.t.push(rows.row, *col, sign * m.jacobian[(k, q)]);
                    }
                }
                rows.b[rows.row] = sign * (bound - held);
                rows.row += 1;
                rows.owners.nonneg.push(if sign > 0.0 {
                    RowTag::TorqueMax { manipulator: mi, joint: q }
                } else {
                    RowTag::TorqueMin { manipulator: mi, joint: q }
                });
            }
        }
    }
}

/// A sticking frictional contact's second-order cone
/// `(mu f_n, f_t / e_t, f_o / e_o [, m_n / e_n])`; nothing for any other.
fn cone_rows(rows: &mut Rows, ci: usize, c: &Contact, s: &[Slot; 6]) {
    let (fr, comps): (_, &[usize]) = match &c.model {
        _ if !matches!(s[2], Slot::Var(_)) => return, // sliding or separating: no cone
        ContactModel::Sfce(fr) => (fr, &[0, 1, 5]),
        ContactModel::Pcwf(fr) => (fr, &[0, 1]),
        _ => return,
    };
    let col = |k: usize| match s[k] {
        Slot::Var(col) => col,
        _ => unreachable!("frictional components are variables"),
    };
    rows.owners.cones.push(ci);
    rows.push(&[(col(2), -fr.mu)], 0.0);
    for &k in comps {
        let e = match k {
            0 => fr.e_t,
            1 => fr.e_o,
            _ => fr.e_n_m,
        };
        rows.push(&[(col(k), -1.0 / e)], 0.0);
    }
}

/// A task along the span of free support components.
pub(super) struct Unbounded {
    pub(super) supports: Vec<String>,
}

/// The assembled instance as dense matrices for [`ipm::solve`]: the equality
/// rows become `A x = b`, the cone rows `G x + s = h`.
pub(super) fn dense_problem(asm: &Assembled) -> ipm::ConeProblem {
    let l = &asm.layout;
    let (n_eq, n) = (l.n_eq, l.n_vars);
    let m = asm.n_rows - n_eq;
    let t = &asm.triplets;
    let mut a = vec![0.0; n_eq * n];
    // G by rows: count, then fill (duplicates stay separate entries; they add up).
    let mut ptr = vec![0; m + 1];
    for (&r, &v) in t.rows.iter().zip(&t.vals) {
        if r >= n_eq && v != 0.0 {
            ptr[r - n_eq + 1] += 1;
        }
    }
    for r in 0..m {
        ptr[r + 1] += ptr[r];
    }
    let mut next = ptr.clone();
    let (mut cols, mut vals) = (vec![0; ptr[m]], vec![0.0; ptr[m]]);
    for ((&r, &c), &v) in t.rows.iter().zip(&t.cols).zip(&t.vals) {
        if r < n_eq {
            a[r * n + c] += v;
        } else if v != 0.0 {
            let k = next[r - n_eq];
            cols[k] = c;
            vals[k] = v;
            next[r - n_eq] += 1;
        }
    }
    ipm::ConeProblem {
        n,
        c: objective(asm),
        a,
        b: asm.b[..n_eq].to_vec(),
        g_ptr: ptr,
        g_col: cols,
        g_val: vals,
        h: asm.b[n_eq..].to_vec(),
        n_lp: l.n_nonneg,
        socs: l.socs.clone(),
        n_free: l.n_task,
    }
}

/// The zero quadratic term, for clarabel.
pub(super) fn zero_p(asm: &Assembled) -> CscMatrix<f64> {
    CscMatrix::zeros((asm.layout.n_vars, asm.layout.n_vars))
}

/// The linear objective, for clarabel and the dense method: the task
/// columns' weights negated (both minimise).
pub(super) fn objective(asm: &Assembled) -> Vec<f64> {
    let mut q = vec![0.0; asm.layout.n_vars];
    for (qj, dj) in q.iter_mut().zip(&asm.objective) {
        *qj = -dj;
    }
    q
}
