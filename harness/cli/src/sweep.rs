//! What sweeps and shards share: `--shard I/N` and the slice of the cases it
//! selects, the compact per-pose file (`poses.csv.gz`), the manifest a shard
//! leaves beside its outputs (`shard.json`) for `harness merge`, and the caps
//! on what a big sweep draws and records.

use std::io::Write;
use std::ops::Range;
use std::path::Path;
use std::str::FromStr;

use anyhow::Context;
use flate2::write::GzEncoder;
use grasp_scene::{CaseResult, Scenario};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::plot::PlotSpec;

/// The compact per-pose file in a scenario's output folder.
pub const POSES_FILE_NAME: &str = "poses.csv.gz";

/// Its header line: `case` is the case's index in `results.json`'s `cases`
/// (the scenario's order), `pose` the pose index, `s` the motion coordinate
/// (rad or m), `eta` empty unless optimal, `status` and `solver` as in
/// `results.json`. With `--wrenches`, six more columns per finger follow:
/// its wrench at the optimum in `{b}`, `<finger>_fx_n` ... `<finger>_tz_nm`
/// (empty unless optimal); see [`poses_header`].
pub const POSES_HEADER: &str = "case,pose,s,eta,status,solver";

/// The wrench columns of one finger in `poses.csv.gz` (`--wrenches`), the
/// components of `wrench_body`: force in N, moment in N·m, in `{b}`.
pub const WRENCH_COLUMNS: [&str; 6] = ["fx_n", "fy_n", "fz_n", "tx_nm", "ty_nm", "tz_nm"];

/// The header of `poses.csv.gz` with the wrench columns of `fingers` (none: [`POSES_HEADER`]).
pub fn poses_header(fingers: &[String]) -> String {
    let mut h = POSES_HEADER.to_string();
    for f in fingers {
        for c in WRENCH_COLUMNS {
            h.push_str(&format!(",{f}_{c}"));
        }
    }
    h
}

/// The gzip level of `poses.csv.gz`: the fastest (about 15 bytes a pose on the door
/// handle sweep against 12 at level 6, at a third of the time); fixed, since a merge
/// recompresses the shards' rows and must write the bytes one run writes.
pub const POSES_GZIP_LEVEL: u32 = 1;

/// The manifest of a shard's scenario folder.
pub const SHARD_FILE_NAME: &str = "shard.json";

/// Recordings of a sweep hold at most this many cases (the first ones)...
pub const RECORD_MAX_CASES: usize = 32;
/// ... and at most this many poses in all (always at least the first case).
pub const RECORD_MAX_POSES: usize = 10_000;
/// The summary table prints at most this many cases of a scenario (the first ones).
pub const TABLE_MAX_CASES: usize = 40;
/// ... of at most this many poses in all (always at least the first case).
pub const TABLE_MAX_POSES: usize = 10_000;

/// `--shard I/N`: shard `index` (0-based) of `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 0-based, below `count`.
    pub index: usize,
    /// How many shards the cases are split into.
    pub count: usize,
}

