//! The screw joint (`[[support]] type = "screw"`) in the shipped screwdriver
//! against its closed form, and its authoring errors.
//!
//! Derivation (the scenario's comment). `{b}` at the tip, the screw's axis
//! along +z; the joint's reaction is free in fx, fy, mx, my, and its thread
//! force `a` along +z carries `-p a` about +z (`p = lead / 2 pi`). With the
//! fingers' push `P` down, their moment `T` about -z, the weight `m g`, and the
//! task `eta [-z; -h z]` (drive) or `eta [-z; +h z]` (loosen):
//!
//!     z force:   -P + a - m g = -eta   ->  a = m g + P - eta >= fn_min
//!     z moment:  -T - p a = -eta h (drive),  T' - p a = eta h (loosen, T' about +z)
//!
//! The fingers' friction (sfce, e_t = e_o = 1, both pressing at fn_max; the
//! joint takes the net x force) is one disk of radius `B = mu (30 + 40)` in
//! `(P, T / r)`. Pushing harder than `a = fn_min` needs costs budget and gains
//! only `p` of moment per newton, so the optimum has `a = fn_min`:
//!
//!     (eta + fn_min - m g)^2 + ((eta h -/+ p fn_min) / r)^2 = B^2.

mod common;

use common::run_all;
use grasp_scene::{semantic_warnings, Scenario};

const R: f64 = 0.015;
const B: f64 = 0.8 * (30.0 + 40.0);
const FN_MIN: f64 = 5.0;
const MG: f64 = 0.12 * 9.81;
const P: f64 = 0.0008 / std::f64::consts::TAU;

/// The positive root of `(eta + c)^2 + ((eta h + d) / r)^2 = B^2`.
fn closed_form(h: f64, d: f64) -> f64 {
    let c = FN_MIN - MG;
    let k = h / R;
    let e = d / R;
    // (1 + k^2) eta^2 + 2 (c + k e) eta + c^2 + e^2 - B^2 = 0
    let (qa, qb, qc) = (1.0 + k * k, 2.0 * (c + k * e), c * c + e * e - B * B);
    (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa)
}

#[test]
fn the_screwdriver_on_its_screw_joint_equals_the_closed_form() {
    let (_, results) = run_all("screwdriver.toml");
    assert_eq!(results.len(), 6);
    for r in &results {
        let h = r.params["h"];
        let d = match r.task.as_str() {
            "drive" => -P * FN_MIN,
            "loosen" => P * FN_MIN,
            other => panic!("task {other}"),
        };
        let expected = closed_form(h, d);
        for (k, pose) in r.poses.iter().enumerate() {
            let eta = pose.solution.eta().unwrap_or_else(|| panic!("{} pose {k}: {:?}", r.id, pose.solution.status()));
            assert!((eta - expected).abs() < 1e-6, "{} pose {k}: eta {eta} vs closed form {expected}", r.id);
            // the thread presses the tip at fn_min, its moment -p a about +z
            let joint = &pose.solution.environment[0];
            assert!((joint.wrench_contact[2] - FN_MIN).abs() < 1e-5, "{}: {joint:?}", r.id);
            assert!((joint.wrench_contact[5] + P * FN_MIN).abs() < 1e-7, "{}: {joint:?}", r.id);
        }
    }
    // without the lead (a hinge-like joint) drive and loosen would be equal:
    // the lead's share is what the test resolves
    assert!(closed_form(0.005, -P * FN_MIN) - closed_form(0.005, P * FN_MIN) > 1e-3);
}

fn screw_scenario(support: &str, motion_pitch: &str) -> String {
    format!(
        r#"name = "screw"
[object]
mass = 0.1
shape = {{ type = "cylinder", radius = 0.01, length = 0.05, axis = "z" }}
[[finger]]
name = "f"
at = [0.01, 0.0, 0.0]
approach = [-1.0, 0.0, 0.0]
model = "sfce"
mu = 0.5
e = [1.0, 1.0, 0.01]
fn_max = 10.0
[[support]]
name = "thread"
type = "screw"
{support}
[[motion]]
axis = [0.0, 0.0, -1.0]
pitch = {motion_pitch}
angle_deg = 90.0
steps = 2
[[task]]
name = "turn"
direction = [0.0, 0.0, -1.0]
point = [0.0, 0.0, 0.0]
pitch = "inf"
"#
    )
}

#[test]
fn a_screw_joint_needs_a_lead_and_warns_when_the_motion_does_not_follow_it() {
    let path = std::path::Path::new("screw.toml");
    let err = Scenario::parse(&screw_scenario("axis = [0.0, 0.0, 1.0]", "0.0"), path).unwrap_err().to_string();
    assert!(err.contains("lead") && err.contains("required"), "{err}");
    let err =
        Scenario::parse(&screw_scenario("axis = [0.0, 0.0, 1.0]\nlead = 0.0", "0.0"), path).unwrap_err().to_string();
    assert!(err.contains("lead") && err.contains("hinge"), "{err}");
    let err = Scenario::parse(&screw_scenario("axis = [0.0, 0.0, 1.0]\nlead = 0.001\nstiffness = 1.0", "0.0"), path)
        .unwrap_err()
        .to_string();
    assert!(err.contains("stiffness"), "{err}");
    // a motion that turns without the advance: warned, naming the lead
    let s = Scenario::parse(&screw_scenario("axis = [0.0, 0.0, 1.0]\nlead = 0.001", "0.0"), path).unwrap();
    let warnings: Vec<String> = semantic_warnings(&s).iter().map(ToString::to_string).collect();
    assert!(warnings.iter().any(|w| w.contains("lead") && w.contains("per turn")), "{warnings:?}");
    // the motion with the screw's advance: no warning about it
    let pitch = format!("{}", 0.001 / std::f64::consts::TAU);
    let s = Scenario::parse(&screw_scenario("axis = [0.0, 0.0, 1.0]\nlead = 0.001", &pitch), path).unwrap();
    let warnings: Vec<String> = semantic_warnings(&s).iter().map(ToString::to_string).collect();
    assert!(!warnings.iter().any(|w| w.contains("thread")), "{warnings:?}");
}
