//! The record model of one run of one scenario: what the MCAP log holds and
//! what the Rerun converter draws. Plain data (serde + JSON Schema), SI units,
//! transforms named by the frames they map (`world_from_body`,
//! `body_from_contact`), wrenches `[f; tau]`, twists `[v; omega]`.

use std::collections::BTreeMap;

use grasp_metric::{ModeKind, StatusKind};
use grasp_sim::{CaseSimStatus, VerdictKind};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A rigid transform `a_from_b`: translation then rotation (unit quaternion `x, y, z, w`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TransformRecord {
    /// Origin of `b` in `a`, m.
    pub translation_m: [f64; 3],
    /// Rotation of `b` in `a`, unit quaternion `[x, y, z, w]`.
    pub rotation_xyzw: [f64; 4],
}

impl TransformRecord {
    /// The identity.
    pub const IDENTITY: TransformRecord =
        TransformRecord { translation_m: [0.0; 3], rotation_xyzw: [0.0, 0.0, 0.0, 1.0] };

    /// The nalgebra isometry.
    #[must_use]
    pub fn to_isometry(&self) -> Isometry3<f64> {
        let [x, y, z, w] = self.rotation_xyzw;
        Isometry3::from_parts(
            Translation3::from(Vector3::from(self.translation_m)),
            UnitQuaternion::new_normalize(Quaternion::new(w, x, y, z)),
        )
    }

    /// `self * other` (`a_from_b * b_from_c = a_from_c`).
    #[must_use]
    pub fn then(&self, other: &TransformRecord) -> TransformRecord {
        TransformRecord::from(&(self.to_isometry() * other.to_isometry()))
    }

    /// A point of `b` in `a`.
    #[must_use]
    pub fn transform_point(&self, p: [f64; 3]) -> [f64; 3] {
        (self.to_isometry() * nalgebra::Point3::from(p)).coords.into()
    }

    /// A vector of `b` in `a`.
    #[must_use]
    pub fn transform_vector(&self, v: [f64; 3]) -> [f64; 3] {
        (self.to_isometry() * Vector3::from(v)).into()
    }
}

impl From<&Isometry3<f64>> for TransformRecord {
    fn from(iso: &Isometry3<f64>) -> Self {
        let q = iso.rotation.quaternion();
        TransformRecord { translation_m: iso.translation.vector.into(), rotation_xyzw: [q.i, q.j, q.k, q.w] }
    }
}

/// The geometry of a shape in its own frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Geometry {
    /// A box centred on the frame's origin, full edge lengths.
    Box {
        /// Full edge lengths along x, y, z, m.
        size_m: [f64; 3],
    },
    /// A sphere centred on the origin.
    Sphere {
        /// Radius, m.
        radius_m: f64,
    },
    /// A cylinder along the frame's z axis, centred on the origin.
    Cylinder {
        /// Radius, m.
        radius_m: f64,
        /// Full length, m.
        length_m: f64,
    },
    /// A capsule along the frame's z axis, centred on the origin (`length_m`
    /// is the cylindrical part between the two hemisphere centres).
    Capsule {
        /// Radius, m.
        radius_m: f64,
        /// Distance between the hemisphere centres, m.
        length_m: f64,
    },
    /// A triangle mesh (convex meshes are stored as their hull's triangles).
    Mesh {
        /// Vertices, m.
        vertices_m: Vec<[f64; 3]>,
        /// Triangles, counter-clockwise seen from outside.
        triangles: Vec<[u32; 3]>,
    },
    /// An infinite plane `z = 0` of the frame, normal `+z` (out of the ground).
    Plane,
}

/// A shape placed in its owner's frame (a compound becomes several shapes).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ShapeRecord {
    /// What the scenario file asked for (`box`, `capsule`, `convex_mesh`, `compound`, ...).
    pub kind: String,
    /// The shape's frame in its owner's frame.
    pub owner_from_shape: TransformRecord,
    /// The geometry in the shape's frame.
    pub geometry: Geometry,
}

/// The manipulated object of one scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ObjectRecord {
    /// Its shapes, in `{b}`.
    pub shapes: Vec<ShapeRecord>,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Centre of mass in `{b}`, m.
    pub center_of_mass_m: [f64; 3],
    /// Gravity acts on it neither in the metric nor in the simulation.
    pub weight_neglected: bool,
    /// `{b}` in the world at the start of the motion.
    pub world_from_body_start: TransformRecord,
}

