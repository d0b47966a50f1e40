//! The door handle of docs/paper-tasks.md against its closed form.
//!
//! Derivation. `{b}` sits at the hinge, the task is a pure moment about
//! `l = -z`, so only the z row of the equilibrium matters: the hinge supplies
//! every other component freely, and its z moment is the spring's `+k_t theta`
//! (it resists the turn about -z). With `eta` the moment about -z,
//!
//!     tau_z(c1) + tau_z(c2) + k_t theta = -eta.
//!
//! c1 = (x_c, H/2, 0), n = -y, t = +x, o = n x t = +z. Its normal force
//! `-f_n1 y` gives `tau_z = -x_c f_n1`, its t-friction `f_t1 x` gives
//! `tau_z = -(H/2) f_t1`; the o-friction (along z) and the torsion m_n (about
//! y) give no z moment. c2 = (x_c, -H/2, 0), n = +y, t = +x: `tau_z = +x_c f_n2
//! + (H/2) f_t2`. Hence
//!
//!     eta = x_c f_n1 + (H/2) f_t1 - x_c f_n2 - (H/2) f_t2 - k_t theta,
//!
//! maximised with |f_t| <= mu f_n, 0 <= f_n <= 20 N: c1 best at f_n1 = 20,
//! f_t1 = mu f_n1; c2 contributes f_n2 (mu H/2 - x_c) with f_t2 = -mu f_n2,
//! worth using only when x_c < mu H/2 = 4 mm. So
//!
//!     eta(x_c, theta) = 20 (x_c + mu H/2) + 20 max(0, mu H/2 - x_c) - k_t theta.
//!
//! At x_c = 0: eta = 0.16 - 0.6 theta, zero at theta = 0.2667 rad = 15.28 deg.

mod common;

use common::*;
use grasp_metric::prelude::*;

fn closed_form(x_c: f64, theta: f64) -> f64 {
    let a = DOOR_MU * DOOR_H / 2.0;
    DOOR_FN_MAX * (x_c + a) + DOOR_FN_MAX * (a - x_c).max(0.0) - DOOR_K_T * theta
}

#[test]
fn door_handle_equals_closed_form_to_1e6() {
    let mut solver = MetricSolver::new(MetricSettings::default()).unwrap();
    for &x_c in &[0.0, 0.002, 0.05, 0.10, 0.15, 0.20] {
        for deg in [0.0, 1.0, 10.0, 15.0, 30.0, 45.0, 60.0] {
            let theta = f64::to_radians(deg);
            let s = solver.solve(&door(x_c, theta)).unwrap();
            assert_eq!(*s.status(), MetricStatus::Optimal, "x_c={x_c} theta={deg}");
            let eta = s.eta().unwrap();
            let expected = closed_form(x_c, theta);
            assert!((eta - expected).abs() < 1e-6, "x_c={x_c} theta={deg}: eta {eta} vs closed form {expected}");
        }
    }
}

#[test]
fn door_handle_contact_wrenches_match_the_derivation() {
    let s = solve(&door(0.10, 0.3), &MetricSettings::default()).unwrap();
    let c1 = s.fingers[0].wrench_contact;
    let c2 = s.fingers[1].wrench_contact;
    assert!((c1[2] - 20.0).abs() < 1e-6, "c1 presses at its limit: {c1:?}");
    assert!((c1[0] - 4.0).abs() < 1e-5, "c1 friction at mu f_n along +x: {c1:?}");
    assert!(c2[2].abs() < 1e-6, "c2 carries no normal force for x_c > mu H / 2: {c2:?}");
    // The hinge's z moment is the spring's, held at its value.
    let hinge = &s.environment[0];
    assert!((hinge.wrench_contact[5] - 0.6 * 0.3).abs() < 1e-12);
    // The hinge balances the finger force: f_hinge = -f_c1 - f_c2 in {b}.
    for k in 0..3 {
        let sum = s.fingers[0].wrench_body[k] + s.fingers[1].wrench_body[k] + hinge.wrench_body[k];
        assert!(sum.abs() < 1e-6, "force balance component {k}: {sum}");
    }
}

#[test]
fn both_contacts_share_the_work_at_x_c_zero() {
    let s = solve(&door(0.0, 0.0), &MetricSettings::default()).unwrap();
    assert!((s.eta().unwrap() - 0.16).abs() < 1e-6);
    let (c1, c2) = (s.fingers[0].wrench_contact, s.fingers[1].wrench_contact);
    assert!((c1[2] - 20.0).abs() < 1e-5 && (c2[2] - 20.0).abs() < 1e-5, "{c1:?} {c2:?}");
    assert!((c1[0] - 4.0).abs() < 1e-5 && (c2[0] + 4.0).abs() < 1e-5, "{c1:?} {c2:?}");
}

#[test]
fn door_handle_at_x_c_zero_goes_negative_past_the_crossing() {
    let theta_zero = 0.16 / 0.6;
    let before = solve(&door(0.0, theta_zero - 0.01), &MetricSettings::default()).unwrap();
    let after = solve(&door(0.0, theta_zero + 0.01), &MetricSettings::default()).unwrap();
    assert!(before.eta().unwrap() > 0.0);
    assert_eq!(*after.status(), MetricStatus::Optimal, "a negative eta is still a result");
    assert!((after.eta().unwrap() + 0.006).abs() < 1e-6, "{:?}", after.eta());
}
