//! The derivatives of a sliding contact's wrench direction `d`
//! ([`crate::sliding_direction`]) with respect to its friction
//! coefficients: a sliding contact's friction coefficients act through `d`
//! (its wrench is `f_n d`), not through a cone. The slip is held in the
//! contact frame; `d`'s normal component is 1 whatever the coefficients.
//!
//! Without a binding torsion cap, `d_k = -mu E_k u_k / |u|` for the
//! frictional components `k` (`t`, `o`, and `n` for `sfce`), `u_k = E_k s_k`,
//! `E = (e_t, e_o, e_n)`. With a binding cap (`sfce`, `mu e_n |u_n| / |u| >
//! sigma`), `m_n = -sign(w_n) sigma` and the tangential part is the same
//! form over `(t, o)` with `mu` replaced by `r = sqrt(mu^2 - (sigma/e_n)^2)`.
//! At the switch between the two (`mu e_n |u_n| / |u| = sigma`) `d` has no
//! derivative: [`SlidingDerivatives::at_cap_switch`].

use crate::contact::{ContactModel, Friction};

/// `d d / d coefficient` in the contact frame, one 6-vector each.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct SlidingDerivatives {
    pub(super) mu: [f64; 6],
    /// `e_t`, `e_o`, `e_n` (the last zero for `pcwf`).
    pub(super) e: [[f64; 6]; 3],
    /// The torsion cap `sigma` (zero unless it binds).
    pub(super) sigma: [f64; 6],
    /// `mu e_n |u_n| / |u|` is within 1e-9 (relative) of `sigma`: the
    /// direction switches between the ellipse and the cap there.
    pub(super) at_cap_switch: bool,
}

/// Relative distance from the cap below which the direction is at its switch.
const SWITCH_TOLERANCE: f64 = 1e-9;

/// Index of the frictional components `t`, `o`, `n` in the wrench.
const INDEX: [usize; 3] = [0, 1, 5];

/// The derivatives of `d` for `model` sliding along `slip`; `None` for a
/// frictionless or `fixed` model (their `d` has no coefficient).
pub(super) fn sliding_derivatives(model: &ContactModel, slip: &[f64; 3]) -> Option<SlidingDerivatives> {
    let (fr, comps) = match model {
        ContactModel::Pcwf(fr) => (fr, 2),
        ContactModel::Sfce(fr) => (fr, 3),
        ContactModel::Frictionless | ContactModel::Fixed(_) => return None,
    };
    let e = [fr.e_t, fr.e_o, fr.e_n_m];
    let mut out = SlidingDerivatives { mu: [0.0; 6], e: [[0.0; 6]; 3], sigma: [0.0; 6], at_cap_switch: false };
    let u: Vec<f64> = (0..comps).map(|k| e[k] * slip[k]).collect();
    let norm = u.iter().map(|v| v * v).sum::<f64>().sqrt();
    if norm == 0.0 {
        return Some(out); // no friction: d = (0, 0, 1, 0, 0, 0) for every coefficient
    }
    if let (Some(sigma), 3) = (fr.sigma_m, comps) {
        let uncapped = fr.mu * fr.e_n_m * u[2].abs() / norm;
        out.at_cap_switch = (uncapped - sigma).abs() <= SWITCH_TOLERANCE * sigma.max(f64::MIN_POSITIVE);
    }
    let Some(r) = capped(fr, comps, &u, norm) else {
        ellipse(&mut out, fr.mu, &e, &u, slip);
        return Some(out);
    };
    let sigma = fr.sigma_m.expect("a binding cap exists");
    out.sigma[5] = -slip[2].signum();
    let norm2 = u[0].hypot(u[1]);
    if norm2 > 0.0 {
        // the tangential part: the ellipse's form over (t, o) scaled by r(mu, sigma, e_n)
        ellipse(&mut out, r, &e, &u[..2], slip);
        let en = fr.e_n_m;
        let (dr_mu, dr_sigma, dr_en) = (fr.mu / r, -sigma / (en * en * r), sigma * sigma / (en.powi(3) * r));
        for k in 0..2 {
            let d_over_r = -e[k] * u[k] / norm2;
            out.mu[INDEX[k]] = d_over_r * dr_mu;
            out.sigma[INDEX[k]] = d_over_r * dr_sigma;
            out.e[2][INDEX[k]] = d_over_r * dr_en;
        }
    }
    Some(out)
}

