//! `harness replay`: an intact log replays with exit 0; a log cut in the
//! middle of a chunk replays what it holds, reports the loss on stderr and
//! exits 4; bad arguments and files that are not MCAP exit 2. (Without the
//! `rerun` feature only the last holds: replay then refuses with exit 2.)

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use grasp_metric::MetricSettings;
use grasp_record::{write_run, RunRecord};
use grasp_scene::{evaluate_cases, Scenario};

use super::common::root;

fn harness(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_harness")).args(args).output().expect("the harness runs")
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("harness-replay-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn door_log(d: &Path) -> PathBuf {
    let path = root().join("scenarios/door_handle.toml");
    let scenario = Scenario::load(&path).unwrap();
    let results = evaluate_cases(&scenario, &MetricSettings::default()).unwrap();
    write_run(d, &RunRecord::from_results(&scenario, &results)).unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).to_string()
}

#[cfg(feature = "rerun")]
#[test]
fn an_intact_log_replays_with_exit_0() {
    let d = dir("intact");
    let log = door_log(&d);
    let rrd = d.join("replay.rrd");
    let out = harness(&["replay", log.to_str().unwrap(), "--rrd", rrd.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", text(&out.stderr));
    assert!(text(&out.stdout).contains("scenario door_handle, 5 cases, 305 poses"), "{}", text(&out.stdout));
    assert!(std::fs::metadata(&rrd).unwrap().len() > 1000);
    assert!(out.stderr.is_empty(), "{}", text(&out.stderr));
}

#[cfg(feature = "rerun")]
#[test]
fn a_log_cut_in_the_middle_of_a_chunk_replays_what_it_holds_and_exits_4() {
    let d = dir("cut");
    let log = door_log(&d);
    let bytes = std::fs::read(&log).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let chunk = &summary.chunk_indexes[1];
    let cut = (chunk.chunk_start_offset + chunk.chunk_length / 2) as usize;
    let cut_log = d.join("cut.mcap");
    std::fs::write(&cut_log, &bytes[..cut]).unwrap();
    let rrd = d.join("cut.rrd");
    let out = harness(&["replay", cut_log.to_str().unwrap(), "--rrd", rrd.to_str().unwrap()]);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(4), "stderr: {err}");
    assert!(err.contains(&format!("unreadable from byte {}", chunk.chunk_start_offset)), "{err}");
    assert!(err.contains("missing: case"), "{err}");
    assert!(err.contains("wall_clock"), "{err}");
    assert!(rrd.exists(), "what was read is replayed");
    let stdout = text(&out.stdout);
    assert!(stdout.contains("scenario door_handle") && !stdout.contains("305 poses"), "{stdout}");
}

#[test]
fn bad_arguments_and_files_exit_2() {
    let d = dir("bad");
    let log = door_log(&d);
    // neither --rrd nor --spawn
    assert_eq!(harness(&["replay", log.to_str().unwrap()]).status.code(), Some(2));
    let not_mcap = d.join("x.mcap");
    std::fs::write(&not_mcap, "not a log").unwrap();
    let rrd = d.join("x.rrd");
    let out = harness(&["replay", not_mcap.to_str().unwrap(), "--rrd", rrd.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("not an MCAP file"));
    let out = harness(&["replay", d.join("none.mcap").to_str().unwrap(), "--rrd", rrd.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
}

/// Issue 31: a file shorter than the MCAP magic (0 to 7 bytes, a prefix of
/// the magic too) is not an MCAP file: exit 2, not 4 (damaged).
#[test]
fn a_file_too_short_to_be_mcap_exits_2() {
    let d = dir("short");
    let magic = b"\x89MCAP0\r\n";
    for n in 0..8 {
        let f = d.join(format!("short{n}.mcap"));
        std::fs::write(&f, &magic[..n]).unwrap();
        let out = harness(&["replay", f.to_str().unwrap(), "--rrd", d.join("x.rrd").to_str().unwrap()]);
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{n} bytes: {err}");
        assert!(err.contains("not an MCAP file") && err.contains(&format!("({n} bytes")), "{err}");
        assert!(!d.join("x.rrd").exists());
    }
}

/// Issue 31: `replay --spawn` with no `rerun` viewer on PATH streamed to
/// whatever listened on the viewer's port and exited 0; it exits 2 with the
/// install command before reading anything (a listener stands in for a
/// stranger on the port).
#[cfg(feature = "rerun")]
#[test]
fn spawn_without_a_viewer_on_path_exits_2_with_the_install_command() {
    let d = dir("spawn");
    let log = door_log(&d);
    let _listener = std::net::TcpListener::bind("127.0.0.1:9876").ok();
    let empty = d.join("bin");
    std::fs::create_dir_all(&empty).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["replay", log.to_str().unwrap(), "--spawn"])
        .env("PATH", &empty)
        .output()
        .unwrap();
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("no `rerun` viewer on PATH") && err.contains("cargo install rerun-cli --version"), "{err}");
}
