//! Where the simulation check plugs into `harness run`: one call per case,
//! after the metric. The built-in checker is [`crate::sim_bridge::SimBridge`]
//! (grasp-sim on the case's poses and one rollout).

use grasp_scene::{Case, CaseResult, Scenario};
use serde_json::{json, Value};

/// The outcome of checking one case in simulation.
#[derive(Debug, Clone)]
pub struct CaseVerdict {
    /// `passed`, `failed`, `model_disagrees` (only documented, expected
    /// non-passes), `not_run` or `not_available`.
    pub status: &'static str,
    /// Whether this outcome fails the run (a check that was expected to pass failed).
    pub fails_run: bool,
    /// Details for results.json.
    pub details: Value,
    /// Per check (pose or rollout): its verdict and sampled trajectory, for
    /// the recorders only (results.json leaves them out).
    pub checks: Vec<grasp_record::SimCheckRecord>,
}

/// A simulation check of a case's poses.
pub trait CaseCheck {
    /// Checks one case whose metric results are `result`.
    fn validate_case(&mut self, scenario: &Scenario, case: &Case, result: &CaseResult) -> anyhow::Result<CaseVerdict>;
}

/// The checker to use: the simulation bridge.
pub fn default_checker() -> Option<Box<dyn CaseCheck>> {
    Some(Box::new(crate::sim_bridge::SimBridge))
}

/// The verdict recorded when no check runs.
pub fn not_run(reason: &str, status: &'static str) -> CaseVerdict {
    CaseVerdict { status, fails_run: false, details: json!({ "reason": reason }), checks: Vec::new() }
}
