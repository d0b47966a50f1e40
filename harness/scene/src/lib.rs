//! Scenarios for the task-dependent grasp metric: the scenario file (TOML),
//! shapes through parry, contact frames extracted from the geometry, the
//! motion discretised into poses, each pose compiled into a
//! [`grasp_metric::GraspProblem`], and the local and global `eta`.
//!
//! Data flow: [`Scenario::load`] (file -> checked [`SceneModel`] per
//! parameter variant) -> [`poses`] -> [`compile_pose`] -> the metric ->
//! [`evaluate_case`] (local `eta`, global `eta*`).
//!
//! Contact modes: with `[contact_modes] model = "from_motion"` each pose's
//! environment contacts get their modes (sticking, sliding, separating,
//! blocked) from the task's motion twist in `{b}` ([`compile_pose_with_chains`],
//! docs/contact-modes.md); the default is the paper's sticking model.
//!
//! Where things are: `file.rs` the file's serde types, `build/` the checked
//! scene built from them (a file per table: `finger.rs`, `support.rs`,
//! `segments.rs` for `[[motion]]`, `task.rs`, `load.rs`, `plan.rs`),
//! `parameters.rs` the sweep, `scenario.rs` the loaded [`Scenario`],
//! `model.rs` the resolved scene, `shape.rs` and `mesh.rs` shapes,
//! `extract.rs` contact frames, `motion.rs` the poses, `manipulator/` the
//! arms (kinematics, inverse kinematics, URDF), `compile/` one pose into a
//! problem, `global_metric/` the pose loop and `eta*`, `meaning.rs` the
//! warnings, `timing.rs` timed motions, `limits.rs` the input limits.
//!
//! Frames: `{b}` is the object's body frame, the world is fixed; transforms
//! are named `a_from_b`. Contact normals point INTO the object. Boxes take
//! full edge lengths (`size`), not half-extents.
//!
//! ```
//! use grasp_scene::{evaluate_case, Scenario};
//! use grasp_metric::{MetricSettings, MetricSolver};
//!
//! let text = r#"
//! [parameters]
//! x_c = [0.05]
//! [object]
//! mass = 0.3
//! weight_neglected = true
//! shape = { type = "box", size = [0.2, 0.04, 0.03], center = [0.1, 0.0, 0.0] }
//! [[finger]]
//! name = "c1"
//! at = ["x_c", 0.02, 0.0]
//! approach = [0.0, -1.0, 0.0]
//! tangent = [1.0, 0.0, 0.0]
//! model = "sfce"
//! mu = 0.2
//! e = [1.0, 1.0, 0.03]
//! fn_max = 20.0
//! [[support]]
//! name = "hinge"
//! type = "hinge"
//! axis = [0.0, 0.0, 1.0]
//! stiffness = 0.6
//! [[motion]]
//! axis = [0.0, 0.0, -1.0]
//! angle_deg = 10.0
//! steps = 10
//! [[task]]
//! name = "turn"
//! "#;
//! let scenario = Scenario::parse(text, std::path::Path::new("door.toml")).unwrap();
//! let mut solver = MetricSolver::new(MetricSettings::default()).unwrap();
//! let result = evaluate_case(&scenario, &scenario.cases[0], &mut solver).unwrap();
//! // one finger: 20 N * (x_c + mu H / 2) - k theta at theta = 10 degrees
//! let expected = 20.0 * (0.05 + 0.2 * 0.02) - 0.6 * 10f64.to_radians();
//! assert!((result.global.eta.unwrap() - expected).abs() < 1e-5);
//! ```
#![warn(missing_docs)]

mod build;
mod compile;
mod convert;
mod error;
mod expr;
mod extract;
mod file;
mod global_metric;
pub mod limits;
mod manipulator;
mod meaning;
mod mesh;
mod model;
mod motion;
mod parameters;
mod resolve;
mod scenario;
mod settings;
mod shape;
pub mod timing;

pub use build::{DEFAULT_CONTACT_TOLERANCE_M, DEFAULT_FINGERTIP_RADIUS_M};
pub use compile::{
    compile_pose, compile_pose_with_chains, environment_supports, task_in_body, task_twist_in_body, ChainState,
    CompileError, CompiledPose,
};
pub use convert::{from_parry_pose, from_parry_vec, to_parry_pose, to_parry_vec};
pub use error::SceneError;
pub use expr::Num;
pub use extract::{
    contact_points, contact_points_ground, default_approach, place_finger, support_contacts, ManifoldPoint,
    PlacementError,
};
pub use file::scenario_schema;
pub use global_metric::{
    evaluate_case, evaluate_case_in, evaluate_cases, global_result, zero_crossings, CaseResult, Crossing, GlobalResult,
    PoseResult, ZeroCrossing,
};
pub use manipulator::{
    binding_limit, ChainPose, Follow, ManipulatorModel, TorqueLimitSide, BINDING_TOLERANCE, IK_DAMPING,
    IK_MAX_ITERATIONS, IK_MAX_RETRIES, IK_TOLERANCE_M,
};
pub use meaning::{reach_warnings, semantic_warnings};
pub use mesh::{parse_obj, parse_stl, read_mesh, MeshData};
pub use model::{
    BoxFace, ContactModes, FingerModel, JointKind, LoadModel, ObjectModel, PlanFingerModel, PlanModel, SampleAmount,
    SceneModel, SupportContact, SupportModel, TaskFrame, TaskModel,
};
pub use motion::{poses, MotionPose, Segment};
pub use parameters::{format_value, Parameter};
pub use scenario::{Case, Scenario};
pub use settings::{Expectation, KnownOutcome, OutputSettings, ValidationSettings};
pub use shape::PlacedShape;
