//! What `harness plan` writes, in `OUT/<scenario>/plan/`: `candidates.csv.gz`
//! (every candidate: where each finger touches, per task `eta*`, status and
//! argmin), `ranking.json` (the best `K` per task, the status counts, the
//! simulation verdict of each best), `best_<task>.toml` (the best placement
//! as a scenario file `harness run` reads as it is), `map.png` and the map as
//! a Rerun recording (`map.rrd`) and an MCAP log (`map.mcap`). The folder is
//! staged and swapped into place under the scenario folder's lock. The table
//! is streamed: only the best `K` per task are kept.

mod best;
mod map;
mod table;

use std::io::Write;
use std::path::Path;
use std::time::Instant;

use grasp_io::{OutputLock, StagedDir};
use grasp_pipeline::CaseSimStatus;
use grasp_plan::{Candidate, Planner, Ranking, RefineMethod, RefineSettings, Refined};
use grasp_scene::{format_value, Scenario};
use serde_json::json;

pub use map::MAP_POINTS;

use crate::error::OutputError;

/// The options of `harness plan` that shape its outputs.
#[derive(Clone, Debug)]
pub struct PlanOutputOptions {
    /// How many of the best per task to keep.
    pub top: usize,
    /// Stream every candidate as JSON (file order) to the caller's writer.
    pub json: bool,
    /// Run the simulation check of each best placement.
    pub simulate: bool,
    /// Write the map's recordings (`map.rrd`, `map.mcap`).
    pub log: bool,
    /// Refine the best `top` of each task, and how.
    pub refine: Option<RefineMethod>,
    /// The candidates were sampled from the scenario's `[plan]`: refining keeps each
    /// sampled finger in its region.
    pub sampled: bool,
}

/// What a plan found, for the caller's table.
pub struct PlanOutcome {
    /// The scenario's tasks.
    pub tasks: Vec<String>,
    /// The best `K` per task and the status counts.
    pub ranking: Ranking,
    /// Per task, what `ranking.json` holds of it.
    pub reports: Vec<serde_json::Value>,
    /// A best placement's simulation check failed.
    pub check_failed: bool,
    /// `candidates x poses x tasks`.
    pub solves: usize,
    /// Wall time of the candidates' evaluation, s.
    pub wall_s: f64,
    /// With `--refine`: placements refined, whole-motion evaluations, wall time (s).
    pub refined: Option<(usize, usize, f64)>,
}

/// The variant's label (`x_c=0.1,y=2`, as in case ids).
#[must_use]
pub fn variant_label(s: &Scenario, v: usize) -> String {
    let m = &s.variants[v];
    s.parameters.iter().map(|p| format!("{}={}", p.name, format_value(m.params[&p.name]))).collect::<Vec<_>>().join(",")
}

/// Evaluates and ranks `candidates` and writes the plan's folder under `out`;
/// with `options.json` every candidate is streamed to `json_out` as it is
/// evaluated (a failed write there is a standard-output error).
pub fn write_plan(
    out: &Path,
    scenario: &Scenario,
    variant: usize,
    planner: &Planner<'_>,
    candidates: &[Candidate],
    options: &PlanOutputOptions,
    json_out: &mut dyn Write,
) -> Result<PlanOutcome, OutputError> {
    let scenario_dir = out.join(&scenario.name);
    std::fs::create_dir_all(out).map_err(grasp_io::writing(out))?;
    let lock = OutputLock::acquire(&scenario_dir)?;
    let staged = StagedDir::create_under(&scenario_dir.join("plan"), &lock)?;
    let outcome = fill(staged.path(), scenario, variant, planner, candidates, options, json_out)?;
    staged.commit()?;
    Ok(outcome)
}

fn stdout_error(e: &std::io::Error) -> OutputError {
    OutputError::Io(grasp_io::stdio::stream_error("standard output", e))
}

