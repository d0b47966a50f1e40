//! End-to-end tests of the simulation check in `harness run` (issue 4): the
//! figures in results.json for the door handle, the pivot and the slide, and
//! the exit code when a check that a scenario expects to pass fails.

use std::path::PathBuf;
use std::process::Command;
use std::sync::OnceLock;

use super::common::root;
use serde_json::Value;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("harness-sim-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str], out: &PathBuf) -> (i32, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_harness"))
        .current_dir(root())
        .args(["run", "--no-log", "--out"])
        .arg(out)
        .args(args)
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr),
    )
}

/// The three paper scenarios, run once for all tests.
fn paper() -> &'static (i32, PathBuf) {
    static RUN: OnceLock<(i32, PathBuf)> = OnceLock::new();
    RUN.get_or_init(|| {
        let out = tmp("paper");
        let (code, text) =
            run(&["scenarios/door_handle.toml", "scenarios/cuboid_pivot.toml", "scenarios/cuboid_slide.toml"], &out);
        assert_eq!(code, 0, "{text}");
        (code, out)
    })
}

fn results(name: &str) -> Value {
    let (_, out) = paper();
    serde_json::from_str(&std::fs::read_to_string(out.join(name).join("results.json")).unwrap()).unwrap()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn door_handle_poses_with_positive_eta_turn_at_eta_over_i_hinge() {
    let r = results("door_handle");
    // I about the hinge: box about its centroid plus m (L/2)^2
    let i_hinge = 0.3 * (0.2f64.powi(2) + 0.04f64.powi(2)) / 12.0 + 0.3 * 0.1f64.powi(2);
    let (mut positive, mut negative) = (0, 0);
    for c in r["cases"].as_array().unwrap() {
        let sim = &c["simulation"];
        assert_eq!(sim["status"], "passed", "{}", c["id"]);
        let poses = sim["details"]["poses"].as_array().unwrap();
        assert_eq!(poses.len(), 61, "every pose is validated");
        assert_eq!(sim["details"]["settings"]["tolerances"]["accel_rel"], 0.05);
        for p in poses {
            let eta = f(&p["eta"]);
            assert_eq!(p["verdict"]["kind"], "pass", "{} pose {}: {}", c["id"], p["index"], p["verdict"]["reason"]);
            assert_eq!(p["constraint"], "hinge");
            assert!((f(&p["effective_inertia"]) - i_hinge).abs() < 1e-9);
            let dynamic = &p["dynamic"];
            if eta > 0.0 {
                let predicted = eta / i_hinge;
                let err = (f(&dynamic["accel_measured"]) - predicted).abs() / predicted;
                assert!(
                    err < 0.05,
                    "{} pose {}: accel {} vs {predicted}",
                    c["id"],
                    p["index"],
                    dynamic["accel_measured"]
                );
                assert!(f(&dynamic["task_displacement"]) > 0.0);
                // the bracket: 0.98 eta resisted, it turns at 0.02 eta / I
                let fwd = &p["bracket"]["forward"];
                assert!((f(&fwd["accel_expected"]) - 0.02 * predicted).abs() < 1e-9 * predicted);
                assert!(f(&fwd["accel_error"]) <= 0.015, "{fwd}");
                assert!(f(&p["bracket"]["backward"]["accel_measured"]) < 0.0);
                positive += 1;
            } else {
                assert!(p["bracket"].is_null());
                assert!(f(&dynamic["task_displacement"]) <= 1e-4, "eta <= 0 does not turn in the task direction");
                negative += 1;
            }
        }
    }
    assert!(positive > 250 && negative > 40, "{positive} {negative}");
}

#[test]
fn door_handle_x_c_0_rollout_stops_at_the_zero_crossing() {
    let r = results("door_handle");
    let c = &r["cases"][0];
    assert_eq!(c["id"], "x_c=0/turn");
    let predicted = f(&c["global"]["zero_crossing_s"]);
    assert!((predicted.to_degrees() - 15.28).abs() < 0.01, "{}", predicted.to_degrees());
    let rollout = &c["simulation"]["details"]["rollout"];
    assert_eq!(rollout["status"], "pass", "{rollout}");
    let rep = &rollout["report"];
    assert_eq!(rep["ended_by"], "settled");
    let stop = f(&rep["simulated_stop_s"]);
    assert!((stop - predicted).abs() < 0.5f64.to_radians(), "stop {} deg", stop.to_degrees());
    assert!(f(&rep["solves"]) > 100.0, "loads re-solved along the way");
    // the other cases' eta stays positive: no stop to compare, and the results say why
    for c in &r["cases"].as_array().unwrap()[1..] {
        let ro = &c["simulation"]["details"]["rollout"];
        assert_eq!(ro["status"], "not_run");
        assert!(ro["reason"].as_str().unwrap().contains("does not cross zero"));
    }
}

#[test]
fn pivot_passing_poses_hold_the_edge_and_turn_at_eta_over_i_edge() {
    let r = results("cuboid_pivot");
    let i_edge = 1.0 * (0.3f64.powi(2) + 0.1f64.powi(2)) / 3.0;
    let (mut passed, mut validated) = (0, 0);
    for c in r["cases"].as_array().unwrap() {
        assert_ne!(c["simulation"]["status"], "failed", "{}", c["id"]);
        for p in c["simulation"]["details"]["poses"].as_array().unwrap() {
            validated += 1;
            let v = &p["verdict"];
            if v["kind"] != "pass" {
                // a physical reason, documented at that pose: never a blanket case expectation
                assert_eq!(v["kind"], "model_disagrees", "{p}");
                assert_eq!(v["as_expected"], true, "{p}");
                assert!(p["why"].is_string(), "documented at the pose: {p}");
                assert!(v["reason"].as_str().unwrap().contains("does not model"), "{p}");
                continue;
            }
            assert_eq!(p["constraint"], "sticking_axis");
            let eta = f(&p["eta"]);
            passed += 1;
            if eta > 0.0 {
                // resisted by 0.98 eta: turned about the edge at 0.02 eta / I_edge without slipping
                let fwd = &p["bracket"]["forward"];
                assert!(f(&fwd["displacement"]) > 0.0);
                assert!(f(&fwd["max_slip_m"]) < 1e-3 && f(&fwd["max_separation_m"]) < 1e-3, "{p}");
                assert!((f(&p["effective_inertia"]) - i_edge).abs() < 1e-9);
                assert!(f(&fwd["accel_error"]) <= 0.015, "{} pose {}: {fwd}", c["id"], p["index"]);
                // the edge's simulated force is the metric's (its split between the two
                // vertices along the edge is statically indeterminate, so the sum is compared)
                let (mut model, mut sim) = ([0.0; 3], [0.0; 3]);
                for e in p["environment"].as_array().unwrap().iter().filter(|e| e["mode"] == "sticking") {
                    for k in 0..3 {
                        model[k] += f(&e["model_force_world_n"][k]);
                        sim[k] += f(&e["sim_force_world_n"][k]);
                    }
                }
                let d: f64 = (0..3).map(|k| (model[k] - sim[k]).powi(2)).sum::<f64>().sqrt();
                assert!(d < 0.05 + 0.02 * model[2].abs(), "{model:?} vs {sim:?}: {p}");
            }
        }
    }
    // the six documented poses (issue 27: x_E = 0 lowering at 0 deg among them) disagree; every other passes
    assert_eq!((passed, validated), (540, 546));
    // issue 27: lowering at 0 deg with the fingers at x_E = 0 bracketed eta within the window, but the
    // far corners (a few um up after settling) close later in the run: the motion is blocked there
    let c = r["cases"].as_array().unwrap().iter().find(|c| c["id"] == "x_E=0/lower").unwrap();
    let p = &c["simulation"]["details"]["poses"][0];
    assert_eq!(p["verdict"]["kind"], "model_disagrees", "{p}");
    let reason = p["verdict"]["reason"].as_str().unwrap();
    assert!(reason.contains("closes at") && reason.contains("so the motion is blocked there"), "{p}");
    assert_eq!(c["simulation"]["status"], "as_documented");
    // x_E = 0.4 L, alpha = 50 deg: the bracket confirms eta; the full-eta run from rest slips
    let c = r["cases"].as_array().unwrap().iter().find(|c| c["id"] == "x_E=0.12/lift").unwrap();
    let p = &c["simulation"]["details"]["poses"][50];
    assert_eq!(p["verdict"]["kind"], "pass");
    assert_eq!(p["dynamic"]["assessment"], "model_disagrees");
    assert!((f(&p["dynamic"]["disagreement"]["required_friction_ratio"]) - 0.438).abs() < 0.01, "{p}");
}

#[test]
fn slide_reports_model_disagrees_with_figures() {
    let r = results("cuboid_slide");
    for c in r["cases"].as_array().unwrap() {
        let sim = &c["simulation"];
        assert_eq!(sim["status"], "as_documented", "{}", c["id"]);
        assert_eq!(sim["details"]["expectation"], "model_disagrees");
        let poses = sim["details"]["poses"].as_array().unwrap();
        assert!(!poses.is_empty());
        let mut disagree = 0;
        for p in poses {
            assert_eq!(p["constraint"], "sliding_contacts");
            let d = &p["dynamic"]["disagreement"];
            // the model lets the ground push along the task; physics accelerates slower
            assert!(f(&d["sim_accel"]) < f(&d["model_accel"]), "{d}");
            assert!(f(&d["model_environment_force_along_task_n"]).is_finite());
            assert!(f(&d["sim_environment_force_along_task_n"]).is_finite());
            // the bracket either confirms eta (the optimum left the ground's friction opposing the
            // motion) or disagrees, with the figures
            if p["verdict"]["kind"] != "pass" {
                assert_eq!(p["verdict"]["kind"], "model_disagrees");
                let reason = p["verdict"]["reason"].as_str().unwrap();
                assert!(reason.contains("kinetic friction") && reason.contains(" N"), "{reason}");
                disagree += 1;
            }
        }
        assert!(disagree >= 30, "{} {disagree}", c["id"]);
    }
    // the paper's GWS pose: x_E = 0.4 L, alpha = 50 deg, +X
    let c = &r["cases"][2];
    assert_eq!(c["id"], "x_E=0.12/+X");
    let d = &c["simulation"]["details"]["poses"][50]["dynamic"]["disagreement"];
    assert!((f(&d["model_accel"]) - 6.207).abs() < 0.01, "{d}");
    assert!((f(&d["model_environment_force_along_task_n"]) - 1.44).abs() < 0.02, "{d}");
    assert!(f(&d["sim_environment_force_along_task_n"]) < -0.3, "{d}");
}

#[test]
fn a_scenario_expecting_a_pass_that_the_simulation_fails_exits_1() {
    let dir = tmp("wrong-expect");
    let text = std::fs::read_to_string(root().join("scenarios/cuboid_slide.toml")).unwrap();
    let from = "expect = \"model_disagrees\"";
    assert!(text.contains(from));
    let file = dir.join("slide_expects_pass.toml");
    std::fs::write(&file, text.replacen(from, "expect = \"pass\"\nposes = [50]", 1)).unwrap();
    let out = dir.join("out");
    let (code, text) = run(&[file.to_str().unwrap()], &out);
    assert_eq!(code, 1, "{text}");
    let r: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("cuboid_slide").join("results.json")).unwrap()).unwrap();
    for c in r["cases"].as_array().unwrap() {
        assert_eq!(c["simulation"]["status"], "failed");
        assert_eq!(c["simulation"]["details"]["counts"]["not_as_expected"], 1);
    }
    assert!(text.contains("failed"), "the summary table shows the verdict: {text}");
    // the same run without the simulation passes: the exit code comes from the check
    let (code, _) = run(&["--no-sim", file.to_str().unwrap()], &dir.join("out2"));
    assert_eq!(code, 0);
}

