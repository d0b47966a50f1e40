//! End-to-end tests of the `harness` binary: `run` and `validate` on the
//! paper's scenarios, bad scenario files (exit 2 with file:line:column: field),
//! no complete-looking results file after a failure, and the speed budget.

use super::common::root;
use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_harness"));
    c.current_dir(root());
    c
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("harness-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const DOOR: &str = "scenarios/door_handle.toml";

/// Writes the door scenario with one textual replacement and runs it.
fn run_bad(name: &str, from: &str, to: &str) -> (i32, String, PathBuf) {
    let dir = tmp(name);
    let text = std::fs::read_to_string(root().join(DOOR)).unwrap();
    assert!(text.contains(from), "{from:?} not in the door scenario");
    let file = dir.join("bad.toml");
    std::fs::write(&file, text.replacen(from, to, 1)).unwrap();
    let out = dir.join("out");
    let o = bin().args(["run", "--no-sim", "--no-log", "--out"]).arg(&out).arg(&file).output().unwrap();
    (o.status.code().unwrap_or(-1), String::from_utf8_lossy(&o.stderr).to_string(), out)
}

fn assert_bad(name: &str, from: &str, to: &str, field: &str, line: usize) {
    let (code, err, out) = run_bad(name, from, to);
    assert_eq!(code, 2, "{name}: exit code {code}, stderr: {err}");
    assert!(!err.contains("panicked"), "{name}: {err}");
    let want = format!("bad.toml:{line}:");
    assert!(err.contains(&want), "{name}: expected {want} in {err}");
    assert!(err.contains(field), "{name}: expected field {field} in {err}");
    assert!(!out.join("door_handle").join("results.json").exists(), "{name}: a results file was left");
}

fn line_of(pattern: &str) -> usize {
    let text = std::fs::read_to_string(root().join(DOOR)).unwrap();
    text.lines().position(|l| l.contains(pattern)).unwrap() + 1
}

#[test]
fn bad_files_exit_2_naming_file_line_column_and_field() {
    assert_bad("unknown", "mass = 0.3 ", "masss = 0.3 ", "object", line_of("mass = 0.3"));
    assert_bad("type", "stiffness = 0.6 ", "stiffness = [0.6] ", "support[0].stiffness", line_of("stiffness = 0.6"));
    assert_bad("missing", "steps = 60 ", "", "motion[0]", line_of("[[motion]]"));
    assert_bad("negative_mass", "mass = 0.3 ", "mass = -0.3 ", "object.mass", line_of("mass = 0.3"));
    assert_bad(
        "off_surface",
        "at = [\"x_c\", \"H/2\", 0.0]",
        "at = [\"x_c\", 0.03, 0.0]",
        "finger[0].at",
        line_of("at = [\"x_c\", \"H/2\""),
    );
    assert_bad("non_finite", "fn_max = 20.0", "fn_max = nan", "finger[0].fn_max", line_of("fn_max = 20.0"));
    assert_bad("empty_motion", "angle_deg = 60.0", "angle_deg = 0.0", "motion[0]", line_of("angle_deg = 60.0"));
    assert_bad(
        "asset",
        "shape = { type = \"box\", size = [\"L\", \"H\", \"W\"], center = [\"L/2\", 0.0, 0.0] }",
        "shape = { type = \"convex_mesh\", file = \"no_such_mesh.obj\" }",
        "object.shape.file",
        line_of("shape = { type = \"box\""),
    );
}

/// Issue 31: a scenario with no `[[motion]]` was refused ("the motion is
/// empty"); it is a static hold of one pose (docs/plan.md). A task that
/// takes its screw from the motion must then give its own (exit 2, named);
/// with one, `run` evaluates and simulates the one pose.
#[test]
fn no_motion_is_a_static_hold_of_one_pose() {
    let dir = tmp("nomotion");
    let text = std::fs::read_to_string(root().join(DOOR)).unwrap();
    let start = text.find("[[motion]]").unwrap();
    let end = text.find("[[task]]").unwrap();
    let file = dir.join("hold.toml");
    let hold = format!("{}{}", &text[..start], &text[end..]);
    std::fs::write(&file, &hold).unwrap();
    let o = bin().arg("validate").arg(&file).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("hold.toml:") && err.contains("task[0].direction") && err.contains("no [[motion]]"), "{err}");
    let task = "name = \"turn\"";
    let at = hold.find(task).unwrap() + task.len();
    let own = "\ndirection = [0.0, 0.0, -1.0]\npoint = [0.0, 0.0, 0.0]\npitch = \"inf\"";
    std::fs::write(&file, format!("{}{own}{}", &hold[..at], &hold[at..])).unwrap();
    let out = dir.join("out");
    let o = bin().args(["run", "--no-log", "--no-plots", "--out"]).arg(&out).arg(&file).output().unwrap();
    super::common::assert_code(&o, 0);
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("door_handle/results.json")).unwrap()).unwrap();
    for case in results["cases"].as_array().unwrap() {
        assert_eq!(case["poses"].as_array().unwrap().len(), 1, "{}", case["id"]);
        assert!(case["global"]["eta"].is_f64(), "{}", case["id"]);
    }
}

