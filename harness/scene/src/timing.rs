//! Timed motions (docs/timed-motions.md): a `[[motion]]` segment with
//! `duration_s` and a `profile` moves along its screw with a known
//! `s(t)`, at rest at both ends. The poses stay equally spaced in `s`; at
//! each pose [`Timing::at`] finds `t`, `s'` and `s''`, and
//! [`inertial_wrench`] the wrench the contacts must add to move the object
//! so. A motion without timing is quasi-static (nothing here applies).

use grasp_metric::{Twist, Wrench};
use nalgebra::{Matrix3, Vector3};

/// Default `accel_fraction` of a trapezoid.
pub const ACCEL_FRACTION: f64 = 0.25;

/// The speed profile of a timed segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Profile {
    /// Constant acceleration over the first `accel_fraction` of the
    /// duration, constant speed, then the mirror deceleration.
    Trapezoid {
        /// In `(0, 0.5]`.
        accel_fraction: f64,
    },
    /// `s(t) = S (10 u^3 - 15 u^4 + 6 u^5)`, `u = t / duration_s`.
    MinimumJerk,
}

impl Profile {
    /// `trapezoid` or `minimum_jerk`.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Profile::Trapezoid { .. } => "trapezoid",
            Profile::MinimumJerk => "minimum_jerk",
        }
    }
}

/// A segment's timing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// Seconds for the segment (> 0).
    pub duration_s: f64,
    /// The profile.
    pub profile: Profile,
}

/// Where along a segment a pose lies, for the phase rule at boundaries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Boundary {
    /// Inside the segment, or at its start: the phase that begins there.
    Begins,
    /// At the end of the whole motion: the deceleration.
    End,
}

/// `t` (s from the segment's start), `s'` and `s''` (per s, per s²) at a
/// point of a timed segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProfilePoint {
    /// Time from the segment's start, s.
    pub t_s: f64,
    /// Speed along the segment (rad/s or m/s), >= 0.
    pub s_dot: f64,
    /// Acceleration along the segment (rad/s² or m/s²).
    pub s_ddot: f64,
}

impl Timing {
    /// The profile at distance `d` (rad or m, `0 <= d <= total`) along a
    /// segment of length `total > 0`. At a trapezoid's phase boundary the
    /// acceleration is that of the phase that begins there; at
    /// [`Boundary::End`], the deceleration.
    #[must_use]
    pub fn at(&self, d: f64, total: f64, boundary: Boundary) -> ProfilePoint {
        let duration = self.duration_s;
        let d = d.clamp(0.0, total);
        match self.profile {
            Profile::Trapezoid { accel_fraction } => {
                let (t_a, v_max, a, d_a) = trapezoid_phases(accel_fraction, duration, total);
                // a relative tolerance for the boundaries of equally spaced poses
                let eps = 1e-12 * total;
                if boundary == Boundary::End || d >= total - eps {
                    return ProfilePoint { t_s: duration, s_dot: 0.0, s_ddot: -a };
                }
                if d < d_a - eps {
                    let t = (2.0 * d / a).sqrt();
                    ProfilePoint { t_s: t, s_dot: a * t, s_ddot: a }
                } else if d < total - d_a - eps {
                    ProfilePoint { t_s: t_a + (d - d_a) / v_max, s_dot: v_max, s_ddot: 0.0 }
                } else {
                    let left = (2.0 * (total - d).max(0.0) / a).sqrt();
                    ProfilePoint { t_s: duration - left, s_dot: a * left, s_ddot: -a }
                }
            }
            Profile::MinimumJerk => {
                // s/S = 10u^3 - 15u^4 + 6u^5 is increasing on [0, 1]: bisect, then polish
                let target = d / total;
                let f = minimum_jerk_fraction;
                let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
                for _ in 0..200 {
                    if target <= 0.0 || target >= 1.0 {
                        (lo, hi) = if target <= 0.0 { (0.0, 0.0) } else { (1.0, 1.0) };
                        break;
                    }
                    let mid = 0.5 * (lo + hi);
                    if f(mid) < target {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                    if hi - lo < 1e-16 {
                        break;
                    }
                }
                let u = 0.5 * (lo + hi);
                minimum_jerk_point(u, u * duration, duration, total)
            }
        }
    }
}

impl Timing {
    /// The profile at time `t_s` (clamped to `[0, duration_s]`) along a
    /// segment of length `total > 0`: the distance covered (rad or m), with
    /// `t`, `s'` and `s''` there (the inverse of [`Timing::at`]; at the end,
    /// the deceleration).
    #[must_use]
    pub fn at_time(&self, t_s: f64, total: f64) -> (f64, ProfilePoint) {
        let duration = self.duration_s;
        let t = t_s.clamp(0.0, duration);
        match self.profile {
            Profile::Trapezoid { accel_fraction } => {
                let (t_a, v_max, a, d_a) = trapezoid_phases(accel_fraction, duration, total);
                if t < t_a {
                    (0.5 * a * t * t, ProfilePoint { t_s: t, s_dot: a * t, s_ddot: a })
                } else if t < duration - t_a {
                    (d_a + v_max * (t - t_a), ProfilePoint { t_s: t, s_dot: v_max, s_ddot: 0.0 })
                } else {
                    let left = duration - t;
                    (total - 0.5 * a * left * left, ProfilePoint { t_s: t, s_dot: a * left, s_ddot: -a })
                }
            }
            Profile::MinimumJerk => {
                let u = t / duration;
                (total * minimum_jerk_fraction(u), minimum_jerk_point(u, t, duration, total))
            }
        }
    }
}

/// The state of a timed pose (docs/timed-motions.md): its time along the whole
/// motion, its speed and acceleration along its segment, the body twist and
/// its body-frame derivative.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseTiming {
    /// Time from the start of the motion, s.
    pub t_s: f64,
    /// `s'` along the segment, rad/s or m/s.
    pub s_dot: f64,
    /// `s''` along the segment, rad/s² or m/s².
    pub s_ddot: f64,
    /// The body twist `V_b = s' xi_b` in `{b}` (`v` of the origin of `{b}`).
    pub twist_body: Twist,
    /// Its body-frame derivative `s'' xi_b`.
    pub accel_body: Twist,
}

