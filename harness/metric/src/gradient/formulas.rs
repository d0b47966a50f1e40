//! The derivatives themselves, by the envelope theorem: at a unique
//! primal-dual optimum the derivative of the optimal value with respect to
//! any datum is the derivative of the Lagrangian there, the point and the
//! multipliers held. With `xi` the equilibrium's multiplier (a twist in
//! `{b}`, see `crate::socp::duals`) and `z` the inequality rows':
//!
//! - equilibrium `sum_i Ad_i w_i - eta w_task + f_ext = 0`, `w_i` contact
//!   `i`'s wrench in its frame: `d eta = xi . d(...)`. So `d eta / d f_ext =
//!   xi`; a contact at `p` with frame `R` and wrench `(F, M) = (R f, R m)`
//!   gives `d eta / d p = F x omega` and, for the frame turned by a small
//!   rotation `theta`, `d eta / d theta = F x v_p + M x omega` (`v_p = v +
//!   omega x p`, `xi = [v; omega]`); the task `-eta xi . d w_task`.
//! - a row `G_r x <= h_r` with multiplier `z_r`: `d eta = -z_r d(G_r x -
//!   h_r)`: `+z` per unit of `fn_max`, `-z` of `fn_min`; a cone's `(mu f_n,
//!   f_t / e_t, ...)` gives `z_0 f_n` for `mu` and `-z_k f_k / e_k^2` for `e_k`.
//! - a sliding contact's friction acts through its direction `d`:
//!   `f_n xi_c . d d / d coefficient` (`xi_c` the twist in its frame).
//!
//! Modes are held: a sliding contact keeps its slip in its own frame, a
//! separating one carries nothing (all its derivatives are 0). A
//! manipulator's `J` is data in `{c}`, held as the frame turns.

use nalgebra::{Matrix3, Vector3, Vector6};

use crate::contact::{Component, Contact, ContactModel, COMPONENT_NAMES};
use crate::contact_mode::ContactMode;
use crate::problem::GraspProblem;
use crate::screw::Pitch;
use crate::socp::{Multipliers, RowTag};

use super::report::{ContactGradient, ManipulatorGradient, TaskGradient};
use super::sliding::sliding_derivatives;

/// `xi` in a contact's frame: `[R^T v_p; R^T omega]`, so that `xi . Ad w =
/// xi_c . w` for a wrench `w` in the frame.
fn twist_in_contact(c: &Contact, xi: &Vector6<f64>) -> (Matrix3<f64>, Vector3<f64>, Vector3<f64>, Vector6<f64>) {
    let r = c.body_from_contact.rotation.to_rotation_matrix().into_inner();
    let omega = xi.fixed_rows::<3>(3).into_owned();
    let v_p = xi.fixed_rows::<3>(0) + omega.cross(&c.position());
    let (a, b) = (r.transpose() * v_p, r.transpose() * omega);
    (r, v_p, omega, Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z))
}

fn dot6(a: &Vector6<f64>, b: &[f64; 6]) -> f64 {
    (0..6).map(|k| a[k] * b[k]).sum()
}

