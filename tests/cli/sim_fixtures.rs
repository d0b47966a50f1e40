//! End-to-end tests of the simulation check on scenarios it was not tuned on
//! (issue 27): the fixtures under `tests/fixtures/`, each a false failure or
//! a false pass of the check before its fix.

use std::path::{Path, PathBuf};
use std::process::Command;

use super::common::root;
use serde_json::Value;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("harness-sim27-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `harness run --no-log --no-plots` of `scenario` into a fresh folder: the exit code, the
/// printed text and the scenario's results.json.
fn run(scenario: &str, name: &str) -> (i32, String, Value) {
    let out = tmp(name);
    let o = Command::new(env!("CARGO_BIN_EXE_harness"))
        .current_dir(root())
        .args(["run", "--no-log", "--no-plots", "--out"])
        .arg(&out)
        .arg(scenario)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr);
    let stem = Path::new(scenario).file_stem().unwrap().to_str().unwrap().to_string();
    let results = std::fs::read_to_string(out.join(stem).join("results.json"))
        .map(|s| serde_json::from_str(&s).unwrap())
        .unwrap_or(Value::Null);
    let _ = std::fs::remove_dir_all(&out);
    (o.status.code().unwrap_or(-1), text, results)
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// A box in the corner of a wall and a table, dragged along the wall: the
/// wall's bottom corners are the table's corners on that side. Each support's
/// simulated force must come from its own collider: before, rapier's points
/// went to the nearest metric contact whichever support they were on, so the
/// table's corners got the wall's normal force ("table1 slides with |f_t|/f_n
/// = 0.591, not mu = 0.300") and two of the wall's none, and every pose failed.
#[test]
fn two_supports_touching_at_the_same_points_are_measured_apart() {
    let (code, text, r) = run("tests/fixtures/box_wall_corner.toml", "corner");
    assert_eq!(code, 0, "{text}");
    let case = &r["cases"][0];
    assert!((f(&case["global"]["eta"]) - (10.0 - 0.3 * 9.81 - 0.2 * 4.0)).abs() < 1e-4, "{}", case["global"]);
    assert_eq!(case["simulation"]["status"], "passed", "{text}");
    let poses = case["simulation"]["details"]["poses"].as_array().unwrap();
    assert_eq!(poses.len(), 5);
    for p in poses {
        assert_eq!(p["verdict"]["kind"], "pass", "{}", p["verdict"]);
        let (mut table_n, mut wall_n) = (0.0, 0.0);
        for c in p["environment"].as_array().unwrap() {
            let name = c["name"].as_str().unwrap();
            let (normal, tangential) = (f(&c["sim_normal_n"]), f(&c["sim_tangential_n"]));
            let mu = if name.starts_with("table") { 0.3 } else { 0.2 };
            if name.starts_with("table") {
                table_n += normal;
            } else {
                wall_n += normal;
            }
            assert!(normal > 0.1, "{name} carries nothing: {c}");
            assert!((tangential / normal - mu).abs() < 0.03 * mu, "{name}: {c}");
        }
        // the window's mean while the soft contacts settle: within 5% of m g and the press
        assert!((table_n - 9.81).abs() < 0.5 && (wall_n - 4.0).abs() < 0.2, "table {table_n} N, wall {wall_n} N");
    }
}

/// A bottle pinched and tilted 90 deg in 0.5 s (trapezoid): a timed free
/// body. Its check starts from the pose's twist and must show the profile's
/// `s'' xi` plus the bracket's `(eta - r) M^-1 w`; before, it took the window's
/// mean velocity change for the bracket's acceleration alone, and every pose
/// failed ("spatial acceleration off (eta - r) M^-1 w by 1001.04%").
#[test]
fn a_timed_free_body_is_checked_against_its_profile() {
    let (code, text, r) = run("tests/fixtures/bottle_tilt_timed.toml", "bottle");
    assert_eq!(code, 0, "{text}");
    let cases = r["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 2);
    // eta by hand: 2 e_n sqrt((mu fn)^2 - (m g / 2)^2) - I_yy s'', I_yy s'' = 0.06098 N·m accelerating
    let i_yy = 0.5 * (3.0 * 0.035f64.powi(2) + 0.2f64.powi(2)) / 12.0;
    let s_ddot = std::f64::consts::FRAC_PI_2 / (0.5 * 0.75) / (0.25 * 0.5);
    for (c, fn_max) in cases.iter().zip([10.0f64, 15.0]) {
        let quasi_static = 2.0 * 0.01 * ((0.8 * fn_max).powi(2) - (0.5 * 9.81f64 / 2.0).powi(2)).sqrt();
        assert!((f(&c["global"]["eta"]) - (quasi_static - i_yy * s_ddot)).abs() < 1e-4, "{}", c["global"]);
        assert_eq!(c["simulation"]["status"], "passed", "{text}");
        let poses = c["simulation"]["details"]["poses"].as_array().unwrap();
        assert_eq!(poses.len(), 46);
        for p in poses {
            assert_eq!(p["verdict"]["kind"], "pass", "{} pose {}: {}", c["id"], p["index"], p["verdict"]);
            assert_eq!(p["constraint"], "free");
            for run in ["forward", "backward"] {
                let err = f(&p["bracket"][run]["spatial_accel_error"]);
                assert!(err < 0.015, "{} pose {} {run}: {err}", c["id"], p["index"]);
            }
        }
    }
}

/// A lever on a hinge with dry friction, turned against its spring either way
/// (`tests/fixtures/lever_friction.toml`): `eta(q) = 0.16 - 0.6 |q| - friction`.
/// The friction is the joint's own in the simulation, so the lever sticks
/// where the loads stay within it: with `eta < 0` from the start it stays
/// where it is (before, applied as a constant moment against the turn, it was
/// driven back to q = -0.067 rad), and the bracket's backward run does not
/// move; with `eta` crossing zero the rollout stops there, either way.
#[test]
fn a_lever_with_dry_friction_sticks_and_its_rollout_stops_where_eta_crosses_zero() {
    let (code, text, r) = run("tests/fixtures/lever_friction.toml", "lever");
    assert_eq!(code, 0, "{text}");
    let cases = r["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 4);
    for case in cases {
        let id = case["id"].as_str().unwrap();
        let friction = if id.starts_with("friction=0.1") { 0.1 } else { 0.2 };
        assert_eq!(case["simulation"]["status"], "passed", "{id}: {text}");
        let eta_end = 0.16 - 0.6 * 12_f64.to_radians() - friction;
        assert!((f(&case["global"]["eta"]) - eta_end).abs() < 1e-6, "{id}: {}", case["global"]);
        let details = &case["simulation"]["details"];
        let rollout = &details["rollout"]["report"];
        assert_eq!(rollout["verdict"]["kind"], "pass", "{id}: {}", rollout["verdict"]);
        let stop = f(&rollout["simulated_stop_s"]);
        let pose0 = &details["poses"][0];
        if friction == 0.1 {
            // eta(0) = 0.06 > 0: zero at |q| = 0.1 rad
            assert!((stop - 0.1).abs() < f(&rollout["stop_tolerance"]), "{id}: stopped at {stop}");
            let backward = f(&pose0["bracket"]["backward"]["displacement"]);
            assert!(backward.abs() < 1e-9, "{id}: resisted by more than eta it moved {backward} rad");
        } else {
            // eta(0) = -0.04: the friction's 0.2 N·m holds it
            assert!(stop.abs() < 1e-9, "{id}: the rollout moved to {stop} rad");
            let moved = f(&pose0["dynamic"]["task_displacement"]);
            assert!(moved.abs() < 1e-9, "{id}: pose 0 moved {moved} rad");
        }
    }
}
