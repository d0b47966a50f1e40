//! The SOCP of SPEC section 3, assembled for the dense interior-point method
//! of [`crate::ipm`] and for clarabel.
//!
//! # Formulation handed to the solver
//! Variables are `eta` followed by the *active* components of every contact:
//! `sfce` gives `(f_t, f_o, f_n, m_n)`, `pcwf` `(f_t, f_o, f_n)`,
//! `frictionless` `f_n`, and a `fixed` support one variable per boxed
//! component. Components held at a value are constants (they move to the
//! right-hand side). Free components of `fixed` supports that no other
//! constraint touches are eliminated: the equilibrium
//! `G_c f_c + G_e f_e + f_ext = eta w_S` is projected onto the orthogonal
//! complement of the span `F` of their columns, so a hinge with five free
//! components leaves one equality row. After the solve, the free components
//! are recovered by least squares on the full six rows.
//!
//! Rows: the projected equilibrium (zero cone), then the non-negative rows
//! (normal-force bounds, boxes, frictionless `f_n >= 0`, joint torques), then
//! one second-order cone per frictional contact.
//!
//! # Solvers
//! The dense method of [`crate::ipm`] runs first (unless
//! `MetricSettings::dense_ipm` is off); its answer is taken only with its
//! optimality certificate. Whatever it declines goes to clarabel, which
//! decides every non-optimal outcome.
//!
//! # Outcomes
//! The solve does not fail on a well-formed problem: the outcome is a
//! [`MetricStatus`]. Clarabel's reduced-accuracy and slow-progress statuses
//! are never passed through as a value: a phase-one problem (minimise the
//! equilibrium residual over admissible forces and any `eta`) decides whether
//! the grasp can hold the object at all, and only a feasible problem on which
//! the solver still fails is a `solver_failure`.
//!
//! # Structure reuse
//! [`MetricSolver`] keeps the clarabel solver of the last problem. When the
//! next problem has the same structure (same contacts, models, bounded
//! components and projected row count), only the values of `A` and `b` are
//! updated (clarabel's data-update API) and the symbolic factorisation is kept.

mod layout;
mod span;

use std::cell::OnceCell;
use std::time::Instant;

use crate::contact::{Component, Contact, ContactModel};
use crate::error::MetricError;
use crate::ipm::{self, DenseOutcome};
use crate::problem::GraspProblem;
use crate::screw::wrench_adjoint;
use crate::settings::MetricSettings;
use crate::solution::{ContactWrench, JointTorques, MetricStatus, Solution, SolverUsed};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSolver, IPSolver, NonnegativeConeT, SecondOrderConeT, SolverStatus};
use nalgebra::{DMatrix, DVector, Matrix6, Vector6};

use layout::{held_value, Layout, Slot};
use span::{free_matrix, FreeSpan};

/// What is maximised: `objective . c` over wrenches `sum_j c_j basis_j`
/// that the grasp can produce. The metric is one basis wrench (the task's
/// unit wrench) with objective 1, so `c_0 = eta`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct TaskSpec {
    pub(crate) basis: Vec<Vector6<f64>>,
    pub(crate) objective: Vec<f64>,
}

impl TaskSpec {
    fn metric(problem: &GraspProblem) -> Self {
        Self { basis: vec![problem.task.unit_wrench().to_vector()], objective: vec![1.0] }
    }
}

/// How one task solve ended.
pub(crate) enum Outcome {
    /// The optimal `x` and the instance it solves.
    Optimal(Vec<f64>, Box<Assembled>),
    Infeasible,
    Unbounded(Vec<String>),
    Failure(String),
}

/// The numbers of one SOCP instance.
pub(crate) struct Assembled {
    layout: Layout,
    /// Adjoint of every contact.
    adjoints: Vec<Matrix6<f64>>,
    /// `-f_ext - sum of held components`, in `{b}`, unprojected.
    rhs_body: Vector6<f64>,
    /// Objective weights of the task columns.
    objective: Vec<f64>,
    /// The eliminated free components' span, if any.
    span: Option<FreeSpan>,
    /// `A` as triplets (what the dense method reads) and, built on first use
    /// (only when clarabel runs), as a CSC matrix.
    triplets: Triplets,
    n_rows: usize,
    csc: OnceCell<CscMatrix<f64>>,
    b: Vec<f64>,
}

