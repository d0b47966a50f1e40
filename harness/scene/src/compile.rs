//! Compiling one pose into the instantaneous problem of SPEC section 7: the
//! fingers' contacts as they are in `{b}`, environment contacts found anew,
//! joints as `fixed` supports whose spring component comes from the joint
//! coordinate, gravity rotated into `{b}`, the task screw in `{b}`, and with
//! `[contact_modes] model = "from_motion"` every environment contact's mode
//! from the task's motion twist in `{b}` (SPEC section 9).

use grasp_metric::{
    contact_frame, joint_coordinate, modes_from_twist, Component, Contact, ContactModel, ContactMotion, GraspProblem,
    Pitch, Screw, Twist, Wrench,
};
use nalgebra::{Point3, Vector3};

use crate::convert::transform_point;
use crate::extract::{contact_points, contact_points_ground, support_contacts};
use crate::model::{ContactModes, JointKind, SceneModel, SupportModel, TaskFrame, TaskModel};
use crate::motion::MotionPose;

/// Why a pose could not be compiled (a modelling problem of the scenario,
/// e.g. the object penetrating a support). Displayed as `field: message`;
/// [`crate::Scenario`] locates it in the file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CompileError {
    /// The field most related to the problem (e.g. `support[0]`).
    pub field: String,
    /// What went wrong.
    pub message: String,
}

impl std::fmt::Display for CompileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.field, self.message)
    }
}

impl std::error::Error for CompileError {}

/// The task screw in `{b}` at a pose.
pub fn task_in_body(model: &SceneModel, task: &TaskModel, pose: &MotionPose) -> Screw {
    let body_from_world = pose.world_from_body.inverse();
    let origin_world = pose.world_from_body.translation.vector;
    match task.direction {
        Some(d) => {
            let pitch = task.pitch.unwrap_or(Pitch::Infinite);
            match task.frame {
                TaskFrame::Body => Screw::new(d.into_inner(), task.point_m.unwrap_or_else(Vector3::zeros), pitch)
                    .expect("unit direction"),
                TaskFrame::World => {
                    let p = task.point_m.unwrap_or(origin_world);
                    Screw::new(body_from_world.rotation * d.into_inner(), transform_point(&body_from_world, &p), pitch)
                        .expect("unit direction")
                }
            }
        }
        None => {
            let seg = &model.segments[pose.segment];
            let l = body_from_world.rotation * seg.twist.direction.into_inner();
            match seg.twist.pitch {
                // a translation: a pure force along it through the segment's point ({b} origin by default)
                Pitch::Infinite => Screw::new(l, Vector3::zeros(), Pitch::Finite(0.0)).expect("unit"),
                Pitch::Finite(h) => {
                    let q = transform_point(&body_from_world, &seg.twist.point_m);
                    let pitch = if h == 0.0 { Pitch::Infinite } else { seg.wrench_pitch.unwrap_or(Pitch::Infinite) };
                    Screw::new(l, q, pitch).expect("unit")
                }
            }
        }
    }
}

/// The task's motion twist in `{b}` at a pose (SPEC section 9): the task's
/// `twist` moved from its frame into `{b}`, else the default of the task
/// screw in `{b}` (a translation along `l` for `h = 0`, a rotation about the
/// axis through the task's point for `h = inf`); `None` for another pitch
/// without a twist (the scenario reader refuses that with modes from the motion).
#[must_use]
pub fn task_twist_in_body(model: &SceneModel, task: &TaskModel, pose: &MotionPose) -> Option<Twist> {
    match (task.twist, task.frame) {
        (Some(t), TaskFrame::Body) => Some(t),
        (Some(t), TaskFrame::World) => Some(t.transformed(&pose.world_from_body.inverse())),
        (None, _) => task_in_body(model, task, pose).task_motion_twist(),
    }
}

/// A finger's manipulator at one compiled pose.
#[derive(Clone, Debug, PartialEq)]
pub struct ChainState {
    /// The finger's name.
    pub finger: String,
    /// The finger's index in the problem's fingers.
    pub finger_index: usize,
    /// The joints' names ([`crate::ManipulatorModel::joint_names`]).
    pub joint_names: Vec<String>,
    /// The joint coordinates at the pose, rad (m for a prismatic joint):
    /// the grasp's (`held`) or the solved ones (`ik`; the closest the solve
    /// came when out of reach).
    pub angles_rad: Vec<f64>,
    /// `follow = "ik"` out of reach: how far the fingertip stays from its contact, m.
    pub unreachable_residual_m: Option<f64>,
}

