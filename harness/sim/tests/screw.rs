//! A ball on a screw joint (docs/simulation.md's bracket on a helical support):
//! the metric's `eta` with the thread's coupling is what the simulation
//! confirms, and without the advance (pitch 0 in rapier) it is not.
//!
//! The joint: axis +z through the ball's centre, pitch `p` (m/rad). A pcwf
//! finger at `(r, 0, 0)` pressing along -x turns it about +z with its
//! friction (`r mu f_n`); the weight along -z does `-m g p` of power along
//! the screw twist `[p z; z]`. The task is a pure moment about +z, so
//! `eta = r mu fn_max - m g p`.

use grasp_metric::prelude::*;
use grasp_sim::*;
use nalgebra::{Isometry3, Vector3};

const R: f64 = 0.02;
const MASS: f64 = 0.5;
const MU: f64 = 0.5;
const FN_MAX: f64 = 10.0;
const PITCH: f64 = 0.002;
const G: f64 = 9.81;

fn problem() -> GraspProblem {
    let task = Screw::new(Vector3::z(), Vector3::zeros(), Pitch::Infinite).unwrap();
    let mut p = GraspProblem::new(task);
    let frame = contact_frame(Vector3::new(R, 0.0, 0.0), -Vector3::x(), Some(Vector3::y())).unwrap();
    let friction = Friction { mu: MU, e_t: 1.0, e_o: 1.0, e_n_m: 0.01, sigma_m: None };
    p.fingers = vec![Contact::new("f", frame, ContactModel::Pcwf(friction)).with_fn_max(FN_MAX)];
    let mut joint = [Component::Free; 6];
    joint[2] = Component::Helical { pitch_m_per_rad: PITCH };
    joint[5] = Component::Value(0.0);
    p.environment = vec![Contact::new("thread", Isometry3::identity(), ContactModel::Fixed(joint))];
    p.external = Wrench::new(Vector3::new(0.0, 0.0, -MASS * G), Vector3::zeros());
    p
}

fn check(sim_pitch: f64) -> (PoseCheck, f64) {
    let problem = problem();
    let solution = solve(&problem, &MetricSettings::default()).unwrap();
    let eta = solution.eta().unwrap();
    let loads = solution
        .fingers
        .iter()
        .zip(&problem.fingers)
        .map(|(w, c)| FingerLoad::new(w.name.clone(), c.body_from_contact, w.wrench_contact))
        .collect();
    let object = SimObject::new(SimShape::Sphere { radius_m: R }, MASS, Isometry3::identity());
    let screw =
        Support::Screw { anchor_m: Vector3::zeros(), axis: Vector3::z(), pitch_m_per_rad: sim_pitch, angle_rad: 0.0 };
    let task = TaskScrew::moment(Vector3::z(), Vector3::zeros()).unwrap();
    (PoseCheck::new(object, loads, task, eta).with_support(screw), eta)
}

#[test]
fn the_bracket_confirms_eta_on_a_screw_joint() {
    let (check, eta) = check(PITCH);
    assert!((eta - (MU * FN_MAX * R.hypot(PITCH) - MASS * G * PITCH)).abs() < 1e-7, "{eta}");
    let r = validate_pose(&check, &SimSettings::default()).unwrap();
    assert_eq!(r.constraint, Constraint::Screw);
    // I_eff = I + m p^2 along the unit screw twist
    let i_eff = 0.4 * MASS * R * R + MASS * PITCH * PITCH;
    assert!((r.effective_inertia.unwrap() - i_eff).abs() < 1e-12, "{:?}", r.effective_inertia);
    assert_eq!(r.verdict.kind, VerdictKind::Pass, "{}", r.verdict.reason);
    let b = r.bracket.as_ref().unwrap();
    assert!(b.forward.accel_error.unwrap() <= r.tolerances.bracket_accel, "{b:?}");
}

/// Negative controls: the advance left out of the simulation (its weight
/// then does no work and the ball turns too fast), and `eta` overstated by 5%.
#[test]
fn the_bracket_fails_without_the_advance_or_with_an_overstated_eta() {
    let (no_advance, _) = check(0.0);
    let r = validate_pose(&no_advance, &SimSettings::default()).unwrap();
    assert_eq!(r.verdict.kind, VerdictKind::Fail, "{}", r.verdict.reason);
    assert!(r.verdict.reason.contains("acceleration"), "{}", r.verdict.reason);
    let (mut over, eta) = check(PITCH);
    over.eta = 1.05 * eta;
    let r = validate_pose(&over, &SimSettings::default()).unwrap();
    assert_eq!(r.verdict.kind, VerdictKind::Fail, "{}", r.verdict.reason);
    assert!(r.verdict.reason.contains("acceleration"), "{}", r.verdict.reason);
}
