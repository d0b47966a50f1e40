//! The grasp wrench space of `harness gws` as an MCAP log: `gws.mcap` with
//! `/gws/surface` (`foxglove.SceneUpdate`: the boundary as a triangle list in
//! 3D or a line loop in 2D, the task wrenches as spheres with labels, in the
//! frame `gws` whose axes are the chosen wrench coordinates) and
//! `/gws/boundary` (`grasp.GwsBoundary`: the points, faces and summary).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use mcap::records::MessageHeader;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::foxglove::{
    Color, Duration, LinePrimitive, Point3, Pose, Quaternion, SceneEntity, SceneUpdate, SpherePrimitive, TextPrimitive,
    Time, TriangleListPrimitive, Vector3,
};
use crate::json_mcap::{schema, write_json_mcap};
use crate::RecordError;

/// File name of the wrench-space log in a `harness gws` output directory.
pub const GWS_MCAP_FILE_NAME: &str = "gws.mcap";

/// A computed grasp wrench space boundary (coordinates in the chosen wrench
/// axes of `{b}`; a 2D boundary has `z = 0`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct GwsSurface {
    /// Scenario name.
    pub scenario: String,
    /// Case id.
    pub case: String,
    /// Pose index.
    pub pose: usize,
    /// Names of the axes (`fx`, `fz`, `ty`, ...), 2 or 3.
    pub axes: Vec<String>,
    /// `ray_shooting`, `support_function` or `none`.
    pub method: String,
    /// Boundary points.
    pub points: Vec<[f64; 3]>,
    /// Triangles (3D), indices into `points`.
    pub triangles: Vec<[u32; 3]>,
    /// The closed polygon (2D), indices into `points` in order.
    pub polygon: Vec<u32>,
    /// Task wrenches on the boundary.
    pub tasks: Vec<GwsTask>,
}

/// A task wrench on the boundary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct GwsTask {
    /// The task's name.
    pub name: String,
    /// Its boundary point (in the chosen axes).
    pub point: [f64; 3],
    /// How far the boundary reaches along the task's unit wrench (the ray
    /// length, or the support value where the origin is outside the set).
    pub boundary_value: f64,
    /// The task's `eta` at this pose (`harness run`'s), if optimal.
    pub eta: Option<f64>,
}

impl GwsTask {
    /// `task +X: eta = 6.48`, with the support value beside it where the
    /// boundary point is a support point (`method` `support_function`): it
    /// is how far the set reaches along the task, not the task's `eta`.
    #[must_use]
    pub fn label(&self, method: &str) -> String {
        let eta = self.eta.map_or("none (no optimum)".to_string(), crate::drawing::fmt3);
        if method == "support_function" {
            format!("task {}: eta = {eta}, support value {}", self.name, crate::drawing::fmt3(self.boundary_value))
        } else {
            format!("task {}: eta = {eta}", self.name)
        }
    }
}

/// The share of the boundary points a view keeps inside its frame on each axis: the 2nd to
/// the 98th percentile (where the set is unbounded, a few rays run very far).
pub const CLIP_PERCENTILES: (f64, f64) = (0.02, 0.98);
/// Padding of the clip range on each side, as a fraction of its width.
pub const CLIP_PAD: f64 = 0.3;

/// The frame a picture of the boundary clamps its points to, per axis: from the 2nd to the
/// 98th percentile of the points' coordinates, widened to hold the origin and padded by
/// [`CLIP_PAD`] of its width on each side (`boundary.png`, `gws.rrd` alike).
#[must_use]
pub fn clip_ranges(points: &[Vec<f64>], axes: usize) -> Vec<(f64, f64)> {
    (0..axes)
        .map(|k| {
            let mut v: Vec<f64> = points.iter().filter_map(|p| p.get(k).copied()).collect();
            if v.is_empty() {
                return (-1.0, 1.0);
            }
            v.sort_by(f64::total_cmp);
            let q = |f: f64| v[((v.len() - 1) as f64 * f).round() as usize];
            let (lo, hi) = (q(CLIP_PERCENTILES.0).min(0.0), q(CLIP_PERCENTILES.1).max(0.0));
            let pad = ((hi - lo) * CLIP_PAD).max(1e-6);
            (lo - pad, hi + pad)
        })
        .collect()
}

impl GwsSurface {
    /// [`clip_ranges`] of the surface's points on its axes.
    #[must_use]
    pub fn clip_ranges(&self) -> Vec<(f64, f64)> {
        let pts: Vec<Vec<f64>> = self.points.iter().map(|p| p[..self.axes.len().min(3)].to_vec()).collect();
        clip_ranges(&pts, self.axes.len().min(3))
    }
}

fn identity() -> Pose {
    Pose { position: Vector3 { x: 0.0, y: 0.0, z: 0.0 }, orientation: Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 } }
}