/// One pose compiled: the problem and every finger's manipulator at it.
#[derive(Clone, Debug)]
pub struct CompiledPose {
    /// The problem (with `J` and `g` at the chains' angles, also where one is out of reach).
    pub problem: GraspProblem,
    /// Per finger on a manipulator, in finger order.
    pub chains: Vec<ChainState>,
    /// With `[contact_modes] model = "from_motion"`: how the task's motion
    /// twist moves each environment contact (normal velocity, slip) and the
    /// mode it gives (the problem's contacts carry those modes); empty with
    /// the sticking model.
    pub contact_motion: Vec<ContactMotion>,
}

impl CompiledPose {
    /// The first chain that cannot reach its contact (the pose is `unreachable`).
    #[must_use]
    pub fn unreachable(&self) -> Option<&ChainState> {
        self.chains.iter().find(|c| c.unreachable_residual_m.is_some())
    }
}

/// Compiles the problem at one pose for one task. A pose where a `follow =
/// "ik"` chain cannot reach its contact is an error here (naming the
/// finger, the pose and the residual): its `J` would be that of angles that
/// do not touch; [`compile_pose_with_chains`] reports it instead.
pub fn compile_pose(model: &SceneModel, task: &TaskModel, pose: &MotionPose) -> Result<GraspProblem, CompileError> {
    let compiled = compile_pose_with_chains(model, task, pose)?;
    if let Some(c) = compiled.unreachable() {
        return Err(CompileError {
            field: format!("finger[{}].manipulator", c.finger_index),
            message: format!(
                "finger {:?} at pose {} (s = {}): {}",
                c.finger,
                pose.index,
                pose.s,
                crate::manipulator::unreachable_message(c.unreachable_residual_m.unwrap_or(f64::NAN))
            ),
        });
    }
    Ok(compiled.problem)
}

/// Compiles the problem at one pose for one task, with every manipulator's
/// joint coordinates there and whether it reaches its contact, and with
/// modes from the motion every environment contact's mode.
pub fn compile_pose_with_chains(
    model: &SceneModel,
    task: &TaskModel,
    pose: &MotionPose,
) -> Result<CompiledPose, CompileError> {
    let (problem, chains) = compile_sticking(model, task, pose)?;
    let ContactModes::FromMotion { tolerance } = model.contact_modes else {
        return Ok(CompiledPose { problem, chains, contact_motion: Vec::new() });
    };
    let field = || format!("task[{}]", model.tasks.iter().position(|t| t.name == task.name).unwrap_or(0));
    let Some(twist) = task_twist_in_body(model, task, pose) else {
        return Err(CompileError {
            field: format!("{}.twist", field()),
            message: format!("task {:?} needs a twist for modes from the motion (a finite wrench pitch)", task.name),
        });
    };
    let (problem, contact_motion) = modes_from_twist(&problem, &twist, tolerance)
        .map_err(|e| CompileError { field: field(), message: format!("modes from the task's twist: {e}") })?;
    Ok(CompiledPose { problem, chains, contact_motion })
}

