//! What constrains a pose's motion along the task ([`Constraint`]): a
//! joint, a pivot edge of sticking contacts, contacts the metric slides, or
//! nothing; and the motion the task means (`constraint_of`, which
//! `measure.rs` calls at the start of every run).

use nalgebra::{Isometry3, Point3, Vector3};
use schemars::JsonSchema;
use serde::Serialize;

use crate::support::{EnvironmentContact, ExpectedMode, Support};
use crate::twist::{normalise_to_unit_power, SpatialTwist, TaskScrew};

/// What constrains the motion along the task.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Constraint {
    /// A hinge leaves one rotation.
    Hinge,
    /// A slide leaves one translation.
    Slide,
    /// A screw joint leaves one screw motion (a turn with its advance).
    Screw,
    /// A weld leaves nothing.
    Weld,
    /// The sticking contacts lie on the axis of the task motion (a pivot edge).
    StickingAxis,
    /// The task motion moves sticking contacts along the surface: they must
    /// slide, which the metric's cone model does not describe.
    SlidingContacts,
    /// The contacts the metric treats as sliding slide along the task motion
    /// (contact modes from the motion, docs/contact-modes.md), any sticking ones stay put.
    SlidingAsModelled,
    /// Nothing constrains the motion to the task screw (no acceleration check).
    Free,
}

impl Constraint {
    /// Whether the supports leave exactly the task motion, so that the
    /// acceleration along it is predicted (`hinge`, `slide`, `sticking_axis`).
    #[must_use]
    pub fn constrains_the_motion(self) -> bool {
        matches!(
            self,
            Constraint::Hinge
                | Constraint::Slide
                | Constraint::Screw
                | Constraint::StickingAxis
                | Constraint::SlidingAsModelled
        )
    }
}

/// The motion the task means and what constrains it.
pub(crate) fn constraint_of(
    task: &TaskScrew,
    supports: &[Support],
    sticking: &[EnvironmentContact],
    world_from_body: &Isometry3<f64>,
    motion: Option<SpatialTwist>,
) -> (Constraint, Option<SpatialTwist>) {
    if let Some((joint, twist)) = supports.iter().find_map(|s| s.joint_motion().map(|(t, _)| (s, t))) {
        let kind = match joint {
            Support::Hinge { .. } => Constraint::Hinge,
            Support::Slide { .. } => Constraint::Slide,
            Support::Screw { .. } => Constraint::Screw,
            _ => Constraint::Weld,
        };
        return (kind, twist.and_then(|t| normalise_to_unit_power(task, t)));
    }
    let holding: Vec<&EnvironmentContact> = sticking.iter().filter(|c| c.holds()).collect();
    let slides = sticking.iter().any(|c| matches!(c.mode, ExpectedMode::Sliding { .. }));
    let points: Vec<Vector3<f64>> =
        holding.iter().map(|c| (world_from_body * Point3::from(c.body_point_m)).coords).collect();
    let motion = motion.and_then(|m| normalise_to_unit_power(task, m)).or_else(|| {
        edge_of(&points)
            .filter(|(_, dir)| task.pitch_m.is_none() && dir.cross(&task.direction).norm() < 1e-9)
            .and_then(|(p, dir)| normalise_to_unit_power(task, SpatialTwist::rotation_about(dir, p)))
            .or_else(|| task.default_motion())
    });
    let Some(m) = motion else {
        return (Constraint::Free, None);
    };
    if points.is_empty() {
        return (if slides { Constraint::SlidingAsModelled } else { Constraint::Free }, Some(m));
    }
    let scale = m.angular.norm() + m.linear.norm();
    let all_fixed = points.iter().all(|p| m.velocity_at(p).norm() <= 1e-9 * scale.max(1e-12) * (1.0 + p.norm()));
    (if all_fixed { Constraint::StickingAxis } else { Constraint::SlidingContacts }, Some(m))
}

/// The line through the points when there are at least two and they are collinear.
fn edge_of(points: &[Vector3<f64>]) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let first = *points.first()?;
    let far = points.iter().map(|p| p - first).max_by(|a, b| a.norm().total_cmp(&b.norm()))?;
    if far.norm() < 1e-9 {
        return None;
    }
    let dir = far.normalize();
    points.iter().all(|p| (p - first).cross(&dir).norm() < 1e-9).then_some((first, dir))
}
