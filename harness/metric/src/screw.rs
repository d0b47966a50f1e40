//! Screw algebra: wrenches, twists, the wrench adjoint, screw coordinates and
//! the exponential of a constant screw motion.
//!
//! Conventions (docs/conventions.md): a wrench is `[f; tau]` (force first), a twist
//! is `[v; omega]` (linear velocity first). Transforms are named by the frames
//! they map: `a_from_b` takes coordinates in `{b}` to coordinates in `{a}`.

use nalgebra::{Isometry3, Matrix3, Matrix6, Translation3, Unit, UnitQuaternion, Vector3, Vector6};
use serde::{Deserialize, Serialize};

/// Below this norm a force, moment or angular velocity counts as zero when
/// screw coordinates are extracted.
pub const SCREW_ZERO_TOL: f64 = 1e-12;

/// The skew-symmetric matrix `[v]x` with `[v]x u = v x u`.
#[must_use]
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// The adjoint that maps a wrench expressed in `{c}` (moment about the origin
/// of `{c}`) to the same wrench expressed in `{b}` (moment about the origin of
/// `{b}`): `G = [[R, 0], [[p]x R, R]]` with `b_from_c = (R, p)`.
#[must_use]
pub fn wrench_adjoint(b_from_c: &Isometry3<f64>) -> Matrix6<f64> {
    let r = b_from_c.rotation.to_rotation_matrix().into_inner();
    let p = b_from_c.translation.vector;
    let mut g = Matrix6::zeros();
    g.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    g.fixed_view_mut::<3, 3>(3, 0).copy_from(&(skew(&p) * r));
    g.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
    g
}

/// A wrench `[f; tau]`: force in N and moment in N·m about the origin of the
/// frame it is expressed in.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Wrench {
    /// Force, N.
    pub force_n: Vector3<f64>,
    /// Moment about the frame origin, N·m.
    pub moment_nm: Vector3<f64>,
}

impl Wrench {
    /// The zero wrench.
    #[must_use]
    pub fn zero() -> Self {
        Self::default()
    }

    /// A wrench from its force and its moment about the origin.
    #[must_use]
    pub fn new(force_n: Vector3<f64>, moment_nm: Vector3<f64>) -> Self {
        Self { force_n, moment_nm }
    }

    /// A force acting along a line through `point` plus a free moment:
    /// `[lambda; point x lambda + tau]` (the paper's external wrench).
    #[must_use]
    pub fn from_force_at_point(force_n: Vector3<f64>, point_m: Vector3<f64>, moment_nm: Vector3<f64>) -> Self {
        Self { force_n, moment_nm: point_m.cross(&force_n) + moment_nm }
    }

    /// As a 6-vector `[f; tau]`.
    #[must_use]
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(
            self.force_n.x,
            self.force_n.y,
            self.force_n.z,
            self.moment_nm.x,
            self.moment_nm.y,
            self.moment_nm.z,
        )
    }

    /// From a 6-vector `[f; tau]`.
    #[must_use]
    pub fn from_vector(v: &Vector6<f64>) -> Self {
        Self { force_n: Vector3::new(v[0], v[1], v[2]), moment_nm: Vector3::new(v[3], v[4], v[5]) }
    }

    /// This wrench, given in `{b}`, expressed in `{a}` (`G(a_from_b) w`).
    #[must_use]
    pub fn transformed(&self, a_from_b: &Isometry3<f64>) -> Self {
        let force_n = a_from_b.rotation * self.force_n;
        let moment_nm = a_from_b.rotation * self.moment_nm + a_from_b.translation.vector.cross(&force_n);
        Self { force_n, moment_nm }
    }

    /// The screw coordinates of this wrench (paper appendix), or `None` for
    /// the zero wrench.
    #[must_use]
    pub fn screw(&self) -> Option<ScrewCoordinates> {
        screw_of_pair(&self.force_n, &self.moment_nm)
    }
}

/// A twist `[v; omega]`: linear velocity of the point at the frame origin
/// (m/s) and angular velocity (rad/s).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Twist {
    /// Linear velocity of the point at the frame origin, m/s (or m per unit magnitude).
    pub linear: Vector3<f64>,
    /// Angular velocity, rad/s (or rad per unit magnitude).
    pub angular: Vector3<f64>,
}

