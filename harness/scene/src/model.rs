//! The resolved scene of one assignment of the swept parameters: everything
//! checked, in SI units, frames named by what they map.

use std::collections::BTreeMap;

use grasp_metric::{Contact, ContactModel, Pitch, Twist};
use nalgebra::{Isometry3, Unit, Vector3};

use crate::manipulator::ManipulatorModel;
use crate::motion::Segment;
use crate::shape::PlacedShape;

/// The manipulated object.
#[derive(Clone, Debug)]
pub struct ObjectModel {
    /// The object's shape in `{b}`.
    pub shape: PlacedShape,
    /// Mass, kg (> 0).
    pub mass_kg: f64,
    /// Centre of mass in `{b}`, m.
    pub center_of_mass_m: Vector3<f64>,
    /// When true gravity acts on the object neither in the metric nor in the simulation.
    pub weight_neglected: bool,
    /// `{b}` in the world at the start of the motion.
    pub world_from_body_start: Isometry3<f64>,
}

impl ObjectModel {
    /// Mass, centre of mass and the shape's rotational inertia about it
    /// (uniform density over the shape, moved with `center_of_mass`): the
    /// metric's inertial wrench and the simulation's body both use it.
    #[must_use]
    pub fn inertia(&self) -> crate::timing::Inertia {
        crate::timing::Inertia {
            mass_kg: self.mass_kg,
            com_m: self.center_of_mass_m,
            inertia_com_kgm2: self.shape.inertia_centroid_per_kg_m2 * self.mass_kg,
        }
    }
}

/// A finger: its contact in `{b}` (fixed in `{b}`: fingers move rigidly with
/// the object) and the fingertip that locates it.
#[derive(Clone, Debug)]
pub struct FingerModel {
    /// The contact, frame in `{b}`, with model and bounds.
    pub contact: Contact,
    /// The fingertip shape in its own frame.
    pub fingertip: PlacedShape,
    /// The fingertip frame in `{b}` (it touches the object at the contact).
    pub body_from_fingertip: Isometry3<f64>,
    /// The distance parry measured between fingertip and object, m (within tolerance).
    pub gap_m: f64,
    /// The manipulator holding this finger: its joint-torque limits, `J` and
    /// `g` at the grasp, and how it follows the motion.
    pub manipulator: Option<ManipulatorModel>,
    /// The file's `tangent` hint in `{b}` (kept so that a finger moved
    /// elsewhere by `harness plan` gets its frame by the same rule).
    pub tangent_hint: Option<Vector3<f64>>,
}

/// Contact parameters of a ground or static support.
#[derive(Clone, Copy, Debug)]
pub struct SupportContact {
    /// The model (sfce, pcwf or frictionless) with its friction.
    pub model: ContactModel,
    /// Tangent hint in the world, if any.
    pub tangent_world: Option<Vector3<f64>>,
    /// Optional normal-force bounds, N.
    pub fn_min_n: Option<f64>,
    /// Optional normal-force bounds, N.
    pub fn_max_n: Option<f64>,
    /// Keep only manifold points on the current motion segment's axis.
    pub keep_motion_axis: bool,
}

/// The kind of a joint support.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Revolute about `axis`: the spring moment about the axis is `-k (q - q_rest)`.
    Hinge,
    /// Prismatic along `axis`: the spring force is `-k (q - q_rest)`, plus
    /// Coulomb friction opposing the motion.
    Slide,
    /// Helical about `axis`: turning by `q` advances by `pitch q` along it
    /// (`SupportModel::Joint::pitch_m_per_rad`); the thread's reaction does
    /// no work along that screw motion, plus Coulomb friction and a constant
    /// moment about the axis.
    Screw,
    /// Rigid: every component free.
    Weld,
}

impl JointKind {
    /// The motion the joint allows (`None` for a weld).
    #[must_use]
    pub fn motion(self) -> Option<grasp_metric::JointMotion> {
        match self {
            JointKind::Hinge | JointKind::Screw => Some(grasp_metric::JointMotion::Revolute),
            JointKind::Slide => Some(grasp_metric::JointMotion::Prismatic),
            JointKind::Weld => None,
        }
    }
}

