//! Contact and support models (docs/models.md) and contact frames.
//!
//! A contact frame `{c}` has axes `(t, o, n)` as the columns of `R_bc`, with
//! `n` the surface normal pointing INTO the object and `t x o = n`. A contact
//! wrench in its own frame is `[f_t, f_o, f_n, m_t, m_o, m_n]`: the wrench the
//! finger (or support) applies to the object.

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::contact_mode::ContactMode;

/// Wrench component names in contact-frame order, as used in files.
pub const COMPONENT_NAMES: [&str; 6] = ["fx", "fy", "fz", "mx", "my", "mz"];

/// Below this norm a projected tangent hint is considered parallel to the normal.
const FRAME_TOL: f64 = 1e-9;

/// Friction parameters of a frictional contact (anisotropic, docs/models.md).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Friction {
    /// Friction coefficient `mu > 0`.
    pub mu: f64,
    /// Dimensionless tangential scale along `t`.
    pub e_t: f64,
    /// Dimensionless tangential scale along `o`.
    pub e_o: f64,
    /// Torsional scale `e_n`, m (read by `sfce` only).
    pub e_n_m: f64,
    /// The torsion cap of the authors' code, m (read by `sfce` only): with
    /// `Some(sigma)`, `|m_n| <= sigma f_n` alongside the ellipse. `None`: no cap.
    pub sigma_m: Option<f64>,
}

impl Friction {
    /// Isotropic friction with the given torsional length, no torsion cap.
    #[must_use]
    pub fn isotropic(mu: f64, e_n_m: f64) -> Self {
        Self { mu, e_t: 1.0, e_o: 1.0, e_n_m, sigma_m: None }
    }

    /// With the torsion cap `|m_n| <= sigma f_n` (`sfce` only), m.
    #[must_use]
    pub fn with_torsion_cap(mut self, sigma_m: f64) -> Self {
        self.sigma_m = Some(sigma_m);
        self
    }
}

/// One component of a `fixed` support's wrench, in the support frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Component {
    /// Any value (a reaction the support provides without limit).
    Free,
    /// Held at this value (for example a spring's moment `k (theta - theta0)`).
    Value(f64),
    /// Anywhere in `[min, max]`.
    Boxed {
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
    /// `f_z` (component 2) only: free (or bounded by the contact's
    /// `fn_min`/`fn_max`), and the support's `m_z` moves with it by
    /// `-pitch f_z` on top of what component 5 says: the reaction of a helical
    /// (screw) joint about the frame's z axis, which does no work along the
    /// joint's twist `[pitch z; z]` (`pitch` is the advance along +z per
    /// radian turned about +z, m/rad; a right-handed thread has `pitch > 0`).
    Helical {
        /// The joint's advance per radian, m/rad.
        pitch_m_per_rad: f64,
    },
}

impl Component {
    /// The coupling of a `fixed` support's components: the matrix `C` that
    /// takes its generalized components (the solver's, one per slot) to its
    /// wrench in the support frame. The identity, but for a helical `f_z`,
    /// whose column is `e_fz - pitch e_mz`.
    #[must_use]
    pub fn coupling(components: &[Component; 6]) -> Option<nalgebra::Matrix6<f64>> {
        match components[2] {
            Component::Helical { pitch_m_per_rad } => {
                let mut c = nalgebra::Matrix6::identity();
                c[(5, 2)] = -pitch_m_per_rad;
                Some(c)
            }
            _ => None,
        }
    }
}

/// The wrench model of a contact or support.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactModel {
    /// Soft finger, elliptic: `f_t, f_o, f_n, m_n`,
    /// `sqrt((f_t/e_t)^2 + (f_o/e_o)^2 + (m_n/e_n)^2) <= mu f_n`.
    Sfce(Friction),
    /// Point contact with friction: `f_t, f_o, f_n`,
    /// `sqrt((f_t/e_t)^2 + (f_o/e_o)^2) <= mu f_n` (`e_n` unused).
    Pcwf(Friction),
    /// Frictionless point: `f_n >= 0`.
    Frictionless,
    /// A support or joint: all six components, each free, held at a value or boxed.
    Fixed([Component; 6]),
}

impl ContactModel {
    /// The file name of the model.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            ContactModel::Sfce(_) => "sfce",
            ContactModel::Pcwf(_) => "pcwf",
            ContactModel::Frictionless => "frictionless",
            ContactModel::Fixed(_) => "fixed",
        }
    }
}

/// A contact (finger) or an environment support, with everything in `{b}`.
#[derive(Clone, Debug, PartialEq)]
pub struct Contact {
    /// Name, unique among the problem's contacts.
    pub name: String,
    /// The contact frame `{c}` in the body frame `{b}`.
    pub body_from_contact: Isometry3<f64>,
    /// The wrench model.
    pub model: ContactModel,
    /// Optional lower bound on the normal force `f_n`, N.
    pub fn_min_n: Option<f64>,
    /// Optional upper bound on the normal force `f_n`, N.
    pub fn_max_n: Option<f64>,
    /// How the contact behaves under the task motion (docs/contact-modes.md):
    /// sticking (the paper's cone, the default), sliding, separating or
    /// blocked. Fingers and `fixed` supports are always sticking
    /// ([`crate::GraspProblem::validate`] rejects anything else).
    pub mode: ContactMode,
}

