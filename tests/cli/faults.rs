//! Faults, not hostile inputs: a full standard output or a closed pipe for
//! every command, two writers of one output folder, damaged shards given to
//! `merge`, an output folder that cannot be written, and a kill at every step
//! of a folder's replacement (strace's fault injection) or a full disk (a
//! small tmpfs) where the machine allows them. Each asserts the exit code, no
//! panic, the earlier output intact or replaced whole, and a re-run equal to
//! a clean run.
//!
//! The kill and full-disk trials need `strace` and root (to mount a tmpfs):
//! without them they say SKIPPED, unless `HARNESS_REQUIRE_FAULT_TOOLS=1`
//! (set by `.ci/run`, which installs strace) makes a missing tool a failure.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

use super::common::{root, run_bounded};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("harness-faults-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn harness() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_harness"));
    c.current_dir(root());
    c
}

const SMALL: &str = "scenarios/box_pickup.toml";
const PROBLEM: &str = "tests/problems/door_handle_x005_t10.toml";

/// One argument list per command, each writing under `out` (the commands that print).
fn every_command(out: &Path) -> Vec<Vec<String>> {
    let o = out.display().to_string();
    let s = |v: &[&str]| v.iter().map(|x| x.replace("{O}", &o)).collect::<Vec<String>>();
    vec![
        s(&["solve", PROBLEM, "--json"]),
        s(&["solve", PROBLEM]),
        s(&["run", SMALL, "--no-sim", "--no-log", "--out", "{O}/run"]),
        s(&["validate", "scenarios"]),
        s(&[
            "gws",
            "scenarios/cuboid_pivot.toml",
            "--case",
            "x_E=0.12/lift",
            "--pose",
            "50",
            "--directions",
            "200",
            "--no-log",
            "--out",
            "{O}/gws",
        ]),
        s(&["check", "scenarios/drawer.toml"]),
        s(&["plan", SMALL, "--json", "--no-sim", "--no-log", "--out", "{O}/plan"]),
        s(&["plan", SMALL, "--no-sim", "--no-log", "--out", "{O}/plan"]),
        s(&["new", "mine", "--dir", "{O}"]),
        s(&["--help"]),
        s(&["--version"]),
    ]
}

/// What a command left: its exit code and standard error.
struct Finished {
    code: Option<i32>,
    stderr: Vec<u8>,
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).to_string()
}

