//! The optimum refined to machine precision on its active set before it
//! is differentiated. The solvers stop at their tolerance (1e-8 by
//! default), where the multipliers are accurate to about 1e-5 of their
//! size (the cuboid's `xi` was off by 1e-3 in its small components): too
//! coarse for derivatives checked to 1e-4. With the active set known, the
//! optimum solves a smooth square system, the first-order conditions
//! `c + M nu = 0` and `g(x) = 0` over the active constraints `g` (equality
//! rows, active rows, cones at their apex row by row, cones on their
//! boundary as `|s_1| - s_0 = 0`), whose Jacobian `[[H, M], [M^T, 0]]` is
//! non-singular exactly at a non-degenerate optimum (`H` the boundary cones'
//! curvature). Newton's method on it from the solver's point converges in
//! two or three steps. The refined point must keep the active set (every
//! active multiplier positive, every inactive slack positive): if it does
//! not, the optimum is too close to a change of active set to have
//! trustworthy derivatives.

use nalgebra::{DMatrix, DVector};

use crate::ipm::ConeProblem;

use super::degeneracy::{slacks, Active, ActiveSystem, ConeState, Origin};
use super::lu::Lu;

/// A factorised linear system: `b` to its solution (`None` if it fails).
type LinearSolve = dyn Fn(&[f64]) -> Option<Vec<f64>>;

/// Newton steps at most.
const MAX_STEPS: usize = 5;

/// The refined point: `x`, `y`, `z`, `s` of the program, and the smallest
/// over the largest pivot of the first factorisation (its conditioning,
/// with the constraints' gradients scaled to unit length).
pub(super) struct Refined {
    pub(super) x: Vec<f64>,
    pub(super) y: Vec<f64>,
    pub(super) z: Vec<f64>,
    pub(super) s: Vec<f64>,
    pub(super) pivot_ratio: f64,
}

/// Why a point could not be refined.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum NotRefined {
    /// The first-order conditions on the active set are singular.
    Singular,
    /// Newton's method did not reach machine precision.
    NoConvergence,
    /// The refined point left the active set: which kind of constraint.
    LeftActiveSet(&'static str),
}

impl std::fmt::Display for NotRefined {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NotRefined::Singular => f.write_str("the first-order conditions on the active set are singular"),
            NotRefined::NoConvergence => {
                f.write_str("the first-order conditions on the active set could not be solved to machine precision")
            }
            NotRefined::LeftActiveSet(what) => {
                write!(f, "refining the optimum changed which {what} are active (it is next to a kink)")
            }
        }
    }
}

/// A boundary cone's multiplier `mu` in `z = mu (1, -u)`, `u = s_1 / |s_1|`.
fn boundary_mu(z: &[f64], s: &[f64]) -> f64 {
    let n1 = s[1..].iter().map(|v| v * v).sum::<f64>().sqrt();
    0.5 * (z[0] - s[1..].iter().zip(&z[1..]).map(|(a, b)| a / n1 * b).sum::<f64>())
}

/// The multipliers of the active constraints (`nu`, in the system's order)
/// from a full `(y, z)`.
fn active_nu(system: &ActiveSystem, active: &Active, y: &[f64], z: &[f64], s: &[f64]) -> DVector<f64> {
    let mut apex_row = vec![0usize; active.cones.len()];
    let nu = system.origins.iter().map(|o| match *o {
        Origin::Equality(i) => y[i],
        Origin::Row(r) => z[r],
        Origin::Cone(j) => {
            let (start, dim, state) = active.cones[j];
            if state == ConeState::Apex {
                apex_row[j] += 1;
                z[start + apex_row[j] - 1]
            } else {
                boundary_mu(&z[start..start + dim], &s[start..start + dim])
            }
        }
    });
    DVector::from_iterator(system.origins.len(), nu)
}

