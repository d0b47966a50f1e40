//! Serial manipulators holding a finger: revolute joints given as screw axes
//! in the home pose (world frame), product of exponentials at the joint
//! angles, the Jacobian of the contact point's twist in the contact frame and
//! the gravity torques of the links against the scenario's gravity (SPEC
//! sections 2 and 13: `tau = J^T f_c + g`).
//!
//! The fingertip is the contact point fixed to the last link at the grasp's
//! angles. Over the motion, `follow = "held"` keeps the angles, `J` and `g` of
//! the grasp; `follow = "ik"` re-solves the angles at every pose so that the
//! fingertip stays at its contact (damped least squares, warm-started from the
//! previous pose's angles, within the joints' angle limits).

use grasp_metric::Manipulator;
use nalgebra::{DMatrix, DVector, Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::error::{field_err, FieldError};
use crate::file::{FollowFile, ManipulatorFile};
use crate::motion::MotionPose;
use crate::resolve::Resolver;

/// `follow = "ik"`: a pose whose fingertip stays farther than this from its
/// contact (m; for chains of six or more joints also the orientation error,
/// rad) is out of the chain's reach.
pub const IK_TOLERANCE_M: f64 = 1e-6;
/// `follow = "ik"`: the damping `lambda` of the damped least squares step
/// `dq = J^T (J J^T + lambda^2 I)^-1 e` (m, the unit of `J`'s position rows).
pub const IK_DAMPING: f64 = 1e-3;
/// `follow = "ik"`: at most this many steps per pose.
pub const IK_MAX_ITERATIONS: usize = 100;
/// `follow = "ik"`: the iteration stops once the residual is below this (m),
/// well inside [`IK_TOLERANCE_M`], so that the angles are converged.
const IK_CONVERGED_M: f64 = 1e-13;
/// `follow = "ik"`: one step changes no angle by more than this (rad).
const IK_MAX_STEP_RAD: f64 = 0.2;

/// How the manipulator follows the motion.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Follow {
    /// The angles, `J` and `g` of the grasp are kept over the motion.
    Held,
    /// The angles are re-solved at every pose (the fingertip stays at its contact).
    Ik,
}

/// One joint's axis: direction and a point on it, world.
#[derive(Clone, Debug)]
struct Axis {
    omega: Unit<Vector3<f64>>,
    point: Vector3<f64>,
}

fn exp_revolute(a: &Axis, angle: f64) -> Isometry3<f64> {
    let r = UnitQuaternion::from_axis_angle(&a.omega, angle);
    Isometry3::from_parts(Translation3::from(a.point - r * a.point), r)
}

/// One link: mass, kg, and centre of mass in the home pose, world.
#[derive(Clone, Debug)]
struct Link {
    mass_kg: f64,
    center_of_mass_home_m: Vector3<f64>,
}

/// The chain at some angles: the current joint axes and each link's motion
/// from the home pose (link `i` moves with joints `0..=i`).
struct Configuration {
    axes: Vec<Axis>,
    link_frames: Vec<Isometry3<f64>>,
}

/// A resolved serial manipulator holding a finger.
#[derive(Clone, Debug)]
pub struct ManipulatorModel {
    /// How it follows the motion.
    pub follow: Follow,
    /// The joint angles at the grasp (the first pose), rad.
    pub grasp_angles_rad: DVector<f64>,
    /// Lower joint-angle limits, rad (`-inf` for none).
    pub angle_min_rad: DVector<f64>,
    /// Upper joint-angle limits, rad (`+inf` for none).
    pub angle_max_rad: DVector<f64>,
    /// World gravity, m/s^2 (the scenario's).
    pub gravity_mps2: Vector3<f64>,
    /// `J` and `g` at the grasp (finger index filled in by the compiler).
    pub at_grasp: Manipulator,
    home: Vec<Axis>,
    links: Vec<Link>,
    /// The contact frame at the grasp in the last link's home frame: the
    /// fingertip at angles `q` is `T(q) * home_from_tip`.
    home_from_tip: Isometry3<f64>,
    /// `follow = "ik"`: the solved angles at each pose of the motion, with its `s`.
    along: Vec<(f64, DVector<f64>)>,
}

