//! Serial manipulators holding a finger: joints given as screw axes in the
//! home pose (world frame; written as revolute `joints`, or read from a URDF
//! chain by [`urdf`], revolute, continuous and prismatic), product of
//! exponentials at the joint coordinates, the Jacobian of the contact point's
//! twist in the contact frame and the gravity torques of the links against
//! the scenario's gravity (docs/models.md and docs/manipulators.md: `tau = J^T f_c + g`).
//!
//! The fingertip is the contact point fixed to the last link at the grasp's
//! angles. Over the motion, `follow = "held"` keeps the angles, `J` and `g` of
//! the grasp; `follow = "ik"` re-solves the angles at every pose so that the
//! fingertip stays at its contact (damped least squares, warm-started from the
//! previous pose's angles, within the joints' angle limits); a pose it cannot
//! reach is reported per pose ([`ChainPose::unreachable_residual_m`]), not refused.
//! A joint's coordinate is an angle (rad) for a revolute joint and a distance
//! (m) for a prismatic one; "angles" below means both.

//!
//! Files: `chain.rs` the kinematics (screw axes, product of exponentials,
//! `J`, `g`), `model.rs` the resolved [`ManipulatorModel`] and the chain at a
//! pose, `ik.rs` the inverse kinematics of `follow = "ik"`, `build.rs` the
//! chain from the scenario's table, `urdf.rs` a chain from a URDF file.

mod build;
mod chain;
mod ik;
mod model;
mod urdf;

pub(crate) use build::build_manipulator;
pub use ik::{IK_DAMPING, IK_MAX_ITERATIONS, IK_MAX_RETRIES};
pub(crate) use model::unreachable_message;
pub use model::{
    binding_limit, ChainPose, Follow, ManipulatorModel, TorqueLimitSide, BINDING_TOLERANCE, IK_TOLERANCE_M,
};
