//! Golden baselines for `harness check`: one small line-oriented text file per
//! scenario, `<scenario dir>/golden/<name>.golden`, so that a diff of it in
//! review shows exactly which pose changed. Only `harness check --bless`
//! writes them.
//!
//! ```text
//! # harness golden baseline for scenario door_handle
//! tolerance eta_abs 1e-6 eta_rel 1e-6
//! case "x_c=0.05/turn" status optimal eta 0.4516814692 argmin 60 sim passed
//! pose 0 s 0 optimal 1.08
//! pose 1 s 0.0174532925 optimal 1.0695280245
//! ```

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use grasp_metric::StatusKind;

use crate::error::PipelineError;
use crate::report::ScenarioReport;
use crate::simulate::CaseSimStatus;

/// Comparison tolerances, stated in the golden file and printed by `check`:
/// a value passes when `|new - old| <= eta_abs + eta_rel * |old|`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    /// Absolute part (N or N·m).
    pub eta_abs: f64,
    /// Relative part.
    pub eta_rel: f64,
}

impl Default for Tolerance {
    fn default() -> Self {
        Self { eta_abs: 1e-6, eta_rel: 1e-6 }
    }
}

impl Tolerance {
    fn allows(&self, old: f64, new: f64) -> bool {
        (new - old).abs() <= self.eta_abs + self.eta_rel * old.abs()
    }

    /// The bound for a given old value.
    pub fn bound(&self, old: f64) -> f64 {
        self.eta_abs + self.eta_rel * old.abs()
    }
}

/// One pose of a golden case.
#[derive(Clone, Debug, PartialEq)]
pub struct GoldenPose {
    /// Pose index.
    pub index: usize,
    /// Motion coordinate (SI).
    pub s: f64,
    /// Metric status.
    pub status: StatusKind,
    /// `eta` when optimal.
    pub eta: Option<f64>,
}

/// One case of a golden file.
#[derive(Clone, Debug, PartialEq)]
pub struct GoldenCase {
    /// Case id (`x_c=0.05/turn`).
    pub id: String,
    /// Global status.
    pub status: StatusKind,
    /// Global `eta*`.
    pub eta: Option<f64>,
    /// Pose of the minimum.
    pub argmin: Option<usize>,
    /// Simulation status.
    pub sim: CaseSimStatus,
    /// Every pose.
    pub poses: Vec<GoldenPose>,
}

/// A scenario's golden file.
#[derive(Clone, Debug, PartialEq)]
pub struct Golden {
    /// Scenario name.
    pub scenario: String,
    /// Tolerances.
    pub tolerance: Tolerance,
    /// Cases in results order.
    pub cases: Vec<GoldenCase>,
}

/// Where the golden file of a scenario file lives.
pub fn golden_path(scenario_file: &Path, name: &str) -> PathBuf {
    scenario_file.parent().unwrap_or(Path::new(".")).join("golden").join(format!("{name}.golden"))
}

