//! The scenario file as written (serde, unknown fields rejected, fixed-size
//! arrays of exactly their length). Semantic checks and parameter
//! substitution happen in `build.rs` (and `scenario.rs`, `settings.rs`);
//! this file only fixes the syntax. The README documents every field with an
//! example.

use std::collections::BTreeMap;

use grasp_metric::Exact;
use schemars::JsonSchema;
use serde::Deserialize;

use crate::expr::Num;

/// A 3-vector whose entries may be expressions over parameters (exactly three).
pub(crate) type Vec3 = Exact<Num, 3>;

/// The JSON Schema (2020-12) of a scenario file (a TOML document read as
/// JSON), generated from the reader's types; committed as
/// `harness/scene/schema/scenario.schema.json` for editors with TOML schema
/// support (the shipped scenarios open with `#:schema` pointing at it). A
/// number that may be an expression is `number | string`; the reader checks
/// more than the schema can say (units, ranges, which fields a shape or
/// support kind takes, the expressions themselves).
#[must_use]
pub fn scenario_schema() -> String {
    let schema = schemars::schema_for!(ScenarioFile);
    serde_json::to_string_pretty(&schema).expect("a schema serialises") + "\n"
}

/// A grasp-harness scenario file: an object, the fingers holding it, the
/// environment supports, the motion and the task screws (see the README's
/// "Format, annotated").
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(title = "harness scenario file")]
pub(crate) struct ScenarioFile {
    pub name: Option<String>,
    pub description: Option<String>,
    /// World gravity, m/s^2 (default `[0, 0, -9.81]`).
    pub gravity: Option<Vec3>,
    /// How far a finger or support may be from the surface and still touch, m.
    pub contact_tolerance: Option<f64>,
    /// Parameters: a number is a constant, a list of numbers is swept (one
    /// case per value), a string is derived (an expression over others).
    #[serde(default)]
    pub parameters: BTreeMap<String, ParamValue>,
    pub object: ObjectFile,
    #[serde(default)]
    pub finger: Vec<FingerFile>,
    #[serde(default)]
    pub support: Vec<SupportFile>,
    #[serde(default)]
    pub motion: Vec<SegmentFile>,
    #[serde(default)]
    pub task: Vec<TaskFile>,
    /// External wrenches on the object besides its weight (a push, a pull, a
    /// torque): in the metric's balance and applied in the simulation alike.
    #[serde(default)]
    pub load: Vec<LoadFile>,
    /// Which contact model the environment contacts follow: the paper's
    /// sticking cones (the default) or modes from the task motion.
    pub contact_modes: Option<ContactModesFile>,
    pub validation: Option<ValidationFile>,
    pub output: Option<OutputFile>,
    /// Where `harness plan` samples finger placements (docs/plan.md);
    /// `harness run` does not read it.
    pub plan: Option<PlanFile>,
}

/// `[plan]`: how `harness plan` samples candidate placements. Fingers not
/// named in `finger` (nor as a pair's second) keep the scenario's placement.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct PlanFile {
    /// Seed of the sampler (default 0): the same seed gives the same candidates.
    pub seed: Option<u64>,
    /// A two-finger pinch: the second finger goes where the line along the
    /// first's inward normal leaves the object.
    pub pair: Option<Exact<String, 2>>,
    /// With `pair`: keep pairs whose fingertips are this far apart, `[min, max]`, m.
    pub aperture_m: Option<Exact<Num, 2>>,
    /// Per finger (by name): the surface region its placements are sampled from.
    #[serde(default)]
    pub finger: BTreeMap<String, PlanFingerFile>,
}

/// `[plan.finger.NAME]`: a region of the object's surface and how many
/// placements to sample on it. The region is the intersection of what is
/// given (`part`, `face`, `within`); nothing given is the whole surface.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct PlanFingerFile {
    /// A part of a compound object, by index (0-based, file order).
    pub part: Option<usize>,
    /// A face of a box (the object, or the part): `"+x"`, `"-x"`, `"+y"`, `"-y"`, `"+z"`, `"-z"`.
    pub face: Option<String>,
    /// A box-shaped region in `{b}`: keep surface points with `min <= p <= max`, m.
    pub within: Option<PlanBoxFile>,
    /// How many placements to sample (uniform over the region's area).
    pub count: Option<usize>,
    /// A spacing instead of a count, m: a grid on a box face, elsewhere
    /// `area / spacing^2` samples.
    pub spacing_m: Option<Num>,
}