/// The companion scenarios with contact modes from the motion (issue 13):
/// every pose of the slide passes with its ground contacts sliding, the
/// pivot's blocked poses are checked and pass, and `eta.csv` names the
/// contacts that are not sticking.
#[test]
fn the_modes_companions_pass_every_pose_and_name_their_modes() {
    let out = tmp("modes");
    let (code, text) = run(&["scenarios/cuboid_slide_modes.toml", "scenarios/cuboid_pivot_modes.toml"], &out);
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("contact modes: sliding at 91 poses"), "{text}");
    for (name, validated) in [("cuboid_slide_modes", 364), ("cuboid_pivot_modes", 546)] {
        let r: Value =
            serde_json::from_str(&std::fs::read_to_string(out.join(name).join("results.json")).unwrap()).unwrap();
        let (mut pass, mut total, mut blocked) = (0, 0, 0);
        for c in r["cases"].as_array().unwrap() {
            let d = &c["simulation"]["details"];
            pass += d["counts"]["pass"].as_u64().unwrap();
            total += d["counts"]["validated"].as_u64().unwrap();
            for p in d["poses"].as_array().unwrap() {
                if p.get("drive").is_some() {
                    blocked += 1;
                    assert!(p["environment"].as_array().unwrap().iter().any(|e| e["mode"] == "blocked"));
                }
            }
        }
        assert_eq!((pass, total), (validated, validated), "{name}");
        assert_eq!(blocked, if name == "cuboid_pivot_modes" { 6 } else { 0 }, "{name}");
    }
    let csv = std::fs::read_to_string(out.join("cuboid_pivot_modes").join("eta.csv")).unwrap();
    assert!(csv.starts_with("case,task,params,index,s,eta,status,solve_us,modes,t_s,s_dot,s_ddot\n"), "{csv}");
    let row = csv.lines().find(|l| l.starts_with("x_E=0/lower,lower,x_E=0,0,")).unwrap();
    assert!(row.contains(",blocked,") && row.ends_with("e3=blocked;e4=blocked,,,"), "{row}");
    let _ = std::fs::remove_dir_all(&out);
}

