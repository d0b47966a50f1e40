//! The Newton system of one interior-point step at a fixed scaling `W`:
//!
//! ```text
//! [ 0   A^T   G^T  ] [dx]   [bx]
//! [ A    0     0   ] [dy] = [by]
//! [ G    0   -W^2  ] [dz]   [bz]
//! ```
//!
//! factorised through the block structure (a Cholesky factor per block of
//! `H = G^T W^-2 G`, then the reduced system of `p + n_task` rows, by a
//! Cholesky factor of the Schur complement `S` when there is one task column,
//! else by LU) and solved, with an optional step of iterative refinement.

// Dense linear algebra on small fixed-size arrays reads best with index loops.
#![allow(clippy::needless_range_loop)]

use super::dense::{backward, cholesky, forward, lu_factor, lu_solve};
use super::is_positive;
use super::problem::ConeProblem;
use super::scaling::Scaling;
use super::structure::{Structure, D, P, Q};

/// `(L, S^-1 a, a, a^T S^-1 a)`: see `Kkt::schur`.
type SchurFactor = ([[f64; P]; P], [f64; P], [f64; P], f64);

/// The factorised Newton system at one scaling.
pub(super) struct Kkt<const B: usize> {
    /// Cholesky factor `L_b` (lower) of each block of `H`, padded to `B x B`.
    chol: Vec<[[f64; B]; B]>,
    /// `V_b = L_b^-1 A_b^T` of each block (`B x P`, padded).
    v: Vec<[[f64; P]; B]>,
    /// `W_k^-1 G_k` of each cone on its block's columns (`D x B`, padded).
    wg: Vec<[[f64; B]; D]>,
    /// The block of each cone.
    cone_block: Vec<usize>,
    /// LU (with row permutation) of `[[-S, A_e], [A_e^T, 0]]`,
    /// `S = A_r H^-1 A_r^T = sum_b V_b^T V_b`.
    lu: [[f64; Q]; Q],
    perm: [usize; Q],
    q: usize,
    /// With one task column and `S` positive definite, instead of the LU: the
    /// Cholesky factor of `S`, `S^-1 a`, `a` (the task column of `A`) and
    /// `a^T S^-1 a`.
    schur: Option<SchurFactor>,
    /// `A` restricted to each block's columns, transposed (`B x P`, padded).
    at: Vec<[[f64; P]; B]>,
    /// `G` restricted to each cone's rows and its block's columns (`D x B`, padded).
    g: Vec<[[f64; B]; D]>,
    /// Per-block scratch of the solves.
    u: Vec<[f64; B]>,
    /// Row-length scratch of the solves and the refinement step.
    scratch: Scratch,
}

impl<const B: usize> Kkt<B> {
    /// `None` when the sizes exceed `B`, `P`, `D` or `Q`.
    pub(super) fn new(p: &ConeProblem, st: &Structure) -> Option<Self> {
        let (n, n_eq, ne) = (p.n, p.p(), p.n_free);
        if n_eq > P || n_eq + ne > Q || st.blocks.iter().any(|b| b.len() > B) || st.cones.iter().any(|c| c.dim > D) {
            return None;
        }
        let q = n_eq + ne;
        let mut cone_block = vec![0; st.cones.len()];
        for (b, cones) in st.block_cones.iter().enumerate() {
            for &k in cones {
                cone_block[k] = b;
            }
        }
        let at = st
            .blocks
            .iter()
            .map(|cols| {
                let mut m = [[0.0; P]; B];
                for (jj, &c) in cols.iter().enumerate() {
                    for r in 0..n_eq {
                        m[jj][r] = p.a[r * n + c];
                    }
                }
                m
            })
            .collect();
        let g = st
            .cones
            .iter()
            .map(|c| {
                let mut m = [[0.0; B]; D];
                for l in 0..c.dim {
                    for idx in p.g_ptr[c.start + l]..p.g_ptr[c.start + l + 1] {
                        m[l][st.local[p.g_col[idx]]] += p.g_val[idx];
                    }
                }
                m
            })
            .collect();
        Some(Self {
            chol: vec![[[0.0; B]; B]; st.blocks.len()],
            v: vec![[[0.0; P]; B]; st.blocks.len()],
            wg: vec![[[0.0; B]; D]; st.cones.len()],
            cone_block,
            lu: [[0.0; Q]; Q],
            perm: [0; Q],
            q,
            schur: None,
            at,
            g,
            u: vec![[0.0; B]; st.blocks.len()],
            scratch: Scratch::new(n, n_eq, p.m()),
        })
    }

