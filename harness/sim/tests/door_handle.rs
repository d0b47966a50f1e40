//! Door handle (docs/paper-tasks.md): a hinge at the origin of `{b}`, a torsion
//! spring `k_t = 0.6 N·m/rad` as a force-based joint motor, weight neglected.
//! The SOCP's optimal finger wrenches balance the spring exactly and add
//! `eta` about `-z`, so the hinge sees `eta`: `theta'' = eta / I_hinge`.

mod common;

use common::*;
use grasp_metric::prelude::*;
use grasp_sim::*;
use nalgebra::{Translation3, Vector3};

#[test]
fn eta_matches_the_closed_form_used_below() {
    for x_c in [0.0, 0.05, 0.10, 0.15, 0.20] {
        for deg in [0.0, 15.0, 30.0, 60.0] {
            let (_, eta) = door_check(x_c, f64::to_radians(deg));
            assert!((eta - door_eta_closed_form(x_c, deg.to_radians())).abs() < 1e-5, "x_c {x_c} theta {deg}: {eta}");
        }
    }
}

#[test]
fn positive_eta_turns_the_handle_about_minus_z_at_eta_over_i_hinge() {
    let settings = SimSettings::default();
    let mut checked = 0;
    for x_c in [0.0, 0.05, 0.10, 0.15, 0.20] {
        for deg in (0..=60).step_by(5) {
            let theta = f64::from(deg).to_radians();
            let (check, eta) = door_check(x_c, theta);
            if eta <= 0.0 {
                continue;
            }
            let r = validate_pose(&check, &settings).unwrap();
            assert_eq!(r.constraint, Constraint::Hinge);
            assert!((r.effective_inertia.unwrap() - i_hinge()).abs() < 1e-12);
            assert_eq!(r.verdict.kind, VerdictKind::Pass, "x_c {x_c} theta {deg}: {}", r.verdict.reason);
            // turned about -z: the rotation vector points along -z
            assert!(
                r.dynamic.rotation_rad.z < 0.0
                    && r.dynamic.rotation_rad.xy().norm() < 1e-9 * r.dynamic.rotation_rad.z.abs().max(1.0)
            );
            let err = (r.dynamic.accel_measured - eta / i_hinge()).abs() / (eta / i_hinge());
            assert!(
                err < 2e-3, // far inside the 5% tolerance: the force-based motor is the spring exactly
                "x_c {x_c} theta {deg}: accel {} vs {}",
                r.dynamic.accel_measured,
                eta / i_hinge()
            );
            checked += 1;
        }
    }
    assert!(checked > 50);
}

#[test]
fn negative_eta_does_not_turn_the_handle_in_the_task_direction() {
    // x_c = 0 crosses zero at 15.28 degrees
    for deg in [16.0, 20.0, 40.0, 60.0] {
        let (check, eta) = door_check(0.0, f64::to_radians(deg));
        assert!(eta < 0.0);
        let r = validate_pose(&check, &SimSettings::default()).unwrap();
        assert_eq!(r.verdict.kind, VerdictKind::Pass, "{}", r.verdict.reason);
        assert!(r.dynamic.task_displacement < 0.0, "the spring wins: it turns back");
    }
}

/// Negative control: the check can fail. The same optimal wrenches applied in
/// the wrong frame (contact frames mirrored through the x-z plane, as if the
/// fingers' `t` axis were flipped), or the spring given the wrong sign.
#[test]
fn wrong_frame_or_sign_fails_the_check() {
    let (check, _) = door_check(0.10, 0.2);
    // mirrored tangential force: each finger pushes the handle the wrong way
    let r = validate_pose(&mirrored(&check), &SimSettings::default()).unwrap();
    assert_eq!(r.verdict.kind, VerdictKind::Fail, "{}", r.verdict.reason);
    // wrench given in {b} instead of the contact frame
    let r = validate_pose(&wrong_frame(&check), &SimSettings::default()).unwrap();
    assert_eq!(r.verdict.kind, VerdictKind::Fail, "{}", r.verdict.reason);
    // the hinge spring pulling the wrong way: the acceleration is off by 2 k theta / I
    let mut wrong_spring = check.clone();
    wrong_spring.supports = vec![Support::hinge(Vector3::zeros(), -Vector3::z(), 0.2, -K_T, 0.0)];
    let r = validate_pose(&wrong_spring, &SimSettings::default()).unwrap();
    assert_eq!(r.verdict.kind, VerdictKind::Fail, "{}", r.verdict.reason);
    assert!(r.dynamic.accel_rel_error.unwrap() > 0.05);
}