impl Assembled {
    /// `A` for clarabel.
    fn a(&self) -> &CscMatrix<f64> {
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

fn assemble(
    problem: &GraspProblem,
    settings: &MetricSettings,
    task: &TaskSpec,
    span_cache: &mut Option<FreeSpan>,
) -> Result<Assembled, Unbounded> {
    let mut layout = Layout::new(problem, task.basis.len());
    let contacts: Vec<&Contact> = problem.fingers.iter().chain(problem.environment.iter()).collect();
    let adjoints: Vec<Matrix6<f64>> = contacts.iter().map(|c| wrench_adjoint(&c.body_from_contact)).collect();
    // The direction the pre-check tests against the free span: the metric's
    // unit wrench, or the objective's combination of the basis.
    let unit: Vector6<f64> = task.basis.iter().zip(&task.objective).map(|(b, d)| b * *d).sum();

    // Projection onto the complement of the free components' span.
    let span = if layout.free.is_empty() {
        None
    } else {
        let f = free_matrix(&layout, &adjoints);
        let span = match span_cache.take() {
            Some(cached) if cached.f == f => cached,
            _ => FreeSpan::new(f, settings.rank_tolerance),
        };
        // The task along the free span: unbounded, name the supports.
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
        Some(span)
    };
    let projection = span.as_ref().map_or_else(|| DMatrix::identity(6, 6), |s| s.projection.clone());
    layout.n_eq = projection.nrows();

    let mut rhs_body = -problem.external.to_vector();
    for (ci, s) in layout.slots.iter().enumerate() {
        for (k, slot) in s.iter().enumerate() {
            if *slot == Slot::Held {
                rhs_body -= adjoints[ci].column(k) * held_value(contacts[ci], k);
            }
        }
    }

    let n_rows = layout.n_rows();
    let capacity = layout.n_eq * layout.n_vars + 2 * n_rows;
    let mut t = Triplets {
        rows: Vec::with_capacity(capacity),
        cols: Vec::with_capacity(capacity),
        vals: Vec::with_capacity(capacity),
    };
    let mut b = vec![0.0; n_rows];
    let n_eq = layout.n_eq;
    // Equilibrium rows: P (G x - sum_j basis_j c_j) = P rhs.
    for (j, basis) in task.basis.iter().enumerate() {
        let pb = &projection * DVector::from_column_slice(basis.as_slice());
        for r in 0..n_eq {
            t.push(r, j, -pb[r]);
        }
    }
    for (ci, s) in layout.slots.iter().enumerate() {
        // One product per contact: P G_i (n_eq x 6); without free components P = I.
        let pg: DMatrix<f64> = match &span {
            Some(sp) => &sp.projection * DMatrix::from_column_slice(6, 6, adjoints[ci].as_slice()),
            None => DMatrix::from_column_slice(6, 6, adjoints[ci].as_slice()),
        };
        for (k, slot) in s.iter().enumerate() {
            if let Slot::Var(col) = slot {
                for r in 0..n_eq {
                    t.push(r, *col, pg[(r, k)]);
                }
            }
        }
    }
    let prhs = &projection * DVector::from_column_slice(rhs_body.as_slice());
    b[..n_eq].copy_from_slice(prhs.as_slice());

    // Non-negative rows: s = b - A x >= 0.
    let mut row = n_eq;
    let mut nonneg = |t: &mut Triplets, b: &mut [f64], col: usize, a: f64, rhs: f64| {
        t.push(row, col, a);
        b[row] = rhs;
        row += 1;
    };
    for (ci, c) in contacts.iter().enumerate() {
        let s = &layout.slots[ci];
        let fn_col = match s[2] {
            Slot::Var(col) => Some(col),
            _ => None,
        };
        if let ContactModel::Frictionless = c.model {
            nonneg(&mut t, &mut b, fn_col.expect("frictionless f_n is a variable"), -1.0, 0.0);
        }
        if let ContactModel::Fixed(components) = &c.model {
            for (k, comp) in components.iter().enumerate() {
                if let (Component::Boxed { min, max }, Slot::Var(col)) = (comp, s[k]) {
                    if max.is_finite() {
                        nonneg(&mut t, &mut b, col, 1.0, *max);
                    }
                    if min.is_finite() {
                        nonneg(&mut t, &mut b, col, -1.0, -*min);
                    }
                }
            }
        }
        if let Some(max) = c.fn_max_n {
            nonneg(&mut t, &mut b, fn_col.expect("bounded f_n is a variable"), 1.0, max);
        }
        if let Some(min) = c.fn_min_n {
            nonneg(&mut t, &mut b, fn_col.expect("bounded f_n is a variable"), -1.0, -min);
        }
    }
    // Joint torques: tau_min <= J^T f + g <= tau_max.
    for m in &problem.manipulators {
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
                        t.push(row, *col, sign * m.jacobian[(k, q)]);
                    }
                }
                b[row] = sign * (bound - held);
                row += 1;
            }
        }
    }
    debug_assert_eq!(row, n_eq + layout.n_nonneg);
    // Second-order cones: (mu f_n, f_t / e_t, f_o / e_o [, m_n / e_n]).
    for (ci, c) in contacts.iter().enumerate() {
        let s = &layout.slots[ci];
        let (fr, comps): (_, &[usize]) = match &c.model {
            ContactModel::Sfce(fr) => (fr, &[0, 1, 5]),
            ContactModel::Pcwf(fr) => (fr, &[0, 1]),
            _ => continue,
        };
        let col = |k: usize| match s[k] {
            Slot::Var(col) => col,
            _ => unreachable!("frictional components are variables"),
        };
        t.push(row, col(2), -fr.mu);
        row += 1;
        for &k in comps {
            let e = match k {
                0 => fr.e_t,
                1 => fr.e_o,
                _ => fr.e_n_m,
            };
            t.push(row, col(k), -1.0 / e);
            row += 1;
        }
    }
    debug_assert_eq!(row, n_rows);
    Ok(Assembled {
        layout,
        adjoints,
        rhs_body,
        objective: task.objective.clone(),
        span,
        triplets: t,
        n_rows,
        csc: OnceCell::new(),
        b,
    })
}