/// `c + M nu` at the slacks `s` (where a boundary cone's gradient `G_0^T -
/// G_1^T u` is taken), without forming `M`.
fn stationarity(p: &ConeProblem, active: &Active, origins: &[Origin], nu: &DVector<f64>, s: &[f64]) -> Vec<f64> {
    let mut out = p.c.clone();
    let mut add_row = |r: usize, scale: f64| {
        for k in p.g_ptr[r]..p.g_ptr[r + 1] {
            out[p.g_col[k]] += scale * p.g_val[k];
        }
    };
    let mut apex_row = vec![0usize; active.cones.len()];
    let mut equality = Vec::new();
    for (o, &v) in origins.iter().zip(nu.iter()) {
        match *o {
            Origin::Equality(i) => equality.push((i, v)),
            Origin::Row(r) => add_row(r, v),
            Origin::Cone(j) => {
                let (start, dim, state) = active.cones[j];
                if state == ConeState::Apex {
                    add_row(start + apex_row[j], v);
                    apex_row[j] += 1;
                } else {
                    let n1 = s[start + 1..start + dim].iter().map(|x| x * x).sum::<f64>().sqrt();
                    add_row(start, v);
                    for i in 1..dim {
                        add_row(start + i, -v * s[start + i] / n1);
                    }
                }
            }
        }
    }
    for (i, v) in equality {
        for (o, a) in out.iter_mut().zip(&p.a[i * p.n..(i + 1) * p.n]) {
            *o += v * a;
        }
    }
    out
}

/// The active constraints' values `g(x)` at the slacks `s` (`A x - b`,
/// `-s` of active rows and apex cones, `|s_1| - s_0` of boundary cones).
fn constraint_values(p: &ConeProblem, active: &Active, origins: &[Origin], x: &[f64], s: &[f64]) -> Vec<f64> {
    let mut apex_row = vec![0usize; active.cones.len()];
    origins
        .iter()
        .map(|o| match *o {
            Origin::Equality(i) => p.a[i * p.n..(i + 1) * p.n].iter().zip(x).map(|(a, v)| a * v).sum::<f64>() - p.b[i],
            Origin::Row(r) => -s[r],
            Origin::Cone(j) => {
                let (start, dim, state) = active.cones[j];
                if state == ConeState::Apex {
                    apex_row[j] += 1;
                    -s[start + apex_row[j] - 1]
                } else {
                    s[start + 1..start + dim].iter().map(|v| v * v).sum::<f64>().sqrt() - s[start]
                }
            }
        })
        .collect()
}