impl FromStr for Shard {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (i, n) = s.split_once('/').ok_or_else(|| format!("{s:?}: write I/N, e.g. 0/4 (shard 0 of 4)"))?;
        let index: usize = i.trim().parse().map_err(|_| format!("{s:?}: I must be a whole number, got {i:?}"))?;
        let count: usize = n.trim().parse().map_err(|_| format!("{s:?}: N must be a whole number, got {n:?}"))?;
        if count == 0 {
            return Err(format!("{s:?}: N must be at least 1"));
        }
        if index >= count {
            return Err(format!("{s:?}: I counts from 0 and must be below N (0 to {})", count - 1));
        }
        Ok(Shard { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// The cases of each scenario that a shard runs (every case without one):
/// the cases of all scenarios in order, cut into `count` contiguous slices
/// of sizes differing by at most one ([`grasp_pipeline::shard_range`]).
pub fn scenario_slices(scenarios: &[Scenario], shard: Option<Shard>) -> Vec<Range<usize>> {
    let total: usize = scenarios.iter().map(|s| s.cases.len()).sum();
    let global = shard.map_or(0..total, |s| grasp_pipeline::shard_range(total, s.index, s.count));
    let mut start = 0;
    scenarios
        .iter()
        .map(|s| {
            let own = start..start + s.cases.len();
            start = own.end;
            let lo = global.start.clamp(own.start, own.end);
            let hi = global.end.clamp(own.start, own.end);
            (lo - own.start)..(hi - own.start)
        })
        .collect()
}

/// The first cases of `cases` whose poses number at most `max_poses` in
/// all, at most `max_cases` of them (at least one, when `cases` has one).
pub fn head(scenario: &Scenario, cases: Range<usize>, max_cases: usize, max_poses: usize) -> Range<usize> {
    let mut end = cases.start;
    let mut poses = 0;
    while end < cases.end && end - cases.start < max_cases {
        poses += grasp_pipeline::pose_count(scenario, scenario.cases[end].variant);
        if poses > max_poses && end > cases.start {
            break;
        }
        end += 1;
    }
    cases.start..end
}

/// The `sha256` of a file's bytes, in hex.
pub fn sha256_file(path: &Path) -> anyhow::Result<String> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    Ok(Sha256::digest(&bytes).iter().map(|b| format!("{b:02x}")).collect())
}

/// Appends a case's rows of `poses.csv.gz` (uncompressed) to `out`, with
/// the wrench columns of `fingers` (`--wrenches`; empty: none).
pub fn compact_rows(case: usize, r: &CaseResult, fingers: &[String], out: &mut String) {
    use std::fmt::Write as _;
    let mut buf = ryu::Buffer::new();
    for p in &r.poses {
        let _ = write!(out, "{case},{},", p.index);
        out.push_str(buf.format(p.s));
        out.push(',');
        if let Some(e) = p.solution.eta() {
            out.push_str(buf.format(e));
        }
        out.push(',');
        out.push_str(p.solution.status().as_str());
        out.push(',');
        out.push_str(p.solution.solver.name());
        for f in fingers {
            let w = p.solution.fingers.iter().find(|w| &w.name == f);
            for k in 0..6 {
                out.push(',');
                if let Some(w) = w {
                    out.push_str(buf.format(w.wrench_body[k]));
                }
            }
        }
        out.push('\n');
    }
}

/// `poses.csv.gz` being written.
pub type PosesWriter = GzEncoder<std::io::BufWriter<std::fs::File>>;

/// A new `poses.csv.gz` (its header written).
pub fn poses_writer(path: &Path, header: &str) -> anyhow::Result<PosesWriter> {
    let file = std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let mut gz = GzEncoder::new(std::io::BufWriter::new(file), flate2::Compression::new(POSES_GZIP_LEVEL));
    writeln!(gz, "{header}").with_context(|| format!("writing {}", path.display()))?;
    Ok(gz)
}

/// The options a run was made with that shape its outputs: shards to be
/// merged must agree on every one.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct OutputOptions {
    /// `--compact`: every pose in `poses.csv.gz` only.
    pub compact: bool,
    /// `--zero-timings`.
    pub zero_timings: bool,
    /// `--wrenches`: the fingers' wrenches in `poses.csv.gz`.
    pub wrenches: bool,
    /// The simulation check ran (`--no-sim` not given).
    pub simulate: bool,
    /// `eta.svg` / `eta.png` are drawn (the scenario's `output.plots`, no `--no-plots`).
    pub plots: bool,
    /// `run.mcap` is written (recording on and the scenario's `output.mcap`).
    pub mcap: bool,
    /// `run.rrd` is written.
    pub rrd: bool,
    /// `--dump-problems` (or the scenario's `output.dump_problems`).
    pub dump_problems: bool,
}

/// `OUT/<scenario>/shard.json`: what `harness merge` needs to check and
/// combine the shards of a scenario.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ShardManifest {
    /// The format of this file (1).
    pub format: u32,
    /// Which shard.
    pub shard: Shard,
    /// The scenario's name (its folder).
    pub scenario: String,
    /// The scenario file, as given to `run`.
    pub file: String,
    /// The `sha256` of the scenario file's bytes.
    pub sha256: String,
    /// The scenario's cases in all shards.
    pub cases_total: usize,
    /// This shard's cases of the scenario (indices into its cases).
    pub cases: Range<usize>,
    /// The cases in this shard's `run.mcap` (empty: nothing recorded).
    pub recorded: Range<usize>,
    /// The run's options.
    pub options: OutputOptions,
    /// What the merged plot draws.
    pub plot: PlotSpec,
    /// The plotted cases: index, task and legend (in every shard, all of them).
    pub curves: Vec<CurveInfo>,
}

/// A curve of the merged plot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurveInfo {
    /// The case's index in the scenario.
    pub case: usize,
    /// The task's name.
    pub task: String,
    /// The legend's text.
    pub label: String,
}

impl ShardManifest {
    /// Reads `dir/shard.json`.
    pub fn read(dir: &Path) -> anyhow::Result<Self> {
        let path = dir.join(SHARD_FILE_NAME);
        let text = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
        serde_json::from_str(&text).with_context(|| format!("{}: not a shard manifest of this harness", path.display()))
    }

    /// Writes `dir/shard.json`.
    pub fn write(&self, dir: &Path) -> anyhow::Result<()> {
        let path = dir.join(SHARD_FILE_NAME);
        let text = serde_json::to_string_pretty(self)?;
        std::fs::write(&path, text + "\n").with_context(|| format!("writing {}", path.display()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_as_i_of_n_and_refuse_the_rest() {
        assert_eq!("2/5".parse::<Shard>(), Ok(Shard { index: 2, count: 5 }));
        assert_eq!("0/1".parse::<Shard>().unwrap().to_string(), "0/1");
        for bad in ["5/5", "1/0", "3", "a/2", "1/b", "-1/2", ""] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }

    #[test]
    fn the_compact_file_is_under_40_bytes_a_pose_on_a_typical_sweep() {
        // rows as the door handle's, with full-precision s and eta
        let mut text = format!("{POSES_HEADER}\n");
        for case in 0..200_usize {
            for pose in 0..100_usize {
                let s = pose as f64 * std::f64::consts::PI / 180.0;
                let eta = 0.5 + case as f64 * 1e-3 - 0.6 * s + 1e-7 * (pose * case) as f64;
                text.push_str(&format!(
                    "{case},{pose},{},{},optimal,dense_ipm\n",
                    ryu::Buffer::new().format(s),
                    ryu::Buffer::new().format(eta)
                ));
            }
        }
        let mut gz = GzEncoder::new(Vec::new(), flate2::Compression::new(POSES_GZIP_LEVEL));
        gz.write_all(text.as_bytes()).unwrap();
        let bytes = gz.finish().unwrap().len();
        assert!(bytes < 40 * 20_000, "{} bytes a pose", bytes as f64 / 20_000.0);
    }
}