/// A task along the span of free support components.
struct Unbounded {
    supports: Vec<String>,
}

/// Solves the metric SOCP, reusing the solver's structure between calls with
/// equal structure (see the module documentation).
pub struct MetricSolver {
    settings: MetricSettings,
    span: Option<FreeSpan>,
    cached: Option<(Layout, DefaultSolver<f64>)>,
    reuse: bool,
}

impl MetricSolver {
    /// A solver that reuses structure between calls.
    pub fn new(settings: MetricSettings) -> Result<Self, MetricError> {
        settings.validate()?;
        Ok(Self { settings, span: None, cached: None, reuse: true })
    }

    /// A solver that builds every problem from scratch (for comparisons).
    pub fn without_reuse(settings: MetricSettings) -> Result<Self, MetricError> {
        Ok(Self { reuse: false, ..Self::new(settings)? })
    }

    /// The settings in use.
    #[must_use]
    pub fn settings(&self) -> &MetricSettings {
        &self.settings
    }

    /// Solves one problem. `Err` only for an invalid problem; every solver
    /// outcome is a [`MetricStatus`].
    pub fn solve(&mut self, problem: &GraspProblem) -> Result<Solution, MetricError> {
        problem.validate()?;
        let start = Instant::now();
        let (outcome, iterations, solver) = self.run_task(problem, &TaskSpec::metric(problem))?;
        let mut solution = match outcome {
            Outcome::Optimal(x, asm) => recover(problem, &asm, &x, iterations, start),
            Outcome::Infeasible => empty(MetricStatus::Infeasible, iterations, start),
            Outcome::Unbounded(supports) => empty(MetricStatus::Unbounded { supports }, iterations, start),
            Outcome::Failure(solver_status) => empty(MetricStatus::SolverFailure { solver_status }, iterations, start),
        };
        solution.solver = solver;
        Ok(solution)
    }

