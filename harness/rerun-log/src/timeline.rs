//! The timelines: `pose`, the motion coordinate (`s_mdeg` or `s_um`) and `sim_time`.

use grasp_record::RunRecord;
use rerun::RecordingStream;

/// The motion-coordinate timeline (Rerun 0.36 timelines are integers or times, and a time-series
/// view's x axis is the active timeline): a sequence in millidegrees where every step of the
/// motion turns the object, else in micrometres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionAxis {
    /// The timeline's name: [`S_MDEG`] or [`S_UM`].
    pub timeline: &'static str,
    /// Timeline units per unit of `s` (rad or m).
    pub per_unit: f64,
}

/// Playback speed on the motion-coordinate timeline (a sequence plays one unit per frame at the
/// blueprint's frame rate, which is set so that this many poses pass per second).
pub const POSES_PER_SECOND: f64 = 10.0;

/// The motion-coordinate timeline of a turning motion: `s` in millidegrees.
pub const S_MDEG: &str = "s_mdeg";

/// The motion-coordinate timeline of a motion that translates: `s` in micrometres.
pub const S_UM: &str = "s_um";

impl MotionAxis {
    /// The run's motion coordinate, from its first case's poses: an angle when every step
    /// between two poses rotates the object (as `harness run` prints degrees when every
    /// motion segment turns).
    #[must_use]
    pub fn of(record: &RunRecord) -> MotionAxis {
        let poses = record.cases.first().map_or(&[][..], |c| &c.poses[..]);
        let turns = poses.len() >= 2
            && poses.windows(2).all(|w| {
                let (a, b) = (w[0].world_from_body.to_isometry(), w[1].world_from_body.to_isometry());
                (a.rotation.inverse() * b.rotation).angle() > 1e-9
            });
        if turns {
            MotionAxis { timeline: S_MDEG, per_unit: 1000.0 * 180.0 / std::f64::consts::PI }
        } else {
            MotionAxis { timeline: S_UM, per_unit: 1e6 }
        }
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
