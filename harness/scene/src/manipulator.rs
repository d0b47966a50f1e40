//! Serial manipulators holding a finger: joints given as screw axes in the
//! home pose (world frame; written as revolute `joints`, or read from a URDF
//! chain by [`crate::urdf`], revolute, continuous and prismatic), product of
//! exponentials at the joint coordinates, the Jacobian of the contact point's
//! twist in the contact frame and the gravity torques of the links against
//! the scenario's gravity (SPEC sections 2 and 13: `tau = J^T f_c + g`).
//!
//! The fingertip is the contact point fixed to the last link at the grasp's
//! angles. Over the motion, `follow = "held"` keeps the angles, `J` and `g` of
//! the grasp; `follow = "ik"` re-solves the angles at every pose so that the
//! fingertip stays at its contact (damped least squares, warm-started from the
//! previous pose's angles, within the joints' angle limits); a pose it cannot
//! reach is reported per pose ([`ChainPose::unreachable_residual_m`]), not refused.
//! A joint's coordinate is an angle (rad) for a revolute joint and a distance
//! (m) for a prismatic one; "angles" below means both.

use grasp_metric::{JointMotion, Manipulator};
use nalgebra::{DMatrix, DVector, Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::error::{field_err, FieldError};
use crate::file::{FollowFile, ManipulatorFile};
use crate::motion::MotionPose;
use crate::resolve::{show, Resolver};
use crate::urdf::{find_urdf, read_chain};

/// `follow = "ik"`: a pose whose fingertip stays farther than this from its
/// contact (m; for chains of six or more joints also the orientation error,
/// rad) is out of the chain's reach.
pub const IK_TOLERANCE_M: f64 = 1e-6;
/// `follow = "ik"`: the damping `lambda` of the damped least squares step
/// `dq = J^T (J J^T + lambda^2 I)^-1 e` (m, the unit of `J`'s position rows);
/// the smallest, raised while steps fail (see [`IK_MAX_RETRIES`]).
pub const IK_DAMPING: f64 = 1e-3;
/// `follow = "ik"`: at most this many steps per pose.
pub const IK_MAX_ITERATIONS: usize = 1000;
/// `follow = "ik"`: the iteration stops once the residual is below this (m),
/// well inside [`IK_TOLERANCE_M`], so that the angles are converged.
const IK_CONVERGED_M: f64 = 1e-13;
/// `follow = "ik"`: a step that does not reduce the residual is retried with
/// ten times the damping at most this many times.
pub const IK_MAX_RETRIES: usize = 12;
/// `follow = "ik"`: one step changes no joint coordinate by more than this (rad, or m for a prismatic joint).
const IK_MAX_STEP_RAD: f64 = 0.2;

/// A joint torque within `BINDING_TOLERANCE * max(1, |limit|)` of a limit binds it.
pub const BINDING_TOLERANCE: f64 = 1e-6;

/// Which torque limit of a joint binds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TorqueLimitSide {
    /// The lower limit (`torque_min`).
    Min,
    /// The upper limit (`torque_max`).
    Max,
}

impl TorqueLimitSide {
    /// `min` or `max`.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            TorqueLimitSide::Min => "min",
            TorqueLimitSide::Max => "max",
        }
    }
}

/// The limit a joint torque `torque_nm` reaches (within [`BINDING_TOLERANCE`]
/// `* max(1, |limit|)`), the lower one first; infinite or absent limits never bind.
/// The one rule for `results.json`'s `binding` and the recordings.
#[must_use]
pub fn binding_limit(torque_nm: f64, min_nm: Option<f64>, max_nm: Option<f64>) -> Option<TorqueLimitSide> {
    let reaches = |limit: Option<f64>| {
        limit.is_some_and(|l| l.is_finite() && (torque_nm - l).abs() <= BINDING_TOLERANCE * l.abs().max(1.0))
    };
    if reaches(min_nm) {
        Some(TorqueLimitSide::Min)
    } else if reaches(max_nm) {
        Some(TorqueLimitSide::Max)
    } else {
        None
    }
}

