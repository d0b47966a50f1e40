//! Every output of every command on the shipped scenarios, compared with a
//! committed list of their digests (`tests/outputs.sha256`): the run of every
//! scenario with its simulation, plots and recordings, three shards and their
//! merge (which must equal the run), a compact sweep with wrenches, dumped
//! problems, plans, wrench-space boundaries, the regression check's reports,
//! `validate`, `solve` of every problem file, and what each prints.
//!
//! Timings are taken out before hashing (`--zero-timings` for runs; the
//! timing fields of `gws.json`, `solve --json`, JUnit, the check's table and
//! what `gws` prints zeroed), and the wall clock an MCAP log carries in its metadata; an MCAP
//! file is hashed as its records in order (schemas, channels, messages with
//! their times and bytes, metadata). The `.rrd` recordings are left out:
//! each carries a recording id unique per write, by design.
//!
//! The list was written from the binary before the output layer moved into
//! grasp-output, and the moved layer matched it byte for byte; it was
//! regenerated once since, deliberately, when the doc comments that become
//! `run.mcap`'s JSON schema descriptions stopped citing an outside document
//! (58 `run.mcap` and 24 `shard.json`, whose scenario checksums follow the
//! edited scenario comments). A change to any output must be deliberate: regenerate it
//! with `HARNESS_BLESS_OUTPUTS=1 cargo test --release --test cli outputs`
//! (`HARNESS_OUTPUTS_BINARY=path` writes it from another binary) and review
//! the diff of `tests/outputs.sha256`, which names each file that changed.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use super::common::root;

/// The commands and where each writes (`{S}` is the snapshot folder).
const COMMANDS: &[(&str, &[&str])] = &[
    ("run", &["run", "--zero-timings", "--out", "{S}/run"]),
    ("shard0", &["run", "--shard", "0/3", "--zero-timings", "--out", "{S}/shard0"]),
    ("shard1", &["run", "--shard", "1/3", "--zero-timings", "--out", "{S}/shard1"]),
    ("shard2", &["run", "--shard", "2/3", "--zero-timings", "--out", "{S}/shard2"]),
    ("merge", &["merge", "{S}/shard0", "{S}/shard1", "{S}/shard2", "--out", "{S}/merged"]),
    (
        "compact",
        &[
            "run",
            "scenarios/door_handle.toml",
            "scenarios/cuboid_pivot.toml",
            "scenarios/pinch_hand.toml",
            "--compact",
            "--wrenches",
            "--zero-timings",
            "--no-sim",
            "--out",
            "{S}/compact",
        ],
    ),
    (
        "dump",
        &[
            "run",
            "scenarios/drawer.toml",
            "--dump-problems",
            "--no-sim",
            "--no-log",
            "--no-plots",
            "--zero-timings",
            "--out",
            "{S}/dump",
        ],
    ),
    ("plan_box", &["plan", "scenarios/box_pickup.toml", "--out", "{S}/plan"]),
    (
        "plan_door",
        &["plan", "scenarios/door_handle.toml", "--variant", "x_c=0.2", "--refine", "--no-sim", "--out", "{S}/plan"],
    ),
    (
        "plan_pivot",
        &[
            "plan",
            "scenarios/cuboid_pivot.toml",
            "--variant",
            "x_E=0.06",
            "--top",
            "5",
            "--json",
            "--no-log",
            "--out",
            "{S}/plan",
        ],
    ),
    ("gws3", &["gws", "scenarios/cuboid_pivot.toml", "--case", "x_E=0.12/lift", "--pose", "50", "--out", "{S}/gws"]),
    (
        "gws2",
        &[
            "gws",
            "scenarios/cuboid_pivot.toml",
            "--case",
            "x_E=0.12/lift",
            "--pose",
            "50",
            "--axes",
            "fx,fz,ty",
            "--slice",
            "ty=0",
            "--directions",
            "500",
            "--out",
            "{S}/gws",
        ],
    ),
    ("check", &["check", "--junit", "{S}/check/junit.xml", "--summary", "{S}/check/summary.md"]),
    ("validate", &["validate", "scenarios"]),
];