/// A finger: its fingertip shape (the contact itself is in each pose's problem).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FingerRecord {
    /// The finger's (and its contact's) name.
    pub name: String,
    /// The fingertip frame in `{b}` (fingers move rigidly with the object).
    pub body_from_fingertip: TransformRecord,
    /// The fingertip's shapes, in the fingertip frame.
    pub shapes: Vec<ShapeRecord>,
}

/// An environment support, in the world.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SupportRecord {
    /// Its name (its contacts are `name1`, `name2`, ... for ground and static supports).
    pub name: String,
    /// `ground`, `static`, `hinge`, `slide` or `weld`.
    pub kind: String,
    /// The support frame in the world: for a ground its plane (`z` out of the
    /// ground), for a joint a point on the axis with `z` along the axis.
    pub world_from_support: TransformRecord,
    /// Its shapes in the support frame (a ground is a `plane`; joints have none).
    pub shapes: Vec<ShapeRecord>,
    /// Joints: spring stiffness, N·m/rad or N/m.
    pub stiffness: Option<f64>,
}

/// One scene: one assignment of the swept parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SceneRecord {
    /// The swept parameters' values.
    pub params: BTreeMap<String, f64>,
    /// The object.
    pub object: ObjectRecord,
    /// The fingers.
    pub fingers: Vec<FingerRecord>,
    /// The supports.
    pub supports: Vec<SupportRecord>,
    /// The task names.
    pub tasks: Vec<String>,
    /// World gravity, m/s^2.
    pub gravity_mps2: [f64; 3],
}

/// A swept parameter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ParameterRecord {
    /// Its name.
    pub name: String,
    /// Its values, in file order.
    pub values: Vec<f64>,
}

/// What the log promises about one case: the reader checks a damaged log against it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct CaseInfo {
    /// The case id, e.g. `x_c=0.05/turn`.
    pub id: String,
    /// Index into [`ScenarioRecord::variants`].
    pub variant: usize,
    /// The task's name.
    pub task: String,
    /// Number of poses.
    pub pose_count: usize,
    /// Number of simulation state steps recorded for the case.
    pub sim_step_count: usize,
    /// Number of simulation verdicts recorded for the case.
    pub sim_verdict_count: usize,
}

/// The resolved scenario, logged once on `/scenario`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ScenarioRecord {
    /// Its name.
    pub name: String,
    /// The file it came from, as given.
    pub file: String,
    /// Its description.
    pub description: Option<String>,
    /// The scenario file's text, when it could be read.
    pub source: Option<String>,
    /// The swept parameters.
    pub parameters: Vec<ParameterRecord>,
    /// One scene per assignment of the swept parameters.
    pub variants: Vec<SceneRecord>,
    /// The cases, in run order.
    pub cases: Vec<CaseInfo>,
}

/// A task screw `S = (l, q, h)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ScrewRecord {
    /// Unit direction `l`.
    pub direction: [f64; 3],
    /// A point `q` on the axis, m.
    pub point_m: [f64; 3],
    /// Pitch `h`, m; `null` is `h = inf` (a pure moment).
    pub pitch_m: Option<f64>,
}

/// One component of a `fixed` support's wrench.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ComponentRecord {
    /// Any value.
    Free,
    /// Held at a value (N or N·m).
    Value {
        /// The value.
        value: f64,
    },
    /// Within `[min, max]`.
    Boxed {
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
    /// A helical joint's `f_z`: free, carrying `m_z` with it by `-pitch f_z`.
    Helical {
        /// The joint's advance per radian, m/rad.
        pitch_m_per_rad: f64,
    },
}

/// A contact or support of a problem, its frame in `{b}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ContactRecord {
    /// Name.
    pub name: String,
    /// `sfce`, `pcwf`, `frictionless` or `fixed`.
    pub model: String,
    /// Friction coefficient (sfce, pcwf).
    pub mu: Option<f64>,
    /// `[e_t, e_o, e_n]` (sfce, pcwf; `e_n` in m).
    pub e: Option<[f64; 3]>,
    /// The six components `fx fy fz mx my mz` of a `fixed` support, in its frame.
    pub fixed: Option<Vec<ComponentRecord>>,
    /// Lower bound on the normal force, N.
    pub fn_min_n: Option<f64>,
    /// Upper bound on the normal force, N.
    pub fn_max_n: Option<f64>,
    /// The contact frame `(t, o, n)` in `{b}`; `n` points into the object.
    pub body_from_contact: TransformRecord,
}

