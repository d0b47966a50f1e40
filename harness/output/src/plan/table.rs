//! `candidates.csv.gz` and the JSON line of each candidate (`harness plan --json`).

use std::io::Write;
use std::path::{Path, PathBuf};

use flate2::write::GzEncoder;
use grasp_io::{AtomicFile, IoError};
use grasp_plan::CandidateOutcome;
use serde_json::json;

use crate::error::OutputError;

/// The table's file name.
pub const CANDIDATES_FILE_NAME: &str = "candidates.csv.gz";

fn num(x: Option<f64>) -> String {
    x.map(|v| format!("{v}")).unwrap_or_default()
}

/// The header of `candidates.csv.gz`.
fn csv_header(fingers: &[String], tasks: &[String]) -> String {
    let mut cols = vec!["id".to_string()];
    for f in fingers {
        for c in ["x_m", "y_m", "z_m", "nx", "ny", "nz"] {
            cols.push(format!("{f}_{c}"));
        }
    }
    for t in tasks {
        for c in ["eta", "status", "argmin", "argmin_s"] {
            cols.push(format!("{t}_{c}"));
        }
    }
    cols.push("note".into());
    cols.join(",")
}

fn csv_row(o: &CandidateOutcome, n_fingers: usize) -> String {
    let mut cols = vec![o.id.clone()];
    for i in 0..n_fingers {
        match o.fingers.get(i) {
            Some(f) => {
                cols.extend(f.contact_m.iter().map(|v| format!("{v}")));
                cols.extend(f.normal.iter().map(|v| format!("{v}")));
            }
            None => cols.extend(std::iter::repeat_n(String::new(), 6)),
        }
    }
    for t in &o.tasks {
        cols.push(num(t.eta));
        cols.push(t.status.name().into());
        cols.push(t.argmin.map(|k| k.to_string()).unwrap_or_default());
        cols.push(num(t.argmin_s));
    }
    cols.push(o.message.as_ref().map(|m| format!("\"{}\"", m.replace('"', "\"\""))).unwrap_or_default());
    cols.join(",")
}

/// `candidates.csv.gz` being written.
pub(super) struct CandidatesCsv {
    path: PathBuf,
    gz: GzEncoder<AtomicFile>,
}

impl CandidatesCsv {
    pub(super) fn create(path: &Path, fingers: &[String], tasks: &[String]) -> Result<Self, OutputError> {
        let mut gz = GzEncoder::new(AtomicFile::create(path)?, flate2::Compression::new(3));
        writeln!(gz, "{}", csv_header(fingers, tasks)).map_err(|e| IoError::from_io(e, path))?;
        Ok(Self { path: path.to_path_buf(), gz })
    }

    pub(super) fn row(&mut self, o: &CandidateOutcome, n_fingers: usize) -> Result<(), OutputError> {
        writeln!(self.gz, "{}", csv_row(o, n_fingers)).map_err(|e| OutputError::Io(IoError::from_io(e, &self.path)))
    }

    pub(super) fn finish(self) -> Result<(), OutputError> {
        let file = self.gz.finish().map_err(|e| IoError::from_io(e, &self.path))?;
        file.commit()?;
        Ok(())
    }
}

/// A candidate as `--json` prints it.
pub(super) fn outcome_json(o: &CandidateOutcome) -> serde_json::Value {
    let tasks: serde_json::Map<String, serde_json::Value> = o
        .tasks
        .iter()
        .map(|t| {
            (t.task.clone(), json!({"eta": t.eta, "status": t.status, "argmin": t.argmin, "argmin_s": t.argmin_s}))
        })
        .collect();
    let mut v = json!({"id": o.id, "tasks": tasks});
    if let Some(m) = &o.message {
        v["message"] = json!(m);
    }
    v
}
