//! The span of the free support components that the assembly eliminates:
//! the projection onto its complement, which leaves the equality rows, and
//! the pseudo-inverse that recovers the free components after the solve.

use nalgebra::{DMatrix, DVector, Matrix6, SymmetricEigen, Vector6};

use super::layout::Layout;

/// The span of the eliminated free support components: their columns `F`,
/// the projection `P` onto the complement of `span(F)` (one row per
/// remaining equality), and the pseudo-inverse that recovers them. Kept by
/// [`super::MetricSolver`] and recomputed only when `F` changes (for a hinge it never
/// does along a motion: its frame is fixed in `{b}`).
#[derive(Clone, Debug)]
pub(crate) struct FreeSpan {
    /// The free columns `F` (`6 x k`).
    pub(super) f: DMatrix<f64>,
    /// `P`, `(6 - rank F) x 6`.
    pub(super) projection: DMatrix<f64>,
    pinv: DMatrix<f64>,
}

impl FreeSpan {
    /// The span of the columns `f`: the complement is spanned by the
    /// eigenvectors of `f f^T` whose eigenvalues are at most `rank_tolerance`
    /// times the largest (or 1).
    pub(super) fn new(f: DMatrix<f64>, rank_tolerance: f64) -> Self {
        let eig = SymmetricEigen::new(&f * f.transpose());
        let max = eig.eigenvalues.max().max(1.0);
        let mut order: Vec<usize> = (0..6).filter(|&i| eig.eigenvalues[i] <= rank_tolerance * max).collect();
        order.sort_by(|a, b| eig.eigenvalues[*a].total_cmp(&eig.eigenvalues[*b]));
        let mut projection = DMatrix::zeros(order.len(), 6);
        for (r, &i) in order.iter().enumerate() {
            projection.row_mut(r).copy_from(&eig.eigenvectors.column(i).transpose());
        }
        let svd = f.clone().svd(true, true);
        let eps = 1e-12 * svd.singular_values.max().max(1.0);
        let pinv = svd.pseudo_inverse(eps).unwrap_or_else(|_| DMatrix::zeros(f.ncols(), 6));
        Self { f, projection, pinv }
    }

    /// Minimum-norm least-squares coefficients of `r` on the free columns.
    pub(super) fn coefficients(&self, r: &Vector6<f64>) -> DVector<f64> {
        &self.pinv * DVector::from_column_slice(r.as_slice())
    }
}

/// The columns `F` of the eliminated free components, in `{b}`.
pub(super) fn free_matrix(layout: &Layout, adjoints: &[Matrix6<f64>]) -> DMatrix<f64> {
    let mut f = DMatrix::zeros(6, layout.free.len());
    for (j, &(ci, k)) in layout.free.iter().enumerate() {
        f.column_mut(j).copy_from(&adjoints[ci].column(k));
    }
    f
}
