//! `harness run [SCENARIO | DIR]... [--out DIR] [--no-sim] [--no-log] [--no-plots] [--dump-problems]`
//! and `harness validate SCENARIO...`.
//!
//! Outputs of a scenario go to `OUT/<name>/`: `results.json` (the typed
//! report of grasp-pipeline), `eta.csv`, `eta.svg`, `eta.png`, the
//! recordings and, with `--dump-problems`, `problems/<case>/pose_NNN.toml`.
//! Everything is written into `OUT/.<name>.partial` and renamed when
//! complete, so a failed run never leaves a results file that looks complete.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::Context;
use grasp_metric::problem_to_toml;
use grasp_pipeline::{
    case_dir_name, evaluate_scenario_with, EvaluateOptions, RecordingReport, RecordingStatus, ScenarioEvaluation,
};
use grasp_scene::Scenario;
use rayon::prelude::*;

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
    /// Skip the plots.
    pub no_plots: bool,
    /// Write each pose's problem file.
    pub dump_problems: bool,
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

/// Loads every scenario first: a bad file stops the command before any
/// output. Two scenarios of one name would write the same `OUT/<name>`: bad input.
pub(crate) fn load_all(inputs: &[PathBuf]) -> anyhow::Result<Vec<Scenario>> {
    let scenarios: Vec<Scenario> = scenario_files(inputs)?
        .iter()
        .map(|f| Scenario::load(f).map_err(anyhow::Error::new))
        .collect::<Result<_, _>>()?;
    for (i, s) in scenarios.iter().enumerate() {
        if let Some(first) = scenarios[..i].iter().find(|o| o.name == s.name) {
            return Err(BadInput(anyhow::anyhow!(
                "{}: name: scenario {:?} is also the name of {}; both would write OUT/{}: give each scenario its own `name`",
                s.path.display(),
                s.name,
                first.path.display(),
                s.name
            ))
            .into());
        }
    }
    Ok(scenarios)
}

/// `harness validate`: loads and checks every file, solves nothing. What a
/// scenario means is checked too (`grasp_scene::semantic_warnings`): warnings
/// on stderr, errors (exit 2) with `--strict`. Poses a `follow = "ik"` chain
/// cannot reach (`grasp_scene::reach_warnings`) are warnings either way.
pub fn validate(inputs: &[PathBuf], strict: bool) -> anyhow::Result<u8> {
    let mut warned = 0;
    for s in load_all(inputs)? {
        let warnings = grasp_scene::semantic_warnings(&s);
        for w in &warnings {
            eprintln!("{}: {w}", if strict { "error" } else { "warning" });
        }
        warned += warnings.len();
        // poses out of a chain's reach are results (status `unreachable`), never errors
        for w in grasp_scene::reach_warnings(&s) {
            eprintln!("warning: {w}");
        }
        let verdict = match warnings.len() {
            0 => "ok".to_string(),
            1 => "1 warning".to_string(),
            n => format!("{n} warnings"),
        };
        println!("{}: {verdict} ({} cases, {} poses each)", s.path.display(), s.cases.len(), s.poses(0).len());
    }
    Ok(if strict && warned > 0 { exit::BAD_INPUT } else { exit::OK })
}

/// True when the motion coordinate is an angle (every segment turns).
pub(crate) fn degrees(s: &Scenario) -> bool {
    s.variants[0].segments.iter().all(|g| g.twist.pitch != grasp_metric::Pitch::Infinite)
}