/// The surface as a Foxglove scene update in the frame `gws`.
#[must_use]
pub fn gws_scene(s: &GwsSurface) -> SceneUpdate {
    let t = Time::from_ns(0);
    let forever = Duration { sec: 0, nsec: 0 };
    let mut e = SceneEntity::new(t, "gws", "gws/boundary".into(), forever);
    let blue = Color { r: 0.2, g: 0.4, b: 0.9, a: 0.5 };
    let pts: Vec<Point3> = s.points.iter().map(|p| Point3::from(*p)).collect();
    if s.axes.len() == 3 {
        e.triangles.push(TriangleListPrimitive {
            pose: identity(),
            points: pts,
            color: blue,
            colors: Vec::new(),
            indices: s.triangles.iter().flatten().copied().collect(),
        });
    } else {
        e.lines.push(LinePrimitive {
            kind: 1,
            pose: identity(),
            thickness: 2.0,
            scale_invariant: true,
            points: pts,
            color: Color { a: 1.0, ..blue },
            colors: Vec::new(),
            indices: s.polygon.clone(),
        });
    }
    let span = s.points.iter().flat_map(|p| p.iter()).fold(0.0f64, |m, v| m.max(v.abs())).max(1e-3);
    for t in &s.tasks {
        let d = span * 0.03;
        let pose = Pose { position: Vector3::from(t.point), ..identity() };
        e.spheres.push(SpherePrimitive {
            pose,
            size: Vector3 { x: d, y: d, z: d },
            color: Color { r: 0.9, g: 0.1, b: 0.1, a: 1.0 },
        });
        e.texts.push(TextPrimitive {
            pose,
            billboard: true,
            font_size: 14.0,
            scale_invariant: true,
            color: Color { r: 0.0, g: 0.0, b: 0.0, a: 1.0 },
            text: t.label(&s.method),
        });
    }
    SceneUpdate { deletions: Vec::new(), entities: vec![e] }
}

/// Writes `dir/gws.mcap` (first under a temporary name). Returns its path.
pub fn write_gws_mcap(dir: &Path, s: &GwsSurface) -> Result<PathBuf, RecordError> {
    write_json_mcap(dir, GWS_MCAP_FILE_NAME, |w| {
        let scene_schema =
            w.add_schema("foxglove.SceneUpdate", "jsonschema", &schema::<SceneUpdate>("foxglove.SceneUpdate"))?;
        let boundary_schema =
            w.add_schema("grasp.GwsBoundary", "jsonschema", &schema::<GwsSurface>("grasp.GwsBoundary"))?;
        let scene_channel = w.add_channel(scene_schema, "/gws/surface", "json", &BTreeMap::new())?;
        let boundary_channel = w.add_channel(boundary_schema, "/gws/boundary", "json", &BTreeMap::new())?;
        let header = |channel_id, sequence| MessageHeader { channel_id, sequence, log_time: 0, publish_time: 0 };
        w.write_to_known_channel(&header(scene_channel, 0), &serde_json::to_vec(&gws_scene(s))?)?;
        w.write_to_known_channel(&header(boundary_channel, 1), &serde_json::to_vec(s)?)?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_surface_reads_back_from_the_log() {
        let s = GwsSurface {
            scenario: "s".into(),
            case: "c".into(),
            pose: 3,
            axes: vec!["fx".into(), "fz".into(), "ty".into()],
            method: "ray_shooting".into(),
            points: vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, -1.0, -1.0]],
            triangles: vec![[0, 1, 2], [0, 1, 3], [1, 2, 3], [0, 2, 3]],
            polygon: Vec::new(),
            tasks: vec![GwsTask { name: "lift".into(), point: [0.0, 0.0, 1.0], boundary_value: 1.0, eta: Some(1.0) }],
        };
        let dir = std::env::temp_dir().join(format!("grasp-record-gws-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = write_gws_mcap(&dir, &s).unwrap();
        let bytes = std::fs::read(path).unwrap();
        let msgs: Vec<_> = mcap::MessageStream::new(&bytes).unwrap().map(|m| m.unwrap()).collect();
        assert_eq!(msgs.len(), 2);
        assert_eq!(msgs[0].channel.topic, "/gws/surface");
        let scene: SceneUpdate = serde_json::from_slice(&msgs[0].data).unwrap();
        assert_eq!(scene.entities[0].triangles[0].indices.len(), 12);
        let back: GwsSurface = serde_json::from_slice(&msgs[1].data).unwrap();
        assert_eq!(back, s);
        assert_eq!(scene.entities[0].texts[0].text, "task lift: eta = 1.00");
    }

    #[test]
    fn the_clip_frame_is_the_2nd_to_98th_percentile_with_the_origin_and_padding() {
        // 100 points 1..=100 on one axis, one far ray at 8000
        let mut pts: Vec<Vec<f64>> = (1..=100).map(|i| vec![f64::from(i)]).collect();
        pts.push(vec![8000.0]);
        let r = clip_ranges(&pts, 1)[0];
        // q(0.02) = 3, q(0.98) = 99: lo = min(3, 0) = 0, hi = 99, pad 29.7
        assert!((r.0 + 29.7).abs() < 1e-9 && (r.1 - 128.7).abs() < 1e-9, "{r:?}");
    }
}
