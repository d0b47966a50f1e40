//! One pose of a case compiled into the metric's problem: `pose.rs` the
//! problem (fingers, manipulators, weight, loads, inertia, modes from the
//! motion), `support.rs` a support's contacts at the pose, `task.rs` the
//! task screw and its motion twist in `{b}`.

mod pose;
mod support;
mod task;

pub use pose::{compile_pose, compile_pose_with_chains, ChainState, CompileError, CompiledPose};
pub use support::environment_supports;
pub use task::{task_in_body, task_twist_in_body};