impl ManipulatorModel {
    /// Number of joints.
    #[must_use]
    pub fn joints(&self) -> usize {
        self.home.len()
    }

    fn configuration(&self, angles: &DVector<f64>) -> Configuration {
        configuration(&self.home, angles)
    }

    /// The world frame of the fingertip (the grasp's contact frame carried by the last link) at `angles`.
    #[must_use]
    pub fn fingertip(&self, angles: &DVector<f64>) -> Isometry3<f64> {
        let c = self.configuration(angles);
        c.link_frames.last().copied().unwrap_or_else(Isometry3::identity) * self.home_from_tip
    }

    /// `J` (6 x k) at `angles`: joint rates to the twist `[v; omega]` of the
    /// point `world_from_contact.translation`, expressed in that contact frame.
    #[must_use]
    pub fn jacobian(&self, angles: &DVector<f64>, world_from_contact: &Isometry3<f64>) -> DMatrix<f64> {
        jacobian(&self.configuration(angles).axes, world_from_contact)
    }

    /// `g` (k) at `angles`: the joint torques that hold the links against the scenario's gravity.
    #[must_use]
    pub fn gravity_torque(&self, angles: &DVector<f64>) -> DVector<f64> {
        gravity_torque(&self.configuration(angles), &self.links, &self.gravity_mps2)
    }

    /// The joint angles at a pose: the grasp's (`held`), or the inverse
    /// kinematics warm-started from the solved motion pose nearest in `s`
    /// (`ik`; a pose of the motion gets exactly its solution along the motion).
    ///
    /// # Errors
    /// `ik`: the fingertip cannot reach the contact within [`IK_TOLERANCE_M`]; the message gives the residual.
    pub fn angles_at(&self, pose: &MotionPose, body_from_contact: &Isometry3<f64>) -> Result<DVector<f64>, String> {
        match self.follow {
            Follow::Held => Ok(self.grasp_angles_rad.clone()),
            Follow::Ik => {
                let start = self
                    .along
                    .iter()
                    .min_by(|a, b| (a.0 - pose.s).abs().total_cmp(&(b.0 - pose.s).abs()))
                    .map_or(&self.grasp_angles_rad, |(_, q)| q);
                let target = pose.world_from_body * body_from_contact;
                let (q, residual) = self.solve(start, &target);
                if residual <= IK_TOLERANCE_M {
                    Ok(q)
                } else {
                    Err(unreachable_message(residual))
                }
            }
        }
    }

    /// `J` and `g` at a pose (see [`ManipulatorModel::angles_at`]); `held`
    /// gives those of the grasp unchanged.
    ///
    /// # Errors
    /// As [`ManipulatorModel::angles_at`].
    pub fn at_pose(&self, pose: &MotionPose, body_from_contact: &Isometry3<f64>) -> Result<Manipulator, String> {
        match self.follow {
            Follow::Held => Ok(self.at_grasp.clone()),
            Follow::Ik => {
                let q = self.angles_at(pose, body_from_contact)?;
                let world_from_contact = pose.world_from_body * body_from_contact;
                let c = self.configuration(&q);
                Ok(Manipulator {
                    jacobian: jacobian(&c.axes, &world_from_contact),
                    gravity_torque_nm: gravity_torque(&c, &self.links, &self.gravity_mps2),
                    ..self.at_grasp.clone()
                })
            }
        }
    }

    /// The residual of the fingertip against `target`: position (world, m),
    /// and for chains of six or more joints the orientation error (rad).
    fn error(&self, angles: &DVector<f64>, target: &Isometry3<f64>) -> DVector<f64> {
        let tip = self.fingertip(angles);
        let dp = target.translation.vector - tip.translation.vector;
        if self.joints() < 6 {
            DVector::from_column_slice(dp.as_slice())
        } else {
            let dr = (target.rotation * tip.rotation.inverse()).scaled_axis();
            DVector::from_iterator(6, dp.iter().chain(dr.iter()).copied())
        }
    }

