//! `harness run [SCENARIO | DIR]... [--out DIR] [--no-sim] [--no-log] [--no-plots] [--dump-problems]
//! [--shard I/N] [--compact] [--wrenches] [--zero-timings]` and `harness validate SCENARIO...`.
//!
//! Outputs of a scenario go to `OUT/<name>/`: `results.json` (the typed
//! report of grasp-pipeline), `poses.csv.gz`, `eta.csv`, `eta.svg`,
//! `eta.png`, the recordings and, with `--dump-problems`,
//! `problems/<case>/pose_NNN.toml`; a shard adds `shard.json` and leaves the
//! plots and `run.rrd` to `harness merge`. The cases are streamed: each
//! chunk's outputs are written as it completes and dropped, and only what
//! the plots, the recordings and the summary table draw is kept (the caps
//! in [`crate::sweep`]). Everything is written into `OUT/.<name>.partial`
//! and renamed when complete, so a failed run never leaves a results file
//! that looks complete.

use std::fs::File;
use std::io::{BufWriter, IsTerminal, Write};
use std::ops::Range;
use std::path::{Path, PathBuf};

use anyhow::Context;
use grasp_metric::problem_to_toml;
use grasp_pipeline::{
    case_dir_name, evaluate_in_order, CaseReport, EvaluateOptions, RecordingReport, RecordingStatus, ResultsJsonWriter,
    ScenarioEvaluation, RESULTS_FILE_NAME,
};
use grasp_scene::{CaseResult, Scenario};

use crate::sweep::{self, Shard};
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
    /// Run only this shard's slice of the cases (`--shard I/N`).
    pub shard: Option<Shard>,
    /// Every pose in `poses.csv.gz` only: `results.json` without its poses, no `eta.csv`.
    pub compact: bool,
    /// Timing fields written as 0 (runs compare byte for byte).
    pub zero_timings: bool,
    /// The fingers' wrenches in `poses.csv.gz`.
    pub wrenches: bool,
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

/// `harness run`: every case of every scenario (or of a shard's slice)
/// streamed through the metric and out to the files: memory stays bounded
/// whatever the number of cases (see [`grasp_pipeline::evaluate_in_order`]).
pub fn run(opts: &RunOptions) -> anyhow::Result<u8> {
    let scenarios = load_all(&opts.inputs)?;
    // what `validate` warns about (a support that touches nothing, a joint off the motion's axis)
    // explains results that would otherwise look odd (`infeasible` everywhere, `unbounded`)
    for s in &scenarios {
        for w in grasp_scene::semantic_warnings(s) {
            eprintln!("warning: {w}");
        }
    }
    let slices = sweep::scenario_slices(&scenarios, opts.shard);
    let total: usize = slices.iter().map(ExactSizeIterator::len).sum();
    let poses: usize = scenarios
        .iter()
        .zip(&slices)
        .map(|(s, r)| r.clone().map(|c| grasp_pipeline::pose_count(s, s.cases[c].variant)).sum::<usize>())
        .sum();
    if !opts.compact && poses > 200_000 {
        eprintln!(
            "note: {poses} poses: results.json will hold every pose's wrenches (about 2 kB a pose); \
             --compact writes the poses to {} only (about 20 bytes a pose)",
            sweep::POSES_FILE_NAME
        );
    }
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(total as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} cases {msg}") {
            b.set_style(style);
        }
        b
    });
    let options = EvaluateOptions { simulate: !opts.no_sim, ..EvaluateOptions::default() };
    let plans: Vec<Plan> =
        scenarios.iter().zip(&slices).enumerate().map(|(i, (s, r))| Plan::new(i, s, r.clone(), opts)).collect();
    let out_existed = opts.out.exists();
    std::fs::create_dir_all(&opts.out).with_context(|| format!("creating {}", opts.out.display()))?;
    let fresh = plans.iter().try_for_each(|plan| {
        let partial = plan.partial_dir(&opts.out);
        if partial.exists() {
            std::fs::remove_dir_all(&partial).with_context(|| format!("removing {}", partial.display()))?;
        }
        std::fs::create_dir_all(&partial).with_context(|| format!("creating {}", partial.display()))
    });
    let items: Vec<(&Scenario, usize)> =
        scenarios.iter().zip(&slices).flat_map(|(s, r)| r.clone().map(move |c| (s, c))).collect();
    let scenario_index = |s: &Scenario| scenarios.iter().position(|o| std::ptr::eq(o, s)).unwrap_or(0);
    let mut sink = Sink {
        plans: &plans,
        out: &opts.out,
        shard: opts.shard,
        bar: bar.as_ref(),
        current: None,
        next: 0,
        done: Vec::new(),
        code: exit::OK,
    };
    let streamed = fresh.and_then(|()| {
        evaluate_in_order(
            &items,
            &options,
            |scenario, case, result, simulation| {
                let out = plans[scenario_index(scenario)].case_out(case, result, simulation, opts);
                if let Some(b) = &bar {
                    b.set_message(format!("{}: {}", scenario.name, scenario.cases[case].id));
                    b.inc(1);
                }
                out
            },
            |case: CaseOut| sink.add(case),
        )
    });
    let streamed = streamed.and_then(|()| sink.advance_to(plans.len()));
    // every scenario's folder into place only once all are complete
    let renamed = streamed.and_then(|()| {
        for (partial, final_dir) in &sink.done {
            replace_dir(partial, final_dir)?;
        }
        anyhow::Ok(())
    });
    if let Err(e) = renamed {
        for plan in &plans {
            let _ = std::fs::remove_dir_all(plan.partial_dir(&opts.out));
        }
        if !out_existed {
            let _ = std::fs::remove_dir(&opts.out);
        }
        return Err(e);
    }
    let code = sink.code;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    Ok(code)
}

