//! Verdicts: what a check found, and whether that was what the caller
//! expected. The rules that decide one are `judge.rs`'s ([`crate::judge_pose`],
//! [`crate::judge_rollout`]).

use serde::Serialize;

/// The outcome of a check.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum VerdictKind {
    /// The simulation shows what the metric predicts, within the tolerances.
    Pass,
    /// It does not, and the metric's model is not known to be at odds with
    /// the physics here: a bug in the forces, the frames or the metric.
    Fail,
    /// The metric's model assumes something the physics does not do (a
    /// contact treated as a sticking cone that must slide for the task
    /// motion); the figures are in the report.
    ModelDisagrees,
}

impl VerdictKind {
    /// `pass`, `fail`, `model_disagrees`.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            VerdictKind::Pass => "pass",
            VerdictKind::Fail => "fail",
            VerdictKind::ModelDisagrees => "model_disagrees",
        }
    }
}

/// A verdict with its reason.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Verdict {
    /// What the check found.
    pub kind: VerdictKind,
    /// Why, with the figures that decided it.
    pub reason: String,
    /// What the caller (the scenario) said it expects; `None` means `pass`.
    pub expected: Option<VerdictKind>,
    /// `kind == expected` (or `kind == pass` when nothing is expected).
    pub as_expected: bool,
}

impl Verdict {
    pub(crate) fn new(kind: VerdictKind, reason: String, expected: Option<VerdictKind>) -> Self {
        let as_expected = kind == expected.unwrap_or(VerdictKind::Pass);
        Self { kind, reason, expected, as_expected }
    }
}