/// Ten significant digits, trailing zeros trimmed: readable and diff-stable.
fn num(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let digits = (9 - v.abs().log10().floor() as i32).clamp(0, 15) as usize;
    let s = format!("{v:.digits$}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

impl Golden {
    /// The golden of a run's report, keeping the given tolerance.
    #[must_use]
    pub fn from_report(report: &ScenarioReport, tolerance: Tolerance) -> Self {
        let cases = report
            .cases
            .iter()
            .map(|c| GoldenCase {
                id: c.id.clone(),
                status: c.global.status,
                eta: c.global.eta,
                argmin: c.global.argmin,
                sim: c.simulation.status,
                poses: c
                    .poses
                    .iter()
                    .map(|p| GoldenPose { index: p.index, s: p.s, status: p.status, eta: p.eta })
                    .collect(),
            })
            .collect();
        Self { scenario: report.scenario.clone(), tolerance, cases }
    }

    /// Reads the golden file at `path`; `None` when there is none.
    pub fn load(path: &Path) -> Result<Option<Self>, PipelineError> {
        match std::fs::read_to_string(path) {
            Ok(text) => Self::parse(&text, path).map(Some),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(source) => Err(PipelineError::Io { path: path.to_path_buf(), source }),
        }
    }

    /// The file text.
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "# harness golden baseline for scenario {}", self.scenario);
        let _ = writeln!(
            out,
            "# Written by `harness check --bless`; nothing else writes it. Edit only the tolerance line."
        );
        let _ = writeln!(
            out,
            "# case: global status, eta* and its pose, simulation verdict; pose: index, s (SI), status, eta"
        );
        let _ = writeln!(out, "tolerance eta_abs {:e} eta_rel {:e}", self.tolerance.eta_abs, self.tolerance.eta_rel);
        for c in &self.cases {
            let eta = c.eta.map_or("none".to_string(), num);
            let argmin = c.argmin.map_or("none".to_string(), |a| a.to_string());
            let id = serde_json::Value::String(c.id.clone()).to_string();
            let _ = writeln!(out, "case {id} status {} eta {eta} argmin {argmin} sim {}", c.status, c.sim);
            for p in &c.poses {
                let eta = p.eta.map_or("none".to_string(), num);
                let _ = writeln!(out, "pose {} s {} {} {eta}", p.index, num(p.s), p.status);
            }
        }
        out
    }

    /// Parses a golden file; `file` names it in errors. Every line must be
    /// valid: a malformed golden is an error naming its line, never a default.
    pub fn parse(text: &str, file: &Path) -> Result<Self, PipelineError> {
        let mut g = Golden { scenario: String::new(), tolerance: Tolerance::default(), cases: Vec::new() };
        for (n, line) in text.lines().enumerate() {
            let fail = |message: String| PipelineError::Golden { file: file.to_path_buf(), line: n + 1, message };
            let line = line.trim();
            if let Some(rest) = line.strip_prefix("# harness golden baseline for scenario ") {
                g.scenario = rest.trim().to_string();
                continue;
            }
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let opt_f64 = |s: &str| -> Result<Option<f64>, PipelineError> {
                if s == "none" {
                    Ok(None)
                } else {
                    match s.parse::<f64>() {
                        Ok(v) if v.is_finite() => Ok(Some(v)),
                        _ => Err(fail(format!("not a finite number or `none`: {s:?}"))),
                    }
                }
            };
            let status = |s: &str| {
                StatusKind::from_name(s).ok_or_else(|| {
                    fail(format!("unknown status {s:?}; valid: optimal, infeasible, unbounded, solver_failure"))
                })
            };
            if let Some(rest) = line.strip_prefix("tolerance ") {
                let w: Vec<&str> = rest.split_whitespace().collect();
                let ["eta_abs", a, "eta_rel", r] = w.as_slice() else {
                    return Err(fail("expected `tolerance eta_abs A eta_rel R`".into()));
                };
                match (a.parse::<f64>(), r.parse::<f64>()) {
                    (Ok(a), Ok(r)) if a >= 0.0 && r >= 0.0 && a.is_finite() && r.is_finite() => {
                        g.tolerance = Tolerance { eta_abs: a, eta_rel: r }
                    }
                    _ => return Err(fail("tolerance values must be finite numbers >= 0".into())),
                }
            } else if let Some(rest) = line.strip_prefix("case ") {
                let end = rest
                    .strip_prefix('"')
                    .and_then(|r| r.find('"'))
                    .map(|i| i + 2)
                    .ok_or_else(|| fail("the case id must be quoted: `case \"ID\" ...`".into()))?;
                let id: String = serde_json::from_str(&rest[..end]).map_err(|e| fail(format!("case id: {e}")))?;
                let w: Vec<&str> = rest[end..].split_whitespace().collect();
                let ["status", st, "eta", eta, "argmin", argmin, "sim", sim] = w.as_slice() else {
                    return Err(fail("expected `case \"ID\" status S eta E argmin K sim V`".into()));
                };
                let argmin = if *argmin == "none" {
                    None
                } else {
                    Some(argmin.parse().map_err(|_| fail(format!("argmin: not a pose index or `none`: {argmin:?}")))?)
                };
                let sim = CaseSimStatus::from_name(sim).ok_or_else(|| {
                    fail(format!("unknown simulation status {sim:?}; valid: passed, failed, model_disagrees, not_run"))
                })?;
                g.cases.push(GoldenCase {
                    id,
                    status: status(st)?,
                    eta: opt_f64(eta)?,
                    argmin,
                    sim,
                    poses: Vec::new(),
                });
            } else if let Some(rest) = line.strip_prefix("pose ") {
                let w: Vec<&str> = rest.split_whitespace().collect();
                let [index, "s", s, st, eta] = w.as_slice() else {
                    return Err(fail("expected `pose K s S STATUS ETA`".into()));
                };
                let pose = GoldenPose {
                    index: index.parse().map_err(|_| fail(format!("pose index: {index:?}")))?,
                    s: opt_f64(s)?.ok_or_else(|| fail("s must be a number".into()))?,
                    status: status(st)?,
                    eta: opt_f64(eta)?,
                };
                g.cases.last_mut().ok_or_else(|| fail("a pose line before any case line".into()))?.poses.push(pose);
            } else {
                return Err(fail(format!("unrecognised line {line:?}; lines are `tolerance`, `case` or `pose`")));
            }
        }
        Ok(g)
    }
}