#[test]
fn run_writes_results_csv_plots_and_problems() {
    let out = tmp("run");
    let o =
        bin().args(["run", "--no-sim", "--no-log", "--dump-problems", "--out"]).arg(&out).arg(DOOR).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("x_c=0.05/turn") && stdout.contains("global eta"), "{stdout}");
    let dir = out.join("door_handle");
    for f in ["results.json", "eta.csv", "eta.svg", "eta.png"] {
        assert!(dir.join(f).is_file(), "missing {f}");
    }
    assert!(!out.join(".door_handle.partial").exists());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap()).unwrap();
    assert_eq!(v["scenario"], "door_handle");
    let case = v["cases"].as_array().unwrap().iter().find(|c| c["id"] == "x_c=0.05/turn").unwrap();
    assert_eq!(case["params"]["x_c"], 0.05);
    assert_eq!(case["task"], "turn");
    assert_eq!(case["poses"].as_array().unwrap().len(), 61);
    assert_eq!(case["global"]["argmin"], 60);
    assert_eq!(case["global"]["status"], "optimal");
    let eta = case["global"]["eta"].as_f64().unwrap();
    let want = 20.0 * (0.05 + 0.004) - 0.6 * 60f64.to_radians();
    assert!((eta - want).abs() < 1e-5, "{eta} vs {want}");
    // a dumped problem solves through `harness solve` to the same eta
    let pose10 = dir.join("problems").join("x_c_0.05_turn").join("pose_010.toml");
    let o = bin().args(["solve", "--json"]).arg(&pose10).output().unwrap();
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let from_file = s["eta"].as_f64().unwrap();
    let from_run = case["poses"][10]["eta"].as_f64().unwrap();
    assert!((from_file - from_run).abs() < 1e-9, "{from_file} vs {from_run}");
    let png = std::fs::read(dir.join("eta.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
}

/// The three paper scenarios run and every case is reported (their speed is
/// measured by `scripts/bench_pipeline.sh`, never asserted in a test).
#[test]
fn the_paper_scenarios_run_and_report_every_case() {
    let out = tmp("paper");
    let o = bin()
        .args(["run", "--no-sim", "--no-log", "--no-plots", "--out"])
        .arg(&out)
        .args([DOOR, "scenarios/cuboid_pivot.toml", "scenarios/cuboid_slide.toml"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    for (name, cases) in [("door_handle", 5), ("cuboid_pivot", 6), ("cuboid_slide", 4)] {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join(name).join("results.json")).unwrap()).unwrap();
        assert_eq!(v["cases"].as_array().unwrap().len(), cases, "{name}");
        assert!(stdout.contains(name), "{stdout}");
        assert!(!out.join(name).join("eta.png").exists(), "--no-plots draws nothing");
    }
}

#[test]
fn validate_accepts_every_shipped_scenario() {
    // --strict: not even a warning about what a shipped scenario means
    let o = bin().args(["validate", "--strict", "scenarios"]).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    // only the documented reach of the arm (door_handle_arm at x_c = 0.2: a result, not an error)
    let stderr = String::from_utf8_lossy(&o.stderr);
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{stderr}");
    assert!(lines[0].starts_with("warning: ") && lines[0].contains("door_handle_arm.toml"), "{stderr}");
    assert!(lines[0].contains("finger[0].manipulator") && lines[0].contains("11 of 61 poses"), "{stderr}");
    assert!(Path::new(&root().join("scenarios/drawer.toml")).is_file());
}

/// `--jobs N` changes how many cases run at once, never the results: the
/// same order and the same numbers (only timing fields may differ).
#[test]
fn results_are_the_same_whatever_the_number_of_jobs() {
    fn without_timings(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(m) => {
                m.retain(|k, _| !(k.contains("wall") || k == "solve_us"));
                m.values_mut().for_each(without_timings);
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(without_timings),
            _ => {}
        }
    }
    let results = |jobs: &str| {
        let out = tmp(&format!("jobs{jobs}"));
        let o = bin()
            .args(["--jobs", jobs, "run", "--no-log", "--no-plots", "--out"])
            .arg(&out)
            .args(["scenarios/door_handle.toml", "scenarios/cuboid_slide.toml"])
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
        ["door_handle", "cuboid_slide"].map(|name| {
            let mut v: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(out.join(name).join("results.json")).unwrap()).unwrap();
            without_timings(&mut v);
            v
        })
    };
    let one = results("1");
    assert!(one[0]["cases"].as_array().unwrap().len() == 5);
    assert_eq!(one, results("2"));
    assert_eq!(one, results("3"));
    let o = bin().args(["--jobs", "0", "validate", DOOR]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
}

/// `validate` checked form only: a book floating 5 mm above its table, a
/// hinge 5 cm off the motion's axis or about another axis, and a reversed
/// `approach` passed (or were reported as "`at` penetrates").
#[test]
fn validate_reports_a_floating_object_an_off_axis_hinge_and_a_reversed_approach() {
    let check = |name: &str, file: &str, from: &str, to: &str| {
        let dir = tmp(name);
        let text = std::fs::read_to_string(root().join(file)).unwrap();
        assert!(text.contains(from), "{from:?} not in {file}");
        let path = dir.join("s.toml");
        std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
        let plain = bin().arg("validate").arg(&path).output().unwrap();
        let strict = bin().args(["validate", "--strict"]).arg(&path).output().unwrap();
        let err = String::from_utf8_lossy(&strict.stderr).to_string();
        (plain, strict, err)
    };
    // warnings: exit 0 without --strict, 2 with it, located at the support
    for (name, file, from, to, want) in [
        (
            "floating",
            "scenarios/cuboid_pivot.toml",
            "position = [0.0, 0.0, \"H/2\"]",
            "position = [0.0, 0.0, \"H/2 + 0.005\"]",
            "touches the object nowhere",
        ),
        ("off-axis", DOOR, "point = [0.0, 0.0, 0.0]", "point = [0.0, 0.05, 0.0]", "passes 0.0500 m from the line"),
        // issue 17's own: the book 5 mm above its table, the lid's thread 5 cm off its axis
        (
            "floating-book",
            "scenarios/book_push.toml",
            "position = [0.0, 0.0, \"H/2\"]",
            "position = [0.0, 0.0, \"H/2 + 0.005\"]",
            "support[0]: ground \"table\" touches the object nowhere at pose 0",
        ),
        (
            "off-axis-lid",
            "scenarios/jar_lid.toml",
            "point = [0.0, 0.0, 0.0]",
            "point = [0.05, 0.0, 0.0]",
            "support[0].point: hinge \"thread\"",
        ),
        (
            "other-axis",
            DOOR,
            "axis = [0.0, 0.0, 1.0]",
            "axis = [1.0, 0.0, 0.0]",
            "turns about [1.0000, 0.0000, 0.0000] but the motion turns about",
        ),
    ] {
        let (plain, strict, err) = check(name, file, from, to);
        assert_eq!(plain.status.code(), Some(0), "{name}: {}", String::from_utf8_lossy(&plain.stderr));
        assert!(String::from_utf8_lossy(&plain.stderr).starts_with("warning: "), "{name}");
        assert_eq!(strict.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains("s.toml:") && err.contains("support[") && err.contains(want), "{name}: {err}");
    }
    // a reversed approach is its own error, not "penetrates"
    let (plain, _, _) = check("approach", DOOR, "approach = [0.0, -1.0, 0.0]", "approach = [0.0, 1.0, 0.0]");
    let err = String::from_utf8_lossy(&plain.stderr);
    assert_eq!(plain.status.code(), Some(2), "{err}");
    assert!(
        err.contains("points out of the object") && err.contains("reverse it") && !err.contains("penetrates"),
        "{err}"
    );
}

/// `harness new NAME --like door_handle` writes a commented starting file
/// that validates, named after NAME, with the schema on its first line; it
/// never overwrites, and an unknown template lists the choices.
#[test]
fn new_writes_a_commented_starting_file_that_validates() {
    let dir = tmp("new");
    let o = bin().args(["new", "my_handle", "--like", "door_handle", "--dir"]).arg(&dir).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let path = dir.join("my_handle.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.starts_with("#:schema "), "{text}");
    assert!(text.contains("name = \"my_handle\"") && text.contains("# Door handle (docs/paper-tasks.md"), "{text}");
    let o = bin().arg("validate").arg(&path).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    // outside a checkout the schema is written next to the file (the temp dir is not in the repository)
    let schema = text.lines().next().unwrap().trim_start_matches("#:schema ").to_string();
    assert!(dir.join(&schema).is_file(), "{schema}");
    // another template into the same folder: the schema written there is reused
    let o = bin().args(["new", "again", "--like", "jar_lid", "--dir"]).arg(&dir).output().unwrap();
    assert_eq!(o.status.code(), Some(0));
    let o = bin().args(["new", "my_handle", "--dir"]).arg(&dir).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("already exists"), "{err}");
    let o = bin().args(["new", "x", "--like", "door_handel", "--dir"]).arg(&dir).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("door_handel") && err.contains("door_handle, door_handle_timed") && err.contains("--list"),
        "{err}"
    );
    let o = bin().args(["new", "../x", "--dir"]).arg(&dir).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
}

