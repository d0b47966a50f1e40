//! The grasp wrench space of `harness gws` as a Rerun recording (`gws.rrd`),
//! static (there is no timeline):
//!
//! | path | what |
//! | --- | --- |
//! | `gws/surface` | `Mesh3D` with vertex normals (3D) or `LineStrips3D` (a 2D slice): the boundary |
//! | `gws/boundary` | `Points3D`, radius in screen points: the boundary points |
//! | `gws/axes/<axis>` | `LineStrips3D` along the axis across the frame, `/ends` `Points3D` labelled with the axis, its unit and the frame's ends |
//! | `gws/origin` | `Points3D` labelled `0` |
//! | `gws/frame` | `Boxes3D`: the clip frame's outline |
//! | `gws/tasks` | `Arrows3D` from the origin to each task wrench on the boundary; `/names` `Points3D` at their tips labelled `task +X: eta = 6.21` |
//! | `description` | `TextDocument`: the scenario, case, pose, axes with units and frames, method, tasks |
//!
//! The view is clipped as `boundary.png` is ([`grasp_record::clip_ranges`]:
//! the 2nd to 98th percentile of the points per axis, with the origin, padded):
//! where the set is unbounded a few rays run thousands of newtons out, so
//! points beyond the frame are clamped to it. Each axis is then scaled so that
//! its frame spans `[-1, 1]` at its larger end (forces in N and moments in N·m
//! differ by orders of magnitude), and the labels carry the real values. The
//! blueprint shows the text beside the 3D view (its camera fitted to the frame).

use std::path::{Path, PathBuf};

use grasp_record::drawing::fmt3;
use grasp_record::GwsSurface;
use rerun::blueprint::components::{ContainerKind, Eye3DKind, PanelState};
use rerun::external::re_sdk_types::blueprint::archetypes as bp;
use rerun::{RecordingStream, RecordingStreamBuilder};

use crate::blueprint::{Layout, Node, View};
use crate::{RerunError, APPLICATION_ID};

/// File name of the wrench-space recording in a `harness gws` output directory.
pub const GWS_RRD_FILE_NAME: &str = "gws.rrd";

/// The unit of a wrench axis.
fn unit(axis: &str) -> &'static str {
    if axis.starts_with('f') {
        "N"
    } else {
        "N·m"
    }
}

/// Clamping into the clip frame and scaling to the view: `x / scale` per axis.
struct Frame {
    ranges: Vec<(f64, f64)>,
    scale: Vec<f64>,
}

impl Frame {
    fn of(s: &GwsSurface) -> Frame {
        let ranges = s.clip_ranges();
        let scale = ranges.iter().map(|(lo, hi)| lo.abs().max(hi.abs()).max(1e-9)).collect();
        Frame { ranges, scale }
    }

    fn view(&self, p: &[f64; 3]) -> [f32; 3] {
        std::array::from_fn(|k| match self.ranges.get(k) {
            Some(&(lo, hi)) => (p[k].clamp(lo, hi) / self.scale[k]) as f32,
            None => 0.0,
        })
    }
}

fn description(s: &GwsSurface, frame: &Frame) -> String {
    let mut d = format!(
        "# Grasp wrench space\n\n{} case `{}` pose {}: the wrenches the contacts can exert, in ({}) of {{b}}; method {}.\n\n",
        s.scenario,
        s.case,
        s.pose,
        s.axes.join(", "),
        s.method
    );
    d.push_str("The frame holds the 2nd to 98th percentile of the boundary points on each axis (and the origin); points beyond it are clamped to it. Each axis is scaled to fill the view:\n\n");
    for (k, a) in s.axes.iter().enumerate() {
        let (lo, hi) = frame.ranges[k];
        d.push_str(&format!("- {} ({}): {} to {}\n", a, unit(a), fmt3(lo), fmt3(hi)));
    }
    if !s.tasks.is_empty() {
        d.push_str("\nTask wrenches on the boundary (red arrows from the origin):\n\n");
        for t in &s.tasks {
            let at: Vec<String> = t.point[..s.axes.len()].iter().map(|v| fmt3(*v)).collect();
            d.push_str(&format!("- {} at ({})\n", t.label(&s.method), at.join(", ")));
        }
    }
    d
}