    /// Damped least squares from `start`, clamped to the angle limits; the
    /// angles and the residual's norm.
    fn solve(&self, start: &DVector<f64>, target: &Isometry3<f64>) -> (DVector<f64>, f64) {
        let k = self.joints();
        let rows = if k < 6 { 3 } else { 6 };
        let mut q = start.clone();
        let mut e = self.error(&q, target);
        for _ in 0..IK_MAX_ITERATIONS {
            if e.norm() <= IK_CONVERGED_M {
                break;
            }
            let c = self.configuration(&q);
            let tip = (c.link_frames.last().copied().unwrap_or_else(Isometry3::identity) * self.home_from_tip)
                .translation
                .vector;
            // world-frame Jacobian of the fingertip point (and the link's rotation)
            let mut jac = DMatrix::zeros(rows, k);
            for (i, a) in c.axes.iter().enumerate() {
                let w = a.omega.into_inner();
                let v = w.cross(&(tip - a.point));
                for r in 0..3 {
                    jac[(r, i)] = v[r];
                    if rows == 6 {
                        jac[(r + 3, i)] = w[r];
                    }
                }
            }
            let jjt = &jac * jac.transpose() + DMatrix::identity(rows, rows) * (IK_DAMPING * IK_DAMPING);
            let Some(y) = jjt.cholesky().map(|ch| ch.solve(&e)) else { break };
            let mut dq = jac.transpose() * y;
            let big = dq.amax();
            if big > IK_MAX_STEP_RAD {
                dq *= IK_MAX_STEP_RAD / big;
            }
            let next = (&q + dq).zip_zip_map(&self.angle_min_rad, &self.angle_max_rad, |v, lo, hi| v.clamp(lo, hi));
            let e_next = self.error(&next, target);
            if e_next.norm() < e.norm() {
                q = next;
                e = e_next;
            } else {
                // no progress: at a limit, out of reach, or converged to rounding
                break;
            }
        }
        let residual = e.norm();
        (q, residual)
    }

    /// `follow = "ik"`: solves the angles along the motion's poses in order,
    /// each warm-started from the previous pose's.
    ///
    /// # Errors
    /// The first pose the chain cannot reach: its index, `s` and the residual.
    pub(crate) fn solve_along(
        &mut self,
        poses: &[MotionPose],
        body_from_contact: &Isometry3<f64>,
    ) -> Result<(), String> {
        if self.follow != Follow::Ik {
            return Ok(());
        }
        let mut q = self.grasp_angles_rad.clone();
        let mut along = Vec::with_capacity(poses.len());
        for pose in poses {
            let target = pose.world_from_body * body_from_contact;
            let (next, residual) = self.solve(&q, &target);
            if residual > IK_TOLERANCE_M {
                return Err(format!("pose {} (s = {}): {}", pose.index, pose.s, unreachable_message(residual)));
            }
            q = next;
            along.push((pose.s, q.clone()));
        }
        self.along = along;
        Ok(())
    }
}

fn unreachable_message(residual: f64) -> String {
    format!(
        "follow = \"ik\": the chain cannot reach the contact (the fingertip stays {residual:.3e} m from it; tolerance {IK_TOLERANCE_M:e} m)"
    )
}

fn configuration(home: &[Axis], angles: &DVector<f64>) -> Configuration {
    // Current axes: joint i moved by the joints before it.
    let mut t = Isometry3::identity();
    let mut axes = Vec::with_capacity(home.len());
    let mut link_frames = Vec::with_capacity(home.len());
    for (i, a) in home.iter().enumerate() {
        axes.push(Axis { omega: t.rotation * a.omega, point: (t * Point3::from(a.point)).coords });
        t *= exp_revolute(a, angles[i]);
        link_frames.push(t);
    }
    Configuration { axes, link_frames }
}

