//! The case loop: every case of a scenario through the metric (grasp-scene
//! compiles each pose, grasp-metric solves it) and then, unless turned off,
//! the simulation check ([`crate::simulate_case`]).

use std::path::{Path, PathBuf};

use grasp_metric::MetricStatus;
use grasp_scene::{Case, CaseResult, Scenario};
use rayon::prelude::*;

use crate::case::{evaluate_one, EvaluateOptions};
use crate::error::PipelineError;
use crate::report::{CaseReport, RecordingReport, ScenarioReport, TaskScrewReport};
use crate::simulate::CaseSimulation;

/// The name of the results file in a scenario's output folder.
pub const RESULTS_FILE_NAME: &str = "results.json";

/// A scenario evaluated: per case, the metric's results and the simulation check.
#[derive(Debug)]
pub struct ScenarioEvaluation<'a> {
    /// The scenario.
    pub scenario: &'a Scenario,
    /// Per case, in the scenario's order.
    pub results: Vec<CaseResult>,
    /// Per case, in the same order.
    pub simulations: Vec<CaseSimulation>,
}

/// Evaluates every case of a scenario.
pub fn evaluate_scenario<'a>(
    scenario: &'a Scenario,
    options: &EvaluateOptions,
) -> Result<ScenarioEvaluation<'a>, PipelineError> {
    evaluate_scenario_with(scenario, options, |_| {})
}

/// [`evaluate_scenario`], calling `on_case` as each case starts (for
/// progress; cases run in parallel on every core of rayon's pool, so the
/// calls may come from several threads and in any order). The results are
/// in the scenario's order and identical whatever the number of threads:
/// each case has a solver of its own.
pub fn evaluate_scenario_with<'a>(
    scenario: &'a Scenario,
    options: &EvaluateOptions,
    on_case: impl Fn(&Case) + Sync,
) -> Result<ScenarioEvaluation<'a>, PipelineError> {
    evaluate_scenario_cases_with(scenario, 0..scenario.cases.len(), options, on_case)
}

/// [`evaluate_scenario_with`] for the cases `cases` of the scenario only (a
/// shard's slice, `harness check --shard`).
pub fn evaluate_scenario_cases_with<'a>(
    scenario: &'a Scenario,
    cases: std::ops::Range<usize>,
    options: &EvaluateOptions,
    on_case: impl Fn(&Case) + Sync,
) -> Result<ScenarioEvaluation<'a>, PipelineError> {
    let evaluated: Vec<(CaseResult, CaseSimulation)> = cases
        .into_par_iter()
        .map(|case| {
            on_case(&scenario.cases[case]);
            evaluate_one(scenario, case, options)
        })
        .collect::<Result<_, PipelineError>>()?;
    let (results, simulations) = evaluated.into_iter().unzip();
    Ok(ScenarioEvaluation { scenario, results, simulations })
}

impl ScenarioEvaluation<'_> {
    /// True when a check that was expected to pass failed (the run exits 1).
    #[must_use]
    pub fn fails_run(&self) -> bool {
        self.simulations.iter().any(|s| s.report.fails_run())
    }

    /// The typed `results.json`.
    #[must_use]
    pub fn report(&self, recording: RecordingReport) -> ScenarioReport {
        ScenarioReport {
            scenario: self.scenario.name.clone(),
            file: self.scenario.path.display().to_string(),
            recording,
            poses_file: None,
            cases: self
                .results
                .iter()
                .zip(&self.simulations)
                .map(|(r, s)| {
                    let screw = self
                        .scenario
                        .cases
                        .iter()
                        .find(|c| c.id == r.id)
                        .and_then(|c| TaskScrewReport::of_case(self.scenario, c))
                        .expect("every result is one of the scenario's cases, with a task and a pose");
                    CaseReport::new(r, screw, s.report.clone())
                })
                .collect(),
        }
    }

    /// Writes `results.json` into `dir` (which must exist); returns its path.
    pub fn write_results_json(&self, dir: &Path, recording: RecordingReport) -> Result<PathBuf, PipelineError> {
        let path = dir.join(RESULTS_FILE_NAME);
        let text = self.report(recording).to_json()?;
        grasp_io::write_file(&path, text.as_bytes())?;
        Ok(path)
    }

    /// One line per case that has an unbounded pose, naming the supports.
    #[must_use]
    pub fn unbounded_warnings(&self) -> Vec<String> {
        self.results
            .iter()
            .filter_map(|r| {
                r.poses.iter().find_map(|p| match &p.solution.status() {
                    MetricStatus::Unbounded { supports } => Some(format!(
                        "{} {}: unbounded: {} can produce an unlimited wrench along the task",
                        self.scenario.name,
                        r.id,
                        supports.join(", ")
                    )),
                    _ => None,
                })
            })
            .collect()
    }

    /// The recording of the run (for `grasp-record` and `grasp-rerun`): the
    /// metric's results and every simulation check.
    #[must_use]
    pub fn run_record(&self) -> grasp_record::RunRecord {
        let mut record = grasp_record::RunRecord::from_results(self.scenario, &self.results);
        for (case, sim) in record.cases.iter_mut().zip(&self.simulations) {
            let details = serde_json::to_value(&sim.report.details).unwrap_or(serde_json::Value::Null);
            let mut summary = grasp_record::SimRecord::summary(sim.report.status, &details);
            summary.checks = sim.checks.clone();
            case.simulation = Some(summary);
        }
        record
    }
}

/// A case id as a file or folder name: `x_c=0.05/turn` -> `x_c_0.05_turn`,
/// `a=1,b=2/t` -> `a_1__b_2_t`.
#[must_use]
pub fn case_dir_name(case_id: &str) -> String {
    case_id.replace(['/', '='], "_").replace(',', "__")
}
