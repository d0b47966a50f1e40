//! What a second engine needs to run the bracket check of docs/checks.md at
//! the exported pose, as the model's `<custom><text name="grasp:check">`
//! (JSON): `eta`, the tolerances, the task screw and its unit wrench, the
//! motion the task means with what constrains it (as the harness decides
//! it), the metric's environment contacts in their modes, and which
//! actuators carry the pose's constant loads and which the resistance.

use grasp_metric::{Contact, ContactMode, ContactModel, GraspProblem, Pitch, Solution};
use grasp_scene::{SceneModel, SupportModel};
use grasp_sim::{SpatialTwist, TaskScrew};
use nalgebra::{Isometry3, Point3, Vector3};
use serde_json::{json, Value};

use crate::error::OutputError;

/// The task screw of `{b}` in the world at the pose.
pub(crate) fn task_world(problem: &GraspProblem, w: &Isometry3<f64>) -> Result<TaskScrew, OutputError> {
    let t = &problem.task;
    let pitch = match t.pitch {
        Pitch::Infinite => None,
        Pitch::Finite(h) => Some(h),
    };
    TaskScrew::new(w.rotation * t.direction.into_inner(), (w * Point3::from(t.point_m)).coords, pitch)
        .map_err(|e| OutputError::bad(format!("the task at this pose: {e}")))
}

/// `twist` scaled so that the unit task wrench does unit power on it.
fn unit_power(task: &TaskScrew, twist: SpatialTwist) -> Option<SpatialTwist> {
    let p = task.power(&twist);
    let size = twist.linear.norm().max(twist.angular.norm());
    (p.abs() > 1e-9 * size.max(1e-12)).then(|| twist.scaled(1.0 / p))
}

/// The friction coefficient of a contact model (0 for frictionless and fixed).
pub(crate) fn friction_of(model: &ContactModel) -> f64 {
    match model {
        ContactModel::Sfce(f) | ContactModel::Pcwf(f) => f.mu,
        _ => 0.0,
    }
}

/// The environment contacts the simulation tracks (not joints), with the index of each in the problem.
pub(crate) fn tracked(problem: &GraspProblem) -> impl Iterator<Item = (usize, &Contact)> {
    problem.environment.iter().enumerate().filter(|(_, c)| !matches!(c.model, ContactModel::Fixed(_)))
}

/// The motion the task means at the pose, as the harness's check decides it
/// (docs/simulation.md): a joint's coordinate; else, for a pure moment
/// whose sticking contacts lie on one line along the task's axis, the
/// rotation about that edge; else the task's own motion. With what
/// constrains it: `hinge`, `slide`, `screw`, `weld`, `sticking_axis`,
/// `sliding_contacts`, `sliding_as_modelled` or `free`.
pub(crate) fn motion(
    model: &SceneModel,
    problem: &GraspProblem,
    task: &TaskScrew,
    w: &Isometry3<f64>,
) -> (&'static str, Option<SpatialTwist>) {
    for s in &model.supports {
        if let SupportModel::Joint { kind, point_m, axis, pitch_m_per_rad, .. } = s {
            let a = axis.into_inner();
            let twist = match kind {
                grasp_scene::JointKind::Hinge => ("hinge", SpatialTwist::rotation_about(a, *point_m)),
                grasp_scene::JointKind::Slide => ("slide", SpatialTwist::translation_along(a)),
                grasp_scene::JointKind::Screw => ("screw", SpatialTwist::screw_about(a, *point_m, *pitch_m_per_rad)),
                grasp_scene::JointKind::Weld => return ("weld", None),
            };
            return (twist.0, unit_power(task, twist.1));
        }
    }
    let holding: Vec<Vector3<f64>> = tracked(problem)
        .filter(|(_, c)| c.mode == ContactMode::Sticking && friction_of(&c.model) > 0.0)
        .map(|(_, c)| (w * Point3::from(c.position())).coords)
        .collect();
    let slides = tracked(problem).any(|(_, c)| matches!(c.mode, ContactMode::Sliding { .. }));
    let edge = edge_of(&holding)
        .filter(|(_, dir)| task.pitch_m.is_none() && dir.cross(&task.direction).norm() < 1e-9)
        .and_then(|(p, dir)| unit_power(task, SpatialTwist::rotation_about(dir, p)));
    let Some(m) = edge.or_else(|| task.default_motion()) else { return ("free", None) };
    if holding.is_empty() {
        return (if slides { "sliding_as_modelled" } else { "free" }, Some(m));
    }
    let scale = m.angular.norm() + m.linear.norm();
    let fixed = holding.iter().all(|p| m.velocity_at(p).norm() <= 1e-9 * scale.max(1e-12) * (1.0 + p.norm()));
    (if fixed { "sticking_axis" } else { "sliding_contacts" }, Some(m))
}

