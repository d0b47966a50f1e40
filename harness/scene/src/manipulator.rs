//! Serial manipulators holding a finger: revolute joints given as screw axes
//! in the home pose (world frame), product of exponentials at the grasp's
//! joint angles, the Jacobian of the contact point's twist in the contact
//! frame and the gravity torques of the links against the scenario's gravity
//! (SPEC sections 2 and 13: `tau = J^T f_c + g`).
//!
//! The joint angles are those at the grasp and are held over the motion (the
//! harness does not solve the inverse kinematics along the path).

use grasp_metric::Manipulator;
use nalgebra::{DMatrix, DVector, Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

use crate::error::{field_err, FieldError};
use crate::file::ManipulatorFile;
use crate::resolve::Resolver;

/// One joint's current axis: direction and a point on it, world.
struct Axis {
    omega: nalgebra::Unit<Vector3<f64>>,
    point: Vector3<f64>,
}

fn exp_revolute(a: &Axis, angle: f64) -> Isometry3<f64> {
    let r = UnitQuaternion::from_axis_angle(&a.omega, angle);
    Isometry3::from_parts(Translation3::from(a.point - r * a.point), r)
}

/// Builds the limits for the finger whose contact frame is `world_from_contact`
/// (at the start of the motion), against the scenario's `gravity`. The finger
/// index is set by the compiler.
pub(crate) fn build_manipulator(
    r: &Resolver,
    m: &ManipulatorFile,
    world_from_contact: &Isometry3<f64>,
    gravity: &Vector3<f64>,
    at: &str,
) -> Result<Manipulator, FieldError> {
    let k = m.joints.len();
    if k == 0 {
        return field_err(format!("{at}.joints"), "needs at least one joint");
    }
    let list = |v: &Option<Vec<crate::expr::Num>>, name: &str, default: f64| -> Result<DVector<f64>, FieldError> {
        match v {
            None => Ok(DVector::from_element(k, default)),
            Some(v) if v.len() != k => {
                field_err(format!("{at}.{name}"), format!("must have {k} entries (one per joint), got {}", v.len()))
            }
            Some(v) => Ok(DVector::from_iterator(
                k,
                v.iter()
                    .enumerate()
                    .map(|(i, x)| r.num(x, &format!("{at}.{name}[{i}]")))
                    .collect::<Result<Vec<_>, _>>()?,
            )),
        }
    };
    let angles = list(&m.angles, "angles", 0.0)?;
    let tmin = list(&m.torque_min, "torque_min", f64::NEG_INFINITY)?;
    let tmax = list(&m.torque_max, "torque_max", f64::INFINITY)?;
    for q in 0..k {
        if tmin[q] > tmax[q] {
            return field_err(
                format!("{at}.torque_min[{q}]"),
                format!("exceeds torque_max[{q}] ({} > {})", tmin[q], tmax[q]),
            );
        }
    }
    if m.link.len() > k {
        return field_err(format!("{at}.link"), format!("at most one link per joint ({k}), got {}", m.link.len()));
    }
    let mut home = Vec::with_capacity(k);
    for (i, j) in m.joints.iter().enumerate() {
        home.push(Axis {
            omega: r.direction(&j.axis, &format!("{at}.joints[{i}].axis"))?,
            point: r.point(&j.point, &format!("{at}.joints[{i}].point"))?,
        });
    }
    // Current axes: joint i moved by the joints before it.
    let mut t = Isometry3::identity();
    let mut current = Vec::with_capacity(k);
    let mut link_frames = Vec::with_capacity(k);
    for (i, a) in home.iter().enumerate() {
        current.push(Axis { omega: t.rotation * a.omega, point: (t * Point3::from(a.point)).coords });
        t *= exp_revolute(a, angles[i]);
        link_frames.push(t);
    }
    let rot_cw = world_from_contact.rotation.inverse();
    let p = world_from_contact.translation.vector;
    let mut jac = DMatrix::zeros(6, k);
    for (i, a) in current.iter().enumerate() {
        let w = a.omega.into_inner();
        let v_point = w.cross(&(p - a.point));
        let v_c = rot_cw * v_point;
        let w_c = rot_cw * w;
        for row in 0..3 {
            jac[(row, i)] = v_c[row];
            jac[(row + 3, i)] = w_c[row];
        }
    }
    let mut g = DVector::zeros(k);
    for (li, link) in m.link.iter().enumerate() {
        let mass = r.non_negative(&link.mass, &format!("{at}.link[{li}].mass"))?;
        let com_home = r.point(&link.center_of_mass, &format!("{at}.link[{li}].center_of_mass"))?;
        let com = (link_frames[li] * Point3::from(com_home)).coords;
        let weight = gravity * mass;
        for (j, a) in current.iter().enumerate().take(li + 1) {
            g[j] -= (com - a.point).cross(&weight).dot(&a.omega);
        }
    }
    Ok(Manipulator { finger: 0, jacobian: jac, gravity_torque_nm: g, torque_min_nm: tmin, torque_max_nm: tmax })
}
