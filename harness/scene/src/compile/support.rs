//! A support at a pose, as the problem's environment contacts in `{b}`: a
//! ground plane's or a static shape's contact points found anew (a
//! penetration refused; `keep = "motion_axis"` keeps those on the motion's
//! axis), a joint as one `fixed` support whose held component is its
//! spring's moment (or force) at the joint coordinate, its constant moment
//! and its Coulomb friction against the segment's motion.

use grasp_metric::{contact_frame, joint_coordinate, Component, Contact, ContactModel};
use nalgebra::{Isometry3, Point3, Vector3};

use crate::convert::transform_point;
use crate::extract::{contact_points, contact_points_ground, support_contacts};
use crate::model::{JointKind, SceneModel, SupportContact, SupportModel};
use crate::motion::MotionPose;

/// The environment contacts of support `s` at `pose`; `moved` is the
/// object's displacement since the start of the motion and
/// `world_from_object` its shape's frame, world. The error is the message
/// (the caller names the support).
pub(super) fn support_at(
    model: &SceneModel,
    s: &SupportModel,
    pose: &MotionPose,
    moved: &Isometry3<f64>,
    world_from_object: &Isometry3<f64>,
) -> Result<Vec<Contact>, String> {
    match s {
        SupportModel::Ground { name, contact, .. } | SupportModel::Static { name, contact, .. } => {
            touching(model, s, name, contact, pose, world_from_object)
        }
        SupportModel::Joint { .. } => Ok(vec![joint(model, s, pose, moved)?]),
    }
}

/// A ground's or a static support's contacts with the object at the pose.
fn touching(
    model: &SceneModel,
    s: &SupportModel,
    name: &str,
    contact: &SupportContact,
    pose: &MotionPose,
    world_from_object: &Isometry3<f64>,
) -> Result<Vec<Contact>, String> {
    let body_from_world = pose.world_from_body.inverse();
    // no segment: a static hold (no motion axis to keep contacts on)
    let seg = model.segments.get(pose.segment);
    let tol = model.contact_tolerance_m;
    let object_shape = model.object.shape.shape.as_ref();
    let points = match s {
        SupportModel::Ground { point_m, normal, .. } => {
            contact_points_ground(point_m, normal, object_shape, world_from_object, tol)
        }
        SupportModel::Static { shape, .. } => {
            contact_points(shape.shape.as_ref(), &shape.owner_from_shape, object_shape, world_from_object, tol)
        }
        SupportModel::Joint { .. } => Ok(Vec::new()),
    }?;
    if let Some(deep) = points.iter().find(|p| p.dist_m < -tol) {
        return Err(format!(
            "the object penetrates support {name:?} by {:.6} m at pose {} (s = {:.6}); check the motion and the object's initial pose",
            -deep.dist_m, pose.index, pose.s
        ));
    }
    let kept: Vec<_> = points
        .into_iter()
        .filter(|p| {
            !contact.keep_motion_axis
                || seg.is_none_or(|seg| {
                    let l = seg.twist.direction.into_inner();
                    let d = p.point_m - seg.twist.point_m;
                    (d - l * l.dot(&d)).norm() <= tol.max(1e-9)
                })
        })
        .collect();
    support_contacts(name, &kept, &body_from_world, contact)
}

