//! A small dense primal-dual interior-point method for the metric's SOCP,
//! tried before clarabel.
//!
//! The metric's problems are tiny (a door handle has 9 variables, a cuboid
//! 15) and clarabel spends most of a solve on per-iteration bookkeeping and a
//! sparse factorisation of a 20-40 row KKT system. This solver uses the
//! structure the assembly produces instead:
//!
//! - the task columns (`eta`) appear only in the equality rows and the
//!   objective;
//! - every other column appears in the rows of one contact only (its cone,
//!   its bounds, its joint torques), so `H = G^T W^-2 G` is block diagonal,
//!   one small block per contact, and the Newton system reduces to a dense
//!   system of `p + n_task` rows, `p` being the (projected) equality rows.
//!
//! It is Mehrotra's predictor-corrector with Nesterov-Todd scaling, started as
//! CVXOPT's `conelp` starts (least-squares points shifted into the cone), with
//! one step of iterative refinement of the combined direction once the
//! relative gap is below [`REFINE_BELOW`], and without a homogeneous
//! embedding: it cannot certify infeasibility or unboundedness. So it is only
//! trusted with a certificate: it returns a point only when the
//! primal residual, the dual residual and the duality gap are all within the
//! tolerance, with `s` and `z` strictly inside their cones. Anything else (a
//! structure it does not handle, no convergence, a singular system) returns
//! `None`, and the caller hands the same problem to clarabel, which decides
//! every other outcome.

// Dense linear algebra on small fixed-size arrays reads best with index loops.
#![allow(clippy::needless_range_loop)]

/// The problem `min c^T x  s.t.  A x = b,  G x + s = h,  s in K`, where `K` is
/// `n_lp` non-negative rows followed by second-order cones of the given
/// dimensions (first entry the bound: `s_0 >= ||s_1..||`).
pub(crate) struct ConeProblem {
    pub(crate) n: usize,
    pub(crate) c: Vec<f64>,
    /// `A`, `p x n`, row-major.
    pub(crate) a: Vec<f64>,
    pub(crate) b: Vec<f64>,
    /// `G` by rows: `g_ptr[r]..g_ptr[r + 1]` index `g_col` and `g_val`.
    pub(crate) g_ptr: Vec<usize>,
    pub(crate) g_col: Vec<usize>,
    pub(crate) g_val: Vec<f64>,
    pub(crate) h: Vec<f64>,
    pub(crate) n_lp: usize,
    pub(crate) socs: Vec<usize>,
    /// The leading columns that appear in no cone row (the task columns).
    /// Any other column without a cone row makes the problem unsupported.
    pub(crate) n_free: usize,
}

impl ConeProblem {
    fn p(&self) -> usize {
        self.b.len()
    }

    fn m(&self) -> usize {
        self.h.len()
    }

    /// `out = G v`.
    fn g_mul(&self, v: &[f64], out: &mut [f64]) {
        for (r, o) in out.iter_mut().enumerate() {
            *o = (self.g_ptr[r]..self.g_ptr[r + 1]).map(|k| self.g_val[k] * v[self.g_col[k]]).sum();
        }
    }

    /// `out += G^T v`.
    fn gt_mul_add(&self, v: &[f64], out: &mut [f64]) {
        for (r, vr) in v.iter().enumerate() {
            for k in self.g_ptr[r]..self.g_ptr[r + 1] {
                out[self.g_col[k]] += self.g_val[k] * vr;
            }
        }
    }

    /// `out = A v`.
    fn a_mul(&self, v: &[f64], out: &mut [f64]) {
        let n = self.n;
        for (r, o) in out.iter_mut().enumerate() {
            *o = self.a[r * n..(r + 1) * n].iter().zip(v).map(|(a, x)| a * x).sum();
        }
    }

    /// `out += A^T v`.
    fn at_mul_add(&self, v: &[f64], out: &mut [f64]) {
        let n = self.n;
        for (r, vr) in v.iter().enumerate() {
            for (o, a) in out.iter_mut().zip(&self.a[r * n..(r + 1) * n]) {
                *o += a * vr;
            }
        }
    }
}

/// An optimal primal point with its certificate checked.
pub(crate) struct Certified {
    pub(crate) x: Vec<f64>,
    pub(crate) iterations: u32,
}

