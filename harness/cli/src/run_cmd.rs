//! `harness run [SCENARIO | DIR]...` and `harness validate SCENARIO...`.
//! The cases are streamed through the pipeline ([`grasp_pipeline::evaluate_in_order`])
//! into the run's output folders ([`grasp_output::run`]); the summary table
//! of each scenario is printed as it finishes.

use std::io::IsTerminal;
use std::path::PathBuf;

use grasp_io::{errln, outln};
use grasp_output::run::{FinishedScenario, RunLayout, RunWriter};
use grasp_output::shard::scenario_slices;
use grasp_pipeline::{evaluate_in_order, load_scenarios, EvaluateOptions};
use grasp_scene::Scenario;

use crate::args::RunArgs;
use crate::{exit, table};

/// `harness validate`: loads and checks every file, solves nothing. What a
/// scenario means is checked too (`grasp_scene::semantic_warnings`): warnings
/// on stderr, errors (exit 2) with `--strict`. Poses a `follow = "ik"` chain
/// cannot reach (`grasp_scene::reach_warnings`) are warnings either way.
pub fn validate(inputs: &[PathBuf], strict: bool) -> anyhow::Result<u8> {
    let mut warned = 0;
    for s in load_scenarios(inputs)? {
        let warnings = grasp_scene::semantic_warnings(&s);
        for w in &warnings {
            errln!("{}: {w}", if strict { "error" } else { "warning" })?;
        }
        warned += warnings.len();
        // poses out of a chain's reach are results (status `unreachable`), never errors
        for w in grasp_scene::reach_warnings(&s) {
            errln!("warning: {w}")?;
        }
        let verdict = match warnings.len() {
            0 => "ok".to_string(),
            1 => "1 warning".to_string(),
            n => format!("{n} warnings"),
        };
        outln!("{}: {verdict} ({} cases, {} poses each)", s.path.display(), s.cases.len(), s.poses(0).len())?;
    }
    Ok(if strict && warned > 0 { exit::BAD_INPUT } else { exit::OK })
}

/// `harness run`: every case of every scenario (or of a shard's slice)
/// streamed through the metric and out to the files: memory stays bounded
/// whatever the number of cases.
pub fn run(args: &RunArgs) -> anyhow::Result<u8> {
    let scenarios = load_scenarios(&args.scenarios.inputs)?;
    // what `validate` warns about (a support that touches nothing, a joint off the motion's axis)
    // explains results that would otherwise look odd (`infeasible` everywhere, `unbounded`)
    for s in &scenarios {
        for w in grasp_scene::semantic_warnings(s) {
            errln!("warning: {w}")?;
        }
    }
    let options = args.output_options();
    let slices = scenario_slices(&scenarios, options.shard);
    let items: Vec<(&Scenario, usize)> =
        scenarios.iter().zip(&slices).flat_map(|(s, r)| r.clone().map(move |c| (s, c))).collect();
    let poses: usize = items.iter().map(|(s, c)| grasp_pipeline::pose_count(s, s.cases[*c].variant)).sum();
    if !options.compact && poses > 200_000 {
        errln!(
            "note: {poses} poses: results.json will hold every pose's wrenches (about 2 kB a pose); \
             --compact writes the poses to {} only (about 20 bytes a pose)",
            grasp_output::poses::POSES_FILE_NAME
        )?;
    }
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(items.len() as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} cases {msg}") {
            b.set_style(style);
        }
        b
    });
    let layout = RunLayout::new(&scenarios, &slices, &options);
    let mut writer = RunWriter::create(&layout)?;
    let staging = writer.staging_dirs();
    let evaluate =
        EvaluateOptions { simulate: options.simulate, gradients: args.gradients, ..EvaluateOptions::default() };
    let mut code = exit::OK;
    let mut print = |done: Vec<FinishedScenario<'_>>| -> anyhow::Result<()> {
        for f in done {
            code = code.max(if f.fails_run { exit::CHECK_FAILED } else { exit::OK });
            let printed = match &bar {
                Some(b) => b.suspend(|| print_finished(&f, options.shard)),
                None => print_finished(&f, options.shard),
            };
            printed?;
        }
        Ok(())
    };
    let streamed = evaluate_in_order(
        &items,
        &evaluate,
        |scenario, case, result, simulation| {
            let out = layout.format(&staging, scenario, case, result, simulation);
            if let Some(b) = &bar {
                b.set_message(format!("{}: {}", scenario.name, scenario.cases[case].id));
                b.inc(1);
            }
            out.map_err(anyhow::Error::from)
        },
        |case| print(writer.write(case)?),
    )
    .and_then(|()| print(writer.finish()?));
    if let Err(e) = streamed {
        writer.abandon();
        return Err(e);
    }
    // every scenario's folder into place only once all are complete
    writer.commit()?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    Ok(code)
}

/// A finished scenario's warnings and summary table.
fn print_finished(f: &FinishedScenario<'_>, shard: Option<grasp_output::shard::Shard>) -> anyhow::Result<()> {
    for w in f.unbounded.iter().take(20) {
        errln!("warning: {w}")?;
    }
    if f.unbounded.len() > 20 {
        errln!("warning: ... and {} more cases with an unbounded pose (see results.json)", f.unbounded.len() - 20)?;
    }
    if let Some(shard) = shard {
        outln!("shard {shard}: cases {}..{} of {}", f.cases.start, f.cases.end, f.scenario.cases.len())?;
    }
    table::print_summary(&f.table, grasp_output::run::degrees(f.scenario))?;
    let shown = f.table.results.len();
    if shown < f.cases.len() {
        outln!("  ... and {} more cases (every case is in results.json)", f.cases.len() - shown)?;
    }
    Ok(())
}
