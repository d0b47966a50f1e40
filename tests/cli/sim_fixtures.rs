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