/// How the manipulator follows the motion.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Follow {
    /// The angles, `J` and `g` of the grasp are kept over the motion.
    Held,
    /// The angles are re-solved at every pose (the fingertip stays at its contact).
    Ik,
}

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
struct Configuration {
    axes: Vec<Axis>,
    link_frames: Vec<Isometry3<f64>>,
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

/// A resolved serial manipulator holding a finger.
#[derive(Clone, Debug)]
pub struct ManipulatorModel {
    /// How it follows the motion.
    pub follow: Follow,
    /// The joints' names: `joints[i]` for a chain written in the scenario,
    /// the URDF joint names (movable joints only, base to tip) for a URDF chain.
    pub joint_names: Vec<String>,
    /// The joint coordinates at the grasp (the first pose), rad (m for a prismatic joint).
    pub grasp_angles_rad: DVector<f64>,
    /// Lower joint limits, rad or m (`-inf` for none).
    pub angle_min_rad: DVector<f64>,
    /// Upper joint limits, rad or m (`+inf` for none).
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
    /// `follow = "ik"`: the solved angles at each pose of the motion, with
    /// its `s` and the residual left (above [`IK_TOLERANCE_M`]: out of reach).
    along: Vec<(f64, DVector<f64>, f64)>,
}

/// A manipulator at one pose: its joint coordinates, `J` and `g` there, and
/// whether the fingertip reaches the contact.
#[derive(Clone, Debug)]
pub struct ChainPose {
    /// The joint coordinates, rad (m for a prismatic joint).
    pub angles_rad: DVector<f64>,
    /// `J` (in the contact frame at the pose), `g` and the torque limits
    /// (finger index filled in by the compiler).
    pub manipulator: Manipulator,
    /// `follow = "ik"`: the fingertip stays this far from its contact (m; for
    /// six or more joints the norm of the position and orientation error),
    /// more than [`IK_TOLERANCE_M`]: the pose is `unreachable`. `None` when
    /// it reaches (always for `held`).
    pub unreachable_residual_m: Option<f64>,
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

    /// The joints' axes at `angles`, world: for each joint its motion, unit
    /// direction and a point on it (for drawing the chain: the points run
    /// from the base to the last joint).
    #[must_use]
    pub fn joint_axes(&self, angles: &DVector<f64>) -> Vec<(JointMotion, Vector3<f64>, Vector3<f64>)> {
        self.configuration(angles).axes.iter().map(|a| (a.motion, a.omega.into_inner(), a.point)).collect()
    }

    /// `J` (6 x k) at `angles`: joint rates to the twist `[v; omega]` of the
    /// point `world_from_contact.translation`, expressed in that contact frame.
    #[must_use]
    pub fn jacobian(&self, angles: &DVector<f64>, world_from_contact: &Isometry3<f64>) -> DMatrix<f64> {
        jacobian(&self.configuration(angles).axes, world_from_contact)
    }

    /// `g` (k) at `angles`: the joint torques (forces for a prismatic joint)
    /// that hold the links against the scenario's gravity.
    #[must_use]
    pub fn gravity_torque(&self, angles: &DVector<f64>) -> DVector<f64> {
        gravity_torque(&self.configuration(angles), &self.links, &self.gravity_mps2)
    }

    /// The joint angles at a pose and the residual of the fingertip against
    /// the contact: the grasp's (`held`, residual 0), or the inverse
    /// kinematics (`ik`): a pose of the motion gets exactly its solution
    /// along the motion, any other pose (the rollout's) is solved
    /// warm-started from the motion pose nearest in `s`.
    fn solve_at(&self, pose: &MotionPose, body_from_contact: &Isometry3<f64>) -> (DVector<f64>, f64) {
        match self.follow {
            Follow::Held => (self.grasp_angles_rad.clone(), 0.0),
            Follow::Ik => {
                let nearest = self.along.iter().min_by(|a, b| (a.0 - pose.s).abs().total_cmp(&(b.0 - pose.s).abs()));
                match nearest {
                    Some((s, q, residual)) if *s == pose.s => (q.clone(), *residual),
                    _ => {
                        let start = nearest.map_or(&self.grasp_angles_rad, |(_, q, _)| q);
                        self.solve(start, &(pose.world_from_body * body_from_contact))
                    }
                }
            }
        }
    }

    /// The joint angles at a pose (see [`ManipulatorModel::at_pose`]).
    ///
    /// # Errors
    /// `ik`: the fingertip cannot reach the contact within [`IK_TOLERANCE_M`]; the message gives the residual.
    pub fn angles_at(&self, pose: &MotionPose, body_from_contact: &Isometry3<f64>) -> Result<DVector<f64>, String> {
        let (q, residual) = self.solve_at(pose, body_from_contact);
        if residual <= IK_TOLERANCE_M {
            Ok(q)
        } else {
            Err(unreachable_message(residual))
        }
    }

