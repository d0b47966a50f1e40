//! Whether the optimum is one at which `eta` has derivatives: strict
//! complementarity, a unique dual and a unique primal, checked on the cone
//! program both solvers solved (`min c^T x`, `A x = b`, `G x + s = h`, `s`
//! in `K`).
//!
//! 1. Strict complementarity. Every non-negative row pairs its slack `s`
//!    with its multiplier `z`; a second-order cone pairs the eigenvalues of
//!    `s` (`s_0 +- |s_1|`) with those of `z` crosswise: `(s_0 + |s_1|, z_0 -
//!    |z_1|)` and `(s_0 - |s_1|, z_0 + |z_1|)`. In each pair one member must
//!    be clearly positive: above [`KAPPA`] times the largest slack (or bound)
//!    for `s`, times the largest multiplier for `z`. A pair with both below
//!    it is weakly active (a bound that holds with equality and costs
//!    nothing, a cone at its apex or on its boundary whose multiplier is on
//!    the boundary or zero): the active set is ambiguous and `eta` may have
//!    one-sided derivatives only. At a certified optimum `s_i z_i` is at
//!    most the tolerance's gap, so a weakly active pair shows both members
//!    near its square root (1e-5 to 1e-4 of their scales at the default
//!    1e-8): [`KAPPA`] = 1e-3 lies above that, and a constraint whose true
//!    multiplier is below 1e-3 of the largest is reported as degenerate
//!    (near a kink) rather than guessed.
//! 2. The active constraints then read as smooth equations: the equality
//!    rows, every active row, every cone on its boundary as `s_0 - |s_1| =
//!    0` (gradient `G^T (1, -u)`, `u = s_1 / |s_1|`), every cone at its apex
//!    as all of its rows. The dual is unique exactly when their gradients
//!    (the columns of `M`, each scaled to unit length) are linearly
//!    independent; the null vectors of `M` name the multipliers that are not.
//! 3. The primal is unique exactly when the curvature of the boundary cones
//!    (`z_0 / |s_1| G_1^T (I - u u^T) G_1`) is positive definite on the
//!    null space of `M^T` (the directions that keep every active constraint
//!    to first order); its null directions name the contacts whose forces
//!    can change without changing `eta`.

use nalgebra::DMatrix;

use crate::ipm::ConeProblem;

/// The fraction of its scale below which a member of a complementary pair
/// counts as zero (see the module doc).
pub(super) const KAPPA: f64 = 1e-3;

/// Relative eigenvalue (squared singular value of unit columns) below which
/// a direction is in a null space.
const NULL_TOLERANCE: f64 = 1e-12;

/// Relative curvature below which a primal direction is flat.
const FLAT_TOLERANCE: f64 = 1e-10;

/// An entry of a null vector above this (relative) takes part in it.
const PART_TOLERANCE: f64 = 1e-6;

/// One finding of the analysis.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Finding {
    /// Non-negative row `r` (in the problem's row order) is weakly active.
    WeakRow(usize),
    /// Cone `j` is weakly active, at its apex (`true`) or on its boundary.
    WeakCone(usize, bool),
    /// The multipliers are not unique: of the equilibrium (`xi`), of these
    /// non-negative rows and of these cones.
    DualNotUnique { xi: bool, rows: Vec<usize>, cones: Vec<usize> },
    /// The optimum is not unique: these columns can move.
    PrimalNotUnique { columns: Vec<usize> },
}

/// How a cone is at the optimum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum ConeState {
    /// `s` inside, `z = 0`: not active.
    Interior,
    /// `s = 0`, `z` inside: the contact carries nothing and would not gain.
    Apex,
    /// Both on the boundary, `s_0 = |s_1|`.
    Boundary,
}

/// The active set at a strictly complementary point.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Active {
    /// The non-negative rows that hold with equality (`s = 0`, `z > 0`).
    pub(super) rows: Vec<usize>,
    /// Rows implied by a cone at its apex (see [`classify`]): at zero, with
    /// a zero multiplier.
    pub(super) implied: Vec<usize>,
    /// Every cone: its first row, its dimension and its state.
    pub(super) cones: Vec<(usize, usize, ConeState)>,
}

/// Where a column of `M` comes from: an equality row, a non-negative row,
/// or a cone (one column on its boundary, one per row at its apex).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Origin {
    Equality(usize),
    Row(usize),
    Cone(usize),
}

/// The active constraints as smooth equations at a point: the gradients
/// `M` (one column each) and the curvature of the boundary cones.
pub(super) struct ActiveSystem {
    pub(super) origins: Vec<Origin>,
    /// `n x k`, unscaled.
    pub(super) m: DMatrix<f64>,
    /// `sum z_0 / |s_1| G_1^T (I - u u^T) G_1` over the boundary cones (`n x n`).
    pub(super) curvature: DMatrix<f64>,
}

