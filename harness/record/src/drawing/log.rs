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

/// The line and level of a verdict, as `results.json` judges it: a pass is INFO, a non-pass the
/// scenario expects (documented) WARN with `expected X, got X`, any other ERROR.
#[must_use]
pub fn verdict_line(case: &str, check: &str, v: &VerdictRecord) -> (String, LogLevel) {
    if v.kind == VerdictKind::Pass {
        (format!("{case} {check}: pass ({})", v.reason), LogLevel::Info)
    } else {
        let expected = v.expected.unwrap_or(VerdictKind::Pass).as_str();
        let level = if v.as_expected { LogLevel::Warn } else { LogLevel::Error };
        let how = if v.as_expected { "documented" } else { "not as expected" };
        (
            format!(
                "{case} {check}: {} ({how}: expected {expected}, got {}): {}",
                v.kind.as_str(),
                v.kind.as_str(),
                v.reason
            ),
            level,
        )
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
