//! Cuboid sliding on the ground (docs/paper-tasks.md), tasks `+X` and `-X`: a force
//! along world X through the centroid. The metric treats the edge vertices as
//! sticking friction cones, so it lets the ground's friction push the cuboid
//! along the task; physics slides the edge and kinetic friction opposes the
//! motion. The harness must report that disagreement with its figures where
//! it decides the bracket (docs/simulation.md); where the metric's optimum
//! already leaves the ground's friction opposing the motion, the bracket
//! confirms eta.

mod common;

use common::*;
use grasp_sim::*;

#[test]
fn every_feasible_slide_pose_reports_the_sticking_cone_disagreement() {
    let (mut reported, mut infeasible) = (0, 0);
    for x_e in [0.06, 0.12] {
        for deg in (0..=90).step_by(10) {
            for dir in [1.0, -1.0] {
                let (check, eta) = slide_check(f64::from(deg).to_radians(), x_e, dir);
                let Some(eta) = eta else {
                    infeasible += 1;
                    continue;
                };
                let r = validate_pose(&check, &SimSettings::default()).unwrap();
                assert_eq!(r.constraint, Constraint::SlidingContacts);
                let d = r.dynamic.disagreement.as_ref().expect("sliding contacts always carry the figures");
                println!(
                    "x_E {x_e:.2} alpha {deg:2} {:+}X: eta {eta:.3} model {:.3} m/s² sim {:.3} m/s², ground along task: model {:+.3} N sim {:+.3} N -> {}",
                    dir,
                    d.model_accel,
                    d.sim_accel,
                    d.model_environment_force_along_task_n.unwrap(),
                    d.sim_environment_force_along_task_n,
                    r.verdict.kind.as_str()
                );
                assert_ne!(r.verdict.kind, VerdictKind::Fail, "{}", r.verdict.reason);
                if r.verdict.kind == VerdictKind::ModelDisagrees {
                    assert!(r.verdict.reason.contains("sticking friction cones"), "{}", r.verdict.reason);
                    reported += 1;
                }
            }
        }
    }
    println!("{reported} disagreements reported, {infeasible} infeasible poses");
    assert!(reported >= 10);
}

/// The figures at `x_E = 0.4 L`, `alpha = 50 deg`, `+X` (the paper's GWS pose), pinned.
#[test]
fn the_slide_disagreement_at_the_gws_pose_is_pinned() {
    let (check, eta) = slide_check(50_f64.to_radians(), 0.12, 1.0);
    let eta = eta.unwrap();
    let r = validate_pose(&check.expecting(VerdictKind::ModelDisagrees), &SimSettings::default()).unwrap();
    assert_eq!(r.verdict.kind, VerdictKind::ModelDisagrees);
    assert!(r.verdict.as_expected, "a known disagreement stated by the scenario is as expected");
    let d = r.dynamic.disagreement.unwrap();
    // the model: eta / m, helped by the ground's friction along +X
    assert!((d.model_accel - eta / CUBOID_MASS).abs() < 1e-9);
    assert!((eta - 6.207).abs() < 0.01, "{eta}");
    let model_ground = d.model_environment_force_along_task_n.unwrap();
    assert!((model_ground - 1.44).abs() < 0.02, "{model_ground}");
    // physics: the ground opposes the motion and the cuboid accelerates about a third less
    assert!(d.sim_environment_force_along_task_n < -0.3, "{}", d.sim_environment_force_along_task_n);
    assert!(d.sim_accel > 0.0 && d.sim_accel < 0.8 * d.model_accel, "{} vs {}", d.sim_accel, d.model_accel);
    assert!((d.sim_accel - 4.03).abs() < 0.2, "{}", d.sim_accel);
    // the gap in acceleration is the gap in the ground's force along X
    let gap_n = CUBOID_MASS * (d.model_accel - d.sim_accel);
    assert!((gap_n - (model_ground - d.sim_environment_force_along_task_n)).abs() < 0.05 * gap_n);
    assert!(r.verdict.reason.contains(" N") && r.verdict.reason.contains("kinetic friction"), "{}", r.verdict.reason);
}

/// Reports go into results.json: the verdict kind and the figures are there by name.
#[test]
fn reports_serialize_with_their_verdict_and_figures() {
    let (check, _) = slide_check(50_f64.to_radians(), 0.12, 1.0);
    let r = validate_pose(&check, &SimSettings::default()).unwrap();
    let v = serde_json::to_value(&r).unwrap();
    assert_eq!(v["verdict"]["kind"], "model_disagrees");
    assert_eq!(v["constraint"], "sliding_contacts");
    assert!(v["dynamic"]["disagreement"]["sim_environment_force_along_task_n"].is_number());
    assert!(v["bracket"]["forward"]["accel_measured"].is_number());
    assert_eq!(v["tolerances"]["bracket_delta"], 0.02);
    assert_eq!(v["tolerances"]["accel_rel"], 0.05);
    assert_eq!(v["horizon_s"], 0.05);
}

/// The slide with contact modes from the task's motion (docs/contact-modes.md): the
/// edge slides along the task, the metric's friction lies against the slip,
/// and the bracket confirms `eta` (the edge sliding the predicted way at
/// `mu`); the same check told the edge slips the other way does not pass.
#[test]
fn with_modes_from_the_motion_the_sliding_edge_confirms_eta_and_a_reversed_slip_does_not() {
    use grasp_metric::{modes_from_twist, solve, MetricSettings, Pitch, Screw, Twist, MODE_TOLERANCE};
    use nalgebra::Vector3;
    let settings = SimSettings::default();
    let mut checked = 0;
    for (deg, dir) in [(30.0_f64, 1.0), (50.0, 1.0), (50.0, -1.0), (70.0, 1.0)] {
        let alpha = deg.to_radians();
        let world_from_body = cuboid_pose(alpha);
        let dir_body = world_from_body.inverse().rotation * Vector3::new(dir, 0.0, 0.0);
        let task_body = Screw::new(dir_body, Vector3::zeros(), Pitch::Finite(0.0)).unwrap();
        let sticking = cuboid_problem(alpha, 0.12, task_body);
        let twist = Twist::new(dir_body, Vector3::zeros());
        let (problem, _) = modes_from_twist(&sticking, &twist, MODE_TOLERANCE).unwrap();
        assert!(problem.environment.iter().all(|c| c.mode.name() == "sliding"));
        let solution = solve(&problem, &MetricSettings::default()).unwrap();
        let Some(eta) = solution.eta() else { continue };
        let (mut check, _) = slide_check(alpha, 0.12, dir);
        check.loads = loads_of(&solution, &problem);
        check.eta = eta;
        check.model_environment_force_world_n = Some(env_force_world(&solution, alpha));
        let slip = |s: f64| ExpectedMode::Sliding { slip_world: Vector3::new(s * dir, 0.0, 0.0) };
        for c in &mut check.environment {
            c.mode = slip(1.0);
        }
        let r = validate_pose(&check, &settings).unwrap();
        assert_eq!(r.verdict.kind, VerdictKind::Pass, "{deg} deg {dir:+}: {}", r.verdict.reason);
        for c in &mut check.environment {
            c.mode = slip(-1.0);
        }
        let wrong = validate_pose(&check, &settings).unwrap();
        assert_ne!(wrong.verdict.kind, VerdictKind::Pass, "{deg} deg {dir:+}: {}", wrong.verdict.reason);
        assert!(wrong.verdict.reason.contains("not the predicted"), "{}", wrong.verdict.reason);
        checked += 1;
    }
    assert!(checked >= 3, "{checked} poses checked");
}