    /// Assembles and solves one task, classifying the outcome (see the module
    /// documentation): the outcome, the iterations and the solver that decided
    /// it. The problem must be valid.
    pub(crate) fn run_task(
        &mut self,
        problem: &GraspProblem,
        task: &TaskSpec,
    ) -> Result<(Outcome, u32, SolverUsed), MetricError> {
        let assembled = match assemble(problem, &self.settings, task, &mut self.span) {
            Ok(a) => a,
            Err(Unbounded { supports }) => return Ok((Outcome::Unbounded(supports), 0, SolverUsed::None)),
        };
        self.span.clone_from(&assembled.span);
        let mut declined_after = 0;
        if self.settings.dense_ipm {
            match ipm::solve(&dense_problem(&assembled), self.settings.tolerance, DENSE_MAX_ITER) {
                DenseOutcome::Certified(c) => {
                    return Ok((Outcome::Optimal(c.x, Box::new(assembled)), c.iterations, SolverUsed::DenseIpm))
                }
                // Whatever the reason, clarabel decides; the iterations spent count.
                DenseOutcome::Declined { iterations, .. } => declined_after = iterations,
            }
        }
        let (status, x, mut iterations) = self.run_main(&assembled)?;
        iterations += declined_after;
        let outcome = match status {
            SolverStatus::Solved => Outcome::Optimal(x, Box::new(assembled)),
            SolverStatus::PrimalInfeasible => Outcome::Infeasible,
            SolverStatus::DualInfeasible => Outcome::Unbounded(ray_supports(problem, &assembled.layout, &x)),
            other => {
                // Never pass a slow-progress or reduced-accuracy status through:
                // decide feasibility first.
                let (feasible, it) = phase_one(&assembled, &self.settings)?;
                iterations += it;
                if !feasible {
                    return Ok((Outcome::Infeasible, iterations, SolverUsed::Clarabel));
                }
                let retry = self.settings.clarabel(self.settings.max_iter.max(100) * 4);
                let mut solver = DefaultSolver::new(
                    &zero_p(&assembled),
                    &objective(&assembled),
                    assembled.a(),
                    &assembled.b,
                    &assembled.layout.cones(),
                    retry,
                )?;
                solver.solve();
                iterations += solver.solution.iterations;
                match solver.solution.status {
                    SolverStatus::Solved | SolverStatus::AlmostSolved => {
                        Outcome::Optimal(solver.solution.x.clone(), Box::new(assembled))
                    }
                    SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
                        Outcome::Unbounded(ray_supports(problem, &assembled.layout, &solver.solution.x))
                    }
                    _ => Outcome::Failure(format!("{other:?}")),
                }
            }
        };
        Ok((outcome, iterations, SolverUsed::Clarabel))
    }

    fn run_main(&mut self, asm: &Assembled) -> Result<(SolverStatus, Vec<f64>, u32), MetricError> {
        let reusable = self.reuse && matches!(&self.cached, Some((layout, _)) if *layout == asm.layout);
        if reusable {
            let (_, solver) = self.cached.as_mut().expect("cached solver");
            solver.update_A(asm.a()).map_err(|e| MetricError::Solver(e.to_string()))?;
            solver.update_b(&asm.b).map_err(|e| MetricError::Solver(e.to_string()))?;
            solver.update_q(&objective(asm)).map_err(|e| MetricError::Solver(e.to_string()))?;
            solver.solve();
            let s = &solver.solution;
            return Ok((s.status, s.x.clone(), s.iterations));
        }
        let mut solver = DefaultSolver::new(
            &zero_p(asm),
            &objective(asm),
            asm.a(),
            &asm.b,
            &asm.layout.cones(),
            self.settings.clarabel(self.settings.max_iter),
        )?;
        solver.solve();
        let out = (solver.solution.status, solver.solution.x.clone(), solver.solution.iterations);
        if self.reuse {
            self.cached = Some((asm.layout.clone(), solver));
        }
        Ok(out)
    }
}

/// Solves one problem from scratch with the given settings.
pub fn solve(problem: &GraspProblem, settings: &MetricSettings) -> Result<Solution, MetricError> {
    MetricSolver::without_reuse(settings.clone())?.solve(problem)
}

/// Iterations the dense method gets before the problem goes to clarabel.
const DENSE_MAX_ITER: u32 = 40;

