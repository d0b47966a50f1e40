//! World-frame twists and the task screw of the simulation.
//!
//! A twist is `[v; omega]` with `v` the velocity of the point at the WORLD
//! origin (docs/conventions.md); a wrench is `[f; tau]` with the moment about the
//! world origin. Their pairing `f·v + tau·omega` is the power.

use nalgebra::Vector3;
use serde::Serialize;

use crate::error::SimError;

/// A twist in the world frame: `linear` is the velocity of the point at the
/// world origin (m/s, or m per unit coordinate), `angular` the angular
/// velocity (rad/s, or rad per unit coordinate).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize)]
pub struct SpatialTwist {
    /// Velocity of the point at the world origin.
    pub linear: Vector3<f64>,
    /// Angular velocity.
    pub angular: Vector3<f64>,
}

impl SpatialTwist {
    /// A unit rotation about the line through `point_m` along `axis` (normalised).
    #[must_use]
    pub fn rotation_about(axis: Vector3<f64>, point_m: Vector3<f64>) -> Self {
        let a = axis.normalize();
        Self { linear: point_m.cross(&a), angular: a }
    }

    /// A unit screw motion about the line through `point_m` along `axis`
    /// (normalised): a unit rotation about it with an advance of
    /// `pitch_m_per_rad` along it.
    #[must_use]
    pub fn screw_about(axis: Vector3<f64>, point_m: Vector3<f64>, pitch_m_per_rad: f64) -> Self {
        let a = axis.normalize();
        Self { linear: point_m.cross(&a) + a * pitch_m_per_rad, angular: a }
    }

    /// A unit translation along `axis` (normalised).
    #[must_use]
    pub fn translation_along(axis: Vector3<f64>) -> Self {
        Self { linear: axis.normalize(), angular: Vector3::zeros() }
    }

    /// The velocity of the point `x_m` (world) moving with this twist.
    #[must_use]
    pub fn velocity_at(&self, x_m: &Vector3<f64>) -> Vector3<f64> {
        self.linear + self.angular.cross(x_m)
    }

    /// This twist scaled by `k`.
    #[must_use]
    pub fn scaled(&self, k: f64) -> Self {
        Self { linear: self.linear * k, angular: self.angular * k }
    }

    /// The sum of this twist and `other`.
    #[must_use]
    pub fn plus(&self, other: &SpatialTwist) -> Self {
        Self { linear: self.linear + other.linear, angular: self.angular + other.angular }
    }
}

/// The task screw in the WORLD frame: unit direction `l`, a point `q` on the
/// axis, and the wrench pitch `h` (`None` is `h = inf`, a pure moment).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TaskScrew {
    /// Direction `l` (normalised by [`TaskScrew::new`]).
    pub direction: Vector3<f64>,
    /// A point `q` on the axis, m.
    pub point_m: Vector3<f64>,
    /// Wrench pitch `h`, m; `None` for `h = inf`.
    pub pitch_m: Option<f64>,
}

impl TaskScrew {
    /// A task screw; the direction is normalised.
    pub fn new(direction: Vector3<f64>, point_m: Vector3<f64>, pitch_m: Option<f64>) -> Result<Self, SimError> {
        let n = direction.norm();
        let valid =
            n.is_finite() && n > 1e-12 && point_m.iter().all(|v| v.is_finite()) && pitch_m.is_none_or(f64::is_finite);
        if !valid {
            return Err(SimError::Invalid {
                field: "task".into(),
                message: "direction must be finite and non-zero, point and pitch finite".into(),
            });
        }
        Ok(Self { direction: direction / n, point_m, pitch_m })
    }

    /// A pure moment about `direction` (`h = inf`); `point_m` locates the axis
    /// for the default motion (rotation about it).
    pub fn moment(direction: Vector3<f64>, point_m: Vector3<f64>) -> Result<Self, SimError> {
        Self::new(direction, point_m, None)
    }

    /// A pure force along `direction` through `point_m` (`h = 0`).
    pub fn force(direction: Vector3<f64>, point_m: Vector3<f64>) -> Result<Self, SimError> {
        Self::new(direction, point_m, Some(0.0))
    }

