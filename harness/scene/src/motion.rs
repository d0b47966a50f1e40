//! The motion discretised into poses: each segment is a constant screw motion
//! in the world, `world_from_body(s) = exp([S] s) world_from_body(start of segment)`.
//! The pose list starts at the motion's start; each segment adds `steps` poses
//! (its start is the previous segment's last pose, not repeated).

use nalgebra::Isometry3;

use crate::model::Segment;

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
}

/// Every pose of the motion.
#[must_use]
pub fn poses(segments: &[Segment], world_from_body_start: &Isometry3<f64>) -> Vec<MotionPose> {
    let mut out = vec![MotionPose { index: 0, s: 0.0, segment: 0, world_from_body: *world_from_body_start }];
    let mut start = *world_from_body_start;
    let mut s0 = 0.0;
    for (k, seg) in segments.iter().enumerate() {
        for step in 1..=seg.steps {
            let ds = seg.magnitude * step as f64 / seg.steps as f64;
            let world_from_body = seg.twist.displacement(ds) * start;
            out.push(MotionPose { index: out.len(), s: s0 + ds.abs(), segment: k, world_from_body });
        }
        start = seg.twist.displacement(seg.magnitude) * start;
        s0 += seg.magnitude.abs();
    }
    out
}