/// One cone of `K`: its first row and dimension; each LP row is a cone of
/// dimension 1 with `soc == false`.
#[derive(Clone, Copy)]
struct Cone {
    start: usize,
    dim: usize,
    soc: bool,
}

/// The block structure of `H`.
struct Structure {
    cones: Vec<Cone>,
    /// Columns of each block, and the cones that touch it.
    blocks: Vec<Vec<usize>>,
    block_cones: Vec<Vec<usize>>,
    /// Position of each column in its block.
    local: Vec<usize>,
}

impl Structure {
    fn new(p: &ConeProblem) -> Option<Self> {
        let n = p.n;
        let mut cones = Vec::with_capacity(p.n_lp + p.socs.len());
        for r in 0..p.n_lp {
            cones.push(Cone { start: r, dim: 1, soc: false });
        }
        let mut start = p.n_lp;
        for &d in &p.socs {
            cones.push(Cone { start, dim: d, soc: true });
            start += d;
        }
        if start != p.m() || p.p() == 0 || p.a.len() != p.p() * n || p.n_free > n {
            return None;
        }
        // Union-find over columns: the columns of one cone's rows share a block.
        fn root(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        let mut parent: Vec<usize> = (0..n).collect();
        let mut used = vec![false; n];
        let mut first_col = vec![usize::MAX; cones.len()];
        for (k, cone) in cones.iter().enumerate() {
            for r in cone.start..cone.start + cone.dim {
                for idx in p.g_ptr[r]..p.g_ptr[r + 1] {
                    let col = p.g_col[idx];
                    used[col] = true;
                    if first_col[k] == usize::MAX {
                        first_col[k] = col;
                    } else {
                        let (ra, rb) = (root(&mut parent, first_col[k]), root(&mut parent, col));
                        parent[ra] = rb;
                    }
                }
            }
        }
        // The free columns must be exactly the leading task columns.
        if (0..n).any(|col| used[col] == (col < p.n_free)) {
            return None;
        }
        let mut block_of_root = vec![usize::MAX; n];
        let mut blocks: Vec<Vec<usize>> = Vec::new();
        let mut local = vec![0; n];
        for (col, local_col) in local.iter_mut().enumerate().skip(p.n_free) {
            let r = root(&mut parent, col);
            if block_of_root[r] == usize::MAX {
                block_of_root[r] = blocks.len();
                blocks.push(Vec::new());
            }
            *local_col = blocks[block_of_root[r]].len();
            blocks[block_of_root[r]].push(col);
        }
        let mut block_cones = vec![Vec::new(); blocks.len()];
        for (k, &col) in first_col.iter().enumerate() {
            if col == usize::MAX {
                return None; // a cone row without a variable: leave it to clarabel
            }
            let r = root(&mut parent, col);
            block_cones[block_of_root[r]].push(k);
        }
        Some(Self { cones, blocks, block_cones, local })
    }
}

/// The Nesterov-Todd scaling of every cone. For an LP row `W = w`; for a
/// second-order cone `W = eta [[wb_0, wb_1^T], [wb_1, I + wb_1 wb_1^T / (1 + wb_0)]]`
/// and `W^-1 = (1 / eta) [[wb_0, -wb_1^T], [-wb_1, I + wb_1 wb_1^T / (1 + wb_0)]]`
/// (CVXOPT's notation), applied in `O(dim)` without forming the matrices.
struct Scaling {
    /// `w` of each LP row, `wb` of each cone's rows.
    wb: Vec<f64>,
    /// `eta` of each cone (1 for LP rows).
    eta: Vec<f64>,
}

impl Scaling {
    fn identity(st: &Structure, m: usize) -> Self {
        let mut wb = vec![0.0; m];
        for c in &st.cones {
            wb[c.start] = 1.0;
        }
        Self { wb, eta: vec![1.0; st.cones.len()] }
    }