    /// The chain at a pose: `held` gives the grasp's angles, `J` and `g`
    /// unchanged; `ik` the solved angles (the closest the solve came, when
    /// out of reach) with `J` in the contact frame at the pose and `g` there.
    #[must_use]
    pub fn at_pose(&self, pose: &MotionPose, body_from_contact: &Isometry3<f64>) -> ChainPose {
        match self.follow {
            Follow::Held => ChainPose {
                angles_rad: self.grasp_angles_rad.clone(),
                manipulator: self.at_grasp.clone(),
                unreachable_residual_m: None,
            },
            Follow::Ik => {
                let (q, residual) = self.solve_at(pose, body_from_contact);
                let world_from_contact = pose.world_from_body * body_from_contact;
                let c = self.configuration(&q);
                ChainPose {
                    manipulator: Manipulator {
                        jacobian: jacobian(&c.axes, &world_from_contact),
                        gravity_torque_nm: gravity_torque(&c, &self.links, &self.gravity_mps2),
                        ..self.at_grasp.clone()
                    },
                    angles_rad: q,
                    unreachable_residual_m: (residual > IK_TOLERANCE_M).then_some(residual),
                }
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

    /// Damped least squares from `start` within the angle limits; the angles
    /// and the residual's norm. A joint at a limit that the step would push
    /// beyond it is held there for that step (its column dropped). A step
    /// that does not reduce the residual is retried with ten times the
    /// damping (Levenberg-Marquardt, at most [`IK_MAX_RETRIES`] times; the
    /// damping falls back by ten after each step taken, never below
    /// [`IK_DAMPING`]), so that out of reach the solve ends at the closest the
    /// chain comes (a local minimum of the residual).
    fn solve(&self, start: &DVector<f64>, target: &Isometry3<f64>) -> (DVector<f64>, f64) {
        let k = self.joints();
        let rows = if k < 6 { 3 } else { 6 };
        let mut q = start.clone();
        let mut e = self.error(&q, target);
        let mut lambda = IK_DAMPING;
        'steps: for _ in 0..IK_MAX_ITERATIONS {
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
                let (v, w) = point_twist(a, &tip);
                for r in 0..3 {
                    jac[(r, i)] = v[r];
                    if rows == 6 {
                        jac[(r + 3, i)] = w[r];
                    }
                }
            }
            for _ in 0..=IK_MAX_RETRIES {
                let dq = self.step(&q, &jac, &e, lambda);
                let next =
                    (&q + &dq).zip_zip_map(&self.angle_min_rad, &self.angle_max_rad, |v, lo, hi| v.clamp(lo, hi));
                let e_next = self.error(&next, target);
                if e_next.norm() < e.norm() {
                    q = next;
                    e = e_next;
                    lambda = (lambda / 10.0).max(IK_DAMPING);
                    continue 'steps;
                }
                lambda *= 10.0;
            }
            // no progress: converged to rounding, or at the closest the chain comes
            break;
        }
        let residual = e.norm();
        (q, residual)
    }

    /// One damped least-squares step `dq = J^T (J J^T + lambda^2 I)^-1 e`,
    /// with the joints it would push past a limit held (their columns of `J`
    /// dropped), scaled so that no joint moves more than [`IK_MAX_STEP_RAD`].
    fn step(&self, q: &DVector<f64>, jac: &DMatrix<f64>, e: &DVector<f64>, lambda: f64) -> DVector<f64> {
        let (rows, k) = jac.shape();
        let mut held = vec![false; k];
        let mut dq = DVector::zeros(k);
        for _ in 0..=k {
            let mut j = jac.clone();
            for (i, h) in held.iter().enumerate() {
                if *h {
                    j.column_mut(i).fill(0.0);
                }
            }
            let jjt = &j * j.transpose() + DMatrix::identity(rows, rows) * (lambda * lambda);
            let Some(y) = jjt.cholesky().map(|ch| ch.solve(e)) else { break };
            dq = j.transpose() * y;
            let mut more = false;
            for i in 0..k {
                let pushes =
                    (q[i] <= self.angle_min_rad[i] && dq[i] < 0.0) || (q[i] >= self.angle_max_rad[i] && dq[i] > 0.0);
                if pushes && !held[i] {
                    held[i] = true;
                    more = true;
                }
            }
            if !more {
                break;
            }
        }
        let big = dq.amax();
        if big > IK_MAX_STEP_RAD {
            dq *= IK_MAX_STEP_RAD / big;
        }
        dq
    }

    /// `follow = "ik"`: solves the angles along the motion's poses in order,
    /// each warm-started from the previous pose's (the closest it came, when
    /// that one was out of reach).
    pub(crate) fn solve_along(&mut self, poses: &[MotionPose], body_from_contact: &Isometry3<f64>) {
        if self.follow != Follow::Ik {
            return;
        }
        let mut q = self.grasp_angles_rad.clone();
        let mut along = Vec::with_capacity(poses.len());
        for pose in poses {
            let target = pose.world_from_body * body_from_contact;
            let (next, residual) = self.solve(&q, &target);
            q = next;
            along.push((pose.s, q.clone(), residual));
        }
        self.along = along;
    }
}

/// Why a pose is `unreachable`, for messages.
pub(crate) fn unreachable_message(residual: f64) -> String {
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
        axes.push(Axis { motion: a.motion, omega: t.rotation * a.omega, point: (t * Point3::from(a.point)).coords });
        t *= exp_joint(a, angles[i]);
        link_frames.push(t);
    }
    Configuration { axes, link_frames }
}

/// The velocity of the point `p` and the angular velocity (world) at a unit
/// rate of the joint: `(omega x (p - point), omega)` for a revolute joint,
/// `(omega, 0)` for a prismatic one.
fn point_twist(a: &Axis, p: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let w = a.omega.into_inner();
    match a.motion {
        JointMotion::Revolute => (w.cross(&(p - a.point)), w),
        JointMotion::Prismatic => (w, Vector3::zeros()),
    }
}

fn jacobian(axes: &[Axis], world_from_contact: &Isometry3<f64>) -> DMatrix<f64> {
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
fn gravity_torque(c: &Configuration, links: &[Link], gravity: &Vector3<f64>) -> DVector<f64> {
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

/// The chain written in the scenario: revolute `joints`, `link` i moving with joints `0..=i`.
fn written_chain(r: &Resolver, m: &ManipulatorFile, at: &str) -> Result<ChainSpec, FieldError> {
    let k = m.joints.len();
    if k == 0 {
        return field_err(format!("{at}.joints"), "needs at least one joint (or a `urdf` chain)");
    }
    if m.link.len() > k {
        return field_err(format!("{at}.link"), format!("at most one link per joint ({k}), got {}", m.link.len()));
    }
    let mut home = Vec::with_capacity(k);
    for (i, j) in m.joints.iter().enumerate() {
        home.push(Axis {
            motion: JointMotion::Revolute,
            omega: r.direction(&j.axis, &format!("{at}.joints[{i}].axis"))?,
            point: r.point(&j.point, &format!("{at}.joints[{i}].point"))?,
        });
    }
    let mut links = Vec::with_capacity(m.link.len());
    for (li, link) in m.link.iter().enumerate() {
        links.push(Link {
            mass_kg: r.non_negative(&link.mass, &format!("{at}.link[{li}].mass"))?,
            center_of_mass_home_m: r.point(&link.center_of_mass, &format!("{at}.link[{li}].center_of_mass"))?,
            joint: li,
        });
    }
    Ok(ChainSpec {
        names: (0..k).map(|i| format!("joints[{i}]")).collect(),
        home,
        links,
        limit_source: Vec::new(),
        angle_min: vec![f64::NEG_INFINITY; k],
        angle_max: vec![f64::INFINITY; k],
        torque_min: vec![f64::NEG_INFINITY; k],
        torque_max: vec![f64::INFINITY; k],
        tip_home: None,
    })
}

/// The chain of a URDF file: `urdf`, `base_link`, `tip_link`, placed by
/// `base_position` and `base_rotation`; `joints` and `link` may not be written.
fn urdf_chain(r: &Resolver, m: &ManipulatorFile, file: &str, at: &str) -> Result<ChainSpec, FieldError> {
    if !m.joints.is_empty() {
        return field_err(format!("{at}.joints"), "give `joints` or a `urdf` chain, not both");
    }
    if !m.link.is_empty() {
        return field_err(format!("{at}.link"), "a `urdf` chain takes its links' masses from the file: remove `link`");
    }
    let need = |v: &Option<String>, name: &str| {
        v.clone().ok_or_else(|| FieldError {
            field: format!("{at}.{name}"),
            message: format!(
                "is required with `urdf` (the {} of the chain)",
                if name == "base_link" { "first link" } else { "link that touches" }
            ),
        })
    };
    let base_link = need(&m.base_link, "base_link")?;
    let tip_link = need(&m.tip_link, "tip_link")?;
    let path = find_urdf(r, file).map_err(|message| FieldError { field: format!("{at}.urdf"), message })?;
    let position = r.point_or(&m.base_position, &format!("{at}.base_position"), Vector3::zeros())?;
    let rotation = r.rotation(&m.base_rotation, &format!("{at}.base_rotation"))?;
    let world_from_base = Isometry3::from_parts(Translation3::from(position), rotation);
    read_chain(&path, file, &world_from_base, &base_link, &tip_link, at)
}

/// Builds the manipulator of the finger whose contact frame is
/// `world_from_contact` (at the start of the motion), against the scenario's
/// `gravity`; a URDF chain's tip link must be within `tolerance_m` of the
/// contact at the grasp. The finger index is set by the compiler; `follow =
/// "ik"` needs [`ManipulatorModel::solve_along`] once the motion is known.
pub(crate) fn build_manipulator(
    r: &Resolver,
    m: &ManipulatorFile,
    world_from_contact: &Isometry3<f64>,
    gravity: &Vector3<f64>,
    tolerance_m: f64,
    at: &str,
) -> Result<ManipulatorModel, FieldError> {
    for (name, given) in [
        ("base_link", m.base_link.is_some()),
        ("tip_link", m.tip_link.is_some()),
        ("base_position", m.base_position.is_some()),
        ("base_rotation", m.base_rotation.is_some()),
    ] {
        if given && m.urdf.is_none() {
            return field_err(format!("{at}.{name}"), "is read only with a `urdf` chain");
        }
    }
    let chain = match &m.urdf {
        Some(file) => urdf_chain(r, m, file, at)?,
        None => written_chain(r, m, at)?,
    };
    let k = chain.home.len();
    let from = |q: usize| chain.limit_source.get(q).map_or(String::new(), |s| format!(" ({s})"));
    let list = |v: &Option<Vec<crate::expr::Num>>, name: &str, default: &[f64]| -> Result<DVector<f64>, FieldError> {
        match v {
            None => Ok(DVector::from_column_slice(default)),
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
    let angles = list(&m.angles, "angles", &vec![0.0; k])?;
    let tmin = list(&m.torque_min, "torque_min", &chain.torque_min)?;
    let tmax = list(&m.torque_max, "torque_max", &chain.torque_max)?;
    for q in 0..k {
        if tmin[q] > tmax[q] {
            return field_err(
                format!("{at}.torque_min[{q}]"),
                format!("exceeds torque_max[{q}] ({} > {}){}", tmin[q], tmax[q], from(q)),
            );
        }
    }
    let amin = list(&m.angle_min, "angle_min", &chain.angle_min)?;
    let amax = list(&m.angle_max, "angle_max", &chain.angle_max)?;
    for q in 0..k {
        if amin[q] > amax[q] {
            return field_err(
                format!("{at}.angle_min[{q}]"),
                format!("exceeds angle_max[{q}] ({} > {}){}", amin[q], amax[q], from(q)),
            );
        }
        if !(amin[q] <= angles[q] && angles[q] <= amax[q]) {
            return field_err(
                format!("{at}.angles[{q}]"),
                format!("{} is outside the joint's limits [{}, {}]{}", angles[q], amin[q], amax[q], from(q)),
            );
        }
    }
    let c = configuration(&chain.home, &angles);
    let last = c.link_frames.last().copied().unwrap_or_else(Isometry3::identity);
    if let Some(tip_home) = chain.tip_home {
        let tip = (last * tip_home).translation.vector;
        let gap = (tip - world_from_contact.translation.vector).norm();
        if gap > tolerance_m || gap.is_nan() {
            return field_err(
                format!("{at}.tip_link"),
                format!(
                    "the tip link's origin is {} m from the contact at the grasp's angles (at [{}, {}, {}], the contact at [{}, {}, {}]; contact_tolerance {} m): place the base (base_position, base_rotation) or set the angles so that the tip touches the contact",
                    show(gap),
                    show(tip.x),
                    show(tip.y),
                    show(tip.z),
                    show(world_from_contact.translation.x),
                    show(world_from_contact.translation.y),
                    show(world_from_contact.translation.z),
                    show(tolerance_m)
                ),
            );
        }
    }
    let jac = jacobian(&c.axes, world_from_contact);
    let g = gravity_torque(&c, &chain.links, gravity);
    Ok(ManipulatorModel {
        follow: match m.follow {
            None | Some(FollowFile::Held) => Follow::Held,
            Some(FollowFile::Ik) => Follow::Ik,
        },
        joint_names: chain.names,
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
        home: chain.home,
        links: chain.links,
        home_from_tip: last.inverse() * world_from_contact,
        along: Vec::new(),
    })
}
