//! The motion discretised into poses: each segment is a constant screw motion
//! in the world, `world_from_body(s) = exp([S] s) world_from_body(start of segment)`.
//! The pose list starts at the motion's start; each segment adds `steps` poses
//! (its start is the previous segment's last pose, not repeated).

use grasp_metric::{Pitch, Screw, Twist};
use nalgebra::Isometry3;

use crate::timing::{unit_twist_world, Boundary, PoseTiming};

/// One constant screw motion of the object in the world.
#[derive(Clone, Copy, Debug)]
pub struct Segment {
    /// The twist axis in the world; `Pitch::Infinite` is a pure translation.
    pub twist: Screw,
    /// Rad (rotations, screws) or m (translations).
    pub magnitude: f64,
    /// Number of steps (poses after the segment's start).
    pub steps: usize,
    /// A timed segment's duration and profile (docs/timed-motions.md); `None`:
    /// quasi-static.
    pub timing: Option<crate::timing::Timing>,
    /// Wrench pitch of the default task screw of a general screw motion.
    pub wrench_pitch: Option<Pitch>,
}

impl Segment {
    /// How much of the segment's motion is a translation along the unit
    /// `axis`, signed (`+1` along, `-1` against, `0` for a rotation or a
    /// translation across it): the direction a slide's Coulomb friction
    /// opposes, for the metric and the simulation alike.
    #[must_use]
    pub fn translation_along(&self, axis: &nalgebra::Unit<nalgebra::Vector3<f64>>) -> f64 {
        match self.twist.pitch {
            Pitch::Infinite => self.twist.direction.dot(axis) * self.magnitude.signum(),
            Pitch::Finite(_) => 0.0,
        }
    }

    /// How much of the segment's motion is a rotation about the unit `axis`,
    /// signed (`+1` right-handed about it, `-1` against, `0` for a translation
    /// or a rotation about another direction): the direction a hinge's Coulomb
    /// friction opposes, for the metric and the simulation alike.
    #[must_use]
    pub fn rotation_about(&self, axis: &nalgebra::Unit<nalgebra::Vector3<f64>>) -> f64 {
        match self.twist.pitch {
            Pitch::Finite(_) => self.twist.direction.dot(axis) * self.magnitude.signum(),
            Pitch::Infinite => 0.0,
        }
    }

    /// The segment's step between two poses along the task coordinate of
    /// `task` (rad for a pure moment on a rotation, m for a force on a
    /// translation), where the two agree; `None` where they do not. A bracket
    /// run that moves further leaves the pose (docs/simulation.md#the-loads).
    #[must_use]
    pub fn step_along(&self, task: &Screw) -> Option<f64> {
        let step = (self.magnitude / self.steps.max(1) as f64).abs();
        match (task.pitch, self.twist.pitch) {
            (Pitch::Infinite, Pitch::Finite(_)) | (Pitch::Finite(_), Pitch::Infinite) => Some(step),
            _ => None,
        }
    }
}

/// One pose of the motion.
#[derive(Clone, Copy, Debug)]
pub struct MotionPose {
    /// Index along the whole motion, from 0.
    pub index: usize,
    /// Cumulative motion coordinate, rad (rotations, screws) or m (translations).
    pub s: f64,
    /// The segment this pose belongs to (the first pose belongs to segment 0).
    pub segment: usize,
    /// The object's pose.
    pub world_from_body: Isometry3<f64>,
    /// With a timed motion (docs/timed-motions.md): `t`, `s'`, `s''`, the body
    /// twist and its derivative; `None` for a quasi-static motion.
    pub timing: Option<PoseTiming>,
}

/// Every pose of the motion, with its timing when the motion is timed.
#[must_use]
pub fn poses(segments: &[Segment], world_from_body_start: &Isometry3<f64>) -> Vec<MotionPose> {
    let mut out =
        vec![MotionPose { index: 0, s: 0.0, segment: 0, world_from_body: *world_from_body_start, timing: None }];
    let mut start = *world_from_body_start;
    let mut s0 = 0.0;
    for (k, seg) in segments.iter().enumerate() {
        for step in 1..=seg.steps {
            let ds = seg.magnitude * step as f64 / seg.steps as f64;
            let world_from_body = seg.twist.displacement(ds) * start;
            out.push(MotionPose { index: out.len(), s: s0 + ds.abs(), segment: k, world_from_body, timing: None });
        }
        start = seg.twist.displacement(seg.magnitude) * start;
        s0 += seg.magnitude.abs();
    }
    if segments.iter().all(|g| g.timing.is_some()) {
        let last = out.len() - 1;
        let mut t0 = 0.0;
        let mut k_pose = 0;
        for seg in segments {
            let Some(timing) = seg.timing else { break };
            let total = seg.magnitude.abs();
            // a segment's start pose is the previous one's end: the phase
            // that begins there is this segment's, so it overwrites that pose
            for j in 0..=seg.steps {
                let pose = &mut out[k_pose + j];
                let boundary = if k_pose + j == last { Boundary::End } else { Boundary::Begins };
                let p = timing.at(total * j as f64 / seg.steps as f64, total, boundary);
                let xi_b =
                    unit_twist_world(&seg.twist, seg.magnitude.signum()).transformed(&pose.world_from_body.inverse());
                pose.timing = Some(PoseTiming {
                    t_s: t0 + p.t_s,
                    s_dot: p.s_dot,
                    s_ddot: p.s_ddot,
                    twist_body: scaled(&xi_b, p.s_dot),
                    accel_body: scaled(&xi_b, p.s_ddot),
                });
            }
            k_pose += seg.steps;
            t0 += timing.duration_s;
        }
    }
    out
}

fn scaled(t: &Twist, k: f64) -> Twist {
    Twist::new(t.linear * k, t.angular * k)
}
