//! The task-dependent grasp metric of Fakhari, Patankar, Xie and Chakraborty,
//! "Computing a Task-Dependent Grasp Metric Using Second Order Cone Programs",
//! computed as a second-order cone program (a dense interior-point method with
//! an optimality certificate first, clarabel for everything it declines).
//!
//! `eta` is the largest magnitude of a wrench along the task screw `S` that the
//! fingers, the environment supports and the external wrench can produce
//! together, subject to every contact model, force bound and joint-torque
//! limit. Everything fed to the solver is expressed in the body frame `{b}`.
//!
//! Beyond the paper (docs/contact-modes.md), an environment contact may be sliding,
//! separating or blocked under the task's motion ([`ContactMode`],
//! [`modes_from_twist`]); the paper's sticking cone is the default.
//!
//! ```
//! use grasp_metric::prelude::*;
//! use nalgebra::Vector3;
//!
//! // Two antipodal soft fingers on a door handle, a hinge at the origin whose
//! // spring holds 0.1 N·m about +z; the task is a moment about -z.
//! let task = Screw::new(-Vector3::z(), Vector3::zeros(), Pitch::Infinite).unwrap();
//! let friction = Friction { mu: 0.2, e_t: 1.0, e_o: 1.0, e_n_m: 0.03, sigma_m: None };
//! let finger = |name: &str, y: f64, n: f64| {
//!     let frame = contact_frame(Vector3::new(0.1, y, 0.0), Vector3::new(0.0, n, 0.0), Some(Vector3::x())).unwrap();
//!     Contact::new(name, frame, ContactModel::Sfce(friction)).with_fn_max(20.0)
//! };
//! let mut hinge = [Component::Free; 6];
//! hinge[5] = Component::Value(0.1);
//! let mut problem = GraspProblem::new(task);
//! problem.fingers = vec![finger("c1", 0.02, -1.0), finger("c2", -0.02, 1.0)];
//! problem.environment = vec![Contact::new("hinge", nalgebra::Isometry3::identity(), ContactModel::Fixed(hinge))];
//! let solution = solve(&problem, &MetricSettings::default()).unwrap();
//! // 20 N * (0.1 m + 0.2 * 0.02 m) - 0.1 N·m
//! assert!((solution.eta().unwrap() - 1.98).abs() < 1e-6);
//! ```
#![warn(missing_docs)]

mod contact;
mod contact_mode;
mod error;
mod gradient;
mod gws;
mod ipm;
mod kinematics;
pub mod located;
mod modes;
mod problem;
mod problem_file;
mod screw;
mod settings;
mod socp;
mod solution;
mod validate;

pub use contact::{
    contact_frame, default_tangent_hint, Component, Contact, ContactModel, FrameError, Friction, COMPONENT_NAMES,
};
pub use contact_mode::{ContactMode, ModeKind};
pub use error::MetricError;
pub use gradient::{
    finite_differences, ContactGradient, Degeneracy, FdSolve, FiniteDifference, Gradients, ManipulatorGradient,
    NoGradients, TaskGradient,
};
pub use gws::{even_directions, Probe, WRENCH_AXES};
pub use kinematics::{joint_coordinate, JointMotion};
pub use located::{unit_direction, DirectionError, Exact, FieldLocator, LocatedError};
pub use modes::{
    contact_velocity, mode_of, modes_from_twist, sliding_direction, ContactMotion, ModeReport, MODE_TOLERANCE,
};
pub use problem::{GraspProblem, Manipulator};
pub use problem_file::{parse_problem, problem_schema, problem_to_toml, read_problem, ProblemFormat};
pub use screw::{eta_unit_label, skew, wrench_adjoint, Pitch, Screw, ScrewCoordinates, Twist, Wrench};
pub use settings::MetricSettings;
pub use socp::{solve, MetricSolver};
pub use solution::{ContactWrench, JointTorques, MetricStatus, NoOptimum, Solution, SolverUsed, StatusKind};
pub use validate::{ELLIPSE_RANGE, MAX_FRICTION, MAX_PITCH, MAX_WRENCH};

/// The types most users need.
pub mod prelude {
    pub use crate::{
        contact_frame, solve, Component, Contact, ContactMode, ContactModel, Friction, GraspProblem, Manipulator,
        MetricSettings, MetricSolver, MetricStatus, Pitch, Screw, Solution, SolverUsed, Wrench,
    };
}
