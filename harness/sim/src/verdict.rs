//! Verdicts: what a check found, and whether that was what the caller
//! expected. The rules that decide one are `judge.rs`'s ([`crate::judge_pose`],
//! [`crate::judge_rollout`]).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The outcome of a check.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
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

    /// The kind with this name (`pass`, `fail`, `model_disagrees`).
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        [Self::Pass, Self::Fail, Self::ModelDisagrees].into_iter().find(|k| k.as_str() == name)
    }

    /// The one rule for "as expected", used by every verdict and by the
    /// harness's case status: a pass always is (a documented disagreement
    /// that does not show up is no failure); anything else only when it is
    /// what the caller expected.
    #[must_use]
    pub fn acceptable(self, expected: Option<VerdictKind>) -> bool {
        self == VerdictKind::Pass || Some(self) == expected
    }
}

/// The simulation status of a case.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum CaseSimStatus {
    /// Every check passed.
    Passed,
    /// A check that was expected to pass did not: the run fails (exit 1).
    Failed,
    /// Every non-pass is one the scenario documents (`expect`, `expect_cases`
    /// or `[[validation.known]]`: a `model_disagrees` or `fail` it expects).
    // read from its name before, `model_disagrees`, too (old logs and goldens)
    #[serde(alias = "model_disagrees")]
    AsDocumented,
    /// Nothing was simulated (turned off, skipped, or no optimal pose).
    NotRun,
}

impl CaseSimStatus {
    /// `passed`, `failed`, `as_documented`, `not_run`.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            CaseSimStatus::Passed => "passed",
            CaseSimStatus::Failed => "failed",
            CaseSimStatus::AsDocumented => "as_documented",
            CaseSimStatus::NotRun => "not_run",
        }
    }

    /// The status with this name (`model_disagrees`, its name before
    /// `as_documented`, is read as `as_documented`: old goldens stay readable).
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        if name == "model_disagrees" {
            return Some(Self::AsDocumented);
        }
        [Self::Passed, Self::Failed, Self::AsDocumented, Self::NotRun].into_iter().find(|s| s.as_str() == name)
    }
}

impl std::fmt::Display for CaseSimStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A verdict with its reason.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct Verdict {
    /// What the check found.
    pub kind: VerdictKind,
    /// Why, with the figures that decided it.
    pub reason: String,
    /// What the caller (the scenario) said it expects; `None` means `pass`.
    pub expected: Option<VerdictKind>,
    /// [`VerdictKind::acceptable`]: a pass, or the kind that was expected.
    pub as_expected: bool,
}

impl Verdict {
    /// A verdict; `as_expected` by [`VerdictKind::acceptable`].
    #[must_use]
    pub fn new(kind: VerdictKind, reason: String, expected: Option<VerdictKind>) -> Self {
        let as_expected = kind.acceptable(expected);
        Self { kind, reason, expected, as_expected }
    }
}
