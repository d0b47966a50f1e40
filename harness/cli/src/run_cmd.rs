//! `harness run [SCENARIO | DIR]... [--out DIR] [--no-sim] [--no-log] [--dump-problems]`
//! and `harness validate SCENARIO...`.
//!
//! Outputs of a scenario go to `OUT/<name>/`: `results.json` (SPEC section 8
//! plus contact wrenches per pose and the simulation verdict), `eta.csv`,
//! `eta.svg`, `eta.png` and, with `--dump-problems`, `problems/<case>/pose_NNN.toml`.
//! Everything is written into `OUT/.<name>.partial` and renamed when
//! complete, so a failed run never leaves a results file that looks complete.

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::Context;
use grasp_metric::{problem_to_toml, MetricSettings, MetricSolver, Pitch};
use grasp_scene::{evaluate_case, CaseResult, Scenario, SceneError};
use serde_json::{json, Value};

use crate::sim_hook::{default_checker, not_run, CaseCheck, CaseVerdict};
use crate::{exit, plot, table, BadInput};

/// Options of `harness run`.
pub struct RunOptions {
    /// Scenario files or directories (empty: `scenarios/`).
    pub inputs: Vec<PathBuf>,
    /// Output directory.
    pub out: PathBuf,
    /// Skip the simulation check.
    pub no_sim: bool,
    /// Skip the recorders.
    pub no_log: bool,
    /// Write each pose's problem file.
    pub dump_problems: bool,
}

/// A scenario error as a bad-input error (exit 2) when it is the file's fault.
pub(crate) fn bad(e: SceneError) -> anyhow::Error {
    if e.is_bad_input() {
        anyhow::Error::new(BadInput(anyhow::Error::new(e)))
    } else {
        anyhow::Error::new(e)
    }
}