/// The problem at one pose with the paper's sticking model, and the chains' states.
fn compile_sticking(
    model: &SceneModel,
    task: &TaskModel,
    pose: &MotionPose,
) -> Result<(GraspProblem, Vec<ChainState>), CompileError> {
    let body_from_world = pose.world_from_body.inverse();
    let mut problem = GraspProblem::new(task_in_body(model, task, pose));
    let mut chains = Vec::new();
    for (i, f) in model.fingers.iter().enumerate() {
        problem.fingers.push(f.contact.clone());
        if let Some(chain) = &f.manipulator {
            let at = chain.at_pose(pose, &f.contact.body_from_contact);
            let mut m = at.manipulator;
            m.finger = i;
            problem.manipulators.push(m);
            chains.push(ChainState {
                finger: f.contact.name.clone(),
                finger_index: i,
                joint_names: chain.joint_names.clone(),
                angles_rad: at.angles_rad.iter().copied().collect(),
                unreachable_residual_m: at.unreachable_residual_m,
            });
        }
    }
    let world_from_object = pose.world_from_body * model.object.shape.owner_from_shape;
    let start_inv = model.object.world_from_body_start.inverse();
    // displacement of the object since the start of the motion, world
    let moved = pose.world_from_body * start_inv;
    let seg = &model.segments[pose.segment];
    for (k, s) in model.supports.iter().enumerate() {
        let field = format!("support[{k}]");
        let err = |message: String| CompileError { field: field.clone(), message };
        match s {
            SupportModel::Ground { name, contact, .. } | SupportModel::Static { name, contact, .. } => {
                let tol = model.contact_tolerance_m;
                let object_shape = model.object.shape.shape.as_ref();
                let points = match s {
                    SupportModel::Ground { point_m, normal, .. } => {
                        contact_points_ground(point_m, normal, object_shape, &world_from_object, tol)
                    }
                    SupportModel::Static { shape, .. } => contact_points(
                        shape.shape.as_ref(),
                        &shape.owner_from_shape,
                        object_shape,
                        &world_from_object,
                        tol,
                    ),
                    SupportModel::Joint { .. } => Ok(Vec::new()),
                }
                .map_err(err)?;
                if let Some(deep) = points.iter().find(|p| p.dist_m < -tol) {
                    return Err(err(format!(
                        "the object penetrates support {name:?} by {:.6} m at pose {} (s = {:.6}); check the motion and the object's initial pose",
                        -deep.dist_m, pose.index, pose.s
                    )));
                }
                let kept: Vec<_> = points
                    .into_iter()
                    .filter(|p| {
                        !contact.keep_motion_axis || {
                            let l = seg.twist.direction.into_inner();
                            let d = p.point_m - seg.twist.point_m;
                            (d - l * l.dot(&d)).norm() <= tol.max(1e-9)
                        }
                    })
                    .collect();
                problem.environment.extend(support_contacts(name, &kept, &body_from_world, contact).map_err(err)?);
            }
            SupportModel::Joint {
                name,
                kind,
                point_m,
                axis,
                stiffness,
                rest,
                friction_n,
                friction_nm,
                moment_nm,
                pitch_m_per_rad,
                fn_min_n,
                fn_max_n,
                ..
            } => {
                let point_now = (moved * Point3::from(*point_m)).coords;
                let position = transform_point(&body_from_world, &point_now);
                let axis_b = body_from_world.rotation * axis.into_inner();
                let hint = if axis_b.cross(&Vector3::x()).norm() > 1e-6 { Vector3::x() } else { Vector3::y() };
                let frame =
                    contact_frame(position, axis_b, Some(hint)).map_err(|e| err(format!("bad joint frame ({e:?})")))?;
                let mut comps = [Component::Free; 6];
                let q = kind.motion().map_or(0.0, |m| joint_coordinate(m, point_m, axis, &moved));
                match kind {
                    JointKind::Hinge | JointKind::Screw => {
                        // the spring, the constant moment, and Coulomb friction against the rotation
                        let held = -stiffness * (q - rest) + moment_nm;
                        let along = seg.rotation_about(axis);
                        comps[5] = if *friction_nm == 0.0 {
                            Component::Value(held)
                        } else if along.abs() > 1e-9 {
                            Component::Value(held - friction_nm * along.signum())
                        } else {
                            Component::Boxed { min: held - friction_nm, max: held + friction_nm }
                        };
                    }
                    JointKind::Slide => {
                        let spring = -stiffness * (q - rest);
                        let along = seg.translation_along(axis);
                        comps[2] = if *friction_n == 0.0 {
                            Component::Value(spring)
                        } else if along.abs() > 1e-9 {
                            Component::Value(spring - friction_n * along.signum())
                        } else {
                            Component::Boxed { min: spring - friction_n, max: spring + friction_n }
                        };
                    }
                    JointKind::Weld => {}
                }
                if *kind == JointKind::Screw {
                    // the thread: f_z (along the axis) carries m_z with it
                    comps[2] = Component::Helical { pitch_m_per_rad: *pitch_m_per_rad };
                }
                let mut joint = Contact::new(name.clone(), frame, ContactModel::Fixed(comps));
                joint.fn_min_n = *fn_min_n;
                joint.fn_max_n = *fn_max_n;
                problem.environment.push(joint);
            }
        }
    }
    if !model.object.weight_neglected {
        let weight_b = body_from_world.rotation * (model.gravity_mps2 * model.object.mass_kg);
        problem.external = Wrench::from_force_at_point(weight_b, model.object.center_of_mass_m, Vector3::zeros());
    }
    if let Some(t) = &pose.timing {
        // the contacts also supply the wrench that moves the object so (a
        // weight-neglected object keeps its inertia)
        problem.inertial = crate::timing::inertial_wrench(&model.object.inertia(), &t.twist_body, &t.accel_body);
    }
    for load in &model.loads {
        let w = load.in_body(&pose.world_from_body);
        problem.external = Wrench::new(problem.external.force_n + w.force_n, problem.external.moment_nm + w.moment_nm);
    }
    Ok((problem, chains))
}
