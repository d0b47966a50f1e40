//! `harness check` as a library: a run's report compared with the scenario's
//! golden baseline ([`crate::golden`]), per case, and the JUnit XML and
//! Markdown summaries of a set of scenarios.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::error::PipelineError;
use crate::golden::{compare, describe_changes, golden_path, Difference, Golden, Tolerance};
use crate::report::ScenarioReport;

/// What happened to one case.
#[derive(Clone, Debug, PartialEq)]
pub enum CaseOutcome {
    /// Equal to the golden within its tolerance (or just blessed).
    Passed,
    /// Every difference beyond tolerance.
    Failed(Vec<Difference>),
    /// The scenario has no golden.
    NoGolden,
}

/// One scenario's comparison with its golden.
#[derive(Clone, Debug)]
pub struct ScenarioCheck {
    /// The scenario's name.
    pub name: String,
    /// Where its golden lives.
    pub golden: PathBuf,
    /// The tolerance applied.
    pub tolerance: Tolerance,
    /// Per case id, its outcome.
    pub cases: Vec<(String, CaseOutcome)>,
    /// Wall time of the scenario's evaluation, s.
    pub seconds: f64,
}

impl ScenarioCheck {
    /// True when some case differs from the golden beyond tolerance.
    #[must_use]
    pub fn regressed(&self) -> bool {
        self.cases.iter().any(|(_, o)| matches!(o, CaseOutcome::Failed(_)))
    }

    /// True when the scenario has no golden.
    #[must_use]
    pub fn missing_golden(&self) -> bool {
        self.cases.iter().any(|(_, o)| matches!(o, CaseOutcome::NoGolden))
    }
}

/// Compares a scenario's report with the golden beside its file.
pub fn check_scenario(
    scenario_file: &Path,
    report: &ScenarioReport,
    seconds: f64,
) -> Result<ScenarioCheck, PipelineError> {
    check_scenario_cases(scenario_file, report, seconds, |_| true)
}

/// [`check_scenario`] against the golden's cases whose id `keep` accepts
/// only (`harness check --shard I/N`: the shard's cases, and on shard 0 the
/// golden's cases that the scenario no longer has).
pub fn check_scenario_cases(
    scenario_file: &Path,
    report: &ScenarioReport,
    seconds: f64,
    keep: impl Fn(&str) -> bool,
) -> Result<ScenarioCheck, PipelineError> {
    let path = golden_path(scenario_file, &report.scenario);
    let mut old = Golden::load(&path)?;
    if let Some(g) = &mut old {
        g.cases.retain(|c| keep(&c.id));
    }
    let tolerance = old.as_ref().map_or_else(Tolerance::default, |g| g.tolerance);
    let new = Golden::from_report(report, tolerance);
    let cases = match &old {
        Some(old) => {
            let mut diffs = compare(old, &new);
            // a simulation status that changed says which check decides it, and why
            for d in diffs.iter_mut().filter(|d| d.place == "simulation") {
                let why = report.cases.iter().find(|c| c.id == d.case).and_then(|c| c.simulation.deciding_non_pass());
                if let Some(why) = why {
                    d.new = format!("{} ({why})", d.new);
                }
            }
            let mut ids: Vec<String> = new.cases.iter().map(|c| c.id.clone()).collect();
            for d in &diffs {
                if !ids.contains(&d.case) {
                    ids.push(d.case.clone());
                }
            }
            ids.into_iter()
                .map(|id| {
                    let mine: Vec<Difference> = diffs.iter().filter(|d| d.case == id).cloned().collect();
                    let outcome = if mine.is_empty() { CaseOutcome::Passed } else { CaseOutcome::Failed(mine) };
                    (id, outcome)
                })
                .collect()
        }
        None => new.cases.iter().map(|c| (c.id.clone(), CaseOutcome::NoGolden)).collect(),
    };
    Ok(ScenarioCheck { name: report.scenario.clone(), golden: path, tolerance, cases, seconds })
}

/// A new golden for a scenario (`harness check --bless`): its path, its
/// text, and what changed from the one there (one line each).
pub struct Blessing {
    /// Where the golden goes.
    pub path: PathBuf,
    /// The file's text.
    pub text: String,
    /// What changed, one line each (empty: unchanged).
    pub changes: Vec<String>,
    /// The scenario's cases, all passed.
    pub check: ScenarioCheck,
}

/// The golden of a scenario's report, keeping the old golden's tolerance.
pub fn bless_scenario(scenario_file: &Path, report: &ScenarioReport, seconds: f64) -> Result<Blessing, PipelineError> {
    let path = golden_path(scenario_file, &report.scenario);
    let old = Golden::load(&path)?;
    let tolerance = old.as_ref().map_or_else(Tolerance::default, |g| g.tolerance);
    let new = Golden::from_report(report, tolerance);
    let changes = describe_changes(old.as_ref(), &new);
    let check = ScenarioCheck {
        name: report.scenario.clone(),
        golden: path.clone(),
        tolerance,
        cases: new.cases.iter().map(|c| (c.id.clone(), CaseOutcome::Passed)).collect(),
        seconds,
    };
    Ok(Blessing { path, text: new.to_text(), changes, check })
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;").replace('\'', "&apos;")
}