    /// At `(s, z)`, both strictly inside the cone; false if they are not.
    fn update(&mut self, st: &Structure, s: &[f64], z: &[f64]) -> bool {
        for (k, c) in st.cones.iter().enumerate() {
            let (a, d) = (c.start, c.dim);
            if !c.soc {
                if !(s[a] > 0.0 && z[a] > 0.0) {
                    return false;
                }
                self.wb[a] = (s[a] / z[a]).sqrt();
                continue;
            }
            let (Some(sn), Some(zn)) = (soc_norm(&s[a..a + d]), soc_norm(&z[a..a + d])) else {
                return false;
            };
            let sz: f64 = s[a..a + d].iter().zip(&z[a..a + d]).map(|(p, q)| p * q).sum();
            let gamma = ((1.0 + sz / (sn * zn)) / 2.0).sqrt();
            self.wb[a] = (s[a] / sn + z[a] / zn) / (2.0 * gamma);
            for i in a + 1..a + d {
                self.wb[i] = (s[i] / sn - z[i] / zn) / (2.0 * gamma);
            }
            self.eta[k] = (sn / zn).sqrt();
        }
        true
    }

    /// `out = W v` (or `W^-1 v`) on one cone.
    #[inline]
    fn apply_cone(&self, k: usize, c: &Cone, v: &[f64], out: &mut [f64], inverse: bool) {
        let (a, d) = (c.start, c.dim);
        if !c.soc {
            out[0] = if inverse { v[0] / self.wb[a] } else { v[0] * self.wb[a] };
            return;
        }
        let eta = self.eta[k];
        let wb = &self.wb[a..a + d];
        match d {
            3 => soc_apply::<3>(wb, eta, v, out, inverse),
            4 => soc_apply::<4>(wb, eta, v, out, inverse),
            _ => soc_apply_dyn(wb, eta, v, out, inverse),
        }
    }

    /// `W^-1` of one cone, padded with zeros to `D x D` (symmetric).
    fn inverse_matrix(&self, k: usize, c: &Cone, out: &mut [[f64; D]; D]) {
        let (a, d) = (c.start, c.dim);
        if !c.soc {
            out[0][0] = 1.0 / self.wb[a];
            return;
        }
        let wb = &self.wb[a..a + d];
        let inv_eta = 1.0 / self.eta[k];
        let f = 1.0 / (1.0 + wb[0]);
        out[0][0] = inv_eta * wb[0];
        for i in 1..d {
            out[0][i] = -inv_eta * wb[i];
            out[i][0] = out[0][i];
            for j in 1..d {
                out[i][j] = inv_eta * (f64::from(u8::from(i == j)) + wb[i] * wb[j] * f);
            }
        }
    }

    /// `out = W v` (or `W^-1 v`).
    fn apply(&self, st: &Structure, v: &[f64], out: &mut [f64], inverse: bool) {
        for (k, c) in st.cones.iter().enumerate() {
            let r = c.start..c.start + c.dim;
            self.apply_cone(k, c, &v[r.clone()], &mut out[r], inverse);
        }
    }