    /// The unit task wrench `[l; q x l + h l]` (or `[0; l]`), moment about the world origin.
    #[must_use]
    pub fn unit_wrench(&self) -> (Vector3<f64>, Vector3<f64>) {
        let l = self.direction;
        match self.pitch_m {
            None => (Vector3::zeros(), l),
            Some(h) => (l, self.point_m.cross(&l) + l * h),
        }
    }

    /// The power of the unit task wrench on a twist: the rate of the motion
    /// coordinate along the task (rad/s for `h = inf`, m/s otherwise).
    #[must_use]
    pub fn power(&self, twist: &SpatialTwist) -> f64 {
        let (f, m) = self.unit_wrench();
        f.dot(&twist.linear) + m.dot(&twist.angular)
    }

    /// The task coordinate of the rigid displacement from `world_from_body0`
    /// to `world_from_body`: `l·d_q + h l·phi` (`l·phi` for `h = inf`), with
    /// `phi` the rotation vector and `d_q` the displacement of the body point
    /// that started at `q`. Exact for rotations about the task axis (pure
    /// moment) and for translations (pure force); first order otherwise.
    #[must_use]
    pub fn displacement(
        &self,
        world_from_body0: &nalgebra::Isometry3<f64>,
        world_from_body: &nalgebra::Isometry3<f64>,
    ) -> f64 {
        let l = self.direction;
        let phi = (world_from_body.rotation * world_from_body0.rotation.inverse()).scaled_axis();
        match self.pitch_m {
            None => l.dot(&phi),
            Some(h) => {
                let q = nalgebra::Point3::from(self.point_m);
                let d_q = (world_from_body * (world_from_body0.inverse() * q)) - q;
                l.dot(&d_q) + h * l.dot(&phi)
            }
        }
    }

    /// Unit of the motion coordinate: `"rad"` for a pure moment, `"m"` otherwise.
    #[must_use]
    pub fn coordinate_unit(&self) -> &'static str {
        if self.pitch_m.is_none() {
            "rad"
        } else {
            "m"
        }
    }

    /// The default task motion (docs/metric.md, read backwards): a pure
    /// moment moves by rotation about the axis, a pure force by translation
    /// along it, any other pitch by the screw motion of the same axis and
    /// pitch. Scaled so that its power is 1; `None` when that power is zero.
    #[must_use]
    pub fn default_motion(&self) -> Option<SpatialTwist> {
        let l = self.direction;
        let raw = match self.pitch_m {
            None => SpatialTwist::rotation_about(l, self.point_m),
            Some(0.0) => SpatialTwist::translation_along(l),
            Some(h) => {
                let r = SpatialTwist::rotation_about(l, self.point_m);
                SpatialTwist { linear: r.linear + l * h, angular: r.angular }
            }
        };
        normalise_to_unit_power(self, raw)
    }
}

/// Scales `twist` so that the unit task wrench does unit power on it.
pub(crate) fn normalise_to_unit_power(task: &TaskScrew, twist: SpatialTwist) -> Option<SpatialTwist> {
    let p = task.power(&twist);
    let size = twist.linear.norm().max(twist.angular.norm());
    (p.abs() > 1e-9 * size.max(1e-12)).then(|| twist.scaled(1.0 / p))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn power_of_a_moment_is_the_rotation_rate_about_its_axis() {
        let t = TaskScrew::moment(-Vector3::z(), Vector3::zeros()).unwrap();
        let tw = SpatialTwist::rotation_about(Vector3::z(), Vector3::new(0.3, 0.0, 0.0)).scaled(2.0);
        assert!((t.power(&tw) + 2.0).abs() < 1e-12);
        let f = TaskScrew::force(Vector3::x(), Vector3::new(0.0, 0.0, 0.05)).unwrap();
        // rotation about y through the origin moves the point q = (0, 0, 0.05) along +x
        let tw = SpatialTwist::rotation_about(Vector3::y(), Vector3::zeros());
        assert!((f.power(&tw) - 0.05).abs() < 1e-12);
        let m = f.default_motion().unwrap();
        assert!((m.linear - Vector3::x()).norm() < 1e-12 && m.angular.norm() < 1e-12);
    }
}
