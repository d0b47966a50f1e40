//! The body turns with the inertia of its shape about every axis. Regression:
//! parry's `MassProperties::with_inertia_matrix` (which rapier calls when it
//! adds mass properties) mis-assigned the principal axes of tensors whose
//! largest moment is about `x`, so a thin box or an `x` cylinder turned about
//! `x` 1.6-1.7 times faster than `torque / I` (found on the door knob).

use grasp_sim::*;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

fn accel_about(axis: Vector3<f64>, object: SimObject) -> (f64, f64) {
    // two opposite forces 3 cm either side of the axis: a pure moment about it
    let t = axis.cross(&Vector3::z()).try_normalize(1e-9).unwrap_or_else(Vector3::x);
    let p = axis.cross(&t);
    let load = |s: f64| {
        let f = t * 0.5 * s;
        FingerLoad::new(
            "f",
            Isometry3::from_parts(Translation3::from(p * 0.03 * s), UnitQuaternion::identity()),
            [f.x, f.y, f.z, 0.0, 0.0, 0.0],
        )
    };
    let loads = vec![load(1.0), load(-1.0)];
    let eta: f64 = loads
        .iter()
        .map(|l| {
            let (pt, f, _) = l.world(&Isometry3::identity());
            pt.cross(&f).dot(&axis)
        })
        .sum();
    let check = PoseCheck::new(object, loads, TaskScrew::moment(axis, Vector3::zeros()).unwrap(), eta)
        .with_support(Support::hinge(Vector3::zeros(), axis, 0.0, 0.0, 0.0));
    let r = validate_pose(&check, &SimSettings::default()).unwrap();
    (r.dynamic.accel_measured, r.dynamic.accel_predicted.unwrap())
}

#[test]
fn shapes_turn_at_torque_over_their_moment_about_every_axis() {
    let x_cylinder = Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -std::f64::consts::FRAC_PI_2),
    );
    let cases = [
        ("thin box, largest moment about x", SimShape::cuboid(0.025, 0.06, 0.06), Isometry3::identity()),
        (
            "cylinder along x (shape frame turned)",
            SimShape::Cylinder { half_height_m: 0.0125, radius_m: 0.03 },
            x_cylinder,
        ),
        ("cylinder along y", SimShape::Cylinder { half_height_m: 0.0125, radius_m: 0.03 }, Isometry3::identity()),
    ];
    for (name, shape, body_from_shape) in cases {
        for axis in [Vector3::x(), Vector3::y(), Vector3::z()] {
            let object = SimObject::new(shape.clone(), 0.2, Isometry3::identity())
                .with_body_from_shape(body_from_shape)
                .with_weight_neglected(true);
            let (measured, predicted) = accel_about(axis, object);
            assert!(
                (measured - predicted).abs() <= 1e-3 * predicted.abs(),
                "{name} about {axis:?}: {measured} vs torque / I = {predicted}"
            );
        }
    }
}
