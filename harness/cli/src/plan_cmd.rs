//! `harness plan SCENARIO [--candidates FILE] [--variant PARAMS] [--top K] [--json] [--out DIR] [--no-sim] [--no-log] [--refine]`
//! (SPEC section 11): candidate placements from a file or from the
//! scenario's `[plan]` table, each evaluated over the whole motion for every
//! task by `grasp-plan`, ranked by `eta*`.
//!
//! Outputs go to `OUT/<scenario>/plan/`: `candidates.csv.gz` (every
//! candidate: where each finger touches, per task `eta*`, status and argmin),
//! `ranking.json` (the best `K` per task, the status counts, the simulation
//! verdict of each best), `best_<task>.toml` (the best placement as a
//! scenario file `harness run` reads as it is), `map.png` and the map as a
//! Rerun recording (`map.rrd`) and an MCAP log (`map.mcap`; both skipped with
//! `--no-log` or the scenario's `[output]` switches). They are
//! written into `OUT/<scenario>/.plan.partial` and renamed when complete.
//! The table is streamed: only the best `K` per task are kept. With
//! `--refine` those are refined by a local search (`grasp_plan::refine`):
//! `ranking.json` gives each one's gain over its sample, and the best
//! placement written is the best refined one.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use flate2::write::GzEncoder;
use grasp_metric::MetricSettings;
use grasp_pipeline::{CaseSimStatus, EvaluateOptions};
use grasp_plan::{file_safe, placement_scenario, CandidateOutcome, Planner, Ranking};
use grasp_scene::{format_value, Scenario};
use serde_json::json;

use crate::{exit, BadInput};

/// Options of `harness plan`.
pub struct PlanOptions {
    /// The scenario file.
    pub scenario: PathBuf,
    /// A candidates file (JSON); `None`: sample from `[plan]`.
    pub candidates: Option<PathBuf>,
    /// The variant (`x_c=0.1`) of a scenario with swept parameters.
    pub variant: Option<String>,
    /// How many of the best per task to keep and print.
    pub top: usize,
    /// Print every candidate as JSON (file order) instead of the table.
    pub json: bool,
    /// Output directory.
    pub out: PathBuf,
    /// Skip the simulation check of the best placements.
    pub no_sim: bool,
    /// Skip the recordings (`map.rrd`, `map.mcap`).
    pub no_log: bool,
    /// Refine the best `top` of each task ([`grasp_plan::RefineSettings`]).
    pub refine: bool,
}

/// The variants of a scenario by label (`x_c=0.1,y=2`, as in case ids).
fn variant_label(s: &Scenario, v: usize) -> String {
    let m = &s.variants[v];
    s.parameters.iter().map(|p| format!("{}={}", p.name, format_value(m.params[&p.name]))).collect::<Vec<_>>().join(",")
}

fn choose_variant(s: &Scenario, asked: Option<&str>) -> anyhow::Result<usize> {
    let labels: Vec<String> = (0..s.variants.len()).map(|v| variant_label(s, v)).collect();
    match asked {
        None if s.variants.len() == 1 => Ok(0),
        None => Err(BadInput(anyhow::anyhow!(
            "{}: the scenario sweeps parameters ({} variants); plan places the fingers of one: give --variant, one of {:?}",
            s.path.display(),
            labels.len(),
            labels
        ))
        .into()),
        Some(a) => labels.iter().position(|l| l == a).ok_or_else(|| {
            BadInput(anyhow::anyhow!("--variant {a:?}: the scenario's variants are {labels:?}")).into()
        }),
    }
}

fn num(x: Option<f64>) -> String {
    x.map(|v| format!("{v}")).unwrap_or_default()
}

/// The header of `candidates.csv.gz`.
fn csv_header(fingers: &[String], tasks: &[String]) -> String {
    let mut cols = vec!["id".to_string()];
    for f in fingers {
        for c in ["x_m", "y_m", "z_m", "nx", "ny", "nz"] {
            cols.push(format!("{f}_{c}"));
        }
    }
    for t in tasks {
        for c in ["eta", "status", "argmin", "argmin_s"] {
            cols.push(format!("{t}_{c}"));
        }
    }
    cols.push("note".into());
    cols.join(",")
}