/// One difference between a golden and a new run.
#[derive(Clone, Debug, PartialEq)]
pub struct Difference {
    /// Case id.
    pub case: String,
    /// Where: `global`, `pose 12`, `simulation`, `case`.
    pub place: String,
    /// What was recorded.
    pub old: String,
    /// What the run gave.
    pub new: String,
    /// The tolerance that was exceeded (or `exact`).
    pub tolerance: String,
}

fn show(v: Option<f64>, status: StatusKind) -> String {
    match v {
        Some(x) => format!("{} ({status})", num(x)),
        None => status.to_string(),
    }
}

/// Every difference beyond tolerance between `old` and `new`.
pub fn compare(old: &Golden, new: &Golden) -> Vec<Difference> {
    let tol = old.tolerance;
    let mut diffs = Vec::new();
    let mut push = |case: &str, place: String, o: String, n: String, t: String| {
        diffs.push(Difference { case: case.to_string(), place, old: o, new: n, tolerance: t })
    };
    let tol_text = |o: Option<f64>| o.map_or("exact".to_string(), |v| format!("±{:.1e}", tol.bound(v)));
    for oc in &old.cases {
        let Some(nc) = new.cases.iter().find(|c| c.id == oc.id) else {
            push(&oc.id, "case".into(), "present".into(), "missing from the run".into(), "exact".into());
            continue;
        };
        let values_differ = |o: Option<f64>, n: Option<f64>| match (o, n) {
            (Some(a), Some(b)) => !tol.allows(a, b),
            (None, None) => false,
            _ => true,
        };
        if oc.status != nc.status || values_differ(oc.eta, nc.eta) {
            push(&oc.id, "global".into(), show(oc.eta, oc.status), show(nc.eta, nc.status), tol_text(oc.eta));
        } else if oc.argmin != nc.argmin {
            // A different argmin is a regression unless the two poses tie within tolerance.
            let eta_at = |c: &GoldenCase, k: Option<usize>| k.and_then(|k| c.poses.get(k)).and_then(|p| p.eta);
            if values_differ(eta_at(nc, oc.argmin), eta_at(nc, nc.argmin)) {
                push(
                    &oc.id,
                    "global argmin".into(),
                    format!("{:?}", oc.argmin),
                    format!("{:?}", nc.argmin),
                    "exact".into(),
                );
            }
        }
        if oc.sim != nc.sim {
            push(&oc.id, "simulation".into(), oc.sim.to_string(), nc.sim.to_string(), "exact".into());
        }
        if oc.poses.len() != nc.poses.len() {
            push(
                &oc.id,
                "poses".into(),
                format!("{} poses", oc.poses.len()),
                format!("{} poses", nc.poses.len()),
                "exact".into(),
            );
        }
        for (op, np) in oc.poses.iter().zip(&nc.poses) {
            if op.status != np.status || values_differ(op.eta, np.eta) {
                push(
                    &oc.id,
                    format!("pose {} (s = {})", op.index, num(op.s)),
                    show(op.eta, op.status),
                    show(np.eta, np.status),
                    tol_text(op.eta),
                );
            }
        }
    }
    for nc in &new.cases {
        if !old.cases.iter().any(|c| c.id == nc.id) {
            push(&nc.id, "case".into(), "not in the golden".into(), "new in the run".into(), "exact".into());
        }
    }
    diffs
}