/// A trapezoid's phases over a segment of length `total` in `duration`:
/// the time spent accelerating `t_a`, the cruise rate `v_max`, the
/// acceleration `a` and the distance `d_a` covered while accelerating.
fn trapezoid_phases(accel_fraction: f64, duration: f64, total: f64) -> (f64, f64, f64, f64) {
    let t_a = accel_fraction * duration;
    let v_max = total / (duration - t_a);
    let a = v_max / t_a;
    (t_a, v_max, a, 0.5 * a * t_a * t_a)
}

/// The minimum-jerk profile's share of the distance at the normalised time
/// `u = t / duration`: `10u^3 - 15u^4 + 6u^5`.
fn minimum_jerk_fraction(u: f64) -> f64 {
    u * u * u * (10.0 + u * (-15.0 + 6.0 * u))
}

/// The minimum-jerk profile at the normalised time `u` (the time `t_s`): `t`, `s'`, `s''`.
fn minimum_jerk_point(u: f64, t_s: f64, duration: f64, total: f64) -> ProfilePoint {
    let s_dot = total * 30.0 * u * u * (1.0 - u) * (1.0 - u) / duration;
    let s_ddot = total * 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (duration * duration);
    ProfilePoint { t_s, s_dot, s_ddot }
}

/// The unit twist of a constant screw motion in the world (`v` the velocity
/// of the world origin), per rad (or m for a translation) of `magnitude > 0`;
/// `sign` -1 for a segment run backwards.
#[must_use]
pub fn unit_twist_world(screw: &grasp_metric::Screw, sign: f64) -> Twist {
    let l = screw.direction.into_inner();
    match screw.pitch {
        grasp_metric::Pitch::Finite(h) => Twist::new(sign * (-l.cross(&screw.point_m) + h * l), sign * l),
        grasp_metric::Pitch::Infinite => Twist::new(sign * l, Vector3::zeros()),
    }
}

/// The object's inertia in `{b}`: mass, centre of mass, and the rotational
/// inertia about the centre of mass (axes of `{b}`). The one mass model of
/// the harness: the metric's inertial wrench and the simulation's rigid body
/// both take it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Centre of mass in `{b}`, m.
    pub com_m: Vector3<f64>,
    /// About the centre of mass, kg·m².
    pub inertia_com_kgm2: Matrix3<f64>,
}

impl Inertia {
    /// The rotational inertia about the origin of `{b}` (parallel axes).
    #[must_use]
    pub fn about_origin(&self) -> Matrix3<f64> {
        let c = self.com_m;
        self.inertia_com_kgm2 + self.mass_kg * (Matrix3::identity() * c.norm_squared() - c * c.transpose())
    }
}