#[test]
fn the_x_c_0_rollout_stops_at_the_zero_crossing_of_eta() {
    let predicted = 0.16 / K_T; // 15.28 degrees
    let spec = RolloutSpec {
        object: handle_object(0.0),
        supports: vec![hinge_support(0.0)],
        task: door_task(),
        s_start: 0.0,
        predicted_stop_s: Some(predicted),
        expected: None,
    };
    let settings = MetricSettings::default();
    let report = rollout(&spec, &RolloutSettings::default(), |_pose, theta| {
        let problem = door_problem(0.0, theta);
        let solution = solve(&problem, &settings).ok()?;
        solution.eta()?;
        Some(loads_of(&solution, &problem))
    })
    .unwrap();
    println!(
        "rollout: stop {:.4} deg vs predicted {:.4} deg, {} after {:.3} s, {} solves, {:.0} ms wall",
        report.simulated_stop_s.to_degrees(),
        predicted.to_degrees(),
        report.ended_by,
        report.duration_s,
        report.solves,
        report.wall_us / 1e3
    );
    assert_eq!(report.verdict.kind, VerdictKind::Pass, "{}", report.verdict.reason);
    assert_eq!(report.ended_by, "settled");
    assert!(report.stop_error.unwrap().abs() < 0.5_f64.to_radians());
    // the motion was monotone towards the stop: quasi-static, no overshoot beyond the tolerance
    let max_s = report.samples.iter().map(|s| s.s).fold(f64::MIN, f64::max);
    assert!(max_s < predicted + 0.5_f64.to_radians(), "overshoot to {} deg", max_s.to_degrees());
}

#[test]
fn a_handle_shape_placed_off_the_body_origin_keeps_its_inertia() {
    // the shape sits at x in [0, L]: its centroid is at L/2 from the hinge
    let mm = handle_object(0.0).mass_model().unwrap();
    assert!((mm.com_body - Vector3::new(0.1, 0.0, 0.0)).norm() < 1e-12);
    let _ = Translation3::new(0.0, 0.0, 0.0);
}

/// A hinge's dry friction (a velocity motor whose moment is clamped to the
/// friction, docs/simulation.md): at rest it holds any moment up to its value,
/// beyond it the handle turns at `(M - friction) / I`, either way, with or
/// without a turned spring (the push balances the spring's `k theta` and adds
/// `M`). A constant moment against the turn (as before) would turn it
/// backwards below the friction; the spring as rapier's motor beside the
/// friction's made the lever creep 4e-4 rad in 50 ms at rest.
#[test]
fn hinge_dry_friction_holds_up_to_its_value_and_opposes_the_turn_beyond_it() {
    let friction_nm = 0.2;
    for (stiffness, theta) in [(0.0, 0.0), (K_T, 0.1), (K_T, -0.3)] {
        for sign in [1.0, -1.0] {
            for moment_nm in [0.0, 0.1, 0.19, 0.25, 0.3, 1.0] {
                let mut hinge = Support::hinge(Vector3::zeros(), -Vector3::z(), theta, stiffness, 0.0);
                if let Support::Hinge { friction_nm: f, .. } = &mut hinge {
                    *f = friction_nm;
                }
                // about -z (the task's direction): the spring's k theta balanced, and `sign moment_nm`
                let about_minus_z = stiffness * theta + sign * moment_nm;
                let push =
                    FingerLoad::new("push", nalgebra::Isometry3::identity(), [0.0, 0.0, 0.0, 0.0, 0.0, -about_minus_z]);
                let check = PoseCheck::new(handle_object(theta), vec![push], door_task(), 0.0).with_support(hinge);
                let m = measure_pose(&check, &SimSettings::default()).unwrap();
                let expected = sign * (moment_nm - friction_nm).max(0.0) / i_hinge();
                let case = format!("k {stiffness} theta {theta} moment {}", sign * moment_nm);
                if expected == 0.0 {
                    assert!(m.task_displacement.abs() < 1e-9, "{case}: turned {}", m.task_displacement);
                } else {
                    // the spring's change over the 5 ms window is k dtheta = 0.6 * 1e-3 at most: < 0.5% of M - friction
                    let err = (m.accel_measured - expected).abs() / expected.abs();
                    assert!(err < 5e-3, "{case}: accel {} vs {expected}", m.accel_measured);
                }
            }
        }
    }
}

/// A slide's dry friction, as a hinge's: the handle on a slide along x holds
/// a force up to the friction at rest and slides at `(F - friction) / m`
/// beyond it, either way.
#[test]
fn slide_dry_friction_holds_up_to_its_value_and_opposes_the_slide_beyond_it() {
    let friction_n = 2.0;
    for sign in [1.0, -1.0] {
        for force_n in [0.0, 1.0, 1.99, 2.5, 5.0] {
            let slide = Support::Slide {
                anchor_m: Vector3::zeros(),
                axis: Vector3::x(),
                position_m: 0.0,
                rest_position_m: 0.0,
                stiffness_n_per_m: 0.0,
                damping_ns_per_m: 0.0,
                limits_m: None,
                friction_n,
            };
            // a force of `sign force_n` along x through the centroid
            let at_com = nalgebra::Isometry3::translation(HANDLE.0 / 2.0, 0.0, 0.0);
            let push = FingerLoad::new("push", at_com, [sign * force_n, 0.0, 0.0, 0.0, 0.0, 0.0]);
            let task = TaskScrew::force(Vector3::x(), Vector3::zeros()).unwrap();
            let check = PoseCheck::new(handle_object(0.0), vec![push], task, 0.0).with_support(slide);
            let m = measure_pose(&check, &SimSettings::default()).unwrap();
            let expected = sign * (force_n - friction_n).max(0.0) / HANDLE_MASS;
            if expected == 0.0 {
                assert!(m.task_displacement.abs() < 1e-9, "{sign} {force_n}: slid {}", m.task_displacement);
            } else {
                let err = (m.accel_measured - expected).abs() / expected.abs();
                assert!(err < 1e-3, "{sign} {force_n}: accel {} vs {expected}", m.accel_measured);
            }
        }
    }
}
