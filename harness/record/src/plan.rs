//! The placement map of `harness plan` (docs/plan.md) as an MCAP log:
//! `map.mcap` with `/plan/map` (`foxglove.SceneUpdate` in the frame
//! `object`, the object's `{b}` at the start of the motion: the object's
//! shapes as entity `plan/object`; per task an entity `plan/<task>` with
//! every candidate's fingertips as spheres coloured by `eta*` on the colour
//! map of `map.png` ([`viridis`]; grey where the candidate has none), its
//! best placements as larger red-ringed spheres with an arrow along the
//! approach and a label `#1 s12: eta* = 3.45 N·m` at its tail, and the colour scale's
//! ends labelled) and `/plan/ranking` (`grasp.PlanMap`: the same data,
//! typed: the candidates' points and `eta*`, per task the scale and the
//! best). The Rerun recording (`map.rrd`) draws the same [`PlanMap`].

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use mcap::records::MessageHeader;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::drawing::{fmt3, shapes_bounds};
use crate::foxglove::{
    Color, Duration, Pose, Quaternion, SceneEntity, SceneUpdate, SpherePrimitive, TextPrimitive, Time, Vector3,
};
use crate::json_mcap::{schema, write_json_mcap};
use crate::{RecordError, ShapeRecord};

/// File name of the placement map's log in `OUT/<scenario>/plan/`.
pub const PLAN_MCAP_FILE_NAME: &str = "map.mcap";
/// The scene topic of `map.mcap`.
pub const PLAN_SCENE_TOPIC: &str = "/plan/map";
/// The ranking topic of `map.mcap`.
pub const PLAN_RANKING_TOPIC: &str = "/plan/ranking";

/// The placement map: every candidate's fingertips with its `eta*` per task,
/// and the best per task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PlanMap {
    /// Scenario name.
    pub scenario: String,
    /// The variant planned (`x_c=0.2`; empty without swept parameters).
    pub variant: String,
    /// The object's shapes in `{b}`.
    pub shapes: Vec<ShapeRecord>,
    /// Per task, in the scenario's order.
    pub tasks: Vec<PlanMapTask>,
    /// The candidates, in file order.
    pub candidates: Vec<PlanMapCandidate>,
}

/// One task of the map.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PlanMapTask {
    /// Its name.
    pub name: String,
    /// The unit of its `eta*` (`N`, `N·m`).
    pub unit: String,
    /// The colour scale: the smallest and the largest `eta*` of the candidates (`None`: none has one).
    pub eta_range: Option<(f64, f64)>,
    /// The best, best first.
    pub best: Vec<PlanMapBest>,
}

/// One of the best placements of a task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PlanMapBest {
    /// 1 for the best.
    pub rank: usize,
    /// The candidate's id.
    pub id: String,
    /// Its `eta*`.
    pub eta: f64,
    /// The fingertips the candidate moved: contact points in `{b}`, m.
    pub contacts_m: Vec<[f64; 3]>,
    /// Their approach directions (into the object), `{b}`.
    pub approaches: Vec<[f64; 3]>,
}

/// One candidate of the map.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PlanMapCandidate {
    /// Its id.
    pub id: String,
    /// The fingertips it moved, `{b}`, m: the contact points found, or where
    /// the candidate asked for them when its placement failed (off the surface).
    pub points_m: Vec<[f64; 3]>,
    /// Per task: `eta*` (`None`: infeasible, off the surface, not solved).
    pub etas: Vec<Option<f64>>,
}

/// Viridis at `u` in [0, 1] (eight stops, linear between them): `map.png`'s colour map.
#[must_use]
pub fn viridis(u: f64) -> [u8; 3] {
    const STOPS: [[u8; 3]; 8] = [
        [68, 1, 84],
        [70, 50, 127],
        [54, 92, 141],
        [39, 127, 142],
        [31, 161, 135],
        [74, 194, 109],
        [159, 218, 58],
        [253, 231, 37],
    ];
    let u = if u.is_finite() { u.clamp(0.0, 1.0) } else { 0.0 };
    let x = u * (STOPS.len() - 1) as f64;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as f64;
    let lerp = |a: u8, b: u8| (f64::from(a) + (f64::from(b) - f64::from(a)) * f).round() as u8;
    std::array::from_fn(|k| lerp(STOPS[i][k], STOPS[i + 1][k]))
}

/// The colour of a candidate without an `eta*`.
pub const NO_ETA_RGB: [u8; 3] = [190, 190, 190];

impl PlanMapTask {
    /// The colour of `eta` on this task's scale (grey for `None`).
    #[must_use]
    pub fn rgb(&self, eta: Option<f64>) -> [u8; 3] {
        match (eta, self.eta_range) {
            (Some(e), Some((lo, hi))) => viridis(if hi > lo { (e - lo) / (hi - lo) } else { 0.5 }),
            _ => NO_ETA_RGB,
        }
    }
}