/// `harness run`.
pub fn run(opts: &RunOptions) -> anyhow::Result<u8> {
    let scenarios = load_all(&opts.inputs)?;
    // what `validate` warns about (a support that touches nothing, a joint off the motion's axis)
    // explains results that would otherwise look odd (`infeasible` everywhere, `unbounded`)
    for s in &scenarios {
        for w in grasp_scene::semantic_warnings(s) {
            eprintln!("warning: {w}");
        }
    }
    let total: usize = scenarios.iter().map(|s| s.cases.len()).sum();
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(total as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} cases {msg}") {
            b.set_style(style);
        }
        b
    });
    let options = EvaluateOptions { simulate: !opts.no_sim, ..EvaluateOptions::default() };
    // every scenario's cases in parallel (rayon's pool); outputs in order
    let evaluations: Vec<ScenarioEvaluation<'_>> = scenarios
        .par_iter()
        .map(|scenario| {
            evaluate_scenario_with(scenario, &options, |case| {
                if let Some(b) = &bar {
                    b.set_message(format!("{}: {}", scenario.name, case.id));
                    b.inc(1);
                }
            })
        })
        .collect::<Result<_, _>>()?;
    // each scenario's folder on its own (plots and recordings in parallel)
    evaluations.par_iter().map(|e| write_outputs(&opts.out, e, opts)).collect::<anyhow::Result<Vec<()>>>()?;
    let mut code = exit::OK;
    for evaluation in &evaluations {
        let scenario = evaluation.scenario;
        for w in evaluation.unbounded_warnings() {
            eprintln!("warning: {w}");
        }
        if evaluation.fails_run() {
            code = exit::CHECK_FAILED;
        }
        let print = || table::print_summary(evaluation, degrees(scenario));
        match &bar {
            Some(b) => b.suspend(print),
            None => print(),
        }
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(code)
}

/// What the run records for a scenario.
fn recording(scenario: &Scenario, no_log: bool) -> RecordingReport {
    if no_log || !scenario.output.record {
        RecordingReport::disabled()
    } else if cfg!(feature = "rerun") || !scenario.output.rerun {
        RecordingReport::written()
    } else {
        RecordingReport {
            status: RecordingStatus::McapOnly,
            reason: Some("this harness was built without the rerun feature".into()),
        }
    }
}

/// The scenario's output folder, written as `OUT/.<name>.partial` and renamed
/// into place only once `results.json` is written. Only `OUT/<name>` is ever
/// replaced: the scenario's name is a plain file name (grasp-scene checks it).
fn write_outputs(out: &Path, evaluation: &ScenarioEvaluation<'_>, opts: &RunOptions) -> anyhow::Result<()> {
    let scenario = evaluation.scenario;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let partial = out.join(format!(".{}.partial", scenario.name));
    if partial.exists() {
        std::fs::remove_dir_all(&partial).with_context(|| format!("removing {}", partial.display()))?;
    }
    std::fs::create_dir_all(&partial).with_context(|| format!("creating {}", partial.display()))?;
    std::fs::write(partial.join("eta.csv"), evaluation.eta_csv())?;
    if scenario.output.plots && !opts.no_plots {
        plot::write_plots(&partial, scenario, &evaluation.results, degrees(scenario))?;
    }
    if opts.dump_problems || scenario.output.dump_problems {
        for r in &evaluation.results {
            let dir = partial.join("problems").join(case_dir_name(&r.id));
            std::fs::create_dir_all(&dir)?;
            for p in &r.poses {
                let head = format!("# {} case {} pose {} (s = {})\n", scenario.name, r.id, p.index, p.s);
                std::fs::write(dir.join(format!("pose_{:03}.toml", p.index)), head + &problem_to_toml(&p.problem))?;
            }
        }
    }
    let recording = recording(scenario, opts.no_log);
    if recording.status != RecordingStatus::Disabled {
        let record = evaluation.run_record();
        if scenario.output.mcap {
            grasp_record::write_run(&partial, &record)?;
        }
        #[cfg(feature = "rerun")]
        if scenario.output.rerun {
            grasp_rerun::write_rrd(&partial.join(grasp_rerun::RRD_FILE_NAME), &record)?;
        }
    }
    // results.json last: its presence means the directory is complete
    evaluation.write_results_json(&partial, recording)?;
    let final_dir = out.join(&scenario.name);
    if final_dir.exists() {
        std::fs::remove_dir_all(&final_dir).with_context(|| format!("replacing {}", final_dir.display()))?;
    }
    std::fs::rename(&partial, &final_dir)
        .with_context(|| format!("renaming {} to {}", partial.display(), final_dir.display()))?;
    Ok(())
}
