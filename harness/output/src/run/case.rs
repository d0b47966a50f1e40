//! One case's outputs, formatted on the thread that evaluated it.

use std::path::{Path, PathBuf};

use grasp_metric::problem_to_toml;
use grasp_pipeline::{case_dir_name, CaseReport, CaseSimulation, ScenarioEvaluation, TaskScrewReport};
use grasp_scene::{CaseResult, Scenario};

use super::layout::{RunLayout, ScenarioLayout};
use crate::error::OutputError;
use crate::plot::Curve;
use crate::{eta_csv, poses, results};

/// One case's outputs, in the order of the run.
pub struct CaseOut {
    /// The scenario's position among the run's.
    pub scenario: usize,
    /// Its entry of `results.json`'s `cases`.
    pub json: String,
    /// Its rows of `poses.csv.gz`.
    pub pose_rows: String,
    /// Its rows of `eta.csv` (none with `--compact`).
    pub eta_rows: Option<String>,
    /// A check that was expected to pass failed.
    pub fails_run: bool,
    /// The warning of an unbounded pose.
    pub unbounded: Option<String>,
    /// Its curve, when plotted.
    pub curve: Option<Curve>,
    /// The whole case, for the recordings.
    pub record: Option<(CaseResult, CaseSimulation)>,
    /// The whole case, for the summary table.
    pub table: Option<(CaseResult, CaseSimulation)>,
}

impl RunLayout<'_> {
    /// Formats case `case` of `scenario` (see [`crate::run`]); `staging` are
    /// the scenarios' staged folders ([`super::RunWriter::staging_dirs`]),
    /// where `--dump-problems` writes.
    pub fn format(
        &self,
        staging: &[PathBuf],
        scenario: &Scenario,
        case: usize,
        result: CaseResult,
        simulation: CaseSimulation,
    ) -> Result<CaseOut, OutputError> {
        let k = self.index_of(scenario);
        self.scenarios[k].format(&staging[k], case, result, simulation, self.options.zero_timings)
    }
}

impl ScenarioLayout<'_> {
    fn format(
        &self,
        staging: &Path,
        case: usize,
        mut result: CaseResult,
        simulation: CaseSimulation,
        zero_timings: bool,
    ) -> Result<CaseOut, OutputError> {
        let scenario = self.scenario;
        if zero_timings {
            for p in &mut result.poses {
                p.solution.solve_us = 0.0;
            }
        }
        if self.options.dump_problems {
            dump_problems(staging, scenario, &result)?;
        }
        let mut pose_rows = String::with_capacity(result.poses.len() * 48);
        poses::case_rows(case, &result, &self.wrench_fingers, &mut pose_rows);
        let task_screw = TaskScrewReport::of_case(scenario, &scenario.cases[case])
            .ok_or_else(|| OutputError::bad(format!("{}: a case without a task or a pose", scenario.path.display())))?;
        let report = if self.options.compact {
            CaseReport {
                id: result.id.clone(),
                params: result.params.clone(),
                task: result.task.clone(),
                task_screw,
                poses: Vec::new(),
                global: result.global.clone(),
                global_gradients: grasp_pipeline::GlobalGradients::of_case(&result),
                simulation: simulation.report.clone(),
            }
        } else {
            CaseReport::new(&result, task_screw, simulation.report.clone())
        };
        let json = if zero_timings {
            let mut v = serde_json::to_value(&report).map_err(OutputError::json("a case of results.json"))?;
            results::zero_timings(&mut v);
            results::case_value_json(&v)?
        } else {
            results::case_json(&report)?
        };
        let curve = self.plotted.binary_search(&case).is_ok().then(|| Curve::of(case, &result));
        let eta_rows = (!self.options.compact).then(|| {
            let mut rows = String::new();
            eta_csv::case_rows(&result, &mut rows);
            rows
        });
        // one case as an evaluation: its warnings and verdict by the library's rules
        let mut one = ScenarioEvaluation { scenario, results: vec![result], simulations: vec![simulation] };
        let unbounded = one.unbounded_warnings().into_iter().next();
        let fails_run = one.fails_run();
        let kept = (one.results.swap_remove(0), one.simulations.swap_remove(0));
        let record = self.record.contains(&case).then(|| kept.clone());
        let table = self.table.contains(&case).then_some(kept);
        Ok(CaseOut { scenario: self.index, json, pose_rows, eta_rows, fails_run, unbounded, curve, record, table })
    }
}

/// `problems/<case>/pose_NNN.toml` of every pose (`--dump-problems`).
fn dump_problems(staging: &Path, scenario: &Scenario, result: &CaseResult) -> Result<(), OutputError> {
    let dir = staging.join("problems").join(case_dir_name(&result.id));
    std::fs::create_dir_all(&dir).map_err(grasp_io::writing(&dir))?;
    for p in &result.poses {
        let head = format!("# {} case {} pose {} (s = {})\n", scenario.name, result.id, p.index, p.s);
        let path = dir.join(format!("pose_{:03}.toml", p.index));
        grasp_io::write_file(&path, (head + &problem_to_toml(&p.problem)).as_bytes())?;
    }
    Ok(())
}