impl Twist {
    /// A twist from its parts.
    #[must_use]
    pub fn new(linear: Vector3<f64>, angular: Vector3<f64>) -> Self {
        Self { linear, angular }
    }

    /// As a 6-vector `[v; omega]`.
    #[must_use]
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(self.linear.x, self.linear.y, self.linear.z, self.angular.x, self.angular.y, self.angular.z)
    }

    /// This twist, given in `{b}`, expressed in `{a}`.
    #[must_use]
    pub fn transformed(&self, a_from_b: &Isometry3<f64>) -> Self {
        let angular = a_from_b.rotation * self.angular;
        let linear = a_from_b.rotation * self.linear + a_from_b.translation.vector.cross(&angular);
        Self { linear, angular }
    }

    /// The screw coordinates of this twist (paper appendix), or `None` for the
    /// zero twist.
    #[must_use]
    pub fn screw(&self) -> Option<ScrewCoordinates> {
        screw_of_pair(&self.angular, &self.linear)
    }
}

/// Screw coordinates from the "primary" part `a` (force of a wrench, angular
/// velocity of a twist) and the "secondary" part `b`.
fn screw_of_pair(a: &Vector3<f64>, b: &Vector3<f64>) -> Option<ScrewCoordinates> {
    let na = a.norm();
    if na > SCREW_ZERO_TOL {
        let pitch = a.dot(b) / (na * na);
        let point = a.cross(b) / (na * na);
        Some(ScrewCoordinates {
            screw: Screw { direction: Unit::new_unchecked(a / na), point_m: point, pitch: Pitch::Finite(pitch) },
            magnitude: na,
        })
    } else {
        let nb = b.norm();
        (nb > SCREW_ZERO_TOL).then(|| ScrewCoordinates {
            screw: Screw { direction: Unit::new_unchecked(b / nb), point_m: Vector3::zeros(), pitch: Pitch::Infinite },
            magnitude: nb,
        })
    }
}

/// The pitch of a screw: finite (m per rad for twists, m for wrenches) or
/// infinite (pure translation / pure moment).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Pitch {
    /// A finite pitch `h`.
    Finite(f64),
    /// `h = inf`.
    Infinite,
}

impl Pitch {
    /// The unit of `eta` along a task screw of this pitch: N·m for a pure
    /// moment (`inf`), N otherwise (the force; along a finite pitch `h` the
    /// moment is `h` times it). Every output that names the unit says this.
    #[must_use]
    pub fn eta_unit(self) -> &'static str {
        match self {
            Pitch::Infinite => "N·m",
            Pitch::Finite(_) => "N",
        }
    }

    /// `Some(h)` for a finite pitch.
    #[must_use]
    pub fn finite(self) -> Option<f64> {
        match self {
            Pitch::Finite(h) => Some(h),
            Pitch::Infinite => None,
        }
    }
}

/// The unit of `eta` for a task whose screws (at every pose) have these
/// pitches, as an axis label: [`Pitch::eta_unit`], with the pitch named where
/// it is finite and not zero (`N (wrench along a screw of pitch 0.005 m)`),
/// and `N or N·m` where the task changes between a moment and a force.
#[must_use]
pub fn eta_unit_label(pitches: impl IntoIterator<Item = Pitch>) -> String {
    let (mut moment, mut finite) = (false, Vec::<f64>::new());
    for p in pitches {
        match p {
            Pitch::Infinite => moment = true,
            Pitch::Finite(h) if !finite.contains(&h) => finite.push(h),
            Pitch::Finite(_) => {}
        }
    }
    finite.sort_by(f64::total_cmp);
    let unit = |p: Pitch| p.eta_unit();
    let show = |h: f64| format!("{}", if h == 0.0 { 0.0 } else { h });
    match (moment, finite.as_slice()) {
        (true, []) => unit(Pitch::Infinite).into(),
        (false, [] | [0.0]) => unit(Pitch::Finite(0.0)).into(),
        (false, [h]) => format!("{} (wrench along a screw of pitch {} m)", unit(Pitch::Finite(*h)), show(*h)),
        (false, [lo, .., hi]) if !finite.contains(&0.0) => {
            format!("{} (wrench along a screw of pitch {} to {} m)", unit(Pitch::Finite(*lo)), show(*lo), show(*hi))
        }
        _ => format!("{} or {} (the task changes along the motion)", unit(Pitch::Finite(0.0)), unit(Pitch::Infinite)),
    }
}

