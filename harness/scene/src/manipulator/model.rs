//! A resolved manipulator holding a finger ([`ManipulatorModel`]): its joints,
//! the grasp's angles, `J` and `g`, and the chain at any pose of the motion
//! (`follow = "held"` keeps the grasp's; `follow = "ik"` re-solves the angles
//! so that the fingertip stays at its contact, [`super::ik`]); the one rule
//! for which torque limit binds.

use grasp_metric::{JointMotion, Manipulator};
use nalgebra::{DMatrix, DVector, Isometry3, Vector3};

use super::chain::{configuration, gravity_torque, jacobian, Axis, Configuration, Link};
use super::ik::Reach;
use crate::motion::MotionPose;

/// `follow = "ik"`: a pose whose fingertip stays farther than this from its
/// contact (m; for chains of six or more joints also the orientation error,
/// rad) is out of the chain's reach.
pub const IK_TOLERANCE_M: f64 = 1e-6;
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
    pub(super) home: Vec<Axis>,
    pub(super) links: Vec<Link>,
    /// The contact frame at the grasp in the last link's home frame: the
    /// fingertip at angles `q` is `T(q) * home_from_tip`.
    pub(super) home_from_tip: Isometry3<f64>,
    /// `follow = "ik"`: the solved angles at each pose of the motion, with
    /// its `s` and the residual left (above [`IK_TOLERANCE_M`]: out of reach).
    pub(super) along: Vec<(f64, DVector<f64>, f64)>,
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
        self.reach().fingertip(angles)
    }

    /// What the inverse kinematics reads of the chain.
    fn reach(&self) -> Reach<'_> {
        Reach {
            home: &self.home,
            home_from_tip: &self.home_from_tip,
            angle_min_rad: &self.angle_min_rad,
            angle_max_rad: &self.angle_max_rad,
        }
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
                        self.reach().solve(start, &(pose.world_from_body * body_from_contact))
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
            let (next, residual) = self.reach().solve(&q, &target);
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
