//! The paper's door handle and cuboid (docs/paper-tasks.md), built by hand: the
//! metric's problem in `{b}` and the simulation's inputs in the world.
#![allow(dead_code)]

use grasp_metric::prelude::*;
use grasp_sim::{EnvironmentContact, FingerLoad, PoseCheck, SimObject, SimShape, Support, TaskScrew};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

pub const K_T: f64 = 0.6;
pub const HANDLE: (f64, f64, f64) = (0.20, 0.04, 0.03);
pub const HANDLE_MASS: f64 = 0.3;

pub fn loads_of(solution: &Solution, problem: &GraspProblem) -> Vec<FingerLoad> {
    solution
        .fingers
        .iter()
        .zip(&problem.fingers)
        .map(|(w, c)| FingerLoad::new(w.name.clone(), c.body_from_contact, w.wrench_contact))
        .collect()
}

/// `{b}` at the hinge turned by `theta` about `-z`.
pub fn handle_pose(theta: f64) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&-Vector3::z_axis(), theta))
}

pub fn door_problem(x_c: f64, theta: f64) -> GraspProblem {
    let (_, h, _) = HANDLE;
    let task = Screw::new(-Vector3::z(), Vector3::zeros(), Pitch::Infinite).unwrap();
    let friction = Friction { mu: 0.2, e_t: 1.0, e_o: 1.0, e_n_m: 0.03, sigma_m: None };
    let finger = |name: &str, y: f64, n: f64| {
        let frame = contact_frame(Vector3::new(x_c, y, 0.0), Vector3::new(0.0, n, 0.0), Some(Vector3::x())).unwrap();
        Contact::new(name, frame, ContactModel::Sfce(friction)).with_fn_max(20.0)
    };
    let mut hinge = [Component::Free; 6];
    hinge[5] = Component::Value(K_T * theta);
    let mut problem = GraspProblem::new(task);
    problem.fingers = vec![finger("c1", h / 2.0, -1.0), finger("c2", -h / 2.0, 1.0)];
    problem.environment = vec![Contact::new("hinge", Isometry3::identity(), ContactModel::Fixed(hinge))];
    problem
}

pub fn door_eta_closed_form(x_c: f64, theta: f64) -> f64 {
    20.0 * (x_c + 0.004) + 20.0 * (0.004 - x_c).max(0.0) - K_T * theta
}

pub fn handle_object(theta: f64) -> SimObject {
    let (l, h, w) = HANDLE;
    SimObject::new(SimShape::cuboid(l, h, w), HANDLE_MASS, handle_pose(theta))
        .with_body_from_shape(Isometry3::from_parts(Translation3::new(l / 2.0, 0.0, 0.0), UnitQuaternion::identity()))
        .with_weight_neglected(true)
}

/// I about the hinge axis: box about its centroid plus m (L/2)^2.
pub fn i_hinge() -> f64 {
    let (l, h, _) = HANDLE;
    HANDLE_MASS * (l * l + h * h) / 12.0 + HANDLE_MASS * (l / 2.0).powi(2)
}

pub fn hinge_support(theta: f64) -> Support {
    // axis -z: the joint coordinate is the task's theta
    Support::hinge(Vector3::zeros(), -Vector3::z(), theta, K_T, 0.0)
}

pub fn door_task() -> TaskScrew {
    TaskScrew::moment(-Vector3::z(), Vector3::zeros()).unwrap()
}

/// The door-handle pose check: (check, eta).
pub fn door_check(x_c: f64, theta: f64) -> (PoseCheck, f64) {
    let problem = door_problem(x_c, theta);
    let solution = solve(&problem, &MetricSettings::default()).unwrap();
    let eta = solution.eta().expect("the door handle is feasible");
    let check = PoseCheck::new(handle_object(theta), loads_of(&solution, &problem), door_task(), eta)
        .with_support(hinge_support(theta));
    (check, eta)
}

// ---------------------------------------------------------------- cuboid

pub const CUBOID: (f64, f64, f64) = (0.3, 0.2, 0.1);
pub const CUBOID_MASS: f64 = 1.0;
pub const G: f64 = 9.81;
pub const MU_GROUND: f64 = 0.25;

/// `{b}` at the centroid, the pivot edge (x = -L/2, z = -H/2) on the world
/// y axis, lifted by `alpha` about `-y` through that edge.
pub fn cuboid_pose(alpha: f64) -> Isometry3<f64> {
    let (l, _, h) = CUBOID;
    let lift =
        Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&-Vector3::y_axis(), alpha));
    lift * Isometry3::from_parts(Translation3::new(l / 2.0, 0.0, h / 2.0), UnitQuaternion::identity())
}

pub fn edge_vertices_body() -> [Vector3<f64>; 2] {
    let (l, w, h) = CUBOID;
    [Vector3::new(-l / 2.0, w / 2.0, -h / 2.0), Vector3::new(-l / 2.0, -w / 2.0, -h / 2.0)]
}

