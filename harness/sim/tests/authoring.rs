//! Issue 17's simulation defects, each named after what broke: a light lid
//! that spins past pi wrapped its rotation (`displacement -2.877e0 rad`, so
//! poses with `eta > 0` "did not move"); a horizon that lets the object turn
//! further than the motion's step; a free body with no acceleration check.

use grasp_sim::measure_pose;
use grasp_sim::prelude::*;
use nalgebra::{Isometry3, Vector3};

/// A 50 g lid (radius 4 cm, rapier's cylinder axis y) on a hinge about y,
/// turned by a pure moment `eta` about y: `I = m r^2 / 2 = 4e-5 kg·m²`.
fn lid(eta: f64) -> PoseCheck {
    let lid = SimObject::new(SimShape::Cylinder { half_height_m: 0.006, radius_m: 0.04 }, 0.05, Isometry3::identity())
        .with_weight_neglected(true);
    let turn = FingerLoad::new("fingers", Isometry3::identity(), [0.0, 0.0, 0.0, 0.0, eta, 0.0]);
    let task = TaskScrew::moment(Vector3::y(), Vector3::zeros()).unwrap();
    PoseCheck::new(lid, vec![turn], task, eta).with_support(Support::hinge(
        Vector3::zeros(),
        Vector3::y(),
        0.0,
        0.0,
        0.0,
    ))
}

#[test]
fn a_light_lid_spinning_past_pi_does_not_wrap_its_rotation() {
    // eta / I = 0.62 / 4e-5 = 15500 rad/s²: 19.4 rad in 50 ms, three turns
    let m = measure_pose(&lid(0.62), &SimSettings::default()).unwrap();
    let want = 0.5 * 0.62 / 4e-5 * 0.05 * 0.05;
    assert!(m.task_displacement > 2.0 * std::f64::consts::TAU, "{}", m.task_displacement);
    assert!((m.task_displacement - want).abs() < 0.02 * want, "{} vs {want}", m.task_displacement);
    assert!((m.rotation_rad.y - m.task_displacement).abs() < 1e-9 * want, "{:?}", m.rotation_rad);
    // and the verdict: eta > 0 bracketed, not "did not move"
    let report = validate_pose(&lid(0.62), &SimSettings::default()).unwrap();
    assert_eq!(report.verdict.kind, VerdictKind::Pass, "{}", report.verdict.reason);
}

#[test]
fn where_the_horizon_turns_further_than_a_motion_step_the_check_shortens_it() {
    let step = 3f64.to_radians();
    let mut check = lid(0.62);
    check.motion_step = Some(step);
    let report = validate_pose(&check, &SimSettings::default()).unwrap();
    assert_eq!(report.verdict.kind, VerdictKind::Pass, "{}", report.verdict.reason);
    let h = report.horizon_shortened.as_ref().expect("the horizon is shortened, and says so");
    assert_eq!(h.configured_horizon_s, 0.05);
    assert!(h.horizon_s < 0.05 && (report.horizon_s - h.horizon_s).abs() < 1e-12, "{h:?}");
    assert!(h.configured_displacement > step && h.reason.contains("motion's step"), "{h:?}");
    let bracket = report.bracket.as_ref().unwrap();
    assert!(bracket.forward.displacement.abs() <= step && bracket.backward.displacement.abs() <= step, "{bracket:?}");
    // a heavy lid stays within the step: the configured horizon is kept
    let mut slow = lid(0.62);
    slow.object.mass_kg = 50.0;
    slow.motion_step = Some(step);
    let report = validate_pose(&slow, &SimSettings::default()).unwrap();
    assert!(report.horizon_shortened.is_none() && report.horizon_s == 0.05);
}

/// A 1 kg ball on nothing, pushed by 2 N along +x (and, when `spurious`, a
/// moment about z the metric's balance does not have).
fn ball(spurious_nm: f64) -> PoseCheck {
    let ball =
        SimObject::new(SimShape::Sphere { radius_m: 0.05 }, 1.0, Isometry3::identity()).with_weight_neglected(true);
    let push = FingerLoad::new("f", Isometry3::identity(), [2.0, 0.0, 0.0, 0.0, 0.0, spurious_nm]);
    PoseCheck::new(ball, vec![push], TaskScrew::force(Vector3::x(), Vector3::zeros()).unwrap(), 2.0)
}

#[test]
fn a_free_body_gets_a_quantitative_acceleration_check() {
    let report = validate_pose(&ball(0.0), &SimSettings::default()).unwrap();
    assert_eq!(report.verdict.kind, VerdictKind::Pass, "{}", report.verdict.reason);
    let b = report.bracket.as_ref().unwrap();
    assert!(b.forward.spatial_accel_error.unwrap() < 1e-9 && b.backward.spatial_accel_error.unwrap() < 1e-9);
    assert!(report.verdict.reason.contains("M^-1 w"), "{}", report.verdict.reason);
    // the same push with a moment the metric did not balance: it still moves forward along x (the old
    // direction-only check passed), but it also spins, which M^-1 (eta - r) w does not predict
    let report = validate_pose(&ball(0.01), &SimSettings::default()).unwrap();
    assert_eq!(report.verdict.kind, VerdictKind::Fail, "{}", report.verdict.reason);
    assert!(report.verdict.reason.contains("spatial acceleration"), "{}", report.verdict.reason);
}
