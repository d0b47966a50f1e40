//! The typed `results.json` (docs/outputs.md and everything the harness adds):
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
    /// The task screw as the metric resolved it at the start of the motion,
    /// and its motion twist.
    pub task_screw: TaskScrewReport,
    /// Every pose of the motion, in order.
    pub poses: Vec<PoseReport>,
    /// The global metric over the motion (docs/metric.md).
    pub global: GlobalResult,
    /// With `harness run --gradients`: `d eta* / d datum`, the gradients at
    /// the argmin pose (docs/gradients.md); absent otherwise or without `eta*`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub global_gradients: Option<crate::global_gradients::GlobalGradients>,
    /// The simulation check of the case.
    pub simulation: SimulationReport,
}

/// A task's screw `S = (l, q, h)` and its motion twist, resolved at the start
/// of the motion (pose 0) in the task's frame: a task with no direction of
/// its own takes the motion segment's axis, in the world.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct TaskScrewReport {
    /// `world` or `body` (`{b}`): the frame of every vector here.
    pub frame: TaskFrameName,
    /// `given` (the task's direction) or `motion` (from the first motion segment).
    pub source: TaskSource,
    /// The unit direction `l`.
    pub direction: [f64; 3],
    /// A point `q` on the axis, m.
    pub point_m: [f64; 3],
    /// The wrench pitch `h`, m: a number, or `"inf"` for a pure moment.
    pub pitch: PitchReport,
    /// `eta`'s unit: `N·m` for a pure moment, `N` otherwise (along a screw of
    /// finite pitch `h` the moment is `h` times the force).
    pub eta_unit: &'static str,
    /// The task's motion twist `[vx, vy, vz, wx, wy, wz]` per unit of task
    /// motion in `frame` (`v` the velocity of the frame's origin): the
    /// scenario's `twist`, else docs/contact-modes.md's default (a translation
    /// along `l` for `h = 0`, a rotation about the axis for `h = inf`); null
    /// for another pitch without a `twist`.
    pub twist: Option<[f64; 6]>,
}

/// The frame of a [`TaskScrewReport`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum TaskFrameName {
    /// World coordinates.
    World,
    /// The object's body frame `{b}`.
    Body,
}

/// Where a task's direction came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum TaskSource {
    /// The task's own `direction`.
    Given,
    /// The motion segment it defaults from.
    Motion,
}

/// A wrench pitch: a number (m) or `"inf"`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(untagged)]
pub enum PitchReport {
    /// A finite pitch, m.
    Finite(f64),
    /// `"inf"`: a pure moment.
    Infinite(InfiniteName),
}

/// The string `"inf"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, JsonSchema)]
pub enum InfiniteName {
    /// `"inf"`.
    #[serde(rename = "inf")]
    Inf,
}

