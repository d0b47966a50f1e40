//! What one pose's check is given ([`PoseCheck`]; a timed pose's start,
//! [`TimedStart`]): the inputs both the measurement (`measure.rs`) and the
//! check that judges it (`validate.rs`) read, below both.

use nalgebra::Vector3;
use serde::Serialize;

use crate::load::FingerLoad;
use crate::object::SimObject;
use crate::support::{EnvironmentContact, Support};
use crate::twist::{SpatialTwist, TaskScrew};
use crate::verdict::VerdictKind;

/// Everything one pose's check needs, in the world frame at that pose.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PoseCheck {
    /// The object at the pose.
    pub object: SimObject,
    /// The environment supports.
    pub supports: Vec<Support>,
    /// The environment contacts of the metric's problem (tracked for slip,
    /// separation and their simulated force, checked against their mode).
    pub environment: Vec<EnvironmentContact>,
    /// The optimal finger wrenches of the pose's solve.
    pub loads: Vec<FingerLoad>,
    /// The task screw (world).
    pub task: TaskScrew,
    /// The pose's metric `eta`.
    pub eta: f64,
    /// The motion the task means, as a world twist; `None`: derived (a joint's
    /// coordinate; for a pure moment with collinear sticking contacts parallel
    /// to `l`, the rotation about that edge; else [`TaskScrew::default_motion`]).
    pub motion: Option<SpatialTwist>,
    /// The metric's total environment force (world, N), for the figures of a disagreement.
    pub model_environment_force_world_n: Option<Vector3<f64>>,
    /// The verdict the scenario expects (`None`: pass).
    pub expected: Option<VerdictKind>,
    /// A timed pose (docs/timed-motions.md): the object's twist at the start (world,
    /// `linear` the velocity of the point at the world origin) and the
    /// acceleration the motion's profile prescribes along the task
    /// coordinate; the bracket is measured relative to the profile.
    pub timed: Option<TimedStart>,
    /// The motion's step along the task (rad or m, the task coordinate's
    /// unit), when known: a bracket run that would move further than this
    /// over the horizon leaves the pose the metric solved, so the check
    /// shortens its horizon until it does not ([`crate::HorizonShortened`]).
    pub motion_step: Option<f64>,
}

/// How a timed pose's check starts and what the profile prescribes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TimedStart {
    /// The object's twist at the pose, world (`[v; omega]`, `v` of the world origin).
    pub twist_world: SpatialTwist,
    /// The profile's acceleration along the task coordinate (rad/s² or m/s²).
    pub prescribed_accel: f64,
    /// The profile's spatial acceleration at the pose, world: `s'' xi`, the
    /// derivative of the world twist `s' xi` (`xi` the segment's unit twist);
    /// a free body's check expects it plus the bracket's `(eta - r) M^-1 w`.
    pub accel_world: SpatialTwist,
    /// How long the run lasts (the time the profile takes to the next pose,
    /// so the loads of this pose still apply); `None`: the settings' horizon.
    pub horizon_s: Option<f64>,
}

impl PoseCheck {
    /// A check with no supports, no sticking contacts and nothing expected.
    #[must_use]
    pub fn new(object: SimObject, loads: Vec<FingerLoad>, task: TaskScrew, eta: f64) -> Self {
        Self {
            object,
            supports: Vec::new(),
            environment: Vec::new(),
            loads,
            task,
            eta,
            motion: None,
            model_environment_force_world_n: None,
            expected: None,
            timed: None,
            motion_step: None,
        }
    }

    /// With a support.
    #[must_use]
    pub fn with_support(mut self, support: Support) -> Self {
        self.supports.push(support);
        self
    }

    /// With a sticking environment contact.
    #[must_use]
    pub fn with_environment(mut self, contact: EnvironmentContact) -> Self {
        self.environment.push(contact);
        self
    }

    /// With an expected verdict (a documented, known disagreement).
    #[must_use]
    pub fn expecting(mut self, kind: VerdictKind) -> Self {
        self.expected = Some(kind);
        self
    }
}