/// The assembled instance as dense matrices for [`ipm::solve`]: the equality
/// rows become `A x = b`, the cone rows `G x + s = h`.
fn dense_problem(asm: &Assembled) -> ipm::ConeProblem {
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

fn zero_p(asm: &Assembled) -> CscMatrix<f64> {
    CscMatrix::zeros((asm.layout.n_vars, asm.layout.n_vars))
}

fn objective(asm: &Assembled) -> Vec<f64> {
    let mut q = vec![0.0; asm.layout.n_vars];
    for (qj, dj) in q.iter_mut().zip(&asm.objective) {
        *qj = -dj;
    }
    q
}

fn empty(status: MetricStatus, iterations: u32, start: Instant) -> Solution {
    Solution {
        status,
        eta: None,
        fingers: Vec::new(),
        environment: Vec::new(),
        joint_torques: Vec::new(),
        solver: SolverUsed::None,
        iterations,
        solve_us: start.elapsed().as_secs_f64() * 1e6,
    }
}

/// Contacts whose variables move along clarabel's certificate of unboundedness.
fn ray_supports(problem: &GraspProblem, layout: &Layout, ray: &[f64]) -> Vec<String> {
    let scale = ray.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let names: Vec<&str> = problem.contacts().map(|(_, _, c)| c.name.as_str()).collect();
    let mut out = Vec::new();
    for (ci, s) in layout.slots.iter().enumerate() {
        let moves = s.iter().any(|slot| matches!(slot, Slot::Var(col) if ray[*col].abs() > 1e-6 * scale));
        if moves {
            out.push(names[ci].to_string());
        }
    }
    out
}

/// Phase one: minimise `||r||` subject to `P (G x - w eta) + r = P rhs` and
/// every cone and bound, with `|eta| <= 1e9`. Returns whether the minimum is
/// within the feasibility tolerance, and the iterations used.
fn phase_one(asm: &Assembled, settings: &MetricSettings) -> Result<(bool, u32), MetricError> {
    let l = &asm.layout;
    let n_eq = l.n_eq;
    let n = l.n_vars + 1 + n_eq; // x, t, r
    let (t_col, r_col) = (l.n_vars, l.n_vars + 1);
    let a_main = asm.a();
    let rows_main = a_main.m;
    let n_task = l.n_task;
    let m = rows_main + 2 * n_task + 1 + n_eq;
    let (mut ri, mut ci, mut vi) = (Vec::new(), Vec::new(), Vec::new());
    for col in 0..a_main.n {
        for idx in a_main.colptr[col]..a_main.colptr[col + 1] {
            ri.push(a_main.rowval[idx]);
            ci.push(col);
            vi.push(a_main.nzval[idx]);
        }
    }
    for r in 0..n_eq {
        ri.push(r);
        ci.push(r_col + r);
        vi.push(1.0);
    }
    let mut b = asm.b.clone();
    // Extra non-negative block after the main rows: |c_j| <= 1e9.
    let big = 1e9;
    for j in 0..n_task {
        ri.extend([rows_main + 2 * j, rows_main + 2 * j + 1]);
        ci.extend([j, j]);
        vi.extend([1.0, -1.0]);
        b.extend([big, big]);
    }
    // SOC (t, r).
    let soc0 = rows_main + 2 * n_task;
    ri.push(soc0);
    ci.push(t_col);
    vi.push(-1.0);
    b.push(0.0);
    for r in 0..n_eq {
        ri.push(soc0 + 1 + r);
        ci.push(r_col + r);
        vi.push(-1.0);
        b.push(0.0);
    }
    let a = CscMatrix::new_from_triplets(m, n, ri, ci, vi);
    let mut cones = l.cones();
    cones.push(NonnegativeConeT(2 * n_task));
    cones.push(SecondOrderConeT(1 + n_eq));
    let mut q = vec![0.0; n];
    q[t_col] = 1.0;
    let mut solver = DefaultSolver::new(
        &CscMatrix::zeros((n, n)),
        &q,
        &a,
        &b,
        &cones,
        settings.clarabel(settings.max_iter.max(100) * 4),
    )?;
    solver.solve();
    let sol = &solver.solution;
    let scale = 1.0 + asm.rhs_body.norm();
    let feasible = match sol.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => sol.x[t_col] <= settings.feasibility_tolerance * scale,
        _ => false,
    };
    Ok((feasible, sol.iterations))
}

/// Builds the solution from the optimal `x`, recovering free components.
fn recover(problem: &GraspProblem, asm: &Assembled, x: &[f64], iterations: u32, start: Instant) -> Solution {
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
                Slot::Held => held_value(contacts[ci], k),
                Slot::Zero | Slot::Free(_) => 0.0,
            };
        }
    }
    if !l.free.is_empty() {
        let mut residual = problem.task.unit_wrench().to_vector() * eta - problem.external.to_vector();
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
            let body = asm.adjoints[ci] * Vector6::from_column_slice(w);
            ContactWrench { name: names[ci].to_string(), wrench_contact: *w, wrench_body: body.into() }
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
    Solution {
        status: MetricStatus::Optimal,
        eta: Some(eta),
        fingers: all,
        environment,
        joint_torques,
        solver: SolverUsed::None,
        iterations,
        solve_us: start.elapsed().as_secs_f64() * 1e6,
    }
}
