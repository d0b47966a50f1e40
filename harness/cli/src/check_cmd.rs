//! `harness check [SCENARIO | DIR]... [--bless] [--strict] [--junit FILE] [--summary FILE]`:
//! runs each scenario headless (metric and simulation, no recorders, no
//! plots) and compares the `eta` curves, statuses, global metrics and
//! simulation verdicts with the golden baselines (grasp-pipeline's `check`
//! and `golden` modules).

use std::time::Instant;

use grasp_io::outln;
use grasp_pipeline::check::{
    bless_scenario, check_scenario, check_scenario_cases, junit, markdown, CaseOutcome, ScenarioCheck,
};
use grasp_pipeline::golden::Difference;
use grasp_pipeline::{evaluate_scenario_cases_with, load_scenarios, EvaluateOptions, RecordingReport};

use crate::args::CheckArgs;
use crate::{bad, exit};

/// `harness check`.
pub fn run(opts: &CheckArgs) -> anyhow::Result<u8> {
    if opts.bless && opts.shard.shard.is_some() {
        return Err(bad("--bless with --shard would write goldens of a part of the cases: bless without --shard"));
    }
    let scenarios = load_scenarios(&opts.scenarios.inputs)?;
    let slices = grasp_output::shard::scenario_slices(&scenarios, opts.shard.shard);
    let mut reports = Vec::new();
    let mut sim_failed = false;
    for (scenario, cases) in scenarios.iter().zip(slices) {
        let start = Instant::now();
        let evaluation = evaluate_scenario_cases_with(scenario, cases.clone(), &EvaluateOptions::default(), |_| {})?;
        sim_failed |= evaluation.fails_run();
        let report = evaluation.report(RecordingReport::disabled());
        let seconds = start.elapsed().as_secs_f64();
        let check = if opts.bless {
            let b = bless_scenario(&scenario.path, &report, seconds)?;
            write_file(&b.path, &b.text)?;
            if b.changes.is_empty() {
                outln!("{}: golden unchanged ({})", scenario.name, b.path.display())?;
            } else {
                outln!("{}: wrote {} ({} changes)", scenario.name, b.path.display(), b.changes.len())?;
                for c in &b.changes {
                    outln!("  {c}")?;
                }
            }
            b.check
        } else if let Some(shard) = opts.shard.shard {
            // this shard's cases of the golden; shard 0 also reports the golden's cases the scenario lost
            let keep = |id: &str| match scenario.cases.iter().position(|c| c.id == id) {
                Some(c) => cases.contains(&c),
                None => shard.index == 0,
            };
            check_scenario_cases(&scenario.path, &report, seconds, keep)?
        } else {
            check_scenario(&scenario.path, &report, seconds)?
        };
        reports.push(check);
    }
    print_report(&reports, opts)?;
    if let Some(path) = &opts.junit {
        write_file(path, &junit(&reports, opts.strict))?;
    }
    if let Some(path) = &opts.summary {
        write_file(path, &markdown(&reports, opts.strict))?;
    }
    let regressed = reports.iter().any(ScenarioCheck::regressed);
    let missing = reports.iter().any(ScenarioCheck::missing_golden);
    Ok(if regressed || sim_failed || (missing && opts.strict) { exit::CHECK_FAILED } else { exit::OK })
}

/// Writes a file whole or not at all (goldens, JUnit XML and Markdown
/// summaries alike), creating its folder.
fn write_file(path: &std::path::Path, text: &str) -> anyhow::Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(grasp_io::writing(dir))?;
    }
    Ok(grasp_io::write_file(path, text.as_bytes())?)
}

fn print_report(reports: &[ScenarioCheck], opts: &CheckArgs) -> anyhow::Result<()> {
    let mut diffs: Vec<(&str, &Difference)> = Vec::new();
    outln!(
        "{:<18} {:>6} {:>7} {:>7} {:>9}  tolerance (|new - old| <=)",
        "scenario",
        "cases",
        "passed",
        "failed",
        "time"
    )?;
    for r in reports {
        let passed = r.cases.iter().filter(|(_, o)| matches!(o, CaseOutcome::Passed)).count();
        let failed = r.cases.iter().filter(|(_, o)| matches!(o, CaseOutcome::Failed(_))).count();
        let missing = r.cases.iter().any(|(_, o)| matches!(o, CaseOutcome::NoGolden));
        let tol = format!("{:e} + {:e} |old|", r.tolerance.eta_abs, r.tolerance.eta_rel);
        outln!(
            "{:<18} {:>6} {:>7} {:>7} {:>8.2}s  {}{}",
            r.name,
            r.cases.len(),
            passed,
            failed,
            r.seconds,
            tol,
            if missing { "  NO GOLDEN (harness check --bless writes one)" } else { "" }
        )?;
        for (_, o) in &r.cases {
            if let CaseOutcome::Failed(d) = o {
                diffs.extend(d.iter().map(|d| (r.name.as_str(), d)));
            }
        }
    }
    if !diffs.is_empty() {
        outln!()?;
        outln!("REGRESSIONS")?;
        outln!("{:<16} {:<22} {:<26} {:>22} {:>22} {:>12}", "scenario", "case", "where", "golden", "now", "tolerance")?;
        for (s, d) in diffs {
            outln!("{:<16} {:<22} {:<26} {:>22} {:>22} {:>12}", s, d.case, d.place, d.old, d.new, d.tolerance)?;
        }
    }
    if opts.bless {
        outln!("\nblessed: goldens written under each scenario's golden/ directory")?;
    }
    Ok(())
}
