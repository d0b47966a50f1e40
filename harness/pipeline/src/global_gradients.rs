//! The global metric's gradient (docs/gradients.md#along-a-motion): `eta* =
//! min_k eta_k` changes with a datum as the pose of the minimum's `eta` does,
//! so its gradient is the gradient at the argmin pose, where that minimum
//! is unique. Where other poses tie with it, `eta*` is a minimum of several
//! smooth functions and has one-sided derivatives only: the note says so
//! and names them.

use grasp_metric::Gradients;
use grasp_scene::CaseResult;
use schemars::JsonSchema;
use serde::Serialize;

/// Poses whose `eta` is within this much of `eta*` (relative to
/// `max(|eta*|, 1)`) tie with the argmin.
pub const TIE_TOLERANCE: f64 = 1e-9;

/// `d eta* / d datum` of a case (`global_gradients` in `results.json`, with
/// `harness run --gradients`).
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct GlobalGradients {
    /// The pose of the minimum, whose gradients these are.
    pub argmin: usize,
    /// Other poses whose `eta` ties with `eta*` (within 1e-9 of `max(|eta*|, 1)`);
    /// empty when the argmin is unique.
    pub tied: Vec<usize>,
    /// Absent when the argmin is unique; else why these are one-sided.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
    /// The derivatives of `eta` at the argmin pose (fields as a pose's `gradients`).
    pub gradients: Gradients,
}

impl GlobalGradients {
    /// The case's global gradients: `None` unless `eta*` exists and its
    /// pose has gradients.
    #[must_use]
    pub fn of_case(r: &CaseResult) -> Option<Self> {
        let (eta_star, argmin) = (r.global.eta?, r.global.argmin?);
        let pose = r.poses.iter().find(|p| p.index == argmin)?;
        let gradients = pose.gradients.clone()?;
        let tolerance = TIE_TOLERANCE * eta_star.abs().max(1.0);
        let tied: Vec<usize> = r
            .poses
            .iter()
            .filter(|p| p.index != argmin && p.solution.eta().is_some_and(|e| (e - eta_star).abs() <= tolerance))
            .map(|p| p.index)
            .collect();
        let note = (!tied.is_empty()).then(|| {
            format!(
                "the argmin is not unique: {} more pose(s) tie with eta* ({}); eta* is not differentiable here: \
                 these are pose {argmin}'s gradients, and along a change d eta* moves by the least of the tied \
                 poses' gradients . d",
                tied.len(),
                tied.iter().map(ToString::to_string).collect::<Vec<_>>().join(", ")
            )
        });
        Some(Self { argmin, tied, note, gradients })
    }
}