/// A screw axis with a pitch: unit direction `l`, a point `q` on the axis and
/// pitch `h` (the paper's `S = (l, q, h)`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Screw {
    /// Unit direction `l`.
    pub direction: Unit<Vector3<f64>>,
    /// A point `q` on the axis, m.
    pub point_m: Vector3<f64>,
    /// Pitch `h`.
    pub pitch: Pitch,
}

/// A screw with a magnitude.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScrewCoordinates {
    /// Axis and pitch.
    pub screw: Screw,
    /// Magnitude (`|f|` or `|tau|` for wrenches, `|omega|` or `|v|` for twists).
    pub magnitude: f64,
}

impl Screw {
    /// A screw; `None` when the direction is zero or not finite.
    #[must_use]
    pub fn new(direction: Vector3<f64>, point_m: Vector3<f64>, pitch: Pitch) -> Option<Self> {
        let n = direction.norm();
        (n.is_finite() && n > SCREW_ZERO_TOL).then(|| Self {
            direction: Unit::new_unchecked(direction / n),
            point_m,
            pitch,
        })
    }

    /// The unit wrench along this screw: `[l; q x l + h l]` for finite pitch,
    /// `[0; l]` for infinite pitch.
    #[must_use]
    pub fn unit_wrench(&self) -> Wrench {
        let l = self.direction.into_inner();
        match self.pitch {
            Pitch::Finite(h) => Wrench::new(l, self.point_m.cross(&l) + h * l),
            Pitch::Infinite => Wrench::new(Vector3::zeros(), l),
        }
    }

    /// The task wrench `w_task(eta) = eta * unit_wrench()`.
    #[must_use]
    pub fn task_wrench(&self, eta: f64) -> Wrench {
        let u = self.unit_wrench();
        Wrench::new(u.force_n * eta, u.moment_nm * eta)
    }

    /// The unit twist of a motion along this screw: `[q x l + h l; l]` for
    /// finite pitch (magnitude in rad), `[l; 0]` for infinite pitch (magnitude in m).
    /// Note that `q x l = -l x q` is the velocity of the origin.
    #[must_use]
    pub fn unit_twist(&self) -> Twist {
        let l = self.direction.into_inner();
        match self.pitch {
            Pitch::Finite(h) => Twist::new(self.point_m.cross(&l) + h * l, l),
            Pitch::Infinite => Twist::new(l, Vector3::zeros()),
        }
    }

    /// This screw (given in `{b}`) expressed in `{a}`.
    #[must_use]
    pub fn transformed(&self, a_from_b: &Isometry3<f64>) -> Self {
        Self {
            direction: a_from_b.rotation * self.direction,
            point_m: (a_from_b * nalgebra::Point3::from(self.point_m)).coords,
            pitch: self.pitch,
        }
    }

