//! Nesterov-Todd scaling of the cone `K` at a primal-dual pair `(s, z)`:
//! computing it and applying `W`, `W^-1` and their squares cone by cone.

use super::cones::soc_norm;
use super::structure::{Cone, Structure, D};

/// The Nesterov-Todd scaling of every cone. For an LP row `W = w`; for a
/// second-order cone `W = eta [[wb_0, wb_1^T], [wb_1, I + wb_1 wb_1^T / (1 + wb_0)]]`
/// and `W^-1 = (1 / eta) [[wb_0, -wb_1^T], [-wb_1, I + wb_1 wb_1^T / (1 + wb_0)]]`
/// (CVXOPT's notation), applied in `O(dim)` without forming the matrices.
pub(super) struct Scaling {
    /// `w` of each LP row, `wb` of each cone's rows.
    wb: Vec<f64>,
    /// `eta` of each cone (1 for LP rows).
    eta: Vec<f64>,
}

impl Scaling {
    /// `W = I`.
    #[inline]
    pub(super) fn identity(st: &Structure, m: usize) -> Self {
        let mut wb = vec![0.0; m];
        for c in &st.cones {
            wb[c.start] = 1.0;
        }
        Self { wb, eta: vec![1.0; st.cones.len()] }
    }

    /// At `(s, z)`, both strictly inside the cone; false if they are not.
    #[inline]
    pub(super) fn update(&mut self, st: &Structure, s: &[f64], z: &[f64]) -> bool {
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
        let eta = self.eta[k];
        let wb = &self.wb[a..a + d];
        match d {
            3 => soc_apply::<3>(wb, eta, v, out, inverse),
            4 => soc_apply::<4>(wb, eta, v, out, inverse),
            _ => soc_apply_dyn(wb, eta, v, out, inverse),
        }
    }

    /// `W^-1` of one cone, padded with zeros to `D x D` (symmetric).
    #[inline]
    pub(super) fn inverse_matrix(&self, k: usize, c: &Cone, out: &mut [[f64; D]; D]) {
        let (a, d) = (c.start, c.dim);
        if !c.soc {
            out[0][0] = 1.0 / self.wb[a];
            return;
        }
        let wb = &self.wb[a..a + d];
        let inv_eta = 1.0 / self.eta[k];
        let f = 1.0 / (1.0 + wb[0]);
        out[0][0] = inv_eta * wb[0];
        for i in 1..d {
            out[0][i] = -inv_eta * wb[i];
            out[i][0] = out[0][i];
            for j in 1..d {
                out[i][j] = inv_eta * (f64::from(u8::from(i == j)) + wb[i] * wb[j] * f);
            }
        }
    }

    /// `out = W v` (or `W^-1 v`).
    #[inline]
    pub(super) fn apply(&self, st: &Structure, v: &[f64], out: &mut [f64], inverse: bool) {
        for (k, c) in st.cones.iter().enumerate() {
            let r = c.start..c.start + c.dim;
            self.apply_cone(k, c, &v[r.clone()], &mut out[r], inverse);
        }
    }

    /// `out = W^2 v` (or `W^-2 v`), as two products (`tmp`: scratch).
    #[inline]
    pub(super) fn apply2(&self, st: &Structure, v: &[f64], tmp: &mut [f64], out: &mut [f64], inverse: bool) {
        self.apply(st, v, tmp, inverse);
        self.apply(st, tmp, out, inverse);
    }
}

/// `out = W v` (or `W^-1 v`) on a second-order cone of dimension `N`.
#[inline]
fn soc_apply<const N: usize>(wb: &[f64], eta: f64, v: &[f64], out: &mut [f64], inverse: bool) {
    let (Ok(wb), Ok(v), Ok(out)) =
        (<&[f64; N]>::try_from(wb), <&[f64; N]>::try_from(v), <&mut [f64; N]>::try_from(&mut *out))
    else {
        return soc_apply_dyn(wb, eta, v, out, inverse);
    };
    let mut dot = 0.0;
    for i in 1..N {
        dot += wb[i] * v[i];
    }
    let (scale, sign) = if inverse { (1.0 / eta, -1.0) } else { (eta, 1.0) };
    out[0] = scale * (wb[0] * v[0] + sign * dot);
    let coef = sign * v[0] + dot / (1.0 + wb[0]);
    for i in 1..N {
        out[i] = scale * (v[i] + coef * wb[i]);
    }
}

/// [`soc_apply`] for any dimension.
#[inline]
fn soc_apply_dyn(wb: &[f64], eta: f64, v: &[f64], out: &mut [f64], inverse: bool) {
    let d = wb.len();
    let dot: f64 = wb[1..].iter().zip(&v[1..d]).map(|(w, x)| w * x).sum();
    let (scale, sign) = if inverse { (1.0 / eta, -1.0) } else { (eta, 1.0) };
    out[0] = scale * (wb[0] * v[0] + sign * dot);
    let coef = sign * v[0] + dot / (1.0 + wb[0]);
    for ((o, x), w) in out[1..d].iter_mut().zip(&v[1..d]).zip(&wb[1..]) {
        *o = scale * (x + coef * w);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nesterov_todd_scaling_maps_z_to_the_same_point_as_s() {
        let st = Structure::lp_row_and_soc4();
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
}