fn amax(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |m, x| m.max(x.abs()))
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Step 1 of the module doc: the active set, or the weakly active pairs.
/// A row that holds at zero (`h_r = 0`) on the variables of a contact whose
/// cone is at its apex (a torsion cap, `f_n >= 0`, an `fn_min` of 0) holds
/// because the contact carries nothing; it is implied by the cone and left
/// out (its multiplier shares the cone's, which takes it all).
pub(super) fn classify(p: &ConeProblem, z: &[f64], s: &[f64]) -> Result<Active, Vec<Finding>> {
    let scale = |v: f64| if v > 0.0 && v.is_finite() { v } else { 1.0 };
    let (ls, lz) = (scale(amax(s).max(amax(&p.h))), scale(amax(z)));
    let mut weak = Vec::new();
    let mut cones = Vec::with_capacity(p.socs.len());
    let mut start = p.n_lp;
    for (j, &dim) in p.socs.iter().enumerate() {
        let (sc, zc) = (&s[start..start + dim], &z[start..start + dim]);
        let (s1, z1) = (norm(&sc[1..]), norm(&zc[1..]));
        let (l1, l2, m1, m2) = ((sc[0] + s1) / ls, (sc[0] - s1) / ls, (zc[0] + z1) / lz, (zc[0] - z1) / lz);
        let state = if l1.max(m2) < KAPPA || l2.max(m1) < KAPPA {
            weak.push(Finding::WeakCone(j, l1 < KAPPA));
            ConeState::Interior
        } else if m2 > l1 {
            ConeState::Apex
        } else if l2 > m1 {
            ConeState::Interior
        } else if m1 > l2 && l1 > m2 {
            ConeState::Boundary
        } else {
            weak.push(Finding::WeakCone(j, false)); // both inside: not complementary
            ConeState::Interior
        };
        cones.push((start, dim, state));
        start += dim;
    }
    let apex_columns: Vec<Vec<usize>> = cones
        .iter()
        .filter(|c| c.2 == ConeState::Apex)
        .map(|&(start, dim, _)| (p.g_ptr[start]..p.g_ptr[start + dim]).map(|k| p.g_col[k]).collect())
        .collect();
    let implied = |r: usize| {
        let cols = &p.g_col[p.g_ptr[r]..p.g_ptr[r + 1]];
        p.h[r] == 0.0 && apex_columns.iter().any(|apex| cols.iter().all(|c| apex.contains(c)))
    };
    let (mut rows, mut implied_rows) = (Vec::new(), Vec::new());
    for r in 0..p.n_lp {
        let (a, b) = (s[r] / ls, z[r] / lz);
        if implied(r) {
            implied_rows.push(r);
        } else if a.max(b) < KAPPA {
            weak.push(Finding::WeakRow(r));
        } else if b > a {
            rows.push(r);
        }
    }
    if weak.is_empty() {
        Ok(Active { rows, implied: implied_rows, cones })
    } else {
        Err(weak)
    }
}

impl ActiveSystem {
    /// The active constraints' gradients and (with `curvature`) curvature
    /// at the slacks `s` and multipliers `z` (a boundary cone's `u = s_1 /
    /// |s_1|` and multiplier `mu = (z_0 - u . z_1) / 2` read from them).
    pub(super) fn new(p: &ConeProblem, active: &Active, z: &[f64], s: &[f64], with_curvature: bool) -> Self {
        let n = p.n;
        let mut origins: Vec<Origin> = (0..p.b.len()).map(Origin::Equality).collect();
        origins.extend(active.rows.iter().map(|&r| Origin::Row(r)));
        for (j, &(_, dim, state)) in active.cones.iter().enumerate() {
            match state {
                ConeState::Interior => {}
                ConeState::Apex => origins.extend(std::iter::repeat_n(Origin::Cone(j), dim)),
                ConeState::Boundary => origins.push(Origin::Cone(j)),
            }
        }
        let mut m = DMatrix::<f64>::zeros(n, origins.len());
        let mut curvature = DMatrix::<f64>::zeros(n, n);
        let add_row = |m: &mut DMatrix<f64>, col: usize, r: usize, scale: f64| {
            for k in p.g_ptr[r]..p.g_ptr[r + 1] {
                m[(p.g_col[k], col)] += scale * p.g_val[k];
            }
        };
        let mut col = 0;
        for i in 0..p.b.len() {
            m.column_mut(col).copy_from_slice(&p.a[i * n..(i + 1) * n]);
            col += 1;
        }
        for &r in &active.rows {
            add_row(&mut m, col, r, 1.0);
            col += 1;
        }
        for &(start, dim, state) in &active.cones {
            match state {
                ConeState::Interior => {}
                ConeState::Apex => {
                    for r in start..start + dim {
                        add_row(&mut m, col, r, 1.0);
                        col += 1;
                    }
                }
                ConeState::Boundary => {
                    // gradient G_0^T - G_1^T u; curvature mu / |s_1| G_1^T (I - u u^T) G_1
                    let s1 = &s[start + 1..start + dim];
                    let n1 = norm(s1);
                    add_row(&mut m, col, start, 1.0);
                    for (i, v) in s1.iter().enumerate() {
                        add_row(&mut m, col, start + 1 + i, -v / n1);
                    }
                    col += 1;
                    if !with_curvature {
                        continue;
                    }
                    let mu = 0.5 * (z[start] - (0..dim - 1).map(|i| s1[i] / n1 * z[start + 1 + i]).sum::<f64>());
                    // entry (a, b) of G_1^T (I - u u^T) G_1, from the sparse rows of G_1
                    let kappa = mu / n1;
                    for i in 0..dim - 1 {
                        for j in 0..dim - 1 {
                            let w = kappa * (f64::from(u8::from(i == j)) - s1[i] * s1[j] / (n1 * n1));
                            for ka in p.g_ptr[start + 1 + i]..p.g_ptr[start + 2 + i] {
                                for kb in p.g_ptr[start + 1 + j]..p.g_ptr[start + 2 + j] {
                                    curvature[(p.g_col[ka], p.g_col[kb])] += w * p.g_val[ka] * p.g_val[kb];
                                }
                            }
                        }
                    }
                }
            }
        }
        Self { origins, m, curvature }
    }
}