    /// The rigid displacement of moving by `magnitude` along this screw (rad
    /// for finite pitch, m for infinite pitch), as a transform expressed in
    /// the frame the screw is given in: `exp([S] magnitude)`. A point `x` moves
    /// to `displacement * x`.
    #[must_use]
    pub fn displacement(&self, magnitude: f64) -> Isometry3<f64> {
        let l = self.direction.into_inner();
        match self.pitch {
            Pitch::Finite(h) => {
                let rotation = UnitQuaternion::from_axis_angle(&self.direction, magnitude);
                let translation = self.point_m - rotation * self.point_m + h * magnitude * l;
                Isometry3::from_parts(Translation3::from(translation), rotation)
            }
            Pitch::Infinite => Isometry3::from_parts(Translation3::from(l * magnitude), UnitQuaternion::identity()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn iso(t: [f64; 3], axis: [f64; 3], angle: f64) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(t[0], t[1], t[2]),
            UnitQuaternion::from_axis_angle(&Unit::new_normalize(Vector3::from(axis)), angle),
        )
    }

    #[test]
    fn adjoint_matches_wrench_transform() {
        let b_from_c = iso([0.1, -0.2, 0.3], [1.0, 2.0, -0.5], 0.7);
        let w = Wrench::new(Vector3::new(1.0, -2.0, 3.0), Vector3::new(0.5, 0.1, -0.4));
        let by_matrix = wrench_adjoint(&b_from_c) * w.to_vector();
        let by_method = w.transformed(&b_from_c).to_vector();
        assert!((by_matrix - by_method).norm() < 1e-12);
    }

    #[test]
    fn wrench_screw_round_trip_finite_and_infinite() {
        let s = Screw::new(Vector3::new(0.0, 1.0, 1.0), Vector3::new(0.3, 0.0, 0.0), Pitch::Finite(0.05)).unwrap();
        let w = s.task_wrench(2.5);
        let c = w.screw().unwrap();
        assert!((c.magnitude - 2.5).abs() < 1e-12);
        assert!((c.screw.pitch.finite().unwrap() - 0.05).abs() < 1e-12);
        assert!((c.screw.direction.into_inner() - s.direction.into_inner()).norm() < 1e-12);
        // the recovered point lies on the same axis
        let d = c.screw.point_m - s.point_m;
        assert!(d.cross(&s.direction).norm() < 1e-12);

        let m = Screw::new(Vector3::new(0.0, 0.0, -2.0), Vector3::zeros(), Pitch::Infinite).unwrap();
        let c = m.task_wrench(0.7).screw().unwrap();
        assert_eq!(c.screw.pitch, Pitch::Infinite);
        assert!((c.magnitude - 0.7).abs() < 1e-12);
        assert!((c.screw.direction.z + 1.0).abs() < 1e-12);
        assert!(Wrench::zero().screw().is_none());
    }

    #[test]
    fn twist_screw_round_trip() {
        let s = Screw::new(Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 0.2, 0.1), Pitch::Finite(-0.3)).unwrap();
        let c = s.unit_twist().screw().unwrap();
        assert!((c.screw.pitch.finite().unwrap() + 0.3).abs() < 1e-12);
        assert!((c.screw.point_m - Vector3::new(0.0, 0.2, 0.1)).norm() < 1e-12);
        let t = Screw::new(Vector3::new(0.0, 3.0, 0.0), Vector3::zeros(), Pitch::Infinite).unwrap();
        let c = t.unit_twist().screw().unwrap();
        assert_eq!(c.screw.pitch, Pitch::Infinite);
    }

    #[test]
    fn displacement_rotates_about_the_axis_through_q() {
        // Rotation by 90 degrees about -z through (1, 0, 0): the origin goes to (1, 1, 0).
        let s = Screw::new(Vector3::new(0.0, 0.0, -1.0), Vector3::new(1.0, 0.0, 0.0), Pitch::Finite(0.0)).unwrap();
        let g = s.displacement(std::f64::consts::FRAC_PI_2);
        let p = g * nalgebra::Point3::origin();
        assert!((p.coords - Vector3::new(1.0, 1.0, 0.0)).norm() < 1e-12, "{p}");
        // points on the axis stay put
        let q = g * nalgebra::Point3::new(1.0, 0.0, 5.0);
        assert!((q.coords - Vector3::new(1.0, 0.0, 5.0)).norm() < 1e-12);
        // finite pitch advances along the axis
        let s = Screw::new(Vector3::new(0.0, 0.0, 1.0), Vector3::zeros(), Pitch::Finite(0.01)).unwrap();
        let q = s.displacement(2.0) * nalgebra::Point3::origin();
        assert!((q.z - 0.02).abs() < 1e-12);
        // pure translation
        let s = Screw::new(Vector3::new(0.0, 2.0, 0.0), Vector3::zeros(), Pitch::Infinite).unwrap();
        let q = s.displacement(0.3) * nalgebra::Point3::origin();
        assert!((q.coords - Vector3::new(0.0, 0.3, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn displacement_is_consistent_with_the_unit_twist() {
        // d/ds exp(S s) at s = 0 applied to a point x equals v + omega x x.
        let s = Screw::new(Vector3::new(0.3, -1.0, 0.2), Vector3::new(0.1, 0.4, -0.2), Pitch::Finite(0.07)).unwrap();
        let x = nalgebra::Point3::new(0.5, -0.3, 0.9);
        let eps = 1e-6;
        let vel = ((s.displacement(eps) * x) - (s.displacement(-eps) * x)) / (2.0 * eps);
        let tw = s.unit_twist();
        let expected = tw.linear + tw.angular.cross(&x.coords);
        assert!((vel - expected).norm() < 1e-8);
    }
}
