//! The typed `results.json` (SPEC section 8 and everything the harness adds):
//! [`ScenarioReport`] > [`CaseReport`] > [`PoseReport`], [`GlobalResult`] and
//! the case's [`SimulationReport`]. `results.json` is these types serialised,
//! nothing else; its JSON Schema ([`results_schema`]) is generated from them
//! and committed as `harness/pipeline/schema/results.schema.json`.

use std::collections::BTreeMap;

use grasp_metric::{ContactWrench, JointTorques, MetricStatus, ModeReport, SolverUsed, StatusKind};
use grasp_scene::{CaseResult, GlobalResult, PoseResult};
use schemars::JsonSchema;
use serde::Serialize;

use crate::simulate::SimulationReport;

/// `results.json` of one scenario.
#[derive(Clone, Debug, Serialize, JsonSchema)]
#[schemars(title = "harness results.json")]
pub struct ScenarioReport {
    /// The scenario's name (its output folder).
    pub scenario: String,
    /// The scenario file, as given.
    pub file: String,
    /// Whether the run wrote its recordings.
    pub recording: RecordingReport,
    /// One entry per case: one value of every swept parameter and one task.
    pub cases: Vec<CaseReport>,
}

/// What became of the recordings (`run.mcap`, `run.rrd`).
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct RecordingReport {
    /// `written`, `disabled` or `mcap_only`.
    pub status: RecordingStatus,
    /// Why, when not `written`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

impl RecordingReport {
    /// Recordings off (`--no-log`, `output.record = false`, or a library caller that records nothing).
    #[must_use]
    pub fn disabled() -> Self {
        Self { status: RecordingStatus::Disabled, reason: None }
    }

    /// Recordings written.
    #[must_use]
    pub fn written() -> Self {
        Self { status: RecordingStatus::Written, reason: None }
    }
}

/// See [`RecordingReport`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RecordingStatus {
    /// `run.mcap` (and `run.rrd` unless the scenario turned it off) were written.
    Written,
    /// No recording was asked for.
    Disabled,
    /// `run.mcap` only: the harness was built without Rerun.
    McapOnly,
}

/// One case.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct CaseReport {
    /// `name=value,.../task`, e.g. `x_c=0.05/turn`.
    pub id: String,
    /// The swept parameters' values.
    pub params: BTreeMap<String, f64>,
    /// The task's name.
    pub task: String,
    /// Every pose of the motion, in order.
    pub poses: Vec<PoseReport>,
    /// The global metric over the motion (SPEC section 4).
    pub global: GlobalResult,
    /// The simulation check of the case.
    pub simulation: SimulationReport,
}

/// One pose: the local `eta` and the optimal wrenches.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct PoseReport {
    /// Pose index along the motion.
    pub index: usize,
    /// Motion coordinate, cumulative, rad or m.
    pub s: f64,
    /// `eta` (N·m for a pure moment task, N otherwise); null unless optimal.
    pub eta: Option<f64>,
    /// What the solve found.
    pub status: StatusKind,
    /// For `unbounded`: the supports that can produce an unlimited wrench along the task.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub supports: Option<Vec<String>>,
    /// For `solver_failure`: clarabel's own status.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub solver_status: Option<String>,
    /// For `blocked`: the environment contacts the task motion drives into their supports.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contacts: Option<Vec<String>>,
    /// Wall time of the solve, µs.
    pub solve_us: f64,
    /// The solver that decided.
    pub solver: SolverUsed,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Finger wrenches at the optimum (contact frame and `{b}`); empty unless optimal.
    pub fingers: Vec<ContactWrench>,
    /// Environment wrenches at the optimum; empty unless optimal.
    pub environment: Vec<ContactWrench>,
    /// Joint torques per manipulator at the optimum.
    pub joint_torques: Vec<JointTorques>,
    /// The mode of every environment contact that is not a joint (`sticking`
    /// throughout with the paper's model), whatever the status.
    pub modes: Vec<ModeReport>,
}

impl PoseReport {
    /// The report of a solved pose.
    #[must_use]
    pub fn new(p: &PoseResult) -> Self {
        let s = &p.solution;
        let (supports, solver_status, contacts) = match &s.status() {
            MetricStatus::Unbounded { supports } => (Some(supports.clone()), None, None),
            MetricStatus::SolverFailure { solver_status } => (None, Some(solver_status.clone()), None),
            MetricStatus::Blocked { contacts } => (None, None, Some(contacts.clone())),
            _ => (None, None, None),
        };
        Self {
            index: p.index,
            s: p.s,
            eta: s.eta(),
            status: s.status().kind(),
            supports,
            solver_status,
            contacts,
            solve_us: s.solve_us,
            solver: s.solver,
            iterations: s.iterations,
            fingers: s.fingers.clone(),
            environment: s.environment.clone(),
            joint_torques: s.joint_torques.clone(),
            modes: s.modes.clone(),
        }
    }
}

impl CaseReport {
    /// The report of a case's metric results and its simulation check.
    #[must_use]
    pub fn new(r: &CaseResult, simulation: SimulationReport) -> Self {
        Self {
            id: r.id.clone(),
            params: r.params.clone(),
            task: r.task.clone(),
            poses: r.poses.iter().map(PoseReport::new).collect(),
            global: r.global.clone(),
            simulation,
        }
    }
}

impl ScenarioReport {
    /// `results.json`, pretty-printed.
    pub fn to_json(&self) -> Result<String, crate::PipelineError> {
        serde_json::to_string_pretty(self).map_err(|source| crate::PipelineError::Json { what: "results.json", source })
    }
}

/// The JSON Schema (2020-12) of `results.json`, generated from [`ScenarioReport`].
#[must_use]
pub fn results_schema() -> String {
    let schema = schemars::schema_for!(ScenarioReport);
    serde_json::to_string_pretty(&schema).expect("a schema serialises") + "\n"
}
