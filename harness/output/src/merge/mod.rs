//! `harness merge`: the output folders of `harness run --shard I/N` combined
//! into what one run of every case would have written: `results.json`,
//! `poses.csv.gz` and `eta.csv` byte for byte (the shards' cases in order;
//! timing fields are the shards' own, so compare runs made with
//! `--zero-timings`), the plots drawn from the merged poses, `run.mcap` from
//! the shards' recordings (and `run.rrd` from it).
//!
//! Everything is checked before anything is written ([`find_shards`]): every
//! shard folder holds the same scenarios, each from the same file (its
//! `sha256`), with the same options and shard count; every shard appears
//! exactly once and their cases tile the scenario's. Each file is read back
//! as typed records (the cases of `results.json`, the rows of `poses.csv.gz`
//! and `eta.csv`), checked against the shard's cases as it is copied.
//! Otherwise: bad input (exit 2) naming the folder or file. The merged
//! folders are staged and swapped into place as `run` does.

mod files;
mod shards;

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use grasp_io::StagedDir;

pub use shards::{find_shards, ScenarioShards, ShardPart};

use crate::error::OutputError;
use crate::plot::{self, Curve};

/// What was merged of one scenario.
#[derive(Clone, Debug)]
pub struct Merged {
    /// The scenario's name.
    pub name: String,
    /// How many shards.
    pub shards: usize,
    /// The scenario's cases in all.
    pub cases: usize,
    /// The scenario file, as the shards name it.
    pub file: String,
    /// The merged folder.
    pub dir: PathBuf,
}

/// Merges the shard folders `shard_dirs` into `out` (see the module's documentation).
pub fn merge(shard_dirs: &[PathBuf], out: &Path) -> Result<Vec<Merged>, OutputError> {
    let scenarios = find_shards(shard_dirs, out)?;
    std::fs::create_dir_all(out).map_err(grasp_io::writing(out))?;
    let mut merged = Vec::new();
    for s in &scenarios {
        let target = out.join(&s.name);
        let staged = StagedDir::create(&target)?;
        merge_scenario(&s.parts, staged.path())?;
        staged.commit()?;
        let m = &s.parts[0].manifest;
        merged.push(Merged {
            name: s.name.clone(),
            shards: s.parts.len(),
            cases: m.cases_total,
            file: m.file.clone(),
            dir: target,
        });
    }
    Ok(merged)
}

fn merge_scenario(parts: &[ShardPart], dir: &Path) -> Result<(), OutputError> {
    let m0 = &parts[0].manifest;
    let cases = files::merge_results_json(parts, dir)?;
    let plotted: BTreeSet<usize> = m0.curves.iter().map(|c| c.case).collect();
    let mut points: BTreeMap<usize, Vec<(f64, Option<f64>)>> = BTreeMap::new();
    let mut blocked: BTreeMap<usize, Vec<f64>> = BTreeMap::new();
    files::merge_poses(parts, dir, &cases, &plotted, &mut points, &mut blocked)?;
    if !m0.options.compact {
        files::merge_eta_csv(parts, dir, &cases)?;
    }
    if m0.options.plots {
        let curves: Vec<Curve> = m0
            .curves
            .iter()
            .map(|c| Curve {
                case: c.case,
                task: c.task.clone(),
                label: c.label.clone(),
                points: points.remove(&c.case).unwrap_or_default(),
                blocked: blocked.remove(&c.case).unwrap_or_default(),
            })
            .collect();
        plot::write_plots(dir, &m0.plot, &curves)?;
    }
    files::merge_recordings(parts, dir)?;
    if m0.options.dump_problems {
        for p in parts {
            let problems = p.dir.join("problems");
            if problems.is_dir() {
                files::copy_tree(&problems, &dir.join("problems"))?;
            }
        }
    }
    Ok(())
}