    /// Factorises at `scaling`; false if a block or the reduced system is singular.
    pub(super) fn factor(&mut self, p: &ConeProblem, st: &Structure, scaling: &Scaling) -> bool {
        let (n, n_eq, ne) = (p.n, p.p(), p.n_free);
        let q = self.q;
        let mut s = [[0.0; P]; P];
        for (bi, (cols, cones)) in st.blocks.iter().zip(&st.block_cones).enumerate() {
            let nb = cols.len();
            let mut h = [[0.0; B]; B];
            for i in nb..B {
                h[i][i] = 1.0;
            }
            for &k in cones {
                let c = st.cones[k];
                // W^-1 G_k (D x B), then H += (W^-1 G_k)^T (W^-1 G_k).
                let mut w_inv = [[0.0; D]; D];
                scaling.inverse_matrix(k, &c, &mut w_inv);
                let g = &self.g[k];
                let wg = &mut self.wg[k];
                for i in 0..D {
                    for j in 0..B {
                        let mut acc = 0.0;
                        for l in 0..D {
                            acc += w_inv[i][l] * g[l][j];
                        }
                        wg[i][j] = acc;
                    }
                }
                for i in 0..B {
                    for j in 0..=i {
                        let mut acc = 0.0;
                        for l in 0..D {
                            acc += wg[l][i] * wg[l][j];
                        }
                        h[i][j] += acc;
                    }
                }
            }
            // A block near the end can lose definiteness to rounding (a bound
            // far inside, a cone on its boundary): regularise it slightly; the
            // refinement steps correct the difference.
            let max_diag = (0..nb).fold(0.0_f64, |m, i| m.max(h[i][i].abs()));
            let mut l = h;
            let mut ok = cholesky(&mut l);
            for delta in [1e-13, 1e-10] {
                if ok {
                    break;
                }
                l = h;
                for (i, row) in l.iter_mut().enumerate().take(nb) {
                    row[i] += delta * (1.0 + max_diag);
                }
                ok = cholesky(&mut l);
            }
            if !ok {
                return false;
            }
            // V = L^-1 A_b^T, column by column; S += V^T V.
            let mut v = self.at[bi];
            for r in 0..P {
                let mut col = [0.0; B];
                for i in 0..B {
                    col[i] = v[i][r];
                }
                forward(&l, &mut col);
                for i in 0..B {
                    v[i][r] = col[i];
                }
            }
            for row in &v {
                for r1 in 0..P {
                    for r2 in 0..P {
                        s[r1][r2] += row[r1] * row[r2];
                    }
                }
            }
            self.chol[bi] = l;
            self.v[bi] = v;
        }
        // One task column (the metric): eliminate through a Cholesky factor of
        // S when it has one, dy = S^-1 (a dx_e - r), a^T S^-1 a dx_e = r_e + a^T S^-1 r.
        self.schur = None;
        if ne == 1 {
            let mut l = s;
            for (i, row) in l.iter_mut().enumerate().skip(n_eq) {
                row[i] = 1.0;
            }
            if cholesky(&mut l) {
                let mut z = [0.0; P];
                for (r, zr) in z.iter_mut().enumerate().take(n_eq) {
                    *zr = p.a[r * n];
                }
                let a_e = z;
                forward(&l, &mut z);
                backward(&l, &mut z);
                let t: f64 = a_e.iter().zip(&z).map(|(a, b)| a * b).sum();
                if is_positive(t) && t.is_finite() {
                    self.schur = Some((l, z, a_e, t));
                    return true;
                }
            }
        }
        self.lu = [[0.0; Q]; Q];
        for r1 in 0..n_eq {
            for r2 in 0..n_eq {
                self.lu[r1][r2] = -s[r1][r2];
            }
        }
        for j in 0..ne {
            for r in 0..n_eq {
                self.lu[r][n_eq + j] = p.a[r * n + j];
                self.lu[n_eq + j][r] = p.a[r * n + j];
            }
        }
        lu_factor(&mut self.lu, &mut self.perm, q)
    }