impl TaskScrewReport {
    /// The task of `case` resolved at the start of its motion.
    #[must_use]
    pub fn of_case(scenario: &grasp_scene::Scenario, case: &grasp_scene::Case) -> Option<Self> {
        let model = scenario.model(case);
        let task = model.tasks.get(case.task)?;
        let pose0 = scenario.poses(case.variant).into_iter().next()?;
        let in_body = grasp_scene::task_in_body(model, task, &pose0);
        let (frame, screw) = match (task.direction.is_some(), task.frame) {
            (true, grasp_scene::TaskFrame::Body) => (TaskFrameName::Body, in_body),
            _ => (TaskFrameName::World, in_body.transformed(&pose0.world_from_body)),
        };
        let twist = match task.twist {
            Some(t) => Some(t),
            None => screw.task_motion_twist(),
        };
        let v3 = |v: &nalgebra::Vector3<f64>| [v.x, v.y, v.z];
        Some(Self {
            frame,
            source: if task.direction.is_some() { TaskSource::Given } else { TaskSource::Motion },
            direction: v3(&screw.direction.into_inner()),
            point_m: v3(&screw.point_m),
            pitch: match screw.pitch {
                grasp_metric::Pitch::Finite(h) => PitchReport::Finite(h),
                grasp_metric::Pitch::Infinite => PitchReport::Infinite(InfiniteName::Inf),
            },
            eta_unit: screw.pitch.eta_unit(),
            twist: twist.map(|t| {
                let v = t.to_vector();
                [v[0], v[1], v[2], v[3], v[4], v[5]]
            }),
        })
    }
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
    /// A timed motion (docs/timed-motions.md): `t`, `s'`, `s''`, the body twist
    /// and its derivative, and the inertial wrench the contacts supply.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub timing: Option<TimingReport>,
    /// For `unreachable`: the finger whose manipulator cannot reach its contact, and how far.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unreachable: Option<UnreachableReport>,
    /// Every finger's manipulator at the pose: its joint coordinates and, at
    /// the optimum, its joint torques and the limits they reach.
    pub manipulators: Vec<ManipulatorReport>,
    /// With `harness run --gradients`: the derivatives of `eta` at the pose
    /// (docs/gradients.md); absent otherwise, and unless the pose is optimal.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gradients: Option<grasp_metric::Gradients>,
}

/// A timed pose's state (docs/timed-motions.md), everything in `{b}`.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct TimingReport {
    /// Time from the start of the motion, s.
    pub t_s: f64,
    /// `s'` along the pose's segment, rad/s or m/s.
    pub s_dot: f64,
    /// `s''` along the pose's segment, rad/s² or m/s².
    pub s_ddot: f64,
    /// The body twist `[v; omega]` (`v` of the origin of `{b}`), m/s and rad/s.
    pub twist_body: [f64; 6],
    /// Its body-frame derivative, m/s² and rad/s².
    pub accel_body: [f64; 6],
    /// The inertial wrench `[f_in; tau_in]` (moment about the origin of `{b}`), N and N·m.
    pub inertial_body: [f64; 6],
}

/// Where a pose is `unreachable`.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct UnreachableReport {
    /// The finger.
    pub finger: String,
    /// How far its fingertip stays from the contact (the closest the chain came), m.
    pub residual_m: f64,
}

/// A joint torque within `BINDING_TOLERANCE * max(1, |limit|)` of a limit binds it
/// (the rule is `grasp_scene::binding_limit`, shared with the recordings).
pub use grasp_scene::BINDING_TOLERANCE;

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
        let binding = torque_nm
            .iter()
            .enumerate()
            .map(|(j, &tau)| {
                grasp_scene::binding_limit(
                    tau,
                    torque_min_nm.get(j).copied().flatten(),
                    torque_max_nm.get(j).copied().flatten(),
                )
                .map(|side| match side {
                    grasp_scene::TorqueLimitSide::Min => BindingLimit::Min,
                    grasp_scene::TorqueLimitSide::Max => BindingLimit::Max,
                })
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
            timing: p.timing.map(|t| TimingReport {
                t_s: t.t_s,
                s_dot: t.s_dot,
                s_ddot: t.s_ddot,
                twist_body: t.twist_body.to_vector().into(),
                accel_body: t.accel_body.to_vector().into(),
                inertial_body: p.problem.inertial.to_vector().into(),
            }),
            unreachable,
            manipulators: p.chains.iter().map(|c| ManipulatorReport::new(p, c)).collect(),
            gradients: p.gradients.clone(),
        }
    }
}

impl CaseReport {
    /// The report of a case's metric results and its simulation check.
    #[must_use]
    pub fn new(r: &CaseResult, task_screw: TaskScrewReport, simulation: SimulationReport) -> Self {
        Self {
            id: r.id.clone(),
            params: r.params.clone(),
            task: r.task.clone(),
            task_screw,
            poses: r.poses.iter().map(PoseReport::new).collect(),
            global: r.global.clone(),
            global_gradients: crate::global_gradients::GlobalGradients::of_case(r),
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