/// JUnit XML: one test suite per scenario, one test case per case (a case
/// without a golden is skipped, or failed under `strict`).
#[must_use]
pub fn junit(reports: &[ScenarioCheck], strict: bool) -> String {
    let total: usize = reports.iter().map(|r| r.cases.len()).sum();
    let failing =
        |o: &CaseOutcome| matches!(o, CaseOutcome::Failed(_)) || (strict && matches!(o, CaseOutcome::NoGolden));
    let failures = reports.iter().flat_map(|r| &r.cases).filter(|(_, o)| failing(o)).count();
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(x, "<testsuites name=\"harness check\" tests=\"{total}\" failures=\"{failures}\">");
    for r in reports {
        let f = r.cases.iter().filter(|(_, o)| failing(o)).count();
        let skipped = r.cases.iter().filter(|(_, o)| !strict && matches!(o, CaseOutcome::NoGolden)).count();
        let _ = writeln!(
            x,
            "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{f}\" skipped=\"{skipped}\" time=\"{:.3}\">",
            xml_escape(&r.name),
            r.cases.len(),
            r.seconds
        );
        for (id, o) in &r.cases {
            let head = format!("    <testcase classname=\"{}\" name=\"{}\"", xml_escape(&r.name), xml_escape(id));
            match o {
                CaseOutcome::Passed => {
                    let _ = writeln!(x, "{head}/>");
                }
                CaseOutcome::NoGolden if !strict => {
                    let _ = writeln!(
                        x,
                        "{head}><skipped message=\"no golden at {}\"/></testcase>",
                        xml_escape(&r.golden.display().to_string())
                    );
                }
                CaseOutcome::NoGolden => {
                    let _ = writeln!(
                        x,
                        "{head}><failure message=\"no golden at {}\"/></testcase>",
                        xml_escape(&r.golden.display().to_string())
                    );
                }
                CaseOutcome::Failed(diffs) => {
                    let body: Vec<String> = diffs
                        .iter()
                        .map(|d| format!("{}: golden {} now {} (tolerance {})", d.place, d.old, d.new, d.tolerance))
                        .collect();
                    let _ = writeln!(
                        x,
                        "{head}><failure message=\"{} differences beyond tolerance\">{}</failure></testcase>",
                        diffs.len(),
                        xml_escape(&body.join("\n"))
                    );
                }
            }
        }
        x.push_str("  </testsuite>\n");
    }
    x.push_str("</testsuites>\n");
    x
}

/// A Markdown summary: the verdict, a table per scenario and every regression.
#[must_use]
pub fn markdown(reports: &[ScenarioCheck], strict: bool) -> String {
    let total: usize = reports.iter().map(|r| r.cases.len()).sum();
    let count =
        |pred: &dyn Fn(&CaseOutcome) -> bool| reports.iter().flat_map(|r| &r.cases).filter(|(_, o)| pred(o)).count();
    let failed = count(&|o| matches!(o, CaseOutcome::Failed(_)) || (strict && matches!(o, CaseOutcome::NoGolden)));
    let no_golden = count(&|o| matches!(o, CaseOutcome::NoGolden));
    let mut m = String::from("# harness check\n\n");
    let verdict = if failed == 0 { "PASS" } else { "FAIL" };
    let _ = writeln!(
        m,
        "**{verdict}**: {total} cases, {} passed, {failed} failed, {no_golden} without a golden.\n",
        total - failed - if strict { 0 } else { no_golden }
    );
    m.push_str("| scenario | cases | passed | failed | tolerance |\n| --- | ---: | ---: | ---: | --- |\n");
    for r in reports {
        let p = r.cases.iter().filter(|(_, o)| matches!(o, CaseOutcome::Passed)).count();
        let f = r.cases.iter().filter(|(_, o)| matches!(o, CaseOutcome::Failed(_))).count();
        let _ = writeln!(
            m,
            "| {} | {} | {p} | {f} | {:e} + {:e} \\|old\\| |",
            r.name,
            r.cases.len(),
            r.tolerance.eta_abs,
            r.tolerance.eta_rel
        );
    }
    let diffs: Vec<(&str, &Difference)> = reports
        .iter()
        .flat_map(|r| r.cases.iter().map(move |(_, o)| (r.name.as_str(), o)))
        .filter_map(|(s, o)| if let CaseOutcome::Failed(d) = o { Some(d.iter().map(move |d| (s, d))) } else { None })
        .flatten()
        .collect();
    if !diffs.is_empty() {
        m.push_str("\n## Regressions\n\n| scenario | case | where | golden | now | tolerance |\n| --- | --- | --- | ---: | ---: | ---: |\n");
        for (s, d) in diffs {
            let _ = writeln!(m, "| {s} | {} | {} | {} | {} | {} |", d.case, d.place, d.old, d.new, d.tolerance);
        }
    }
    m
}