/// An environment support.
#[derive(Clone, Debug)]
pub enum SupportModel {
    /// A static plane: contacts found anew at each pose from contact manifolds.
    Ground {
        /// Name (contacts are named `name1`, `name2`, ...).
        name: String,
        /// A point of the plane, world.
        point_m: Vector3<f64>,
        /// The plane's normal out of the ground, world.
        normal: Unit<Vector3<f64>>,
        /// Contact parameters.
        contact: SupportContact,
    },
    /// A static shape: contacts found anew at each pose.
    Static {
        /// Name (contacts are named `name1`, `name2`, ...).
        name: String,
        /// The shape, in the world.
        shape: PlacedShape,
        /// Contact parameters.
        contact: SupportContact,
    },
    /// A joint between the world and the object.
    Joint {
        /// Name of the support.
        name: String,
        /// What kind.
        kind: JointKind,
        /// A point on the axis, world (at the start of the motion).
        point_m: Vector3<f64>,
        /// The axis, world.
        axis: Unit<Vector3<f64>>,
        /// Spring stiffness, N·m/rad (hinge) or N/m (slide).
        stiffness: f64,
        /// The spring's rest coordinate, rad or m.
        rest: f64,
        /// Damping, N·m·s/rad or N·s/m (simulation only).
        damping: f64,
        /// Joint limits, rad or m (simulation only).
        limits: Option<[f64; 2]>,
        /// Slide: Coulomb friction force, N.
        friction_n: f64,
        /// Hinge and screw: Coulomb friction moment about the axis, N·m.
        friction_nm: f64,
        /// Hinge and screw: a constant moment about the axis on the object, N·m.
        moment_nm: f64,
        /// Screw: the advance along `axis` per radian turned about it, m/rad
        /// (`lead / 2 pi`); 0 for the other joints.
        pitch_m_per_rad: f64,
        /// Screw: bounds on the thread's force on the object along `axis`, N.
        fn_min_n: Option<f64>,
        /// See `fn_min_n`.
        fn_max_n: Option<f64>,
    },
}

impl SupportModel {
    /// The support's name.
    #[must_use]
    pub fn name(&self) -> &str {
        match self {
            SupportModel::Ground { name, .. }
            | SupportModel::Static { name, .. }
            | SupportModel::Joint { name, .. } => name,
        }
    }
}

/// An external wrench on the object (`[[load]]`), besides its weight.
#[derive(Clone, Debug)]
pub struct LoadModel {
    /// Name.
    pub name: String,
    /// Force, N, in `frame`.
    pub force_n: Vector3<f64>,
    /// A point on its line of action, m, in `frame`; `None`: the origin of `{b}` at the pose.
    pub point_m: Option<Vector3<f64>>,
    /// A free moment, N·m, in `frame`.
    pub moment_nm: Vector3<f64>,
    /// World (fixed in the world as the object moves) or body (fixed in `{b}`).
    pub frame: TaskFrame,
}

impl LoadModel {
    /// The load in `{b}` with the object at `world_from_body`.
    #[must_use]
    pub fn in_body(&self, world_from_body: &Isometry3<f64>) -> grasp_metric::Wrench {
        match self.frame {
            TaskFrame::Body => grasp_metric::Wrench::from_force_at_point(
                self.force_n,
                self.point_m.unwrap_or_else(Vector3::zeros),
                self.moment_nm,
            ),
            TaskFrame::World => {
                let body_from_world = world_from_body.inverse();
                let point_b =
                    self.point_m.map_or_else(Vector3::zeros, |p| (body_from_world * nalgebra::Point3::from(p)).coords);
                grasp_metric::Wrench::from_force_at_point(
                    body_from_world.rotation * self.force_n,
                    point_b,
                    body_from_world.rotation * self.moment_nm,
                )
            }
        }
    }
}

/// Where a task screw is given.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TaskFrame {
    /// World coordinates (rotated into `{b}` at each pose).
    World,
    /// Body coordinates (fixed in `{b}`).
    Body,
}

