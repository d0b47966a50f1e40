//! Cuboid pivoting about its bottom edge on the ground (SPEC section 5), task
//! `lift` (a moment about `-y`). The edge vertices are the sticking contacts;
//! the supports leave the rotation about the edge, so
//! `alpha'' = eta / I_edge`, `I_edge = m (L^2 + H^2) / 3`.
//!
//! Where the quasi-static optimum puts the edge forces on the boundary of
//! their cone, accelerating at `eta / I_edge` from rest adds the inertial
//! force `m a_com` and may push them out: the edge then slips. That is a
//! disagreement between the quasi-static model and the dynamics, reported as
//! `model_disagrees` with the friction ratio the motion would need.

mod common;

use common::*;
use grasp_sim::*;

#[test]
fn lift_turns_the_cuboid_about_its_edge_at_eta_over_i_edge_without_slip() {
    let settings = SimSettings::default();
    let (mut passed, mut disagree) = (0, 0);
    for x_e in [0.0, 0.06, 0.12] {
        for deg in (0..=85).step_by(5) {
            let (check, eta) = pivot_check(f64::from(deg).to_radians(), x_e);
            let r = validate_pose(&check, &settings).unwrap();
            assert_eq!(r.constraint, Constraint::StickingAxis);
            assert!((r.effective_inertia.unwrap() - i_edge()).abs() < 1e-9);
            let dynamic = r.dynamic_reaction.as_ref().unwrap();
            println!(
                "x_E {x_e:.2} alpha {deg:2}: eta {eta:+.4} accel {:.3} vs {:.3} slip {:.3} mm needs mu {:.3} -> {}",
                r.accel_measured,
                eta / i_edge(),
                r.max_slip_m * 1e3,
                dynamic.friction_ratio,
                r.verdict.kind.as_str()
            );
            assert_ne!(r.verdict.kind, VerdictKind::Fail, "x_E {x_e} alpha {deg}: {}", r.verdict.reason);
            if eta > 0.0 && dynamic.friction_ratio <= MU_GROUND {
                // the acceptance of issue 4: turns in the task direction, slip < 1 mm, accel within 5%
                assert_eq!(r.verdict.kind, VerdictKind::Pass, "x_E {x_e} alpha {deg}: {}", r.verdict.reason);
                assert!(r.task_displacement > 0.0 && r.rotation_rad.y < 0.0, "turned about -y");
                assert!(r.max_slip_m < 1e-3 && r.max_separation_m < 1e-3);
                assert!(r.accel_rel_error.unwrap() < 0.05);
                passed += 1;
            }
            if r.verdict.kind == VerdictKind::ModelDisagrees {
                assert!(dynamic.friction_ratio > MU_GROUND);
                disagree += 1;
            }
        }
    }
    println!("{passed} poses pass with the full check, {disagree} disagree (quasi-static vs dynamic)");
    assert!(passed >= 30, "{passed}");
}

/// At `alpha = 90 deg` the end face rests on the ground: its far edge, which
/// the metric does not model (SPEC models the pivot edge only), blocks the
/// lift. The check must not pass there; without slip it is not explained by
/// friction, so it is a plain `fail` naming the acceleration.
#[test]
fn at_90_degrees_the_unmodelled_face_edge_blocks_the_lift_and_the_check_says_so() {
    for x_e in [0.06, 0.12] {
        let (check, eta) = pivot_check(90_f64.to_radians(), x_e);
        assert!(eta > 1.0);
        let r = validate_pose(&check, &SimSettings::default()).unwrap();
        assert_eq!(r.verdict.kind, VerdictKind::Fail, "{}", r.verdict.reason);
        assert!(r.accel_measured < 0.3 * eta / i_edge(), "{}", r.verdict.reason);
        assert!(r.max_slip_m < 1e-3);
    }
}

/// The quasi-static/dynamic disagreement at `x_E = 0.4 L`, `alpha = 50 deg`, pinned.
#[test]
fn the_inertial_edge_slip_at_x_e_0_12_alpha_50_is_reported_with_figures() {
    let (check, eta) = pivot_check(50_f64.to_radians(), 0.12);
    let r = validate_pose(&check.clone().expecting(VerdictKind::ModelDisagrees), &SimSettings::default()).unwrap();
    assert_eq!(r.verdict.kind, VerdictKind::ModelDisagrees, "{}", r.verdict.reason);
    assert!(r.verdict.as_expected);
    let d = r.disagreement.as_ref().unwrap();
    let dynamic = r.dynamic_reaction.as_ref().unwrap();
    assert!((eta - 0.7335).abs() < 1e-3, "{eta}");
    // the metric keeps the edge on its cone (0.25); the motion needs about 0.44
    assert!((dynamic.model_friction_ratio.unwrap() - 0.25).abs() < 1e-3);
    assert!((d.required_friction_ratio.unwrap() - 0.438).abs() < 0.01, "{:?}", d.required_friction_ratio);
    assert_eq!(d.friction, Some(MU_GROUND));
    // the edge slips by millimetres and the cuboid turns faster than eta / I_edge
    assert!(r.max_slip_m > 2e-3 && r.max_slip_m < 5e-3, "{}", r.max_slip_m);
    assert!(d.sim_accel > 1.3 * d.model_accel, "{} vs {}", d.sim_accel, d.model_accel);
    // without the expectation the same pose is not as expected
    let r = validate_pose(&check, &SimSettings::default()).unwrap();
    assert!(!r.verdict.as_expected);
}

#[test]
fn eta_below_zero_does_not_lift() {
    for (x_e, deg) in [(0.0, 0.0), (0.0, 10.0), (0.0, 30.0)] {
        let (check, eta) = pivot_check(f64::to_radians(deg), x_e);
        assert!(eta < 0.0);
        let r = validate_pose(&check, &SimSettings::default()).unwrap();
        assert_eq!(r.verdict.kind, VerdictKind::Pass, "{}", r.verdict.reason);
        assert!(r.task_displacement <= r.tolerances.motion);
    }
}

/// Negative control: the check can fail.
#[test]
fn mirrored_or_wrong_frame_forces_fail_the_pivot_check() {
    let (check, _) = pivot_check(30_f64.to_radians(), 0.06);
    assert_eq!(validate_pose(&check, &SimSettings::default()).unwrap().verdict.kind, VerdictKind::Pass);
    // mirrored through the y-z plane of the contact frames: tangential force along -x
    let r = validate_pose(&mirrored(&check), &SimSettings::default()).unwrap();
    assert_eq!(r.verdict.kind, VerdictKind::Fail, "{}", r.verdict.reason);
    // the contact-frame wrench read as if it were in {b}
    let r = validate_pose(&wrong_frame(&check), &SimSettings::default()).unwrap();
    assert_eq!(r.verdict.kind, VerdictKind::Fail, "{}", r.verdict.reason);
}
