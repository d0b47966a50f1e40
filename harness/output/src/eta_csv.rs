//! `eta.csv`: one row per pose of every case, for a spreadsheet. `modes`
//! lists the environment contacts that are not sticking (`name=mode`,
//! `;`-separated; empty with the paper's sticking model); `t_s`, `s_dot`,
//! `s_ddot` are a timed pose's time and rates (empty otherwise).

use std::fmt::Write as _;
use std::io::{BufRead, BufReader};
use std::path::Path;

use grasp_metric::{ModeKind, StatusKind};
use grasp_scene::CaseResult;

use crate::error::OutputError;

/// The file's name in a scenario's output folder.
pub const ETA_CSV_FILE_NAME: &str = "eta.csv";

/// The header line (with its newline).
pub const ETA_CSV_HEADER: &str = "case,task,params,index,s,eta,status,solve_us,modes,t_s,s_dot,s_ddot\n";

/// Appends a case's rows to `out`.
pub fn case_rows(r: &CaseResult, out: &mut String) {
    let params: Vec<String> = r.params.iter().map(|(k, v)| format!("{k}={v}")).collect();
    let params = params.join(";");
    for p in &r.poses {
        let eta = p.solution.eta().map_or(String::new(), |e| format!("{e}"));
        let modes: Vec<String> = p
            .solution
            .modes
            .iter()
            .filter(|m| m.mode != ModeKind::Sticking)
            .map(|m| format!("{}={}", m.name, m.mode.as_str()))
            .collect();
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{:.1},{},{}",
            r.id,
            r.task,
            params,
            p.index,
            p.s,
            eta,
            p.solution.status().as_str(),
            p.solution.solve_us,
            modes.join(";"),
            p.timing.map_or_else(|| ",,".to_string(), |t| format!("{},{},{}", t.t_s, t.s_dot, t.s_ddot))
        );
    }
}

/// The whole file of these cases.
#[must_use]
pub fn eta_csv(results: &[CaseResult]) -> String {
    let mut out = String::from(ETA_CSV_HEADER);
    for r in results {
        case_rows(r, &mut out);
    }
    out
}

/// One row read back: the case id and pose index it belongs to.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EtaRow {
    /// The case's id.
    pub case: String,
    /// The pose's index.
    pub index: usize,
    /// The pose's status.
    pub status: StatusKind,
}

/// Reads an `eta.csv`: checks its header, then `row(line, parsed)` for each
/// row. A row that does not parse (a file cut short mid-row, say) is bad
/// input naming the file and the row.
pub fn read_rows(path: &Path, mut row: impl FnMut(&str, EtaRow) -> Result<(), OutputError>) -> Result<(), OutputError> {
    let file = std::fs::File::open(path).map_err(grasp_io::reading(path))?;
    let mut lines = BufReader::new(file).lines();
    let header = ETA_CSV_HEADER.trim_end();
    let damaged = |what: String| OutputError::bad(format!("{}: damaged ({what}): run the shard again", path.display()));
    match lines.next() {
        Some(Ok(h)) if h == header => {}
        Some(Ok(h)) => return Err(OutputError::bad(format!("{}: its header {h:?} is not {header:?}", path.display()))),
        Some(Err(e)) => return Err(damaged(e.to_string())),
        None => return Err(damaged("empty".into())),
    }
    for (k, line) in lines.enumerate() {
        let line = line.map_err(|e| damaged(e.to_string()))?;
        let parsed = parse_row(&line).ok_or_else(|| damaged(format!("row {} is not a whole row: {line:?}", k + 2)))?;
        row(&line, parsed)?;
    }
    Ok(())
}

/// A row has 12 columns: the case id and task hold no commas (a case id's
/// commas are written `,` only between parameters... see `case_rows`): split
/// from the right, where the fixed columns are.
fn parse_row(line: &str) -> Option<EtaRow> {
    let fields: Vec<&str> = line.rsplitn(10, ',').collect();
    if fields.len() != 10 {
        return None;
    }
    // fields (reversed): s_ddot, s_dot, t_s, modes, solve_us, status, eta, s, index, "case,task,params"
    let [s_ddot, s_dot, t_s, _modes, solve_us, status, eta, s, index, head] = fields[..] else { return None };
    let float = |v: &str| v.parse::<f64>().ok();
    let status = StatusKind::from_name(status)?;
    if !eta.is_empty() {
        float(eta)?;
    }
    if eta.is_empty() == (status == StatusKind::Optimal) {
        return None;
    }
    float(s)?;
    float(solve_us)?;
    for v in [t_s, s_dot, s_ddot] {
        if !v.is_empty() {
            float(v)?;
        }
    }
    let (case_task, _params) = head.rsplit_once(',')?;
    let (case, _task) = case_task.rsplit_once(',')?;
    Some(EtaRow { case: case.to_string(), index: index.parse().ok()?, status })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_parse_only_whole() {
        let row = parse_row("x_c=0.05/turn,turn,x_c=0.05,3,0.05235987755982988,1.2,optimal,12.0,,,,").unwrap();
        assert_eq!(row, EtaRow { case: "x_c=0.05/turn".into(), index: 3, status: StatusKind::Optimal });
        assert!(parse_row("a=1,b=2/t,t,a=1;b=2,0,0,,infeasible,3.0,,0.1,0.2,0.3").is_some());
        for bad in [
            "x/turn,turn,,3,0.05,1.2,optimal,12.0,,,",
            "x/turn,turn,,3,0.05,1.2,opt",
            "x/turn,turn,,3,0.05,,optimal,1.0,,,,",
        ] {
            assert!(parse_row(bad).is_none(), "{bad}");
        }
    }
}