/// Runs every command with `binary` into `dir` (from the repository's root).
fn write_snapshot(binary: &Path, dir: &Path) {
    let _ = std::fs::remove_dir_all(dir);
    std::fs::create_dir_all(dir).unwrap();
    let s = dir.display().to_string();
    let mut commands: Vec<(String, Vec<String>)> = COMMANDS
        .iter()
        .map(|(name, args)| (name.to_string(), args.iter().map(|a| a.replace("{S}", &s)).collect()))
        .collect();
    let mut problems: Vec<PathBuf> = std::fs::read_dir(root().join("tests/problems"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    problems.sort();
    for p in problems {
        let stem = p.file_stem().unwrap().to_string_lossy().to_string();
        let rel = format!("tests/problems/{stem}.toml");
        commands.push((format!("solve_{stem}"), vec!["solve".into(), rel.clone(), "--json".into()]));
        commands.push((format!("solvet_{stem}"), vec!["solve".into(), rel]));
    }
    for (name, args) in commands {
        let o = Command::new(binary).args(&args).current_dir(root()).output().unwrap();
        std::fs::write(dir.join(format!("{name}.stdout")), &o.stdout).unwrap();
        std::fs::write(dir.join(format!("{name}.code")), format!("{:?}\n", o.status.code())).unwrap();
        // stderr names temporary folders and timings: only its lines that are warnings or errors count
        let kept: String = String::from_utf8_lossy(&o.stderr)
            .lines()
            .filter(|l| l.starts_with("warning") || l.starts_with("error") || l.starts_with("internal"))
            .map(|l| l.replace(&s, "{S}") + "\n")
            .collect();
        std::fs::write(dir.join(format!("{name}.stderr")), kept).unwrap();
    }
}

/// Every file below `dir` with its canonical digest, by path relative to `dir`.
fn digests(dir: &Path) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let path = e.unwrap().path();
            let rel = path.strip_prefix(dir).unwrap().to_string_lossy().replace('\\', "/");
            let name = path.file_name().unwrap().to_string_lossy().to_string();
            if path.is_dir() {
                stack.push(path);
            } else if name.ends_with(".rrd") || name.ends_with(".lock") {
                // a recording id unique per write; the output folder's lock
            } else {
                out.insert(rel, digest(&path, &dir.display().to_string()));
            }
        }
    }
    out
}

fn hex(bytes: &[u8]) -> String {
    // FNV-1a 128 bits: enough to tell files apart, and no dependency
    let mut h: u128 = 0x6c62_272e_07bb_0142_62b8_2175_6295_c58d;
    for b in bytes {
        h ^= u128::from(*b);
        h = h.wrapping_mul(0x0000_0000_0100_0000_0000_0000_0000_013b);
    }
    format!("{h:032x}")
}

fn zero_json(v: &mut serde_json::Value, keys: &[&str]) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m.iter_mut() {
                if keys.contains(&k.as_str()) && x.is_number() {
                    *x = serde_json::json!(0.0);
                } else {
                    zero_json(x, keys);
                }
            }
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(|x| zero_json(x, keys)),
        _ => {}
    }
}

/// Numbers in `text` that follow one of `marks` zeroed (`time="0.123"` -> `time="0"`).
fn zero_after(text: &str, marks: &[&str]) -> String {
    let mut out = text.to_string();
    for mark in marks {
        let mut done = String::new();
        let mut rest = out.as_str();
        while let Some(i) = rest.find(mark) {
            done.push_str(&rest[..i + mark.len()]);
            rest = &rest[i + mark.len()..];
            let n =
                rest.find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-')).unwrap_or(rest.len());
            done.push('0');
            rest = &rest[n..];
        }
        done.push_str(rest);
        out = done;
    }
    out
}

fn digest(path: &Path, snapshot: &str) -> String {
    let name = path.file_name().unwrap().to_string_lossy().to_string();
    let bytes = std::fs::read(path).unwrap();
    if name.ends_with(".mcap") {
        return hex(mcap_canonical(&bytes).as_bytes());
    }
    if name == "gws.json" || (name.starts_with("solve_") && name.ends_with(".stdout")) {
        let mut v: serde_json::Value = serde_json::from_slice(&bytes).unwrap_or(serde_json::Value::Null);
        zero_json(&mut v, &["solve_s", "total_s", "solve_us"]);
        return hex(serde_json::to_string(&v).unwrap().as_bytes());
    }
    let text = String::from_utf8_lossy(&bytes).replace(snapshot, "{S}");
    let text = if name == "junit.xml" {
        zero_after(&text, &["time=\""])
    } else if name == "summary.md" || name.starts_with("check.") {
        // the check's wall times (a column of seconds)
        text.lines().map(|l| zero_seconds(l) + "\n").collect()
    } else if name.starts_with("solvet_") {
        zero_after(&text, &["solve time: "])
    } else if name.starts_with("gws") && name.ends_with(".stdout") {
        // "2002 boundary points from 2002 directions in 0.044 s (with verification 0.246 s)"
        zero_after(&text, &[" in ", "verification "])
    } else if name.ends_with(".stderr") {
        zero_after(&text, &[" in ", "(", "solves/s"])
    } else {
        text
    };
    hex(text.as_bytes())
}