/// Issue 17: a case whose only non-pass was documented read `model_disagrees`
/// although it had no such verdict (a documented `fail`, say); and
/// `results.json` named the task but not its resolved screw.
#[test]
fn a_case_whose_only_non_pass_is_documented_reads_as_documented() {
    let out = tmp("as-documented");
    let (code, text) = run(&["scenarios/book_tip.toml"], &out);
    assert_eq!(code, 0, "{text}");
    // the status column says as_documented; only the line naming the deciding check says model_disagrees
    let rows = || text.lines().filter(|l| !l.trim_start().starts_with("simulation: "));
    assert!(rows().any(|l| l.contains("as_documented")) && !rows().any(|l| l.contains(" model_disagrees")), "{text}");
    let r: Value = serde_json::from_str(&std::fs::read_to_string(out.join("book_tip/results.json")).unwrap()).unwrap();
    for c in r["cases"].as_array().unwrap() {
        assert_eq!(c["simulation"]["status"], "as_documented", "{}", c["id"]);
        let poses = c["simulation"]["details"]["poses"].as_array().unwrap();
        let not_passed: Vec<&Value> = poses.iter().filter(|p| p["verdict"]["kind"] != "pass").collect();
        assert_eq!(not_passed.len(), 1, "{}", c["id"]);
        assert_eq!(not_passed[0]["index"], 90);
        assert!(not_passed[0]["why"].as_str().unwrap().contains("end face"));
    }
    // the summary lists the rising crossing, not "0.0 deg" alone
    assert!(text.contains("up 75.3 deg") && text.contains("up 79.9 deg"), "{text}");
}