/// A joint at the pose: a `fixed` support at its point, `z` along its axis.
fn joint(model: &SceneModel, s: &SupportModel, pose: &MotionPose, moved: &Isometry3<f64>) -> Result<Contact, String> {
    let SupportModel::Joint {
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
    } = s
    else {
        unreachable!("joint() is called for joints only")
    };
    let body_from_world = pose.world_from_body.inverse();
    // no segment (a static hold): the joint does not move, friction holds both ways
    let seg = model.segments.get(pose.segment);
    let point_now = (moved * Point3::from(*point_m)).coords;
    let position = transform_point(&body_from_world, &point_now);
    let axis_b = body_from_world.rotation * axis.into_inner();
    let hint = if axis_b.cross(&Vector3::x()).norm() > 1e-6 { Vector3::x() } else { Vector3::y() };
    let frame = contact_frame(position, axis_b, Some(hint)).map_err(|e| format!("bad joint frame ({e:?})"))?;
    let mut comps = [Component::Free; 6];
    let q = kind.motion().map_or(0.0, |m| joint_coordinate(m, point_m, axis, moved));
    match kind {
        JointKind::Hinge | JointKind::Screw => {
            // the spring, the constant moment, and Coulomb friction against the rotation
            let held = -stiffness * (q - rest) + moment_nm;
            comps[5] = with_friction(held, *friction_nm, seg.map_or(0.0, |g| g.rotation_about(axis)));
        }
        JointKind::Slide => {
            let spring = -stiffness * (q - rest);
            comps[2] = with_friction(spring, *friction_n, seg.map_or(0.0, |g| g.translation_along(axis)));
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
    Ok(joint)
}

/// A joint's held component: `held` less Coulomb friction against the
/// motion `along` (signed), or boxed by the friction where the segment does
/// not move the joint.
fn with_friction(held: f64, friction: f64, along: f64) -> Component {
    if friction == 0.0 {
        Component::Value(held)
    } else if along.abs() > 1e-9 {
        Component::Value(held - friction * along.signum())
    } else {
        Component::Boxed { min: held - friction, max: held + friction }
    }
}

/// Which support of `model` each environment contact of `problem` (compiled
/// from `model` at some pose) belongs to, as an index into `model.supports`:
/// the compiler adds each support's contacts in the supports' order, a
/// ground's or static support's named `name1`, `name2`, ... and a joint's
/// `name`. `None` for a contact the walk does not place (a problem not
/// compiled from `model`). Two supports that touch the object at the same
/// points (a box in the corner of a wall and a table) stay apart by this,
/// where their contacts' positions cannot tell them apart.
#[must_use]
pub fn environment_supports(model: &SceneModel, problem: &grasp_metric::GraspProblem) -> Vec<Option<usize>> {
    let names: Vec<&str> = problem.environment.iter().map(|c| c.name.as_str()).collect();
    let mut out = vec![None; names.len()];
    let mut next = 0;
    for (k, s) in model.supports.iter().enumerate() {
        match s {
            SupportModel::Joint { name, .. } => {
                if names.get(next) == Some(&name.as_str()) {
                    out[next] = Some(k);
                    next += 1;
                }
            }
            SupportModel::Ground { name, .. } | SupportModel::Static { name, .. } => {
                let mut number = 1;
                while names
                    .get(next)
                    .is_some_and(|n| n.strip_prefix(name.as_str()) == Some(number.to_string().as_str()))
                {
                    out[next] = Some(k);
                    next += 1;
                    number += 1;
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scenario;

    /// Supports named so that a name is another's prefix (`wall`, `wall1`),
    /// one of them touching nothing: every contact goes to its own.
    #[test]
    fn each_environment_contact_is_placed_on_the_support_that_made_it() {
        let text = r#"
name = "corner"
[object]
mass = 1.0
position = [0.0, 0.0, 0.05]
shape = { type = "box", size = [0.2, 0.2, 0.1] }
[[finger]]
name = "f"
at = [-0.1, 0.0, 0.0]
approach = [1.0, 0.0, 0.0]
model = "frictionless"
fn_max = 10.0
[[support]]
name = "wall"
type = "ground"
point = [0.0, -0.5, 0.0]
normal = [0.0, 1.0, 0.0]
model = "pcwf"
mu = 0.2
[[support]]
name = "wall1"
type = "ground"
point = [0.0, -0.1, 0.0]
normal = [0.0, 1.0, 0.0]
model = "pcwf"
mu = 0.2
keep = "all"
[[support]]
name = "table"
type = "ground"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
model = "pcwf"
mu = 0.3
keep = "all"
[[motion]]
axis = [1.0, 0.0, 0.0]
pitch = "inf"
magnitude = 0.1
steps = 1
[[task]]
name = "drag"
"#;
        let scenario = Scenario::parse(text, "corner.toml".as_ref()).unwrap();
        let model = &scenario.variants[0];
        let problem = crate::compile_pose(model, &model.tasks[0], &scenario.poses(0)[0]).unwrap();
        let names: Vec<&str> = problem.environment.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["wall11", "wall12", "wall13", "wall14", "table1", "table2", "table3", "table4"]);
        let owners = environment_supports(model, &problem);
        assert_eq!(owners, [1, 1, 1, 1, 2, 2, 2, 2].map(Some));
    }
}
