//! Contact modes from the task motion (docs/contact-modes.md, beyond the paper).
//!
//! The paper treats every environment contact as a sticking friction cone.
//! Under the task's motion twist `xi = [v; omega]` (in `{b}`) a contact point
//! `p` with inward normal `n` (frame `t, o, n`) moves at `u = v + omega x p`:
//! - `u_n = u . n > tol`: it lifts off, [`ContactMode::Separating`] (no wrench);
//! - `u_n < -tol`: the motion drives the object into the support,
//!   [`ContactMode::Blocked`] (the solve's status is `blocked`, no `eta`);
//! - otherwise, when the slip `(u . t, u . o)` (and for `sfce` the spin
//!   `e_n w_n`, `w_n = omega . n`) exceeds `tol`, [`ContactMode::Sliding`]:
//!   friction on the cone's boundary against the slip by maximum dissipation;
//! - else [`ContactMode::Sticking`], the paper's cone.
//!
//! `fixed` supports (joints) and fingers (they move with the object) have no
//! mode: they are always sticking. [`modes_from_twist`] decides the modes of
//! a problem's environment contacts; [`sliding_direction`] is the one
//! wrench direction `d` a sliding contact's `f_n` scales.

use nalgebra::Vector3;
use schemars::JsonSchema;
use serde::Serialize;

use crate::contact::{Contact, ContactModel, Friction};
use crate::contact_mode::{ContactMode, ModeKind};
use crate::error::MetricError;
use crate::problem::GraspProblem;
use crate::screw::{Pitch, Screw, Twist};

/// The default tolerance of [`modes_from_twist`], in m per unit of task
/// motion (m per m of a translation, m per rad of a rotation).
pub const MODE_TOLERANCE: f64 = 1e-9;

/// The mode of one environment contact (not a `fixed` support), as a
/// [`crate::Solution`] reports it for every status.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct ModeReport {
    /// The contact's name.
    pub name: String,
    /// Its mode.
    pub mode: ModeKind,
    /// For `sliding`: `[s_t, s_o, w_n]` in the contact frame (only its direction matters).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub slip: Option<[f64; 3]>,
}

impl ModeReport {
    /// The report of one contact.
    #[must_use]
    pub fn of(contact: &Contact) -> Self {
        let slip = match contact.mode {
            ContactMode::Sliding { slip } => Some(slip),
            _ => None,
        };
        Self { name: contact.name.clone(), mode: contact.mode.kind(), slip }
    }

    /// The reports of a problem's environment contacts, `fixed` supports left out.
    #[must_use]
    pub fn of_problem(problem: &GraspProblem) -> Vec<Self> {
        problem.environment.iter().filter(|c| !matches!(c.model, ContactModel::Fixed(_))).map(Self::of).collect()
    }
}

/// How the task motion moves one environment contact, and the mode it gives
/// (what [`modes_from_twist`] decided, with its figures, for reports).
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct ContactMotion {
    /// The contact's name.
    pub name: String,
    /// `u_n = u . n`, the velocity along the inward normal, m per unit of
    /// task motion (`> 0`: away from the support).
    pub normal_velocity: f64,
    /// `[u . t, u . o, w_n]`: slip along `t` and `o` (m per unit of task
    /// motion) and spin about `n` (rad per unit of task motion).
    pub slip: [f64; 3],
    /// The mode decided; `None` for a `fixed` support (a joint has no mode).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mode: Option<ModeKind>,
}

impl Screw {
    /// The task's motion twist of docs/contact-modes.md, in the frame of the screw:
    /// a translation along `l` (`v = l`, `omega = 0`) for a pure-force task
    /// (`h = 0`), a rotation about the axis (`omega = l`, `v = q x l`, the
    /// velocity of the origin) for a pure-moment task (`h = inf`). `None` for
    /// any other finite pitch: such a twist must be given.
    #[must_use]
    pub fn task_motion_twist(&self) -> Option<Twist> {
        let l = self.direction.into_inner();
        match self.pitch {
            Pitch::Finite(0.0) => Some(Twist::new(l, Vector3::zeros())),
            Pitch::Finite(_) => None,
            Pitch::Infinite => Some(Twist::new(self.point_m.cross(&l), l)),
        }
    }
}

