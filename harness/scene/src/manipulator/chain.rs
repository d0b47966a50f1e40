//! A serial chain's kinematics: joints as screw axes in the home pose
//! (world frame), the links they carry, the product of exponentials at the
//! joint coordinates, the Jacobian of a contact point's twist and the links'
//! gravity torques (docs/manipulators.md: `tau = J^T f_c + g`). A joint's
//! coordinate is an angle (rad) for a revolute joint and a distance (m) for a
//! prismatic one.

use grasp_metric::JointMotion;
use nalgebra::{DMatrix, DVector, Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};

/// One joint's screw axis: its motion, direction and a point on it (a
/// prismatic joint's point only places it), world.
#[derive(Clone, Debug)]
pub(crate) struct Axis {
    pub motion: JointMotion,
    pub omega: Unit<Vector3<f64>>,
    pub point: Vector3<f64>,
}

/// The displacement of the joint's moving side at coordinate `q` (rad or m).
fn exp_joint(a: &Axis, q: f64) -> Isometry3<f64> {
    match a.motion {
        JointMotion::Revolute => {
            let r = UnitQuaternion::from_axis_angle(&a.omega, q);
            Isometry3::from_parts(Translation3::from(a.point - r * a.point), r)
        }
        JointMotion::Prismatic => {
            Isometry3::from_parts(Translation3::from(a.omega.into_inner() * q), UnitQuaternion::identity())
        }
    }
}

/// One link: mass, kg, and centre of mass in the home pose, world; it moves
/// with joints `0..=joint`.
#[derive(Clone, Debug)]
pub(crate) struct Link {
    pub mass_kg: f64,
    pub center_of_mass_home_m: Vector3<f64>,
    pub joint: usize,
}

/// The chain at some angles: the current joint axes and the motion from the
/// home pose of the link after each joint (it moves with joints `0..=i`).
pub(crate) struct Configuration {
    pub axes: Vec<Axis>,
    pub link_frames: Vec<Isometry3<f64>>,
}

/// A chain as read from `joints` and `link` or from a URDF file: the screw
/// axes in the home pose, the links, and the limits the file gives.
pub(crate) struct ChainSpec {
    /// The joints' names (`joints[i]`, or the URDF's).
    pub names: Vec<String>,
    pub home: Vec<Axis>,
    pub links: Vec<Link>,
    /// Where each joint's default limits come from, for messages (empty for `joints`).
    pub limit_source: Vec<String>,
    pub angle_min: Vec<f64>,
    pub angle_max: Vec<f64>,
    pub torque_min: Vec<f64>,
    pub torque_max: Vec<f64>,
    /// URDF: the tip link's frame in the home pose, world (its origin must be
    /// at the contact at the grasp's angles).
    pub tip_home: Option<Isometry3<f64>>,
}

/// The chain at `angles`: every joint's axis moved by the joints before it.
pub(crate) fn configuration(home: &[Axis], angles: &DVector<f64>) -> Configuration {
    // Current axes: joint i moved by the joints before it.
    let mut t = Isometry3::identity();
    let mut axes = Vec::with_capacity(home.len());
    let mut link_frames = Vec::with_capacity(home.len());
    for (i, a) in home.iter().enumerate() {
        axes.push(Axis { motion: a.motion, omega: t.rotation * a.omega, point: (t * Point3::from(a.point)).coords });
        t *= exp_joint(a, angles[i]);
        link_frames.push(t);
    }
    Configuration { axes, link_frames }
}

/// The velocity of the point `p` and the angular velocity (world) at a unit
/// rate of the joint: `(omega x (p - point), omega)` for a revolute joint,
/// `(omega, 0)` for a prismatic one.
pub(crate) fn point_twist(a: &Axis, p: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let w = a.omega.into_inner();
    match a.motion {
        JointMotion::Revolute => (w.cross(&(p - a.point)), w),
        JointMotion::Prismatic => (w, Vector3::zeros()),
    }
}

/// `J` (6 x k): joint rates to the twist `[v; omega]` of the point
/// `world_from_contact.translation`, expressed in that contact frame.
pub(crate) fn jacobian(axes: &[Axis], world_from_contact: &Isometry3<f64>) -> DMatrix<f64> {
    let rot_cw = world_from_contact.rotation.inverse();
    let p = world_from_contact.translation.vector;
    let mut jac = DMatrix::zeros(6, axes.len());
    for (i, a) in axes.iter().enumerate() {
        let (v, w) = point_twist(a, &p);
        let v_c = rot_cw * v;
        let w_c = rot_cw * w;
        for row in 0..3 {
            jac[(row, i)] = v_c[row];
            jac[(row + 3, i)] = w_c[row];
        }
    }
    jac
}

/// The torques that hold the links against `gravity`: minus the moment of
/// each link's weight about every revolute axis it hangs from, minus its
/// component along every prismatic axis.
pub(crate) fn gravity_torque(c: &Configuration, links: &[Link], gravity: &Vector3<f64>) -> DVector<f64> {
    let mut g = DVector::zeros(c.axes.len());
    for link in links {
        let com = (c.link_frames[link.joint] * Point3::from(link.center_of_mass_home_m)).coords;
        let weight = gravity * link.mass_kg;
        for (j, a) in c.axes.iter().enumerate().take(link.joint + 1) {
            g[j] -= point_twist(a, &com).0.dot(&weight);
        }
    }
    g
}
