//! The work vectors of one dense solve, by name, carved out of one
//! allocation: `n` entries per column vector, `p` per equality-row vector,
//! `m` per cone-row vector.

/// Every vector the iteration loop reads or writes (the Newton system's own
/// scratch lives in its `Kkt`).
pub(super) struct Workspace<'a> {
    /// The primal-dual iterate: `x` (`n`), `y` (`p`), `s` and `z` (`m`).
    pub(super) x: &'a mut [f64],
    pub(super) y: &'a mut [f64],
    pub(super) s: &'a mut [f64],
    pub(super) z: &'a mut [f64],
    /// The parts of the two starting least-squares solves that are not kept.
    pub(super) tx: &'a mut [f64],
    pub(super) ty: &'a mut [f64],
    pub(super) tz: &'a mut [f64],
    /// Zero right-hand sides of the starting solves.
    pub(super) zeros_n: &'a mut [f64],
    pub(super) zeros_p: &'a mut [f64],
    pub(super) zeros_m: &'a mut [f64],
    /// `-c`, the right-hand side of the dual starting solve.
    pub(super) neg_c: &'a mut [f64],
    /// The residuals `r_x = c + A^T y + G^T z`, `r_y = A x - b`,
    /// `r_z = G x + s - h`, and the negated first two (right-hand sides).
    pub(super) r_x: &'a mut [f64],
    pub(super) r_y: &'a mut [f64],
    pub(super) r_z: &'a mut [f64],
    pub(super) neg_rx: &'a mut [f64],
    pub(super) neg_ry: &'a mut [f64],
    /// The scaled point `lambda = W z`.
    pub(super) lambda: &'a mut [f64],
    /// The combined direction.
    pub(super) dx: &'a mut [f64],
    pub(super) dy: &'a mut [f64],
    pub(super) dz: &'a mut [f64],
    pub(super) ds: &'a mut [f64],
    /// The affine (predictor) direction of `s` and `z`.
    pub(super) ds_a: &'a mut [f64],
    pub(super) dz_a: &'a mut [f64],
    /// `lambda \ r_s` of the combined direction.
    pub(super) l_rs: &'a mut [f64],
    /// The cone-row right-hand side of a Newton solve.
    pub(super) bz: &'a mut [f64],
    /// Cone-row scratch.
    pub(super) t1: &'a mut [f64],
    pub(super) t2: &'a mut [f64],
}

impl<'a> Workspace<'a> {
    /// Sizes `pool` for `n` columns, `p` equality rows and `m` cone rows
    /// (zeroed) and splits it into the named vectors.
    pub(super) fn new(pool: &'a mut Vec<f64>, n: usize, p: usize, m: usize) -> Self {
        pool.clear();
        pool.resize(7 * n + 6 * p + 14 * m, 0.0);
        let mut rest: &'a mut [f64] = pool.as_mut_slice();
        let mut take = |len: usize| -> &'a mut [f64] {
            let (head, tail) = std::mem::take(&mut rest).split_at_mut(len);
            rest = tail;
            head
        };
        let w = Self {
            x: take(n),
            y: take(p),
            s: take(m),
            z: take(m),
            tx: take(n),
            ty: take(p),
            tz: take(m),
            zeros_n: take(n),
            zeros_p: take(p),
            zeros_m: take(m),
            neg_c: take(n),
            r_x: take(n),
            r_y: take(p),
            r_z: take(m),
            neg_rx: take(n),
            neg_ry: take(p),
            lambda: take(m),
            dx: take(n),
            dy: take(p),
            dz: take(m),
            ds: take(m),
            ds_a: take(m),
            dz_a: take(m),
            l_rs: take(m),
            bz: take(m),
            t1: take(m),
            t2: take(m),
        };
        debug_assert!(rest.is_empty(), "the pool is exactly the named vectors");
        w
    }
}