/// Where the cases go as they come, in order: one scenario's folder open at
/// a time (so that a run over many scenario files holds few files open),
/// each finished and its table printed once its last case is written.
struct Sink<'a> {
    plans: &'a [Plan<'a>],
    out: &'a Path,
    shard: Option<Shard>,
    bar: Option<&'a indicatif::ProgressBar>,
    current: Option<ScenarioOut<'a>>,
    /// The next scenario to open.
    next: usize,
    /// Finished folders: (partial, final).
    done: Vec<(PathBuf, PathBuf)>,
    code: u8,
}

impl<'a> Sink<'a> {
    fn add(&mut self, case: CaseOut) -> anyhow::Result<()> {
        self.advance_to(case.scenario)?;
        if self.current.is_none() {
            self.current = Some(ScenarioOut::create(self.out, &self.plans[case.scenario])?);
            self.next = case.scenario + 1;
        }
        self.current.as_mut().map_or(Ok(()), |c| c.add(case))
    }

    /// Finishes the open scenario and every scenario before `k` (those
    /// without a case in this run too).
    fn advance_to(&mut self, k: usize) -> anyhow::Result<()> {
        if self.current.as_ref().is_some_and(|c| c.plan.index < k) {
            if let Some(c) = self.current.take() {
                self.finish(c)?;
            }
        }
        while self.next < k {
            let empty = ScenarioOut::create(self.out, &self.plans[self.next])?;
            self.next += 1;
            self.finish(empty)?;
        }
        Ok(())
    }

    fn finish(&mut self, out: ScenarioOut<'a>) -> anyhow::Result<()> {
        let f = out.finish(self.out)?;
        for w in f.unbounded.iter().take(20) {
            eprintln!("warning: {w}");
        }
        if f.unbounded.len() > 20 {
            eprintln!(
                "warning: ... and {} more cases with an unbounded pose (see results.json)",
                f.unbounded.len() - 20
            );
        }
        if f.fails_run {
            self.code = exit::CHECK_FAILED;
        }
        let print = || {
            if let Some(shard) = self.shard {
                println!("shard {shard}: cases {}..{} of {}", f.cases.start, f.cases.end, f.scenario.cases.len());
            }
            table::print_summary(&f.table, degrees(f.scenario));
            let shown = f.table.results.len();
            if shown < f.cases.len() {
                println!("  ... and {} more cases (every case is in results.json)", f.cases.len() - shown);
            }
        };
        match self.bar {
            Some(b) => b.suspend(print),
            None => print(),
        }
        self.done.push((f.partial, f.final_dir));
        Ok(())
    }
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

/// What a run writes for one scenario, decided before it starts: the cases
/// (all, or the shard's slice), the recorded cases (the first ones, capped),
/// the cases the summary table prints, the plotted cases.
struct Plan<'a> {
    /// The scenario's position among the run's scenarios.
    index: usize,
    scenario: &'a Scenario,
    cases: Range<usize>,
    recording: RecordingReport,
    /// The recorded cases in this run's slice (all of a small run, the first of a sweep).
    record: Range<usize>,
    table: Range<usize>,
    plotted: Vec<usize>,
    options: sweep::OutputOptions,
    shard: Option<Shard>,
    /// The fingers whose wrenches `poses.csv.gz` carries (`--wrenches`).
    wrench_fingers: Vec<String>,
}

