//! Joint kinematics that the metric's supports and the simulation's joints
//! must agree on: the coordinate of a hinge or a slide after a rigid
//! displacement. One function, so that the spring load the metric holds and
//! the joint state the simulation starts from are the same number.

use nalgebra::{Isometry3, Point3, Unit, Vector3};

/// The motion a one-degree-of-freedom joint allows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointMotion {
    /// A rotation about the axis (a hinge); the coordinate is an angle, rad.
    Revolute,
    /// A translation along the axis (a slide); the coordinate is a distance, m.
    Prismatic,
}

/// The joint coordinate after the rigid displacement `displaced_from_start`
/// (world frame: a point `p` of the object at the start is at
/// `displaced_from_start * p` now), for a joint through `point_m` along the
/// unit `axis` (world). Revolute: the rotation angle about `axis`,
/// `2 atan2(q_v . axis, q_w)` in `(-2 pi, 2 pi]`; prismatic: the displacement
/// of `point_m` along `axis`. Zero at the start.
#[must_use]
pub fn joint_coordinate(
    motion: JointMotion,
    point_m: &Vector3<f64>,
    axis: &Unit<Vector3<f64>>,
    displaced_from_start: &Isometry3<f64>,
) -> f64 {
    match motion {
        JointMotion::Revolute => {
            let q = displaced_from_start.rotation.quaternion();
            2.0 * q.imag().dot(axis).atan2(q.w)
        }
        JointMotion::Prismatic => ((displaced_from_start * Point3::from(*point_m)).coords - point_m).dot(axis),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    #[test]
    fn a_hinge_angle_is_the_rotation_about_its_axis_whatever_the_sign_of_the_axis() {
        let z = Vector3::z_axis();
        let rot = Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&z, 0.7));
        assert!((joint_coordinate(JointMotion::Revolute, &Vector3::zeros(), &z, &rot) - 0.7).abs() < 1e-15);
        let minus_z = -z;
        assert!((joint_coordinate(JointMotion::Revolute, &Vector3::zeros(), &minus_z, &rot) + 0.7).abs() < 1e-15);
    }

    #[test]
    fn a_slide_position_is_the_displacement_of_its_point_along_the_axis() {
        let x = Vector3::x_axis();
        let moved = Isometry3::translation(0.25, 1.0, 0.0);
        assert!(
            (joint_coordinate(JointMotion::Prismatic, &Vector3::new(3.0, 0.0, 0.0), &x, &moved) - 0.25).abs() < 1e-15
        );
    }
}