/// The frame in view coordinates: its lower and upper corners (2D: z = 0).
fn view_box(frame: &Frame) -> ([f32; 3], [f32; 3]) {
    let lo = frame.view(&std::array::from_fn(|k| frame.ranges.get(k).map_or(0.0, |r| r.0)));
    let hi = frame.view(&std::array::from_fn(|k| frame.ranges.get(k).map_or(0.0, |r| r.1)));
    (lo, hi)
}

fn layout(s: &GwsSurface, frame: &Frame) -> Layout {
    let (lo, hi) = view_box(frame);
    let centre: [f32; 3] = std::array::from_fn(|k| 0.5 * (lo[k] + hi[k]));
    let eye = if s.axes.len() < 3 {
        let d = 1.4 * (hi[0] - lo[0]).max(hi[1] - lo[1]);
        bp::EyeControls3D::new()
            .with_kind(Eye3DKind::Orbital)
            .with_position([centre[0], centre[1], d])
            .with_look_target(centre)
            .with_eye_up([0.0f32, 1.0, 0.0])
    } else {
        // from +x, -y and above, as far as fits the frame's diagonal
        let diag = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f32>().sqrt();
        let dir = [0.55f32, -0.7, 0.45];
        let n = dir.iter().map(|x| x * x).sum::<f32>().sqrt();
        let d = 1.3 * diag;
        bp::EyeControls3D::new()
            .with_kind(Eye3DKind::Orbital)
            .with_position(std::array::from_fn::<f32, 3, _>(|k| centre[k] + d * dir[k] / n))
            .with_look_target(centre)
            .with_eye_up([0.0f32, 0.0, 1.0])
    };
    let view = View::new("3D", format!("grasp wrench space ({})", s.axes.join(", ")), "gws")
        .with_property("EyeControls3D", &eye)
        .with_property("LineGrid3D", &bp::LineGrid3D::new().with_visible(false));
    let text = View::new("TextDocument", "axes, frame and tasks", "description");
    Layout {
        // the text on the left, as wide as to put the 3D view's left edge in the middle of the
        // window (where a pointer rests when the viewer opens): a pointer over the surface would
        // cover it with a tooltip
        root: Node::container(
            ContainerKind::Horizontal,
            format!("{} gws", s.scenario),
            vec![Node::View(text), Node::View(view)],
            vec![1.0, 1.3],
        ),
        blueprint_panel: PanelState::Expanded,
        selection_panel: PanelState::Collapsed,
        time_panel: bp::TimePanelBlueprint::new().with_state(PanelState::Hidden),
    }
}

const SURFACE: [u8; 4] = [70, 120, 220, 150];
const POINTS: [u8; 4] = [30, 60, 140, 255];
const AXES: [u8; 4] = [200, 200, 200, 255];
const TASK: [u8; 4] = [230, 30, 30, 255];

