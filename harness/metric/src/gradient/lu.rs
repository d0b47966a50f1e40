//! LU with partial pivoting on a small dense square matrix stored
//! row-major in one `Vec` (the refinement's first-order conditions, 10 to
//! 40 rows): written out because the general-purpose factorisations cost
//! more in bookkeeping than in arithmetic at this size. The ratio of the
//! smallest to the largest pivot screens for singularity (a singular
//! matrix leaves a pivot at rounding level; the caller then runs the
//! rank-revealing checks).

// Dense linear algebra on a flat array reads best with index loops.
#![allow(clippy::needless_range_loop)]

/// `P A = L U`, in place.
pub(super) struct Lu {
    n: usize,
    lu: Vec<f64>,
    rows: Vec<usize>,
}

impl Lu {
    /// Factors `a` (`n x n`, row-major).
    pub(super) fn new(mut a: Vec<f64>, n: usize) -> Self {
        debug_assert_eq!(a.len(), n * n);
        let mut rows: Vec<usize> = (0..n).collect();
        for k in 0..n {
            let mut pr = k;
            for i in k + 1..n {
                if a[i * n + k].abs() > a[pr * n + k].abs() {
                    pr = i;
                }
            }
            if pr != k {
                let (head, tail) = a.split_at_mut(pr * n);
                head[k * n..(k + 1) * n].swap_with_slice(&mut tail[..n]);
                rows.swap(k, pr);
            }
            let pivot = a[k * n + k];
            if pivot == 0.0 {
                continue;
            }
            let (upper, lower) = a.split_at_mut((k + 1) * n);
            let prow = &upper[k * n + k + 1..(k + 1) * n];
            for row in lower.chunks_exact_mut(n) {
                let f = row[k] / pivot;
                row[k] = f;
                if f != 0.0 {
                    for (v, p) in row[k + 1..].iter_mut().zip(prow) {
                        *v -= f * p;
                    }
                }
            }
        }
        Self { n, lu: a, rows }
    }

    /// The smallest over the largest pivot magnitude (0 when singular).
    pub(super) fn pivot_ratio(&self) -> f64 {
        let n = self.n;
        let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
        for k in 0..n {
            let v = self.lu[k * n + k].abs();
            lo = lo.min(v);
            hi = hi.max(v);
        }
        if n == 0 {
            1.0
        } else if hi > 0.0 {
            lo / hi
        } else {
            0.0
        }
    }

    /// Solves `A x = b`; `None` when a pivot is zero.
    pub(super) fn solve(&self, b: &[f64]) -> Option<Vec<f64>> {
        let n = self.n;
        let mut y: Vec<f64> = self.rows.iter().map(|&r| b[r]).collect();
        for i in 1..n {
            let row = &self.lu[i * n..i * n + i];
            let acc: f64 = row.iter().zip(&y[..i]).map(|(l, v)| l * v).sum();
            y[i] -= acc;
        }
        for i in (0..n).rev() {
            let row = &self.lu[i * n + i + 1..(i + 1) * n];
            let acc: f64 = row.iter().zip(&y[i + 1..]).map(|(u, v)| u * v).sum();
            let d = self.lu[i * n + i];
            if d == 0.0 {
                return None;
            }
            y[i] = (y[i] - acc) / d;
        }
        Some(y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_and_screens_singularity() {
        // an indefinite KKT-like matrix
        let a = vec![2.0, 0.0, 1.0, 0.0, 3.0, 1.0, 1.0, 1.0, 0.0];
        let lu = Lu::new(a.clone(), 3);
        let x = lu.solve(&[1.0, 2.0, 3.0]).unwrap();
        for i in 0..3 {
            let r: f64 = (0..3).map(|j| a[i * 3 + j] * x[j]).sum();
            assert!((r - [1.0, 2.0, 3.0][i]).abs() < 1e-14);
        }
        assert!(lu.pivot_ratio() > 0.1);
        let singular = Lu::new(vec![1.0, 2.0, 2.0, 4.0], 2);
        assert!(singular.pivot_ratio() < 1e-15);
    }
}
