//! What the global metric gives for a case: the result at every pose
//! ([`PoseResult`]), the global outcome ([`GlobalResult`], `global` in
//! `results.json`) and both together ([`CaseResult`]).

use std::collections::BTreeMap;

use grasp_metric::{ContactMotion, GraspProblem, Solution, StatusKind};

use crate::compile::ChainState;
use crate::timing::PoseTiming;

/// The result at one pose.
#[derive(Clone, Debug)]
pub struct PoseResult {
    /// Pose index.
    pub index: usize,
    /// Motion coordinate, rad or m, cumulative.
    pub s: f64,
    /// The compiled problem (what `--dump-problems` writes).
    pub problem: GraspProblem,
    /// The solve (its `modes` report every environment contact's mode;
    /// `unreachable`, without a solve, when a manipulator cannot reach its contact).
    pub solution: Solution,
    /// With `[contact_modes] model = "from_motion"`: how the task's motion
    /// twist moves each environment contact (normal velocity, slip) and the
    /// mode it gives; empty with the sticking model.
    pub contact_motion: Vec<ContactMotion>,
    /// Every finger's manipulator at the pose: its joint coordinates.
    pub chains: Vec<ChainState>,
    /// A timed motion's `t`, `s'`, `s''` and twists at the pose (the
    /// inertial wrench is `problem.inertial`); `None` when quasi-static.
    pub timing: Option<PoseTiming>,
    /// The derivatives of `eta` at the pose (docs/gradients.md): only when the
    /// solver asked for them ([`grasp_metric::MetricSolver::set_gradients`])
    /// and the pose is optimal at full accuracy.
    pub gradients: Option<grasp_metric::Gradients>,
}

/// The global outcome of a case (`global` in `results.json`).
#[derive(Clone, Debug, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct GlobalResult {
    /// `eta* = min_k eta_k` (`None` unless every pose is optimal).
    pub eta: Option<f64>,
    /// `optimal`, or the status of the first pose that is not (an infeasible one first).
    pub status: StatusKind,
    /// The pose of the minimum.
    pub argmin: Option<usize>,
    /// The pose that decides a non-optimal `status`: the first infeasible pose
    /// if any, else the first pose of any other non-optimal status.
    pub first_not_optimal: Option<usize>,
    /// Its motion coordinate.
    pub first_not_optimal_s: Option<f64>,
    /// Where `eta` first crosses zero from above, linearly interpolated, in the motion coordinate.
    pub zero_crossing_s: Option<f64>,
    /// A timed motion (docs/timed-motions.md): `eta*` of the same problems with the
    /// inertial wrench zeroed (the quasi-static motion through the same
    /// poses); absent when the motion is quasi-static or a quasi-static pose
    /// is not optimal.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quasi_static_eta: Option<f64>,
    /// The pose of that minimum.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quasi_static_argmin: Option<usize>,
}

impl GlobalResult {
    /// Whether the timing, not the geometry, decides `eta*`: the timed
    /// `eta*` is below the quasi-static one by more than `1e-6 (1 + |eta*|)`.
    #[must_use]
    pub fn timing_decides(&self) -> bool {
        match (self.eta, self.quasi_static_eta) {
            (Some(timed), Some(quasi)) => timed < quasi - 1e-6 * (1.0 + quasi.abs()),
            _ => false,
        }
    }
}

/// Every pose of a case and its global result.
#[derive(Clone, Debug)]
pub struct CaseResult {
    /// The case id.
    pub id: String,
    /// The swept parameters' values.
    pub params: BTreeMap<String, f64>,
    /// The task's name.
    pub task: String,
    /// Per pose.
    pub poses: Vec<PoseResult>,
    /// Global.
    pub global: GlobalResult,
}