/// What changed between two goldens, for `--bless` to print (one line each).
pub fn describe_changes(old: Option<&Golden>, new: &Golden) -> Vec<String> {
    let Some(old) = old else { return vec![format!("new golden with {} cases", new.cases.len())] };
    let exact = Golden { tolerance: Tolerance { eta_abs: 0.0, eta_rel: 0.0 }, ..old.clone() };
    compare(&exact, new).iter().map(|d| format!("{} {}: {} -> {}", d.case, d.place, d.old, d.new)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Golden {
        Golden {
            scenario: "door".into(),
            tolerance: Tolerance::default(),
            cases: vec![GoldenCase {
                id: "x_c=0.05/turn".into(),
                status: StatusKind::Optimal,
                eta: Some(0.4516814692820414),
                argmin: Some(1),
                sim: CaseSimStatus::Passed,
                poses: vec![
                    GoldenPose { index: 0, s: 0.0, status: StatusKind::Optimal, eta: Some(1.08) },
                    GoldenPose { index: 1, s: 0.017453292519943295, status: StatusKind::Infeasible, eta: None },
                ],
            }],
        }
    }

    #[test]
    fn text_round_trips_within_ten_digits() {
        let g = sample();
        let back = Golden::parse(&g.to_text(), Path::new("g")).unwrap();
        assert_eq!(back.cases[0].poses[1], g.cases[0].poses[1].clone_with_s(0.01745329252));
        assert!((back.cases[0].eta.unwrap() - g.cases[0].eta.unwrap()).abs() < 1e-9);
        assert!(compare(&g, &back).is_empty());
    }

    #[test]
    fn changes_beyond_tolerance_are_reported_with_their_pose() {
        let old = sample();
        let mut new = sample();
        new.cases[0].poses[0].eta = Some(1.0801);
        let d = compare(&old, &new);
        assert_eq!(d.len(), 1);
        assert_eq!(d[0].place, "pose 0 (s = 0)");
        new.cases[0].poses[0].eta = Some(1.08 + 1e-7);
        assert!(compare(&old, &new).is_empty(), "within tolerance");
        new.cases[0].sim = CaseSimStatus::Failed;
        assert_eq!(compare(&old, &new)[0].place, "simulation");
    }

    #[test]
    fn malformed_lines_name_the_line() {
        let e = Golden::parse("tolerance eta_abs x eta_rel 1\n", Path::new("g.golden")).unwrap_err().to_string();
        assert!(e.starts_with("g.golden:1"), "{e}");
    }

    /// A golden that is malformed is an error naming the line, never a default
    /// (unknown statuses once read as "unknown" and compared as strings).
    #[test]
    fn unknown_statuses_and_numbers_in_a_golden_are_errors_naming_the_line() {
        let text = sample().to_text();
        for (from, to) in [
            (" status optimal ", " status optimus "),
            (" sim passed", " sim passd"),
            ("pose 0 s 0 optimal", "pose 0 s 0 optimul"),
            ("pose 0 s 0 optimal 1.08", "pose 0 s nan optimal 1.08"),
        ] {
            let bad = text.replacen(from, to, 1);
            assert_ne!(bad, text, "{from}");
            let line = bad.lines().position(|l| l.contains(to.trim())).unwrap() + 1;
            let e = Golden::parse(&bad, Path::new("g.golden")).unwrap_err().to_string();
            assert!(e.starts_with(&format!("g.golden:{line}: ")), "{e}");
        }
        let e = Golden::parse("pose 0 s 0 optimal 1\n", Path::new("g.golden")).unwrap_err().to_string();
        assert!(e.contains("before any case"), "{e}");
    }

    impl GoldenPose {
        fn clone_with_s(&self, s: f64) -> Self {
            Self { s, ..self.clone() }
        }
    }
}