/// `0.12s` / `0.12 s` numbers of a line zeroed, and every run of spaces one space: a table's
/// column is padded to its widest entry, so a time of `10.11s` under load would move the rest.
fn zero_seconds(line: &str) -> String {
    line.split_whitespace()
        .map(|w| {
            let t = w.trim_end_matches('s');
            if !t.is_empty() && t.len() < w.len() && t.parse::<f64>().is_ok() {
                "0s".to_string()
            } else {
                w.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// An MCAP file as text: every record in order but the wall clock of its metadata.
fn mcap_canonical(bytes: &[u8]) -> String {
    let mut out = String::new();
    for record in mcap::read::LinearReader::new(bytes).unwrap() {
        let Ok(record) = record else {
            out.push_str("damaged\n");
            break;
        };
        use mcap::records::Record;
        match record {
            Record::Schema { header, data } => {
                out.push_str(&format!("schema {} {} {} {}\n", header.id, header.name, header.encoding, hex(&data)))
            }
            Record::Channel(c) => out.push_str(&format!(
                "channel {} {} {} {} {:?}\n",
                c.id, c.topic, c.schema_id, c.message_encoding, c.metadata
            )),
            Record::Message { header, data } => out.push_str(&format!(
                "message {} {} {} {} {}\n",
                header.channel_id,
                header.sequence,
                header.log_time,
                header.publish_time,
                hex(&data)
            )),
            Record::Metadata(m) => {
                let kept: BTreeMap<_, _> = m.metadata.iter().filter(|(k, _)| !k.contains("unix")).collect();
                out.push_str(&format!("metadata {} {:?}\n", m.name, kept));
            }
            Record::Chunk { header, data } => {
                for inner in mcap::read::ChunkReader::new(header, &data).unwrap() {
                    match inner.unwrap() {
                        Record::Message { header, data } => out.push_str(&format!(
                            "message {} {} {} {} {}\n",
                            header.channel_id,
                            header.sequence,
                            header.log_time,
                            header.publish_time,
                            hex(&data)
                        )),
                        Record::Schema { header, data } => out.push_str(&format!(
                            "schema {} {} {} {}\n",
                            header.id,
                            header.name,
                            header.encoding,
                            hex(&data)
                        )),
                        Record::Channel(c) => out.push_str(&format!(
                            "channel {} {} {} {} {:?}\n",
                            c.id, c.topic, c.schema_id, c.message_encoding, c.metadata
                        )),
                        other => out.push_str(&format!("{:?}\n", std::mem::discriminant(&other))),
                    }
                }
            }
            Record::Header(h) => out.push_str(&format!("header {} {}\n", h.profile, h.library)),
            _ => {}
        }
    }
    out
}

fn fixture() -> PathBuf {
    root().join("tests/outputs.sha256")
}

fn read_fixture() -> BTreeMap<String, String> {
    let text = std::fs::read_to_string(fixture()).unwrap_or_default();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .filter_map(|l| l.split_once("  ").map(|(h, p)| (p.to_string(), h.to_string())))
        .collect()
}

fn write_fixture(d: &BTreeMap<String, String>) {
    let mut text = String::from(
        "# Digests of every output of every command on the shipped scenarios (tests/cli/outputs.rs).\n\
         # Regenerate with HARNESS_BLESS_OUTPUTS=1 cargo test --release --test cli outputs, review the diff.\n",
    );
    for (p, h) in d {
        text.push_str(&format!("{h}  {p}\n"));
    }
    std::fs::write(fixture(), text).unwrap();
}

/// The merged shards are what the run wrote (the plots and `run.mcap` included).
fn assert_merge_equals_run(d: &BTreeMap<String, String>) {
    let mut compared = 0;
    for (p, h) in d.iter().filter(|(p, _)| p.starts_with("merged/")) {
        let run = p.replacen("merged/", "run/", 1);
        assert_eq!(d.get(&run), Some(h), "{p} differs from {run}");
        compared += 1;
    }
    assert!(compared > 60, "only {compared} merged files");
}

#[test]
fn every_output_is_what_it_was_before_and_the_merge_of_shards_is_one_run() {
    let binary = std::env::var_os("HARNESS_OUTPUTS_BINARY")
        .map_or_else(|| PathBuf::from(env!("CARGO_BIN_EXE_harness")), PathBuf::from);
    let dir = std::env::temp_dir().join(format!("harness-outputs-{}", std::process::id()));
    write_snapshot(&binary, &dir);
    let now = digests(&dir);
    assert_merge_equals_run(&now);
    if std::env::var_os("HARNESS_BLESS_OUTPUTS").is_some() {
        write_fixture(&now);
    }
    let before = read_fixture();
    let changed: Vec<String> = before
        .keys()
        .chain(now.keys())
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .filter(|p| before.get(*p) != now.get(*p))
        .map(|p| {
            let what = match (before.get(p), now.get(p)) {
                (None, _) => "new",
                (_, None) => "missing",
                _ => "changed",
            };
            format!("{what}: {p}")
        })
        .collect();
    assert!(
        changed.is_empty(),
        "{} of {} outputs differ from tests/outputs.sha256 (left in {}):\n{}",
        changed.len(),
        before.len(),
        dir.display(),
        changed.join("\n")
    );
    let _ = std::fs::remove_dir_all(&dir);
}
