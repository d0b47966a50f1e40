//! Conversions between nalgebra (the metric's types) and parry's glam types,
//! at the crate boundary only; the pipeline and the recorders use these too
//! (one home for the conversion).

use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::math::{Pose, Rotation, Vector};

/// nalgebra vector to parry vector.
pub fn to_parry_vec(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// parry vector to nalgebra vector.
pub fn from_parry_vec(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// nalgebra isometry to parry pose.
pub fn to_parry_pose(iso: &Isometry3<f64>) -> Pose {
    let q = iso.rotation.quaternion();
    Pose::from_parts(to_parry_vec(&iso.translation.vector), Rotation::from_xyzw(q.i, q.j, q.k, q.w))
}

/// parry pose to nalgebra isometry.
pub fn from_parry_pose(p: &Pose) -> Isometry3<f64> {
    let r = p.rotation;
    Isometry3::from_parts(
        Translation3::from(from_parry_vec(p.translation)),
        UnitQuaternion::new_normalize(Quaternion::new(r.w, r.x, r.y, r.z)),
    )
}

/// A point through an isometry, as a vector.
pub(crate) fn transform_point(iso: &Isometry3<f64>, p: &Vector3<f64>) -> Vector3<f64> {
    (iso * Point3::from(*p)).coords
}
