//! The timelines: `pose`, the motion coordinate (`s_deg` ... `s_mdeg` or `s_mm` ... `s_um`) and `sim_time`.

use grasp_record::RunRecord;
use rerun::RecordingStream;

/// The motion-coordinate timeline (Rerun 0.36 timelines are integers or times, and a time-series
/// view's x axis is the active timeline): a sequence in degrees where every step of the motion
/// turns the object, else in millimetres, in the coarsest decimal unit that puts every pose on
/// a whole number (`s_deg` for the 1 and 3 deg steps of the shipped rotations, down to
/// millidegrees or micrometres), so that the plot's ticks read as the motion does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionAxis {
    /// The timeline's name: one of [`TURN_TIMELINES`] or [`SLIDE_TIMELINES`].
    pub timeline: &'static str,
    /// Timeline units per unit of `s` (rad or m).
    pub per_unit: f64,
    /// The unit of one timeline step, for the plot's title: `deg`, `0.01 deg`, `mm`, `um`, ...
    pub unit: &'static str,
}

/// Playback speed on the motion-coordinate timeline (a sequence plays one unit per frame at the
/// blueprint's frame rate, which is set so that this many poses pass per second).
pub const POSES_PER_SECOND: f64 = 10.0;

/// The motion-coordinate timelines of a turning motion, coarsest first: (name, unit, units per degree).
pub const TURN_TIMELINES: [(&str, &str, f64); 4] =
    [("s_deg", "deg", 1.0), ("s_ddeg", "0.1 deg", 10.0), ("s_cdeg", "0.01 deg", 100.0), (S_MDEG, "0.001 deg", 1000.0)];

/// The motion-coordinate timelines of a motion that translates, coarsest first: (name, unit, units per millimetre).
pub const SLIDE_TIMELINES: [(&str, &str, f64); 4] =
    [("s_mm", "mm", 1.0), ("s_dmm", "0.1 mm", 10.0), ("s_cmm", "0.01 mm", 100.0), (S_UM, "um", 1000.0)];

/// The finest motion-coordinate timeline of a turning motion: `s` in millidegrees.
pub const S_MDEG: &str = "s_mdeg";

/// The finest motion-coordinate timeline of a motion that translates: `s` in micrometres.
pub const S_UM: &str = "s_um";

impl MotionAxis {
    /// The run's motion coordinate, from its first case's poses: an angle when every step
    /// between two poses rotates the object (as `harness run` prints degrees when every
    /// motion segment turns), in the coarsest unit of [`TURN_TIMELINES`] or
    /// [`SLIDE_TIMELINES`] that puts every pose of every case on a whole number (within 1e-6
    /// of one) with no two poses of a case on the same one; else the finest.
    #[must_use]
    pub fn of(record: &RunRecord) -> MotionAxis {
        let poses = record.cases.first().map_or(&[][..], |c| &c.poses[..]);
        let turns = poses.len() >= 2
            && poses.windows(2).all(|w| {
                let (a, b) = (w[0].world_from_body.to_isometry(), w[1].world_from_body.to_isometry());
                (a.rotation.inverse() * b.rotation).angle() > 1e-9
            });
        let (units, per_base) =
            if turns { (&TURN_TIMELINES, 180.0 / std::f64::consts::PI) } else { (&SLIDE_TIMELINES, 1e3) };
        let fits = |per_unit: f64| {
            record.cases.iter().all(|c| {
                let on_grid = c.poses.iter().all(|p| {
                    let x = p.s * per_unit;
                    (x - x.round()).abs() <= 1e-6
                });
                on_grid && c.poses.windows(2).all(|w| (w[0].s * per_unit).round() != (w[1].s * per_unit).round())
            })
        };
        let pick = units.iter().find(|(_, _, k)| fits(k * per_base)).unwrap_or(&units[units.len() - 1]);
        MotionAxis { timeline: pick.0, per_unit: pick.2 * per_base, unit: pick.1 }
    }

    /// The mean step between two poses of the first case, in timeline units (at least 1).
    #[must_use]
    pub fn units_per_pose(&self, record: &RunRecord) -> f64 {
        let poses = record.cases.first().map_or(&[][..], |c| &c.poses[..]);
        match (poses.first(), poses.last()) {
            (Some(a), Some(b)) if poses.len() >= 2 => {
                ((self.at(b.s) - self.at(a.s)).abs() as f64 / (poses.len() - 1) as f64).max(1.0)
            }
            _ => 1.0,
        }
    }

    /// `s` on the timeline.
    #[must_use]
    pub fn at(&self, s: f64) -> i64 {
        (s * self.per_unit).round() as i64
    }
}

/// Sets the pose timelines (`pose` and the motion coordinate) to `pose`.
pub(crate) fn set_pose_time(rec: &RecordingStream, axis: &MotionAxis, pose: &grasp_record::PoseRecord) {
    rec.set_time_sequence("pose", pose.index as i64);
    rec.set_time_sequence(axis.timeline, axis.at(pose.s));
}

/// The timeline of a timed motion's poses: the time along the profile (docs/timed-motions.md).
pub(crate) const PROFILE_TIMELINE: &str = "profile_time";
