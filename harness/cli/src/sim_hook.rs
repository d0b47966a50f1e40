//! Where the simulation check plugs into `harness run`: one call per case,
//! after the metric. The simulation crate (a later issue) provides a
//! [`CaseCheck`] that spawns the poses in rapier; until then no checker is
//! available and each case records `"simulation": {"status": "not_available"}`.

use grasp_scene::{Case, CaseResult, Scenario};
use serde_json::{json, Value};

/// The outcome of checking one case in simulation.
#[derive(Debug, Clone)]
pub struct CaseVerdict {
    /// `passed`, `failed`, `not_run` or `not_available`.
    pub status: &'static str,
    /// Whether this outcome fails the run (a check that was expected to pass failed).
    pub fails_run: bool,
    /// Details for results.json.
    pub details: Value,
}

/// A simulation check of a case's poses.
pub trait CaseCheck {
    /// Checks one case whose metric results are `result`.
    fn validate_case(&mut self, scenario: &Scenario, case: &Case, result: &CaseResult) -> anyhow::Result<CaseVerdict>;
}

/// The checker to use, if one is built in. `None` for now.
pub fn default_checker() -> Option<Box<dyn CaseCheck>> {
    None
}

/// The verdict recorded when no check runs.
pub fn not_run(reason: &str, status: &'static str) -> CaseVerdict {
    CaseVerdict { status, fails_run: false, details: json!({ "reason": reason }) }
}
