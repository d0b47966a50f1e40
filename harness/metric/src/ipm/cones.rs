//! The algebra of the cone `K` (non-negative rows and second-order cones)
//! that the iteration needs: the Jordan product and its inverse, the largest
//! step inside the cone, and the initial shift into it.

use super::is_positive;
use super::structure::Structure;

/// `sqrt(u_0^2 - |u_1|^2)` if `u` is strictly inside the cone.
#[inline]
pub(super) fn soc_norm(u: &[f64]) -> Option<f64> {
    let t = u[0] * u[0] - u[1..].iter().map(|v| v * v).sum::<f64>();
    (u[0] > 0.0 && t > 0.0).then(|| t.sqrt())
}

/// `out = u o v` (the Jordan product), cone by cone.
#[inline]
pub(super) fn jordan(st: &Structure, u: &[f64], v: &[f64], out: &mut [f64]) {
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
#[inline]
pub(super) fn jordan_div(st: &Structure, lambda: &[f64], r: &mut [f64]) -> bool {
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
#[inline]
pub(super) fn max_step(st: &Structure, u: &[f64], d: &[f64]) -> f64 {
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
#[inline]
pub(super) fn shift_into_cone(st: &Structure, v: &mut [f64]) {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jordan_division_inverts_the_product() {
        let st = Structure::lp_row_and_soc4();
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
        let st = Structure::lp_row_and_soc4();
        let u = [1.0, 2.0, 0.0, 0.0, 0.0];
        let d = [-0.5, -1.0, 1.0, 0.0, 0.0];
        // LP row: alpha <= 2; the cone: (2 - alpha) >= alpha, alpha <= 1.
        assert!((max_step(&st, &u, &d) - 1.0).abs() < 1e-12);
        // Into the cone: never leaves.
        assert_eq!(max_step(&st, &u, &[0.0, 1.0, 0.5, 0.0, 0.0]), f64::INFINITY);
    }
}
