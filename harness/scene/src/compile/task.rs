//! The task at a pose, in `{b}`: its wrench screw (the task's own, or the
//! default from the motion's segment) and its motion twist (docs/contact-modes.md).

use grasp_metric::{Pitch, Screw, Twist};
use nalgebra::Vector3;

use crate::convert::transform_point;
use crate::model::{SceneModel, TaskFrame, TaskModel};
use crate::motion::MotionPose;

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

/// The task's motion twist in `{b}` at a pose (docs/contact-modes.md): the task's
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