/// An axis-aligned box in `{b}`, m.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct PlanBoxFile {
    pub min: Vec3,
    pub max: Vec3,
}

/// `[contact_modes]`: the paper's sticking cones, or every environment
/// contact's mode (sticking, sliding, separating, blocked) derived from the
/// task's motion twist at each pose (docs/contact-modes.md).
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct ContactModesFile {
    /// `"sticking"` (default) or `"from_motion"`.
    pub model: Option<ContactModesModelFile>,
    /// m per unit of task motion (default 1e-9): a contact whose normal
    /// velocity and slip are within it is sticking.
    pub tolerance: Option<f64>,
}

/// `model` of `[contact_modes]`.
#[derive(Debug, Deserialize, JsonSchema, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub(crate) enum ContactModesModelFile {
    /// The paper's friction cones at every environment contact.
    Sticking,
    /// Modes from the task's motion twist at each pose.
    FromMotion,
}

/// A parameter: one value (a constant), a list (swept: one curve per value),
/// or an expression over other parameters (derived: evaluated per case,
/// after the swept values).
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(untagged)]
pub(crate) enum ParamValue {
    /// A constant.
    One(f64),
    /// Swept: one case per value.
    Many(Vec<f64>),
    /// Derived: an expression over other parameters (`"r + 0.002"`).
    Derived(String),
}

/// An orientation: a rotation by an angle about an axis.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct RotationFile {
    pub axis: Vec3,
    pub angle: Option<Num>,
    pub angle_deg: Option<Num>,
}

/// A shape, tagged by `type`. Lengths in m; `center`/`rotation` place the
/// shape in the frame of its owner (the object's `{b}`, a fingertip's frame,
/// the world for static supports, the compound for parts).
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct ShapeFile {
    #[serde(rename = "type")]
    pub kind: ShapeKind,
    /// Full edge lengths of a box (NOT half-extents), m.
    pub size: Option<Vec3>,
    pub radius: Option<Num>,
    /// Full length of a cylinder or of a capsule's segment, m.
    pub length: Option<Num>,
    /// The axis of a cylinder or capsule: "x", "y" or "z" (default "z").
    pub axis: Option<String>,
    /// Mesh file: absolute, or looked up next to the scenario, in `../assets/` and in `assets/`.
    pub file: Option<String>,
    /// Uniform scale applied to mesh vertices (default 1).
    pub scale: Option<f64>,
    pub center: Option<Vec3>,
    pub rotation: Option<RotationFile>,
    pub parts: Option<Vec<ShapeFile>>,
}

/// The shape kinds.
#[derive(Debug, Deserialize, JsonSchema, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub(crate) enum ShapeKind {
    Box,
    Sphere,
    Cylinder,
    Capsule,
    ConvexMesh,
    TriMesh,
    Compound,
}

/// The manipulated object.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct ObjectFile {
    pub shape: ShapeFile,
    /// kg; must be > 0 (the simulation needs an inertia even when the weight is neglected).
    pub mass: Num,
    /// In `{b}`, m (default: the shape's centroid).
    pub center_of_mass: Option<Vec3>,
    /// Ignore the object's weight in the metric and in the simulation.
    #[serde(default)]
    pub weight_neglected: bool,
    /// `{b}` in the world at the start of the motion, m.
    pub position: Option<Vec3>,
    pub rotation: Option<RotationFile>,
}

/// The contact models (docs/models.md).
#[derive(Debug, Deserialize, JsonSchema, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub(crate) enum ModelFile {
    Sfce,
    Pcwf,
    Frictionless,
}

/// A finger: where its tip touches the object and its contact model.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct FingerFile {
    pub name: String,
    /// The point of the object's surface the fingertip touches, in `{b}`, m.
    pub at: Vec3,
    /// The direction the finger pushes (into the object), in `{b}`; default:
    /// the surface normal at `at`.
    pub approach: Option<Vec3>,
    /// Tangent hint for the contact frame's `t` axis, in `{b}`.
    pub tangent: Option<Vec3>,
    /// The fingertip's shape (default a sphere of radius 5 mm).
    pub fingertip: Option<ShapeFile>,
    pub model: ModelFile,
    pub mu: Option<Num>,
    pub e: Option<Vec<Num>>,
    /// sfce only: the torsion cap `|m_n| <= sigma f_n`, m.
    pub sigma: Option<Num>,
    pub fn_max: Option<Num>,
    pub fn_min: Option<Num>,
    pub manipulator: Option<ManipulatorFile>,
}

