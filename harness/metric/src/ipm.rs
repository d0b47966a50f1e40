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
//! one step of iterative refinement per Newton solve, and without a
//! homogeneous embedding: it cannot certify infeasibility or unboundedness.
//! So it is only trusted with a certificate: it returns a point only when the
//! primal residual, the dual residual and the duality gap are all within the
//! tolerance, with `s` and `z` strictly inside their cones. Anything else (a
//! structure it does not handle, no convergence, a singular system) returns
//! `None`, and the caller hands the same problem to clarabel, which decides
//! every other outcome.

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
        let wb = &self.wb[a..a + d];
        let (w0, v0) = (wb[0], v[0]);
        let dot: f64 = wb[1..].iter().zip(&v[1..d]).map(|(w, x)| w * x).sum();
        let eta = self.eta[k];
        let (scale, sign) = if inverse { (1.0 / eta, -1.0) } else { (eta, 1.0) };
        out[0] = scale * (w0 * v0 + sign * dot);
        let coef = sign * v0 + dot / (1.0 + w0);
        for ((o, x), w) in out[1..d].iter_mut().zip(&v[1..d]).zip(&wb[1..]) {
            *o = scale * (x + coef * w);
        }
    }

    /// `W^-1` of one cone, row-major `dim x dim` (symmetric).
    fn inverse_matrix(&self, k: usize, c: &Cone, out: &mut [f64]) {
        let (a, d) = (c.start, c.dim);
        if !c.soc {
            out[0] = 1.0 / self.wb[a];
            return;
        }
        let wb = &self.wb[a..a + d];
        let inv_eta = 1.0 / self.eta[k];
        let f = 1.0 / (1.0 + wb[0]);
        out[0] = inv_eta * wb[0];
        for i in 1..d {
            out[i] = -inv_eta * wb[i];
            out[i * d] = out[i];
            for j in 1..d {
                out[i * d + j] = inv_eta * (f64::from(u8::from(i == j)) + wb[i] * wb[j] * f);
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

/// `sqrt(u_0^2 - |u_1|^2)` if `u` is strictly inside the cone.
fn soc_norm(u: &[f64]) -> Option<f64> {
    let t = u[0] * u[0] - u[1..].iter().map(|v| v * v).sum::<f64>();
    (u[0] > 0.0 && t > 0.0).then(|| t.sqrt())
}

/// The largest block of `H` and the largest cone the solver takes.
const MAX_BLOCK: usize = 12;
const MAX_CONE: usize = 16;

/// The factorised Newton system at one scaling.
struct Kkt {
    /// Cholesky factor `L_b` (lower, row-major `nb x nb`) of each block of `H`.
    chol: Vec<Vec<f64>>,
    /// `V_b = L_b^-1 A_b^T` of each block, row-major `nb x p`.
    v: Vec<Vec<f64>>,
    /// `W_k^-1 G_k` of each cone on its block's columns, row-major `dim x nb`.
    wg: Vec<Vec<f64>>,
    /// The block of each cone.
    cone_block: Vec<usize>,
    /// LU (with row permutation) of `[[-S, A_e], [A_e^T, 0]]`,
    /// `S = A_r H^-1 A_r^T = sum_b V_b^T V_b`.
    lu: Vec<f64>,
    perm: Vec<usize>,
    q: usize,
}

impl Kkt {
    fn new(p: &ConeProblem, st: &Structure) -> Self {
        let (n_eq, ne) = (p.p(), p.n_free);
        let q = n_eq + ne;
        let mut cone_block = vec![0; st.cones.len()];
        for (b, cones) in st.block_cones.iter().enumerate() {
            for &k in cones {
                cone_block[k] = b;
            }
        }
        Self {
            chol: st.blocks.iter().map(|b| vec![0.0; b.len() * b.len()]).collect(),
            v: st.blocks.iter().map(|b| vec![0.0; b.len() * n_eq]).collect(),
            wg: st.cones.iter().enumerate().map(|(k, c)| vec![0.0; c.dim * st.blocks[cone_block[k]].len()]).collect(),
            cone_block,
            lu: vec![0.0; q * q],
            perm: vec![0; q],
            q,
        }
    }

    /// Factorises at `scaling`; false if a block or the reduced system is singular.
    fn factor(&mut self, p: &ConeProblem, st: &Structure, scaling: &Scaling) -> bool {
        let (n, n_eq, ne) = (p.n, p.p(), p.n_free);
        let q = self.q;
        self.lu.iter_mut().for_each(|v| *v = 0.0);
        let mut backup = [0.0; MAX_BLOCK * MAX_BLOCK];
        let mut w_inv = [0.0; MAX_CONE * MAX_CONE];
        let mut e = [0.0; MAX_BLOCK];
        for (bi, (cols, cones)) in st.blocks.iter().zip(&st.block_cones).enumerate() {
            let nb = cols.len();
            if nb > MAX_BLOCK {
                return false;
            }
            let h = &mut self.chol[bi][..];
            h.iter_mut().for_each(|v| *v = 0.0);
            for &k in cones {
                let c = st.cones[k];
                let d = c.dim;
                if d > MAX_CONE {
                    return false;
                }
                // W^-1 G_k on the block's columns (d x nb): each entry g of G_k
                // at (l, col) adds g times column l of W^-1; then
                // H += (W^-1 G_k)^T (W^-1 G_k).
                scaling.inverse_matrix(k, &c, &mut w_inv[..d * d]);
                let wg = &mut self.wg[k][..];
                wg.iter_mut().for_each(|v| *v = 0.0);
                for l in 0..d {
                    for idx in p.g_ptr[c.start + l]..p.g_ptr[c.start + l + 1] {
                        let (jj, g) = (st.local[p.g_col[idx]], p.g_val[idx]);
                        for i in 0..d {
                            wg[i * nb + jj] += w_inv[i * d + l] * g;
                        }
                    }
                }
                for l in 0..d {
                    let row = &wg[l * nb..(l + 1) * nb];
                    for i in 0..nb {
                        let wi = row[i];
                        if wi != 0.0 {
                            for (hv, wj) in h[i * nb..i * nb + i + 1].iter_mut().zip(row) {
                                *hv += wi * wj;
                            }
                        }
                    }
                }
            }
            // A block near the end can lose definiteness to rounding (a bound
            // far inside, a cone on its boundary): regularise it slightly; the
            // refinement steps correct the difference.
            backup[..nb * nb].copy_from_slice(h);
            let max_diag = (0..nb).fold(0.0_f64, |m, i| m.max(h[i * nb + i].abs()));
            let mut ok = cholesky(h, nb);
            for delta in [1e-13, 1e-10] {
                if ok {
                    break;
                }
                h.copy_from_slice(&backup[..nb * nb]);
                for i in 0..nb {
                    h[i * nb + i] += delta * (1.0 + max_diag);
                }
                ok = cholesky(h, nb);
            }
            if !ok {
                return false;
            }
            // V = L^-1 A_b^T, column r from row r of A.
            let v = &mut self.v[bi];
            for r in 0..n_eq {
                let arow = &p.a[r * n..(r + 1) * n];
                for (jj, &c) in cols.iter().enumerate() {
                    e[jj] = arow[c];
                }
                forward(h, nb, &mut e[..nb]);
                for jj in 0..nb {
                    v[jj * n_eq + r] = e[jj];
                }
            }
            // -S -= V^T V.
            for jj in 0..nb {
                let vrow = &v[jj * n_eq..(jj + 1) * n_eq];
                for r1 in 0..n_eq {
                    let a = vrow[r1];
                    for (l, vb) in self.lu[r1 * q..r1 * q + n_eq].iter_mut().zip(vrow) {
                        *l -= a * vb;
                    }
                }
            }
        }
        for j in 0..ne {
            for r in 0..n_eq {
                self.lu[r * q + n_eq + j] = p.a[r * n + j];
                self.lu[(n_eq + j) * q + r] = p.a[r * n + j];
            }
        }
        lu_factor(&mut self.lu, &mut self.perm, q)
    }

    /// Solves `A^T dy + G^T dz = bx`, `A dx = by`, `G dx - W^2 dz = bz`.
    fn solve(
        &self,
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
        sc.n1.copy_from_slice(bx);
        for (k, c) in st.cones.iter().enumerate() {
            let cols = &st.blocks[self.cone_block[k]];
            let nb = cols.len();
            let wg = &self.wg[k];
            for l in 0..c.dim {
                let u = sc.m2[c.start + l];
                if u != 0.0 {
                    for (&col, w) in cols.iter().zip(&wg[l * nb..(l + 1) * nb]) {
                        sc.n1[col] += w * u;
                    }
                }
            }
        }
        // u_b = L_b^-1 r1_b (kept in dx); A_r H^-1 r1_r = sum_b V_b^T u_b.
        sc.q1[..n_eq].copy_from_slice(by);
        let mut e = [0.0; MAX_BLOCK];
        for ((cols, l), v) in st.blocks.iter().zip(&self.chol).zip(&self.v) {
            let nb = cols.len();
            for (jj, &c) in cols.iter().enumerate() {
                e[jj] = sc.n1[c];
            }
            forward(l, nb, &mut e[..nb]);
            for (jj, &c) in cols.iter().enumerate() {
                dx[c] = e[jj];
                let u = e[jj];
                for (qr, vv) in sc.q1[..n_eq].iter_mut().zip(&v[jj * n_eq..(jj + 1) * n_eq]) {
                    *qr -= vv * u;
                }
            }
        }
        sc.q1[n_eq..q].copy_from_slice(&sc.n1[..ne]);
        lu_solve(&self.lu, &self.perm, q, &mut sc.q1);
        dy.copy_from_slice(&sc.q1[..n_eq]);
        dx[..ne].copy_from_slice(&sc.q1[n_eq..q]);
        // dx_b = L_b^-T (u_b - V_b dy).
        for ((cols, l), v) in st.blocks.iter().zip(&self.chol).zip(&self.v) {
            let nb = cols.len();
            for (jj, &c) in cols.iter().enumerate() {
                e[jj] = dx[c] - v[jj * n_eq..(jj + 1) * n_eq].iter().zip(dy.iter()).map(|(a, b)| a * b).sum::<f64>();
            }
            backward(l, nb, &mut e[..nb]);
            for (jj, &c) in cols.iter().enumerate() {
                dx[c] = e[jj];
            }
        }
        for (k, c) in st.cones.iter().enumerate() {
            let cols = &st.blocks[self.cone_block[k]];
            let nb = cols.len();
            let wg = &self.wg[k];
            for l in 0..c.dim {
                let acc: f64 = cols.iter().zip(&wg[l * nb..(l + 1) * nb]).map(|(&col, w)| w * dx[col]).sum();
                sc.m1[c.start + l] = acc - sc.m2[c.start + l];
            }
        }
        scaling.apply(st, &sc.m1, dz, true);
    }

    /// [`Kkt::solve`], followed (when `refine`) by one step of iterative
    /// refinement on the whole system.
    #[allow(clippy::too_many_arguments)]
    fn solve_refined(
        &self,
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
    n1: Vec<f64>,
    q1: Vec<f64>,
    m1: Vec<f64>,
    m2: Vec<f64>,
    m3: Vec<f64>,
    /// Residuals and corrections of the refinement step.
    refine: Vec<f64>,
}

/// In-place Cholesky `H = L L^T` of a row-major lower triangle.
fn cholesky(h: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let mut d = h[j * n + j];
        for k in 0..j {
            d -= h[j * n + k] * h[j * n + k];
        }
        if !is_positive(d) || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        h[j * n + j] = d;
        for i in j + 1..n {
            let mut v = h[i * n + j];
            for k in 0..j {
                v -= h[i * n + k] * h[j * n + k];
            }
            h[i * n + j] = v / d;
        }
    }
    true
}

/// Solves `L x = v` in place.
fn forward(l: &[f64], n: usize, v: &mut [f64]) {
    for i in 0..n {
        let row = &l[i * n..i * n + i];
        let acc = v[i] - row.iter().zip(&v[..i]).map(|(a, b)| a * b).sum::<f64>();
        v[i] = acc / l[i * n + i];
    }
}

/// Solves `L^T x = v` in place.
fn backward(l: &[f64], n: usize, v: &mut [f64]) {
    for i in (0..n).rev() {
        let mut acc = v[i];
        for k in i + 1..n {
            acc -= l[k * n + i] * v[k];
        }
        v[i] = acc / l[i * n + i];
    }
}

/// In-place LU with partial pivoting of a row-major `n x n` matrix.
fn lu_factor(a: &mut [f64], perm: &mut [usize], n: usize) -> bool {
    let scale = a.iter().fold(0.0_f64, |m, v| m.max(v.abs())).max(f64::MIN_POSITIVE);
    for (i, p) in perm.iter_mut().enumerate() {
        *p = i;
    }
    for k in 0..n {
        let piv = (k..n).max_by(|&i, &j| a[i * n + k].abs().total_cmp(&a[j * n + k].abs())).unwrap_or(k);
        if !is_positive(a[piv * n + k].abs() - 1e-14 * scale) {
            return false;
        }
        if piv != k {
            for j in 0..n {
                a.swap(k * n + j, piv * n + j);
            }
            perm.swap(k, piv);
        }
        for i in k + 1..n {
            let f = a[i * n + k] / a[k * n + k];
            a[i * n + k] = f;
            for j in k + 1..n {
                a[i * n + j] -= f * a[k * n + j];
            }
        }
    }
    true
}

/// Solves with the LU of [`lu_factor`] in place.
fn lu_solve(lu: &[f64], perm: &[usize], n: usize, v: &mut [f64]) {
    let mut x = [0.0; 32];
    let x = &mut x[..n];
    for i in 0..n {
        x[i] = v[perm[i]];
    }
    for i in 0..n {
        for k in 0..i {
            x[i] -= lu[i * n + k] * x[k];
        }
    }
    for i in (0..n).rev() {
        for k in i + 1..n {
            x[i] -= lu[i * n + k] * x[k];
        }
        x[i] /= lu[i * n + i];
    }
    v.copy_from_slice(x);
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
        let r = a0 + 1..a0 + c.dim;
        let qa = d[a0] * d[a0] - r.clone().map(|i| d[i] * d[i]).sum::<f64>();
        let qb = 2.0 * (u[a0] * d[a0] - r.clone().map(|i| u[i] * d[i]).sum::<f64>());
        let qc = (u[a0] * u[a0] - r.map(|i| u[i] * u[i]).sum::<f64>()).max(0.0);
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

/// The relative gap below which every Newton solve gets a refinement step.
const REFINE_BELOW: f64 = 1e-6;

/// Solves with at most `max_iter` iterations to the tolerance `tol`
/// (feasibility and gap, as clarabel's `tol_feas` and `tol_gap_*`).
pub(crate) fn solve(p: &ConeProblem, tol: f64, max_iter: u32) -> Option<Certified> {
    let st = Structure::new(p)?;
    let (n, n_eq, m) = (p.n, p.p(), p.m());
    let mut sc = Scratch {
        n1: vec![0.0; n],
        q1: vec![0.0; n_eq + p.n_free],
        m1: vec![0.0; m],
        m2: vec![0.0; m],
        m3: vec![0.0; m],
        refine: vec![0.0; 2 * (n + n_eq + m)],
    };
    let mut scaling = Scaling::identity(&st, m);
    let mut kkt = Kkt::new(p, &st);
    if !kkt.factor(p, &st, &scaling) {
        return None;
    }
    // Start: the least-squares points of CVXOPT's conelp, with W = I.
    let (mut x, mut y, mut s, mut z) = (vec![0.0; n], vec![0.0; n_eq], vec![0.0; m], vec![0.0; m]);
    let (mut tx, mut ty, mut tz) = (vec![0.0; n], vec![0.0; n_eq], vec![0.0; m]);
    let zeros_n = vec![0.0; n];
    kkt.solve_refined(p, &st, &scaling, (&zeros_n, &p.b, &p.h), (&mut x, &mut ty, &mut tz), &mut sc, true);
    for (si, zi) in s.iter_mut().zip(&tz) {
        *si = -zi;
    }
    shift_into_cone(&st, &mut s);
    let neg_c: Vec<f64> = p.c.iter().map(|v| -v).collect();
    let (zeros_p, zeros_m) = (vec![0.0; n_eq], vec![0.0; m]);
    kkt.solve_refined(p, &st, &scaling, (&neg_c, &zeros_p, &zeros_m), (&mut tx, &mut y, &mut z), &mut sc, true);
    shift_into_cone(&st, &mut z);

    let norm_bh = amax(&p.b).max(amax(&p.h));
    let norm_c = amax(&p.c);
    let degree = st.cones.len() as f64;
    let (mut r_x, mut r_y, mut r_z) = (vec![0.0; n], vec![0.0; n_eq], vec![0.0; m]);
    let mut lambda = vec![0.0; m];
    let (mut dx, mut dy, mut dz, mut ds) = (vec![0.0; n], vec![0.0; n_eq], vec![0.0; m], vec![0.0; m]);
    let (mut ds_a, mut dz_a) = (vec![0.0; m], vec![0.0; m]);
    let (mut l_rs, mut bz, mut t1, mut t2) = (vec![0.0; m], vec![0.0; m], vec![0.0; m], vec![0.0; m]);
    let (mut neg_rx, mut neg_ry) = (vec![0.0; n], vec![0.0; n_eq]);
    for it in 0..max_iter {
        // Residuals: r_x = c + A^T y + G^T z, r_y = A x - b, r_z = G x + s - h.
        r_x.copy_from_slice(&p.c);
        p.at_mul_add(&y, &mut r_x);
        p.gt_mul_add(&z, &mut r_x);
        p.a_mul(&x, &mut r_y);
        for (r, b) in r_y.iter_mut().zip(&p.b) {
            *r -= b;
        }
        p.g_mul(&x, &mut r_z);
        for ((r, si), hi) in r_z.iter_mut().zip(&s).zip(&p.h) {
            *r += si - hi;
        }
        let pcost = dot(&p.c, &x);
        let dcost = -dot(&p.b, &y) - dot(&p.h, &z);
        let gap = dot(&s, &z);
        let primal_ok = amax(&r_y).max(amax(&r_z)) <= tol * (1.0 + norm_bh + amax(&x) + amax(&s));
        let dual_ok = amax(&r_x) <= tol * (1.0 + norm_c + amax(&y) + amax(&z));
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
            return (inside && x.iter().all(|v| v.is_finite())).then_some(Certified { x, iterations: it });
        }
        if !gap.is_finite() || amax(&x) > 1e12 || amax(&z) > 1e12 {
            return None;
        }
        if !scaling.update(&st, &s, &z) || !kkt.factor(p, &st, &scaling) {
            return None;
        }
        scaling.apply(&st, &z, &mut lambda, false);
        let mu = gap / degree;
        // Refine the Newton solves once the iterates near the boundary.
        let refine = gap <= REFINE_BELOW * cost_scale;
        for (d, r) in neg_rx.iter_mut().zip(&r_x) {
            *d = -r;
        }
        for (d, r) in neg_ry.iter_mut().zip(&r_y) {
            *d = -r;
        }

        // Affine direction: r_s = -lambda o lambda, so lambda \ r_s = -lambda,
        // and bz = -r_z - W (lambda \ r_s) = -r_z + s.
        for ((b, r), si) in bz.iter_mut().zip(&r_z).zip(&s) {
            *b = -r + si;
        }
        kkt.solve_refined(p, &st, &scaling, (&neg_rx, &neg_ry, &bz), (&mut dx, &mut dy, &mut dz_a), &mut sc, refine);
        // ds = W (lambda \ r_s - W dz) = -s - W^2 dz.
        scaling.apply2(&st, &dz_a, &mut t1, &mut t2, false);
        for ((d, si), w2) in ds_a.iter_mut().zip(&s).zip(&t2) {
            *d = -si - w2;
        }
        let alpha_aff = max_step(&st, &s, &ds_a).min(max_step(&st, &z, &dz_a)).min(1.0);
        let sigma = (1.0 - alpha_aff).powi(3);

        // Combined: r_s = -lambda o lambda - (W^-1 ds_a) o (W dz_a) + sigma mu e.
        scaling.apply(&st, &ds_a, &mut t1, true);
        scaling.apply(&st, &dz_a, &mut t2, false);
        jordan(&st, &t1, &t2, &mut l_rs);
        jordan(&st, &lambda, &lambda, &mut t1);
        for (r, ll) in l_rs.iter_mut().zip(&t1) {
            *r = -ll - *r;
        }
        for c in &st.cones {
            l_rs[c.start] += sigma * mu;
        }
        if !jordan_div(&st, &lambda, &mut l_rs) {
            return None;
        }
        scaling.apply(&st, &l_rs, &mut t1, false);
        for ((b, r), w) in bz.iter_mut().zip(&r_z).zip(&t1) {
            *b = -r - w;
        }
        kkt.solve_refined(p, &st, &scaling, (&neg_rx, &neg_ry, &bz), (&mut dx, &mut dy, &mut dz), &mut sc, refine);
        // ds = W (lambda \ r_s - W dz).
        scaling.apply(&st, &dz, &mut t1, false);
        for (t, l) in t1.iter_mut().zip(&l_rs) {
            *t = l - *t;
        }
        scaling.apply(&st, &t1, &mut ds, false);
        let alpha = (0.99 * max_step(&st, &s, &ds).min(max_step(&st, &z, &dz))).min(1.0);
        if !is_positive(alpha - 1e-10) {
            return None;
        }
        for (v, d) in x.iter_mut().zip(&dx) {
            *v += alpha * d;
        }
        for (v, d) in y.iter_mut().zip(&dy) {
            *v += alpha * d;
        }
        for (v, d) in s.iter_mut().zip(&ds) {
            *v += alpha * d;
        }
        for (v, d) in z.iter_mut().zip(&dz) {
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