/// `s = h - G x`.
pub(super) fn slacks(p: &ConeProblem, x: &[f64]) -> Vec<f64> {
    (0..p.h.len())
        .map(|r| p.h[r] - (p.g_ptr[r]..p.g_ptr[r + 1]).map(|k| p.g_val[k] * x[p.g_col[k]]).sum::<f64>())
        .collect()
}

/// Steps 2 and 3 of the module doc on `system`: what is not unique.
pub(super) fn uniqueness(system: &ActiveSystem) -> Vec<Finding> {
    let mut findings = Vec::new();
    let (n, k) = system.m.shape();
    let mut m = system.m.clone();
    for mut c in m.column_iter_mut() {
        let nv = c.norm();
        if nv > 0.0 {
            c /= nv;
        }
    }
    // 2. dual uniqueness: null vectors of M
    if k > 0 {
        let eig = (m.transpose() * &m).symmetric_eigen();
        let top = eig.eigenvalues.max().max(1.0);
        let (mut xi, mut rows, mut cones) = (false, Vec::new(), Vec::new());
        for (i, &lambda) in eig.eigenvalues.iter().enumerate() {
            if lambda > NULL_TOLERANCE * top {
                continue;
            }
            let v = eig.eigenvectors.column(i);
            let big = v.amax();
            for (c, origin) in system.origins.iter().enumerate() {
                if v[c].abs() <= PART_TOLERANCE * big {
                    continue;
                }
                match *origin {
                    Origin::Equality(_) => xi = true,
                    Origin::Row(r) if !rows.contains(&r) => rows.push(r),
                    Origin::Cone(j) if !cones.contains(&j) => cones.push(j),
                    _ => {}
                }
            }
        }
        if xi || !rows.is_empty() || !cones.is_empty() {
            findings.push(Finding::DualNotUnique { xi, rows, cones });
        }
    }
    // 3. primal uniqueness: the curvature on the null space of M^T
    let eig = (&m * m.transpose()).symmetric_eigen();
    let top = eig.eigenvalues.max().max(1.0);
    let null: Vec<usize> = (0..n).filter(|&i| eig.eigenvalues[i] <= NULL_TOLERANCE * top).collect();
    if null.is_empty() {
        return findings;
    }
    let zb = DMatrix::from_fn(n, null.len(), |r, c| eig.eigenvectors[(r, null[c])]);
    let reduced = (zb.transpose() * &system.curvature * &zb).symmetric_eigen();
    let scale_h = system.curvature.diagonal().amax();
    let mut moving = Vec::new();
    for (i, &lambda) in reduced.eigenvalues.iter().enumerate() {
        if scale_h > 0.0 && lambda > FLAT_TOLERANCE * scale_h {
            continue;
        }
        let v = &zb * reduced.eigenvectors.column(i);
        let big = v.amax();
        for c in 0..n {
            if v[c].abs() > PART_TOLERANCE * big && !moving.contains(&c) {
                moving.push(c);
            }
        }
    }
    if !moving.is_empty() {
        moving.sort_unstable();
        findings.push(Finding::PrimalNotUnique { columns: moving });
    }
    findings
}
