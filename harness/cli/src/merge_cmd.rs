//! `harness merge SHARD_DIR... --out DIR`: combines the output folders of
//! `harness run --shard I/N` into what one run of every case would have
//! written: `results.json`, `poses.csv.gz` and `eta.csv` byte for byte (the
//! shards' cases in order; timing fields are the shards' own, so compare
//! runs made with `--zero-timings`), the plots drawn from the merged poses,
//! `run.mcap` from the shards' recordings (and `run.rrd` from it).
//!
//! Everything is checked before anything is written: every shard folder
//! holds the same scenarios, each from the same file (its `sha256`), with
//! the same options and shard count; every shard appears exactly once and
//! their cases tile the scenario's. Otherwise: bad input (exit 2) naming the
//! folders. The merged folders are written as `OUT/.<name>.partial` and
//! renamed when complete, as `run` does.

use std::collections::{BTreeMap, BTreeSet};
use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::Context;
use grasp_pipeline::RESULTS_FILE_NAME;

use crate::plot::{self, Curve};
use crate::run_cmd::{replace_dir, ETA_CSV_HEADER};
use crate::sweep::{self, ShardManifest};
use crate::{exit, BadInput};

fn bad(message: String) -> anyhow::Error {
    BadInput(anyhow::anyhow!(message)).into()
}

/// One scenario's folder in one shard.
struct Part {
    dir: PathBuf,
    manifest: ShardManifest,
}