/// A serial manipulator holding a finger (product of exponentials, world
/// frame): revolute `joints` written here, or a `urdf` chain.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct ManipulatorFile {
    /// One revolute joint per entry: its axis and a point on it in the home pose (world). Not with `urdf`.
    #[serde(default)]
    pub joints: Vec<JointFile>,
    /// A URDF file holding the chain instead of `joints` and `link`: a path
    /// relative to the scenario file (next to it, in `../assets/` or in `assets/`).
    pub urdf: Option<String>,
    /// `urdf`: the link the chain starts from (placed by `base_position`, `base_rotation`).
    pub base_link: Option<String>,
    /// `urdf`: the link whose origin touches the contact at the grasp.
    pub tip_link: Option<String>,
    /// `urdf`: the base link's frame in the world, m (default the origin).
    pub base_position: Option<Vec3>,
    /// `urdf`: the base link's orientation in the world (default none).
    pub base_rotation: Option<RotationFile>,
    /// Joint coordinates at the grasp, rad (m for a prismatic joint; default all zero = the home pose).
    pub angles: Option<Vec<Num>>,
    /// Lower joint-torque limits, N·m (N for a prismatic joint); default none, or the URDF's `-effort`.
    pub torque_min: Option<Vec<Num>>,
    /// Upper joint-torque limits, N·m; default none, or the URDF's `effort`.
    pub torque_max: Option<Vec<Num>>,
    /// Links for the gravity torques: link `i` moves with joints `0..=i`. Not with `urdf`.
    #[serde(default)]
    pub link: Vec<LinkFile>,
    /// How the chain follows the motion (default `held`).
    pub follow: Option<FollowFile>,
    /// Lower joint limits, rad or m (one per joint); default none, or the URDF's `lower`.
    pub angle_min: Option<Vec<Num>>,
    /// Upper joint limits, rad or m; default none, or the URDF's `upper`.
    pub angle_max: Option<Vec<Num>>,
}

/// `follow` of a manipulator: `held` keeps the grasp's angles, `ik` re-solves them at every pose.
#[derive(Debug, Deserialize, JsonSchema, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub(crate) enum FollowFile {
    Held,
    Ik,
}

/// One revolute joint of a manipulator.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct JointFile {
    pub axis: Vec3,
    pub point: Vec3,
}

/// One link of a manipulator (its mass and centre of mass in the home pose, world).
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct LinkFile {
    pub mass: Num,
    pub center_of_mass: Vec3,
}

/// The support kinds.
#[derive(Debug, Deserialize, JsonSchema, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub(crate) enum SupportKind {
    Ground,
    Static,
    Hinge,
    Slide,
    Screw,
    Weld,
}

/// An environment support: a ground plane, a static shape, or a joint.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct SupportFile {
    pub name: String,
    #[serde(rename = "type")]
    pub kind: SupportKind,
    /// Ground: a point on the plane; joints: a point on the axis; world, m.
    pub point: Option<Vec3>,
    /// Ground: the plane's normal (out of the ground, default +z).
    pub normal: Option<Vec3>,
    /// Joints: the axis, world.
    pub axis: Option<Vec3>,
    /// Screw: the thread's lead, m per turn: the advance along `axis` per
    /// turn about it (right-handed thread > 0, left-handed < 0; the same for
    /// either direction of `axis`).
    pub lead: Option<Num>,
    /// Static: the shape, placed by `position`/`rotation` in the world.
    pub shape: Option<ShapeFile>,
    pub position: Option<Vec3>,
    pub rotation: Option<RotationFile>,
    /// Contact model of ground and static contacts (default pcwf).
    pub model: Option<ModelFile>,
    pub mu: Option<Num>,
    pub e: Option<Vec<Num>>,
    /// Ground/static sfce contacts: the torsion cap `|m_n| <= sigma f_n`, m.
    pub sigma: Option<Num>,
    pub tangent: Option<Vec3>,
    pub fn_max: Option<Num>,
    pub fn_min: Option<Num>,
    /// Ground/static: which manifold points to keep: "all" or "motion_axis".
    pub keep: Option<String>,
    /// Joints: spring stiffness (N·m/rad or N/m), rest coordinate, damping, limits.
    pub stiffness: Option<Num>,
    pub rest: Option<Num>,
    pub damping: Option<Num>,
    pub limits: Option<Exact<Num, 2>>,
    /// Coulomb friction opposing the motion: a slide's force along the axis
    /// (N), a hinge's or a screw's moment about it (N·m).
    pub friction: Option<Num>,
    /// Hinge and screw: a constant moment about the axis that the joint applies to the
    /// object (right-handed about `axis`), N·m; added to the spring's.
    pub moment: Option<Num>,
}

