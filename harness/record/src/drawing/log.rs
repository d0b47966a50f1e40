//! The verdict log's lines (Rerun's text log, Foxglove's `/verdicts`): a
//! check's name, which verdicts are listed, their line and level, and the
//! line of a pose that is not optimal.

use super::labels::fmt3;
use crate::model::{PoseRecord, SimCheckRecord, VerdictRecord};
use grasp_sim::VerdictKind;

/// The level of a line of the verdict log (Rerun's text log, Foxglove's `/verdicts`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogLevel {
    /// A pass (a rollout's).
    Info,
    /// A non-pass the scenario documents (expects), or a pose that is not optimal.
    Warn,
    /// A non-pass the scenario does not expect.
    Error,
}

/// The name of a check in the logs: `pose_<k>` or `rollout`.
#[must_use]
pub fn check_name(check: &SimCheckRecord) -> String {
    check.pose.map_or("rollout".to_string(), |k| format!("pose_{k}"))
}

/// Whether a check's verdict is listed in the verdict log: every non-pass and every rollout
/// (passing pose checks are many and say nothing new).
#[must_use]
pub fn verdict_listed(check: &SimCheckRecord, v: &VerdictRecord) -> bool {
    v.kind != VerdictKind::Pass || check.pose.is_none()
}

/// The line and level of a verdict, as `results.json` judges it: the reason first and whole (what
/// a reader needs, where a narrow log view cuts the line), then which check it is and its
/// verdict, `[x_E=0/lower pose_0: model_disagrees, documented]`. A pass is INFO, a non-pass the
/// scenario expects (documented) WARN, any other ERROR (`not as expected: expected pass`).
#[must_use]
pub fn verdict_line(case: &str, check: &str, v: &VerdictRecord) -> (String, LogLevel) {
    let kind = v.kind.as_str();
    if v.kind == VerdictKind::Pass {
        (format!("{} [{case} {check}: pass]", v.reason), LogLevel::Info)
    } else if v.as_expected {
        (format!("{} [{case} {check}: {kind}, documented]", v.reason), LogLevel::Warn)
    } else {
        let expected = v.expected.unwrap_or(VerdictKind::Pass).as_str();
        (format!("{} [{case} {check}: {kind}, not as expected: expected {expected}]", v.reason), LogLevel::Error)
    }
}

/// The short label of a check's verdict drawn beside the simulated object:
/// `pose_3: model_disagrees (documented)`, `pose_4: fail (not as expected)`, `pose_2: pass`.
#[must_use]
pub fn verdict_label(check: &str, v: &VerdictRecord) -> String {
    let kind = v.kind.as_str();
    if v.kind == VerdictKind::Pass {
        format!("{check}: pass")
    } else if v.as_expected {
        format!("{check}: {kind} (documented)")
    } else {
        format!("{check}: {kind} (not as expected)")
    }
}

/// The line of a pose whose solve is not optimal (WARN), `None` for an optimal one.
#[must_use]
pub fn pose_line(case: &str, pose: &PoseRecord) -> Option<String> {
    pose.solution.eta.is_none().then(|| {
        let mut line = format!("{case} pose {}: {}", pose.index, pose.solution.status);
        // an unreachable pose: which finger, and how far its chain stays from the contact
        for c in &pose.chains {
            if let Some(r) = c.unreachable_residual_m {
                line.push_str(&format!(" ({} out of reach by {} mm)", c.finger, fmt3(1e3 * r)));
            }
        }
        line
    })
}