fn log(rec: &RecordingStream, s: &GwsSurface) -> Result<(), RerunError> {
    let frame = Frame::of(s);
    let c = |[r, g, b, a]: [u8; 4]| rerun::Color::from_unmultiplied_rgba(r, g, b, a);
    let ui = rerun::components::Radius::new_ui_points;
    rec.log_static("gws", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
    rec.log_static("description", &rerun::TextDocument::from_markdown(description(s, &frame)))?;
    let pts: Vec<[f32; 3]> = s.points.iter().map(|p| frame.view(p)).collect();
    if s.axes.len() == 3 && !s.triangles.is_empty() {
        let normals = crate::vertex_normals(&pts, &s.triangles);
        rec.log_static(
            "gws/surface",
            &rerun::Mesh3D::new(pts.clone())
                .with_triangle_indices(s.triangles.clone())
                .with_vertex_normals(normals)
                .with_albedo_factor(rerun::datatypes::Rgba32::from_unmultiplied_rgba(
                    SURFACE[0], SURFACE[1], SURFACE[2], SURFACE[3],
                )),
        )?;
    } else if !s.polygon.is_empty() {
        let mut strip: Vec<[f32; 3]> = s.polygon.iter().filter_map(|&i| pts.get(i as usize).copied()).collect();
        if let Some(first) = strip.first().copied() {
            strip.push(first);
        }
        rec.log_static(
            "gws/surface",
            &rerun::LineStrips3D::new([strip]).with_colors([c(SURFACE)]).with_radii([ui(2.0)]),
        )?;
    }
    rec.log_static("gws/boundary", &rerun::Points3D::new(pts).with_radii([ui(1.5)]).with_colors([c(POINTS)]))?;
    for (k, a) in s.axes.iter().enumerate().take(3) {
        let (lo, hi) = frame.ranges[k];
        let at = |v: f64| {
            let mut p = [0.0f32; 3];
            p[k] = (v / frame.scale[k]) as f32;
            p
        };
        rec.log_static(
            format!("gws/axes/{a}"),
            &rerun::LineStrips3D::new([[at(lo), at(hi)]]).with_colors([c(AXES)]).with_radii([ui(1.0)]),
        )?;
        rec.log_static(
            format!("gws/axes/{a}/ends"),
            &rerun::Points3D::new([at(hi), at(lo)])
                .with_labels([format!("{a} = {} {}", fmt3(hi), unit(a)), format!("{a} = {}", fmt3(lo))])
                .with_colors([c(AXES)])
                .with_radii([ui(2.0)]),
        )?;
    }
    rec.log_static(
        "gws/origin",
        &rerun::Points3D::new([[0.0f32; 3]]).with_labels(["0"]).with_colors([c(AXES)]).with_radii([ui(3.0)]),
    )?;
    let (lo, hi) = view_box(&frame);
    rec.log_static(
        "gws/frame",
        &rerun::Boxes3D::from_mins_and_sizes([lo], [std::array::from_fn::<f32, 3, _>(|k| hi[k] - lo[k])])
            .with_colors([c([120, 120, 120, 255])])
            .with_radii([ui(0.5)])
            .with_fill_mode(rerun::FillMode::MajorWireframe),
    )?;
    if !s.tasks.is_empty() {
        rec.log_static(
            "gws/tasks",
            &rerun::Arrows3D::from_vectors(s.tasks.iter().map(|t| frame.view(&t.point)))
                .with_origins(s.tasks.iter().map(|_| [0.0f32; 3]))
                .with_colors([c(TASK)])
                .with_radii([ui(2.5)]),
        )?;
        // named at their tips (an arrow's label sits at its middle, where they would pile up)
        rec.log_static(
            "gws/tasks/names",
            &rerun::Points3D::new(s.tasks.iter().map(|t| frame.view(&t.point)))
                .with_labels(s.tasks.iter().map(|t| t.label(&s.method)))
                .with_colors([c(TASK)])
                .with_radii([ui(3.0)]),
        )?;
    }
    Ok(())
}

/// Writes `dir/gws.rrd` whole or not at all. Returns its path.
pub fn write_gws_rrd(dir: &Path, s: &GwsSurface) -> Result<PathBuf, RerunError> {
    let name = format!("{} gws {} pose {}", s.scenario, s.case, s.pose);
    let builder = RecordingStreamBuilder::new(APPLICATION_ID)
        .recording_id(crate::stream::unique_id(
            &format!("{}-gws-{}-pose{}", s.scenario, crate::case_part(&s.case), s.pose),
            0,
        ))
        // a fixed recording id switches the properties (the name) off: on again
        .send_properties(true)
        .recording_name(name.clone());
    crate::save::save_rrd(&dir.join(GWS_RRD_FILE_NAME), builder, |rec| {
        crate::blueprint::send(rec, &layout(s, &Frame::of(s)), &name)?;
        log(rec, s)
    })
}
