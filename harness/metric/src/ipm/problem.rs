//! The cone program the dense method solves, as the SOCP assembly hands it
//! over (`crate::socp`), and its matrix-vector products.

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
    #[inline]
    pub(super) fn p(&self) -> usize {
        self.b.len()
    }

    #[inline]
    pub(super) fn m(&self) -> usize {
        self.h.len()
    }

    /// `out = G v`.
    #[inline]
    pub(super) fn g_mul(&self, v: &[f64], out: &mut [f64]) {
        for (r, o) in out.iter_mut().enumerate() {
            *o = (self.g_ptr[r]..self.g_ptr[r + 1]).map(|k| self.g_val[k] * v[self.g_col[k]]).sum();
        }
    }

    /// `out += G^T v`.
    #[inline]
    pub(super) fn gt_mul_add(&self, v: &[f64], out: &mut [f64]) {
        for (r, vr) in v.iter().enumerate() {
            for k in self.g_ptr[r]..self.g_ptr[r + 1] {
                out[self.g_col[k]] += self.g_val[k] * vr;
            }
        }
    }

    /// `out = A v`.
    #[inline]
    pub(super) fn a_mul(&self, v: &[f64], out: &mut [f64]) {
        let n = self.n;
        for (r, o) in out.iter_mut().enumerate() {
            *o = self.a[r * n..(r + 1) * n].iter().zip(v).map(|(a, x)| a * x).sum();
        }
    }

    /// `out += A^T v`.
    #[inline]
    pub(super) fn at_mul_add(&self, v: &[f64], out: &mut [f64]) {
        let n = self.n;
        for (r, vr) in v.iter().enumerate() {
            for (o, a) in out.iter_mut().zip(&self.a[r * n..(r + 1) * n]) {
                *o += a * vr;
            }
        }
    }
}
