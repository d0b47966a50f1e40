//! Environment supports: static colliders and joints to the world.
//!
//! Everything here is in the WORLD frame at the pose being checked. Springs
//! are rapier joint motors in the force-based model, so the stiffness is in
//! N·m/rad (hinge) or N/m (slide), not scaled by the body's inertia:
//! torque `= stiffness (rest - coordinate) - damping * rate`. A joint's dry
//! friction is a second motor on the same axis that drives the rate to zero
//! with at most the friction's moment or force (`world.rs`): it holds the
//! joint at rest up to that value and opposes its rate with it when it moves.

use nalgebra::{Isometry3, Vector3};
use serde::Serialize;

use crate::object::SimShape;
use crate::twist::SpatialTwist;

/// How two friction coefficients combine (rapier's rules; when the two
/// colliders' rules differ, the stronger wins:
/// geometric_mean > clamped_sum > max > multiply > min > average).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum CombineRule {
    /// `(a + b) / 2`.
    Average,
    /// `min(a, b)`.
    Min,
    /// `a b`.
    Multiply,
    /// `max(a, b)` (default: with the object's friction 0 the support's coefficient is used as is).
    #[default]
    Max,
    /// `clamp(a + b, 0, 1)`.
    ClampedSum,
    /// `sqrt(a b)`.
    GeometricMean,
}

impl CombineRule {
    pub(crate) fn to_rapier(self) -> rapier3d_f64::dynamics::CoefficientCombineRule {
        use rapier3d_f64::dynamics::CoefficientCombineRule as R;
        match self {
            CombineRule::Average => R::Average,
            CombineRule::Min => R::Min,
            CombineRule::Multiply => R::Multiply,
            CombineRule::Max => R::Max,
            CombineRule::ClampedSum => R::ClampedSum,
            CombineRule::GeometricMean => R::GeometricMean,
        }
    }

    /// The combined coefficient of `a` (with this rule) and `b` (with `other`).
    #[must_use]
    pub fn combine(self, a: f64, other: CombineRule, b: f64) -> f64 {
        let rank = |r: CombineRule| match r {
            CombineRule::Average => 0,
            CombineRule::Min => 1,
            CombineRule::Multiply => 2,
            CombineRule::Max => 3,
            CombineRule::ClampedSum => 4,
            CombineRule::GeometricMean => 5,
        };
        let rule = if rank(self) >= rank(other) { self } else { other };
        match rule {
            CombineRule::Average => (a + b) / 2.0,
            CombineRule::Min => a.min(b).abs(),
            CombineRule::Multiply => a * b,
            CombineRule::Max => a.max(b),
            CombineRule::ClampedSum => (a + b).clamp(0.0, 1.0),
            CombineRule::GeometricMean => (a * b).max(0.0).sqrt(),
        }
    }
}

/// An environment support.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Support {
    /// A static ground plane through `point_m` with outward `normal` (the
    /// solid is on the `-normal` side).
    Ground {
        /// A point of the plane, m.
        point_m: Vector3<f64>,
        /// Outward normal (normalised when built).
        normal: Vector3<f64>,
        /// Friction coefficient.
        friction: f64,
        /// Combine rule.
        combine_rule: CombineRule,
    },
    /// A static collider of any shape.
    StaticShape {
        /// Its shape.
        shape: SimShape,
        /// Its pose in the world.
        world_from_shape: Isometry3<f64>,
        /// Friction coefficient.
        friction: f64,
        /// Combine rule.
        combine_rule: CombineRule,
    },
    /// A revolute joint to the world with a torsion spring (a joint motor)
    /// and dry friction.
    Hinge {
        /// A point on the axis, m (world).
        anchor_m: Vector3<f64>,
        /// Axis (world); the coordinate is the right-handed angle about it.
        axis: Vector3<f64>,
        /// The joint coordinate at this pose, rad.
        angle_rad: f64,
        /// Spring rest angle, rad.
        rest_angle_rad: f64,
        /// Spring stiffness, N·m/rad.
        stiffness_nm_per_rad: f64,
        /// Damping, N·m·s/rad.
        damping_nms_per_rad: f64,
        /// Joint limits `[min, max]` on the coordinate, rad.
        limits_rad: Option<[f64; 2]>,
        /// Coulomb (dry) friction of the hinge, N·m (0: none): at rest it
        /// holds any moment up to this about the axis (stiction), turning it
        /// opposes the rate with this moment.
        friction_nm: f64,
    },
    /// A prismatic joint to the world with a linear spring (a joint motor)
    /// and dry friction.
    Slide {
        /// A point on the axis, m (world).
        anchor_m: Vector3<f64>,
        /// Axis (world); the coordinate is the displacement along it.
        axis: Vector3<f64>,
        /// The joint coordinate at this pose, m.
        position_m: f64,
        /// Spring rest position, m.
        rest_position_m: f64,
        /// Spring stiffness, N/m.
        stiffness_n_per_m: f64,
        /// Damping, N·s/m.
        damping_ns_per_m: f64,
        /// Joint limits `[min, max]` on the coordinate, m.
        limits_m: Option<[f64; 2]>,
        /// Coulomb (dry) friction of the slide, N (0: none): at rest it holds
        /// any force up to this along the axis, sliding it opposes the rate
        /// with this force.
        friction_n: f64,
    },
    /// A helical (screw) joint to the world: turning by `q` about `axis`
    /// advances the object by `pitch q` along it. Rapier has no helical
    /// joint: this is rapier's cylindrical joint (free to turn about and
    /// slide along the axis) whose two rates are projected onto the helical
    /// twist in the body's mass metric after every step (the impulse of an
    /// ideal thread, which does no work along the screw motion), the advance
    /// then set from the turn.
    Screw {
        /// A point on the axis, m (world).
        anchor_m: Vector3<f64>,
        /// Axis (world).
        axis: Vector3<f64>,
        /// The advance along `axis` per radian turned about it, m/rad.
        pitch_m_per_rad: f64,
        /// The joint coordinate (the turn) at this pose, rad.
        angle_rad: f64,
    },
    /// The object welded to the world at its current pose.
    Weld,
}

