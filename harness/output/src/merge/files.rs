//! Each file of a scenario's shards, read back as typed records, checked
//! against the shard and written as one run writes it.

use std::collections::{BTreeMap, BTreeSet};
use std::io::Write;
use std::path::Path;

use grasp_io::AtomicFile;
use grasp_metric::StatusKind;
use serde_json::Value;

use super::shards::ShardPart;
use crate::error::OutputError;
use crate::eta_csv::{self, ETA_CSV_FILE_NAME, ETA_CSV_HEADER};
use crate::poses::{PosesReader, PosesWriter, POSES_FILE_NAME};
use crate::results::{self, ResultsItem, ResultsJsonWriter, RESULTS_FILE_NAME};

/// What `results.json` says of each case of the scenario, by index: its id
/// and, unless the run was `--compact`, how many poses it has.
pub(super) struct CaseIndex {
    pub(super) cases: Vec<(String, Option<usize>)>,
}

/// `results.json`: the first shard's head (every shard's must be the same),
/// then every shard's cases in order, each checked to be a case of its shard.
pub(super) fn merge_results_json(parts: &[ShardPart], dir: &Path) -> Result<CaseIndex, OutputError> {
    let out = dir.join(RESULTS_FILE_NAME);
    let mut writer: Option<ResultsJsonWriter<AtomicFile>> = None;
    let mut first_head: Option<(serde_json::Map<String, Value>, String)> = None;
    let mut index = CaseIndex { cases: Vec::new() };
    for p in parts {
        let path = p.dir.join(RESULTS_FILE_NAME);
        let shown = path.display().to_string();
        let before = index.cases.len();
        results::read_results(&path, |item| {
            match item {
            ResultsItem::Head(head) => match &first_head {
                None => {
                    writer = Some(ResultsJsonWriter::from_head(AtomicFile::create(&out)?, head)?);
                    first_head = Some((head.clone(), shown.clone()));
                    Ok(())
                }
                Some((h, first)) if h != head => Err(OutputError::bad(format!(
                    "{first} and {shown}: the heads of results.json differ (scenario, file, recording): not shards of one run"
                ))),
                Some(_) => Ok(()),
            },
            ResultsItem::Case(case) => {
                let id = case.get("id").and_then(Value::as_str).map(str::to_string);
                let poses = case.get("poses").and_then(Value::as_array).map(Vec::len);
                let (Some(id), Some(poses)) = (id, poses) else {
                    return Err(OutputError::bad(format!(
                        "{shown}: a case without its id or poses: not a results.json of this harness"
                    )));
                };
                let k = index.cases.len();
                if !p.manifest.cases.contains(&k) {
                    return Err(OutputError::bad(format!(
                        "{shown}: more cases than the shard's {}..{}",
                        p.manifest.cases.start, p.manifest.cases.end
                    )));
                }
                index.cases.push((id, (!p.manifest.options.compact).then_some(poses)));
                let text = results::case_value_json(&case)?;
                writer.as_mut().map_or(Ok(()), |w| w.case_json(&text))
            }
        }
        })?;
        let got = index.cases.len() - before;
        if got != p.manifest.cases.len() {
            return Err(OutputError::bad(format!(
                "{shown}: {got} cases where the shard ran {} ({}..{}): the file is incomplete, run the shard again",
                p.manifest.cases.len(),
                p.manifest.cases.start,
                p.manifest.cases.end
            )));
        }
    }
    if let Some(w) = writer {
        w.finish()?.commit()?;
    }
    Ok(index)
}

/// `poses.csv.gz`: every shard's rows in order (each a row of one of the
/// shard's cases, as many as the case's poses where `results.json` lists
/// them), compressed as one run does; the plotted cases' points kept for the plot.
pub(super) fn merge_poses(
    parts: &[ShardPart],
    dir: &Path,
    index: &CaseIndex,
    plotted: &BTreeSet<usize>,
    points: &mut BTreeMap<usize, Vec<(f64, Option<f64>)>>,
    blocked: &mut BTreeMap<usize, Vec<f64>>,
) -> Result<(), OutputError> {
    let out = dir.join(POSES_FILE_NAME);
    let mut gz: Option<(PosesWriter, String)> = None;
    let mut buffer = String::new();
    for p in parts {
        let path = p.dir.join(POSES_FILE_NAME);
        let cases = &p.manifest.cases;
        let mut reader = PosesReader::open(&path)?;
        let header = reader.header().to_string();
        let w = match &mut gz {
            None => &mut gz.insert((PosesWriter::create(&out, &header)?, header)).0,
            Some((w, first)) if *first == header => w,
            Some((_, first)) => {
                return Err(OutputError::bad(format!(
                    "{}: its header {header:?} is not the other shards' {first:?}",
                    path.display()
                )))
            }
        };
        let mut rows_of: BTreeMap<usize, usize> = BTreeMap::new();
        let mut last = cases.start;
        while let Some(next) = reader.next_row() {
            let (line, row) = next?;
            if !cases.contains(&row.case) || row.case < last {
                return Err(OutputError::bad(format!(
                    "{}: a row of case {} outside the shard's cases {}..{} (or out of order)",
                    path.display(),
                    row.case,
                    cases.start,
                    cases.end
                )));
            }
            last = row.case;
            *rows_of.entry(row.case).or_default() += 1;
            if plotted.contains(&row.case) {
                points.entry(row.case).or_default().push((row.s, row.eta));
                if row.status == StatusKind::Blocked {
                    blocked.entry(row.case).or_default().push(row.s);
                }
            }
            buffer.push_str(&line);
            buffer.push('\n');
            if buffer.len() > 1 << 16 {
                w.write_rows(&buffer)?;
                buffer.clear();
            }
        }
        w.write_rows(&buffer)?;
        buffer.clear();
        check_counts(&path, cases, index, &rows_of)?;
    }
    if let Some((w, _)) = gz {
        w.finish()?;
    }
    Ok(())
}

