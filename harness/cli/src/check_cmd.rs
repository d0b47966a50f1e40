//! `harness check [SCENARIO | DIR]... [--bless] [--strict] [--junit FILE] [--summary FILE]`:
//! runs each scenario headless (metric and simulation, no recorders, no
//! plots) and compares the `eta` curves, statuses, global metrics and
//! simulation verdicts with the golden baselines (see [`crate::golden`]).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use grasp_scene::Scenario;

use crate::golden::{compare, describe_changes, golden_path, Difference, Golden, Tolerance};
use crate::{exit, run_cmd, BadInput};

/// Options of `harness check`.
pub struct CheckOptions {
    /// Scenario files or directories (empty: `scenarios/`).
    pub inputs: Vec<PathBuf>,
    /// Write or update the goldens instead of comparing.
    pub bless: bool,
    /// A scenario without a golden fails the check.
    pub strict: bool,
    /// Write JUnit XML here.
    pub junit: Option<PathBuf>,
    /// Write a Markdown summary here.
    pub summary: Option<PathBuf>,
}

/// What happened to one case.
#[derive(Clone, Debug)]
enum CaseOutcome {
    Passed,
    Failed(Vec<Difference>),
    NoGolden,
}

struct ScenarioReport {
    name: String,
    golden: PathBuf,
    tolerance: Tolerance,
    cases: Vec<(String, CaseOutcome)>,
    seconds: f64,
}

/// `harness check`.
pub fn run(opts: &CheckOptions) -> anyhow::Result<u8> {
    let files = run_cmd::scenario_files(&opts.inputs)?;
    let scenarios: Vec<(PathBuf, Scenario)> = files
        .iter()
        .map(|f| Scenario::load(f).map(|s| (f.clone(), s)).map_err(run_cmd::bad))
        .collect::<Result<_, _>>()?;
    let mut reports = Vec::new();
    let mut sim_failed = false;
    for (file, scenario) in &scenarios {
        let start = Instant::now();
        let evaluated = run_cmd::evaluate_scenario(scenario, false)?;
        sim_failed |= evaluated.fails_run;
        let path = golden_path(file, &scenario.name);
        let old = if path.exists() {
            let text = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
            Some(Golden::parse(&text, &path.display().to_string()).map_err(BadInput)?)
        } else {
            None
        };
        let tolerance = old.as_ref().map_or_else(Tolerance::default, |g| g.tolerance);
        let new = Golden::from_results(&evaluated.results_json, tolerance)?;
        let cases = if opts.bless {
            let changes = describe_changes(old.as_ref(), &new);
            write_golden(&path, &new.to_text())?;
            if changes.is_empty() {
                println!("{}: golden unchanged ({})", scenario.name, path.display());
            } else {
                println!("{}: wrote {} ({} changes)", scenario.name, path.display(), changes.len());
                for c in &changes {
                    println!("  {c}");
                }
            }
            new.cases.iter().map(|c| (c.id.clone(), CaseOutcome::Passed)).collect()
        } else if let Some(old) = &old {
            let diffs = compare(old, &new);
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
        } else {
            new.cases.iter().map(|c| (c.id.clone(), CaseOutcome::NoGolden)).collect()
        };
        reports.push(ScenarioReport {
            name: scenario.name.clone(),
            golden: path,
            tolerance,
            cases,
            seconds: start.elapsed().as_secs_f64(),
        });
    }
    print_report(&reports, opts);
    if let Some(path) = &opts.junit {
        write_golden(path, &junit(&reports, opts.strict)).with_context(|| format!("writing {}", path.display()))?;
    }
    if let Some(path) = &opts.summary {
        write_golden(path, &markdown(&reports, opts.strict)).with_context(|| format!("writing {}", path.display()))?;
    }
    let regressed = reports.iter().flat_map(|r| &r.cases).any(|(_, o)| matches!(o, CaseOutcome::Failed(_)));
    let missing = reports.iter().flat_map(|r| &r.cases).any(|(_, o)| matches!(o, CaseOutcome::NoGolden));
    Ok(if regressed || sim_failed || (missing && opts.strict) { exit::CHECK_FAILED } else { exit::OK })
}

/// Writes a file atomically (temporary name, then rename).
fn write_golden(path: &Path, text: &str) -> anyhow::Result<()> {
    if let Some(dir) = path.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
    }
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("renaming to {}", path.display()))?;
    Ok(())
}

fn print_report(reports: &[ScenarioReport], opts: &CheckOptions) {
    let mut diffs: Vec<(&str, &Difference)> = Vec::new();
    println!(
        "{:<18} {:>6} {:>7} {:>7} {:>9}  tolerance (|new - old| <=)",
        "scenario", "cases", "passed", "failed", "time"
    );
    for r in reports {
        let passed = r.cases.iter().filter(|(_, o)| matches!(o, CaseOutcome::Passed)).count();
        let failed = r.cases.iter().filter(|(_, o)| matches!(o, CaseOutcome::Failed(_))).count();
        let missing = r.cases.iter().any(|(_, o)| matches!(o, CaseOutcome::NoGolden));
        let tol = format!("{:e} + {:e} |old|", r.tolerance.eta_abs, r.tolerance.eta_rel);
        println!(
            "{:<18} {:>6} {:>7} {:>7} {:>8.2}s  {}{}",
            r.name,
            r.cases.len(),
            passed,
            failed,
            r.seconds,
            tol,
            if missing { "  NO GOLDEN (harness check --bless writes one)" } else { "" }
        );
        for (_, o) in &r.cases {
            if let CaseOutcome::Failed(d) = o {
                diffs.extend(d.iter().map(|d| (r.name.as_str(), d)));
            }
        }
    }
    if !diffs.is_empty() {
        println!();
        println!("REGRESSIONS");
        println!(
            "{:<16} {:<22} {:<26} {:>22} {:>22} {:>12}",
            "scenario", "case", "where", "golden", "now", "tolerance"
        );
        for (s, d) in diffs {
            println!("{:<16} {:<22} {:<26} {:>22} {:>22} {:>12}", s, d.case, d.place, d.old, d.new, d.tolerance);
        }
    }
    if opts.bless {
        println!("\nblessed: goldens written under each scenario's golden/ directory");
    }
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;").replace('\'', "&apos;")
}

fn junit(reports: &[ScenarioReport], strict: bool) -> String {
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

fn markdown(reports: &[ScenarioReport], strict: bool) -> String {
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
