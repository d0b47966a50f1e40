//! End-to-end tests of `harness plan`: candidates from a file printed as
//! JSON in file order, the best placement's scenario file run by `harness
//! run` as it is and giving the same `eta*`, the outputs written whole (no
//! partial folder), bad candidate files and a missing `--variant` (exit 2),
//! a sampled plan with the simulation check of its best placement, and the
//! map recorded (`map.rrd`, `map.mcap`: every candidate, colours monotone in
//! `eta*`) unless `--no-log`, and `--refine`.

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

/// `harness run` of the door handle plan's `best_turn.toml` (into `dir/run`): its `eta*`.
fn run_best_turn(dir: &std::path::Path, plan_dir: &std::path::Path) -> f64 {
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
    results["cases"][0]["global"]["eta"].as_f64().unwrap()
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
    let run_eta = run_best_turn(&dir, &plan_dir);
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

/// `--refine`: the pinch at x = 0.10 m is refined to the tip; `ranking.json`
/// states the gain over the sample, `best_turn.toml` is the refined
/// placement, and `harness run` of it gives the refined `eta*`, docs/paper-tasks.md's largest.
#[test]
fn refine_writes_the_gain_and_the_refined_best_runs_with_its_eta() {
    let dir = tmp("refine");
    let file = dir.join("c.json");
    std::fs::write(
        &file,
        r#"[{"id": "mid", "fingers": {"c1": {"at": [0.1, 0.02, 0.0]}, "c2": {"at": [0.1, -0.02, 0.0]}}}]"#,
    )
    .unwrap();
    let out = dir.join("out");
    let o = bin()
        .args(["plan", "scenarios/door_handle.toml", "--variant", "x_c=0.2", "--refine", "--no-log", "--candidates"])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{}{}", text, String::from_utf8_lossy(&o.stderr));
    assert!(text.contains("refined mid") && text.contains("(+2.000000)"), "{text}");
    let plan_dir = out.join("door_handle").join("plan");
    let ranking: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(plan_dir.join("ranking.json")).unwrap()).unwrap();
    let refined = &ranking["tasks"][0]["refined"][0];
    let closed_max = 20.0 * (0.2 + 0.004) - 0.6 * std::f64::consts::FRAC_PI_3;
    let eta = refined["eta"].as_f64().unwrap();
    assert!((eta - closed_max).abs() < 1e-6, "{refined}");
    assert!((refined["gain"].as_f64().unwrap() - 2.0).abs() < 1e-6, "{refined}");
    assert_eq!(refined["from"], "mid");
    assert_eq!(ranking["tasks"][0]["simulation"], "passed", "{ranking}");
    let best = std::fs::read_to_string(plan_dir.join("best_turn.toml")).unwrap();
    assert!(best.contains("candidate \"mid refined\""), "{best}");
    let run_eta = run_best_turn(&dir, &plan_dir);
    assert!((run_eta - eta).abs() <= 1e-9, "run {run_eta} refined {eta}");
    // by gradient ascent (the default): 1 cm steps along d eta / d x to the tip, then the step halves
    assert_eq!(ranking["tasks"][0]["refine"]["method"], "gradient", "{ranking}");
    assert_eq!(refined["stopped"], "step below min_step_m", "{refined}");
    let gradient_evaluations = refined["evaluations"].as_u64().unwrap();
    // the compass search reaches the same, in more evaluations
    let o = bin()
        .args(["plan", "scenarios/door_handle.toml", "--variant", "x_c=0.2", "--refine", "--refine-method", "compass"])
        .args(["--no-log", "--no-sim", "--candidates"])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let ranking: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(plan_dir.join("ranking.json")).unwrap()).unwrap();
    let compass = &ranking["tasks"][0]["refined"][0];
    assert_eq!(ranking["tasks"][0]["refine"]["method"], "compass");
    assert!((compass["eta"].as_f64().unwrap() - eta).abs() < 1e-6, "{compass}");
    assert!(compass["evaluations"].as_u64().unwrap() > gradient_evaluations, "{compass} vs {gradient_evaluations}");
    // --refine-method needs --refine, and names a method
    for bad in [&["--refine-method", "compass"][..], &["--refine", "--refine-method", "newton"][..]] {
        let o = bin()
            .args([
                "plan",
                "scenarios/door_handle.toml",
                "--variant",
                "x_c=0.2",
                "--no-log",
                "--no-sim",
                "--candidates",
            ])
            .arg(&file)
            .args(bad)
            .arg("--out")
            .arg(dir.join("bad"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {err}");
        assert!(err.contains("--refine"), "{bad:?}: {err}");
        assert!(!dir.join("bad").exists(), "{bad:?}: nothing written");
    }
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

/// Relative luminance (Rec. 709) of a Foxglove colour: viridis's rises from its first stop to its last.
fn luminance(c: &serde_json::Value) -> f64 {
    let f = |k: &str| c[k].as_f64().unwrap();
    0.2126 * f("r") + 0.7152 * f("g") + 0.0722 * f("b")
}

#[test]
fn the_plan_map_is_recorded_with_every_candidate_coloured_by_eta_and_no_log_skips_it() {
    let dir = tmp("map");
    let out = dir.join("out");
    let o = bin()
        .args(["plan", "scenarios/door_handle.toml", "--variant", "x_c=0.2", "--no-sim", "--top", "3", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let plan_dir = out.join("door_handle").join("plan");
    assert!(plan_dir.join("map.rrd").is_file());
    assert!(std::fs::metadata(plan_dir.join("map.rrd")).unwrap().len() > 1000);
    let bytes = std::fs::read(plan_dir.join("map.mcap")).unwrap();
    let msgs: Vec<_> = mcap::MessageStream::new(&bytes).unwrap().map(|m| m.unwrap()).collect();
    let topics: Vec<&str> = msgs.iter().map(|m| m.channel.topic.as_str()).collect();
    assert_eq!(topics, ["/plan/map", "/plan/ranking"]);
    assert_eq!(msgs[0].channel.schema.as_ref().unwrap().name, "foxglove.SceneUpdate");
    assert_eq!(msgs[1].channel.schema.as_ref().unwrap().name, "grasp.PlanMap");
    let scene: serde_json::Value = serde_json::from_slice(&msgs[0].data).unwrap();
    let map: serde_json::Value = serde_json::from_slice(&msgs[1].data).unwrap();
    assert_eq!(map["scenario"], "door_handle");
    assert_eq!(map["variant"], "x_c=0.2");
    // as many candidates as the table has rows, each with both fingertips (a pinch)
    let rows = {
        use std::io::Read;
        let mut s = String::new();
        flate2::read::GzDecoder::new(std::fs::File::open(plan_dir.join("candidates.csv.gz")).unwrap())
            .read_to_string(&mut s)
            .unwrap();
        s.lines().count() - 1
    };
    let candidates = map["candidates"].as_array().unwrap();
    assert_eq!(candidates.len(), rows);
    assert!(rows > 100, "{rows}");
    assert!(candidates.iter().all(|c| c["points_m"].as_array().unwrap().len() == 2));
    let entities = scene["entities"].as_array().unwrap();
    let ids: Vec<&str> = entities.iter().map(|e| e["id"].as_str().unwrap()).collect();
    assert_eq!(ids, ["plan/object", "plan/turn"]);
    assert_eq!(entities[0]["cubes"].as_array().unwrap().len(), 1, "the handle's box");
    let spheres = entities[1]["spheres"].as_array().unwrap();
    // the candidates' fingertips first, in file order, then the best (3 x 2) and the colour scale
    assert!(spheres.len() >= 2 * rows + 6, "{} spheres for {rows} candidates", spheres.len());
    let best = &map["tasks"][0]["best"];
    assert_eq!(best.as_array().unwrap().len(), 3);
    assert_eq!(map["tasks"][0]["unit"], "N·m");
    let texts: Vec<&str> =
        entities[1]["texts"].as_array().unwrap().iter().map(|t| t["text"].as_str().unwrap()).collect();
    assert!(
        texts
            .iter()
            .any(|t| t.starts_with(&format!("#1 {}: eta* = ", best[0]["id"].as_str().unwrap())) && t.ends_with("N·m")),
        "{texts:?}"
    );
    let (lo, hi) =
        (map["tasks"][0]["eta_range"][0].as_f64().unwrap(), map["tasks"][0]["eta_range"][1].as_f64().unwrap());
    assert!(hi > lo + 1.0, "{lo} {hi}");
    // each fingertip where the candidate's points say, its colour rising with eta*
    let mut by_eta: Vec<(f64, f64)> = Vec::new();
    for (i, c) in candidates.iter().enumerate() {
        let eta = c["etas"][0].as_f64().expect("every pinch on the handle is feasible");
        for k in 0..2 {
            let s = &spheres[2 * i + k];
            let p = &c["points_m"][k];
            for (a, axis) in ["x", "y", "z"].iter().enumerate() {
                assert!((s["pose"]["position"][axis].as_f64().unwrap() - p[a].as_f64().unwrap()).abs() < 1e-12);
            }
            by_eta.push((eta, luminance(&s["color"])));
        }
    }
    by_eta.sort_by(|a, b| a.0.total_cmp(&b.0));
    for w in by_eta.windows(2) {
        assert!(w[1].1 >= w[0].1 - 1e-9, "colour not monotone in eta*: {:?} then {:?}", w[0], w[1]);
    }
    let (first, last) = (by_eta[0], by_eta[by_eta.len() - 1]);
    assert!(first.0 == lo && last.0 == hi);
    assert!(first.1 < 0.15 && last.1 > 0.8, "the scale's ends: dark purple, yellow: {first:?} {last:?}");

    // --no-log: the same plan without the recordings
    let o = bin()
        .args(["plan", "scenarios/door_handle.toml", "--variant", "x_c=0.2", "--no-sim", "--no-log", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(plan_dir.join("map.png").is_file());
    assert!(!plan_dir.join("map.rrd").exists() && !plan_dir.join("map.mcap").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Issue 31: `harness plan` of a scenario with a finger on a URDF arm wrote
/// the URDF's absolute path into `best_<task>.toml`, which the scenario reader
/// refuses (a URDF path may not leave the scenario's folder): the plan's own
/// simulation check then failed (exit 2). Now the URDF is copied beside the
/// file under the name it gives it, and the plan folder runs as it is from
/// anywhere, moved too.
#[test]
fn a_plan_with_a_urdf_arm_writes_a_best_scenario_that_runs_where_it_is_written() {
    let dir = tmp("urdf");
    std::fs::create_dir_all(dir.join("scenarios")).unwrap();
    std::fs::create_dir_all(dir.join("assets/urdf")).unwrap();
    std::fs::copy(root().join("assets/urdf/planar_arm_3r.urdf"), dir.join("assets/urdf/planar_arm_3r.urdf")).unwrap();
    // the arm's finger on top (the chain holds it), a free finger below that plan moves
    let arm = std::fs::read_to_string(root().join("scenarios/door_handle_arm.toml")).unwrap();
    let free = "[[finger]]\nname = \"c2\"\nat = [\"x_c\", \"-H/2\", 0.0]\napproach = [0.0, 1.0, 0.0]\n\
                tangent = [1.0, 0.0, 0.0]\nmodel = \"sfce\"\nmu = 0.2\ne = [1.0, 1.0, 0.03]\nfn_max = 20.0\n\n[[support]]";
    let text = arm.replacen("[[support]]", free, 1)
        + "\n[plan]\nseed = 1\n\n[plan.finger.c2]\nface = \"-y\"\nspacing_m = 0.02\n";
    std::fs::write(dir.join("scenarios/arm.toml"), text).unwrap();
    let o = bin()
        .current_dir(&dir)
        .args(["plan", "scenarios/arm.toml", "--variant", "x_c=0.1", "--no-log", "--out", "out"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let plan = dir.join("out/door_handle_arm/plan");
    let best = std::fs::read_to_string(plan.join("best_turn.toml")).unwrap();
    assert!(best.contains("urdf = \"urdf/planar_arm_3r.urdf\""), "{best}");
    assert!(plan.join("urdf/planar_arm_3r.urdf").is_file());
    // moved away from the scenarios and their assets, run from its own folder
    let moved = dir.join("elsewhere");
    std::fs::rename(&plan, &moved).unwrap();
    let o = bin()
        .current_dir(&moved)
        .args(["run", "best_turn.toml", "--no-log", "--no-plots", "--out", "o"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
}

/// `--refine` of a plan sampled from `[plan]` keeps each sampled finger in its region: the door
/// handle's c1 limited to x <= 0.1037 m on its face ends at that bound, the closed form's best
/// there (`20 N (x + mu H / 2) - k_t 60 deg`), to 1e-4; a region without an area (x = 0.1 exactly)
/// has nowhere to move a finger: exit 2 naming its `within`, nothing written.
#[test]
fn refine_keeps_sampled_fingers_in_their_region_and_refuses_one_without_area() {
    let dir = tmp("refine-region");
    let text = std::fs::read_to_string(root().join("scenarios/door_handle.toml")).unwrap();
    let with = |max_x: &str, min_x: &str| {
        text.replace(
            "[plan.finger.c1]\nface = \"+y\"",
            &format!("[plan.finger.c1]\nface = \"+y\"\nwithin = {{ min = [{min_x}, -1.0, -1.0], max = [{max_x}, 1.0, 1.0] }}"),
        )
    };
    let region = dir.join("door_handle.toml");
    std::fs::write(&region, with("0.1037", "0.0")).unwrap();
    let out = dir.join("out");
    let o = bin()
        .args(["plan", "--variant", "x_c=0.2", "--refine", "--no-sim", "--no-log", "--top", "3", "--out"])
        .arg(&out)
        .arg(&region)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let ranking: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("door_handle").join("plan").join("ranking.json")).unwrap(),
    )
    .unwrap();
    let refined = &ranking["tasks"][0]["refined"][0];
    let x = refined["fingers"][0]["contact"][0].as_f64().unwrap();
    assert!((x - 0.1037).abs() < 1e-4, "c1 at x = {x}: {refined}");
    let closed = 20.0 * (0.1037 + 0.2 * 0.04 / 2.0) - 0.6 * std::f64::consts::FRAC_PI_3;
    assert!((refined["eta"].as_f64().unwrap() - closed).abs() < 1e-4, "{refined} vs {closed}");
    // x = 0.1 exactly: a line on the face
    std::fs::write(&region, with("0.1", "0.1")).unwrap();
    let flat_out = dir.join("flat");
    let o = bin()
        .args(["plan", "--variant", "x_c=0.2", "--refine", "--no-sim", "--no-log", "--out"])
        .arg(&flat_out)
        .arg(&region)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("plan.finger.c1.within") && err.contains("no area"), "{err}");
    assert!(!flat_out.exists(), "nothing written");
    std::fs::remove_dir_all(&dir).unwrap();
}