/// Issue 31: `harness new --list` names every shipped scenario with what it
/// shows, and `--like` takes every one, a manipulator's too: its URDF is
/// written beside the new file where the folder has none, so the file
/// validates wherever it is written (no path baked into the binary).
#[test]
fn new_lists_every_shipped_scenario_and_starts_from_any_of_them() {
    let o = bin().args(["new", "--list"]).output().unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let shipped: Vec<String> = std::fs::read_dir(root().join("scenarios"))
        .unwrap()
        .filter_map(|e| e.unwrap().file_name().into_string().ok()?.strip_suffix(".toml").map(str::to_string))
        .collect();
    assert_eq!(shipped.len(), 18);
    let row = |name: &str| -> String {
        out.lines()
            .find(|l| l.split_whitespace().next() == Some(name))
            .unwrap_or_else(|| panic!("{name}: {out}"))
            .into()
    };
    for name in &shipped {
        row(name);
    }
    assert!(row("door_handle_arm").contains("manipulator") && row("door_handle_arm").contains("URDF arm"), "{out}");
    assert!(row("cuboid_pivot_timed").contains("timed") && row("box_pickup").contains("plan"), "{out}");
    assert!(row("cuboid_slide_modes").contains("modes"), "{out}");
    let dir = tmp("new-like-every");
    for name in ["door_handle_arm", "pinch_hand", "cuboid_pivot_timed_smooth", "cuboid_slide_modes"] {
        let o = bin().args(["new", &format!("my_{name}"), "--like", name, "--dir"]).arg(&dir).output().unwrap();
        assert_eq!(o.status.code(), Some(0), "{name}: {}", String::from_utf8_lossy(&o.stderr));
        // validated from the new file's folder: no ./assets, no repository around it
        let o = bin().current_dir(&dir).args(["validate", &format!("my_{name}.toml")]).output().unwrap();
        assert_eq!(o.status.code(), Some(0), "{name}: {}", String::from_utf8_lossy(&o.stderr));
    }
    assert!(dir.join("urdf/planar_arm_3r.urdf").is_file() && dir.join("urdf/planar_hand_2f.urdf").is_file());
    let o = bin().args(["new", "--list", "x"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "--list with a NAME is a usage error");
}

/// Issue 17: a book floating 5 mm above its table ran `infeasible` at every
/// pose with exit 0 and no hint that the table found no contact.
#[test]
fn run_warns_about_a_floating_book_before_its_infeasible_results() {
    let dir = tmp("floating-run");
    let text = std::fs::read_to_string(root().join("scenarios/book_push.toml")).unwrap();
    let file = dir.join("floating.toml");
    std::fs::write(&file, text.replacen("position = [0.0, 0.0, \"H/2\"]", "position = [0.0, 0.0, \"H/2 + 0.005\"]", 1))
        .unwrap();
    let o = bin()
        .args(["run", "--no-sim", "--no-log", "--no-plots", "--out"])
        .arg(dir.join("out"))
        .arg(&file)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(
        err.contains("warning: ") && err.contains("ground \"table\" touches the object nowhere at pose 0"),
        "{err}"
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("infeasible"));
}