/// How the motion `twist` (in `{b}`) moves `contact`: `(u_n, [u . t, u . o, w_n])`.
#[must_use]
pub fn contact_velocity(contact: &Contact, twist: &Twist) -> (f64, [f64; 3]) {
    let r = contact.body_from_contact.rotation;
    let (t, o, n) = (r * Vector3::x(), r * Vector3::y(), r * Vector3::z());
    let u = twist.linear + twist.angular.cross(&contact.position());
    (u.dot(&n), [u.dot(&t), u.dot(&o), twist.angular.dot(&n)])
}

/// The mode of a contact of `model` moving at `(u_n, slip)` (see
/// [`contact_velocity`]), with the tolerance `tol`: the rules of docs/contact-modes.md. `None` for a `fixed` support.
#[must_use]
pub fn mode_of(model: &ContactModel, normal_velocity: f64, slip: [f64; 3], tol: f64) -> Option<ContactMode> {
    let spin = match model {
        ContactModel::Fixed(_) => return None,
        ContactModel::Sfce(fr) => fr.e_n_m * slip[2],
        ContactModel::Pcwf(_) | ContactModel::Frictionless => 0.0,
    };
    Some(if normal_velocity > tol {
        ContactMode::Separating
    } else if normal_velocity < -tol {
        ContactMode::Blocked
    } else if (slip[0] * slip[0] + slip[1] * slip[1] + spin * spin).sqrt() > tol {
        ContactMode::Sliding { slip }
    } else {
        ContactMode::Sticking
    })
}

/// `problem` with every environment contact's mode derived from the task's
/// motion `twist` (`[v; omega]` in `{b}`, per unit of task motion) with the
/// tolerance `tol` (see [`MODE_TOLERANCE`]), replacing any mode it had; and
/// per environment contact, in order, the figures the decision used.
/// `fixed` supports keep no mode. Errors for a non-finite twist or a
/// tolerance that is negative or not finite.
pub fn modes_from_twist(
    problem: &GraspProblem,
    twist: &Twist,
    tol: f64,
) -> Result<(GraspProblem, Vec<ContactMotion>), MetricError> {
    if !twist.to_vector().iter().all(|v| v.is_finite()) {
        return Err(MetricError::Invalid { field: "task.twist".into(), message: "must be finite".into() });
    }
    if !(tol.is_finite() && tol >= 0.0) {
        return Err(MetricError::Invalid {
            field: "task.mode_tolerance".into(),
            message: format!("must be a finite number >= 0 (m per unit of task motion), got {tol}"),
        });
    }
    let mut out = problem.clone();
    let mut motions = Vec::with_capacity(out.environment.len());
    for c in &mut out.environment {
        let (normal_velocity, slip) = contact_velocity(c, twist);
        let mode = mode_of(&c.model, normal_velocity, slip, tol);
        if let Some(m) = mode {
            c.mode = m;
        }
        motions.push(ContactMotion { name: c.name.clone(), normal_velocity, slip, mode: mode.map(|m| m.kind()) });
    }
    Ok((out, motions))
}

