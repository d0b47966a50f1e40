//! Helpers shared by the scene tests.
#![allow(dead_code)]

use std::path::PathBuf;

use grasp_metric::MetricSettings;
use grasp_scene::{evaluate_cases, CaseResult, Scenario};

/// The workspace's scenarios directory.
pub fn scenario_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios").join(name)
}

/// Loads a scenario and evaluates every case.
pub fn run_all(name: &str) -> (Scenario, Vec<CaseResult>) {
    let scenario = Scenario::load(&scenario_path(name)).unwrap_or_else(|e| panic!("{e}"));
    let results = evaluate_cases(&scenario, &MetricSettings::default()).unwrap_or_else(|e| panic!("{e}"));
    (scenario, results)
}

/// The case with this id.
pub fn case<'a>(results: &'a [CaseResult], id: &str) -> &'a CaseResult {
    results
        .iter()
        .find(|r| r.id == id)
        .unwrap_or_else(|| panic!("no case {id}; have {:?}", results.iter().map(|r| &r.id).collect::<Vec<_>>()))
}

/// eta at pose k (panics unless optimal).
pub fn eta(r: &CaseResult, k: usize) -> f64 {
    r.poses[k].solution.eta().unwrap_or_else(|| panic!("{} pose {k}: {:?}", r.id, r.poses[k].solution.status()))
}
