//! Regression tests of issue 15 at the level of the binary, each named after
//! the defect it guards: what a hostile or careless input did to a user's
//! files, the exit code or the process. (The readers' own defects are tested
//! in `harness/scene/tests/validation_settings.rs`,
//! `harness/metric/tests/problem_file.rs` and `harness/record/tests/`.)

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use super::common::root;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("harness-reliability-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn harness(dir: &Path, args: &[&str]) -> (i32, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_harness")).args(args).current_dir(dir).output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr);
    assert!(!text.contains("panicked"), "{args:?}: {text}");
    (o.status.code().unwrap_or(-1), text)
}

/// `name = ".."` passed `validate`, and `run` then emptied `--out` (with the
/// default `--out out`, the current directory) before failing with exit 3.
#[test]
fn a_scenario_named_dot_or_dot_dot_deletes_nothing_and_is_bad_input() {
    let drawer = std::fs::read_to_string(root().join("scenarios/drawer.toml")).unwrap();
    for (k, name) in [".", "..", "../x", "/abs", "a\\u0000b"].into_iter().enumerate() {
        let dir = scratch(&format!("name{k}"));
        std::fs::create_dir_all(dir.join("out")).unwrap();
        std::fs::write(dir.join("out/keep.txt"), "mine").unwrap();
        std::fs::write(dir.join("keep.txt"), "mine too").unwrap();
        let text = drawer.replacen("name = \"drawer\"", &format!("name = \"{name}\""), 1);
        assert_ne!(text, drawer);
        std::fs::write(dir.join("bad.toml"), text).unwrap();
        for args in [&["validate", "bad.toml"][..], &["run", "--no-sim", "--no-log", "bad.toml"][..]] {
            let (code, out) = harness(&dir, args);
            assert_eq!(code, 2, "{name:?} {args:?}: {out}");
            assert!(out.contains("bad.toml") && out.contains("name"), "{name:?}: {out}");
        }
        assert_eq!(std::fs::read_to_string(dir.join("out/keep.txt")).unwrap(), "mine", "{name:?}");
        assert_eq!(std::fs::read_to_string(dir.join("keep.txt")).unwrap(), "mine too", "{name:?}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// `harness solve ... --json | head -c 600` panicked on the broken pipe.
#[test]
fn solve_json_into_a_closed_pipe_ends_quietly() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["solve", "--json"])
        .arg(root().join("tests/problems/door_handle_x005_t10.toml"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away before the harness writes
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(matches!(out.status.code(), Some(0 | 141)), "{:?}: {stderr}", out.status);
}

/// `gws --slice tz=1e-300` spelled the number out in a folder name and
/// failed with exit 3 "File name too long".
#[test]
fn a_tiny_slice_value_gives_a_short_folder_name() {
    let dir = scratch("slice");
    let out = dir.join("out");
    let (code, text) = harness(
        &root(),
        &[
            "gws",
            "scenarios/cuboid_slide.toml",
            "--case",
            "x_E=0.12/-X",
            "--pose",
            "50",
            "--slice",
            "ty=1e-300",
            "--directions",
            "16",
            "--no-log",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert!(matches!(code, 0 | 1), "{text}");
    let gws = out.join("cuboid_slide/gws");
    let names: Vec<String> =
        std::fs::read_dir(&gws).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().to_string()).collect();
    assert_eq!(names.len(), 1, "{names:?}");
    assert!(names[0].ends_with("_ty=1e-300"), "{names:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Replaying a file that is not MCAP said `<memory>: not an MCAP file`
/// without the path.
#[test]
fn replaying_a_file_that_is_not_mcap_names_its_path() {
    let dir = scratch("replay");
    let log = dir.join("notes.mcap");
    std::fs::write(&log, "these are my notes, not a log\n".repeat(10)).unwrap();
    let (code, text) = harness(&dir, &["replay", "notes.mcap", "--rrd", "out.rrd"]);
    assert!(matches!(code, 2 | 4), "{text}");
    assert!(text.contains("notes.mcap") && !text.contains("<memory>"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Two scenario files of one name in one run wrote the same `OUT/<name>`
/// (the second silently replaced the first; in parallel they would race).
#[test]
fn two_scenarios_of_one_name_in_one_run_are_bad_input() {
    let dir = scratch("same-name");
    let drawer = std::fs::read_to_string(root().join("scenarios/drawer.toml")).unwrap();
    std::fs::write(dir.join("a.toml"), &drawer).unwrap();
    std::fs::write(dir.join("b.toml"), &drawer).unwrap();
    let (code, text) = harness(&dir, &["run", "--no-sim", "--no-log", "a.toml", "b.toml"]);
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("b.toml") && text.contains("a.toml") && text.contains("name"), "{text}");
    assert!(!dir.join("out").exists(), "nothing written");
    let _ = std::fs::remove_dir_all(&dir);
}