fn jacobian(axes: &[Axis], world_from_contact: &Isometry3<f64>) -> DMatrix<f64> {
    let rot_cw = world_from_contact.rotation.inverse();
    let p = world_from_contact.translation.vector;
    let mut jac = DMatrix::zeros(6, axes.len());
    for (i, a) in axes.iter().enumerate() {
        let w = a.omega.into_inner();
        let v_point = w.cross(&(p - a.point));
        let v_c = rot_cw * v_point;
        let w_c = rot_cw * w;
        for row in 0..3 {
            jac[(row, i)] = v_c[row];
            jac[(row + 3, i)] = w_c[row];
        }
    }
    jac
}

/// The torques that hold the links against `gravity`: minus the moment of
/// each link's weight about every joint axis it hangs from.
fn gravity_torque(c: &Configuration, links: &[Link], gravity: &Vector3<f64>) -> DVector<f64> {
    let mut g = DVector::zeros(c.axes.len());
    for (li, link) in links.iter().enumerate() {
        let com = (c.link_frames[li] * Point3::from(link.center_of_mass_home_m)).coords;
        let weight = gravity * link.mass_kg;
        for (j, a) in c.axes.iter().enumerate().take(li + 1) {
            g[j] -= (com - a.point).cross(&weight).dot(&a.omega);
        }
    }
    g
}

/// Builds the manipulator of the finger whose contact frame is
/// `world_from_contact` (at the start of the motion), against the scenario's
/// `gravity`. The finger index is set by the compiler; `follow = "ik"` needs
/// [`ManipulatorModel::solve_along`] once the motion is known.
pub(crate) fn build_manipulator(
    r: &Resolver,
    m: &ManipulatorFile,
    world_from_contact: &Isometry3<f64>,
    gravity: &Vector3<f64>,
    at: &str,
) -> Result<ManipulatorModel, FieldError> {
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
    let amin = list(&m.angle_min, "angle_min", f64::NEG_INFINITY)?;
    let amax = list(&m.angle_max, "angle_max", f64::INFINITY)?;
    for q in 0..k {
        if amin[q] > amax[q] {
            return field_err(
                format!("{at}.angle_min[{q}]"),
                format!("exceeds angle_max[{q}] ({} > {})", amin[q], amax[q]),
            );
        }
        if !(amin[q] <= angles[q] && angles[q] <= amax[q]) {
            return field_err(
                format!("{at}.angles[{q}]"),
                format!("{} is outside the joint's limits [{}, {}]", angles[q], amin[q], amax[q]),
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
    let mut links = Vec::with_capacity(m.link.len());
    for (li, link) in m.link.iter().enumerate() {
        links.push(Link {
            mass_kg: r.non_negative(&link.mass, &format!("{at}.link[{li}].mass"))?,
            center_of_mass_home_m: r.point(&link.center_of_mass, &format!("{at}.link[{li}].center_of_mass"))?,
        });
    }
    let c = configuration(&home, &angles);
    let jac = jacobian(&c.axes, world_from_contact);
    let g = gravity_torque(&c, &links, gravity);
    let last = c.link_frames.last().copied().unwrap_or_else(Isometry3::identity);
    Ok(ManipulatorModel {
        follow: match m.follow {
            None | Some(FollowFile::Held) => Follow::Held,
            Some(FollowFile::Ik) => Follow::Ik,
        },
        grasp_angles_rad: angles,
        angle_min_rad: amin,
        angle_max_rad: amax,
        gravity_mps2: *gravity,
        at_grasp: Manipulator {
            finger: 0,
            jacobian: jac,
            gravity_torque_nm: g,
            torque_min_nm: tmin,
            torque_max_nm: tmax,
        },
        home,
        links,
        home_from_tip: last.inverse() * world_from_contact,
        along: Vec::new(),
    })
}