/// `Some(r)` when the torsion cap binds (`r = sqrt(mu^2 - (sigma/e_n)^2)`).
fn capped(fr: &Friction, comps: usize, u: &[f64], norm: f64) -> Option<f64> {
    let sigma = fr.sigma_m?;
    (comps == 3 && fr.mu * fr.e_n_m * u[2].abs() / norm > sigma)
        .then(|| (fr.mu * fr.mu - (sigma / fr.e_n_m).powi(2)).max(0.0).sqrt())
}

/// The derivatives of `d_k = -scale E_k u_k / |u|` over the components of
/// `u` (`u_k = E_k s_k`): with respect to `scale` (written as `mu`'s) and
/// to each `E_j`.
fn ellipse(out: &mut SlidingDerivatives, scale: f64, e: &[f64; 3], u: &[f64], slip: &[f64; 3]) {
    let norm = u.iter().map(|v| v * v).sum::<f64>().sqrt();
    if norm == 0.0 {
        return;
    }
    let n3 = norm * norm * norm;
    for k in 0..u.len() {
        let d_k = -scale * e[k] * u[k] / norm;
        out.mu[INDEX[k]] = d_k / scale;
        for j in 0..u.len() {
            let own = if j == k { 2.0 * u[k] / norm } else { 0.0 };
            out.e[j][INDEX[k]] = -scale * (own - e[k] * u[k] * u[j] * slip[j] / n3);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modes::sliding_direction;

    fn model(sfce: bool, mu: f64, e: [f64; 3], sigma: Option<f64>) -> ContactModel {
        let fr = Friction { mu, e_t: e[0], e_o: e[1], e_n_m: e[2], sigma_m: sigma };
        if sfce {
            ContactModel::Sfce(fr)
        } else {
            ContactModel::Pcwf(fr)
        }
    }

    /// Each derivative against a central difference of `sliding_direction`
    /// (step 1e-6 relative, agreement to 1e-7 absolute on entries of order 1).
    #[test]
    fn derivatives_match_central_differences_of_the_direction() {
        let cases = [
            (false, 0.4, [2.0, 0.5, 1.0], None, [0.3, -0.7, 9.0]),
            (true, 0.3, [1.2, 0.8, 0.05], None, [1.0, -0.4, 20.0]),
            (true, 0.5, [1.0, 1.5, 0.04], Some(0.01), [1.0, 0.3, 25.0]), // cap binds
            (true, 0.5, [1.0, 1.0, 0.04], Some(0.01), [0.0, 0.0, -3.0]), // pure spin, capped
            (true, 0.5, [1.0, 1.0, 0.04], Some(0.1), [1.0, 0.0, 25.0]),  // cap loose
        ];
        for (sfce, mu, e, sigma, slip) in cases {
            let got = sliding_derivatives(&model(sfce, mu, e, sigma), &slip).unwrap();
            assert!(!got.at_cap_switch);
            let fd = |f: &dyn Fn(f64) -> ContactModel, x: f64| -> [f64; 6] {
                let h = 1e-6 * x;
                let (a, b) = (sliding_direction(&f(x + h), &slip), sliding_direction(&f(x - h), &slip));
                std::array::from_fn(|k| (a[k] - b[k]) / (2.0 * h))
            };
            let close = |a: [f64; 6], b: [f64; 6], what: &str| {
                for k in 0..6 {
                    assert!((a[k] - b[k]).abs() < 1e-7 * (1.0 + b[k].abs()), "{what}[{k}]: {} vs {}", a[k], b[k]);
                }
            };
            close(got.mu, fd(&|m| model(sfce, m, e, sigma), mu), "mu");
            for j in 0..3 {
                let with = |v: f64| {
                    let mut e2 = e;
                    e2[j] = v;
                    model(sfce, mu, e2, sigma)
                };
                close(got.e[j], fd(&with, e[j]), &format!("e[{j}]"));
            }
            if let Some(s) = sigma {
                close(got.sigma, fd(&|v| model(sfce, mu, e, Some(v)), s), "sigma");
            }
        }
    }

    #[test]
    fn the_switch_between_ellipse_and_cap_is_flagged() {
        // E s = (1, 0, 1): uncapped |m_n| = mu e_n / sqrt 2
        let sigma = 0.5 * 0.04 / 2f64.sqrt();
        let got = sliding_derivatives(&model(true, 0.5, [1.0, 1.0, 0.04], Some(sigma)), &[1.0, 0.0, 25.0]).unwrap();
        assert!(got.at_cap_switch);
        assert!(sliding_derivatives(&ContactModel::Frictionless, &[1.0, 0.0, 0.0]).is_none());
    }
}