    /// `out = W^2 v` (or `W^-2 v`), as two products (`tmp`: scratch).
    fn apply2(&self, st: &Structure, v: &[f64], tmp: &mut [f64], out: &mut [f64], inverse: bool) {
        self.apply(st, v, tmp, inverse);
        self.apply(st, tmp, out, inverse);
    }
}

/// `out = W v` (or `W^-1 v`) on a second-order cone of dimension `N`.
#[inline]
fn soc_apply<const N: usize>(wb: &[f64], eta: f64, v: &[f64], out: &mut [f64], inverse: bool) {
    let (Ok(wb), Ok(v), Ok(out)) =
        (<&[f64; N]>::try_from(wb), <&[f64; N]>::try_from(v), <&mut [f64; N]>::try_from(&mut *out))
    else {
        return soc_apply_dyn(wb, eta, v, out, inverse);
    };
    let mut dot = 0.0;
    for i in 1..N {
        dot += wb[i] * v[i];
    }
    let (scale, sign) = if inverse { (1.0 / eta, -1.0) } else { (eta, 1.0) };
    out[0] = scale * (wb[0] * v[0] + sign * dot);
    let coef = sign * v[0] + dot / (1.0 + wb[0]);
    for i in 1..N {
        out[i] = scale * (v[i] + coef * wb[i]);
    }
}

/// [`soc_apply`] for any dimension.
fn soc_apply_dyn(wb: &[f64], eta: f64, v: &[f64], out: &mut [f64], inverse: bool) {
    let d = wb.len();
    let dot: f64 = wb[1..].iter().zip(&v[1..d]).map(|(w, x)| w * x).sum();
    let (scale, sign) = if inverse { (1.0 / eta, -1.0) } else { (eta, 1.0) };
    out[0] = scale * (wb[0] * v[0] + sign * dot);
    let coef = sign * v[0] + dot / (1.0 + wb[0]);
    for ((o, x), w) in out[1..d].iter_mut().zip(&v[1..d]).zip(&wb[1..]) {
        *o = scale * (x + coef * w);
    }
}

/// `sqrt(u_0^2 - |u_1|^2)` if `u` is strictly inside the cone.
fn soc_norm(u: &[f64]) -> Option<f64> {
    let t = u[0] * u[0] - u[1..].iter().map(|v| v * v).sum::<f64>();
    (u[0] > 0.0 && t > 0.0).then(|| t.sqrt())
}

/// Fixed sizes, so that the inner loops have constant bounds (unrolled, no
/// bounds checks): a block of `H` has at most `B` columns (4 when no contact
/// has more than four variables, as in the paper's problems, else `MAX_B`: a
/// contact has at most six components), the projected equilibrium at most `P`
/// rows, a cone at most `D` rows. Smaller blocks are padded: zeros off the
/// diagonal, ones on it, zero right-hand sides, so the padding never reaches
/// the answer.
const MAX_B: usize = 6;
const P: usize = 6;
const D: usize = 4;

/// `(L, S^-1 a, a, a^T S^-1 a)`: see `Kkt::schur`.
type SchurFactor = ([[f64; P]; P], [f64; P], [f64; P], f64);

/// The factorised Newton system at one scaling.
struct Kkt<const B: usize> {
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
}

impl<const B: usize> Kkt<B> {
    /// `None` when the sizes exceed `B`, `P` or `D`.
    fn new(p: &ConeProblem, st: &Structure) -> Option<Self> {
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
        })
    }

    /// Factorises at `scaling`; false if a block or the reduced system is singular.
    fn factor(&mut self, p: &ConeProblem, st: &Structure, scaling: &Scaling) -> bool {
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
        sc: &mut Scratch,
    ) {
        let (n_eq, ne, q) = (p.p(), p.n_free, self.q);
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
    #[allow(clippy::too_many_arguments)]
    fn solve_refined(
        &mut self,
        p: &ConeProblem,
        st: &Structure,
        scaling: &Scaling,
        rhs: (&[f64], &[f64], &[f64]),
        out: (&mut [f64], &mut [f64], &mut [f64]),
        sc: &mut Scratch,
        refine: bool,
    ) {
        let (bx, by, bz) = rhs;
        let (dx, dy, dz) = out;
        self.solve(p, st, scaling, rhs, (dx, dy, dz), sc);
        if !refine {
            return;
        }
        // Residuals of the three block rows.
        let mut r = std::mem::take(&mut sc.refine);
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
        scaling.apply2(st, dz, &mut sc.m1, &mut sc.m3, false);
        for ((e, b), w2dz) in ez.iter_mut().zip(bz).zip(&sc.m3) {
            *e = b - *e + w2dz;
        }
        self.solve(p, st, scaling, (ex, ey, ez), (cx, cy, cz), sc);
        for (d, c) in dx.iter_mut().zip(cx.iter()) {
            *d += c;
        }
        for (d, c) in dy.iter_mut().zip(cy.iter()) {
            *d += c;
        }
        for (d, c) in dz.iter_mut().zip(cz.iter()) {
            *d += c;
        }
        sc.refine = r;
    }
}

/// Scratch vectors for the Newton solves.
struct Scratch {
    m1: Vec<f64>,
    m2: Vec<f64>,
    m3: Vec<f64>,
    /// Residuals and corrections of the refinement step.
    refine: Vec<f64>,
}

/// In-place Cholesky `H = L L^T` (lower triangle).
fn cholesky<const B: usize>(h: &mut [[f64; B]; B]) -> bool {
    for j in 0..B {
        let mut d = h[j][j];
        for k in 0..j {
            d -= h[j][k] * h[j][k];
        }
        if !is_positive(d) || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        h[j][j] = d;
        for i in j + 1..B {
            let mut v = h[i][j];
            for k in 0..j {
                v -= h[i][k] * h[j][k];
            }
            h[i][j] = v / d;
        }
    }
    true
}

