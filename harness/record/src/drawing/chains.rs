//! The manipulators of a pose as drawn: each finger's chain as a polyline
//! through its joints to the fingertip, the joints labelled with their
//! torques at the optimum and the limit they reach.

use super::labels::{fmt3, place_labels, LabelItem, LabelView, TASK_LABEL_CHARS};
use super::scale::{Bounds, CaseScale};
use super::task::task_drawing;
use super::vector::{add, scale, sub, unit};
use crate::model::PoseRecord;

/// One joint of a drawn chain.
#[derive(Clone, Debug, PartialEq)]
pub struct JointMark {
    /// Its point, world, m.
    pub at_m: [f64; 3],
    /// Where its label goes, world, m: [`JOINT_LABEL_FRACTION`] of the object's size (or of the
    /// joints' extent, if larger) from the joint, away from the middle of the pose's joints (two
    /// fingers' joints part sideways).
    pub label_at_m: [f64; 3],
    /// `shoulder -6.00 N·m (min)`: the name, at the optimum its torque (N for a prismatic
    /// joint) and the limit it reaches.
    pub label: String,
    /// The torque limit it reaches (`min` or `max`).
    pub binding: Option<String>,
}

/// A finger's chain at a pose, world: links as a polyline from the first joint through every
/// joint to the fingertip, the joints as points.
#[derive(Clone, Debug, PartialEq)]
pub struct ChainDrawing {
    /// The finger.
    pub finger: String,
    /// The polyline: every joint's point, then the fingertip, m.
    pub links_m: Vec<[f64; 3]>,
    /// The joints.
    pub joints: Vec<JointMark>,
    /// The fingertip, m.
    pub fingertip_m: [f64; 3],
    /// `c1` (and `out of reach by 7.50 mm` when the pose is unreachable).
    pub fingertip_label: String,
    /// The pose is out of the chain's reach.
    pub unreachable: bool,
}

/// A joint's label sits this many object sizes from the joint.
pub const JOINT_LABEL_FRACTION: f64 = 0.2;

/// The chains of a pose as drawn ([`crate::ChainRecord`]).
#[must_use]
pub fn chain_drawings(pose: &PoseRecord, scale: &CaseScale) -> Vec<ChainDrawing> {
    chain_drawings_seen_from(pose, scale, None)
}

/// [`chain_drawings`], with the joints' labels then moved apart as `view` (world) sees them,
/// and clear of the task's label ([`place_labels`]).
#[must_use]
pub fn chain_drawings_seen_from(pose: &PoseRecord, scale: &CaseScale, view: Option<&LabelView>) -> Vec<ChainDrawing> {
    let mut out = chain_drawings_at(pose, scale);
    let Some(view) = view else { return out };
    let task = pose.world_from_body.transform_point(task_drawing(pose, "", scale).label_at_m);
    let items: Vec<LabelItem> = out
        .iter()
        .flat_map(|c| &c.joints)
        .map(|j| LabelItem {
            tail_m: j.label_at_m,
            // moved on away from its joint
            vector_m: sub(j.at_m, j.label_at_m),
            fallback: [0.0, 0.0, 1.0],
            chars: j.label.chars().count(),
        })
        .collect();
    let placed = place_labels(&items, scale.size_m, Some(view), &[(task, TASK_LABEL_CHARS)]);
    for (j, at) in out.iter_mut().flat_map(|c| c.joints.iter_mut()).zip(placed) {
        j.label_at_m = at;
    }
    out
}

fn chain_drawings_at(pose: &PoseRecord, scale: &CaseScale) -> Vec<ChainDrawing> {
    // away from the middle of every joint of the pose (two fingers' joints part sideways)
    let joints: Vec<[f64; 3]> = pose.chains.iter().flat_map(|c| c.joint_points_world_m.iter().copied()).collect();
    let centre = if joints.is_empty() {
        pose.world_from_body.transform_point(scale.object.center())
    } else {
        self::scale(joints.iter().fold([0.0; 3], |a, p| add(a, *p)), 1.0 / joints.len() as f64)
    };
    // the offset grows with the arms: a hand's joints around a small object part visibly
    let reach = Bounds::of_points(joints.iter().copied()).map_or(0.0, |b| b.size());
    let offset = JOINT_LABEL_FRACTION * scale.size_m.max(reach);
    let away = |p: [f64; 3]| add(p, self::scale(unit(sub(p, centre)).unwrap_or([0.0, 0.0, 1.0]), offset));
    pose.chains
        .iter()
        .map(|c| {
            let torques = pose.solution.joint_torques.iter().find(|t| t.finger == c.finger);
            let joints = c
                .joint_points_world_m
                .iter()
                .enumerate()
                .map(|(j, at)| {
                    let name = c.joints.get(j).cloned().unwrap_or_else(|| format!("joint {j}"));
                    let unit = if c.prismatic.get(j).copied().unwrap_or(false) { "N" } else { "N·m" };
                    let binding = c.binding.get(j).cloned().flatten();
                    let label = match torques.and_then(|t| t.torque_nm.get(j)) {
                        Some(tau) => match &binding {
                            Some(b) => format!("{name} {} {unit} ({b})", fmt3(*tau)),
                            None => format!("{name} {} {unit}", fmt3(*tau)),
                        },
                        None => name,
                    };
                    JointMark { at_m: *at, label_at_m: away(*at), label, binding }
                })
                .collect();
            let mut links_m = c.joint_points_world_m.clone();
            links_m.push(c.fingertip_world_m);
            let fingertip_label = match c.unreachable_residual_m {
                Some(r) => format!("{} out of reach by {} mm", c.finger, fmt3(1e3 * r)),
                None => c.finger.clone(),
            };
            ChainDrawing {
                finger: c.finger.clone(),
                links_m,
                joints,
                fingertip_m: c.fingertip_world_m,
                fingertip_label,
                unreachable: c.unreachable_residual_m.is_some(),
            }
        })
        .collect()
}
