//! Shards of a sweep: `--shard I/N`, the slice of the cases it selects, the
//! manifest a shard leaves beside its outputs (`shard.json`) for `harness
//! merge`, and the caps on what a big sweep draws and records.

use std::ops::Range;
use std::path::Path;
use std::str::FromStr;

use grasp_scene::Scenario;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::error::OutputError;
use crate::plot::PlotSpec;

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
#[must_use]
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
#[must_use]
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
pub fn sha256_file(path: &Path) -> Result<String, OutputError> {
    let bytes = std::fs::read(path).map_err(grasp_io::reading(path))?;
    Ok(Sha256::digest(&bytes).iter().map(|b| format!("{b:02x}")).collect())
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
    /// Reads `dir/shard.json`; a file that is not one is bad input.
    pub fn read(dir: &Path) -> Result<Self, OutputError> {
        let path = dir.join(SHARD_FILE_NAME);
        let text = std::fs::read_to_string(&path).map_err(grasp_io::reading(&path))?;
        serde_json::from_str(&text)
            .map_err(|e| OutputError::bad(format!("{}: not a shard manifest of this harness ({e})", path.display())))
    }

    /// Writes `dir/shard.json`.
    pub fn write(&self, dir: &Path) -> Result<(), OutputError> {
        let path = dir.join(SHARD_FILE_NAME);
        let text = serde_json::to_string_pretty(self).map_err(OutputError::json("shard.json"))?;
        Ok(grasp_io::write_file(&path, (text + "\n").as_bytes())?)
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
}
