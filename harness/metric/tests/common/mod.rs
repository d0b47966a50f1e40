//! Problem builders for the paper's geometry (docs/paper-tasks.md), shared by the
//! metric crate's tests and benchmarks.
#![allow(dead_code)]

use grasp_metric::prelude::*;
use nalgebra::{Isometry3, Rotation3, Unit, UnitQuaternion, Vector3};

/// Door handle dimensions and constants (docs/paper-tasks.md).
pub const DOOR_H: f64 = 0.04;
pub const DOOR_MU: f64 = 0.2;
pub const DOOR_FN_MAX: f64 = 20.0;
pub const DOOR_K_T: f64 = 0.6;

/// The door handle problem at contact position `x_c` (m) and turn `theta` (rad).
pub fn door(x_c: f64, theta: f64) -> GraspProblem {
    let task = Screw::new(-Vector3::z(), Vector3::zeros(), Pitch::Infinite).unwrap();
    let friction = Friction { mu: DOOR_MU, e_t: 1.0, e_o: 1.0, e_n_m: 0.03, sigma_m: None };
    let finger = |name: &str, y: f64, ny: f64| {
        let frame = contact_frame(Vector3::new(x_c, y, 0.0), Vector3::new(0.0, ny, 0.0), Some(Vector3::x())).unwrap();
        Contact::new(name, frame, ContactModel::Sfce(friction)).with_fn_max(DOOR_FN_MAX)
    };
    let mut hinge = [Component::Free; 6];
    hinge[5] = Component::Value(DOOR_K_T * theta);
    let mut p = GraspProblem::new(task);
    p.fingers = vec![finger("c1", DOOR_H / 2.0, -1.0), finger("c2", -DOOR_H / 2.0, 1.0)];
    p.environment = vec![Contact::new("hinge", Isometry3::identity(), ContactModel::Fixed(hinge))];
    p
}

/// Cuboid dimensions and constants (docs/paper-tasks.md).
pub const CUB_L: f64 = 0.3;
pub const CUB_W: f64 = 0.2;
pub const CUB_H: f64 = 0.1;
pub const CUB_WEIGHT: f64 = 9.81;

/// Which cuboid task.
#[derive(Clone, Copy, Debug)]
pub enum CuboidTask {
    /// Moment about -y (the paper's CCW).
    Lift,
    /// Moment about +y.
    Lower,
    /// Force along world +X through the centroid.
    PlusX,
    /// Force along world -X through the centroid.
    MinusX,
}

/// `world_from_body` rotation of the cuboid lifted by `alpha` about -y.
pub fn cuboid_rotation(alpha: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Unit::new_normalize(-Vector3::y()), alpha)
}

/// The cuboid pivot/slide problem at lift angle `alpha` (rad), fingers at `x_e` (m).
pub fn cuboid(alpha: f64, x_e: f64, task: CuboidTask) -> GraspProblem {
    let r = cuboid_rotation(alpha);
    let up_b = r.inverse() * Vector3::z();
    let x_world_b = r.inverse() * Vector3::x();
    let task = match task {
        CuboidTask::Lift => Screw::new(-Vector3::y(), Vector3::new(-CUB_L / 2.0, 0.0, -CUB_H / 2.0), Pitch::Infinite),
        CuboidTask::Lower => Screw::new(Vector3::y(), Vector3::new(-CUB_L / 2.0, 0.0, -CUB_H / 2.0), Pitch::Infinite),
        CuboidTask::PlusX => Screw::new(x_world_b, Vector3::zeros(), Pitch::Finite(0.0)),
        CuboidTask::MinusX => Screw::new(-x_world_b, Vector3::zeros(), Pitch::Finite(0.0)),
    }
    .unwrap();
    let finger_fr = Friction { mu: 0.15, e_t: 1.0, e_o: 1.0, e_n_m: 0.06, sigma_m: None };
    let ground_fr = Friction { mu: 0.25, e_t: 1.0, e_o: 1.0, e_n_m: 1.0, sigma_m: None };
    let finger = |name: &str, y: f64, ny: f64, fn_max: f64| {
        let frame = contact_frame(Vector3::new(x_e, y, 0.0), Vector3::new(0.0, ny, 0.0), Some(Vector3::x())).unwrap();
        Contact::new(name, frame, ContactModel::Sfce(finger_fr)).with_fn_max(fn_max)
    };
    let ground = |name: &str, y: f64| {
        let frame = contact_frame(Vector3::new(-CUB_L / 2.0, y, -CUB_H / 2.0), up_b, None).unwrap();
        Contact::new(name, frame, ContactModel::Pcwf(ground_fr))
    };
    let mut p = GraspProblem::new(task);
    p.fingers = vec![finger("c1", CUB_W / 2.0, -1.0, 25.0), finger("c2", -CUB_W / 2.0, 1.0, 30.0)];
    p.environment = vec![ground("e1", CUB_W / 2.0), ground("e2", -CUB_W / 2.0)];
    p.external = Wrench::from_force_at_point(-up_b * CUB_WEIGHT, Vector3::zeros(), Vector3::zeros());
    p
}

/// `p` with its environment contacts' modes derived from the task's default
/// motion twist (docs/contact-modes.md), default tolerance.
pub fn with_task_modes(p: &GraspProblem) -> GraspProblem {
    let twist = p.task.task_motion_twist().expect("a task of pitch 0 or inf");
    grasp_metric::modes_from_twist(p, &twist, grasp_metric::MODE_TOLERANCE).unwrap().0
}

/// A rigid transform applied to a whole problem: every contact frame, the
/// task screw and the external wrench move from `{b}` to `{b'}`.
pub fn transformed(p: &GraspProblem, new_from_old: &Isometry3<f64>) -> GraspProblem {
    let mut q = p.clone();
    q.task = p.task.transformed(new_from_old);
    for c in q.fingers.iter_mut().chain(q.environment.iter_mut()) {
        c.body_from_contact = new_from_old * c.body_from_contact;
    }
    q.external = p.external.transformed(new_from_old);
    q
}

/// An isometry from a translation and an axis-angle.
pub fn iso(t: [f64; 3], axis: [f64; 3], angle: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        nalgebra::Translation3::new(t[0], t[1], t[2]),
        UnitQuaternion::from_axis_angle(&Unit::new_normalize(Vector3::from(axis)), angle),
    )
}

/// proptest strategies shared by the property tests.
pub mod strategies {
    use nalgebra::Vector3;
    use proptest::prelude::*;

    /// A unit vector, away from the degenerate near-zero draws.
    pub fn unit_vec() -> impl Strategy<Value = Vector3<f64>> {
        (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
            .prop_filter("non-degenerate", |(x, y, z)| (x * x + y * y + z * z) > 0.05)
            .prop_map(|(x, y, z)| Vector3::new(x, y, z).normalize())
    }

    /// A point within 0.2 m of the origin of `{b}` along each axis.
    pub fn point() -> impl Strategy<Value = Vector3<f64>> {
        (-0.2..0.2f64, -0.2..0.2f64, -0.2..0.2f64).prop_map(|(x, y, z)| Vector3::new(x, y, z))
    }
}