impl Support {
    /// A ground plane with the default combine rule.
    #[must_use]
    pub fn ground(point_m: Vector3<f64>, normal: Vector3<f64>, friction: f64) -> Self {
        Support::Ground { point_m, normal, friction, combine_rule: CombineRule::default() }
    }

    /// A hinge with a torsion spring and no damping, limits or friction.
    #[must_use]
    pub fn hinge(
        anchor_m: Vector3<f64>,
        axis: Vector3<f64>,
        angle_rad: f64,
        stiffness_nm_per_rad: f64,
        rest_angle_rad: f64,
    ) -> Self {
        Support::Hinge {
            anchor_m,
            axis,
            angle_rad,
            rest_angle_rad,
            stiffness_nm_per_rad,
            damping_nms_per_rad: 0.0,
            limits_rad: None,
            friction_nm: 0.0,
        }
    }

    /// A short name for reports.
    #[must_use]
    pub fn kind(&self) -> &'static str {
        match self {
            Support::Ground { .. } => "ground",
            Support::StaticShape { .. } => "static_shape",
            Support::Hinge { .. } => "hinge",
            Support::Slide { .. } => "slide",
            Support::Screw { .. } => "screw",
            Support::Weld => "weld",
        }
    }

    /// For a joint: the unit twist of its free coordinate (world) and the
    /// coordinate at this pose. `Some((None, 0))` for a weld (no motion).
    pub(crate) fn joint_motion(&self) -> Option<(Option<SpatialTwist>, f64)> {
        match self {
            Support::Hinge { anchor_m, axis, angle_rad, .. } => {
                Some((Some(SpatialTwist::rotation_about(*axis, *anchor_m)), *angle_rad))
            }
            Support::Slide { axis, position_m, .. } => {
                Some((Some(SpatialTwist::translation_along(*axis)), *position_m))
            }
            Support::Screw { anchor_m, axis, pitch_m_per_rad, angle_rad } => {
                Some((Some(SpatialTwist::screw_about(*axis, *anchor_m, *pitch_m_per_rad)), *angle_rad))
            }
            Support::Weld => Some((None, 0.0)),
            _ => None,
        }
    }
}

/// The mode in which the metric treated an environment contact (docs/contact-modes.md).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Default)]
#[serde(tag = "mode", rename_all = "snake_case")]
pub enum ExpectedMode {
    /// A friction cone: the contact must hold (no slip, no separation).
    #[default]
    Sticking,
    /// On its cone's boundary against the slip: the contact must slide this way.
    Sliding {
        /// The direction the contact point slips in (world, tangent to the support).
        slip_world: Vector3<f64>,
    },
    /// Dropped: the contact must come apart (carry no force).
    Separating,
    /// The task motion drives the object into the support here: the contact
    /// must push back (carry force) and the object must not move forward.
    Blocked,
}

impl ExpectedMode {
    /// `sticking`, `sliding` or `separating`.
    #[must_use]
    pub fn as_str(&self) -> &'static str {
        match self {
            ExpectedMode::Sticking => "sticking",
            ExpectedMode::Sliding { .. } => "sliding",
            ExpectedMode::Separating => "separating",
            ExpectedMode::Blocked => "blocked",
        }
    }
}

/// An environment contact of the metric's problem: a point fixed in the
/// object whose world motion and simulated force are tracked, checked
/// against the mode the metric used.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EnvironmentContact {
    /// Name (as in the problem).
    pub name: String,
    /// The contact point in `{b}`, m.
    pub body_point_m: Vector3<f64>,
    /// The environment's normal at the contact, pointing INTO the object (world).
    pub normal_world: Vector3<f64>,
    /// The friction coefficient the metric used for it (its cone `|f_t| <= mu f_n`).
    pub friction: f64,
    /// The mode the metric used.
    pub mode: ExpectedMode,
    /// The metric's force at the contact (world, N), when known.
    pub model_force_world_n: Option<Vector3<f64>>,
    /// The support it belongs to, as an index into the check's supports:
    /// only that support's simulated contacts are its (two supports may touch
    /// the object at the same points). `None`: any support's, by position alone.
    pub support: Option<usize>,
}

impl EnvironmentContact {
    /// Whether the metric holds this contact in place: sticking, with friction
    /// (a frictionless contact slides freely, a sliding or separating one moves).
    #[must_use]
    pub fn holds(&self) -> bool {
        self.mode == ExpectedMode::Sticking && self.friction > 0.0
    }

    /// A sticking contact with no model force.
    #[must_use]
    pub fn sticking(
        name: impl Into<String>,
        body_point_m: Vector3<f64>,
        normal_world: Vector3<f64>,
        friction: f64,
    ) -> Self {
        Self {
            name: name.into(),
            body_point_m,
            normal_world,
            friction,
            mode: ExpectedMode::Sticking,
            model_force_world_n: None,
            support: None,
        }
    }

    /// The same contact, belonging to support `index` of the check.
    #[must_use]
    pub fn on_support(mut self, index: usize) -> Self {
        self.support = Some(index);
        self
    }
}