/// The contact-frame wrench direction `d` of a sliding contact: its wrench
/// is `f_n d`, `f_n >= 0`. By maximum dissipation the friction lies on the
/// cone's boundary against the generalized slip `s` (`E = diag(e_t, e_o[,
/// e_n])`): `d = [-mu e_t^2 s_t/|Es|, -mu e_o^2 s_o/|Es|, 1, 0, 0, -mu e_n^2
/// w_n/|Es|]` (the last for `sfce` only; `pcwf` has no `m_n`, a frictionless
/// contact only `f_n`).
///
/// With an `sfce` torsion cap `sigma` that this friction moment exceeds
/// (`mu e_n^2 |w_n| / |Es| > sigma`), the most dissipative wrench of the
/// capped set lies on the cap: `m_n = -sign(w_n) sigma f_n`, and the
/// tangential force on the ellipse's slice there, `-r E_2^2 s_2 / |E_2 s_2|`
/// with `r = sqrt(mu^2 - (sigma/e_n)^2)` (zero without a tangential slip).
///
/// A slip the model does not read (zero `E s`) gives no friction: `[0, 0, 1, 0, 0, 0]`
/// ([`GraspProblem::validate`] rejects it for frictional models).
#[must_use]
pub fn sliding_direction(model: &ContactModel, slip: &[f64; 3]) -> [f64; 6] {
    let mut d = [0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
    let tangential = |fr: &Friction, r: f64, d: &mut [f64; 6]| {
        let (a, b) = (fr.e_t * slip[0], fr.e_o * slip[1]);
        let n = a.hypot(b);
        if n > 0.0 {
            d[0] = -r * fr.e_t * a / n;
            d[1] = -r * fr.e_o * b / n;
        }
    };
    match model {
        ContactModel::Frictionless | ContactModel::Fixed(_) => {}
        ContactModel::Pcwf(fr) => tangential(fr, fr.mu, &mut d),
        ContactModel::Sfce(fr) => {
            let (a, b, c) = (fr.e_t * slip[0], fr.e_o * slip[1], fr.e_n_m * slip[2]);
            let n = (a * a + b * b + c * c).sqrt();
            if n == 0.0 {
                return d;
            }
            let m_n = -fr.mu * fr.e_n_m * c / n;
            match fr.sigma_m {
                Some(sigma) if m_n.abs() > sigma => {
                    // sigma < |m_n| <= mu e_n, so the slice's radius is real and positive
                    let r = (fr.mu * fr.mu - (sigma / fr.e_n_m).powi(2)).max(0.0).sqrt();
                    tangential(fr, r, &mut d);
                    d[5] = -sigma * slip[2].signum();
                }
                _ => {
                    d[0] = -fr.mu * fr.e_t * a / n;
                    d[1] = -fr.mu * fr.e_o * b / n;
                    d[5] = m_n;
                }
            }
        }
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::contact_frame;

    fn fr(mu: f64, e: [f64; 3], sigma: Option<f64>) -> Friction {
        Friction { mu, e_t: e[0], e_o: e[1], e_n_m: e[2], sigma_m: sigma }
    }

    #[test]
    fn sliding_friction_opposes_the_slip_on_the_ellipse() {
        // pcwf, anisotropic: (f_t/e_t)^2 + (f_o/e_o)^2 = (mu f_n)^2 and f . s < 0 maximal
        let m = ContactModel::Pcwf(fr(0.4, [2.0, 0.5, 1.0], None));
        let s = [0.3, -0.7, 9.0];
        let d = sliding_direction(&m, &s);
        assert!(((d[0] / 2.0).hypot(d[1] / 0.5) - 0.4).abs() < 1e-12, "{d:?}");
        assert_eq!((d[2], d[5]), (1.0, 0.0), "pcwf: no m_n");
        // no other point of the ellipse dissipates more
        let best = -(d[0] * s[0] + d[1] * s[1]);
        for k in 0..360 {
            let a = f64::from(k).to_radians();
            let (ft, fo) = (0.4 * 2.0 * a.cos(), 0.4 * 0.5 * a.sin());
            assert!(-(ft * s[0] + fo * s[1]) <= best + 1e-12);
        }
        // sfce with spin: on the 3-d ellipsoid
        let m = ContactModel::Sfce(fr(0.3, [1.0, 1.0, 0.05], None));
        let d = sliding_direction(&m, &[1.0, 0.0, 20.0]);
        assert!(((d[0]).hypot(d[1]).hypot(d[5] / 0.05) - 0.3).abs() < 1e-12, "{d:?}");
        assert!(d[0] < 0.0 && d[5] < 0.0);
        // E s = (1, 0, 1): half of mu along each
        assert!((d[0] + 0.3 / 2f64.sqrt()).abs() < 1e-12);
        assert!((d[5] + 0.3 * 0.05 / 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn a_binding_torsion_cap_moves_the_wrench_onto_the_cap() {
        // pure spin: m_n = -mu e_n f_n without a cap, -sigma f_n with a smaller one
        let m = ContactModel::Sfce(fr(0.5, [1.0, 1.0, 0.04], Some(0.01)));
        let d = sliding_direction(&m, &[0.0, 0.0, -3.0]);
        assert_eq!(d, [0.0, 0.0, 1.0, 0.0, 0.0, 0.01]);
        // slip and spin with E s = (1, 0, 1): uncapped m_n = 0.5 * 0.04 / sqrt 2 = 0.01414 > 0.01
        let d = sliding_direction(&m, &[1.0, 0.0, 25.0]);
        let r = (0.25f64 - (0.01f64 / 0.04).powi(2)).sqrt();
        assert!((d[0] + r).abs() < 1e-12 && (d[5] + 0.01).abs() < 1e-15, "{d:?}");
        // a cap above the ellipse's moment changes nothing
        let loose = ContactModel::Sfce(fr(0.5, [1.0, 1.0, 0.04], Some(0.1)));
        let free = ContactModel::Sfce(fr(0.5, [1.0, 1.0, 0.04], None));
        assert_eq!(sliding_direction(&loose, &[1.0, 0.0, 25.0]), sliding_direction(&free, &[1.0, 0.0, 25.0]));
    }

    #[test]
    fn modes_follow_the_normal_velocity_then_the_slip() {
        let pcwf = ContactModel::Pcwf(Friction::isotropic(0.5, 1.0));
        let sfce = ContactModel::Sfce(Friction::isotropic(0.5, 0.01));
        assert_eq!(mode_of(&pcwf, 1e-6, [1.0, 0.0, 0.0], 1e-9), Some(ContactMode::Separating));
        assert_eq!(mode_of(&pcwf, -1e-6, [0.0, 0.0, 0.0], 1e-9), Some(ContactMode::Blocked));
        assert_eq!(mode_of(&pcwf, 1e-10, [0.0, 0.0, 5.0], 1e-9), Some(ContactMode::Sticking), "a point ignores spin");
        assert_eq!(mode_of(&sfce, 0.0, [0.0, 0.0, 5.0], 1e-9), Some(ContactMode::Sliding { slip: [0.0, 0.0, 5.0] }));
        // the spin counts scaled by e_n: 0.01 * 5e-8 = 5e-10 < 1e-9
        assert_eq!(mode_of(&sfce, 0.0, [0.0, 0.0, 5e-8], 1e-9), Some(ContactMode::Sticking));
        assert_eq!(mode_of(&ContactModel::Fixed([crate::Component::Free; 6]), 1.0, [0.0; 3], 1e-9), None);
    }

    #[test]
    fn the_task_motion_twist_moves_points_on_the_axis_nowhere() {
        let q = Vector3::new(-0.15, 0.0, -0.05);
        let s = Screw::new(-Vector3::y(), q, Pitch::Infinite).unwrap();
        let tw = s.task_motion_twist().unwrap();
        let on_axis = Contact::new("e", contact_frame(q + Vector3::y(), Vector3::z(), None).unwrap(), pcwf());
        let (u_n, slip) = contact_velocity(&on_axis, &tw);
        assert!(u_n.abs() < 1e-15 && slip.iter().all(|v| v.abs() < 1e-15));
        // the far edge 0.3 m away along x lifts at 0.3 m/rad
        let far = Contact::new("f", contact_frame(q + 0.3 * Vector3::x(), Vector3::z(), None).unwrap(), pcwf());
        assert!((contact_velocity(&far, &tw).0 - 0.3).abs() < 1e-15);
        let force = Screw::new(Vector3::x(), q, Pitch::Finite(0.0)).unwrap();
        assert_eq!(force.task_motion_twist(), Some(Twist::new(Vector3::x(), Vector3::zeros())));
        assert_eq!(Screw::new(Vector3::x(), q, Pitch::Finite(0.01)).unwrap().task_motion_twist(), None);
    }

    fn pcwf() -> ContactModel {
        ContactModel::Pcwf(Friction::isotropic(0.25, 1.0))
    }
}
