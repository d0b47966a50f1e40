//! Phase one: whether the grasp can hold the object at all, decided when
//! clarabel's main solve ends inconclusively (reduced accuracy, slow
//! progress, an iteration limit).

use crate::error::MetricError;
use crate::settings::MetricSettings;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSolver, IPSolver, NonnegativeConeT, SecondOrderConeT, SolverStatus};

use super::assembly::Assembled;

/// Phase one: minimise `||r||` subject to `P (G x - w eta) + r = P rhs` and
/// every cone and bound, with `|eta| <= 1e9`. Returns whether the minimum is
/// within the feasibility tolerance, and the iterations used.
pub(super) fn phase_one(asm: &Assembled, settings: &MetricSettings) -> Result<(bool, u32), MetricError> {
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
