//! Cuboid pivoting about its bottom edge on the ground (docs/paper-tasks.md), task
//! `lift` (a moment about `-y`). The edge vertices are the sticking contacts;
//! the supports leave the rotation about the edge, so
//! `alpha'' = eta / I_edge`, `I_edge = m (L^2 + H^2) / 3`.
//!
//! The verdict is the bracket (docs/simulation.md): resisted by `0.98 eta` the
//! cuboid turns at `0.02 eta / I_edge`, resisted by `1.02 eta` it does not
//! turn forward. Where the quasi-static optimum puts the edge forces on the
//! boundary of their cone, accelerating at the full `eta / I_edge` from rest
//! adds the inertial force `m a_com` and may push them out: the edge then
//! slips. That is reported under `dynamic` (information, not the verdict).

mod common;

use common::*;
use grasp_sim::*;
use nalgebra::Vector3;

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
            let dynamic = r.dynamic.dynamic_reaction.as_ref().unwrap();
            println!(
                "x_E {x_e:.2} alpha {deg:2}: eta {eta:+.4} accel {:.3} vs {:.3} slip {:.3} mm needs mu {:.3} -> {}",
                r.dynamic.accel_measured,
                eta / i_edge(),
                r.dynamic.max_slip_m * 1e3,
                dynamic.friction_ratio,
                r.verdict.kind.as_str()
            );
            // the bracket confirms eta at every pose
            assert_eq!(r.verdict.kind, VerdictKind::Pass, "x_E {x_e} alpha {deg}: {}", r.verdict.reason);
            if eta > 0.0 {
                let b = r.bracket.as_ref().unwrap();
                assert!(b.forward.accel_error.unwrap() <= r.tolerances.bracket_accel);
                assert!(b.forward.max_slip_m < 1e-3 && b.backward.accel_measured < b.forward.accel_measured);
            }
            if eta > 0.0 && dynamic.friction_ratio <= MU_GROUND {
                // the full-eta run from rest: turns in the task direction, slip < 1 mm, accel within 5%
                assert_eq!(
                    r.dynamic.assessment,
                    VerdictKind::Pass,
                    "x_E {x_e} alpha {deg}: {}",
                    r.dynamic.assessment_reason
                );
                assert!(r.dynamic.task_displacement > 0.0 && r.dynamic.rotation_rad.y < 0.0, "turned about -y");
                assert!(r.dynamic.max_slip_m < 1e-3 && r.dynamic.max_separation_m < 1e-3);
                assert!(r.dynamic.accel_rel_error.unwrap() < 0.05);
                passed += 1;
            }
            if r.dynamic.assessment == VerdictKind::ModelDisagrees {
                assert!(dynamic.friction_ratio > MU_GROUND);
                disagree += 1;
            }
        }
    }
    println!("{passed} poses pass with the full check, {disagree} disagree (quasi-static vs dynamic)");
    assert!(passed >= 30, "{passed}");
}

/// At `alpha = 90 deg` the end face rests on the ground: its far edge, which
/// the metric does not model (the scenario models the pivot edge only), carries part
/// of the weight. The check must not pass there, and says why: the support
/// carries force at contacts the metric does not have.
#[test]
fn at_90_degrees_the_unmodelled_face_edge_blocks_the_lift_and_the_check_says_so() {
    for x_e in [0.06, 0.12] {
        let (check, eta) = pivot_check(90_f64.to_radians(), x_e);
        assert!(eta > 1.0);
        let r = validate_pose(&check, &SimSettings::default()).unwrap();
        assert_eq!(r.verdict.kind, VerdictKind::ModelDisagrees, "{}", r.verdict.reason);
        assert!(r.verdict.reason.contains("contact point(s) the metric does not model"), "{}", r.verdict.reason);
        let unmodelled = r.environment.iter().find(|c| c.mode == "unmodelled").unwrap();
        assert!(unmodelled.sim_normal_n > 0.1, "{unmodelled:?}");
        assert!(r.dynamic.accel_measured < 0.3 * eta / i_edge(), "{}", r.verdict.reason);
        assert!(r.dynamic.max_slip_m < 1e-3);
    }
}