/// `[[load]]`: an external wrench on the object, `[force; point x force + moment]`.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct LoadFile {
    /// Names the load in reports and in the simulation's notes.
    pub name: String,
    /// N, in `frame` (default zero).
    pub force: Option<Vec3>,
    /// A point on the force's line of action, m, in `frame` (default the
    /// origin of `{b}` at each pose).
    pub point: Option<Vec3>,
    /// A free moment, N·m, in `frame` (default zero).
    pub moment: Option<Vec3>,
    /// `"world"` (default: fixed in the world as the object moves) or `"body"` (fixed in `{b}`).
    pub frame: Option<String>,
}

/// One constant screw motion of the object, world frame.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct SegmentFile {
    pub axis: Vec3,
    /// A point on the twist axis (default the world origin).
    pub point: Option<Vec3>,
    /// Twist pitch, m/rad: 0 a pure rotation (default), "inf" a translation.
    pub pitch: Option<Num>,
    /// Rad for rotations and screws, m for translations.
    pub magnitude: Option<Num>,
    /// Degrees, for rotations and screws.
    pub angle_deg: Option<Num>,
    pub steps: usize,
    /// Wrench pitch of the default task screw for a general screw motion, m.
    pub wrench_pitch: Option<Num>,
    /// A timed segment (docs/timed-motions.md): seconds from rest to rest. Either
    /// every segment is timed or none (quasi-static).
    pub duration_s: Option<Num>,
    /// `"trapezoid"` (default with `duration_s`) or `"minimum_jerk"`.
    pub profile: Option<String>,
    /// Trapezoid only: the fraction of the duration spent accelerating (and
    /// decelerating), in (0, 0.5]; default 0.25.
    pub accel_fraction: Option<Num>,
}

/// A named task wrench screw.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct TaskFile {
    pub name: String,
    pub direction: Option<Vec3>,
    pub point: Option<Vec3>,
    pub pitch: Option<Num>,
    /// "world" (default) or "body".
    pub frame: Option<String>,
    /// With `[contact_modes] model = "from_motion"`: the task's motion twist
    /// `[vx, vy, vz, wx, wy, wz]` per unit of task motion, in `frame` (`v` the
    /// velocity of the frame's origin). Default: a translation along the
    /// direction for a pure force, a rotation about the axis through `point`
    /// for a pure moment; required for any other wrench pitch.
    pub twist: Option<Exact<Num, 6>>,
}

/// Settings of the simulation check.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct ValidationFile {
    pub simulate: Option<bool>,
    pub stride: Option<usize>,
    pub poses: Option<Vec<usize>>,
    pub horizon_s: Option<f64>,
    pub expect: Option<String>,
    #[serde(default)]
    pub expect_cases: BTreeMap<String, String>,
    pub rollout: Option<bool>,
    pub acceleration_tolerance: Option<f64>,
    /// The bracket's delta (docs/simulation.md): resistances (1 - delta) eta and (1 + delta) eta; default 0.02, in (0, 0.5].
    #[serde(default)]
    pub bracket_delta: Option<f64>,
    /// Largest error of the bracket's acceleration, as a fraction of eta / I_eff; default 0.015, below bracket_delta.
    #[serde(default)]
    pub bracket_tolerance: Option<f64>,
    pub slip_tolerance_m: Option<f64>,
    #[serde(default)]
    pub known: Vec<KnownFile>,
}

/// `[[validation.known]]`: a documented outcome of some cases' poses.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct KnownFile {
    pub cases: Option<Vec<String>>,
    pub poses: Option<Vec<usize>>,
    pub expect: String,
    pub why: String,
}

/// Output settings (recorders, plots, problem dumps).
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct OutputFile {
    pub record: Option<bool>,
    pub mcap: Option<bool>,
    pub rerun: Option<bool>,
    pub plots: Option<bool>,
    pub dump_problems: Option<bool>,
}