impl<'a> Plan<'a> {
    fn new(index: usize, scenario: &'a Scenario, cases: Range<usize>, opts: &RunOptions) -> Self {
        let mut recording = recording(scenario, opts.no_log);
        let recorded = recording.status != RecordingStatus::Disabled;
        let n = scenario.cases.len();
        let record_all =
            if recorded { sweep::head(scenario, 0..n, sweep::RECORD_MAX_CASES, sweep::RECORD_MAX_POSES) } else { 0..0 };
        if recorded && record_all.len() < n {
            let why = format!(
                "the recordings hold the first {} of the {n} cases (capped for a sweep; every case is in results.json)",
                record_all.len()
            );
            recording.reason = Some(match recording.reason {
                Some(r) => format!("{r}; {why}"),
                None => why,
            });
        }
        let record = record_all.start.max(cases.start)..record_all.end.min(cases.end).max(cases.start);
        let table = sweep::head(scenario, cases.clone(), sweep::TABLE_MAX_CASES, sweep::TABLE_MAX_POSES);
        let options = sweep::OutputOptions {
            compact: opts.compact,
            zero_timings: opts.zero_timings,
            wrenches: opts.wrenches,
            simulate: !opts.no_sim && scenario.validation.simulate,
            plots: scenario.output.plots && !opts.no_plots,
            mcap: recorded && scenario.output.mcap,
            rrd: recorded && scenario.output.rerun && cfg!(feature = "rerun"),
            dump_problems: opts.dump_problems || scenario.output.dump_problems,
        };
        let plotted = if options.plots || opts.shard.is_some() { plot::plotted_cases(scenario) } else { Vec::new() };
        let wrench_fingers = if opts.wrenches {
            scenario.variants[0].fingers.iter().map(|f| f.contact.name.clone()).collect()
        } else {
            Vec::new()
        };
        Self { wrench_fingers, index, scenario, cases, recording, record, table, plotted, options, shard: opts.shard }
    }

    /// A case's outputs, formatted on the thread that evaluated it.
    fn case_out(
        &self,
        case: usize,
        mut result: CaseResult,
        simulation: grasp_pipeline::CaseSimulation,
        opts: &RunOptions,
    ) -> anyhow::Result<CaseOut> {
        let scenario = self.scenario;
        if opts.zero_timings {
            for p in &mut result.poses {
                p.solution.solve_us = 0.0;
            }
        }
        if self.options.dump_problems {
            let dir = self.partial_dir(&opts.out).join("problems").join(case_dir_name(&result.id));
            std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
            for p in &result.poses {
                let head = format!("# {} case {} pose {} (s = {})\n", scenario.name, result.id, p.index, p.s);
                let path = dir.join(format!("pose_{:03}.toml", p.index));
                std::fs::write(&path, head + &problem_to_toml(&p.problem))
                    .with_context(|| format!("writing {}", path.display()))?;
            }
        }
        let mut compact = String::with_capacity(result.poses.len() * 48);
        sweep::compact_rows(case, &result, &self.wrench_fingers, &mut compact);
        let task_screw = grasp_pipeline::TaskScrewReport::of_case(scenario, &scenario.cases[case])
            .context("a case with a task and a pose")?;
        let report = if self.options.compact {
            CaseReport {
                id: result.id.clone(),
                params: result.params.clone(),
                task: result.task.clone(),
                task_screw,
                poses: Vec::new(),
                global: result.global.clone(),
                simulation: simulation.report.clone(),
            }
        } else {
            CaseReport::new(&result, task_screw, simulation.report.clone())
        };
        let json = if opts.zero_timings {
            let mut v = serde_json::to_value(&report)?;
            grasp_pipeline::zero_timings(&mut v);
            grasp_pipeline::case_value_json(&v)?
        } else {
            grasp_pipeline::case_json(&report)?
        };
        let curve = self.plotted.binary_search(&case).is_ok().then(|| plot::Curve::of(case, &result));
        // one case as an evaluation: its eta.csv rows, warnings and verdict by the library's rules
        let mut one = ScenarioEvaluation { scenario, results: vec![result], simulations: vec![simulation] };
        let eta_csv = (!self.options.compact).then(|| {
            let text = one.eta_csv();
            text.split_once('\n').map_or(String::new(), |(_, rows)| rows.to_string())
        });
        let unbounded = one.unbounded_warnings().into_iter().next();
        let fails_run = one.fails_run();
        let kept = (one.results.swap_remove(0), one.simulations.swap_remove(0));
        let record = self.record.contains(&case).then(|| kept.clone());
        let table = self.table.contains(&case).then_some(kept);
        Ok(CaseOut { scenario: self.index, json, compact, eta_csv, fails_run, unbounded, curve, record, table })
    }