/// A named task wrench screw; `None` fields default from the motion segment.
#[derive(Clone, Debug)]
pub struct TaskModel {
    /// Name.
    pub name: String,
    /// Direction `l`.
    pub direction: Option<Unit<Vector3<f64>>>,
    /// A point on the axis (default: the origin of `{b}` at the pose).
    pub point_m: Option<Vector3<f64>>,
    /// Wrench pitch.
    pub pitch: Option<Pitch>,
    /// The frame of `direction` and `point`.
    pub frame: TaskFrame,
    /// The task's motion twist in `frame` (`v` the velocity of the frame's
    /// origin), for modes from the motion; `None`: docs/contact-modes.md's default.
    pub twist: Option<Twist>,
}

/// Which contact model the environment contacts follow (`[contact_modes]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactModes {
    /// The paper's sticking friction cones (the default).
    Sticking,
    /// Every environment contact's mode from the task's motion twist at each
    /// pose (docs/contact-modes.md), with this tolerance (m per unit of task motion).
    FromMotion {
        /// The tolerance of [`grasp_metric::modes_from_twist`].
        tolerance: f64,
    },
}

/// Everything of one assignment of the swept parameters.
#[derive(Clone, Debug)]
pub struct SceneModel {
    /// The swept parameters' values of this variant.
    pub params: BTreeMap<String, f64>,
    /// The object.
    pub object: ObjectModel,
    /// The fingers.
    pub fingers: Vec<FingerModel>,
    /// The supports.
    pub supports: Vec<SupportModel>,
    /// The motion.
    pub segments: Vec<Segment>,
    /// The tasks.
    pub tasks: Vec<TaskModel>,
    /// External wrenches on the object besides its weight.
    pub loads: Vec<LoadModel>,
    /// World gravity, m/s^2.
    pub gravity_mps2: Vector3<f64>,
    /// Contact distance tolerance, m.
    pub contact_tolerance_m: f64,
    /// The environment contacts' model: sticking cones or modes from the motion.
    pub contact_modes: ContactModes,
    /// The `[plan]` table (`harness plan`'s sampling), checked; `None` when absent.
    pub plan: Option<PlanModel>,
}

/// A face of a box: the outward normal is `sign` times axis `axis` of the box's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxFace {
    /// 0, 1, 2 for x, y, z.
    pub axis: usize,
    /// +1 or -1.
    pub sign: f64,
}

impl BoxFace {
    /// `"+x"` ... `"-z"`.
    #[must_use]
    pub fn name(&self) -> String {
        format!("{}{}", if self.sign > 0.0 { '+' } else { '-' }, ['x', 'y', 'z'][self.axis])
    }
}

/// How many placements to sample on a region.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SampleAmount {
    /// This many, uniform over the region's area.
    Count(usize),
    /// A grid of this spacing on a box face; elsewhere `area / spacing^2` samples, m.
    Spacing(f64),
}

/// `[plan.finger.NAME]`, checked.
#[derive(Clone, Debug)]
pub struct PlanFingerModel {
    /// Index into [`SceneModel::fingers`].
    pub finger: usize,
    /// The field that wrote it (`plan.finger.c1`), for located errors.
    pub field: String,
    /// A part of a compound object, by index.
    pub part: Option<usize>,
    /// A face of the box (the object or the part).
    pub face: Option<BoxFace>,
    /// A box-shaped region in `{b}`: `[min, max]`, m.
    pub within_m: Option<[Vector3<f64>; 2]>,
    /// How many.
    pub amount: SampleAmount,
}

/// The `[plan]` table, checked: every finger named exists and is not held by
/// a manipulator, the pair is two different fingers, regions are on shapes
/// that have them.
#[derive(Clone, Debug)]
pub struct PlanModel {
    /// The sampler's seed.
    pub seed: u64,
    /// A two-finger pinch: indices into [`SceneModel::fingers`] (the second is placed antipodally).
    pub pair: Option<[usize; 2]>,
    /// With `pair`: the fingertips' distance range, m.
    pub aperture_m: Option<[f64; 2]>,
    /// The sampled fingers, in file order.
    pub fingers: Vec<PlanFingerModel>,
}
