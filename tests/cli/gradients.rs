//! End-to-end tests of `harness run --gradients` (docs/gradients.md): every
//! optimal pose's `gradients` in results.json, `global_gradients` at the
//! argmin (the door handle's `d eta* / d x_c` against its closed form), the
//! note where the argmin is not unique, and nothing of it without the option.

use super::common::root;
use std::path::PathBuf;
use std::process::Command;

fn run(scenario: &str, name: &str, extra: &[&str]) -> serde_json::Value {
    let out = std::env::temp_dir().join(format!("harness-cli-gradients-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_harness"))
        .current_dir(root())
        .args(["run", "--no-sim", "--no-log", "--no-plots", "--out"])
        .arg(&out)
        .args(extra)
        .arg(scenario)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let stem = PathBuf::from(scenario).file_stem().unwrap().to_string_lossy().to_string();
    let text = std::fs::read_to_string(out.join(stem).join("results.json")).unwrap();
    let _ = std::fs::remove_dir_all(&out);
    serde_json::from_str(&text).unwrap()
}

/// The door handle (docs/paper-tasks.md): `eta = 20 (x_c + mu H / 2) - k_t
/// theta` for `x_c > mu H / 2`, smallest at the end of the turn (pose 60),
/// so `d eta* / d x_c` (both fingers moved along x) is 20 N there, and 0 at
/// `x_c = 0` (c2 then adds `20 (mu H / 2 - x_c)`).
#[test]
fn run_gradients_gives_every_pose_and_eta_star_the_closed_form() {
    let v = run("scenarios/door_handle.toml", "door", &["--gradients"]);
    for case in v["cases"].as_array().unwrap() {
        let x_c = case["params"]["x_c"].as_f64().unwrap();
        for pose in case["poses"].as_array().unwrap() {
            assert_eq!(pose["status"], "optimal");
            assert_eq!(pose["gradients"]["degenerate"], false, "{}", case["id"]);
        }
        let g = &case["global_gradients"];
        assert_eq!(g["argmin"], case["global"]["argmin"], "{}", case["id"]);
        assert_eq!(g["tied"].as_array().unwrap().len(), 0);
        assert!(g.get("note").is_none(), "{g}");
        let along_x: f64 =
            g["gradients"]["fingers"].as_array().unwrap().iter().map(|f| f["position"][0].as_f64().unwrap()).sum();
        let want = if x_c > 0.2 * 0.04 / 2.0 { 20.0 } else { 0.0 };
        assert!((along_x - want).abs() < 1e-6, "{}: d eta* / d x_c = {along_x}, closed form {want}", case["id"]);
    }
}

#[test]
fn a_tied_argmin_is_noted_and_run_without_the_option_has_no_gradients() {
    // the screwdriver's eta is the same at every pose: eta* has one-sided derivatives only
    let v = run("scenarios/screwdriver.toml", "screwdriver", &["--gradients"]);
    let case = &v["cases"][0];
    let g = &case["global_gradients"];
    let poses = case["poses"].as_array().unwrap().len();
    assert_eq!(g["tied"].as_array().unwrap().len(), poses - 1, "{g}");
    assert!(g["note"].as_str().unwrap().contains("not unique"), "{g}");
    let plain = run("scenarios/screwdriver.toml", "plain", &[]);
    for case in plain["cases"].as_array().unwrap() {
        assert!(case.get("global_gradients").is_none());
        assert!(case["poses"].as_array().unwrap().iter().all(|p| p.get("gradients").is_none()));
    }
}