    fn partial_dir(&self, out: &Path) -> PathBuf {
        out.join(format!(".{}.partial", self.scenario.name))
    }
}

/// One case's outputs, in the order of the run.
struct CaseOut {
    scenario: usize,
    /// Its entry of `results.json`'s `cases`.
    json: String,
    /// Its rows of `poses.csv.gz`.
    compact: String,
    /// Its rows of `eta.csv` (none with `--compact`).
    eta_csv: Option<String>,
    fails_run: bool,
    unbounded: Option<String>,
    curve: Option<plot::Curve>,
    /// The whole case, for the recordings.
    record: Option<(CaseResult, grasp_pipeline::CaseSimulation)>,
    /// The whole case, for the summary table.
    table: Option<(CaseResult, grasp_pipeline::CaseSimulation)>,
}

/// A scenario's output folder while the run streams into it.
struct ScenarioOut<'a> {
    plan: &'a Plan<'a>,
    partial: PathBuf,
    results: ResultsJsonWriter<BufWriter<File>>,
    poses: sweep::PosesWriter,
    eta_csv: Option<BufWriter<File>>,
    curves: Vec<plot::Curve>,
    record: Vec<(CaseResult, grasp_pipeline::CaseSimulation)>,
    table: Vec<(CaseResult, grasp_pipeline::CaseSimulation)>,
    fails_run: bool,
    unbounded: Vec<String>,
}

/// A scenario's outputs once written (still in their partial folder).
struct Finished<'a> {
    scenario: &'a Scenario,
    partial: PathBuf,
    final_dir: PathBuf,
    cases: Range<usize>,
    table: ScenarioEvaluation<'a>,
    fails_run: bool,
    unbounded: Vec<String>,
}

fn create(path: &Path) -> anyhow::Result<BufWriter<File>> {
    Ok(BufWriter::new(File::create(path).with_context(|| format!("creating {}", path.display()))?))
}

impl<'a> ScenarioOut<'a> {
    /// `OUT/.<name>.partial` (made empty by [`run`] before the cases start:
    /// `--dump-problems` writes into it from the workers) with its files open.
    fn create(out: &Path, plan: &'a Plan<'a>) -> anyhow::Result<Self> {
        let partial = plan.partial_dir(out);
        let poses_file = plan.options.compact.then(|| sweep::POSES_FILE_NAME.to_string());
        let header = grasp_pipeline::report_header(plan.scenario, plan.recording.clone(), poses_file);
        let results = ResultsJsonWriter::new(create(&partial.join(RESULTS_FILE_NAME))?, &header)?;
        let poses =
            sweep::poses_writer(&partial.join(sweep::POSES_FILE_NAME), &sweep::poses_header(&plan.wrench_fingers))?;
        let eta_csv = if plan.options.compact {
            None
        } else {
            let mut w = create(&partial.join("eta.csv"))?;
            w.write_all(ETA_CSV_HEADER.as_bytes())?;
            Some(w)
        };
        Ok(Self {
            plan,
            partial,
            results,
            poses,
            eta_csv,
            curves: Vec::new(),
            record: Vec::new(),
            table: Vec::new(),
            fails_run: false,
            unbounded: Vec::new(),
        })
    }