/// The scenario files named by the inputs (directories: their `*.toml`, sorted).
pub(crate) fn scenario_files(inputs: &[PathBuf]) -> anyhow::Result<Vec<PathBuf>> {
    let inputs = if inputs.is_empty() { vec![PathBuf::from("scenarios")] } else { inputs.to_vec() };
    let mut files = Vec::new();
    for i in inputs {
        if i.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(&i)
                .with_context(|| format!("reading {}", i.display()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .collect();
            found.sort();
            if found.is_empty() {
                return Err(
                    BadInput(anyhow::anyhow!("{}: no scenario files (*.toml) in this directory", i.display())).into()
                );
            }
            files.extend(found);
        } else if i.is_file() {
            files.push(i);
        } else {
            return Err(BadInput(anyhow::anyhow!("{}: no such scenario file or directory", i.display())).into());
        }
    }
    Ok(files)
}

/// `harness validate`: loads and checks every file, solves nothing.
pub fn validate(inputs: &[PathBuf]) -> anyhow::Result<u8> {
    for f in scenario_files(inputs)? {
        let s = Scenario::load(&f).map_err(bad)?;
        let poses = s.poses(0).len();
        println!("{}: ok ({} cases, {} poses each)", f.display(), s.cases.len(), poses);
    }
    Ok(exit::OK)
}

fn degrees(s: &Scenario) -> bool {
    s.variants[0].segments.iter().all(|g| g.twist.pitch != Pitch::Infinite)
}

/// One scenario's metric results and simulation verdicts.
pub(crate) struct Evaluated {
    /// Per case.
    pub results: Vec<CaseResult>,
    /// Per case, in the same order.
    pub verdicts: Vec<CaseVerdict>,
    /// A check that was expected to pass failed.
    pub fails_run: bool,
    /// `results.json` of the scenario (without recording status).
    pub results_json: Value,
}

/// Evaluates every case of a scenario (metric, then simulation unless
/// `no_sim`), with the built-in checker.
pub(crate) fn evaluate_scenario(scenario: &Scenario, no_sim: bool) -> anyhow::Result<Evaluated> {
    let mut checker = if no_sim { None } else { default_checker() };
    evaluate_scenario_with(scenario, no_sim, &mut checker, None)
}

fn evaluate_scenario_with(
    scenario: &Scenario,
    no_sim: bool,
    checker: &mut Option<Box<dyn CaseCheck>>,
    bar: Option<&indicatif::ProgressBar>,
) -> anyhow::Result<Evaluated> {
    let mut results = Vec::new();
    let mut verdicts = Vec::new();
    let mut fails_run = false;
    for case in &scenario.cases {
        if let Some(b) = bar {
            b.set_message(format!("{}: {}", scenario.name, case.id));
        }
        let mut solver = MetricSolver::new(MetricSettings::default())?;
        let r = evaluate_case(scenario, case, &mut solver).map_err(bad)?;
        let verdict = match (checker.as_mut(), no_sim || !scenario.validation.simulate) {
            (_, true) => not_run("simulation disabled (--no-sim or validation.simulate = false)", "not_run"),
            (Some(c), false) => c.validate_case(scenario, case, &r)?,
            (None, false) => not_run("no simulation checker is built into this harness yet", "not_available"),
        };
        fails_run |= verdict.fails_run;
        if let Some(supports) = r.poses.iter().find_map(|p| match &p.solution.status {
            grasp_metric::MetricStatus::Unbounded { supports } => Some(supports),
            _ => None,
        }) {
            eprintln!(
                "warning: {} {}: unbounded: {} can produce an unlimited wrench along the task",
                scenario.name,
                case.id,
                supports.join(", ")
            );
        }
        results.push(r);
        verdicts.push(verdict);
        if let Some(b) = bar {
            b.inc(1);
        }
    }
    let results_json = results_json(scenario, &results, &verdicts, true);
    Ok(Evaluated { results, verdicts, fails_run, results_json })
}

/// `harness run`.
pub fn run(opts: &RunOptions) -> anyhow::Result<u8> {
    let files = scenario_files(&opts.inputs)?;
    // load everything first: a bad file stops the run before any output
    let scenarios: Vec<Scenario> = files.iter().map(|f| Scenario::load(f).map_err(bad)).collect::<Result<_, _>>()?;
    let total: usize = scenarios.iter().map(|s| s.cases.len()).sum();
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(total as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} cases {msg}").expect("valid template"),
        );
        b
    });
    let mut checker: Option<Box<dyn CaseCheck>> = if opts.no_sim { None } else { default_checker() };
    let mut code = exit::OK;
    for scenario in &scenarios {
        let evaluated = evaluate_scenario_with(scenario, opts.no_sim, &mut checker, bar.as_ref())?;
        if evaluated.fails_run {
            code = exit::CHECK_FAILED;
        }
        write_outputs(&opts.out, scenario, &evaluated.results, &evaluated.verdicts, opts)?;
        if let Some(b) = &bar {
            b.suspend(|| {
                table::print_summary(&scenario.name, &evaluated.results, &evaluated.verdicts, degrees(scenario))
            });
        } else {
            table::print_summary(&scenario.name, &evaluated.results, &evaluated.verdicts, degrees(scenario));
        }
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    if !opts.no_sim && checker.is_none() {
        eprintln!(
            "note: simulation check not built in yet; results carry \"simulation\": {{\"status\": \"not_available\"}}"
        );
    }
    Ok(code)
}

