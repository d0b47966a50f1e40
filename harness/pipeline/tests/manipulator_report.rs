//! `results.json` of a finger on a manipulator (`scenarios/door_handle_arm.toml`:
//! a planar three-joint URDF arm with `follow = "ik"`): every pose carries the
//! joint angles, the joint torques and which limit binds, and an unreachable
//! pose its finger and residual, all against closed forms of the planar arm.

use std::path::PathBuf;

use grasp_pipeline::{evaluate_scenario, BindingLimit, EvaluateOptions, RecordingReport, ScenarioReport};
use grasp_scene::Scenario;
use nalgebra::{DVector, Vector3};

/// The shipped arm's link lengths (assets/urdf/planar_arm_3r.urdf) and the handle's height.
const ARM: [f64; 3] = [0.35, 0.30, 0.10];
const H: f64 = 0.04;

fn scenario_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/door_handle_arm.toml")
}

fn report(text: &str) -> (Scenario, ScenarioReport) {
    let scenario = Scenario::parse(text, &scenario_path()).unwrap_or_else(|e| panic!("{e}"));
    let evaluation = evaluate_scenario(&scenario, &EvaluateOptions::metric_only()).unwrap();
    let report = evaluation.report(RecordingReport::disabled());
    (scenario, report)
}

/// The fingertip of the planar arm with its base at `base` at angles `q`.
fn tip(base: Vector3<f64>, q: &[f64]) -> Vector3<f64> {
    let mut p = base;
    let mut a = 0.0;
    for (l, qi) in ARM.iter().zip(q) {
        a += qi;
        p += *l * Vector3::new(a.cos(), a.sin(), 0.0);
    }
    p
}

