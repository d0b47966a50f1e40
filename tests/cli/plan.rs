//! End-to-end tests of `harness plan`: candidates from a file printed as
//! JSON in file order, the best placement's scenario file run by `harness
//! run` as it is and giving the same `eta*`, the outputs written whole (no
//! partial folder), bad candidate files and a missing `--variant` (exit 2),
//! and a sampled plan with the simulation check of its best placement.

use super::common::root;
use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_harness"));
    c.current_dir(root());
    c
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("harness-cli-plan-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const CANDIDATES: &str = r#"[
  {"id": "mid", "fingers": {"c1": {"at": [0.1, 0.02, 0.0]}, "c2": {"at": [0.1, -0.02, 0.0]}}},
  {"id": "tip", "fingers": {"c1": {"at": [0.2, 0.02, 0.005], "approach": [0, -1, 0]}, "c2": {"at": [0.2, -0.02, 0.005], "approach": [0, 1, 0]}}},
  {"id": "above", "fingers": {"c1": {"at": [0.1, 0.03, 0.0], "approach": [0, -1, 0]}}},
  {"id": "keep", "fingers": {}}
]"#;

#[test]
fn plan_json_is_in_file_order_and_the_best_runs_as_it_is_with_the_same_eta() {
    let dir = tmp("json");
    let file = dir.join("c.json");
    std::fs::write(&file, CANDIDATES).unwrap();
    let out = dir.join("out");
    let o = bin()
        .args(["plan", "scenarios/door_handle.toml", "--variant", "x_c=0.05", "--json", "--no-sim", "--candidates"])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let printed: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let list = printed.as_array().unwrap();
    let ids: Vec<&str> = list.iter().map(|c| c["id"].as_str().unwrap()).collect();
    assert_eq!(ids, ["mid", "tip", "above", "keep"]);
    let turn = |i: usize| &list[i]["tasks"]["turn"];
    assert_eq!(turn(2)["status"], "off_surface");
    assert!(turn(2)["eta"].is_null());
    for i in [0, 1, 3] {
        assert_eq!(turn(i)["status"], "optimal", "{}", list[i]);
    }
    // `keep` is the scenario's own placement at x_c = 0.05: the golden's eta*
    assert!((turn(3)["eta"].as_f64().unwrap() - 0.4516814692).abs() < 1e-9 + 1e-9);
    // the best is the tip; its scenario file runs as it is and gives the same eta*
    let plan_dir = out.join("door_handle").join("plan");
    assert!(!out.join("door_handle").join(".plan.partial").exists());
    for f in ["candidates.csv.gz", "ranking.json", "best_turn.toml", "map.png"] {
        assert!(plan_dir.join(f).is_file(), "{f}");
    }
    let ranking: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(plan_dir.join("ranking.json")).unwrap()).unwrap();
    assert_eq!(ranking["tasks"][0]["best"][0]["id"], "tip");
    assert_eq!(ranking["tasks"][0]["counts"]["off_surface"], 1);
    let run_out = dir.join("run");
    let r = bin()
        .args(["run", "--no-sim", "--no-log", "--no-plots", "--out"])
        .arg(&run_out)
        .arg(plan_dir.join("best_turn.toml"))
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(0), "{}", String::from_utf8_lossy(&r.stderr));
    let results: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(run_out.join("door_handle_best_turn").join("results.json")).unwrap(),
    )
    .unwrap();
    let run_eta = results["cases"][0]["global"]["eta"].as_f64().unwrap();
    let plan_eta = turn(1)["eta"].as_f64().unwrap();
    assert!((run_eta - plan_eta).abs() <= 1e-9, "run {run_eta} plan {plan_eta}");
    // the closed form at the tip: 20 N (L + mu H / 2) - k_t pi / 3
    assert!((plan_eta - (20.0 * (0.2 + 0.004) - 0.6 * std::f64::consts::FRAC_PI_3)).abs() < 1e-6);
    let rows = {
        use std::io::Read;
        let mut s = String::new();
        flate2::read::GzDecoder::new(std::fs::File::open(plan_dir.join("candidates.csv.gz")).unwrap())
            .read_to_string(&mut s)
            .unwrap();
        s
    };
    assert_eq!(rows.lines().count(), 5, "a header and every candidate: {rows}");
    assert!(rows.lines().nth(3).unwrap().contains("off_surface"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_candidates_and_a_missing_variant_exit_2_without_outputs() {
    let dir = tmp("bad");
    let file = dir.join("c.json");
    std::fs::write(&file, "[{\"id\": \"a\", \"fingers\": {\"c1\": {\"at\": [0.1, 0.02]}}}]").unwrap();
    let out = dir.join("out");
    let o = bin()
        .args(["plan", "scenarios/door_handle.toml", "--variant", "x_c=0.05", "--candidates"])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("c.json:1:") && err.contains("[0].fingers.c1.at") && err.contains("exactly 3"), "{err}");
    assert!(!out.join("door_handle").join("plan").exists());
    let o = bin().args(["plan", "scenarios/door_handle.toml", "--out"]).arg(&out).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--variant") && err.contains("x_c=0.2"), "{err}");
    let o =
        bin().args(["plan", "scenarios/drawer.toml", "--variant", "fn_max=10", "--out"]).arg(&out).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("[plan]") && err.contains("--candidates"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_sampled_plan_checks_its_best_placement_in_the_simulation() {
    let dir = tmp("sampled");
    let out = dir.join("out");
    let o = bin().args(["plan", "scenarios/box_pickup.toml", "--top", "3", "--out"]).arg(&out).output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{text}{}", String::from_utf8_lossy(&o.stderr));
    assert!(text.contains("simulation check: passed"), "{text}");
    let ranking: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("box_pickup").join("plan").join("ranking.json")).unwrap(),
    )
    .unwrap();
    let best = &ranking["tasks"][0]["best"][0];
    // on the vertical line through the centre of mass: the closed form's maximum, 2 mu fn_max - m g
    assert!(best["fingers"][0]["contact"][0].as_f64().unwrap().abs() < 1e-9, "{best}");
    assert!((best["eta"].as_f64().unwrap() - (2.0 * 0.8 * 10.0 - 0.4 * 9.81)).abs() < 1e-6, "{best}");
    assert_eq!(ranking["tasks"][0]["simulation"], "passed");
    std::fs::remove_dir_all(&dir).unwrap();
}
