//! Each task's entry of `ranking.json`, and its best placement written as a
//! runnable scenario (`best_<task>.toml`) with its simulation check.

use std::path::Path;

use grasp_pipeline::{CaseSimStatus, EvaluateOptions};
use grasp_plan::{file_safe, placement_scenario, BestPlacement, PlacedFinger, Ranking, RefineSettings, Refined};
use grasp_scene::Scenario;
use serde_json::json;

use crate::error::OutputError;

fn v3(v: &nalgebra::Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// Where each finger is, for `ranking.json`.
fn fingers_json(fingers: &[PlacedFinger]) -> Vec<serde_json::Value> {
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

/// Task `t`'s entry of `ranking.json` (without its best scenario and simulation).
pub(super) fn task_report(
    task: &str,
    t: usize,
    ranking: &Ranking,
    refined: Option<&[Refined]>,
    settings: &RefineSettings,
) -> serde_json::Value {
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
    if let Some(r) = refined {
        report["refine"] = json!(settings);
        report["refined"] = json!(r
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
                "stopped": r.stopped,
                "fingers": fingers_json(&r.fingers),
            }))
            .collect::<Vec<_>>());
    }
    report
}

/// Writes `best_<task>.toml` into `dir`; with `simulate`, runs its
/// simulation check as `harness run` would. Returns the file's name and the verdict.
pub(super) fn write_best(
    dir: &Path,
    scenario: &Scenario,
    variant: usize,
    task: &str,
    best: &BestPlacement<'_>,
    simulate: bool,
) -> Result<(String, Option<CaseSimStatus>), OutputError> {
    let BestPlacement { id, eta, fingers } = best;
    let name = format!("{}_best_{}", scenario.name, file_safe(task));
    let file_name = format!("best_{}.toml", file_safe(task));
    let header = format!(
        "Written by `harness plan {}`: the best placement for task {task:?} (candidate {id:?}, eta* = {eta}).\nRun it as it is: harness run {file_name}",
        scenario.path.display(),
    );
    let file = placement_scenario(scenario, variant, fingers, &name, &header)?;
    // the URDF and mesh files it reads, beside it under the names it gives them
    for (rel, source) in &file.assets {
        let copy = dir.join(rel);
        let bytes = std::fs::read(source).map_err(|e| grasp_io::IoError::read(source, &e))?;
        if let Some(parent) = copy.parent() {
            std::fs::create_dir_all(parent).map_err(|e| grasp_io::IoError::write(parent, &e))?;
        }
        grasp_io::write_file(&copy, &bytes)?;
    }
    let path = dir.join(&file_name);
    grasp_io::write_file(&path, file.text.as_bytes())?;
    let verdict = if simulate { Some(simulate_best(&path, task)?) } else { None };
    Ok((file_name, verdict))
}

/// The simulation check of a best placement (its case of `task`), as `harness run` would.
fn simulate_best(path: &Path, task: &str) -> Result<CaseSimStatus, OutputError> {
    let best = Scenario::load(path)?;
    let i = best.cases.iter().position(|c| best.variants[c.variant].tasks[c.task].name == task).unwrap_or(0);
    let evaluation =
        grasp_pipeline::evaluate_scenario_cases_with(&best, i..i + 1, &EvaluateOptions::default(), |_| {})?;
    Ok(evaluation.simulations[0].report.status)
}