#[test]
fn every_pose_reports_the_arms_angles_torques_and_binding_limit_and_where_it_cannot_reach() {
    let text = std::fs::read_to_string(scenario_path()).unwrap();
    let (scenario, report) = report(&text);
    assert_eq!(report.cases.len(), 2);
    let json: serde_json::Value = serde_json::from_str(&report.to_json().unwrap()).unwrap();
    let mut bound = [[0usize; 3]; 2];
    for (ci, case) in report.cases.iter().enumerate() {
        let model = &scenario.variants[scenario.cases[ci].variant];
        let x_c = model.params["x_c"];
        let chain = model.fingers[0].manipulator.as_ref().unwrap();
        // the base: the tip at the contact at the grasp's angles
        let base = Vector3::new(x_c, H / 2.0, 0.0) - (tip(Vector3::zeros(), chain.grasp_angles_rad.as_slice()));
        let mut unreachable = 0;
        for pose in &case.poses {
            assert_eq!(pose.manipulators.len(), 1);
            let m = &pose.manipulators[0];
            assert_eq!(m.finger, "c1");
            assert_eq!(m.joints, ["shoulder", "elbow", "wrist"]);
            assert_eq!(m.torque_min_nm, [Some(-6.0), Some(-4.0), Some(-1.5)]);
            assert_eq!(m.torque_max_nm, [Some(6.0), Some(4.0), Some(1.5)]);
            // the handle's contact at the pose: (x_c, H/2) turned by s about -z
            let (sn, cs) = pose.s.sin_cos();
            let contact = Vector3::new(cs * x_c + sn * H / 2.0, -sn * x_c + cs * H / 2.0, 0.0);
            let gap = (tip(base, &m.angles) - contact).norm();
            let jv = &json["cases"][ci]["poses"][pose.index]["manipulators"][0];
            if pose.status.as_str() == "unreachable" {
                unreachable += 1;
                // the closest the arm comes: stretched towards the contact, d - (a1 + a2 + a3)
                let want = (contact - base).norm() - ARM.iter().sum::<f64>();
                let u = pose.unreachable.as_ref().expect("unreachable details");
                assert_eq!(u.finger, "c1");
                assert_eq!(m.unreachable_residual_m, Some(u.residual_m));
                assert!((u.residual_m - want).abs() < 1e-10, "pose {}: {} vs {want}", pose.index, u.residual_m);
                assert!((gap - u.residual_m).abs() < 1e-12, "pose {}: the angles are the closest", pose.index);
                assert!(pose.eta.is_none() && m.torque_nm.is_empty() && m.binding.is_empty());
                assert_eq!(json["cases"][ci]["poses"][pose.index]["unreachable"]["finger"], "c1");
                continue;
            }
            assert!(pose.unreachable.is_none() && m.unreachable_residual_m.is_none());
            assert!(json["cases"][ci]["poses"][pose.index].get("unreachable").is_none());
            assert!(gap < 1e-9, "pose {}: the reported angles put the fingertip {gap} m from the contact", pose.index);
            // the torques are J^T f_c + g of the compiled problem at the optimal finger wrench
            let problem = scenario
                .poses(scenario.cases[ci].variant)
                .get(pose.index)
                .map(|p| grasp_scene::compile_pose(model, &model.tasks[0], p).unwrap())
                .unwrap();
            let f = DVector::from_column_slice(&pose.fingers[0].wrench_contact);
            let tau = problem.manipulators[0].jacobian.transpose() * f + &problem.manipulators[0].gravity_torque_nm;
            assert_eq!(m.torque_nm, pose.joint_torques[0].torque_nm);
            for j in 0..3 {
                assert!((m.torque_nm[j] - tau[j]).abs() < 1e-9, "pose {} joint {j}", pose.index);
                let (lo, hi) = (m.torque_min_nm[j].unwrap(), m.torque_max_nm[j].unwrap());
                let want = if (tau[j] - lo).abs() <= 1e-6 * lo.abs().max(1.0) {
                    Some(BindingLimit::Min)
                } else if (tau[j] - hi).abs() <= 1e-6 * hi.abs().max(1.0) {
                    Some(BindingLimit::Max)
                } else {
                    None
                };
                assert_eq!(m.binding[j], want, "pose {} joint {j}: tau = {}", pose.index, tau[j]);
                let name = match want {
                    Some(BindingLimit::Min) => "min",
                    Some(BindingLimit::Max) => "max",
                    None => "",
                };
                assert_eq!(jv["binding"][j].as_str().unwrap_or(""), name);
                if want.is_some() {
                    bound[ci][j] += 1;
                } else {
                    assert!(lo + 1e-6 < tau[j] && tau[j] < hi - 1e-6, "pose {} joint {j}", pose.index);
                }
            }
            assert_eq!(jv["angles"].as_array().unwrap().len(), 3);
        }
        // x_c = 0.10 reaches every pose; x_c = 0.20 loses the handle at 50 degrees
        assert_eq!(unreachable, if x_c < 0.15 { 0 } else { 11 }, "x_c = {x_c}");
    }
    // as the scenario's comment says: the shoulder binds, then the elbow (lower limits)
    assert!(bound[0][0] > 0 && bound[0][1] > 20 && bound[0][2] == 0, "{bound:?}");
    assert!(bound[1][0] > 0 && bound[1][1] > 15 && bound[1][2] == 0, "{bound:?}");
}

#[test]
fn an_upper_torque_limit_that_binds_is_reported_as_max() {
    // at the grasp the wrist holds +0.4 N·m: a limit of 0.2 N·m binds from above
    let text = std::fs::read_to_string(scenario_path())
        .unwrap()
        .replace("\nfollow = \"ik\"\n", "\nfollow = \"ik\"\ntorque_max = [6.0, 4.0, 0.2]\n");
    let (_, report) = report(&text);
    let m = &report.cases[0].poses[0].manipulators[0];
    assert_eq!(m.torque_max_nm, [Some(6.0), Some(4.0), Some(0.2)]);
    assert_eq!(m.torque_min_nm, [Some(-6.0), Some(-4.0), Some(-1.5)]);
    assert_eq!(m.binding, [None, None, Some(BindingLimit::Max)]);
    assert!((m.torque_nm[2] - 0.2).abs() < 1e-6, "{:?}", m.torque_nm);
    let eta = report.cases[0].poses[0].eta.unwrap();
    assert!(eta < 2.08 - 1e-3, "the wrist's limit lowers eta below the free finger's: {eta}");
}
