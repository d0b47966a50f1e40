//! Conversions between nalgebra (the harness's types) and glam (rapier 0.36's
//! math types). Only this module, `world.rs` and `object.rs` (the shapes and
//! their mass properties) see glam.

use nalgebra::{Isometry3, Matrix3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rapier3d_f64::math::{Mat3, Pose, Rotation, Vector};

pub(crate) fn vec_to_glam(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

pub(crate) fn vec_from_glam(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

pub(crate) fn rot_to_glam(q: &UnitQuaternion<f64>) -> Rotation {
    let c = q.quaternion().coords; // (i, j, k, w)
    Rotation::from_xyzw(c.x, c.y, c.z, c.w)
}

pub(crate) fn rot_from_glam(q: &Rotation) -> UnitQuaternion<f64> {
    UnitQuaternion::new_normalize(Quaternion::new(q.w, q.x, q.y, q.z))
}

pub(crate) fn pose_to_glam(iso: &Isometry3<f64>) -> Pose {
    Pose::from_parts(vec_to_glam(&iso.translation.vector), rot_to_glam(&iso.rotation))
}

pub(crate) fn pose_from_glam(p: &Pose) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(vec_from_glam(p.translation)), rot_from_glam(&p.rotation))
}

#[cfg(test)]
pub(crate) fn mat_to_glam(m: &Matrix3<f64>) -> Mat3 {
    Mat3::from_cols(
        vec_to_glam(&m.column(0).into_owned()),
        vec_to_glam(&m.column(1).into_owned()),
        vec_to_glam(&m.column(2).into_owned()),
    )
}

pub(crate) fn mat_from_glam(m: &Mat3) -> Matrix3<f64> {
    Matrix3::from_columns(&[vec_from_glam(m.x_axis), vec_from_glam(m.y_axis), vec_from_glam(m.z_axis)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pose_round_trip_acts_the_same_on_points() {
        let iso = Isometry3::from_parts(
            Translation3::new(0.1, -0.2, 0.3),
            UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(Vector3::new(1.0, 2.0, -0.5)), 0.7),
        );
        let p = Vector3::new(0.3, 0.4, -0.9);
        let by_na = iso * nalgebra::Point3::from(p);
        let g = pose_to_glam(&iso);
        let by_glam = vec_from_glam(g * vec_to_glam(&p));
        assert!((by_na.coords - by_glam).norm() < 1e-12);
        let back = pose_from_glam(&g);
        assert!((back.to_homogeneous() - iso.to_homogeneous()).norm() < 1e-12);
        let m = Matrix3::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0);
        assert!((mat_from_glam(&mat_to_glam(&m)) - m).norm() < 1e-15);
        assert!((vec_from_glam(mat_to_glam(&m) * vec_to_glam(&p)) - m * p).norm() < 1e-12);
    }
}