/// `harness ... >/dev/full`: exit 3 with one line that says so, never a panic.
#[test]
fn a_full_standard_output_is_exit_3_with_one_line_for_every_command() {
    if !Path::new("/dev/full").exists() {
        eprintln!("SKIPPED: no /dev/full");
        return;
    }
    let dir = scratch("devfull");
    let mut cmds = every_command(&dir);
    std::fs::create_dir_all(dir.join("merge_out_parent")).unwrap();
    cmds.push(vec!["replay".into(), "tests/none.mcap".into(), "--rrd".into(), dir.join("x.rrd").display().to_string()]);
    for args in cmds {
        let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
        // not run_bounded: it pipes standard output, and this one is /dev/full
        let child = harness().args(&args).stdin(Stdio::null()).stdout(full).stderr(Stdio::piped()).spawn().unwrap();
        let f = child.wait_with_output().unwrap();
        let f = Finished { code: f.status.code(), stderr: f.stderr };
        let err = text(&f.stderr);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        if args[0] == "replay" {
            // nothing to print before the bad input: exit 2 for a missing log
            assert_eq!(f.code, Some(2), "{args:?}: {err}");
            continue;
        }
        assert_eq!(f.code, Some(3), "{args:?}: {err}");
        assert_eq!(err.trim().lines().filter(|l| l.contains("standard output")).count(), 1, "{args:?}: {err}");
        assert!(err.contains("disk full while writing standard output"), "{args:?}: {err}");
    }
    // nothing of a run whose table could not be printed stands as output
    let run = dir.join("run");
    assert!(!run.join("box_pickup").exists(), "a run that failed left its folder");
    assert!(leftovers(&run).is_empty(), "{:?}", leftovers(&run));
    assert!(!dir.join("mine.toml").exists(), "`new` wrote a scenario it could not report");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `harness ... | true`: exit 141, quietly, for every command.
#[test]
fn a_closed_pipe_is_141_and_quiet_for_every_command() {
    let dir = scratch("pipe");
    for args in every_command(&dir) {
        // the reader is gone before the harness starts (dropping it after the
        // spawn would race with a command that prints at once, `--version`)
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let child = harness().args(&args).stdin(Stdio::null()).stdout(writer).stderr(Stdio::piped()).spawn().unwrap();
        let out = child.wait_with_output().unwrap();
        let err = text(&out.stderr);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(out.status.code(), Some(141), "{args:?}: {err}");
        assert!(!err.contains("error"), "{args:?}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every `.NAME.partial*` or `.NAME.old*` left in `dir`.
fn leftovers(dir: &Path) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Vec::new() };
    entries
        .filter_map(Result::ok)
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| n.contains(".partial") || n.contains(".old-"))
        .collect()
}

/// A recording carries the wall clock (`run.mcap`) or an id unique per write
/// (`run.rrd`): compared as whole (an MCAP file ends with its magic, a Rerun
/// file is not empty), not byte for byte.
fn recording_or_bytes(name: &str, bytes: Vec<u8>) -> Vec<u8> {
    if name.ends_with(".mcap") {
        assert!(bytes.ends_with(b"\x89MCAP0\r\n"), "{name} is cut short");
        b"a whole MCAP file".to_vec()
    } else if name.ends_with(".rrd") {
        assert!(!bytes.is_empty(), "{name} is empty");
        b"a Rerun recording".to_vec()
    } else {
        bytes
    }
}

/// Every file of a folder with its bytes (timings zeroed by `--zero-timings`
/// in the runs compared; recordings as whole or not).
fn tree(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else { continue };
        for e in entries.filter_map(Result::ok) {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().display().to_string();
                let bytes = std::fs::read(&p).unwrap();
                out.push((rel.clone(), recording_or_bytes(&rel, bytes)));
            }
        }
    }
    out.sort();
    out
}

fn run_small(out: &Path, extra: &[&str]) -> (Option<i32>, String) {
    let mut c = harness();
    c.args(["run", SMALL, "--zero-timings", "--out"]).arg(out).args(extra);
    let f = run_bounded(c, Duration::from_secs(120));
    (f.code, text(&f.stderr))
}

