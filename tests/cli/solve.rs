//! End-to-end tests of `harness solve FILE [--json]` (docs/problem-format.md): the
//! JSON fields, the exit codes, and bad files that must end with exit code 2
//! and a message naming the file, the line and the field, never a panic.

use super::common::root as repo;
use std::path::PathBuf;
use std::process::Command;

fn harness() -> Command {
    Command::new(env!("CARGO_BIN_EXE_harness"))
}

fn door_file() -> PathBuf {
    repo().join("tests/problems/door_handle_x005_t10.toml")
}

fn write_temp(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("harness-solve-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn solve_json_has_the_spec_fields_and_the_closed_form_value() {
    let out = harness().arg("solve").arg(door_file()).arg("--json").output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "optimal");
    // eta = 20 (0.05 + 0.2 * 0.02) - 0.6 * 10 deg
    let expected = 20.0 * 0.054 - 0.6 * 10f64.to_radians();
    assert!((v["eta"].as_f64().unwrap() - expected).abs() < 1e-6, "{}", v["eta"]);
    for key in ["fingers", "environment", "joint_torques", "iterations", "solve_us"] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    let c1 = &v["fingers"][0];
    assert_eq!(c1["name"], "c1");
    assert_eq!(c1["wrench_contact"].as_array().unwrap().len(), 6);
    assert_eq!(c1["wrench_body"].as_array().unwrap().len(), 6);
    assert_eq!(v["environment"][0]["name"], "hinge");
    // Which solver answered: the dense method, with its certificate.
    assert_eq!(v["solver"], "dense_ipm");
}

#[test]
fn solve_prints_a_table_for_a_person() {
    let out = harness().arg("solve").arg(door_file()).output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("optimal") && text.contains("eta = 0.97528"), "{text}");
    assert!(text.contains("finger:c1") && text.contains("env:hinge"), "{text}");
}

#[test]
fn an_infeasible_problem_exits_zero_with_a_null_eta() {
    // Two fingers whose friction lifts at most 2 * 0.15 * 25 = 7.5 N hold a
    // 9.81 N weight; the task (a moment about z) cannot absorb the difference.
    let text = r#"
[task]
direction = [0.0, 0.0, 1.0]
pitch = "inf"

[[finger]]
name = "left"
position = [0.0, 0.1, 0.0]
normal = [0.0, -1.0, 0.0]
model = "pcwf"
mu = 0.15
fn_max = 25.0

[[finger]]
name = "right"
position = [0.0, -0.1, 0.0]
normal = [0.0, 1.0, 0.0]
model = "pcwf"
mu = 0.15
fn_max = 25.0

[external]
force = [0.0, 0.0, -9.81]
"#;
    let path = write_temp("weak.toml", text);
    let out = harness().arg("solve").arg(&path).arg("--json").output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "infeasible");
    assert!(v["eta"].is_null());
    // Infeasibility is always clarabel's call.
    assert_eq!(v["solver"], "clarabel");
}

/// The door handle at x_c = 0.05 m (docs/paper-tasks.md): `eta = 20 (x_c +
/// mu H / 2) - k_t theta`, so `d eta / d x_c` (both fingers along x) is 20,
/// `d eta / d fn_max` of c1 is `x_c + mu H / 2 = 0.054`, of c2 0 (it
/// carries nothing), and the hinge's held `mz` costs 1 per N·m.
#[test]
fn solve_gradients_json_sits_beside_eta_with_the_closed_form() {
    let out = harness().arg("solve").arg(door_file()).args(["--json", "--gradients"]).output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let keys: Vec<&String> = v.as_object().unwrap().keys().collect();
    let at = keys.iter().position(|k| *k == "eta").unwrap();
    assert_eq!(keys[at + 1], "gradients", "{keys:?}");
    let g = &v["gradients"];
    assert_eq!(g["degenerate"], false);
    for key in ["fingers", "environment", "task", "external_wrench"] {
        assert!(g.get(key).is_some(), "missing gradients.{key}: {g}");
    }
    let fingers = g["fingers"].as_array().unwrap();
    assert_eq!(fingers.len(), 2);
    for (f, name) in fingers.iter().zip(["c1", "c2"]) {
        assert_eq!(f["name"], name);
        for key in ["position", "normal", "tangent"] {
            assert_eq!(f[key].as_array().unwrap().len(), 3, "{key}: {f}");
        }
        for key in ["mu", "fn_max"] {
            assert!(f[key].is_number(), "{key}: {f}");
        }
        assert!(f.get("fn_min").is_none(), "no fn_min in the file: {f}");
    }
    let x = |f: &serde_json::Value| f["position"][0].as_f64().unwrap();
    assert!((x(&fingers[0]) + x(&fingers[1]) - 20.0).abs() < 1e-6, "{fingers:?}");
    assert!((fingers[0]["fn_max"].as_f64().unwrap() - 0.054).abs() < 1e-6);
    assert!(fingers[1]["fn_max"].as_f64().unwrap().abs() < 1e-6);
    assert!((g["environment"][0]["held"]["mz"].as_f64().unwrap() + 1.0).abs() < 1e-6, "{g}");
    assert_eq!(g["external_wrench"].as_array().unwrap().len(), 6);
    assert!(g["task"].get("pitch").is_none(), "an infinite pitch has no pitch derivative: {g}");
    // without the option, no gradients
    let plain = harness().arg("solve").arg(door_file()).arg("--json").output().unwrap();
    let v: serde_json::Value = serde_json::from_slice(&plain.stdout).unwrap();
    assert!(v.get("gradients").is_none());
}