/// Every derivative of contact `ci` (fingers first) whose wrench in its
/// frame is `w`, before any is withheld for degeneracy.
pub(super) fn contact(
    problem: &GraspProblem,
    kkt: &Multipliers,
    ci: usize,
    c: &Contact,
    w: &[f64; 6],
) -> ContactGradient {
    let (r, v_p, omega, xi_c) = twist_in_contact(c, &kkt.xi);
    let force = r * Vector3::new(w[0], w[1], w[2]);
    let moment = r * Vector3::new(w[3], w[4], w[5]);
    let position = force.cross(&omega);
    let theta = force.cross(&v_p) + moment.cross(&omega);
    let (t, o, n) = (r.column(0).into_owned(), r.column(1).into_owned(), r.column(2).into_owned());
    let normal = t * theta.dot(&o) - o * theta.dot(&t);
    let tangent = o * theta.dot(&n);
    let rows = |want: &dyn Fn(&RowTag) -> bool| -> f64 {
        kkt.nonneg.iter().filter(|(tag, _)| want(tag)).map(|(_, z)| z).sum()
    };
    let f_n = w[2];
    let (mut mu, mut e, mut sigma) = (0.0, [0.0; 3], 0.0);
    match (&c.model, c.mode) {
        (ContactModel::Sfce(fr) | ContactModel::Pcwf(fr), ContactMode::Sliding { slip }) => {
            let d = sliding_derivatives(&c.model, &slip).expect("a frictional model");
            mu = f_n * dot6(&xi_c, &d.mu);
            for (ej, dj) in e.iter_mut().zip(&d.e) {
                *ej = f_n * dot6(&xi_c, dj);
            }
            sigma = if fr.sigma_m.is_some() { f_n * dot6(&xi_c, &d.sigma) } else { 0.0 };
        }
        (ContactModel::Sfce(fr) | ContactModel::Pcwf(fr), _) => {
            if let Some(cone) = kkt.cones.iter().find(|cone| cone.contact == ci) {
                let z = &cone.z;
                mu = z[0] * f_n;
                e[0] = -z[1] * w[0] / (fr.e_t * fr.e_t);
                e[1] = -z[2] * w[1] / (fr.e_o * fr.e_o);
                if z.len() == 4 {
                    e[2] = -z[3] * w[5] / (fr.e_n_m * fr.e_n_m);
                }
            }
            sigma = f_n * rows(&|tag| matches!(tag, RowTag::TorsionCap { contact, .. } if *contact == ci));
        }
        _ => {}
    }
    let frictional = match &c.model {
        ContactModel::Sfce(fr) => Some((3, fr.sigma_m.is_some())),
        ContactModel::Pcwf(_) => Some((2, false)),
        _ => None,
    };
    let fn_max = rows(&|tag| *tag == RowTag::FnMax { contact: ci });
    let fn_min = -rows(&|tag| *tag == RowTag::FnMin { contact: ci });
    let mut held = std::collections::BTreeMap::new();
    let mut bounds = std::collections::BTreeMap::new();
    if let ContactModel::Fixed(components) = &c.model {
        let manipulator = problem.manipulators.iter().position(|m| m.finger == ci);
        for (k, comp) in components.iter().enumerate() {
            match comp {
                Component::Value(_) => {
                    let mut d = xi_c[k];
                    if let Some(mi) = manipulator {
                        let torque = torque_multipliers(kkt, mi, problem.manipulators[mi].joints());
                        let jac = &problem.manipulators[mi].jacobian;
                        d += (0..jac.ncols()).map(|q| torque[q] * jac[(k, q)]).sum::<f64>();
                    }
                    held.insert(COMPONENT_NAMES[k].to_string(), Some(d));
                }
                Component::Boxed { .. } => {
                    let lo = -rows(&|tag| *tag == RowTag::BoxMin { contact: ci, component: k });
                    let hi = rows(&|tag| *tag == RowTag::BoxMax { contact: ci, component: k });
                    bounds.insert(COMPONENT_NAMES[k].to_string(), Some([lo, hi]));
                }
                Component::Free | Component::Helical { .. } => {}
            }
        }
    }
    ContactGradient {
        name: c.name.clone(),
        position: Some(position.into()),
        normal: Some(normal.into()),
        tangent: Some(tangent.into()),
        rotation: Some(theta.into()),
        mu: frictional.map(|_| Some(mu)),
        e: frictional.map(|(k, _)| Some(e[..k].to_vec())),
        sigma: frictional.and_then(|(_, cap)| cap.then_some(Some(sigma))),
        fn_max: c.fn_max_n.map(|_| Some(fn_max)),
        fn_min: c.fn_min_n.map(|_| Some(fn_min)),
        held,
        bounds,
    }
}

/// Per joint of manipulator `mi`, `z_min - z_max` of its torque rows: what
/// `eta` gains per unit of torque added to `J^T f + g` (0 for a joint
/// without a finite limit).
fn torque_multipliers(kkt: &Multipliers, mi: usize, joints: usize) -> Vec<f64> {
    let mut out = vec![0.0; joints];
    for (tag, z) in &kkt.nonneg {
        match *tag {
            RowTag::TorqueMax { manipulator, joint } if manipulator == mi => out[joint] -= z,
            RowTag::TorqueMin { manipulator, joint } if manipulator == mi => out[joint] += z,
            _ => {}
        }
    }
    out
}

/// The derivatives of manipulator `mi` whose finger's wrench in its frame is `w`.
pub(super) fn manipulator(problem: &GraspProblem, kkt: &Multipliers, mi: usize, w: &[f64; 6]) -> ManipulatorGradient {
    let m = &problem.manipulators[mi];
    let k = m.joints();
    let (mut lo, mut hi) = (vec![0.0; k], vec![0.0; k]);
    for (tag, z) in &kkt.nonneg {
        match *tag {
            RowTag::TorqueMax { manipulator, joint } if manipulator == mi => hi[joint] += z,
            RowTag::TorqueMin { manipulator, joint } if manipulator == mi => lo[joint] -= z,
            _ => {}
        }
    }
    let gain = torque_multipliers(kkt, mi, k);
    ManipulatorGradient {
        finger: problem.fingers[m.finger].name.clone(),
        torque_min: Some(lo),
        torque_max: Some(hi),
        gravity_torque: Some(gain.clone()),
        jacobian: Some((0..6).map(|row| gain.iter().map(|g| g * w[row]).collect()).collect()),
    }
}

/// The task screw's derivatives and the external wrench's.
pub(super) fn task(problem: &GraspProblem, kkt: &Multipliers) -> (TaskGradient, [f64; 6]) {
    let l = problem.task.direction.into_inner();
    let (v, omega) = (kkt.xi.fixed_rows::<3>(0).into_owned(), kkt.xi.fixed_rows::<3>(3).into_owned());
    let eta = kkt.eta;
    let (direction, point, pitch) = match problem.task.pitch {
        Pitch::Finite(h) => {
            let q = problem.task.point_m;
            (-eta * (v + omega.cross(&q) + omega * h), -eta * l.cross(&omega), Some(Some(-eta * omega.dot(&l))))
        }
        Pitch::Infinite => (-eta * omega, Vector3::zeros(), None),
    };
    let direction = direction - l * l.dot(&direction);
    let gradient = TaskGradient { direction: Some(direction.into()), point: Some(point.into()), pitch };
    (gradient, kkt.xi.into())
}
