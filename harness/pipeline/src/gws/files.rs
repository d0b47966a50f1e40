//! The boundary's files: `gws.json`, `boundary.csv`, `boundary.obj`, and
//! the surface the recorders draw (`gws.mcap`, `gws.rrd`).

use std::fmt::Write as _;

use super::boundary::{BoundaryPoint, GwsBoundary};
use crate::error::PipelineError;

impl GwsBoundary {
    /// `gws.json`.
    pub fn to_json(&self) -> Result<String, PipelineError> {
        serde_json::to_string_pretty(self).map_err(|source| PipelineError::Json { what: "gws.json", source })
    }

    /// `boundary.csv`: direction, point, value, task per boundary point.
    #[must_use]
    pub fn to_csv(&self) -> String {
        let mut csv = String::new();
        let d_names: Vec<String> = self.axes.iter().map(|a| format!("d_{a}")).collect();
        let _ = writeln!(csv, "{},{},value,task", d_names.join(","), self.axes.join(","));
        for p in &self.boundary {
            let d: Vec<String> = p.direction.iter().map(|v| format!("{v}")).collect();
            let c: Vec<String> = p.coords.iter().map(|v| format!("{v}")).collect();
            let _ = writeln!(csv, "{},{},{},{}", d.join(","), c.join(","), p.value, p.task.as_deref().unwrap_or(""));
        }
        csv
    }

    /// `boundary.obj`: the vertices, then the faces (3D) or one closed polyline (2D).
    #[must_use]
    pub fn to_obj(&self) -> String {
        let mut obj = format!("# grasp wrench space boundary; vertex coordinates are ({})\n", self.axes.join(", "));
        for p in &self.boundary {
            let z = p.coords.get(2).copied().unwrap_or(0.0);
            let _ = writeln!(obj, "v {} {} {}", p.coords[0], p.coords[1], z);
        }
        if self.axes.len() == 3 {
            for f in &self.faces {
                let _ = writeln!(obj, "f {} {} {}", f[0] + 1, f[1] + 1, f[2] + 1);
            }
        } else {
            let idx: Vec<String> =
                self.polygon.iter().chain(self.polygon.first()).map(|i| (i + 1).to_string()).collect();
            let _ = writeln!(obj, "l {}", idx.join(" "));
        }
        obj
    }

    /// The surface for the recorders.
    #[must_use]
    pub fn surface(&self) -> grasp_record::GwsSurface {
        let xyz = |p: &BoundaryPoint| [p.coords[0], p.coords[1], p.coords.get(2).copied().unwrap_or(0.0)];
        grasp_record::GwsSurface {
            scenario: self.scenario.clone(),
            case: self.case.clone(),
            pose: self.pose,
            axes: self.axes.iter().map(|a| a.to_string()).collect(),
            method: serde_json::to_value(self.method)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default(),
            points: self.boundary.iter().map(xyz).collect(),
            triangles: self.faces.iter().map(|f| [f[0] as u32, f[1] as u32, f[2] as u32]).collect(),
            polygon: self.polygon.iter().map(|&i| i as u32).collect(),
            tasks: self
                .boundary
                .iter()
                .filter_map(|p| {
                    let t = self.tasks.iter().find(|t| Some(&t.task) == p.task.as_ref())?;
                    Some(grasp_record::GwsTask {
                        name: t.task.clone(),
                        point: xyz(p),
                        boundary_value: p.value,
                        eta: t.eta,
                    })
                })
                .collect(),
        }
    }
}