fn csv_row(o: &CandidateOutcome, n_fingers: usize) -> String {
    let mut cols = vec![o.id.clone()];
    for i in 0..n_fingers {
        match o.fingers.get(i) {
            Some(f) => {
                cols.extend(f.contact_m.iter().map(|v| format!("{v}")));
                cols.extend(f.normal.iter().map(|v| format!("{v}")));
            }
            None => cols.extend(std::iter::repeat_n(String::new(), 6)),
        }
    }
    for t in &o.tasks {
        cols.push(num(t.eta));
        cols.push(t.status.name().into());
        cols.push(t.argmin.map(|k| k.to_string()).unwrap_or_default());
        cols.push(num(t.argmin_s));
    }
    cols.push(o.message.as_ref().map(|m| format!("\"{}\"", m.replace('"', "\"\""))).unwrap_or_default());
    cols.join(",")
}

fn outcome_json(o: &CandidateOutcome) -> serde_json::Value {
    let tasks: serde_json::Map<String, serde_json::Value> = o
        .tasks
        .iter()
        .map(|t| {
            (t.task.clone(), json!({"eta": t.eta, "status": t.status, "argmin": t.argmin, "argmin_s": t.argmin_s}))
        })
        .collect();
    let mut v = json!({"id": o.id, "tasks": tasks});
    if let Some(m) = &o.message {
        v["message"] = json!(m);
    }
    v
}