/// Joint-torque limits of the manipulator holding one finger.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ManipulatorRecord {
    /// Index of the finger.
    pub finger: usize,
    /// 6 rows (twist in the contact frame) by k joints, row-major.
    pub jacobian: Vec<Vec<f64>>,
    /// Gravity torque, N·m.
    pub gravity_torque_nm: Vec<f64>,
    /// Lower torque limits, N·m.
    pub torque_min_nm: Vec<f64>,
    /// Upper torque limits, N·m.
    pub torque_max_nm: Vec<f64>,
}

/// A finger's serial chain at one pose, in the world: what the recorders draw
/// (links from joint to joint and on to the fingertip, the joints as points),
/// from the joint coordinates the metric used (`grasp_scene::ManipulatorModel::joint_axes`
/// and `fingertip` at those angles).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ChainRecord {
    /// The finger it holds.
    pub finger: String,
    /// The joints' names, base to tip.
    pub joints: Vec<String>,
    /// The joint coordinates at the pose, rad (m for a prismatic joint).
    pub angles_rad: Vec<f64>,
    /// Per joint: a point on its axis (the joint's origin for a URDF chain), world, m.
    pub joint_points_world_m: Vec<[f64; 3]>,
    /// Per joint: its unit axis, world.
    pub joint_axes_world: Vec<[f64; 3]>,
    /// Per joint: prismatic (else revolute).
    pub prismatic: Vec<bool>,
    /// The fingertip (the grasp's contact point carried by the last link), world, m: at the
    /// contact, or where the chain got to when the pose is out of its reach.
    pub fingertip_world_m: [f64; 3],
    /// `follow = "ik"` out of reach: how far the fingertip stays from its contact, m.
    pub unreachable_residual_m: Option<f64>,
    /// Per joint, the torque limit the optimum reaches: `min`, `max` or null (as
    /// `results.json`'s `manipulators[].binding`); empty unless optimal.
    pub binding: Vec<Option<String>>,
}

/// The problem of one pose, everything in `{b}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ProblemRecord {
    /// The task screw.
    pub task: ScrewRecord,
    /// The finger contacts.
    pub fingers: Vec<ContactRecord>,
    /// The environment contacts and supports.
    pub environment: Vec<ContactRecord>,
    /// The external wrench `[f; tau]` (tau about the origin of `{b}`), N and N·m.
    pub external_wrench: [f64; 6],
    /// Joint-torque limits.
    pub manipulators: Vec<ManipulatorRecord>,
    /// A timed motion's pose (docs/timed-motions.md): `t`, `s'`, `s''` and the
    /// inertial wrench the contacts also supply; absent when quasi-static.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub timing: Option<TimingRecord>,
}

/// The timing of a pose of a timed motion (docs/timed-motions.md).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TimingRecord {
    /// Time from the start of the motion, s.
    pub t_s: f64,
    /// `s'` along the segment, rad/s or m/s.
    pub s_dot: f64,
    /// `s''` along the segment, rad/s² or m/s².
    pub s_ddot: f64,
    /// The inertial wrench `[f_in; tau_in]` in `{b}` (moment about the origin of `{b}`), N and N·m.
    pub inertial_wrench: [f64; 6],
}

/// The optimal wrench of one contact.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct WrenchRecord {
    /// Contact name.
    pub name: String,
    /// `[f_t, f_o, f_n, m_t, m_o, m_n]` in the contact frame.
    pub wrench_contact: [f64; 6],
    /// The same wrench in `{b}`, `[f; tau]` about the origin of `{b}`.
    pub wrench_body: [f64; 6],
}

/// Joint torques of one manipulator at the optimum.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct JointTorqueRecord {
    /// The finger's name.
    pub finger: String,
    /// Torques, N·m.
    pub torque_nm: Vec<f64>,
}