/// Two runs of one scenario into one folder: the second fails at once naming
/// the first's pid, and the first's output is a clean run's.
#[test]
fn a_second_writer_of_an_output_folder_fails_at_once_naming_the_first() {
    let dir = scratch("two");
    let out = dir.join("out");
    let clean = dir.join("clean");
    assert_eq!(run_small(&clean, &["--no-log"]).0, Some(0));
    let first = harness()
        .args(["run", "scenarios/cuboid_pivot_timed.toml", SMALL, "--zero-timings", "--no-log", "--out"])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // the first holds the locks from its start and then stages its folders: wait for them
    let staged = out.join(format!(".box_pickup.partial-{}", first.id()));
    for _ in 0..500 {
        if staged.is_dir() {
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let (code, err) = run_small(&out, &["--no-log"]);
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains(&format!("pid {}", first.id())) && err.contains("box_pickup"), "{err}");
    let status = first.wait_with_output().unwrap().status;
    assert_eq!(status.code(), Some(0));
    assert_eq!(
        tree(&out.join("box_pickup")),
        tree(&clean.join("box_pickup")),
        "the first run's output is not a clean run's"
    );
    assert!(leftovers(&out).is_empty(), "{:?}", leftovers(&out));
    let _ = std::fs::remove_dir_all(&dir);
}

/// An output folder that cannot be written: exit 3 naming it, nothing left.
#[test]
fn an_output_folder_that_cannot_be_written_is_named() {
    let dir = scratch("readonly");
    let out = dir.join("ro");
    std::fs::create_dir_all(&out).unwrap();
    let mut perms = std::fs::metadata(&out).unwrap().permissions();
    perms.set_readonly(true);
    std::fs::set_permissions(&out, perms).unwrap();
    // root writes into read-only folders: the trial means nothing there
    if std::fs::write(out.join("probe"), "x").is_ok() {
        eprintln!("SKIPPED: read-only folders are writable here (root)");
    } else {
        let (code, err) = run_small(&out, &["--no-log"]);
        assert_eq!(code, Some(3), "{err}");
        assert!(err.contains(&out.display().to_string()), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
    std::fs::set_permissions(&out, std::os::unix::fs::PermissionsExt::from_mode(0o755)).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
}

/// Shards of a run, each scenario's folder damaged in turn: `merge` refuses
/// them as bad input naming the file, and writes nothing.
#[test]
fn merge_refuses_a_damaged_shard_naming_the_file() {
    let dir = scratch("shards");
    let shards: Vec<PathBuf> = (0..2).map(|i| dir.join(format!("s{i}"))).collect();
    for (i, s) in shards.iter().enumerate() {
        let o = harness()
            .args(["run", "scenarios/drawer.toml", "--no-sim", "--no-log", "--zero-timings", "--shard"])
            .arg(format!("{i}/2"))
            .arg("--out")
            .arg(s)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    }
    let cut = |bytes: &[u8]| bytes[..bytes.len() * 2 / 3].to_vec();
    type Damage = Box<dyn Fn(&[u8]) -> Vec<u8>>;
    let damages: Vec<(&str, Damage)> = vec![
        ("eta.csv", Box::new(cut)),
        ("poses.csv.gz", Box::new(cut)),
        ("results.json", Box::new(cut)),
        ("shard.json", Box::new(|_: &[u8]| b"{\"format\": 1".to_vec())),
        ("eta.csv", Box::new(|b: &[u8]| [b, &b"x_c=1/turn,turn,,0,0,1,optimal,0.0,,,,\n"[..]].concat())),
    ];
    for (file, damage) in &damages {
        let path = shards[1].join("drawer").join(file);
        let original = std::fs::read(&path).unwrap();
        std::fs::write(&path, damage(&original)).unwrap();
        let out = dir.join("merged");
        let o = harness().arg("merge").args(&shards).arg("--out").arg(&out).output().unwrap();
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{file}: {err}");
        assert!(err.contains(&path.display().to_string()), "{file}: {err}");
        assert!(!out.join("drawer").exists(), "{file}: a merge of a damaged shard was written");
        assert!(leftovers(&out).is_empty(), "{:?}", leftovers(&out));
        std::fs::write(&path, original).unwrap();
    }
    let o = harness().arg("merge").args(&shards).arg("--out").arg(dir.join("merged")).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let _ = std::fs::remove_dir_all(&dir);
}

fn tool(name: &str) -> bool {
    Command::new("sh").args(["-c", &format!("command -v {name}")]).output().is_ok_and(|o| o.status.success())
}

fn required() -> bool {
    std::env::var_os("HARNESS_REQUIRE_FAULT_TOOLS").is_some()
}

fn skip(why: &str) {
    assert!(!required(), "HARNESS_REQUIRE_FAULT_TOOLS is set but {why}");
    eprintln!("SKIPPED: {why}");
}

/// The reproduction: a run killed at its k-th `unlinkat` (or
/// rename) leaves either the earlier output or the new one, whole, under
/// `OUT/box_pickup`, for every k from 1 to past the last; the next run
/// cleans what was left and equals a clean run.
#[test]
fn a_kill_at_any_step_of_the_replacement_leaves_one_whole_output() {
    if !tool("strace") {
        return skip("strace is not installed");
    }
    let dir = scratch("kill");
    let clean = dir.join("clean");
    assert_eq!(run_small(&clean, &[]).0, Some(0));
    let clean_tree = tree(&clean.join("box_pickup"));
    let out = dir.join("out");
    // an earlier output that differs from the new one: written with --no-plots
    assert_eq!(run_small(&out, &["--no-plots"]).0, Some(0));
    let old_tree = tree(&out.join("box_pickup"));
    assert_ne!(old_tree.len(), clean_tree.len());
    let files = clean_tree.len();
    let mut killed = 0;
    for syscalls in ["unlinkat,unlink,rmdir", "rename,renameat,renameat2"] {
        for when in 1..=files + 2 {
            let mut c = Command::new("strace");
            c.current_dir(root())
                .args(["-f", "-qq", "-o", "/dev/null", "-e"])
                .arg(format!("trace={syscalls}"))
                .arg("-e")
                .arg(format!("inject={syscalls}:signal=KILL:when={when}"))
                .arg(env!("CARGO_BIN_EXE_harness"))
                .args(["run", SMALL, "--zero-timings", "--out"])
                .arg(&out);
            let f = run_bounded(c, Duration::from_secs(120));
            if f.code != Some(0) {
                killed += 1;
            }
            let now = tree(&out.join("box_pickup"));
            assert!(
                now == old_tree || now == clean_tree,
                "{syscalls} when={when}: OUT/box_pickup is neither output whole ({} files)",
                now.len()
            );
            // the next run cleans up and equals a clean run; then back to the earlier output
            assert_eq!(run_small(&out, &[]).0, Some(0), "{syscalls} when={when}: the re-run failed");
            assert_eq!(tree(&out.join("box_pickup")), clean_tree, "{syscalls} when={when}");
            assert!(leftovers(&out).is_empty(), "{syscalls} when={when}: {:?}", leftovers(&out));
            assert_eq!(run_small(&out, &["--no-plots"]).0, Some(0));
        }
    }
    assert!(killed > 0, "no trial was killed: strace's injection did not take");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A disk that fills while a run writes (a 1 MB tmpfs): exit 3 with one line
/// naming the file, the earlier output intact, nothing else left.
#[test]
fn a_full_disk_ends_cleanly_with_the_earlier_output_intact() {
    let dir = scratch("tmpfs");
    let mnt = dir.join("mnt");
    std::fs::create_dir_all(&mnt).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=1m", "tmpfs"])
        .arg(&mnt)
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        let _ = std::fs::remove_dir_all(&dir);
        return skip("cannot mount a tmpfs (needs root)");
    }
    let out = mnt.join("out");
    let (code, err) = run_small(&out, &["--no-log", "--no-plots"]);
    assert_eq!(code, Some(0), "{err}");
    let earlier = tree(&out.join("box_pickup"));
    // the door handle with every recording does not fit in what is left
    let mut c = harness();
    c.args(["run", SMALL, "scenarios/door_handle.toml", "--zero-timings", "--out"]).arg(&out);
    let f = run_bounded(c, Duration::from_secs(120));
    let err = text(&f.stderr);
    let after = (tree(&out.join("box_pickup")), out.join("door_handle").exists(), leftovers(&out));
    let _ = Command::new("umount").arg(&mnt).status();
    assert_eq!(f.code, Some(3), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains("disk full while writing") && err.contains(&out.display().to_string()), "{err}");
    assert_eq!(err.trim().lines().filter(|l| l.starts_with("error")).count(), 1, "{err}");
    assert!(after.0 == earlier, "the earlier output changed");
    assert!(!after.1, "a door_handle folder was left on the full disk");
    assert!(after.2.is_empty(), "{:?}", after.2);
    let _ = std::fs::remove_dir_all(&dir);
}