fn fill(
    dir: &Path,
    scenario: &Scenario,
    variant: usize,
    planner: &Planner<'_>,
    candidates: &[Candidate],
    options: &PlanOutputOptions,
    json_out: &mut dyn Write,
) -> Result<PlanOutcome, OutputError> {
    let tasks = planner.tasks();
    let model = planner.model();
    let finger_names: Vec<String> = model.fingers.iter().map(|f| f.contact.name.clone()).collect();
    let mut csv = table::CandidatesCsv::create(&dir.join(table::CANDIDATES_FILE_NAME), &finger_names, &tasks)?;
    let mut ranking = Ranking::new(options.top, tasks.len());
    let logging = options.log && scenario.output.record && (scenario.output.mcap || map::log_rerun(scenario));
    let mut maps = map::MapPoints::default();
    let started = Instant::now();
    let mut first = true;
    let mut failure: Option<OutputError> = None;
    if options.json {
        json_out.write_all(b"[").map_err(|e| stdout_error(&e))?;
    }
    planner.evaluate_streamed(candidates, |o| {
        ranking.add(&o);
        maps.add(&o, &candidates[o.index], logging);
        let r = csv.row(&o, finger_names.len()).and_then(|()| {
            if options.json {
                let sep = if first { "\n  " } else { ",\n  " };
                write!(json_out, "{sep}{}", table::outcome_json(&o)).map_err(|e| stdout_error(&e))
            } else {
                Ok(())
            }
        });
        first = false;
        if let Err(e) = r {
            failure.get_or_insert(e);
        }
        Ok(())
    })?;
    let wall_s = started.elapsed().as_secs_f64();
    if let Some(e) = failure {
        return Err(e);
    }
    csv.finish()?;
    if options.json {
        writeln!(json_out, "{}]", if first { "" } else { "\n" })
            .and_then(|()| json_out.flush())
            .map_err(|e| stdout_error(&e))?;
    }
    let solves = candidates.len() * planner.pose_count() * tasks.len();
    let refine_settings = RefineSettings {
        method: options.refine.unwrap_or_default(),
        in_plan_regions: options.sampled,
        ..RefineSettings::default()
    };
    let (refined, refine_stats) = if options.refine.is_some() {
        let started = Instant::now();
        let refined = planner.refine_all(&ranking.best, &refine_settings)?;
        let evaluations: usize = refined.iter().flatten().map(|r| r.evaluations).sum();
        let placements = refined.iter().map(Vec::len).sum::<usize>();
        (Some(refined), Some((placements, evaluations, started.elapsed().as_secs_f64())))
    } else {
        (None, None)
    };
    let mut check_failed = false;
    let mut reports = Vec::new();
    for (t, task) in tasks.iter().enumerate() {
        let refined_t: Option<&[Refined]> = refined.as_ref().map(|r| r[t].as_slice());
        let mut report = best::task_report(task, t, &ranking, refined_t, &refine_settings);
        if let Some(b) = grasp_plan::best_placement(&ranking.best[t], refined_t) {
            let (file_name, verdict) = best::write_best(dir, scenario, variant, task, &b, options.simulate)?;
            report["best_scenario"] = json!(file_name);
            if let Some(v) = verdict {
                check_failed |= v == CaseSimStatus::Failed;
                report["simulation"] = json!(v);
            }
        }
        reports.push(report);
    }
    let ranking_json = json!({
        "scenario": scenario.name,
        "variant": variant_label(scenario, variant),
        "candidates": candidates.len(),
        "poses": planner.pose_count(),
        "tasks": reports,
    });
    let text = serde_json::to_string_pretty(&ranking_json).map_err(OutputError::json("ranking.json"))? + "\n";
    grasp_io::write_file(&dir.join("ranking.json"), text.as_bytes())?;
    maps.write(dir, scenario, variant, &tasks, &ranking, logging)?;
    Ok(PlanOutcome { tasks, ranking, reports, check_failed, solves, wall_s, refined: refine_stats })
}
