//! Dense linear algebra on small fixed-size arrays (the blocks of the Newton
//! system): Cholesky with its triangular solves, and LU with partial
//! pivoting. Callers pad a smaller matrix with identity rows and columns,
//! so the sizes are constant and the loops unroll.

// Dense linear algebra on small fixed-size arrays reads best with index loops.
#![allow(clippy::needless_range_loop)]

use super::is_positive;

/// In-place Cholesky `H = L L^T` (lower triangle); false when `H` is not
/// numerically positive definite (a pivot not positive, or not finite).
pub(super) fn cholesky<const B: usize>(h: &mut [[f64; B]; B]) -> bool {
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
pub(super) fn forward<const B: usize>(l: &[[f64; B]; B], v: &mut [f64; B]) {
    for i in 0..B {
        let mut acc = v[i];
        for k in 0..i {
            acc -= l[i][k] * v[k];
        }
        v[i] = acc / l[i][i];
    }
}

/// Solves `L^T x = v` in place.
pub(super) fn backward<const B: usize>(l: &[[f64; B]; B], v: &mut [f64; B]) {
    for i in (0..B).rev() {
        let mut acc = v[i];
        for k in i + 1..B {
            acc -= l[k][i] * v[k];
        }
        v[i] = acc / l[i][i];
    }
}

/// In-place LU with partial pivoting of the leading `n x n` block of `a`
/// (its other entries in the leading rows must be zero; the rows below are
/// reset to identity padding). False when a pivot is
/// below `1e-14` of the largest entry (or NaN).
pub(super) fn lu_factor<const N: usize>(a: &mut [[f64; N]; N], perm: &mut [usize; N], n: usize) -> bool {
    let mut scale = f64::MIN_POSITIVE;
    for row in a.iter().take(n) {
        for v in row.iter().take(n) {
            scale = scale.max(v.abs());
        }
    }
    for (i, row) in a.iter_mut().enumerate().skip(n) {
        *row = [0.0; N];
        row[i] = 1.0;
    }
    for (i, p) in perm.iter_mut().enumerate() {
        *p = i;
    }
    for k in 0..N {
        let mut piv = k;
        for i in k + 1..N {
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
            for j in k + 1..N {
                row[j] -= f * pivot_row[j];
            }
        }
    }
    true
}

/// Solves with the LU of [`lu_factor`] in place (`v` padded with zeros).
pub(super) fn lu_solve<const N: usize>(lu: &[[f64; N]; N], perm: &[usize; N], v: &mut [f64; N]) {
    let mut x = [0.0; N];
    for i in 0..N {
        x[i] = v[perm[i]];
    }
    for i in 0..N {
        for k in 0..i {
            x[i] -= lu[i][k] * x[k];
        }
    }
    for i in (0..N).rev() {
        for k in i + 1..N {
            x[i] -= lu[i][k] * x[k];
        }
        x[i] /= lu[i][i];
    }
    *v = x;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves_a_padded_system() {
        // [[4, 2], [2, 3]] padded to 3 x 3; solve H x = (2, 1).
        let mut l = [[4.0, 0.0, 0.0], [2.0, 3.0, 0.0], [0.0, 0.0, 1.0]];
        assert!(cholesky(&mut l));
        let mut v = [2.0, 1.0, 0.0];
        forward(&l, &mut v);
        backward(&l, &mut v);
        assert!((v[0] - 0.5).abs() < 1e-15 && v[1].abs() < 1e-15 && v[2] == 0.0, "{v:?}");
        assert!(!cholesky(&mut [[1.0, 2.0], [2.0, 1.0]]));
    }

    #[test]
    fn lu_solves_an_indefinite_padded_system() {
        // [[0, 1], [1, 1]] needs a pivot; solve for (1, 3) -> (2, 1).
        let mut a = [[0.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0; 3]];
        let mut perm = [0; 3];
        assert!(lu_factor(&mut a, &mut perm, 2));
        let mut v = [1.0, 3.0, 0.0];
        lu_solve(&a, &perm, &mut v);
        assert_eq!(v, [2.0, 1.0, 0.0]);
        assert!(!lu_factor(&mut [[1.0, 1.0], [1.0, 1.0]], &mut [0; 2], 2));
    }
}