/// Solves `L x = v` in place.
fn forward<const B: usize>(l: &[[f64; B]; B], v: &mut [f64; B]) {
    for i in 0..B {
        let mut acc = v[i];
        for k in 0..i {
            acc -= l[i][k] * v[k];
        }
        v[i] = acc / l[i][i];
    }
}

/// Solves `L^T x = v` in place.
fn backward<const B: usize>(l: &[[f64; B]; B], v: &mut [f64; B]) {
    for i in (0..B).rev() {
        let mut acc = v[i];
        for k in i + 1..B {
            acc -= l[k][i] * v[k];
        }
        v[i] = acc / l[i][i];
    }
}

/// The largest reduced system (`p + n_task`) the dense method takes.
const Q: usize = 8;

/// In-place LU with partial pivoting of the leading `n x n` block, the rest
/// identity padding.
fn lu_factor(a: &mut [[f64; Q]; Q], perm: &mut [usize; Q], n: usize) -> bool {
    let mut scale = f64::MIN_POSITIVE;
    for row in a.iter().take(n) {
        for v in row.iter().take(n) {
            scale = scale.max(v.abs());
        }
    }
    for (i, row) in a.iter_mut().enumerate().skip(n) {
        *row = [0.0; Q];
        row[i] = 1.0;
    }
    for (i, p) in perm.iter_mut().enumerate() {
        *p = i;
    }
    for k in 0..Q {
        let mut piv = k;
        for i in k + 1..Q {
            if a[i][k].abs() > a[piv][k].abs() {
                piv = i;
            }
        }
        if !is_positive(a[piv][k].abs() - 1e-14 * scale) {
            return false;
        }
        if piv != k {
            a.swap(k, piv);
            perm.swap(k, piv);
        }
        let pivot_row = a[k];
        for row in a.iter_mut().skip(k + 1) {
            let f = row[k] / pivot_row[k];
            row[k] = f;
            for j in k + 1..Q {
                row[j] -= f * pivot_row[j];
            }
        }
    }
    true
}

/// Solves with the LU of [`lu_factor`] in place (`v` padded with zeros).
fn lu_solve(lu: &[[f64; Q]; Q], perm: &[usize; Q], v: &mut [f64; Q]) {
    let mut x = [0.0; Q];
    for i in 0..Q {
        x[i] = v[perm[i]];
    }
    for i in 0..Q {
        for k in 0..i {
            x[i] -= lu[i][k] * x[k];
        }
    }
    for i in (0..Q).rev() {
        for k in i + 1..Q {
            x[i] -= lu[i][k] * x[k];
        }
        x[i] /= lu[i][i];
    }
    *v = x;
}

/// `out = u o v` (the Jordan product), cone by cone.
fn jordan(st: &Structure, u: &[f64], v: &[f64], out: &mut [f64]) {
    for c in &st.cones {
        let (a, d) = (c.start, c.dim);
        if !c.soc {
            out[a] = u[a] * v[a];
            continue;
        }
        out[a] = (a..a + d).map(|i| u[i] * v[i]).sum();
        for i in a + 1..a + d {
            out[i] = u[a] * v[i] + v[a] * u[i];
        }
    }
}

/// `r <- lambda \ r`, the `u` with `lambda o u = r`, cone by cone.
fn jordan_div(st: &Structure, lambda: &[f64], r: &mut [f64]) -> bool {
    for c in &st.cones {
        let (a, d) = (c.start, c.dim);
        let l0 = lambda[a];
        if !c.soc {
            r[a] /= l0;
            continue;
        }
        let l1l1: f64 = (a + 1..a + d).map(|i| lambda[i] * lambda[i]).sum();
        let l1r1: f64 = (a + 1..a + d).map(|i| lambda[i] * r[i]).sum();
        let det = l0 * l0 - l1l1;
        if !is_positive(det) {
            return false;
        }
        let u0 = (l0 * r[a] - l1r1) / det;
        r[a] = u0;
        for i in a + 1..a + d {
            r[i] = (r[i] - u0 * lambda[i]) / l0;
        }
    }
    true
}