/// The quasi-static/dynamic disagreement at `x_E = 0.4 L`, `alpha = 50 deg`,
/// pinned: the bracket confirms eta, the full-eta run from rest slips.
#[test]
fn the_inertial_edge_slip_at_x_e_0_12_alpha_50_is_reported_with_figures() {
    let (check, eta) = pivot_check(50_f64.to_radians(), 0.12);
    let r = validate_pose(&check, &SimSettings::default()).unwrap();
    assert_eq!(r.verdict.kind, VerdictKind::Pass, "{}", r.verdict.reason);
    assert_eq!(r.dynamic.assessment, VerdictKind::ModelDisagrees, "{}", r.dynamic.assessment_reason);
    // the simulated edge carries the object: one entry per edge vertex, pushing up
    let edge: Vec<_> = r.environment.iter().filter(|c| c.mode == "sticking").collect();
    assert_eq!(edge.len(), 2);
    assert!(edge.iter().all(|c| c.sim_normal_n > 1.0 && c.sim_points == 1), "{edge:?}");
    let d = r.dynamic.disagreement.as_ref().unwrap();
    let dynamic = r.dynamic.dynamic_reaction.as_ref().unwrap();
    assert!((eta - 0.7335).abs() < 1e-3, "{eta}");
    // the metric keeps the edge on its cone (0.25); the motion needs about 0.44
    assert!((dynamic.model_friction_ratio.unwrap() - 0.25).abs() < 1e-3);
    assert!((d.required_friction_ratio.unwrap() - 0.438).abs() < 0.01, "{:?}", d.required_friction_ratio);
    assert_eq!(d.friction, Some(MU_GROUND));
    // the edge slips by millimetres and the cuboid turns faster than eta / I_edge
    assert!(r.dynamic.max_slip_m > 2e-3 && r.dynamic.max_slip_m < 5e-3, "{}", r.dynamic.max_slip_m);
    assert!(d.sim_accel > 1.3 * d.model_accel, "{} vs {}", d.sim_accel, d.model_accel);
}

/// Negative controls of the bracket: an `eta` overstated by 5%, less
/// friction in the simulation than in the metric, a mirrored task.
#[test]
fn the_bracket_fails_an_overstated_eta_a_weaker_ground_and_a_mirrored_task() {
    let (check, eta) = pivot_check(50_f64.to_radians(), 0.12);
    let settings = SimSettings::default();
    assert_eq!(validate_pose(&check, &settings).unwrap().verdict.kind, VerdictKind::Pass);
    // eta overstated by 5%: the resistance 0.98 * 1.05 eta wins over the grasp
    let mut over = check.clone();
    over.eta = 1.05 * eta;
    let r = validate_pose(&over, &settings).unwrap();
    assert_eq!(r.verdict.kind, VerdictKind::Fail, "{}", r.verdict.reason);
    assert!(r.verdict.reason.contains("acceleration"), "{}", r.verdict.reason);
    // the ground's friction 0.1 in the simulation against 0.25 in the metric: the edge slips
    let mut weak = check.clone();
    weak.supports = vec![Support::ground(nalgebra::Vector3::zeros(), nalgebra::Vector3::z(), 0.1)];
    let r = validate_pose(&weak, &settings).unwrap();
    assert_eq!(r.verdict.kind, VerdictKind::Fail, "{}", r.verdict.reason);
    assert!(r.verdict.reason.contains("slipped"), "{}", r.verdict.reason);
    // the task mirrored: the grasp's forces do not drive the object along -l
    let mut mirrored_task = check.clone();
    mirrored_task.task = TaskScrew::moment(-check.task.direction, check.task.point_m).unwrap();
    let r = validate_pose(&mirrored_task, &settings).unwrap();
    assert_eq!(r.verdict.kind, VerdictKind::Fail, "{}", r.verdict.reason);
    assert!(r.verdict.reason.contains("acceleration"), "{}", r.verdict.reason);
}