    fn add(&mut self, case: CaseOut) -> anyhow::Result<()> {
        self.results.case_json(&case.json)?;
        self.poses.write_all(case.compact.as_bytes())?;
        if let (Some(w), Some(rows)) = (&mut self.eta_csv, &case.eta_csv) {
            w.write_all(rows.as_bytes())?;
        }
        self.curves.extend(case.curve);
        self.record.extend(case.record);
        self.table.extend(case.table);
        self.fails_run |= case.fails_run;
        self.unbounded.extend(case.unbounded);
        Ok(())
    }

    /// Closes the files, draws the plots, writes the recordings (and a
    /// shard's manifest); the caller renames the folder into place.
    fn finish(self, out: &Path) -> anyhow::Result<Finished<'a>> {
        let plan = self.plan;
        let scenario = plan.scenario;
        let partial = self.partial;
        self.poses.finish()?.flush()?;
        if let Some(mut w) = self.eta_csv {
            w.flush()?;
        }
        self.results.finish()?.flush()?;
        // a shard leaves the plots and run.rrd to `harness merge`, which draws them from every shard
        if plan.options.plots && plan.shard.is_none() {
            plot::write_plots(&partial, &plot::plot_spec(scenario, degrees(scenario)), &self.curves)?;
        }
        if !self.record.is_empty() {
            let (results, simulations) = self.record.into_iter().unzip();
            let recorded = ScenarioEvaluation { scenario, results, simulations };
            let record = recorded.run_record();
            if plan.options.mcap || plan.shard.is_some() {
                grasp_record::write_run(&partial, &record)?;
            }
            #[cfg(feature = "rerun")]
            if plan.options.rrd && plan.shard.is_none() {
                grasp_rerun::write_rrd(&partial.join(grasp_rerun::RRD_FILE_NAME), &record)?;
            }
        }
        if let Some(shard) = plan.shard {
            let curves = plan
                .plotted
                .iter()
                .map(|&c| {
                    let case = &scenario.cases[c];
                    let model = scenario.model(case);
                    let task = model.tasks[case.task].name.clone();
                    let label = plot::curve_label(&task, &model.params);
                    sweep::CurveInfo { case: c, task, label }
                })
                .collect();
            sweep::ShardManifest {
                format: 1,
                shard,
                scenario: scenario.name.clone(),
                file: scenario.path.display().to_string(),
                sha256: sweep::sha256_file(&scenario.path)?,
                cases_total: scenario.cases.len(),
                cases: plan.cases.clone(),
                recorded: plan.record.clone(),
                options: plan.options.clone(),
                plot: plot::plot_spec(scenario, degrees(scenario)),
                curves,
            }
            .write(&partial)?;
        }
        let (results, simulations) = self.table.into_iter().unzip();
        Ok(Finished {
            scenario,
            partial,
            final_dir: out.join(&scenario.name),
            cases: plan.cases.clone(),
            table: ScenarioEvaluation { scenario, results, simulations },
            fails_run: self.fails_run,
            unbounded: self.unbounded,
        })
    }
}

/// The header line of `eta.csv` (what [`ScenarioEvaluation::eta_csv`] writes first).
pub(crate) const ETA_CSV_HEADER: &str = "case,task,params,index,s,eta,status,solve_us,modes,t_s,s_dot,s_ddot\n";

/// Renames a completed `partial` folder to `final_dir`, replacing what was
/// there: only `OUT/<name>` is ever replaced (the name is a plain file name,
/// grasp-scene checks it).
pub(crate) fn replace_dir(partial: &Path, final_dir: &Path) -> anyhow::Result<()> {
    if final_dir.exists() {
        std::fs::remove_dir_all(final_dir).with_context(|| format!("replacing {}", final_dir.display()))?;
    }
    std::fs::rename(partial, final_dir)
        .with_context(|| format!("renaming {} to {}", partial.display(), final_dir.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_eta_csv_header_is_the_pipelines() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/drawer.toml");
        let scenario = Scenario::load(&path).unwrap();
        let none = ScenarioEvaluation { scenario: &scenario, results: Vec::new(), simulations: Vec::new() };
        assert_eq!(none.eta_csv(), ETA_CSV_HEADER);
    }
}