/// The largest step `alpha` (possibly infinite) with `u + alpha d` in the cone.
fn max_step(st: &Structure, u: &[f64], d: &[f64]) -> f64 {
    let mut alpha = f64::INFINITY;
    for c in &st.cones {
        let a0 = c.start;
        if !c.soc {
            if d[a0] < 0.0 {
                alpha = alpha.min(-u[a0] / d[a0]);
            }
            continue;
        }
        let (ur, dr) = (&u[a0 + 1..a0 + c.dim], &d[a0 + 1..a0 + c.dim]);
        let (mut dd, mut ud, mut uu) = (0.0, 0.0, 0.0);
        for (x, y) in ur.iter().zip(dr) {
            dd += y * y;
            ud += x * y;
            uu += x * x;
        }
        let qa = d[a0] * d[a0] - dd;
        let qb = 2.0 * (u[a0] * d[a0] - ud);
        let qc = (u[a0] * u[a0] - uu).max(0.0);
        if qa >= 0.0 && d[a0] >= 0.0 {
            continue; // d is in the cone: the ray never leaves it
        }
        let disc = qb * qb - 4.0 * qa * qc;
        if disc < 0.0 {
            continue;
        }
        let q = -0.5 * (qb + qb.signum() * disc.sqrt());
        for t in [q / qa, qc / q] {
            if t.is_finite() && t >= 0.0 {
                alpha = alpha.min(t);
            }
        }
    }
    alpha
}

/// Moves `v` strictly inside the cone (CVXOPT's initial shift).
fn shift_into_cone(st: &Structure, v: &mut [f64]) {
    let mut min_eig = f64::INFINITY;
    for c in &st.cones {
        let a = c.start;
        let e = if c.soc { v[a] - (a + 1..a + c.dim).map(|i| v[i] * v[i]).sum::<f64>().sqrt() } else { v[a] };
        min_eig = min_eig.min(e);
    }
    if !min_eig.is_finite() {
        return;
    }
    if min_eig <= 0.0 {
        for c in &st.cones {
            v[c.start] += 1.0 - min_eig;
        }
    }
}

/// `x > 0`, false for NaN.
fn is_positive(x: f64) -> bool {
    x > 0.0
}

fn amax(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |m, x| m.max(x.abs()))
}

fn dot(u: &[f64], v: &[f64]) -> f64 {
    u.iter().zip(v).map(|(a, b)| a * b).sum()
}

/// The relative gap below which the combined direction gets a refinement step.
const REFINE_BELOW: f64 = 1e-6;

/// Solves with at most `max_iter` iterations to the tolerance `tol`
/// (feasibility and gap, as clarabel's `tol_feas` and `tol_gap_*`).
/// `Err` holds the iterations spent before the method declined.
pub(crate) fn solve(p: &ConeProblem, tol: f64, max_iter: u32) -> Result<Certified, u32> {
    let Some(st) = Structure::new(p) else {
        return Err(0);
    };
    let mut spent = 0;
    let certified = match st.blocks.iter().map(Vec::len).max().unwrap_or(0) {
        0..=4 => solve_with::<4>(p, &st, tol, max_iter, &mut spent),
        5..=MAX_B => solve_with::<MAX_B>(p, &st, tol, max_iter, &mut spent),
        _ => None,
    };
    certified.ok_or(spent)
}