impl PlanMap {
    /// The object's size (the largest edge of its shapes' bounding box, with the candidates' points), m.
    #[must_use]
    pub fn size_m(&self) -> f64 {
        let mut b = shapes_bounds(&self.shapes);
        for p in self.candidates.iter().flat_map(|c| c.points_m.iter()) {
            b = Some(match b {
                Some(b) => crate::drawing::Bounds {
                    min: std::array::from_fn(|k| b.min[k].min(p[k])),
                    max: std::array::from_fn(|k| b.max[k].max(p[k])),
                },
                None => crate::drawing::Bounds { min: *p, max: *p },
            });
        }
        b.map_or(1.0, |b| (0..3).map(|k| b.max[k] - b.min[k]).fold(0.0, f64::max)).max(1e-3)
    }

    /// A fingertip point's radius on the map, m: a third of the typical distance from a point
    /// to its nearest neighbour (the sampling's spacing), between 0.2 % and 2 % of the object's size.
    #[must_use]
    pub fn point_radius_m(&self) -> f64 {
        let pts: Vec<[f64; 3]> = self.candidates.iter().flat_map(|c| c.points_m.iter().copied()).collect();
        let size = self.size_m();
        let (lo, hi) = (0.002 * size, 0.02 * size);
        if pts.len() < 2 {
            return hi;
        }
        // the nearest neighbours of at most 400 points spread over the list
        let step = (pts.len() / 400).max(1);
        let mut nn: Vec<f64> = (0..pts.len())
            .step_by(step)
            .map(|i| {
                pts.iter()
                    .enumerate()
                    .filter(|(j, q)| *j != i && **q != pts[i])
                    .map(|(_, q)| (0..3).map(|k| (q[k] - pts[i][k]).powi(2)).sum::<f64>())
                    .fold(f64::INFINITY, f64::min)
                    .sqrt()
            })
            .filter(|d| d.is_finite())
            .collect();
        if nn.is_empty() {
            return hi;
        }
        nn.sort_by(f64::total_cmp);
        (nn[nn.len() / 2] / 3.0).clamp(lo, hi)
    }

    /// Where the colour scale of task `t` is drawn: a row of points below the object along its
    /// longest axis, in `{b}` (the ends first: the smallest `eta*`, then the largest).
    #[must_use]
    pub fn colour_bar(&self, steps: usize) -> Vec<[f64; 3]> {
        let b = shapes_bounds(&self.shapes).unwrap_or(crate::drawing::Bounds { min: [0.0; 3], max: [0.0; 3] });
        let ext: [f64; 3] = std::array::from_fn(|k| b.max[k] - b.min[k]);
        let long = (0..3).max_by(|&i, &j| ext[i].total_cmp(&ext[j])).unwrap_or(0);
        // below the object: along the smallest of the other two axes' negative side
        let down = (0..3).filter(|&k| k != long).min_by(|&i, &j| ext[i].total_cmp(&ext[j])).unwrap_or(2);
        let side = (0..3).find(|&k| k != long && k != down).unwrap_or(1);
        let size = self.size_m();
        (0..steps.max(2))
            .map(|i| {
                let u = i as f64 / (steps.max(2) - 1) as f64;
                let mut p = [0.0; 3];
                p[long] = b.min[long] + u * ext[long];
                p[side] = 0.5 * (b.min[side] + b.max[side]);
                p[down] = b.min[down] - 0.25 * size;
                p
            })
            .collect()
    }
}

fn rgba(rgb: [u8; 3], a: f64) -> Color {
    Color { r: f64::from(rgb[0]) / 255.0, g: f64::from(rgb[1]) / 255.0, b: f64::from(rgb[2]) / 255.0, a }
}

fn at(p: [f64; 3]) -> Pose {
    Pose { position: Vector3::from(p), orientation: Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 } }
}

fn label(p: [f64; 3], text: String) -> TextPrimitive {
    TextPrimitive {
        pose: at(p),
        billboard: true,
        font_size: 14.0,
        scale_invariant: true,
        color: Color { r: 0.0, g: 0.0, b: 0.0, a: 1.0 },
        text,
    }
}

impl PlanMapTask {
    /// Which of the best are labelled in the 3D views: the best, and each next one whose first
    /// fingertip is farther than `apart_m` from every one labelled before it (ties sit side by
    /// side, and their labels would cover each other; the text lists them all).
    #[must_use]
    pub fn labelled(&self, apart_m: f64) -> Vec<bool> {
        let mut shown: Vec<[f64; 3]> = Vec::new();
        self.best
            .iter()
            .map(|b| match b.contacts_m.first() {
                Some(p)
                    if shown.iter().all(|q| (0..3).map(|k| (p[k] - q[k]).powi(2)).sum::<f64>().sqrt() > apart_m) =>
                {
                    shown.push(*p);
                    true
                }
                _ => false,
            })
            .collect()
    }
}