#[test]
fn eta_below_zero_does_not_lift() {
    for (x_e, deg) in [(0.0, 0.0), (0.0, 10.0), (0.0, 30.0)] {
        let (check, eta) = pivot_check(f64::to_radians(deg), x_e);
        assert!(eta < 0.0);
        let r = validate_pose(&check, &SimSettings::default()).unwrap();
        assert_eq!(r.verdict.kind, VerdictKind::Pass, "{}", r.verdict.reason);
        assert!(r.dynamic.task_displacement <= r.tolerances.motion);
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

/// The cuboid flat on the ground, held to the rotation about its pivot edge
/// (a hinge on the world y axis), the far edge of its bottom face marked
/// `blocked`, no fingers: the check of a `blocked` pose driven about `axis`.
fn blocked_flat(axis: Vector3<f64>, with_ground: bool) -> PoseCheck {
    let (l, _, _) = CUBOID;
    let task = TaskScrew::moment(axis, Vector3::zeros()).unwrap();
    let mut check = PoseCheck::new(cuboid_object(0.0), Vec::new(), task, 0.0).with_support(Support::hinge(
        Vector3::zeros(),
        Vector3::y(),
        0.0,
        0.0,
        0.0,
    ));
    if with_ground {
        check = check.with_support(ground());
    }
    check.environment = edge_sticking();
    for (i, p) in edge_vertices_body().iter().enumerate() {
        let far = p + Vector3::new(l, 0.0, 0.0);
        check.environment.push(EnvironmentContact {
            mode: ExpectedMode::Blocked,
            ..EnvironmentContact::sticking(format!("far{}", i + 1), far, Vector3::z(), MU_GROUND)
        });
    }
    check
}

/// Lowering at 0 deg (a moment about +y) drives the far edge into the
/// ground: held to the edge's rotation, the cuboid does not turn and the far
/// edge pushes back (m g L/2 + drive = F L).
#[test]
fn a_blocked_lowering_at_0_degrees_does_not_turn_and_the_far_edge_pushes_back() {
    let (l, _, _) = CUBOID;
    let drive = 1.5;
    let r = validate_blocked(&blocked_flat(Vector3::y(), true), &SimSettings::default(), drive).unwrap();
    assert_eq!(r.verdict.kind, VerdictKind::Pass, "{}", r.verdict.reason);
    assert_eq!(r.constraint, Constraint::Hinge);
    let far: f64 = r.environment.iter().filter(|c| c.mode == "blocked").map(|c| c.sim_normal_n).sum();
    let expected = (CUBOID_MASS * G * l / 2.0 + drive) / l;
    assert!((far - expected).abs() < 0.02 * expected, "far edge {far} N, expected {expected} N");
}

/// Negative controls: the lift at 0 deg (the far edge would come apart)
/// claimed blocked, and the lowering without the ground, both turn forward
/// and fail.
#[test]
fn a_false_blocked_claim_fails() {
    let settings = SimSettings::default();
    let lift = validate_blocked(&blocked_flat(-Vector3::y(), true), &settings, 5.0).unwrap();
    assert_eq!(lift.verdict.kind, VerdictKind::Fail, "{}", lift.verdict.reason);
    assert!(lift.task_displacement > 1e-3, "{}", lift.verdict.reason);
    let no_ground = validate_blocked(&blocked_flat(Vector3::y(), false), &settings, 1.5).unwrap();
    assert_eq!(no_ground.verdict.kind, VerdictKind::Fail, "{}", no_ground.verdict.reason);
    // without a joint on the task's motion there is nothing to check against
    let mut free = blocked_flat(Vector3::y(), true);
    free.supports.retain(|s| !matches!(s, Support::Hinge { .. }));
    assert!(validate_blocked(&free, &settings, 1.5).is_err());
}
