//! Sweeps and shards end to end: `--jobs 1` and `--jobs 2` write the same
//! bytes; three shards merged are one run, byte for byte on the results
//! files (`--zero-timings`), with and without `--compact`; `merge` refuses
//! shards of different scenario files, missing, overlapping or mixed shards
//! (exit 2, nothing written); `check --shard`; a sweep's capped plots and
//! recordings.

use std::path::{Path, PathBuf};
use std::process::Command;

use super::common::root;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("harness-sweep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs the harness from the repository's root; exit code and stdout + stderr.
fn harness(args: &[&str]) -> (i32, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_harness")).args(args).current_dir(root()).output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr);
    assert!(!text.contains("panicked"), "{args:?}: {text}");
    (o.status.code().unwrap_or(-1), text)
}

fn ok(args: &[&str]) -> String {
    let (code, text) = harness(args);
    assert_eq!(code, 0, "{args:?}: {text}");
    text
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Every file of `a/<scenario>/` named `files` is byte for byte the one in `b/<scenario>/`.
fn assert_same(a: &Path, b: &Path, scenarios: &[&str], files: &[&str]) {
    for name in scenarios {
        for f in files {
            let (x, y) = (a.join(name).join(f), b.join(name).join(f));
            let bx = std::fs::read(&x).unwrap_or_else(|e| panic!("{}: {e}", x.display()));
            let by = std::fs::read(&y).unwrap_or_else(|e| panic!("{}: {e}", y.display()));
            assert!(bx == by, "{} and {} differ", x.display(), y.display());
        }
    }
}

const SCENARIOS: [&str; 3] = ["scenarios/door_handle.toml", "scenarios/drawer.toml", "scenarios/screwdriver.toml"];
const NAMES: [&str; 3] = ["door_handle", "drawer", "screwdriver"];
const RESULTS: [&str; 3] = ["results.json", "poses.csv.gz", "eta.csv"];

#[test]
fn jobs_1_and_2_write_the_same_bytes() {
    let dir = scratch("jobs");
    let outs: Vec<PathBuf> = ["1", "2"]
        .iter()
        .map(|j| {
            let out = dir.join(format!("jobs{j}"));
            let mut args = vec!["--jobs", j, "run", "--zero-timings", "--no-log", "--no-plots", "--out", s(&out)];
            args.extend(SCENARIOS);
            ok(&args);
            out
        })
        .collect();
    assert_same(&outs[0], &outs[1], &NAMES, &RESULTS);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs every shard of `n` into `dir/shard<i>` with `extra` flags; the folders.
fn shards(dir: &Path, n: usize, extra: &[&str], scenarios: &[&str]) -> Vec<PathBuf> {
    (0..n)
        .map(|i| {
            let out = dir.join(format!("shard{i}"));
            let shard = format!("{i}/{n}");
            let mut args = vec!["run", "--zero-timings", "--shard", &shard, "--out", s(&out)];
            args.extend(extra);
            args.extend(scenarios);
            ok(&args);
            out
        })
        .collect()
}

fn merge(shard_dirs: &[PathBuf], out: &Path) -> (i32, String) {
    let mut args = vec!["merge"];
    args.extend(shard_dirs.iter().map(|d| s(d)));
    args.extend(["--out", s(out)]);
    harness(&args)
}

#[test]
fn three_shards_merged_are_one_run_byte_for_byte() {
    let dir = scratch("merge");
    let one = dir.join("one");
    let mut args = vec!["run", "--zero-timings", "--out", s(&one)];
    args.extend(SCENARIOS);
    ok(&args);
    let parts = shards(&dir, 3, &[], &SCENARIOS);
    // 13 cases in 3 shards: the door's 5 cases split between shards 0 and 1
    let manifest = std::fs::read_to_string(parts[1].join("door_handle/shard.json")).unwrap();
    assert!(manifest.contains("\"sha256\""), "{manifest}");
    let merged = dir.join("merged");
    let (code, text) = merge(&parts, &merged);
    assert_eq!(code, 0, "{text}");
    assert_same(&one, &merged, &NAMES, &RESULTS);
    // the plots drawn from the merged poses are the run's
    assert_same(&one, &merged, &NAMES, &["eta.svg"]);
    assert!(!merged.join("door_handle/shard.json").exists(), "a merged folder is one run's");
    // the merged recording holds every case and replays
    let rrd = dir.join("door.rrd");
    let replay = ok(&["replay", s(&merged.join("door_handle/run.mcap")), "--rrd", s(&rrd)]);
    assert!(replay.contains("5 cases, 305 poses"), "{replay}");
    assert!(std::fs::metadata(&rrd).unwrap().len() > 0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn compact_shards_merged_are_one_compact_run() {
    let dir = scratch("compact");
    let one = dir.join("one");
    let flags = ["--compact", "--wrenches", "--no-sim", "--no-log"];
    let mut args = vec!["run", "--zero-timings", "--out", s(&one)];
    args.extend(flags);
    args.extend(SCENARIOS);
    ok(&args);
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(one.join("door_handle/results.json")).unwrap()).unwrap();
    assert_eq!(results["poses_file"], "poses.csv.gz");
    assert!(results["cases"][0]["poses"].as_array().unwrap().is_empty());
    assert!(!one.join("door_handle/eta.csv").exists(), "--compact writes no eta.csv");
    let mut rows = String::new();
    let gz = std::fs::File::open(one.join("door_handle/poses.csv.gz")).unwrap();
    std::io::Read::read_to_string(&mut flate2::read::GzDecoder::new(gz), &mut rows).unwrap();
    let header = rows.lines().next().unwrap();
    assert!(header.starts_with("case,pose,s,eta,status,solver,c1_fx_n,c1_fy_n"), "{header}");
    assert_eq!(rows.lines().count(), 1 + 5 * 61, "a row per pose");
    let first: Vec<&str> = rows.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(first.len(), 6 + 2 * 6, "{first:?}");
    assert_eq!(&first[..2], ["0", "0"]);
    assert_eq!(first[4], "optimal");
    let parts = shards(&dir, 3, &flags, &SCENARIOS);
    let merged = dir.join("merged");
    let (code, text) = merge(&parts, &merged);
    assert_eq!(code, 0, "{text}");
    assert_same(&one, &merged, &NAMES, &["results.json", "poses.csv.gz", "eta.svg"]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Asserts exit 2, every `needles` in the message, and nothing in `out`.
fn assert_refused(shard_dirs: &[PathBuf], out: &Path, needles: &[&str]) {
    let (code, text) = merge(shard_dirs, out);
    assert_eq!(code, 2, "{text}");
    for n in needles {
        assert!(text.contains(n), "expected {n:?} in: {text}");
    }
    assert!(!out.join("drawer").exists() && !out.join("door_handle").exists(), "{text}: output left");
}

#[test]
fn merge_refuses_mismatched_missing_and_overlapping_shards() {
    let dir = scratch("refuse");
    let file = dir.join("drawer.toml");
    let drawer = std::fs::read_to_string(root().join("scenarios/drawer.toml")).unwrap();
    std::fs::write(&file, &drawer).unwrap();
    let flags = ["--no-sim", "--no-log", "--no-plots"];
    let parts = shards(&dir, 3, &flags, &[s(&file)]);
    let out = dir.join("merged");
    // missing
    assert_refused(&parts[..2], &out, &["missing shards 2/3", "shard0"]);
    // overlapping: shard 1 given twice
    let copy = dir.join("copy1");
    std::fs::create_dir_all(copy.join("drawer")).unwrap();
    for f in std::fs::read_dir(parts[1].join("drawer")).unwrap() {
        let f = f.unwrap();
        std::fs::copy(f.path(), copy.join("drawer").join(f.file_name())).unwrap();
    }
    assert_refused(&[parts[0].clone(), parts[1].clone(), copy, parts[2].clone()], &out, &["overlapping", "1/3"]);
    // a shard of an edited scenario file (same path, other bytes)
    std::fs::write(&file, drawer.replace("fn_max = [10.0, 20.0]", "fn_max = [10.0, 25.0]")).unwrap();
    let edited = dir.join("edited");
    let mut args = vec!["run", "--zero-timings", "--shard", "2/3", "--out", s(&edited)];
    args.extend(flags);
    args.push(s(&file));
    ok(&args);
    std::fs::write(&file, &drawer).unwrap();
    assert_refused(&[parts[0].clone(), parts[1].clone(), edited], &out, &["different scenario files", "sha256"]);
    // shards of another split
    let other = dir.join("other");
    let mut args = vec!["run", "--shard", "1/2", "--out", s(&other)];
    args.extend(flags);
    args.push(s(&file));
    ok(&args);
    assert_refused(&[parts[0].clone(), other], &out, &["different splits"]);
    // other options
    let opts = dir.join("opts");
    let mut args = vec!["run", "--zero-timings", "--compact", "--shard", "2/3", "--out", s(&opts)];
    args.extend(flags);
    args.push(s(&file));
    ok(&args);
    assert_refused(&[parts[0].clone(), parts[1].clone(), opts], &out, &["different options"]);
    // a run without --shard, and a folder that holds nothing
    let plain = dir.join("plain");
    let mut args = vec!["run", "--out", s(&plain)];
    args.extend(flags);
    args.push(s(&file));
    ok(&args);
    assert_refused(&[plain], &out, &["without --shard"]);
    assert_refused(&[dir.join("nothing-here")], &out, &["no such shard folder"]);
    // bad --shard values
    for bad in ["3/3", "1/0", "x", "1.5/2"] {
        let (code, text) = harness(&["run", "--shard", bad, "--out", s(&out), s(&file)]);
        assert_eq!(code, 2, "{bad}: {text}");
        assert!(text.contains("--shard"), "{text}");
    }
    // the untouched shards still merge
    let (code, text) = merge(&parts, &out);
    assert_eq!(code, 0, "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn check_shards_split_the_cases_and_refuse_to_bless() {
    let files = ["scenarios/door_handle.toml", "scenarios/drawer.toml"];
    let mut seen = 0;
    for shard in ["0/2", "1/2"] {
        let mut args = vec!["check", "--strict", "--shard", shard];
        args.extend(files);
        let text = ok(&args);
        // the check table: scenario, cases, passed
        for line in text.lines().filter(|l| l.starts_with("door_handle") || l.starts_with("drawer")) {
            let cols: Vec<&str> = line.split_whitespace().collect();
            assert_eq!(cols[1], cols[2], "every case passed: {line}");
            seen += cols[1].parse::<usize>().unwrap();
        }
    }
    assert_eq!(seen, 7, "the two shards check the 7 cases once each");
    let (code, text) = harness(&["check", "--bless", "--shard", "0/2", files[1]]);
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("--bless"), "{text}");
}

/// A sweep of 50 cases: the plot draws 12 curves and says so, the recording
/// holds the first 32 cases and `results.json` says which, the table prints 40.
#[test]
fn a_sweeps_plot_and_recording_are_capped_and_say_so() {
    let dir = scratch("caps");
    let door = std::fs::read_to_string(root().join("scenarios/door_handle.toml")).unwrap();
    let values: Vec<String> = (0..50).map(|i| format!("{:.4}", 0.2 * f64::from(i) / 49.0)).collect();
    let text = door
        .replace("x_c = [0.0, 0.05, 0.10, 0.15, 0.20]", &format!("x_c = [{}]", values.join(", ")))
        .replace("steps = 60 ", "steps = 4 ");
    let file = dir.join("door_sweep.toml");
    std::fs::write(&file, text).unwrap();
    let out = dir.join("out");
    let printed = ok(&["run", "--no-sim", "--out", s(&out), s(&file)]);
    let svg = std::fs::read_to_string(out.join("door_handle/eta.svg")).unwrap();
    assert!(svg.contains("(12 of 50 cases)"), "the caption says how many curves");
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("door_handle/results.json")).unwrap()).unwrap();
    let reason = results["recording"]["reason"].as_str().unwrap_or_default();
    assert!(reason.contains("first 32 of the 50 cases"), "{reason}");
    assert_eq!(results["cases"].as_array().unwrap().len(), 50);
    let replay = ok(&["replay", s(&out.join("door_handle/run.mcap")), "--rrd", s(&dir.join("r.rrd"))]);
    assert!(replay.contains("32 cases"), "{replay}");
    assert!(printed.contains("x_c=0/turn") && !printed.contains("x_c=0.2/turn"), "{printed}");
    assert!(printed.contains("... and 10 more cases"), "{printed}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A sweep split over many scenario files held every scenario's three output
/// files open at once (here 40 scenarios under a limit of 32 open files):
/// one scenario's folder is open at a time.
#[test]
fn many_scenario_files_run_under_a_small_open_file_limit() {
    let dir = scratch("many");
    let drawer = std::fs::read_to_string(root().join("scenarios/drawer.toml")).unwrap();
    for i in 0..40 {
        let text = drawer.replace("name = \"drawer\"", &format!("name = \"drawer_{i:02}\""));
        std::fs::write(dir.join(format!("d{i:02}.toml")), text).unwrap();
    }
    let out = dir.join("out");
    let script =
        format!("ulimit -n 32 && exec \"$0\" run --no-sim --no-log --no-plots --out '{}' '{}'", s(&out), s(&dir));
    let o = Command::new("sh").args(["-c", &script, env!("CARGO_BIN_EXE_harness")]).output().unwrap();
    let text = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{text}");
    // 40 folders beside the folder's one lock file (.harness.lock)
    let names: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().to_string()).collect();
    assert_eq!(names.iter().filter(|n| !n.starts_with('.')).count(), 40, "{names:?}");
    assert_eq!(names.iter().filter(|n| n.starts_with('.')).collect::<Vec<_>>(), [".harness.lock"]);
    assert!(out.join("drawer_39/results.json").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}