/// Newton's method on the active set from `(x, y, z, s)`, with the
/// Jacobian factored once at the start (the solver's point is within 1e-8,
/// so one step reaches machine precision; the others only confirm it).
/// With `least_squares` (a degenerate optimum, where the system is
/// singular), the step is the minimum-norm one (an SVD), which moves to the
/// nearest point of the optimal set.
pub(super) fn polish(
    p: &ConeProblem,
    active: &Active,
    x: &[f64],
    duals: (&[f64], &[f64], &[f64]),
    least_squares: bool,
) -> Result<Refined, NotRefined> {
    let (y, z, s) = duals;
    let n = p.n;
    let mut x = x.to_vec();
    let mut s = s.to_vec();
    let system = ActiveSystem::new(p, active, z, &s, true);
    let mut nu = active_nu(&system, active, y, z, &s);
    let k = system.origins.len();
    // the constraints' gradients scaled to unit length: nu = D nu'
    let d: Vec<f64> = system.m.column_iter().map(|c| 1.0 / c.norm().max(f64::MIN_POSITIVE)).collect();
    let mut kkt = vec![0.0; (n + k) * (n + k)];
    for i in 0..n {
        for j in 0..n {
            kkt[i * (n + k) + j] = system.curvature[(i, j)];
        }
        for (j, dj) in d.iter().enumerate() {
            let v = system.m[(i, j)] * dj;
            kkt[i * (n + k) + n + j] = v;
            kkt[(n + j) * (n + k) + i] = v;
        }
    }
    let mut pivot_ratio = 0.0;
    let solve: Box<LinearSolve> = if least_squares {
        let svd = DMatrix::from_row_slice(n + k, n + k, &kkt).svd(true, true);
        let eps = 1e-12 * svd.singular_values.max();
        Box::new(move |b: &[f64]| svd.solve(&DVector::from_column_slice(b), eps).ok().map(|v| v.as_slice().to_vec()))
    } else {
        let lu = Lu::new(kkt, n + k);
        pivot_ratio = lu.pivot_ratio();
        if pivot_ratio == 0.0 {
            return Err(NotRefined::Singular);
        }
        Box::new(move |b: &[f64]| lu.solve(b))
    };
    let tol_x = 1e-13 * (1.0 + p.c.iter().fold(0.0_f64, |m, v| m.max(v.abs())));
    let tol_g = 1e-13 * (1.0 + p.h.iter().chain(&p.b).fold(0.0_f64, |m, v| m.max(v.abs())));
    let mut converged = false;
    for _ in 0..MAX_STEPS {
        let stationarity = DVector::from_vec(stationarity(p, active, &system.origins, &nu, &s));
        let values = constraint_values(p, active, &system.origins, &x, &s);
        let rg = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if stationarity.amax() <= tol_x * (1.0 + nu.amax()) && rg <= tol_g {
            converged = true;
            break;
        }
        let mut rhs: Vec<f64> = stationarity.iter().map(|v| -v).collect();
        rhs.extend(values.iter().zip(&d).map(|(v, dj)| -v * dj));
        let Some(step) = solve(&rhs).filter(|v| v.iter().all(|x| x.is_finite())) else {
            return Err(NotRefined::Singular);
        };
        for (v, dv) in x.iter_mut().zip(&step[..n]) {
            *v += dv;
        }
        for (j, dj) in d.iter().enumerate() {
            nu[j] += step[n + j] * dj;
        }
        s = slacks(p, &x);
    }
    if !converged {
        return Err(NotRefined::NoConvergence);
    }
    let z = full_z(p, active, &system.origins, &nu, &s);
    keeps_active_set(p, active, &z, &s)?;
    let y = system.origins.iter().zip(nu.iter()).filter(|(o, _)| matches!(o, Origin::Equality(_))).map(|(_, v)| *v);
    Ok(Refined { x, y: y.collect(), z, s, pivot_ratio })
}

/// The full `z` from the active multipliers: zero off the active set, a
/// boundary cone's `mu (1, -u)`.
fn full_z(p: &ConeProblem, active: &Active, origins: &[Origin], nu: &DVector<f64>, s: &[f64]) -> Vec<f64> {
    let mut z = vec![0.0; p.h.len()];
    let mut apex_row = vec![0usize; active.cones.len()];
    for (o, &v) in origins.iter().zip(nu.iter()) {
        match *o {
            Origin::Equality(_) => {}
            Origin::Row(r) => z[r] = v,
            Origin::Cone(j) => {
                let (start, dim, state) = active.cones[j];
                if state == ConeState::Apex {
                    z[start + apex_row[j]] = v;
                    apex_row[j] += 1;
                } else {
                    let n1 = s[start + 1..start + dim].iter().map(|x| x * x).sum::<f64>().sqrt();
                    z[start] = v;
                    for i in 1..dim {
                        z[start + i] = -v * s[start + i] / n1;
                    }
                }
            }
        }
    }
    z
}

/// The refined point has the active set it was refined on.
fn keeps_active_set(p: &ConeProblem, active: &Active, z: &[f64], s: &[f64]) -> Result<(), NotRefined> {
    for r in (0..p.n_lp).filter(|r| !active.implied.contains(r)) {
        let ok = if active.rows.contains(&r) { z[r] > 0.0 } else { s[r] > 0.0 };
        if !ok {
            return Err(NotRefined::LeftActiveSet("bounds"));
        }
    }
    let inside = |v: &[f64]| v[0] > v[1..].iter().map(|x| x * x).sum::<f64>().sqrt();
    for &(start, dim, state) in &active.cones {
        let (sc, zc) = (&s[start..start + dim], &z[start..start + dim]);
        let ok = match state {
            ConeState::Interior => inside(sc),
            ConeState::Apex => inside(zc),
            ConeState::Boundary => zc[0] > 0.0 && sc[0] > 0.0,
        };
        if !ok {
            return Err(NotRefined::LeftActiveSet("friction cones"));
        }
    }
    Ok(())
}
