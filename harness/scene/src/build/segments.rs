//! The `[[motion]]` segments: each a constant screw motion of the object
//! (axis, point, pitch, magnitude or angle, steps), optionally timed
//! (duration and profile, docs/timed-motions.md), and the poses they give checked
//! against the limits.

use grasp_metric::{Pitch, Screw};
use nalgebra::{Isometry3, Vector3};

use crate::error::{field_err, FieldError};
use crate::file::SegmentFile;
use crate::limits::{MAX_COORDINATE_M, MAX_DURATION_S, MAX_POSES, MAX_STEPS_PER_SEGMENT};
use crate::motion::{poses, Segment};
use crate::resolve::{show, Resolver};
use crate::timing::{Profile, Timing, ACCEL_FRACTION};

/// Every segment (all timed or none). No segment is a static hold: one
/// pose, the start.
pub(super) fn build_segments(r: &Resolver, file: &[SegmentFile]) -> Result<Vec<Segment>, FieldError> {
    let mut segments = Vec::new();
    for (i, m) in file.iter().enumerate() {
        let at = format!("motion[{i}]");
        let segment = build_segment(r, m, &at)?;
        if i > 0 && segment.timing.is_some() != segments.iter().all(|g: &Segment| g.timing.is_some()) {
            return field_err(
                format!("{at}.duration_s"),
                "either every [[motion]] segment is timed (duration_s) or none is",
            );
        }
        segments.push(segment);
    }
    Ok(segments)
}

/// One segment.
fn build_segment(r: &Resolver, m: &SegmentFile, at: &str) -> Result<Segment, FieldError> {
    let axis = r.direction(&m.axis, &format!("{at}.axis"))?;
    let point = r.point_or(&m.point, &format!("{at}.point"), Vector3::zeros())?;
    let pitch = match &m.pitch {
        None => Some(0.0),
        Some(p) => r.pitch(p, &format!("{at}.pitch"))?,
    };
    let magnitude = match (&m.magnitude, &m.angle_deg) {
        (Some(v), None) => r.num(v, &format!("{at}.magnitude"))?,
        (None, Some(v)) if pitch.is_some() => r.num(v, &format!("{at}.angle_deg"))?.to_radians(),
        (None, Some(_)) => {
            return field_err(format!("{at}.angle_deg"), "a translation (pitch = \"inf\") takes `magnitude` in m")
        }
        (None, None) => return field_err(at, "needs `magnitude` (rad, or m for a translation) or `angle_deg`"),
        (Some(_), Some(_)) => return field_err(format!("{at}.angle_deg"), "give `magnitude` or `angle_deg`, not both"),
    };
    if m.steps == 0 || m.steps > MAX_STEPS_PER_SEGMENT {
        return field_err(format!("{at}.steps"), format!("must be from 1 to {MAX_STEPS_PER_SEGMENT}, got {}", m.steps));
    }
    if magnitude == 0.0 {
        let field = if m.angle_deg.is_some() { "angle_deg" } else { "magnitude" };
        return field_err(
            format!("{at}.{field}"),
            "the segment does not move (0): an empty motion has no poses to evaluate",
        );
    }
    let wrench_pitch = m.wrench_pitch.as_ref().map(|p| r.pitch(p, &format!("{at}.wrench_pitch"))).transpose()?;
    let twist = Screw::new(axis.into_inner(), point, pitch.map_or(Pitch::Infinite, Pitch::Finite))
        .expect("a unit axis is a screw direction");
    let timing = build_timing(r, m, at)?;
    Ok(Segment {
        timing,
        twist,
        magnitude,
        steps: m.steps,
        wrench_pitch: wrench_pitch.map(|p| p.map_or(Pitch::Infinite, Pitch::Finite)),
    })
}

/// A segment's `duration_s`, `profile` and `accel_fraction`; `None`: quasi-static.
fn build_timing(r: &Resolver, m: &SegmentFile, at: &str) -> Result<Option<Timing>, FieldError> {
    Ok(match (&m.duration_s, m.profile.as_deref(), &m.accel_fraction) {
        (None, None, None) => None,
        (None, _, _) => {
            let field = if m.profile.is_some() { "profile" } else { "accel_fraction" };
            return field_err(format!("{at}.{field}"), "needs `duration_s` (a timed segment, docs/timed-motions.md)");
        }
        (Some(d), profile, fraction) => {
            let duration_s = r.positive(d, &format!("{at}.duration_s"))?;
            if duration_s > MAX_DURATION_S {
                return field_err(
                    format!("{at}.duration_s"),
                    format!("must be at most {:e} s, got {}", MAX_DURATION_S, show(duration_s)),
                );
            }
            let profile = match (profile.unwrap_or("trapezoid"), fraction) {
                ("trapezoid", f) => {
                    let accel_fraction = match f {
                        None => ACCEL_FRACTION,
                        Some(f) => {
                            let v = r.num(f, &format!("{at}.accel_fraction"))?;
                            if !(v > 0.0 && v <= 0.5) {
                                return field_err(
                                    format!("{at}.accel_fraction"),
                                    format!("must be in (0, 0.5], got {v}"),
                                );
                            }
                            v
                        }
                    };
                    Profile::Trapezoid { accel_fraction }
                }
                ("minimum_jerk", None) => Profile::MinimumJerk,
                ("minimum_jerk", Some(_)) => {
                    return field_err(format!("{at}.accel_fraction"), "only a trapezoid has an accel_fraction")
                }
                (other, _) => {
                    return field_err(
                        format!("{at}.profile"),
                        format!("unknown profile {other:?}; valid: \"trapezoid\", \"minimum_jerk\""),
                    )
                }
            };
            Some(Timing { duration_s, profile })
        }
    })
}

/// The number of poses and how far they move the object, within the limits.
pub(super) fn check_poses(segments: &[Segment], world_from_body_start: &Isometry3<f64>) -> Result<(), FieldError> {
    let n_poses = 1 + segments.iter().map(|g| g.steps).sum::<usize>();
    if n_poses > MAX_POSES {
        return field_err("motion", format!("{n_poses} poses along the motion; at most {MAX_POSES}: use fewer steps"));
    }
    for p in poses(segments, world_from_body_start) {
        let far = p.world_from_body.translation.vector.amax();
        if !(far <= MAX_COORDINATE_M && p.world_from_body.rotation.coords.iter().all(|v| v.is_finite())) {
            return field_err(
                format!("motion[{}]", p.segment),
                format!(
                    "moves the object {} m from the world origin (pose {}); at most {MAX_COORDINATE_M} m",
                    show(far),
                    p.index
                ),
            );
        }
    }
    Ok(())
}