impl Contact {
    /// A sticking contact with no normal-force bounds.
    #[must_use]
    pub fn new(name: impl Into<String>, body_from_contact: Isometry3<f64>, model: ContactModel) -> Self {
        Self {
            name: name.into(),
            body_from_contact,
            model,
            fn_min_n: None,
            fn_max_n: None,
            mode: ContactMode::Sticking,
        }
    }

    /// With a mode (environment contacts only; see [`ContactMode`]).
    #[must_use]
    pub fn with_mode(mut self, mode: ContactMode) -> Self {
        self.mode = mode;
        self
    }

    /// With an upper bound on the normal force.
    #[must_use]
    pub fn with_fn_max(mut self, fn_max_n: f64) -> Self {
        self.fn_max_n = Some(fn_max_n);
        self
    }

    /// With a lower bound on the normal force.
    #[must_use]
    pub fn with_fn_min(mut self, fn_min_n: f64) -> Self {
        self.fn_min_n = Some(fn_min_n);
        self
    }

    /// The contact's position in `{b}`, m.
    #[must_use]
    pub fn position(&self) -> Vector3<f64> {
        self.body_from_contact.translation.vector
    }

    /// The inward normal `n` in `{b}`.
    #[must_use]
    pub fn normal(&self) -> Vector3<f64> {
        self.body_from_contact.rotation * Vector3::z()
    }
}

/// Why a contact frame could not be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameError {
    /// The normal is zero or not finite.
    BadNormal,
    /// The tangent hint is zero, not finite, or parallel to the normal.
    BadTangent,
}

/// The default tangent when none is hinted: the axis of `{b}` least aligned
/// with `n` (the first of x, y, z on ties), projected onto the tangent plane.
#[must_use]
pub fn default_tangent_hint(normal: &Vector3<f64>) -> Vector3<f64> {
    let a = normal.abs();
    if a.x <= a.y && a.x <= a.z {
        Vector3::x()
    } else if a.y <= a.z {
        Vector3::y()
    } else {
        Vector3::z()
    }
}

/// The contact frame at `position` with inward normal `normal` and optional
/// tangent hint (projected onto the tangent plane and normalised; see
/// [`default_tangent_hint`] when absent). Returns `b_from_c` with columns
/// `(t, o, n)`, `o = n x t`.
pub fn contact_frame(
    position: Vector3<f64>,
    normal: Vector3<f64>,
    tangent_hint: Option<Vector3<f64>>,
) -> Result<Isometry3<f64>, FrameError> {
    let nn = normal.norm();
    if !nn.is_finite() || nn < FRAME_TOL || !position.iter().all(|v| v.is_finite()) {
        return Err(FrameError::BadNormal);
    }
    let n = normal / nn;
    let hint = tangent_hint.unwrap_or_else(|| default_tangent_hint(&n));
    if !hint.iter().all(|v| v.is_finite()) {
        return Err(FrameError::BadTangent);
    }
    let hn = hint.norm();
    let projected = hint - n * n.dot(&hint);
    if hn < FRAME_TOL || projected.norm() < 1e-6 * hn {
        return Err(FrameError::BadTangent);
    }
    let t = projected.normalize();
    let o = n.cross(&t);
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[t, o, n]));
    Ok(Isometry3::from_parts(Translation3::from(position), UnitQuaternion::from_rotation_matrix(&r)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_is_right_handed_with_projected_hint() {
        let f = contact_frame(
            Vector3::new(0.1, 0.02, 0.0),
            Vector3::new(0.0, -2.0, 0.0),
            Some(Vector3::new(1.0, 0.5, 0.0)),
        )
        .unwrap();
        let r = f.rotation.to_rotation_matrix();
        let (t, o, n) = (r * Vector3::x(), r * Vector3::y(), r * Vector3::z());
        assert!((n - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-12);
        assert!((t - Vector3::x()).norm() < 1e-12);
        assert!((t.cross(&o) - n).norm() < 1e-12);
        assert!((o - Vector3::z()).norm() < 1e-12, "o = n x t = -y x x = +z, got {o}");
    }

    #[test]
    fn default_hint_is_deterministic() {
        let f = contact_frame(Vector3::zeros(), Vector3::z(), None).unwrap();
        assert!((f.rotation * Vector3::x() - Vector3::x()).norm() < 1e-12);
        let f = contact_frame(Vector3::zeros(), Vector3::x(), None).unwrap();
        assert!((f.rotation * Vector3::x() - Vector3::y()).norm() < 1e-12);
    }

    #[test]
    fn degenerate_frames_are_rejected() {
        assert_eq!(contact_frame(Vector3::zeros(), Vector3::zeros(), None), Err(FrameError::BadNormal));
        assert_eq!(contact_frame(Vector3::zeros(), Vector3::new(f64::NAN, 0.0, 1.0), None), Err(FrameError::BadNormal));
        assert_eq!(
            contact_frame(Vector3::zeros(), Vector3::z(), Some(Vector3::z() * 3.0)),
            Err(FrameError::BadTangent)
        );
    }
}