#[test]
fn results_json_names_the_resolved_task_screw_and_its_twist() {
    let door = results("door_handle");
    let t = &door["cases"][0]["task_screw"];
    assert_eq!(t["frame"], "world");
    assert_eq!(t["source"], "motion");
    assert_eq!(t["direction"], serde_json::json!([0.0, 0.0, -1.0]));
    assert_eq!(t["pitch"], "inf");
    assert_eq!(t["eta_unit"], "N·m");
    assert_eq!(t["twist"], serde_json::json!([0.0, 0.0, 0.0, 0.0, 0.0, -1.0]));
    let slide = results("cuboid_slide");
    let plus_x = slide["cases"].as_array().unwrap().iter().find(|c| c["task"] == "+X").unwrap();
    let t = &plus_x["task_screw"];
    assert_eq!(
        (&t["source"], &t["pitch"], &t["eta_unit"]),
        (&Value::from("given"), &Value::from(0.0), &Value::from("N"))
    );
    assert_eq!(t["direction"], serde_json::json!([1.0, 0.0, 0.0]));
    assert_eq!(t["twist"], serde_json::json!([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]));
}

/// The scenarios of issue 17 pass their simulation checks; the jar lid's
/// horizon is shortened (and says so), the mug is checked as a free body.
#[test]
fn the_authoring_scenarios_pass_their_simulation_checks() {
    let out = tmp("authoring");
    let (code, text) = run(&["scenarios/jar_lid.toml", "scenarios/mug_lift.toml", "scenarios/book_push.toml"], &out);
    assert_eq!(code, 0, "{text}");
    for name in ["jar_lid", "mug_lift", "book_push"] {
        let r: Value =
            serde_json::from_str(&std::fs::read_to_string(out.join(name).join("results.json")).unwrap()).unwrap();
        for c in r["cases"].as_array().unwrap() {
            assert_eq!(c["simulation"]["status"], "passed", "{name} {}", c["id"]);
            let mut shortened = 0;
            for p in c["simulation"]["details"]["poses"].as_array().unwrap() {
                if name == "jar_lid" {
                    let step = 3f64.to_radians();
                    assert!(f(&p["bracket"]["forward"]["displacement"]).abs() <= step, "{p}");
                    let h = &p["horizon_shortened"];
                    if !h.is_null() {
                        shortened += 1;
                        assert!(f(&h["horizon_s"]) < 0.05 && f(&h["configured_displacement"]) > step, "{p}");
                        assert!((f(&h["motion_step"]) - step).abs() < 1e-12);
                    }
                }
                if name == "mug_lift" {
                    assert_eq!(p["constraint"], "free");
                    assert!(f(&p["bracket"]["forward"]["spatial_accel_error"]) < 1e-6, "{p}");
                }
            }
            assert!(name != "jar_lid" || shortened > 10, "{name} {}: {shortened} poses shortened", c["id"]);
        }
    }
}