/// An environment contact's mode at a pose (docs/contact-modes.md).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ModeRecord {
    /// The contact's name.
    pub name: String,
    /// `sticking`, `sliding`, `separating` or `blocked`.
    #[schemars(with = "String")]
    pub mode: ModeKind,
    /// `sliding`: `[s_t, s_o, w_n]` in the contact frame (only its direction matters).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slip: Option<[f64; 3]>,
}

/// The solve of one pose.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SolutionRecord {
    /// `optimal`, `infeasible`, `unbounded`, `solver_failure`, `blocked` or `unreachable`.
    pub status: StatusKind,
    /// `eta` (N, N·m or their mix along the screw); `null` unless optimal.
    pub eta: Option<f64>,
    /// `unbounded`: the supports that make it so.
    pub unbounded_supports: Vec<String>,
    /// `solver_failure`: the solver's own status.
    pub solver_status: Option<String>,
    /// Finger wrenches.
    pub fingers: Vec<WrenchRecord>,
    /// Environment wrenches (support reactions).
    pub environment: Vec<WrenchRecord>,
    /// Joint torques per manipulator.
    pub joint_torques: Vec<JointTorqueRecord>,
    /// The mode of every environment contact that is not a joint (`sticking`,
    /// `sliding`, `separating`, `blocked`), whatever the status.
    #[serde(default)]
    pub modes: Vec<ModeRecord>,
    /// Solver iterations.
    pub iterations: u32,
    /// Wall-clock solve time, µs. Not in the `/pose/solution` messages (it
    /// differs between runs): it is stored in the `wall_clock` metadata record.
    #[serde(skip)]
    #[schemars(skip)]
    pub solve_us: f64,
}

/// One pose of a case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PoseRecord {
    /// Pose index along the motion.
    pub index: usize,
    /// Cumulative motion coordinate, rad or m.
    pub s: f64,
    /// The motion segment.
    pub segment: usize,
    /// The object's pose in the world.
    pub world_from_body: TransformRecord,
    /// The problem.
    pub problem: ProblemRecord,
    /// The solve.
    pub solution: SolutionRecord,
    /// Every finger's serial chain at the pose (none without manipulators).
    pub chains: Vec<ChainRecord>,
}

/// The global outcome of a case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct GlobalRecord {
    /// `eta* = min_k eta_k`, `null` unless every pose is optimal.
    pub eta: Option<f64>,
    /// `optimal`, or the status of the first pose that is not.
    pub status: StatusKind,
    /// The pose of the minimum.
    pub argmin: Option<usize>,
    /// The pose that makes the motion not optimal (the first infeasible one first).
    pub first_not_optimal: Option<usize>,
    /// Where `eta` first crosses zero, in the motion coordinate.
    pub zero_crossing_s: Option<f64>,
}

/// A force (and moment) applied to the simulated object, in the world.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct AppliedForceRecord {
    /// Who applies it (a finger's name).
    pub name: String,
    /// Point of application, world, m.
    pub point_world_m: [f64; 3],
    /// Force, world, N.
    pub force_world_n: [f64; 3],
    /// Moment, world, N·m (besides the force's moment about the point).
    pub moment_world_nm: [f64; 3],
}

/// A contact between the simulated object and the environment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct EnvironmentContactRecord {
    /// The support's name.
    pub name: String,
    /// Contact point, world, m.
    pub point_world_m: [f64; 3],
    /// Normal into the object, world.
    pub normal_world: [f64; 3],
    /// Force on the object, world, N.
    pub force_world_n: [f64; 3],
}

/// The simulated state at one step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SimStepRecord {
    /// Simulated time since the check's start, s.
    pub t_s: f64,
    /// The object's pose.
    pub world_from_body: TransformRecord,
    /// The object's twist `[v; omega]` (velocity of the origin of `{b}`, world), m/s and rad/s.
    pub twist_world: [f64; 6],
    /// Forces applied by the harness (fingers).
    pub applied: Vec<AppliedForceRecord>,
    /// Environment contacts.
    pub environment_contacts: Vec<EnvironmentContactRecord>,
}

