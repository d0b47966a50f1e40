//! The shard folders given to `harness merge`, found and checked before
//! anything is written.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use crate::error::OutputError;
use crate::poses::POSES_FILE_NAME;
use crate::results::RESULTS_FILE_NAME;
use crate::shard::{ShardManifest, SHARD_FILE_NAME};

/// One scenario's folder in one shard.
#[derive(Debug)]
pub struct ShardPart {
    /// `SHARD_DIR/<scenario>`.
    pub dir: PathBuf,
    /// Its `shard.json`.
    pub manifest: ShardManifest,
}

/// Every shard of one scenario, sorted by shard.
#[derive(Debug)]
pub struct ScenarioShards {
    /// The scenario's name.
    pub name: String,
    /// Its folder in each shard, in shard order.
    pub parts: Vec<ShardPart>,
}

fn bad(message: String) -> OutputError {
    OutputError::bad(message)
}

fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// The scenarios of the shard folders, each with its shards checked: the same
/// scenarios in every folder, from the same file with the same options, every
/// shard exactly once, their cases tiling the scenario's.
pub fn find_shards(shard_dirs: &[PathBuf], out: &Path) -> Result<Vec<ScenarioShards>, OutputError> {
    let mut by_scenario: BTreeMap<String, Vec<ShardPart>> = BTreeMap::new();
    let mut names_of_dir: Vec<(PathBuf, BTreeSet<String>)> = Vec::new();
    for dir in shard_dirs {
        let names = scenarios_of(dir, out, &mut by_scenario)?;
        names_of_dir.push((dir.clone(), names));
    }
    let Some((first_dir, first_names)) = names_of_dir.first() else {
        return Err(bad("no shard folders given".into()));
    };
    for (dir, names) in &names_of_dir[1..] {
        if names != first_names {
            let only: Vec<&String> = names.symmetric_difference(first_names).collect();
            return Err(bad(format!(
                "{} and {}: different scenarios ({} in one only): shards of one run hold the same scenarios",
                first_dir.display(),
                dir.display(),
                only.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", ")
            )));
        }
    }
    let mut all = Vec::new();
    for (name, mut parts) in by_scenario {
        check_parts(&mut parts)?;
        all.push(ScenarioShards { name, parts });
    }
    Ok(all)
}

/// The scenario folders of one shard folder (into `by_scenario`); their names.
fn scenarios_of(
    dir: &Path,
    out: &Path,
    by_scenario: &mut BTreeMap<String, Vec<ShardPart>>,
) -> Result<BTreeSet<String>, OutputError> {
    if !dir.is_dir() {
        return Err(bad(format!("{}: no such shard folder (the --out of a `harness run --shard I/N`)", dir.display())));
    }
    if same_dir(dir, out) {
        return Err(bad(format!("--out {}: is one of the shard folders; merge into a new folder", out.display())));
    }
    let mut names = BTreeSet::new();
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(grasp_io::reading(dir))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    entries.sort();
    for sub in entries {
        let name = sub.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
        if name.starts_with('.') {
            if name.contains(".partial") {
                return Err(bad(format!(
                    "{}: the shard's run did not finish (a partial folder is left); run the shard again",
                    sub.display()
                )));
            }
            continue;
        }
        if !sub.join(SHARD_FILE_NAME).is_file() {
            if sub.join(RESULTS_FILE_NAME).is_file() {
                return Err(bad(format!(
                    "{}: not a shard's output (no {SHARD_FILE_NAME}): it was written by a run without --shard",
                    sub.display()
                )));
            }
            continue;
        }
        let manifest = ShardManifest::read(&sub)?;
        if manifest.scenario != name {
            return Err(bad(format!(
                "{}: its {SHARD_FILE_NAME} names scenario {:?}; a shard folder keeps the scenario's name",
                sub.display(),
                manifest.scenario
            )));
        }
        for file in [RESULTS_FILE_NAME, POSES_FILE_NAME] {
            if !sub.join(file).is_file() {
                return Err(bad(format!("{}: {file} is missing: the shard is incomplete", sub.display())));
            }
        }
        names.insert(name.clone());
        by_scenario.entry(name).or_default().push(ShardPart { dir: sub, manifest });
    }
    if names.is_empty() {
        return Err(bad(format!(
            "{}: not a shard's output (no <scenario>/{SHARD_FILE_NAME}): give the --out of each `harness run --shard I/N`",
            dir.display()
        )));
    }
    Ok(names)
}

/// Every shard of a scenario from the same file with the same options, each
/// exactly once, their cases tiling the scenario's; sorted by shard.
fn check_parts(parts: &mut [ShardPart]) -> Result<(), OutputError> {
    let first = &parts[0];
    let (m0, d0) = (&first.manifest, first.dir.display().to_string());
    for p in &parts[1..] {
        let (m, d) = (&p.manifest, p.dir.display());
        if m.sha256 != m0.sha256 || m.file != m0.file {
            return Err(bad(format!(
                "{d0} and {d}: shards of different scenario files ({} sha256 {} and {} sha256 {}): \
                 run every shard on the same file",
                m0.file, m0.sha256, m.file, m.sha256
            )));
        }
        if m.shard.count != m0.shard.count {
            return Err(bad(format!(
                "{d0} and {d}: shards of different splits ({} and {}): merge the shards of one --shard I/N run",
                m0.shard, m.shard
            )));
        }
        if m.options != m0.options || m.cases_total != m0.cases_total || m.plot != m0.plot || m.curves != m0.curves {
            return Err(bad(format!(
                "{d0} and {d}: the shards ran with different options ({:?} and {:?}): run every shard with the same flags",
                m0.options, m.options
            )));
        }
    }
    parts.sort_by_key(|p| p.manifest.shard.index);
    for w in parts.windows(2) {
        if w[0].manifest.shard.index == w[1].manifest.shard.index {
            return Err(bad(format!(
                "{} and {}: overlapping shards: both are shard {}",
                w[0].dir.display(),
                w[1].dir.display(),
                w[0].manifest.shard
            )));
        }
    }
    let count = parts[0].manifest.shard.count;
    let have: BTreeSet<usize> = parts.iter().map(|p| p.manifest.shard.index).collect();
    let missing: Vec<String> = (0..count).filter(|i| !have.contains(i)).map(|i| format!("{i}/{count}")).collect();
    if !missing.is_empty() {
        return Err(bad(format!(
            "scenario {}: missing shards {} (given: {})",
            parts[0].manifest.scenario,
            missing.join(", "),
            parts
                .iter()
                .map(|p| format!("{} from {}", p.manifest.shard, p.dir.display()))
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    let mut next = 0;
    for p in parts.iter() {
        if p.manifest.cases.start != next || p.manifest.cases.end < p.manifest.cases.start {
            return Err(bad(format!(
                "{}: cases {}..{} do not follow the previous shard's (which end at {next}): overlapping or missing cases",
                p.dir.display(),
                p.manifest.cases.start,
                p.manifest.cases.end
            )));
        }
        next = p.manifest.cases.end;
    }
    if next != parts[0].manifest.cases_total {
        return Err(bad(format!(
            "scenario {}: the shards hold cases 0..{next} of {}: missing cases",
            parts[0].manifest.scenario, parts[0].manifest.cases_total
        )));
    }
    Ok(())
}