/// Issue 17: scenario loads (a hinge's constant moment and friction, a
/// `[[load]]` fixed in the world) must reach the simulation as the metric
/// holds them: were any left out, the bracket's forward run would accelerate
/// at (eta + 0.1 N·m)/I, and the backward run would not stop. The friction is
/// the hinge's own dry friction in the simulation (issue 27), the moment a load.
#[test]
fn scenario_loads_reach_the_simulation_as_the_metric_holds_them() {
    let dir = tmp("loads");
    let text = std::fs::read_to_string(root().join("scenarios/door_handle.toml")).unwrap();
    let text = text
        .replace("x_c = [0.0, 0.05, 0.10, 0.15, 0.20]", "x_c = [0.10, 0.20]")
        .replace("rest = 0.0\n", "rest = 0.0\nmoment = 0.05\nfriction = 0.05\n")
        .replace(
            "[validation]\n",
            "[[load]]\nname = \"pull\"\nforce = [0.0, 1.0, 0.0]\npoint = [0.1, 0.0, 0.0]\n\n[validation]\nstride = 5\n",
        );
    assert!(text.contains("moment = 0.05") && text.contains("[[load]]"));
    let file = dir.join("door_loads.toml");
    std::fs::write(&file, text).unwrap();
    let out = dir.join("out");
    let (code, log) = run(&[file.to_str().unwrap()], &out);
    assert_eq!(code, 0, "{log}");
    let r: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("door_handle/results.json")).unwrap()).unwrap();
    let plain = results("door_handle");
    for c in r["cases"].as_array().unwrap() {
        assert_eq!(c["simulation"]["status"], "passed", "{}: {}", c["id"], c["simulation"]);
        let base = plain["cases"].as_array().unwrap().iter().find(|p| p["id"] == c["id"]).unwrap();
        // each load resists the turn by 0.05 or 0.1 N·m: 0.2 N·m in all
        for (p, b) in c["poses"].as_array().unwrap().iter().zip(base["poses"].as_array().unwrap()) {
            assert!((f(&p["eta"]) - (f(&b["eta"]) - 0.2)).abs() < 1e-7, "{} pose {}", c["id"], p["index"]);
        }
        let notes = c["simulation"]["details"]["notes"].to_string();
        assert!(
            notes.contains("constant moment is applied about the hinge axis") && notes.contains("load pull"),
            "{notes}"
        );
        assert!(notes.contains("Coulomb friction is a velocity motor at rest"), "{notes}");
    }
}