/// Every case of the shard has as many rows as it has poses (where `results.json` lists them).
fn check_counts(
    path: &Path,
    cases: &std::ops::Range<usize>,
    index: &CaseIndex,
    rows_of: &BTreeMap<usize, usize>,
) -> Result<(), OutputError> {
    for c in cases.clone() {
        let rows = rows_of.get(&c).copied().unwrap_or(0);
        if let Some((id, Some(poses))) = index.cases.get(c) {
            if rows != *poses {
                return Err(OutputError::bad(format!(
                    "{}: case {c} ({id}) has {rows} rows where results.json has {poses} poses: the file is cut short or damaged, run the shard again",
                    path.display()
                )));
            }
        }
    }
    Ok(())
}

/// `eta.csv`: the header once, then every shard's rows, each a row of the
/// shard's cases in order, as many as each case's poses.
pub(super) fn merge_eta_csv(parts: &[ShardPart], dir: &Path, index: &CaseIndex) -> Result<(), OutputError> {
    let out = dir.join(ETA_CSV_FILE_NAME);
    let mut w = AtomicFile::create(&out)?;
    let io = |e: std::io::Error| OutputError::Io(grasp_io::IoError::from_io(e, &out));
    w.write_all(ETA_CSV_HEADER.as_bytes()).map_err(io)?;
    for p in parts {
        let path = p.dir.join(ETA_CSV_FILE_NAME);
        if !path.is_file() {
            return Err(OutputError::bad(format!("{}: missing: the shard is incomplete", path.display())));
        }
        let cases = &p.manifest.cases;
        let mut rows_of: BTreeMap<usize, usize> = BTreeMap::new();
        let mut at = cases.start;
        eta_csv::read_rows(&path, |line, row| {
            // rows come case by case in the shard's order
            while at < cases.end && index.cases.get(at).is_some_and(|(id, _)| *id != row.case) {
                at += 1;
            }
            if at >= cases.end {
                return Err(OutputError::bad(format!(
                    "{}: a row of case {:?}, which is not one of the shard's (or out of order)",
                    path.display(),
                    row.case
                )));
            }
            *rows_of.entry(at).or_default() += 1;
            w.write_all(line.as_bytes()).and_then(|()| w.write_all(b"\n")).map_err(io)
        })?;
        check_counts(&path, cases, index, &rows_of)?;
    }
    w.commit()?;
    Ok(())
}

/// `run.mcap` (and `run.rrd`) of the shards' recorded cases, in order.
pub(super) fn merge_recordings(parts: &[ShardPart], dir: &Path) -> Result<(), OutputError> {
    let options = &parts[0].manifest.options;
    let mut merged: Option<grasp_record::RunRecord> = None;
    for p in parts.iter().filter(|p| !p.manifest.recorded.is_empty()) {
        let path = p.dir.join(grasp_record::MCAP_FILE_NAME);
        let outcome =
            grasp_record::read_run(&path).map_err(|e| OutputError::bad(format!("{}: {e}", path.display())))?;
        if let Some(d) = outcome.damage {
            return Err(OutputError::bad(format!("{}: damaged: {d}", path.display())));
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
        grasp_record::write_run(dir, &record)?;
    }
    #[cfg(feature = "rerun")]
    if options.rrd {
        grasp_rerun::write_rrd(&dir.join(grasp_rerun::RRD_FILE_NAME), &record)?;
    }
    Ok(())
}

/// Copies a folder tree (`problems/`).
pub(super) fn copy_tree(from: &Path, to: &Path) -> Result<(), OutputError> {
    std::fs::create_dir_all(to).map_err(grasp_io::writing(to))?;
    for entry in std::fs::read_dir(from).map_err(grasp_io::reading(from))? {
        let entry = entry.map_err(grasp_io::reading(from))?;
        let target = to.join(entry.file_name());
        if entry.file_type().map_err(grasp_io::reading(from))?.is_dir() {
            copy_tree(&entry.path(), &target)?;
        } else {
            let bytes = std::fs::read(entry.path()).map_err(grasp_io::reading(&entry.path()))?;
            grasp_io::write_file(&target, &bytes)?;
        }
    }
    Ok(())
}
