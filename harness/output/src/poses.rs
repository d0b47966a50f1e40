//! `poses.csv.gz`: every pose of every case, one row each, gzip'ed text.
//!
//! Columns: `case` (the case's index in `results.json`'s `cases`, the
//! scenario's order), `pose`, `s` (rad or m), `eta` (empty unless optimal),
//! `status` and `solver` as in `results.json`; with `--wrenches`, six more
//! per finger: its wrench at the optimum in `{b}`, `<finger>_fx_n` ...
//! `<finger>_tz_nm` (empty unless optimal). Floats are written in their
//! shortest form that reads back to the same number.

use std::io::{BufRead, BufReader, Write};
use std::path::Path;

use flate2::write::GzEncoder;
use grasp_io::AtomicFile;
use grasp_metric::StatusKind;
use grasp_scene::CaseResult;

use crate::error::OutputError;

/// The file's name in a scenario's output folder.
pub const POSES_FILE_NAME: &str = "poses.csv.gz";

/// The header without wrench columns.
pub const POSES_HEADER: &str = "case,pose,s,eta,status,solver";

/// The wrench columns of one finger (`--wrenches`), the components of
/// `wrench_body`: force in N, moment in N·m, in `{b}`.
pub const WRENCH_COLUMNS: [&str; 6] = ["fx_n", "fy_n", "fz_n", "tx_nm", "ty_nm", "tz_nm"];

/// The gzip level: the fastest (about 15 bytes a pose on the door handle
/// sweep against 12 at level 6, at a third of the time); fixed, since a merge
/// recompresses the shards' rows and must write the bytes one run writes.
pub const POSES_GZIP_LEVEL: u32 = 1;

/// The header with the wrench columns of `fingers` (none: [`POSES_HEADER`]).
#[must_use]
pub fn poses_header(fingers: &[String]) -> String {
    let mut h = POSES_HEADER.to_string();
    for f in fingers {
        for c in WRENCH_COLUMNS {
            h.push_str(&format!(",{f}_{c}"));
        }
    }
    h
}

/// Appends a case's rows (uncompressed) to `out`, with the wrench columns of
/// `fingers` (`--wrenches`; empty: none).
pub fn case_rows(case: usize, r: &CaseResult, fingers: &[String], out: &mut String) {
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

/// `poses.csv.gz` being written (whole or not at all).
pub struct PosesWriter {
    gz: GzEncoder<AtomicFile>,
}

impl PosesWriter {
    /// A new file at `path` with its header written.
    pub fn create(path: &Path, header: &str) -> Result<Self, OutputError> {
        let file = AtomicFile::create(path)?;
        let mut gz = GzEncoder::new(file, flate2::Compression::new(POSES_GZIP_LEVEL));
        writeln!(gz, "{header}").map_err(grasp_io::writing(path))?;
        Ok(Self { gz })
    }

    /// Appends rows (each ending in a newline).
    pub fn write_rows(&mut self, rows: &str) -> Result<(), OutputError> {
        let path = self.gz.get_ref().path().to_path_buf();
        self.gz.write_all(rows.as_bytes()).map_err(grasp_io::writing(&path))?;
        Ok(())
    }

    /// Closes the stream and moves the file into place.
    pub fn finish(self) -> Result<(), OutputError> {
        let file =
            self.gz.finish().map_err(|e| OutputError::Io(grasp_io::IoError::write(Path::new(POSES_FILE_NAME), &e)))?;
        file.commit()?;
        Ok(())
    }
}

/// One row read back.
#[derive(Clone, Debug, PartialEq)]
pub struct PoseRow {
    /// The case's index in the scenario.
    pub case: usize,
    /// The pose's index.
    pub pose: usize,
    /// The motion coordinate.
    pub s: f64,
    /// `eta`, when optimal.
    pub eta: Option<f64>,
    /// The pose's status.
    pub status: StatusKind,
}

/// A `poses.csv.gz` read back row by row ([`PosesReader::next_row`]). A
/// row that does not parse is bad input naming the file and the row.
pub struct PosesReader {
    path: std::path::PathBuf,
    lines: std::io::Lines<BufReader<flate2::read::MultiGzDecoder<std::fs::File>>>,
    header: String,
    columns: usize,
    row: usize,
}

impl PosesReader {
    /// Opens the file and reads its header.
    pub fn open(path: &Path) -> Result<Self, OutputError> {
        let file = std::fs::File::open(path).map_err(grasp_io::reading(path))?;
        let mut lines = BufReader::new(flate2::read::MultiGzDecoder::new(file)).lines();
        let header = match lines.next() {
            Some(Ok(h)) if h.starts_with(POSES_HEADER) => h,
            Some(Ok(h)) => {
                return Err(OutputError::bad(format!("{}: its header {h:?} is not {POSES_HEADER:?}", path.display())))
            }
            Some(Err(e)) => return Err(damaged(path, &e.to_string())),
            None => return Err(damaged(path, "no header")),
        };
        let columns = header.split(',').count();
        Ok(Self { path: path.to_path_buf(), lines, header, columns, row: 1 })
    }

    /// The header line.
    #[must_use]
    pub fn header(&self) -> &str {
        &self.header
    }

    /// The next row: the line as written (without its newline) and its fields.
    pub fn next_row(&mut self) -> Option<Result<(String, PoseRow), OutputError>> {
        let line = self.lines.next()?;
        self.row += 1;
        Some(match line {
            Err(e) => Err(damaged(&self.path, &e.to_string())),
            Ok(line) => match parse_row(&line, self.columns) {
                Some(parsed) => Ok((line, parsed)),
                None => Err(damaged(
                    &self.path,
                    &format!("row {} is not a row of {} columns: {line:?}", self.row, self.columns),
                )),
            },
        })
    }
}

fn damaged(path: &Path, what: &str) -> OutputError {
    OutputError::bad(format!("{}: damaged ({what}): run the shard again", path.display()))
}

fn parse_row(line: &str, columns: usize) -> Option<PoseRow> {
    let fields: Vec<&str> = line.split(',').collect();
    if fields.len() != columns {
        return None;
    }
    let float = |s: &str| s.parse::<f64>().ok().filter(|v| v.is_finite());
    let eta = if fields[3].is_empty() { None } else { Some(float(fields[3])?) };
    let status = StatusKind::from_name(fields[4])?;
    if eta.is_some() != (status == StatusKind::Optimal) {
        return None;
    }
    for w in &fields[6..] {
        if !w.is_empty() {
            float(w)?;
        }
    }
    Some(PoseRow { case: fields[0].parse().ok()?, pose: fields[1].parse().ok()?, s: float(fields[2])?, eta, status })
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn rows_parse_only_whole() {
        assert!(parse_row("3,0,0.1,2.5,optimal,dense_ipm", 6).is_some());
        assert!(parse_row("3,0,0.1,,infeasible,clarabel", 6).is_some());
        for bad in [
            "3,0,0.1,2.5,optimal",
            "3,0,0.1,,optimal,x",
            "3,0,0.1,2.5,infeasible,x",
            "x,0,0,,blocked,none",
            "3,0,0.1,2.",
            "3,0,nan,1,optimal,x",
        ] {
            assert!(parse_row(bad, 6).is_none(), "{bad}");
        }
    }
}