/// The timed door handle (docs/timed-motions.md), simulated: every pose passes from
/// its twist; the rollout along the profile tracks it where `eta > 0` and
/// falls behind at once where the motion starts at `eta < 0` (x_c = 0), as
/// `-eta / I_hinge` integrated predicts; the quasi-static `eta*` beside the
/// timed one is the quasi-static door handle's.
#[test]
fn the_timed_door_handle_passes_from_each_pose_s_twist_and_its_rollout_falls_behind_where_eta_is_negative() {
    let out = tmp("timed-door");
    let (code, text) = run(&["--no-plots", "scenarios/door_handle_timed.toml"], &out);
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("geometry decides eta*: 0.5669 timed, 0.4517 quasi-static"), "{text}");
    let r: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("door_handle_timed/results.json")).unwrap()).unwrap();
    let quasi = results("door_handle");
    for (c, q) in r["cases"].as_array().unwrap().iter().zip(quasi["cases"].as_array().unwrap()) {
        let id = c["id"].as_str().unwrap();
        let d = &c["simulation"]["details"];
        assert_eq!(d["counts"]["pass"], 61, "{id}: {}", d["counts"]);
        assert!((f(&c["global"]["quasi_static_eta"]) - f(&q["global"]["eta"])).abs() < 1e-9, "{id}");
        let roll = &d["rollout"];
        assert_eq!(roll["status"], "pass", "{id}: {roll}");
        let t = &roll["timed"];
        assert!(f(&t["max_model_error"]) <= f(&t["tolerance"]), "{id}");
        assert!((f(&t["duration_s"]) - 0.25).abs() < 1e-12);
        if id == "x_c=0/turn" {
            // eta = -0.20 N·m at the start: behind the profile from the first step
            assert_eq!(f(&t["eta_zero_crossing_s"]), 0.0, "{t}");
            let (sim, model) = (f(&t["falls_behind"]["t_s"]), f(&t["model_falls_behind"]["t_s"]));
            assert!(sim < 0.03 && (sim - model).abs() < 2e-3, "{id}: falls behind at {sim} s, the model at {model} s");
            assert!(t["verdict"]["reason"].as_str().unwrap().contains("eta <= 0 from t = 0.0000 s"), "{t}");
        } else {
            assert!(t["falls_behind"].is_null() && t["model_falls_behind"].is_null(), "{id}: {t}");
        }
    }
}

/// The timed pivots (docs/timed-motions.md), simulated: every pose of the 0.5 s
/// trapezoid passes the bracket from its twist, and all but the minimum-jerk
/// profile's pose 0 of two lowerings (documented: it is the quasi-static
/// pivot's pose 0, whose bottom face lies on the ground); the rollouts track
/// the profile while `eta > 0` and fall behind where `eta < 0` says, within
/// 1% of the profile's duration of the reference.
#[test]
fn the_timed_pivots_pass_from_each_pose_s_twist_and_their_rollouts_fall_behind_where_eta_is_negative() {
    for (name, duration_s, passes) in [("cuboid_pivot_timed", 0.5, 546), ("cuboid_pivot_timed_smooth", 1.0, 541)] {
        let out = tmp(name);
        let (code, text) = run(&["--no-plots", &format!("scenarios/{name}.toml")], &out);
        assert_eq!(code, 0, "{text}");
        let r: Value =
            serde_json::from_str(&std::fs::read_to_string(out.join(format!("{name}/results.json"))).unwrap()).unwrap();
        let mut pass = 0;
        for c in r["cases"].as_array().unwrap() {
            let id = c["id"].as_str().unwrap();
            let d = &c["simulation"]["details"];
            assert_eq!(d["counts"]["fail"], 0, "{name} {id}: {}", d["counts"]);
            assert_eq!(d["counts"]["not_as_expected"], 0, "{name} {id}: {}", d["counts"]);
            pass += d["counts"]["pass"].as_u64().unwrap();
            let roll = &d["rollout"];
            if id.ends_with("/lower") {
                assert_eq!(roll["status"], "not_run", "{name} {id}: {roll}");
                continue;
            }
            assert_eq!(roll["status"], "pass", "{name} {id}: {roll}");
            let t = &roll["timed"];
            assert!((f(&t["duration_s"]) - duration_s).abs() < 1e-12);
            assert!(f(&t["max_model_error"]) <= f(&t["tolerance"]), "{name} {id}");
            if name.ends_with("smooth") && id == "x_E=0.12/lift" {
                // eta > 0 all the way: it tracks the whole profile
                assert!(t["falls_behind"].is_null() && t["model_falls_behind"].is_null(), "{name} {id}: {t}");
                continue;
            }
            let (sim, model) = (f(&t["falls_behind"]["t_s"]), f(&t["model_falls_behind"]["t_s"]));
            assert!(
                (sim - model).abs() < 0.01 * duration_s,
                "{name} {id}: falls behind at {sim} s, the model at {model} s"
            );
        }
        assert_eq!(pass, passes, "{name}");
    }
}

/// Lifting the pivot in 0.5 s: the timing, not the geometry, decides `eta*`.
#[test]
fn the_summary_says_when_the_timing_decides_eta_star() {
    let out = tmp("timed-pivot");
    let (code, text) = run(&["--no-sim", "--no-plots", "scenarios/cuboid_pivot_timed.toml"], &out);
    assert_eq!(code, 0, "{text}");
    let line = text.lines().skip_while(|l| !l.contains("x_E=0.12/lift")).nth(1).unwrap_or_default();
    assert!(line.contains("timing decides eta*: -0.4519 timed vs 0.6301 quasi-static"), "{text}");
}