#[test]
fn solve_gradients_prints_them_for_a_person() {
    let out = harness().arg("solve").arg(door_file()).arg("--gradients").output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("gradients of eta (not degenerate"), "{text}");
    assert!(text.contains("d/d position [20.000000, 4.000000, 0.000000]"), "{text}");
    assert!(text.contains("d/d fn_max 0.054000") && text.contains("d/d mz -1.000000"), "{text}");
}

#[test]
fn solve_gradients_without_an_optimum_exits_2_naming_the_status() {
    let door = std::fs::read_to_string(door_file()).unwrap();
    // the hinge free in mz too: the task lies along its free span (unbounded)
    let path = write_temp("unbounded.toml", &door.replace("fixed = { mz = 0.10471975511965977 }", "fixed = {}"));
    let plain = harness().arg("solve").arg(&path).arg("--json").output().unwrap();
    assert_eq!(plain.status.code(), Some(0), "{}", String::from_utf8_lossy(&plain.stderr));
    let v: serde_json::Value = serde_json::from_slice(&plain.stdout).unwrap();
    assert_eq!(v["status"], "unbounded", "{v}");
    for json in [false, true] {
        let mut cmd = harness();
        cmd.arg("solve").arg(&path).arg("--gradients");
        if json {
            cmd.arg("--json");
        }
        let out = cmd.output().unwrap();
        assert_eq!(out.status.code(), Some(2));
        assert!(out.stdout.is_empty(), "nothing half-written: {}", String::from_utf8_lossy(&out.stdout));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("unbounded.toml") && err.contains("--gradients") && err.contains("unbounded"), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn bad_files_exit_2_with_file_line_and_field() {
    let door = std::fs::read_to_string(door_file()).unwrap();
    let cases = [
        ("nan.toml", door.replacen("mu = 0.2", "mu = nan", 1), "finger[0].mu"),
        (
            "zero_dir.toml",
            door.replace("direction = [0.0, 0.0, -1.0]", "direction = [0.0, 0.0, 0.0]"),
            "task.direction",
        ),
        (
            "zero_normal.toml",
            door.replacen("normal = [0.0, -1.0, 0.0]", "normal = [0.0, 0.0, 0.0]", 1),
            "finger[0].normal",
        ),
        ("mu.toml", door.replacen("mu = 0.2", "mu = -0.2", 1), "finger[0].mu"),
        ("e.toml", door.replacen("e = [1.0, 1.0, 0.03]", "e = [1.0, 1.0, 0.0]", 1), "finger[0].e[2]"),
        ("fn.toml", door.replacen("fn_max = 20.0", "fn_max = 20.0\nfn_min = 30.0", 1), "finger[0].fn_min"),
        ("unknown.toml", door.replacen("fn_max = 20.0", "fn_max = 20.0\nstiffness = 3.0", 1), "finger[0].stiffness"),
        ("model.toml", door.replacen("model = \"sfce\"", "model = \"rigid\"", 1), "finger[0].model"),
        (
            "jacobian.toml",
            format!("{door}\n[[manipulator]]\nfinger = \"c1\"\njacobian = [[1.0], [0.0], [0.0]]\n"),
            "manipulator[0].jacobian",
        ),
        (
            "missing_finger.toml",
            format!(
                "{door}\n[[manipulator]]\nfinger = \"thumb\"\njacobian = [[1.0], [0.0], [0.0], [0.0], [0.0], [0.0]]\n"
            ),
            "manipulator[0].finger",
        ),
    ];
    for (name, text, field) in cases {
        let path = write_temp(name, &text);
        let out = harness().arg("solve").arg(&path).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(&path.display().to_string()), "{name}: names the file: {err}");
        assert!(err.contains(field), "{name}: names {field}: {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
        // file:line:column: field
        let after = err.split(&path.display().to_string()).nth(1).unwrap_or("");
        let line: usize = after.trim_start_matches(':').split(':').next().unwrap_or("0").parse().unwrap_or(0);
        assert!(line >= 1, "{name}: a line number: {err}");
    }
}

#[test]
fn a_missing_file_exits_2() {
    let out = harness().arg("solve").arg("/nonexistent/problem.toml").output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/problem.toml"));
}

#[test]
fn explicit_modes_are_solved_and_reported() {
    // tests/problems/block_sliding.toml: the ground slides along the push, one contact has lifted off
    let path = repo().join("tests/problems/block_sliding.toml");
    let out = harness().arg("solve").arg(&path).arg("--json").output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "optimal");
    let expected = 20.0 - 0.3 * 9.81;
    assert!((v["eta"].as_f64().unwrap() - expected).abs() < 1e-6, "{} vs {expected}", v["eta"]);
    let modes = v["modes"].as_array().unwrap();
    let named: Vec<(&str, &str)> =
        modes.iter().map(|m| (m["name"].as_str().unwrap(), m["mode"].as_str().unwrap())).collect();
    assert_eq!(named, [("g1", "sliding"), ("g2", "sliding"), ("lifted", "separating")]);
    assert_eq!(modes[0]["slip"], serde_json::json!([1.0, 0.0, 0.0]));
    assert!(modes[2].get("slip").is_none());
    // the friction opposes the push: f_t = -mu f_n at each sliding contact
    for k in 0..2 {
        let w = v["environment"][k]["wrench_contact"].as_array().unwrap();
        let (ft, fnormal) = (w[0].as_f64().unwrap(), w[2].as_f64().unwrap());
        assert!((ft + 0.3 * fnormal).abs() < 1e-9, "{w:?}");
    }
    let human = harness().arg("solve").arg(&path).output().unwrap();
    let text = String::from_utf8_lossy(&human.stdout);
    assert!(text.contains("environment modes: g1 sliding, g2 sliding, lifted separating"), "{text}");
}

#[test]
fn modes_from_the_task_twist_separate_or_block() {
    // tests/problems/cuboid_face_from_twist.toml: lifting about the pivot edge lifts the far edge off
    let path = repo().join("tests/problems/cuboid_face_from_twist.toml");
    let out = harness().arg("solve").arg(&path).arg("--json").output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "optimal");
    let modes: Vec<&str> = v["modes"].as_array().unwrap().iter().map(|m| m["mode"].as_str().unwrap()).collect();
    assert_eq!(modes, ["sticking", "sticking", "separating", "separating"]);
    for k in 2..4 {
        assert_eq!(v["environment"][k]["wrench_contact"], serde_json::json!([0.0, 0.0, 0.0, 0.0, 0.0, 0.0]));
    }
    // lowering drives the far edge into the ground: blocked, exit 0 as every other status
    let text = std::fs::read_to_string(&path).unwrap();
    let lower = write_temp("lower.toml", &text.replace("direction = [0.0, -1.0, 0.0]", "direction = [0.0, 1.0, 0.0]"));
    let out = harness().arg("solve").arg(&lower).arg("--json").output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "blocked");
    assert!(v["eta"].is_null());
    assert_eq!(v["contacts"], serde_json::json!(["f1", "f2"]));
    assert_eq!(v["solver"], "none");
    assert_eq!(v["modes"][3]["mode"], "blocked");
    let human = harness().arg("solve").arg(&lower).output().unwrap();
    assert_eq!(human.status.code(), Some(0));
    let printed = String::from_utf8_lossy(&human.stdout);
    assert!(printed.contains("status: blocked: the task motion drives the object into f1, f2"), "{printed}");
    // a finite wrench pitch has no default twist: exit 2 naming task.twist
    let screw = write_temp("screw.toml", &text.replace("pitch = \"inf\"", "pitch = 0.01"));
    let out = harness().arg("solve").arg(&screw).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("task.twist") && err.contains("finite wrench pitch"), "{err}");
}