/// Runs the command.
pub fn run(shard_dirs: &[PathBuf], out: &Path) -> anyhow::Result<u8> {
    let mut by_scenario: BTreeMap<String, Vec<Part>> = BTreeMap::new();
    let mut names_of_dir: Vec<(PathBuf, BTreeSet<String>)> = Vec::new();
    for dir in shard_dirs {
        if !dir.is_dir() {
            return Err(bad(format!(
                "{}: no such shard folder (the --out of a `harness run --shard I/N`)",
                dir.display()
            )));
        }
        if same_dir(dir, out) {
            return Err(bad(format!("--out {}: is one of the shard folders; merge into a new folder", out.display())));
        }
        let mut names = BTreeSet::new();
        let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
            .with_context(|| format!("reading {}", dir.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_dir())
            .collect();
        entries.sort();
        for sub in entries {
            let name = sub.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
            if name.starts_with('.') {
                if name.ends_with(".partial") {
                    return Err(bad(format!(
                        "{}: the shard's run did not finish (a partial folder is left); run the shard again",
                        sub.display()
                    )));
                }
                continue;
            }
            if !sub.join(sweep::SHARD_FILE_NAME).is_file() {
                if sub.join(RESULTS_FILE_NAME).is_file() {
                    return Err(bad(format!(
                        "{}: not a shard's output (no {}): it was written by a run without --shard",
                        sub.display(),
                        sweep::SHARD_FILE_NAME
                    )));
                }
                continue;
            }
            let manifest = ShardManifest::read(&sub).map_err(BadInput)?;
            if manifest.scenario != name {
                return Err(bad(format!(
                    "{}: its {} names scenario {:?}; a shard folder keeps the scenario's name",
                    sub.display(),
                    sweep::SHARD_FILE_NAME,
                    manifest.scenario
                )));
            }
            for file in [RESULTS_FILE_NAME, sweep::POSES_FILE_NAME] {
                if !sub.join(file).is_file() {
                    return Err(bad(format!("{}: {file} is missing: the shard is incomplete", sub.display())));
                }
            }
            names.insert(name.clone());
            by_scenario.entry(name).or_default().push(Part { dir: sub, manifest });
        }
        if names.is_empty() {
            return Err(bad(format!(
                "{}: not a shard's output (no <scenario>/{}): give the --out of each `harness run --shard I/N`",
                dir.display(),
                sweep::SHARD_FILE_NAME
            )));
        }
        names_of_dir.push((dir.clone(), names));
    }
    let (first_dir, first_names) = &names_of_dir[0];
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
    for parts in by_scenario.values_mut() {
        check_parts(parts)?;
    }
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    for (name, parts) in &by_scenario {
        let partial = out.join(format!(".{name}.partial"));
        let merged = (|| {
            if partial.exists() {
                std::fs::remove_dir_all(&partial)?;
            }
            std::fs::create_dir_all(&partial)?;
            merge_scenario(parts, &partial)?;
            replace_dir(&partial, &out.join(name))
        })();
        if let Err(e) = merged {
            let _ = std::fs::remove_dir_all(&partial);
            return Err(e);
        }
        let m = &parts[0].manifest;
        println!(
            "{name}: merged {} shards, {} cases ({}) -> {}",
            parts.len(),
            m.cases_total,
            m.file,
            out.join(name).display()
        );
    }
    Ok(exit::OK)
}

fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// Every shard of a scenario from the same file with the same options, each
/// exactly once, their cases tiling the scenario's; sorted by shard.
fn check_parts(parts: &mut [Part]) -> anyhow::Result<()> {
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

fn merge_scenario(parts: &[Part], partial: &Path) -> anyhow::Result<()> {
    let m0 = &parts[0].manifest;
    merge_results_json(parts, &partial.join(RESULTS_FILE_NAME))?;
    let plotted: BTreeSet<usize> = m0.curves.iter().map(|c| c.case).collect();
    let mut points: BTreeMap<usize, Vec<(f64, Option<f64>)>> = BTreeMap::new();
    let mut blocked: BTreeMap<usize, Vec<f64>> = BTreeMap::new();
    merge_poses(parts, &partial.join(sweep::POSES_FILE_NAME), &plotted, &mut points, &mut blocked)?;
    if !m0.options.compact {
        merge_text(parts, "eta.csv", ETA_CSV_HEADER.trim_end(), &partial.join("eta.csv"))?;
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
        plot::write_plots(partial, &m0.plot, &curves)?;
    }
    merge_recordings(parts, partial)?;
    if m0.options.dump_problems {
        for p in parts {
            let problems = p.dir.join("problems");
            if problems.is_dir() {
                copy_tree(&problems, &partial.join("problems"))?;
            }
        }
    }
    Ok(())
}

/// `results.json`: the first shard's head, then every shard's cases in order
/// (the same text as one run's `ResultsJsonWriter`).
fn merge_results_json(parts: &[Part], out: &Path) -> anyhow::Result<()> {
    const OPEN: &str = "  \"cases\": [";
    const EMPTY: &str = "  \"cases\": []";
    let mut w = BufWriter::new(File::create(out).with_context(|| format!("creating {}", out.display()))?);
    let mut head: Option<(Vec<String>, PathBuf)> = None;
    let mut wrote = false;
    for p in parts {
        let path = p.dir.join(RESULTS_FILE_NAME);
        let damaged = |what: &str| bad(format!("{}: not a results.json of this harness ({what})", path.display()));
        let mut lines =
            BufReader::new(File::open(&path).with_context(|| format!("reading {}", path.display()))?).lines();
        let mut mine = Vec::new();
        let empty = loop {
            let Some(line) = lines.next() else { return Err(damaged("it ends before its cases")) };
            let line = line.with_context(|| format!("reading {}", path.display()))?;
            if line == OPEN {
                break false;
            }
            if line == EMPTY {
                break true;
            }
            mine.push(line);
        };
        match &head {
            None => {
                for line in &mine {
                    writeln!(w, "{line}")?;
                }
                write!(w, "{OPEN}")?;
                head = Some((mine, path.clone()));
            }
            Some((h, first)) if *h != mine => {
                return Err(bad(format!(
                    "{} and {}: the heads of results.json differ (scenario, file, recording): not shards of one run",
                    first.display(),
                    path.display()
                )));
            }
            Some(_) => {}
        }
        if !empty {
            let mut first_line = true;
            loop {
                let Some(line) = lines.next() else { return Err(damaged("its cases are cut short")) };
                let line = line.with_context(|| format!("reading {}", path.display()))?;
                if line == "  ]" {
                    break;
                }
                if first_line && wrote {
                    write!(w, ",")?;
                }
                write!(w, "\n{line}")?;
                first_line = false;
                wrote = true;
            }
        }
        let rest: Vec<String> = lines.collect::<Result<_, _>>()?;
        if rest != ["}"] {
            return Err(damaged("unexpected text after its cases"));
        }
    }
    write!(w, "{}", if wrote { "\n  ]\n}" } else { "]\n}" })?;
    w.flush()?;
    Ok(())
}

/// `poses.csv.gz`: every shard's rows in order, compressed as one run does;
/// the plotted cases' points kept for the plot.
fn merge_poses(
    parts: &[Part],
    out: &Path,
    plotted: &BTreeSet<usize>,
    points: &mut BTreeMap<usize, Vec<(f64, Option<f64>)>>,
    blocked: &mut BTreeMap<usize, Vec<f64>>,
) -> anyhow::Result<()> {
    let mut gz: Option<(sweep::PosesWriter, String)> = None;
    for p in parts {
        let path = p.dir.join(sweep::POSES_FILE_NAME);
        let file = File::open(&path).with_context(|| format!("reading {}", path.display()))?;
        let mut lines = BufReader::new(flate2::read::MultiGzDecoder::new(file)).lines();
        let header = lines.next().transpose().with_context(|| format!("{}: not gzip'ed text", path.display()))?;
        let header = header.unwrap_or_default();
        let gz = match &mut gz {
            None if header.starts_with(sweep::POSES_HEADER) => {
                &mut gz.insert((sweep::poses_writer(out, &header)?, header)).0
            }
            None => return Err(bad(format!("{}: its header is not {:?}", path.display(), sweep::POSES_HEADER))),
            Some((w, first)) if *first == header => w,
            Some((_, first)) => {
                return Err(bad(format!(
                    "{}: its header {header:?} is not the other shards' {first:?}",
                    path.display()
                )))
            }
        };
        let cases = &p.manifest.cases;
        for (k, line) in lines.enumerate() {
            let line = line.with_context(|| format!("{}: damaged", path.display()))?;
            let mut fields = line.split(',');
            let case: Option<usize> = fields.next().and_then(|c| c.parse().ok());
            let Some(case) = case.filter(|c| cases.contains(c)) else {
                return Err(bad(format!(
                    "{}: row {}: the case is not one of the shard's ({}..{})",
                    path.display(),
                    k + 2,
                    cases.start,
                    cases.end
                )));
            };
            if plotted.contains(&case) {
                let _pose = fields.next();
                let s: Option<f64> = fields.next().and_then(|s| s.parse().ok());
                let eta: Option<f64> = fields.next().and_then(|e| e.parse().ok());
                if let Some(s) = s {
                    points.entry(case).or_default().push((s, eta));
                    if fields.next() == Some("blocked") {
                        blocked.entry(case).or_default().push(s);
                    }
                }
            }
            gz.write_all(line.as_bytes())?;
            gz.write_all(b"\n")?;
        }
    }
    if let Some((gz, _)) = gz {
        gz.finish()?.flush()?;
    }
    Ok(())
}

/// A text file with a header line: the header once, then every shard's rows.
fn merge_text(parts: &[Part], name: &str, header: &str, out: &Path) -> anyhow::Result<()> {
    let mut w = BufWriter::new(File::create(out).with_context(|| format!("creating {}", out.display()))?);
    writeln!(w, "{header}")?;
    for p in parts {
        let path = p.dir.join(name);
        let file = File::open(&path).with_context(|| format!("{}: missing: the shard is incomplete", path.display()));
        let mut lines = BufReader::new(file.map_err(BadInput)?).lines();
        if lines.next().transpose()?.as_deref() != Some(header) {
            return Err(bad(format!("{}: its header is not {header:?}", path.display())));
        }
        for line in lines {
            writeln!(w, "{}", line?)?;
        }
    }
    w.flush()?;
    Ok(())
}

/// `run.mcap` (and `run.rrd`) of the shards' recorded cases, in order.
fn merge_recordings(parts: &[Part], partial: &Path) -> anyhow::Result<()> {
    let options = &parts[0].manifest.options;
    let mut merged: Option<grasp_record::RunRecord> = None;
    for p in parts.iter().filter(|p| !p.manifest.recorded.is_empty()) {
        let path = p.dir.join(grasp_record::MCAP_FILE_NAME);
        let outcome = grasp_record::read_run(&path).map_err(|e| BadInput(anyhow::Error::new(e)))?;
        if let Some(d) = outcome.damage {
            return Err(bad(format!("{}: damaged: {d}", path.display())));
        }
        match &mut merged {
            None => merged = Some(outcome.record),
            Some(m) => m.cases.extend(outcome.record.cases),
        }
    }
    let Some(mut record) = merged else { return Ok(()) };
    record.scenario.cases = record.case_infos();
    record.created_unix_ms =
        std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_millis() as u64);
    if options.mcap {
        grasp_record::write_run(partial, &record)?;
    }
    #[cfg(feature = "rerun")]
    if options.rrd {
        grasp_rerun::write_rrd(&partial.join(grasp_rerun::RRD_FILE_NAME), &record)?;
    }
    Ok(())
}

fn copy_tree(from: &Path, to: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(to).with_context(|| format!("creating {}", to.display()))?;
    for entry in std::fs::read_dir(from).with_context(|| format!("reading {}", from.display()))? {
        let entry = entry?;
        let target = to.join(entry.file_name());
        if entry.file_type()?.is_dir() {
            copy_tree(&entry.path(), &target)?;
        } else {
            std::fs::copy(entry.path(), &target).with_context(|| format!("copying to {}", target.display()))?;
        }
    }
    Ok(())
}
