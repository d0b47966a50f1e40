//! Compiling one pose into the instantaneous problem of docs/problem-format.md: the
//! fingers' contacts as they are in `{b}` with their manipulators at the
//! pose, every support's contacts (`support.rs`), the weight and the loads
//! in `{b}`, a timed pose's inertial wrench, the task screw in `{b}`
//! (`task.rs`), and with `[contact_modes] model = "from_motion"` every
//! environment contact's mode from the task's motion twist in `{b}` (docs/contact-modes.md).

use grasp_metric::{modes_from_twist, ContactMotion, GraspProblem, Wrench};
use nalgebra::Vector3;

use super::support::support_at;
use super::task::{task_in_body, task_twist_in_body};
use crate::manipulator::unreachable_message;
use crate::model::{ContactModes, SceneModel, TaskModel};
use crate::motion::MotionPose;
use crate::timing::inertial_wrench;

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
                unreachable_message(c.unreachable_residual_m.unwrap_or(f64::NAN))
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
    for (k, s) in model.supports.iter().enumerate() {
        let contacts = support_at(model, s, pose, &moved, &world_from_object)
            .map_err(|message| CompileError { field: format!("support[{k}]"), message })?;
        problem.environment.extend(contacts);
    }
    if !model.object.weight_neglected {
        let weight_b = body_from_world.rotation * (model.gravity_mps2 * model.object.mass_kg);
        problem.external = Wrench::from_force_at_point(weight_b, model.object.center_of_mass_m, Vector3::zeros());
    }
    if let Some(t) = &pose.timing {
        // the contacts also supply the wrench that moves the object so (a
        // weight-neglected object keeps its inertia)
        problem.inertial = inertial_wrench(&model.object.inertia(), &t.twist_body, &t.accel_body);
    }
    for load in &model.loads {
        let w = load.in_body(&pose.world_from_body);
        problem.external = Wrench::new(problem.external.force_n + w.force_n, problem.external.moment_nm + w.moment_nm);
    }
    Ok((problem, chains))
}