/// `harness plan`.
pub fn run(opts: &PlanOptions) -> anyhow::Result<u8> {
    let scenario = Scenario::load(&opts.scenario)?;
    if opts.top == 0 {
        return Err(BadInput(anyhow::anyhow!("--top: give at least 1")).into());
    }
    let variant = choose_variant(&scenario, opts.variant.as_deref())?;
    let planner = Planner::new(&scenario, variant, MetricSettings::default());
    let model = planner.model();
    let (candidates, sampled_note) = match &opts.candidates {
        Some(file) => (grasp_plan::read_candidates(file, model)?, None),
        None => match grasp_plan::sample_candidates(&scenario, variant)? {
            Some(s) => {
                let note = format!(
                    "{} candidates sampled from [plan] (seed {}); {} pairs outside the aperture range dropped",
                    s.candidates.len(),
                    model.plan.as_ref().map_or(0, |p| p.seed),
                    s.outside_aperture
                );
                (s.candidates, Some(note))
            }
            None => {
                return Err(BadInput(anyhow::anyhow!(
                    "{}: no [plan] table to sample candidates from: add one (README: Where to grasp) or give --candidates FILE",
                    scenario.path.display()
                ))
                .into())
            }
        },
    };
    if let Some(n) = &sampled_note {
        eprintln!("{n}");
    }
    let tasks = planner.tasks();
    let finger_names: Vec<String> = model.fingers.iter().map(|f| f.contact.name.clone()).collect();

    let scenario_dir = opts.out.join(&scenario.name);
    let partial = scenario_dir.join(".plan.partial");
    let final_dir = scenario_dir.join("plan");
    if partial.exists() {
        std::fs::remove_dir_all(&partial).with_context(|| format!("removing {}", partial.display()))?;
    }
    std::fs::create_dir_all(&partial).with_context(|| format!("creating {}", partial.display()))?;
    let written = write_plan(opts, &scenario, variant, &planner, &candidates, &tasks, &finger_names, &partial);
    match written {
        Ok(code) => {
            crate::run_cmd::replace_dir(&partial, &final_dir)?;
            Ok(code)
        }
        Err(e) => {
            let _ = std::fs::remove_dir_all(&partial);
            Err(e)
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn write_plan(
    opts: &PlanOptions,
    scenario: &Scenario,
    variant: usize,
    planner: &Planner<'_>,
    candidates: &[grasp_plan::Candidate],
    tasks: &[String],
    finger_names: &[String],
    partial: &Path,
) -> anyhow::Result<u8> {
    let csv_path = partial.join("candidates.csv.gz");
    let file = std::fs::File::create(&csv_path).with_context(|| format!("creating {}", csv_path.display()))?;
    let mut csv = GzEncoder::new(std::io::BufWriter::new(file), flate2::Compression::new(3));
    writeln!(csv, "{}", csv_header(finger_names, tasks))?;
    let mut ranking = Ranking::new(opts.top, tasks.len());
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    if opts.json {
        write!(out, "[")?;
    }
    let mut map_points: Vec<(nalgebra::Vector3<f64>, Vec<Option<f64>>)> = Vec::new();
    let logging = !opts.no_log && scenario.output.record && (scenario.output.mcap || log_rerun(scenario));
    let mut map_candidates: Vec<grasp_record::PlanMapCandidate> = Vec::new();
    let started = Instant::now();
    let mut first = true;
    let mut io_error: Option<anyhow::Error> = None;
    planner.evaluate_streamed(candidates, |o| {
        ranking.add(&o);
        if map_points.len() < MAP_POINTS {
            if let Some(f) = o.fingers.iter().find(|f| f.moved) {
                map_points.push((f.contact_m, o.tasks.iter().map(|t| t.eta).collect()));
            }
        }
        if logging && map_candidates.len() < MAP_POINTS {
            map_candidates.push(map_candidate(&o, &candidates[o.index]));
        }
        let r = writeln!(csv, "{}", csv_row(&o, finger_names.len())).and_then(|()| {
            if opts.json {
                let sep = if first { "\n  " } else { ",\n  " };
                write!(out, "{sep}{}", outcome_json(&o))
            } else {
                Ok(())
            }
        });
        first = false;
        if let Err(e) = r {
            io_error.get_or_insert(e.into());
        }
        Ok(())
    })?;
    let wall_s = started.elapsed().as_secs_f64();
    if let Some(e) = io_error {
        return Err(e.context("writing the plan's table"));
    }
    csv.finish().with_context(|| format!("writing {}", csv_path.display()))?.flush()?;
    if opts.json {
        writeln!(out, "{}]", if first { "" } else { "\n" })?;
    }
    out.flush()?;
    drop(out);
    let solves = candidates.len() * planner.pose_count() * tasks.len();
    eprintln!(
        "plan {}: {} candidates x {} poses x {} tasks = {} solves in {:.2} s ({:.0} solves/s)",
        scenario.name,
        candidates.len(),
        planner.pose_count(),
        tasks.len(),
        solves,
        wall_s,
        solves as f64 / wall_s.max(1e-9)
    );

    let refine_settings = grasp_plan::RefineSettings::default();
    let refined = if opts.refine {
        let started = Instant::now();
        let refined = planner.refine_all(&ranking.best, &refine_settings)?;
        let evaluations: usize = refined.iter().flatten().map(|r| r.evaluations).sum();
        eprintln!(
            "refine {}: {} placements, {evaluations} whole-motion evaluations in {:.2} s",
            scenario.name,
            refined.iter().map(Vec::len).sum::<usize>(),
            started.elapsed().as_secs_f64()
        );
        Some(refined)
    } else {
        None
    };

    // the best placement of each task as a scenario file, and its simulation check
    let mut task_reports = Vec::new();
    let mut code = exit::OK;
    for (t, task) in tasks.iter().enumerate() {
        let best = grasp_plan::best_placement(&ranking.best[t], refined.as_ref().map(|r| r[t].as_slice()));
        let mut report = json!({
            "task": task,
            "counts": ranking.counts[t],
            "eta_positive": ranking.positive[t],
            "best": ranking.best[t].iter().enumerate().map(|(rank, r)| json!({
                "rank": rank + 1,
                "id": r.id,
                "index": r.index,
                "eta": r.eta,
                "argmin": r.argmin,
                "argmin_s": r.argmin_s,
                "fingers": fingers_json(&r.fingers),
            })).collect::<Vec<_>>(),
        });
        if let Some(r) = refined.as_ref() {
            report["refine"] = json!(refine_settings);
            report["refined"] = json!(r[t]
                .iter()
                .enumerate()
                .map(|(rank, r)| json!({
                    "rank": rank + 1,
                    "from": r.from.id,
                    "eta_sample": r.from.eta,
                    "eta": r.eta,
                    "gain": r.gain(),
                    "argmin": r.argmin,
                    "argmin_s": r.argmin_s,
                    "evaluations": r.evaluations,
                    "moves": r.moves,
                    "final_step_m": r.final_step_m,
                    "fingers": fingers_json(&r.fingers),
                }))
                .collect::<Vec<_>>());
        }
        if let Some(grasp_plan::BestPlacement { id, eta, fingers }) = best {
            let name = format!("{}_best_{}", scenario.name, file_safe(task));
            let file_name = format!("best_{}.toml", file_safe(task));
            let header = format!(
                "Written by `harness plan {}`: the best placement for task {task:?} (candidate {id:?}, eta* = {eta}).\nRun it as it is: harness run {file_name}",
                scenario.path.display(),
            );
            let text = placement_scenario(scenario, variant, fingers, &name, &header)?;
            let path = partial.join(&file_name);
            std::fs::write(&path, &text).with_context(|| format!("writing {}", path.display()))?;
            report["best_scenario"] = json!(file_name);
            if !opts.no_sim {
                let verdict = simulate_best(&path, task)?;
                if verdict == CaseSimStatus::Failed {
                    code = exit::CHECK_FAILED;
                }
                report["simulation"] = json!(verdict);
            }
        }
        task_reports.push(report);
    }
    let ranking_json = json!({
        "scenario": scenario.name,
        "variant": variant_label(scenario, variant),
        "candidates": candidates.len(),
        "poses": planner.pose_count(),
        "tasks": task_reports,
    });
    let path = partial.join("ranking.json");
    std::fs::write(&path, serde_json::to_string_pretty(&ranking_json)? + "\n")
        .with_context(|| format!("writing {}", path.display()))?;
    crate::plan_map::write_map_png(&partial.join("map.png"), scenario, variant, tasks, &map_points, &ranking)?;
    if logging {
        let map = plan_map(scenario, variant, tasks, map_candidates, &ranking);
        if scenario.output.mcap {
            grasp_record::write_plan_mcap(partial, &map)?;
        }
        #[cfg(feature = "rerun")]
        if scenario.output.rerun {
            grasp_rerun::write_plan_rrd(partial, &map)?;
        }
    }
    if !opts.json {
        print_table(tasks, &ranking, &task_reports);
    }
    Ok(code)
}

/// Where each finger is, for `ranking.json`.
fn fingers_json(fingers: &[grasp_plan::PlacedFinger]) -> Vec<serde_json::Value> {
    fingers
        .iter()
        .map(|f| {
            json!({
                "name": f.name,
                "moved": f.moved,
                "at": v3(&f.at_m),
                "approach": v3(&f.approach),
                "contact": v3(&f.contact_m),
                "normal": v3(&f.normal),
            })
        })
        .collect()
}

/// Whether this build writes Rerun recordings the scenario asks for.
fn log_rerun(scenario: &Scenario) -> bool {
    cfg!(feature = "rerun") && scenario.output.rerun
}

fn v3(v: &nalgebra::Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// A candidate on the recorded map: the fingertips it moved (where the contact was found, or
/// where it asked for them when its placement failed) and its `eta*` per task.
fn map_candidate(o: &CandidateOutcome, c: &grasp_plan::Candidate) -> grasp_record::PlanMapCandidate {
    let found: Vec<[f64; 3]> = o.fingers.iter().filter(|f| f.moved).map(|f| v3(&f.contact_m)).collect();
    let points_m = if o.fingers.is_empty() { c.fingers.iter().map(|f| v3(&f.at_m)).collect() } else { found };
    grasp_record::PlanMapCandidate { id: o.id.clone(), points_m, etas: o.tasks.iter().map(|t| t.eta).collect() }
}

/// The map `map.mcap` and `map.rrd` draw.
fn plan_map(
    scenario: &Scenario,
    variant: usize,
    tasks: &[String],
    candidates: Vec<grasp_record::PlanMapCandidate>,
    ranking: &Ranking,
) -> grasp_record::PlanMap {
    let units = crate::plan_map::task_units(scenario, tasks);
    let tasks = tasks
        .iter()
        .enumerate()
        .map(|(t, name)| {
            let range = candidates.iter().filter_map(|c| c.etas.get(t).copied().flatten()).fold(None, |r, e| {
                Some(match r {
                    None => (e, e),
                    Some((lo, hi)) => (f64::min(lo, e), f64::max(hi, e)),
                })
            });
            grasp_record::PlanMapTask {
                name: name.clone(),
                unit: units[t].clone(),
                eta_range: range,
                best: ranking.best[t]
                    .iter()
                    .enumerate()
                    .map(|(k, r)| {
                        let moved: Vec<_> = r.fingers.iter().filter(|f| f.moved).collect();
                        grasp_record::PlanMapBest {
                            rank: k + 1,
                            id: r.id.clone(),
                            eta: r.eta,
                            contacts_m: moved.iter().map(|f| v3(&f.contact_m)).collect(),
                            approaches: moved.iter().map(|f| v3(&f.approach)).collect(),
                        }
                    })
                    .collect(),
            }
        })
        .collect();
    grasp_record::PlanMap {
        scenario: scenario.name.clone(),
        variant: variant_label(scenario, variant),
        shapes: grasp_record::scene_record(&scenario.variants[variant]).object.shapes,
        tasks,
        candidates,
    }
}

/// The surface points the map draws, at most.
const MAP_POINTS: usize = 200_000;

/// The simulation check of a best placement (its case of `task`), as `harness run` would.
fn simulate_best(path: &Path, task: &str) -> anyhow::Result<CaseSimStatus> {
    let best = Scenario::load(path).with_context(|| format!("reading back {}", path.display()))?;
    let i = best.cases.iter().position(|c| best.variants[c.variant].tasks[c.task].name == task).unwrap_or(0);
    let evaluation =
        grasp_pipeline::evaluate_scenario_cases_with(&best, i..i + 1, &EvaluateOptions::default(), |_| {})?;
    Ok(evaluation.simulations[0].report.status)
}

fn print_table(tasks: &[String], ranking: &Ranking, reports: &[serde_json::Value]) {
    for (t, task) in tasks.iter().enumerate() {
        let counts: Vec<String> =
            ranking.counts[t].iter().filter(|(_, n)| **n > 0).map(|(k, n)| format!("{n} {k}")).collect();
        println!("task {task}: {}; {} keep eta* > 0 over the whole motion", counts.join(", "), ranking.positive[t]);
        println!("  {:>4}  {:<12} {:>12}  {:>8}  fingers (contact in {{b}}, m)", "rank", "id", "eta*", "argmin");
        for (k, r) in ranking.best[t].iter().enumerate() {
            let fingers: Vec<String> = r
                .fingers
                .iter()
                .filter(|f| f.moved)
                .map(|f| format!("{} ({:.4}, {:.4}, {:.4})", f.name, f.contact_m.x, f.contact_m.y, f.contact_m.z))
                .collect();
            let argmin = r.argmin.map(|a| a.to_string()).unwrap_or_default();
            println!("  {:>4}  {:<12} {:>12.6}  {:>8}  {}", k + 1, r.id, r.eta, argmin, fingers.join("  "));
        }
        if let Some(refined) = reports[t].get("refined").and_then(|v| v.as_array()) {
            for r in refined.iter().take(3) {
                let f = |k: &str| r[k].as_f64().unwrap_or(f64::NAN);
                println!(
                    "  refined {:<12} eta* {:.6} -> {:.6} ({:+.6}) in {} evaluations, {} moves",
                    r["from"].as_str().unwrap_or(""),
                    f("eta_sample"),
                    f("eta"),
                    f("gain"),
                    r["evaluations"],
                    r["moves"]
                );
            }
        }
        if let Some(file) = reports[t].get("best_scenario").and_then(|v| v.as_str()) {
            let sim = reports[t]
                .get("simulation")
                .map_or("not run (--no-sim)".to_string(), |v| v.as_str().unwrap_or("unknown").to_string());
            println!("  best placement: {file}, simulation check: {sim}");
        }
    }
}