/// `f_in = m (v' + w x v + w' x c + w x (w x c))`,
/// `tau_in = I_o w' + w x (I_o w) + m c x (v' + w x v)` (docs/timed-motions.md),
/// with `V_b = [v; w]` and `V_b' = [v'; w']` in `{b}`.
#[must_use]
pub fn inertial_wrench(inertia: &Inertia, twist_body: &Twist, accel_body: &Twist) -> Wrench {
    let (m, c) = (inertia.mass_kg, inertia.com_m);
    let i_o = inertia.about_origin();
    let (v, w) = (twist_body.linear, twist_body.angular);
    let (dv, dw) = (accel_body.linear, accel_body.angular);
    let a_origin = dv + w.cross(&v);
    let force_n = m * (a_origin + dw.cross(&c) + w.cross(&w.cross(&c)));
    let moment_nm = i_o * dw + w.cross(&(i_o * w)) + m * c.cross(&a_origin);
    Wrench { force_n, moment_nm }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trapezoid(duration_s: f64) -> Timing {
        Timing { duration_s, profile: Profile::Trapezoid { accel_fraction: ACCEL_FRACTION } }
    }

    #[test]
    fn a_trapezoid_accelerates_cruises_and_decelerates_with_the_phase_that_begins_at_a_boundary() {
        // 1 rad in 1 s, a quarter accelerating: v_max = 1 / 0.75, a = v_max / 0.25
        let t = trapezoid(1.0);
        let (v_max, a) = (1.0 / 0.75, 1.0 / 0.75 / 0.25);
        let d_a = 0.5 * a * 0.25 * 0.25;
        let start = t.at(0.0, 1.0, Boundary::Begins);
        assert_eq!((start.t_s, start.s_dot, start.s_ddot), (0.0, 0.0, a));
        let cruise_start = t.at(d_a, 1.0, Boundary::Begins);
        assert!((cruise_start.t_s - 0.25).abs() < 1e-12 && cruise_start.s_ddot == 0.0);
        assert!((cruise_start.s_dot - v_max).abs() < 1e-12);
        let decel_start = t.at(1.0 - d_a, 1.0, Boundary::Begins);
        assert!((decel_start.t_s - 0.75).abs() < 1e-12 && decel_start.s_ddot == -a);
        let end = t.at(1.0, 1.0, Boundary::End);
        assert_eq!((end.t_s, end.s_dot, end.s_ddot), (1.0, 0.0, -a));
        let mid = t.at(0.5, 1.0, Boundary::Begins);
        assert!((mid.t_s - 0.5).abs() < 1e-12);
    }

    #[test]
    fn the_profile_in_time_is_the_inverse_of_the_profile_in_distance() {
        for timing in [
            trapezoid(0.25),
            Timing { duration_s: 0.7, profile: Profile::Trapezoid { accel_fraction: 0.4 } },
            Timing { duration_s: 1.3, profile: Profile::MinimumJerk },
        ] {
            for k in 0..20 {
                // off the phase boundaries, where the two sides name different phases
                let t = timing.duration_s * (f64::from(k) + 0.37) / 20.0;
                let (d, p) = timing.at_time(t, 2.0);
                let back = timing.at(d, 2.0, Boundary::Begins);
                assert!((back.t_s - t).abs() < 1e-7, "{timing:?} t = {t}: {back:?}");
                assert!((back.s_dot - p.s_dot).abs() < 1e-6 && (back.s_ddot - p.s_ddot).abs() < 1e-6, "{timing:?} {t}");
            }
            let (end, p) = timing.at_time(timing.duration_s, 2.0);
            assert!((end - 2.0).abs() < 1e-12 && p.s_dot.abs() < 1e-12, "{timing:?}");
        }
    }

    #[test]
    fn minimum_jerk_follows_its_polynomial() {
        let t = Timing { duration_s: 2.0, profile: Profile::MinimumJerk };
        for u in [0.1_f64, 0.3, 0.5, 0.8] {
            let s = 3.0 * (10.0 * u.powi(3) - 15.0 * u.powi(4) + 6.0 * u.powi(5));
            let p = t.at(s, 3.0, Boundary::Begins);
            assert!((p.t_s - 2.0 * u).abs() < 1e-9, "{u}");
            let s_dot = 3.0 * (30.0 * u * u - 60.0 * u.powi(3) + 30.0 * u.powi(4)) / 2.0;
            let s_ddot = 3.0 * (60.0 * u - 180.0 * u * u + 120.0 * u.powi(3)) / 4.0;
            assert!((p.s_dot - s_dot).abs() < 1e-8 && (p.s_ddot - s_ddot).abs() < 1e-8, "{u}");
        }
    }

    #[test]
    fn the_inertial_wrench_of_a_box_on_a_line_is_m_a_and_of_a_turning_door_i_alpha() {
        let box_ = Inertia { mass_kg: 2.0, com_m: Vector3::zeros(), inertia_com_kgm2: Matrix3::identity() * 0.1 };
        let w = inertial_wrench(
            &box_,
            &Twist::new(Vector3::x() * 3.0, Vector3::zeros()),
            &Twist::new(Vector3::x() * 1.5, Vector3::zeros()),
        );
        assert!((w.force_n - Vector3::x() * 3.0).norm() < 1e-12 && w.moment_nm.norm() < 1e-12);
        // a rod of mass m, com at (L/2, 0, 0), turning about z through the origin of {b}
        let (m, l) = (0.3, 0.2);
        let rod = Inertia {
            mass_kg: m,
            com_m: Vector3::new(l / 2.0, 0.0, 0.0),
            inertia_com_kgm2: Matrix3::from_diagonal(&Vector3::new(0.0, m * l * l / 12.0, m * l * l / 12.0)),
        };
        let (omega, alpha) = (2.0, 5.0);
        let w = inertial_wrench(
            &rod,
            &Twist::new(Vector3::zeros(), Vector3::z() * omega),
            &Twist::new(Vector3::zeros(), Vector3::z() * alpha),
        );
        let i_z = m * l * l / 3.0;
        assert!((w.moment_nm.z - i_z * alpha).abs() < 1e-12, "{}", w.moment_nm);
        // the centripetal force m omega^2 (L/2) towards the axis, the tangential m alpha L/2
        assert!((w.force_n - Vector3::new(-m * omega * omega * l / 2.0, m * alpha * l / 2.0, 0.0)).norm() < 1e-12);
    }
}
