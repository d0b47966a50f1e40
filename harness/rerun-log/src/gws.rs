//! The grasp wrench space of `harness gws` as a Rerun recording
//! (`gws.rrd`): `gws/surface` (`Mesh3D` in 3D, `LineStrips3D` in 2D),
//! `gws/boundary` (`Points3D`), `gws/tasks` (`Points3D` labelled with the task
//! names), `gws/axes` (`TextDocument` naming the coordinates). Static: there
//! is no timeline.

use std::path::{Path, PathBuf};

use grasp_record::GwsSurface;
use rerun::RecordingStreamBuilder;

use crate::{RerunError, APPLICATION_ID};

/// File name of the wrench-space recording in a `harness gws` output directory.
pub const GWS_RRD_FILE_NAME: &str = "gws.rrd";

fn f3(p: &[f64; 3]) -> [f32; 3] {
    [p[0] as f32, p[1] as f32, p[2] as f32]
}

/// Writes `dir/gws.rrd` (first under a temporary name). Returns its path.
pub fn write_gws_rrd(dir: &Path, s: &GwsSurface) -> Result<PathBuf, RerunError> {
    let path = dir.join(GWS_RRD_FILE_NAME);
    let partial = dir.join(format!(".{GWS_RRD_FILE_NAME}.partial"));
    {
        let rec = RecordingStreamBuilder::new(APPLICATION_ID)
            .recording_id(format!("{APPLICATION_ID}-gws-{}-{}-{}", s.scenario, s.case, s.pose))
            // a fixed recording id switches the properties (the name) off: on again
            .send_properties(true)
            .recording_name(format!("{} gws {} pose {}", s.scenario, s.case, s.pose))
            .save(&partial)?;
        rec.log_static(
            "gws/axes",
            &rerun::TextDocument::new(format!(
                "Grasp wrench space of {} case {} pose {}: axes x, y, z = {} (forces N, moments N·m); method {}",
                s.scenario,
                s.case,
                s.pose,
                s.axes.join(", "),
                s.method
            )),
        )?;
        let pts: Vec<[f32; 3]> = s.points.iter().map(f3).collect();
        if s.axes.len() == 3 && !s.triangles.is_empty() {
            rec.log_static(
                "gws/surface",
                &rerun::Mesh3D::new(pts.clone())
                    .with_triangle_indices(s.triangles.clone())
                    .with_albedo_factor(rerun::datatypes::Rgba32::from_unmultiplied_rgba(60, 110, 230, 140)),
            )?;
        } else if !s.polygon.is_empty() {
            let mut strip: Vec<[f32; 3]> = s.polygon.iter().map(|&i| pts[i as usize]).collect();
            strip.push(strip[0]);
            rec.log_static("gws/surface", &rerun::LineStrips3D::new([strip]))?;
        }
        rec.log_static("gws/boundary", &rerun::Points3D::new(pts).with_radii([0.002f32]))?;
        if !s.tasks.is_empty() {
            rec.log_static(
                "gws/tasks",
                &rerun::Points3D::new(s.tasks.iter().map(|(_, p)| f3(p)))
                    .with_labels(s.tasks.iter().map(|(n, _)| format!("task {n}")))
                    .with_colors([rerun::Color::from_rgb(230, 30, 30)])
                    .with_radii([0.01f32]),
            )?;
        }
        rec.flush_blocking()
            .map_err(|e| RerunError::Flush { path: partial.display().to_string(), message: e.to_string() })?;
    }
    std::fs::rename(&partial, &path).map_err(|source| RerunError::Io { path: path.display().to_string(), source })?;
    Ok(path)
}