/// The cuboid problem in `{b}` at `alpha` with the given task (in `{b}`).
pub fn cuboid_problem(alpha: f64, x_e: f64, task: Screw) -> GraspProblem {
    let (_, w, _) = CUBOID;
    let world_from_body = cuboid_pose(alpha);
    let body_from_world = world_from_body.inverse();
    let up_body = body_from_world.rotation * Vector3::z();
    let finger_friction = Friction { mu: 0.15, e_t: 1.0, e_o: 1.0, e_n_m: 0.06, sigma_m: None };
    let finger = |name: &str, y: f64, n: f64, fn_max: f64| {
        let frame = contact_frame(Vector3::new(x_e, y, 0.0), Vector3::new(0.0, n, 0.0), Some(Vector3::x())).unwrap();
        Contact::new(name, frame, ContactModel::Sfce(finger_friction)).with_fn_max(fn_max)
    };
    let ground = Friction { mu: MU_GROUND, e_t: 1.0, e_o: 1.0, e_n_m: 0.0, sigma_m: None };
    let mut problem = GraspProblem::new(task);
    problem.fingers = vec![finger("c1", w / 2.0, -1.0, 25.0), finger("c2", -w / 2.0, 1.0, 30.0)];
    problem.environment = edge_vertices_body()
        .iter()
        .enumerate()
        .map(|(i, p)| {
            Contact::new(
                format!("e{}", i + 1),
                contact_frame(*p, up_body, Some(Vector3::y())).unwrap(),
                ContactModel::Pcwf(ground),
            )
        })
        .collect();
    let gravity_body = body_from_world.rotation * Vector3::new(0.0, 0.0, -G * CUBOID_MASS);
    problem.external = Wrench::from_force_at_point(gravity_body, Vector3::zeros(), Vector3::zeros());
    problem
}

pub fn cuboid_object(alpha: f64) -> SimObject {
    let (l, w, h) = CUBOID;
    SimObject::new(SimShape::cuboid(l, w, h), CUBOID_MASS, cuboid_pose(alpha))
}

pub fn i_edge() -> f64 {
    let (l, _, h) = CUBOID;
    CUBOID_MASS * (l * l + h * h) / 3.0
}

pub fn ground() -> Support {
    Support::ground(Vector3::zeros(), Vector3::z(), MU_GROUND)
}

pub fn edge_sticking() -> Vec<EnvironmentContact> {
    edge_vertices_body()
        .iter()
        .enumerate()
        .map(|(i, p)| EnvironmentContact::sticking(format!("e{}", i + 1), *p, Vector3::z(), MU_GROUND))
        .collect()
}

/// The pivot `lift` (moment about -y) check at `alpha`: (check, eta).
pub fn pivot_check(alpha: f64, x_e: f64) -> (PoseCheck, f64) {
    let task_body = Screw::new(-Vector3::y(), Vector3::zeros(), Pitch::Infinite).unwrap();
    let problem = cuboid_problem(alpha, x_e, task_body);
    let solution = solve(&problem, &MetricSettings::default()).unwrap();
    let eta = solution.eta().expect("the pivot is feasible");
    // the task in the world: a moment about -y; its axis point on the edge
    let task = TaskScrew::moment(-Vector3::y(), Vector3::zeros()).unwrap();
    let mut check =
        PoseCheck::new(cuboid_object(alpha), loads_of(&solution, &problem), task, eta).with_support(ground());
    check.environment = edge_sticking();
    check.model_environment_force_world_n = Some(env_force_world(&solution, alpha));
    (check, eta)
}

/// The metric's total environment force in the world.
pub fn env_force_world(solution: &Solution, alpha: f64) -> Vector3<f64> {
    let r = cuboid_pose(alpha).rotation;
    solution.environment.iter().map(|e| r * Vector3::new(e.wrench_body[0], e.wrench_body[1], e.wrench_body[2])).sum()
}

/// The slide check (force along world `dir_x` = ±1 through the centroid): (check, solution status eta).
pub fn slide_check(alpha: f64, x_e: f64, dir_x: f64) -> (PoseCheck, Option<f64>) {
    let world_from_body = cuboid_pose(alpha);
    let dir_body = world_from_body.inverse().rotation * Vector3::new(dir_x, 0.0, 0.0);
    let task_body = Screw::new(dir_body, Vector3::zeros(), Pitch::Finite(0.0)).unwrap();
    let problem = cuboid_problem(alpha, x_e, task_body);
    let solution = solve(&problem, &MetricSettings::default()).unwrap();
    let centroid = (world_from_body * Point3::origin()).coords;
    let task = TaskScrew::force(Vector3::new(dir_x, 0.0, 0.0), centroid).unwrap();
    let eta = solution.eta();
    let mut check = PoseCheck::new(cuboid_object(alpha), loads_of(&solution, &problem), task, eta.unwrap_or(f64::NAN))
        .with_support(ground());
    check.environment = edge_sticking();
    if eta.is_some() {
        check.model_environment_force_world_n = Some(env_force_world(&solution, alpha));
    }
    (check, eta)
}

/// Negative control: every finger's tangential force mirrored.
pub fn mirrored(check: &PoseCheck) -> PoseCheck {
    let mut c = check.clone();
    for load in &mut c.loads {
        load.wrench_contact[0] = -load.wrench_contact[0];
    }
    c
}

/// Negative control: the contact-frame wrenches read as if they were in {b}.
pub fn wrong_frame(check: &PoseCheck) -> PoseCheck {
    let mut c = check.clone();
    for load in &mut c.loads {
        load.body_from_contact = Isometry3::from_parts(load.body_from_contact.translation, UnitQuaternion::identity());
    }
    c
}