fn results_json(scenario: &Scenario, results: &[CaseResult], verdicts: &[CaseVerdict], no_log: bool) -> Value {
    // the recorders come in a later issue: say whether they were asked for
    let recording = if no_log || !scenario.output.record {
        "disabled"
    } else if cfg!(feature = "rerun") || !scenario.output.rerun {
        "written"
    } else {
        "mcap_only: this harness was built without the rerun feature"
    };
    let cases: Vec<Value> = results
        .iter()
        .zip(verdicts)
        .map(|(r, v)| {
            let poses: Vec<Value> = r
                .poses
                .iter()
                .map(|p| {
                    json!({
                        "index": p.index, "s": p.s, "eta": p.solution.eta, "status": p.solution.status.as_str(),
                        "solve_us": p.solution.solve_us, "solver": p.solution.solver.name(), "iterations": p.solution.iterations,
                        "fingers": p.solution.fingers, "environment": p.solution.environment,
                        "joint_torques": p.solution.joint_torques,
                    })
                })
                .collect();
            json!({
                "id": r.id, "params": r.params, "task": r.task, "poses": poses,
                "global": {
                    "eta": r.global.eta, "status": r.global.status, "argmin": r.global.argmin,
                    "first_infeasible": r.global.first_infeasible,
                    "first_infeasible_s": r.global.first_infeasible.map(|k| r.poses[k].s),
                    "zero_crossing_s": r.global.zero_crossing_s,
                },
                "simulation": { "status": v.status, "details": v.details },
            })
        })
        .collect();
    json!({ "scenario": scenario.name, "file": scenario.path.display().to_string(), "recording": { "status": recording }, "cases": cases })
}

fn eta_csv(results: &[CaseResult]) -> String {
    let mut out = String::from("case,task,params,index,s,eta,status,solve_us\n");
    for r in results {
        let params: Vec<String> = r.params.iter().map(|(k, v)| format!("{k}={v}")).collect();
        for p in &r.poses {
            let eta = p.solution.eta.map_or(String::new(), |e| format!("{e}"));
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{},{:.1}",
                r.id,
                r.task,
                params.join(";"),
                p.index,
                p.s,
                eta,
                p.solution.status.as_str(),
                p.solution.solve_us
            );
        }
    }
    out
}

fn write_outputs(
    out: &Path,
    scenario: &Scenario,
    results: &[CaseResult],
    verdicts: &[CaseVerdict],
    opts: &RunOptions,
) -> anyhow::Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let partial = out.join(format!(".{}.partial", scenario.name));
    if partial.exists() {
        std::fs::remove_dir_all(&partial)?;
    }
    std::fs::create_dir_all(&partial)?;
    std::fs::write(partial.join("eta.csv"), eta_csv(results))?;
    if scenario.output.plots {
        plot::write_plots(&partial, scenario, results, degrees(scenario))?;
    }
    if opts.dump_problems || scenario.output.dump_problems {
        for r in results {
            let dir = partial.join("problems").join(r.id.replace(['/', '='], "_").replace(',', "__"));
            std::fs::create_dir_all(&dir)?;
            for p in &r.poses {
                let head = format!("# {} case {} pose {} (s = {})\n", scenario.name, r.id, p.index, p.s);
                std::fs::write(dir.join(format!("pose_{:03}.toml", p.index)), head + &problem_to_toml(&p.problem))?;
            }
        }
    }
    if !opts.no_log && scenario.output.record {
        let mut record = grasp_record::RunRecord::from_results(scenario, results);
        for (case, v) in record.cases.iter_mut().zip(verdicts) {
            let mut sim = grasp_record::SimRecord::summary(v.status, &v.details);
            sim.checks = v.checks.clone();
            case.simulation = Some(sim);
        }
        if scenario.output.mcap {
            grasp_record::write_run(&partial, &record)?;
        }
        #[cfg(feature = "rerun")]
        if scenario.output.rerun {
            grasp_rerun::write_rrd(&partial.join(grasp_rerun::RRD_FILE_NAME), &record)?;
        }
    }
    // results.json last: its presence means the directory is complete
    std::fs::write(
        partial.join("results.json"),
        serde_json::to_string_pretty(&results_json(scenario, results, verdicts, opts.no_log))?,
    )?;
    let final_dir = out.join(&scenario.name);
    if final_dir.exists() {
        std::fs::remove_dir_all(&final_dir).with_context(|| format!("replacing {}", final_dir.display()))?;
    }
    std::fs::rename(&partial, &final_dir)
        .with_context(|| format!("renaming {} to {}", partial.display(), final_dir.display()))?;
    Ok(())
}