/// A verdict of the simulation check.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct VerdictRecord {
    /// `pass`, `fail` or `model_disagrees`.
    pub kind: VerdictKind,
    /// What the scenario expected (`null`: pass).
    pub expected: Option<VerdictKind>,
    /// `kind == expected`.
    pub as_expected: bool,
    /// Why, with the figures.
    pub reason: String,
    /// The checker's figures (no wall-clock times: they would break determinism).
    pub details: serde_json::Value,
}

/// One simulation check: a pose check, or the case's rollout.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SimCheckRecord {
    /// The pose checked; `null` for the rollout along the task.
    pub pose: Option<usize>,
    /// The state per recorded step.
    pub steps: Vec<SimStepRecord>,
    /// The verdict.
    pub verdict: Option<VerdictRecord>,
}

/// The simulation check of a case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SimRecord {
    /// `passed`, `failed`, `as_documented` (read as `model_disagrees` too) or `not_run`.
    pub status: CaseSimStatus,
    /// The details written to results.json.
    pub details: serde_json::Value,
    /// The checks.
    pub checks: Vec<SimCheckRecord>,
}

impl SimRecord {
    /// A case's simulation summary without per-step data, from the status and
    /// the details written to results.json; wall-clock figures (keys
    /// containing `wall`, at any depth) are dropped so that the log stays
    /// deterministic.
    #[must_use]
    pub fn summary(status: CaseSimStatus, details: &serde_json::Value) -> SimRecord {
        SimRecord { status, details: without_wall_clock(details), checks: Vec::new() }
    }
}

/// `value` without the object keys that contain `wall` (wall-clock timings), at any depth.
#[must_use]
pub fn without_wall_clock(value: &serde_json::Value) -> serde_json::Value {
    match value {
        serde_json::Value::Object(m) => serde_json::Value::Object(
            m.iter().filter(|(k, _)| !k.contains("wall")).map(|(k, v)| (k.clone(), without_wall_clock(v))).collect(),
        ),
        serde_json::Value::Array(a) => serde_json::Value::Array(a.iter().map(without_wall_clock).collect()),
        v => v.clone(),
    }
}

/// One case: one value of every swept parameter and one task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct CaseRecord {
    /// The case id.
    pub id: String,
    /// Index into the scenario's variants.
    pub variant: usize,
    /// The task's name.
    pub task: String,
    /// The swept parameters' values.
    pub params: BTreeMap<String, f64>,
    /// Per pose.
    pub poses: Vec<PoseRecord>,
    /// Global result.
    pub global: GlobalRecord,
    /// The simulation check, when one ran or was asked for.
    pub simulation: Option<SimRecord>,
}

/// A whole run of one scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RunRecord {
    /// The resolved scenario.
    pub scenario: ScenarioRecord,
    /// The cases.
    pub cases: Vec<CaseRecord>,
    /// When the run was recorded, ms since the Unix epoch (the only
    /// wall-clock value besides solve times: stored in metadata only).
    #[serde(skip)]
    #[schemars(skip)]
    pub created_unix_ms: u64,
}

impl RunRecord {
    /// The unit of `eta` over the run's tasks, as the plots name it
    /// ([`grasp_metric::eta_unit_label`] of every pose's task pitch).
    #[must_use]
    pub fn eta_unit(&self) -> String {
        let pitch = |h: Option<f64>| h.map_or(grasp_metric::Pitch::Infinite, grasp_metric::Pitch::Finite);
        grasp_metric::eta_unit_label(
            self.cases.iter().flat_map(|c| c.poses.iter().map(|p| pitch(p.problem.task.pitch_m))),
        )
    }

    /// Fills [`ScenarioRecord::cases`] from the cases (pose and simulation
    /// counts), so that the log says what it holds. Called by the writer.
    #[must_use]
    pub fn case_infos(&self) -> Vec<CaseInfo> {
        self.cases
            .iter()
            .map(|c| {
                let sim = c.simulation.as_ref();
                CaseInfo {
                    id: c.id.clone(),
                    variant: c.variant,
                    task: c.task.clone(),
                    pose_count: c.poses.len(),
                    sim_step_count: sim.map_or(0, |s| s.checks.iter().map(|k| k.steps.len()).sum()),
                    sim_verdict_count: sim.map_or(0, |s| s.checks.iter().filter(|k| k.verdict.is_some()).count()),
                }
            })
            .collect()
    }
}