/// The label of a best placement: `#1 s12: eta* = 3.45 N·m`.
#[must_use]
pub fn best_label(b: &PlanMapBest, unit: &str) -> String {
    format!("#{} {}: eta* = {} {unit}", b.rank, b.id, fmt3(b.eta))
}

/// Labels of the best placements closer than this fraction of the object's size are not both shown.
pub const LABELS_APART: f64 = 0.15;

/// The map as a Foxglove scene update in the frame `object`.
#[must_use]
pub fn plan_scene(m: &PlanMap) -> SceneUpdate {
    let t = Time::from_ns(0);
    let forever = Duration { sec: 0, nsec: 0 };
    let mut object = SceneEntity::new(t, "object", "plan/object".into(), forever);
    let size = m.size_m();
    for s in &m.shapes {
        crate::scene::add_shape(&mut object, s, Color { r: 0.6, g: 0.6, b: 0.65, a: 0.35 }, size);
    }
    let mut entities = vec![object];
    let r = m.point_radius_m();
    let bar = m.colour_bar(32);
    for (t_index, task) in m.tasks.iter().enumerate() {
        let mut e = SceneEntity::new(t, "object", format!("plan/{}", task.name), forever);
        for c in &m.candidates {
            let colour = rgba(task.rgb(c.etas.get(t_index).copied().flatten()), 1.0);
            for p in &c.points_m {
                e.spheres.push(SpherePrimitive {
                    pose: at(*p),
                    size: Vector3 { x: 2.0 * r, y: 2.0 * r, z: 2.0 * r },
                    color: colour,
                });
            }
        }
        let labelled = task.labelled(LABELS_APART * size);
        for (b, show) in task.best.iter().zip(labelled) {
            let big = if b.rank == 1 { 3.0 * r } else { 2.0 * r };
            for (p, a) in b.contacts_m.iter().zip(&b.approaches) {
                e.spheres.push(SpherePrimitive {
                    pose: at(*p),
                    size: Vector3 { x: 2.0 * big, y: 2.0 * big, z: 2.0 * big },
                    color: Color { r: 0.85, g: 0.1, b: 0.1, a: 0.6 },
                });
                let len = 0.1 * size;
                let tail = std::array::from_fn(|k| p[k] - len * a[k]);
                if let Some(arrow) =
                    crate::scene::arrow(tail, std::array::from_fn(|k| len * a[k]), 0.1 * len, rgba([220, 30, 30], 1.0))
                {
                    e.arrows.push(arrow);
                }
            }
            if let (Some(p), Some(a)) = (b.contacts_m.first().filter(|_| show), b.approaches.first()) {
                let len = 0.1 * size;
                e.texts.push(label(std::array::from_fn(|k| p[k] - len * a[k]), best_label(b, &task.unit)));
            }
        }
        if let Some((lo, hi)) = task.eta_range {
            for (i, p) in bar.iter().enumerate() {
                let u = i as f64 / (bar.len() - 1) as f64;
                e.spheres.push(SpherePrimitive {
                    pose: at(*p),
                    size: Vector3 { x: 2.0 * r, y: 2.0 * r, z: 2.0 * r },
                    color: rgba(viridis(u), 1.0),
                });
            }
            e.texts.push(label(bar[0], format!("{}: eta* = {} {}", task.name, fmt3(lo), task.unit)));
            e.texts.push(label(bar[bar.len() - 1], format!("eta* = {} {}", fmt3(hi), task.unit)));
        }
        entities.push(e);
    }
    SceneUpdate { deletions: Vec::new(), entities }
}

/// Writes `dir/map.mcap` (first under a temporary name). Returns its path.
pub fn write_plan_mcap(dir: &Path, m: &PlanMap) -> Result<PathBuf, RecordError> {
    write_json_mcap(dir, PLAN_MCAP_FILE_NAME, |w| {
        let scene_schema =
            w.add_schema("foxglove.SceneUpdate", "jsonschema", &schema::<SceneUpdate>("foxglove.SceneUpdate"))?;
        let map_schema = w.add_schema("grasp.PlanMap", "jsonschema", &schema::<PlanMap>("grasp.PlanMap"))?;
        let scene_channel = w.add_channel(scene_schema, PLAN_SCENE_TOPIC, "json", &BTreeMap::new())?;
        let map_channel = w.add_channel(map_schema, PLAN_RANKING_TOPIC, "json", &BTreeMap::new())?;
        let header = |channel_id, sequence| MessageHeader { channel_id, sequence, log_time: 0, publish_time: 0 };
        w.write_to_known_channel(&header(scene_channel, 0), &serde_json::to_vec(&plan_scene(m))?)?;
        w.write_to_known_channel(&header(map_channel, 1), &serde_json::to_vec(m)?)?;
        let mut meta = BTreeMap::new();
        meta.insert("scenario".to_string(), m.scenario.clone());
        meta.insert("variant".to_string(), m.variant.clone());
        w.write_metadata(&mcap::records::Metadata { name: "plan".into(), metadata: meta })?;
        Ok(())
    })
}