    /// Solves `A^T dy + G^T dz = bx`, `A dx = by`, `G dx - W^2 dz = bz`.
    fn solve(
        &mut self,
        p: &ConeProblem,
        st: &Structure,
        scaling: &Scaling,
        (bx, by, bz): (&[f64], &[f64], &[f64]),
        (dx, dy, dz): (&mut [f64], &mut [f64], &mut [f64]),
    ) {
        let (n_eq, ne, q) = (p.p(), p.n_free, self.q);
        let sc = &mut self.scratch;
        // W dz = W^-1 G dx - W^-1 bz, so H dx + A^T dy = bx + (W^-1 G)^T W^-1 bz =: r1.
        scaling.apply(st, bz, &mut sc.m2, true);
        let u = &mut self.u;
        for (b, cols) in st.blocks.iter().enumerate() {
            u[b] = [0.0; B];
            for (jj, &c) in cols.iter().enumerate() {
                u[b][jj] = bx[c];
            }
        }
        for (k, c) in st.cones.iter().enumerate() {
            let ub = &mut u[self.cone_block[k]];
            let wg = &self.wg[k];
            let mut t = [0.0; D];
            t[..c.dim].copy_from_slice(&sc.m2[c.start..c.start + c.dim]);
            for (l, tl) in t.iter().enumerate() {
                for j in 0..B {
                    ub[j] += wg[l][j] * tl;
                }
            }
        }
        // u_b = L_b^-1 r1_b; the reduced right-hand side by - sum_b V_b^T u_b.
        let mut rhs = [0.0; P];
        rhs[..n_eq].copy_from_slice(by);
        for ((ub, l), v) in u.iter_mut().zip(&self.chol).zip(&self.v) {
            forward(l, ub);
            for (vrow, uj) in v.iter().zip(ub.iter()) {
                for r in 0..P {
                    rhs[r] -= vrow[r] * uj;
                }
            }
        }
        if let Some((l, z, a_e, t)) = &self.schur {
            // [[-S, a], [a^T, 0]] [dy; dx_e] = [rhs; bx_e] through S's factor.
            let mut w = rhs;
            forward(l, &mut w);
            backward(l, &mut w);
            let aw: f64 = a_e.iter().zip(&w).map(|(a, b)| a * b).sum();
            let dxe = (bx[0] + aw) / t;
            dx[0] = dxe;
            for r in 0..n_eq {
                dy[r] = z[r] * dxe - w[r];
            }
        } else {
            let mut q1 = [0.0; Q];
            q1[..n_eq].copy_from_slice(&rhs[..n_eq]);
            q1[n_eq..q].copy_from_slice(&bx[..ne]);
            lu_solve(&self.lu, &self.perm, &mut q1);
            dy.copy_from_slice(&q1[..n_eq]);
            dx[..ne].copy_from_slice(&q1[n_eq..q]);
        }
        let mut dyp = [0.0; P];
        dyp[..n_eq].copy_from_slice(dy);
        // dx_b = L_b^-T (u_b - V_b dy).
        for (b, cols) in st.blocks.iter().enumerate() {
            let (l, v) = (&self.chol[b], &self.v[b]);
            let mut e = u[b];
            for (ej, vrow) in e.iter_mut().zip(v.iter()) {
                for r in 0..P {
                    *ej -= vrow[r] * dyp[r];
                }
            }
            backward(l, &mut e);
            u[b] = e;
            for (jj, &c) in cols.iter().enumerate() {
                dx[c] = e[jj];
            }
        }
        // dz = W^-1 (W^-1 G dx - W^-1 bz).
        for (k, c) in st.cones.iter().enumerate() {
            let xb = &u[self.cone_block[k]];
            let wg = &self.wg[k];
            for l in 0..c.dim {
                let mut acc = 0.0;
                for j in 0..B {
                    acc += wg[l][j] * xb[j];
                }
                sc.m1[c.start + l] = acc - sc.m2[c.start + l];
            }
        }
        scaling.apply(st, &sc.m1, dz, true);
    }

    /// [`Kkt::solve`], followed (when `refine`) by one step of iterative
    /// refinement on the whole system.
    pub(super) fn solve_refined(
        &mut self,
        p: &ConeProblem,
        st: &Structure,
        scaling: &Scaling,
        rhs: (&[f64], &[f64], &[f64]),
        out: (&mut [f64], &mut [f64], &mut [f64]),
        refine: bool,
    ) {
        let (bx, by, bz) = rhs;
        let (dx, dy, dz) = out;
        self.solve(p, st, scaling, rhs, (dx, dy, dz));
        if !refine {
            return;
        }
        // Residuals of the three block rows.
        let mut r = std::mem::take(&mut self.scratch.refine);
        let (ex, rest) = r.split_at_mut(p.n);
        let (ey, rest) = rest.split_at_mut(p.p());
        let (ez, rest) = rest.split_at_mut(p.m());
        let (cx, rest) = rest.split_at_mut(p.n);
        let (cy, cz) = rest.split_at_mut(p.p());
        ex.copy_from_slice(bx);
        for v in dy.iter_mut() {
            *v = -*v;
        }
        for v in dz.iter_mut() {
            *v = -*v;
        }
        p.at_mul_add(dy, ex);
        p.gt_mul_add(dz, ex);
        for v in dy.iter_mut() {
            *v = -*v;
        }
        for v in dz.iter_mut() {
            *v = -*v;
        }
        p.a_mul(dx, ey);
        for (e, b) in ey.iter_mut().zip(by) {
            *e = b - *e;
        }
        p.g_mul(dx, ez);
        let sc = &mut self.scratch;
        scaling.apply2(st, dz, &mut sc.m1, &mut sc.m3, false);
        for ((e, b), w2dz) in ez.iter_mut().zip(bz).zip(&sc.m3) {
            *e = b - *e + w2dz;
        }
        self.solve(p, st, scaling, (ex, ey, ez), (cx, cy, cz));
        for (d, c) in dx.iter_mut().zip(cx.iter()) {
            *d += c;
        }
        for (d, c) in dy.iter_mut().zip(cy.iter()) {
            *d += c;
        }
        for (d, c) in dz.iter_mut().zip(cz.iter()) {
            *d += c;
        }
        self.scratch.refine = r;
    }
}

/// Scratch vectors for the Newton solves (`m` rows each, and the
/// refinement's residuals and corrections).
struct Scratch {
    m1: Vec<f64>,
    m2: Vec<f64>,
    m3: Vec<f64>,
    /// Residuals and corrections of the refinement step.
    refine: Vec<f64>,
}

impl Scratch {
    fn new(n: usize, n_eq: usize, m: usize) -> Self {
        Self { m1: vec![0.0; m], m2: vec![0.0; m], m3: vec![0.0; m], refine: vec![0.0; 2 * (n + n_eq + m)] }
    }
}