/// The line through the points when there are at least two and they are collinear.
fn edge_of(points: &[Vector3<f64>]) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let first = *points.first()?;
    let far = points.iter().map(|p| p - first).max_by(|a, b| a.norm().total_cmp(&b.norm()))?;
    let dir = far.try_normalize(1e-9)?;
    points.iter().all(|p| (p - first).cross(&dir).norm() < 1e-9).then_some((first, dir))
}

fn v3(v: &Vector3<f64>) -> Value {
    json!([v.x, v.y, v.z])
}

fn twist_json(t: &SpatialTwist) -> Value {
    json!([t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z])
}

/// The metric's environment contacts as the check tracks them: name, the
/// site that marks the point, the support it belongs to, the mode, the
/// friction, the normal into the object and a sliding contact's slip (world),
/// the metric's force (world, N).
pub(crate) fn environment_json(
    model: &SceneModel,
    problem: &GraspProblem,
    solution: &Solution,
    w: &Isometry3<f64>,
) -> Vec<Value> {
    let owners = grasp_scene::environment_supports(model, problem);
    tracked(problem)
        .map(|(i, c)| {
            let (mode, slip) = match c.mode {
                ContactMode::Sticking => ("sticking", None),
                ContactMode::Blocked => ("blocked", None),
                ContactMode::Separating => ("separating", None),
                ContactMode::Sliding { slip } => {
                    ("sliding", Some(w.rotation * (c.body_from_contact.rotation * Vector3::new(slip[0], slip[1], 0.0))))
                }
            };
            let force = solution.environment.get(i).map(|e| {
                let f = w.rotation * Vector3::new(e.wrench_body[0], e.wrench_body[1], e.wrench_body[2]);
                v3(&f)
            });
            json!({
                "name": c.name,
                "site": format!("env:{}", c.name),
                "support": owners[i].map(|k| model.supports[k].name().to_string()),
                "mode": mode,
                "friction": friction_of(&c.model),
                "normal_world": v3(&(w.rotation * c.normal())),
                "slip_world": slip.map(|s| v3(&s)),
                "model_force_world_n": force,
            })
        })
        .collect()
}

/// The task and the motion, as JSON.
pub(crate) fn task_json(task: &TaskScrew, constraint: &str, motion: Option<&SpatialTwist>) -> Value {
    let (f, m) = task.unit_wrench();
    json!({
        "direction": v3(&task.direction),
        "point_m": v3(&task.point_m),
        "pitch_m": task.pitch_m,
        "unit": task.coordinate_unit(),
        "unit_wrench_world": [f.x, f.y, f.z, m.x, m.y, m.z],
        "constraint": constraint,
        "motion_twist_world": motion.map(twist_json),
    })
}

/// A timed pose's start (docs/timed-motions.md), as JSON.
pub(crate) fn timed_json(pose: &grasp_scene::MotionPose, task: &TaskScrew) -> Value {
    let Some(t) = &pose.timing else { return Value::Null };
    let w = &pose.world_from_body;
    let to_sim = |t: &grasp_metric::Twist| SpatialTwist { linear: t.linear, angular: t.angular };
    let twist = to_sim(&t.twist_body.transformed(w));
    let accel = to_sim(&t.accel_body.transformed(w));
    json!({
        "t_s": t.t_s,
        "s_dot": t.s_dot,
        "s_ddot": t.s_ddot,
        "twist_world": twist_json(&twist),
        "accel_world": twist_json(&accel),
        "prescribed_accel": task.power(&accel),
    })
}