fn solve_with<const B: usize>(
    p: &ConeProblem,
    st: &Structure,
    tol: f64,
    max_iter: u32,
    spent: &mut u32,
) -> Option<Certified> {
    let (n, n_eq, m) = (p.n, p.p(), p.m());
    let mut sc =
        Scratch { m1: vec![0.0; m], m2: vec![0.0; m], m3: vec![0.0; m], refine: vec![0.0; 2 * (n + n_eq + m)] };
    let mut scaling = Scaling::identity(st, m);
    let mut kkt = Kkt::<B>::new(p, st)?;
    if !kkt.factor(p, st, &scaling) {
        return None;
    }
    // Every work vector in one allocation.
    let sizes = [n, n_eq, m, m, n, n_eq, m, n, n, n_eq, m, n, n_eq, m, m, n, n_eq, m, m, m, m, m, m, m, m, n, n_eq];
    let mut pool = vec![0.0; sizes.iter().sum()];
    let mut slices: Vec<&mut [f64]> = Vec::with_capacity(sizes.len());
    let mut rest: &mut [f64] = &mut pool;
    for len in sizes {
        let (head, tail) = rest.split_at_mut(len);
        slices.push(head);
        rest = tail;
    }
    let Ok(
        [x, y, s, z, tx, ty, tz, zeros_n, neg_c, zeros_p, zeros_m, r_x, r_y, r_z, lambda, dx, dy, dz, ds, ds_a, dz_a, l_rs, bz, t1, t2, neg_rx, neg_ry],
    ) = <[&mut [f64]; 27]>::try_from(slices)
    else {
        return None;
    };
    // Start: the least-squares points of CVXOPT's conelp, with W = I.
    kkt.solve_refined(p, st, &scaling, (zeros_n, &p.b, &p.h), (x, ty, tz), &mut sc, false);
    for (si, zi) in s.iter_mut().zip(tz.iter()) {
        *si = -zi;
    }
    shift_into_cone(st, s);
    for (nc, c) in neg_c.iter_mut().zip(&p.c) {
        *nc = -c;
    }
    kkt.solve_refined(p, st, &scaling, (neg_c, zeros_p, zeros_m), (tx, y, z), &mut sc, false);
    shift_into_cone(st, z);

    let norm_bh = amax(&p.b).max(amax(&p.h));
    let norm_c = amax(&p.c);
    let degree = st.cones.len() as f64;
    for it in 0..max_iter {
        *spent = it;
        // Residuals: r_x = c + A^T y + G^T z, r_y = A x - b, r_z = G x + s - h.
        r_x.copy_from_slice(&p.c);
        p.at_mul_add(y, r_x);
        p.gt_mul_add(z, r_x);
        p.a_mul(x, r_y);
        for (r, b) in r_y.iter_mut().zip(&p.b) {
            *r -= b;
        }
        p.g_mul(x, r_z);
        for ((r, si), hi) in r_z.iter_mut().zip(s.iter()).zip(&p.h) {
            *r += si - hi;
        }
        let pcost = dot(&p.c, x);
        let dcost = -dot(&p.b, y) - dot(&p.h, z);
        let gap = dot(s, z);
        let primal_ok = amax(r_y).max(amax(r_z)) <= tol * (1.0 + norm_bh + amax(x) + amax(s));
        let dual_ok = amax(r_x) <= tol * (1.0 + norm_c + amax(y) + amax(z));
        let cost_scale = pcost.abs().min(dcost.abs()).max(1.0);
        let gap_ok = (pcost - dcost).abs() <= tol * cost_scale && gap <= tol * cost_scale;
        if primal_ok && dual_ok && gap_ok {
            // The certificate: s and z strictly inside their cones, everything finite.
            let inside = st.cones.iter().all(|c| {
                let r = c.start..c.start + c.dim;
                if c.soc {
                    soc_norm(&s[r.clone()]).is_some() && soc_norm(&z[r]).is_some()
                } else {
                    s[c.start] > 0.0 && z[c.start] > 0.0
                }
            });
            return (inside && x.iter().all(|v| v.is_finite())).then_some(Certified { x: x.to_vec(), iterations: it });
        }
        if !gap.is_finite() || amax(x) > 1e12 || amax(z) > 1e12 {
            return None;
        }
        if !scaling.update(st, s, z) || !kkt.factor(p, st, &scaling) {
            return None;
        }
        scaling.apply(st, z, lambda, false);
        let mu = gap / degree;
        // Refine the combined direction once the iterates near the boundary.
        let refine = gap <= REFINE_BELOW * cost_scale;
        for (d, r) in neg_rx.iter_mut().zip(r_x.iter()) {
            *d = -r;
        }
        for (d, r) in neg_ry.iter_mut().zip(r_y.iter()) {
            *d = -r;
        }

        // Affine direction: r_s = -lambda o lambda, so lambda \ r_s = -lambda,
        // and bz = -r_z - W (lambda \ r_s) = -r_z + s.
        for ((b, r), si) in bz.iter_mut().zip(r_z.iter()).zip(s.iter()) {
            *b = -r + si;
        }
        kkt.solve_refined(p, st, &scaling, (neg_rx, neg_ry, bz), (dx, dy, dz_a), &mut sc, false);
        // ds = W (lambda \ r_s - W dz) = -s - W^2 dz.
        scaling.apply2(st, dz_a, t1, t2, false);
        for ((d, si), w2) in ds_a.iter_mut().zip(s.iter()).zip(t2.iter()) {
            *d = -si - w2;
        }
        let alpha_aff = max_step(st, s, ds_a).min(max_step(st, z, dz_a)).min(1.0);
        let sigma = (1.0 - alpha_aff).powi(3);

        // Combined: r_s = -lambda o lambda - (W^-1 ds_a) o (W dz_a) + sigma mu e.
        scaling.apply(st, ds_a, t1, true);
        scaling.apply(st, dz_a, t2, false);
        jordan(st, t1, t2, l_rs);
        jordan(st, lambda, lambda, t1);
        for (r, ll) in l_rs.iter_mut().zip(t1.iter()) {
            *r = -ll - *r;
        }
        for c in &st.cones {
            l_rs[c.start] += sigma * mu;
        }
        if !jordan_div(st, lambda, l_rs) {
            return None;
        }
        scaling.apply(st, l_rs, t1, false);
        for ((b, r), w) in bz.iter_mut().zip(r_z.iter()).zip(t1.iter()) {
            *b = -r - w;
        }
        kkt.solve_refined(p, st, &scaling, (neg_rx, neg_ry, bz), (dx, dy, dz), &mut sc, refine);
        // ds = W (lambda \ r_s - W dz).
        scaling.apply(st, dz, t1, false);
        for (t, l) in t1.iter_mut().zip(l_rs.iter()) {
            *t = l - *t;
        }
        scaling.apply(st, t1, ds, false);
        let alpha = (0.99 * max_step(st, s, ds).min(max_step(st, z, dz))).min(1.0);
        if !is_positive(alpha - 1e-10) {
            return None;
        }
        for (v, d) in x.iter_mut().zip(dx.iter()) {
            *v += alpha * d;
        }
        for (v, d) in y.iter_mut().zip(dy.iter()) {
            *v += alpha * d;
        }
        for (v, d) in s.iter_mut().zip(ds.iter()) {
            *v += alpha * d;
        }
        for (v, d) in z.iter_mut().zip(dz.iter()) {
            *v += alpha * d;
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One SOC of dimension 4 and one LP row, no variables: just the scaling.
    fn structure() -> Structure {
        Structure {
            cones: vec![Cone { start: 0, dim: 1, soc: false }, Cone { start: 1, dim: 4, soc: true }],
            blocks: Vec::new(),
            block_cones: Vec::new(),
            local: Vec::new(),
        }
    }

    #[test]
    fn nesterov_todd_scaling_maps_z_to_the_same_point_as_s() {
        let st = structure();
        let s = [0.7, 2.0, 0.3, -0.5, 1.1];
        let z = [1.9, 1.5, -0.9, 0.2, 0.4];
        let mut sc = Scaling::identity(&st, 5);
        assert!(sc.update(&st, &s, &z));
        let (mut wz, mut wis) = ([0.0; 5], [0.0; 5]);
        sc.apply(&st, &z, &mut wz, false);
        sc.apply(&st, &s, &mut wis, true);
        for i in 0..5 {
            assert!((wz[i] - wis[i]).abs() < 1e-12, "{wz:?} vs {wis:?}");
        }
        // W W^-1 = I.
        let mut back = [0.0; 5];
        sc.apply(&st, &wz, &mut back, true);
        for i in 0..5 {
            assert!((back[i] - z[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn jordan_division_inverts_the_product() {
        let st = structure();
        let l = [0.5, 2.0, 0.3, -0.5, 1.1];
        let u = [0.2, -1.0, 0.7, 0.1, 0.9];
        let mut r = [0.0; 5];
        jordan(&st, &l, &u, &mut r);
        assert!(jordan_div(&st, &l, &mut r));
        for i in 0..5 {
            assert!((r[i] - u[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn max_step_stops_on_the_boundary() {
        let st = structure();
        let u = [1.0, 2.0, 0.0, 0.0, 0.0];
        let d = [-0.5, -1.0, 1.0, 0.0, 0.0];
        // LP row: alpha <= 2; the cone: (2 - alpha) >= alpha, alpha <= 1.
        assert!((max_step(&st, &u, &d) - 1.0).abs() < 1e-12);
        // Into the cone: never leaves.
        assert_eq!(max_step(&st, &u, &[0.0, 1.0, 0.5, 0.0, 0.0]), f64::INFINITY);
    }
}
