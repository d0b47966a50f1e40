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

use serde_json::Value;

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
    /// Metric status name.
    pub status: String,
    /// `eta` when optimal.
    pub eta: Option<f64>,
}

/// One case of a golden file.
#[derive(Clone, Debug, PartialEq)]
pub struct GoldenCase {
    /// Case id (`x_c=0.05/turn`).
    pub id: String,
    /// Global status.
    pub status: String,
    /// Global `eta*`.
    pub eta: Option<f64>,
    /// Pose of the minimum.
    pub argmin: Option<usize>,
    /// Simulation verdict status.
    pub sim: String,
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
    /// The golden of a run's `results.json`, keeping the given tolerance.
    pub fn from_results(results: &Value, tolerance: Tolerance) -> anyhow::Result<Self> {
        let scenario = results["scenario"].as_str().unwrap_or_default().to_string();
        let mut cases = Vec::new();
        for c in results["cases"].as_array().into_iter().flatten() {
            let poses = c["poses"]
                .as_array()
                .into_iter()
                .flatten()
                .map(|p| GoldenPose {
                    index: p["index"].as_u64().unwrap_or(0) as usize,
                    s: p["s"].as_f64().unwrap_or(f64::NAN),
                    status: p["status"].as_str().unwrap_or("unknown").to_string(),
                    eta: p["eta"].as_f64(),
                })
                .collect();
            cases.push(GoldenCase {
                id: c["id"].as_str().unwrap_or_default().to_string(),
                status: c["global"]["status"].as_str().unwrap_or("unknown").to_string(),
                eta: c["global"]["eta"].as_f64(),
                argmin: c["global"]["argmin"].as_u64().map(|v| v as usize),
                sim: c["simulation"]["status"].as_str().unwrap_or("not_run").to_string(),
                poses,
            });
        }
        Ok(Self { scenario, tolerance, cases })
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
            let id = serde_json::to_string(&c.id).expect("a string serialises");
            let _ = writeln!(out, "case {id} status {} eta {eta} argmin {argmin} sim {}", c.status, c.sim);
            for p in &c.poses {
                let eta = p.eta.map_or("none".to_string(), num);
                let _ = writeln!(out, "pose {} s {} {} {eta}", p.index, num(p.s), p.status);
            }
        }
        out
    }

    /// Parses a golden file; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> anyhow::Result<Self> {
        let mut g = Golden { scenario: String::new(), tolerance: Tolerance::default(), cases: Vec::new() };
        for (n, line) in text.lines().enumerate() {
            let at = || format!("{file}:{}", n + 1);
            let line = line.trim();
            if let Some(rest) = line.strip_prefix("# harness golden baseline for scenario ") {
                g.scenario = rest.trim().to_string();
                continue;
            }
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let opt_f64 = |s: &str| -> anyhow::Result<Option<f64>> {
                if s == "none" {
                    Ok(None)
                } else {
                    s.parse::<f64>().map(Some).map_err(|_| anyhow::anyhow!("{}: not a number: {s:?}", at()))
                }
            };
            if let Some(rest) = line.strip_prefix("tolerance ") {
                let w: Vec<&str> = rest.split_whitespace().collect();
                match w.as_slice() {
                    ["eta_abs", a, "eta_rel", r] => {
                        let (a, r) = (a.parse::<f64>(), r.parse::<f64>());
                        match (a, r) {
                            (Ok(a), Ok(r)) if a >= 0.0 && r >= 0.0 => {
                                g.tolerance = Tolerance { eta_abs: a, eta_rel: r }
                            }
                            _ => anyhow::bail!("{}: tolerance values must be numbers >= 0", at()),
                        }
                    }
                    _ => anyhow::bail!("{}: expected `tolerance eta_abs A eta_rel R`", at()),
                }
            } else if let Some(rest) = line.strip_prefix("case ") {
                let end =
                    rest[1..].find('"').map(|i| i + 2).ok_or_else(|| anyhow::anyhow!("{}: unquoted case id", at()))?;
                let id: String =
                    serde_json::from_str(&rest[..end]).map_err(|e| anyhow::anyhow!("{}: case id: {e}", at()))?;
                let w: Vec<&str> = rest[end..].split_whitespace().collect();
                let ["status", status, "eta", eta, "argmin", argmin, "sim", sim] = w.as_slice() else {
                    anyhow::bail!("{}: expected `case \"ID\" status S eta E argmin K sim V`", at());
                };
                let argmin = if *argmin == "none" {
                    None
                } else {
                    Some(argmin.parse().map_err(|_| anyhow::anyhow!("{}: argmin: {argmin:?}", at()))?)
                };
                g.cases.push(GoldenCase {
                    id,
                    status: status.to_string(),
                    eta: opt_f64(eta)?,
                    argmin,
                    sim: sim.to_string(),
                    poses: Vec::new(),
                });
            } else if let Some(rest) = line.strip_prefix("pose ") {
                let w: Vec<&str> = rest.split_whitespace().collect();
                let [index, "s", s, status, eta] = w.as_slice() else {
                    anyhow::bail!("{}: expected `pose K s S STATUS ETA`", at());
                };
                let case = g.cases.last_mut().ok_or_else(|| anyhow::anyhow!("{}: pose before any case", at()))?;
                case.poses.push(GoldenPose {
                    index: index.parse().map_err(|_| anyhow::anyhow!("{}: pose index {index:?}", at()))?,
                    s: s.parse().map_err(|_| anyhow::anyhow!("{}: s {s:?}", at()))?,
                    status: status.to_string(),
                    eta: opt_f64(eta)?,
                });
            } else {
                anyhow::bail!("{}: unrecognised line {line:?}", at());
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

fn show(v: Option<f64>, status: &str) -> String {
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
            push(&oc.id, "global".into(), show(oc.eta, &oc.status), show(nc.eta, &nc.status), tol_text(oc.eta));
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
            push(&oc.id, "simulation".into(), oc.sim.clone(), nc.sim.clone(), "exact".into());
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
                    show(op.eta, &op.status),
                    show(np.eta, &np.status),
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
                status: "optimal".into(),
                eta: Some(0.4516814692820414),
                argmin: Some(1),
                sim: "passed".into(),
                poses: vec![
                    GoldenPose { index: 0, s: 0.0, status: "optimal".into(), eta: Some(1.08) },
                    GoldenPose { index: 1, s: 0.017453292519943295, status: "infeasible".into(), eta: None },
                ],
            }],
        }
    }

    #[test]
    fn text_round_trips_within_ten_digits() {
        let g = sample();
        let back = Golden::parse(&g.to_text(), "g").unwrap();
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
        new.cases[0].sim = "failed".into();
        assert_eq!(compare(&old, &new)[0].place, "simulation");
    }

    #[test]
    fn malformed_lines_name_the_line() {
        let e = Golden::parse("tolerance eta_abs x eta_rel 1\n", "g.golden").unwrap_err().to_string();
        assert!(e.starts_with("g.golden:1"), "{e}");
    }

    impl GoldenPose {
        fn clone_with_s(&self, s: f64) -> Self {
            Self { s, ..self.clone() }
        }
    }
}
