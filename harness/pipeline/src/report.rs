//! The typed `results.json` (SPEC section 8 and everything the harness adds):
//! [`ScenarioReport`] > [`CaseReport`] > [`PoseReport`], [`GlobalResult`] and
//! the case's [`SimulationReport`]. `results.json` is these types serialised,
//! nothing else; its JSON Schema ([`results_schema`]) is generated from them
//! and committed as `harness/pipeline/schema/results.schema.json`.

use std::collections::BTreeMap;

use grasp_metric::{ContactWrench, JointTorques, MetricStatus, ModeReport, SolverUsed, StatusKind};
use grasp_scene::{CaseResult, ChainState, GlobalResult, PoseResult};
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
    /// `harness run --compact`: the file in the same folder that holds every
    /// pose (`poses.csv.gz`); each case's `poses` is then empty. Absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub poses_file: Option<String>,
    /// One entry per case: one value of every swept parameter and one task.
    pub cases: Vec<CaseReport>,
}

/// What became of the recordings (`run.mcap`, `run.rrd`).
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct RecordingReport {
    /// `written`, `disabled` or `mcap_only`.
    pub status: RecordingStatus,
    /// Why, when not `written`; when `written` for a big sweep, which cases
    /// the recordings hold (they are capped).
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
    /// For `unreachable`: the finger whose manipulator cannot reach its contact, and how far.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unreachable: Option<UnreachableReport>,
    /// Every finger's manipulator at the pose: its joint coordinates and, at
    /// the optimum, its joint torques and the limits they reach.
    pub manipulators: Vec<ManipulatorReport>,
}

/// Where a pose is `unreachable`.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct UnreachableReport {
    /// The finger.
    pub finger: String,
    /// How far its fingertip stays from the contact (the closest the chain came), m.
    pub residual_m: f64,
}

/// A joint torque within `BINDING_TOLERANCE * max(1, |limit|)` of a limit binds it.
pub const BINDING_TOLERANCE: f64 = 1e-6;

/// Which torque limit of a joint binds at the optimum.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum BindingLimit {
    /// `torque_min`.
    Min,
    /// `torque_max`.
    Max,
}

/// One finger's manipulator at one pose.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct ManipulatorReport {
    /// The finger it holds.
    pub finger: String,
    /// The joints' names (`joints[i]` for a chain written in the scenario, the URDF's names).
    pub joints: Vec<String>,
    /// The joint coordinates at the pose, one per joint, rad (m for a prismatic
    /// joint): the grasp's for `follow = "held"`, the solved ones for `ik` (the
    /// closest the chain came when `unreachable`).
    pub angles: Vec<f64>,
    /// `follow = "ik"` out of reach: how far the fingertip stays from its contact, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unreachable_residual_m: Option<f64>,
    /// The joint torques `J^T f_c + g` at the optimum, N·m (N for a prismatic joint); empty unless optimal.
    pub torque_nm: Vec<f64>,
    /// The lower torque limits, one per joint; null for none.
    pub torque_min_nm: Vec<Option<f64>>,
    /// The upper torque limits; null for none.
    pub torque_max_nm: Vec<Option<f64>>,
    /// Per joint, the limit its torque reaches at the optimum (within
    /// `1e-6 * max(1, |limit|)`), null for neither; empty unless optimal.
    pub binding: Vec<Option<BindingLimit>>,
}

impl ManipulatorReport {
    fn new(p: &PoseResult, chain: &ChainState) -> Self {
        let limits = p.problem.manipulators.iter().find(|m| m.finger == chain.finger_index);
        let finite = |v: f64| v.is_finite().then_some(v);
        let torque_min_nm: Vec<Option<f64>> =
            limits.map_or_else(Vec::new, |m| m.torque_min_nm.iter().copied().map(finite).collect());
        let torque_max_nm: Vec<Option<f64>> =
            limits.map_or_else(Vec::new, |m| m.torque_max_nm.iter().copied().map(finite).collect());
        let torque_nm: Vec<f64> = p
            .solution
            .joint_torques
            .iter()
            .find(|t| t.finger == chain.finger)
            .map_or_else(Vec::new, |t| t.torque_nm.clone());
        let reaches = |tau: f64, limit: Option<f64>| {
            limit.is_some_and(|l| (tau - l).abs() <= BINDING_TOLERANCE * l.abs().max(1.0))
        };
        let binding = torque_nm
            .iter()
            .enumerate()
            .map(|(j, &tau)| {
                if reaches(tau, torque_min_nm.get(j).copied().flatten()) {
                    Some(BindingLimit::Min)
                } else if reaches(tau, torque_max_nm.get(j).copied().flatten()) {
                    Some(BindingLimit::Max)
                } else {
                    None
                }
            })
            .collect();
        Self {
            finger: chain.finger.clone(),
            joints: chain.joint_names.clone(),
            angles: chain.angles_rad.clone(),
            unreachable_residual_m: chain.unreachable_residual_m,
            torque_nm,
            torque_min_nm,
            torque_max_nm,
            binding,
        }
    }
}

impl PoseReport {
    /// The report of a solved pose.
    #[must_use]
    pub fn new(p: &PoseResult) -> Self {
        let s = &p.solution;
        let unreachable = match s.status() {
            MetricStatus::Unreachable { finger, residual_m } => {
                Some(UnreachableReport { finger: finger.clone(), residual_m: *residual_m })
            }
            _ => None,
        };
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
            unreachable,
            manipulators: p.chains.iter().map(|c| ManipulatorReport::new(p, c)).collect(),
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
