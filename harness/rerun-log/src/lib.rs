//! Rerun recordings (`.rrd`) of grasp-harness runs, drawn from the
//! [`grasp_record::RunRecord`] alone, so that a live run and a replay of its
//! MCAP log give the same recording.
//!
//! ```no_run
//! # fn demo(record: &grasp_record::RunRecord) -> Result<(), grasp_rerun::RerunError> {
//! grasp_rerun::write_rrd(std::path::Path::new("out/door_handle/run.rrd"), record)?;
//! # Ok(()) }
//! ```
//!
//! Entity paths (`<case>` is the case id with every character outside
//! `[A-Za-z0-9_.-]` replaced by `_`, e.g. `x_c_0.05_turn`). Lengths follow
//! the object ([`grasp_record::drawing::CaseScale`]): the longest force
//! arrow of a case is half the object's size.
//!
//! | path | what | timeline |
//! | --- | --- | --- |
//! | `__properties` | the recording's name (the scenario's) and start time (the run's) | static |
//! | `__properties/scenario` | `name`, `file`, `harness_version` (text) | static |
//! | `world` | `ViewCoordinates` right-handed, z up | static |
//! | `scenario` | `TextDocument`: the scenario file | static |
//! | `world/<case>/object` | `Transform3D` world_from_body | `pose` |
//! | `world/<case>/object/shape/<i>` | the object's shapes (`Boxes3D`, `Ellipsoids3D`, `Cylinders3D`, `Capsules3D`, `Mesh3D`) in `{b}`, translucent | static |
//! | `world/<case>/object/fingers/<finger>` | `Transform3D` body_from_fingertip, `/shape/<i>` and `/marker` (a `Points3D` of fixed screen size, so a fingertip of millimetres is seen) | static |
//! | `world/<case>/object/contacts/<contact>` | `Transform3D` body_from_contact; `/axes`: `Arrows3D` t, o, n (muted red, green, blue), a fifth of the object's size | `pose` |
//! | `world/<case>/object/forces/fingers` | `Arrows3D`: the optimal finger forces in `{b}`, outside the object, each ending at its contact (labelled in `/labels`) | `pose` |
//! | `world/<case>/object/forces/environment` | `Arrows3D`: the support reactions, the same way, coloured by their contact's mode (sticking blue, sliding orange, separating grey, blocked dark red) | `pose` |
//! | `world/<case>/object/forces/fingers/labels`, `…/environment/labels` | `Points3D`: the forces' labels (`c1 20.0 N`; a support's moment; a mode that is not sticking), beyond the tails, apart as the blueprint's camera sees them ([`CaseView::label_view`]) | `pose` |
//! | `world/<case>/object/modes` | `Points3D`: the environment contacts that do not stick, coloured by mode | `pose` |
//! | `world/<case>/arms/<finger>/links`, `/joints`, `/joints/labels`, `/fingertip` | a finger's chain in the world (with manipulators): `LineStrips3D` from the first joint through each joint to the fingertip, `Points3D` joints (red where a torque limit binds) and their labels (`elbow -4.00 N·m (min)`), the fingertip (red and labelled where out of reach) | `pose` |
//! | `world/<case>/object/task_screw/direction` | `Arrows3D`: `l` at `q` | `pose` |
//! | `world/<case>/object/task_screw/label` | `Points3D`: the label naming the task and `eta` with its unit, at the curl's head (a moment) or the arrow's tip | `pose` |
//! | `world/<case>/object/task_screw/curl` | `LineStrips3D` and `/curl/head` `Arrows3D`: a pure moment's (or a screw's) turning sense about its axis through `q` | `pose` |
//! | `world/<case>/object/task_screw/line` | `LineStrips3D`: the line of action through `q` of a force or a screw of finite pitch (empty for a pure moment) | `pose` |
//! | `world/<case>/supports/<support>` | `Transform3D` world_from_support, and `/shape` (a ground: a square around the object) or `/axis` (a joint: its axis, labelled) | static |
//! | `world/<case>/sim/<check>/object` | `Transform3D` of the simulated object (`<check>` is `pose_<k>` or `rollout`), and `/shape`; a pose check only at pose `k` (a recursive `Clear` of `sim/pose_<k>` at pose `k + 1`), each check cleared on `sim_time` when it ends | `sim_time` (and `pose` for pose checks) |
//! | `world/<case>/sim/<check>/applied` | `Arrows3D`: the forces the harness applies, world, ending at their points | `sim_time` |
//! | `world/<case>/sim/<check>/environment` | `Arrows3D`: the environment's contact forces as the simulation resolves them (teal), world, ending at their points | `sim_time` |
//! | `world/<case>/sim/labels/applied`, `…/environment` | `Points3D`: the current check's force labels in N, at its last step, emptied when it ends (one entity for every check of the case) | `sim_time` (and `pose`) |
//! | `eta/<case>` | `Scalars`: the local `eta` (`SeriesLines` named by the case id, coloured by [`case_color`]: a tab10 hue per variant, a lighter shade for a second task) | `pose`, motion coordinate |
//! | `eta/zero` | `Scalars` 0 at the first and the last pose: the `eta = 0` line | `pose`, motion coordinate |
//! | `timing/<case>/{t_s, s_dot, s_ddot, inertial_force_n, inertial_moment_nm}` | `Scalars`: a timed pose's time, `s'`, `s''` and the inertial wrench's magnitudes (SPEC section 12) | `pose`, motion coordinate, `profile_time` |
//! | `world/<case>/object/forces/inertial` | `Arrows3D`: a timed pose's inertial force `f_in` from the centre of mass, in `{b}`, labelled with `|f_in|` and `|tau_in|` (purple) | `pose`, `profile_time` |
//! | `verdicts` | `TextLog`: the non-passing simulation verdicts (WARN where the scenario expects them, ERROR where not), the rollouts' verdicts (a pass INFO) and the non-optimal poses (WARN) | `pose` |
//!
//! Timelines: `pose` (sequence: the pose index), the motion coordinate `s`
//! ([`S_MDEG`]: millidegrees where the motion turns, else [`S_UM`]:
//! micrometres; a sequence, since Rerun 0.36's time-series x axis is a
//! timeline and timelines are integers or times; every entity on `pose` is
//! on it too) and `sim_time` (duration, s:
//! the checks one after the other, each starting [`SIM_GAP_S`] after the
//! previous one ended, in case order). The default blueprint:
//! per case a tab with the model at the current pose over that pose's
//! simulation check (each 3D view's camera on the object's sweep, looking
//! along the motion's axis); the `eta` curves (x: the whole motion; y: room
//! for the legend at the top) over the verdict log (level and text) and the
//! scenario's text; the time panel on the motion coordinate, paused.
#![warn(missing_docs)]

mod blueprint;
mod gws;
mod plan;

pub use gws::{write_gws_rrd, GWS_RRD_FILE_NAME};
pub use plan::{write_plan_rrd, PLAN_RRD_FILE_NAME};

use std::path::{Path, PathBuf};

use grasp_record::drawing::{self, Bounds, CaseScale};
use grasp_record::{Geometry, RunRecord, ShapeRecord, TransformRecord};
use rerun::blueprint::components::{ContainerKind, Corner2D, Eye3DKind, LinkAxis, PanelState, PlayState};
use rerun::external::re_sdk_types::blueprint::archetypes as bp;
use rerun::{RecordingStream, RecordingStreamBuilder};

use blueprint::{Layout, Node, View};

/// The application id of every recording.
pub const APPLICATION_ID: &str = "grasp-harness";
/// The Rerun SDK version these recordings are written with; the viewer must be the same version.
pub const RERUN_VERSION: &str = "0.36.3";
/// File name of the recording in a run's output directory.
pub const RRD_FILE_NAME: &str = "run.rrd";
/// Radius of a fingertip's marker, ui points.
pub const FINGER_MARKER_UI: f32 = 5.0;
/// Radius of the force arrows, ui points.
pub const FORCE_ARROW_UI: f32 = 2.5;
/// Radius of the contact-frame axes, ui points.
pub const FRAME_AXIS_UI: f32 = 1.0;
/// Radius of the dot under a label, ui points.
pub const LABEL_DOT_UI: f32 = 1.0;
/// Radius of the marker of an environment contact that does not stick, ui points.
pub const MODE_MARK_UI: f32 = 5.0;
/// Radius of a chain's links, ui points.
pub const ARM_LINK_UI: f32 = 4.0;
/// Radius of a chain's joints, ui points.
pub const ARM_JOINT_UI: f32 = 6.0;

/// What can go wrong.
#[derive(Debug, thiserror::Error)]
pub enum RerunError {
    /// The recording stream failed (sink, serialisation, spawn).
    #[error("rerun: {0}")]
    Stream(#[from] rerun::RecordingStreamError),
    /// Flushing the file sink failed.
    #[error("rerun: flushing {path}: {message}")]
    Flush {
        /// The file.
        path: String,
        /// The sink's message.
        message: String,
    },
    /// A file could not be renamed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
}

/// The entity-path part of a case id.
#[must_use]
pub fn case_part(id: &str) -> String {
    id.chars().map(|c| if c.is_ascii_alphanumeric() || "_.-".contains(c) { c } else { '_' }).collect()
}

fn f3(v: [f64; 3]) -> [f32; 3] {
    v.map(|x| x as f32)
}

fn quat(t: &TransformRecord) -> rerun::Quaternion {
    rerun::Quaternion::from_xyzw(t.rotation_xyzw.map(|x| x as f32))
}

fn transform(t: &TransformRecord) -> rerun::Transform3D {
    rerun::Transform3D::from_translation_rotation(f3(t.translation_m), quat(t))
}

const OBJECT: [u8; 4] = [140, 153, 178, 110];
const FINGER: [u8; 4] = [230, 153, 51, 255];
const SUPPORT: [u8; 4] = [170, 170, 170, 255];
const SUPPORT_AXIS: [u8; 4] = [150, 150, 150, 255];
const SIM: [u8; 4] = [204, 77, 204, 150];
const FINGER_FORCE: [u8; 4] = [230, 25, 25, 255];
const TASK: [u8; 4] = [25, 178, 51, 255];
const ARM: [u8; 4] = [150, 165, 195, 255];
const ARM_JOINT: [u8; 4] = [215, 220, 230, 255];
const BINDING: [u8; 4] = [230, 25, 25, 255];
const UNREACHABLE: [u8; 4] = [230, 60, 60, 255];
/// The simulation's environment contact forces (the model's support reactions are blue).
const SIM_ENV_FORCE: [u8; 4] = [0, 190, 180, 255];
/// The contact frames' t, o, n axes: muted red, green, blue (the forces are saturated).
const FRAME_AXES: [[u8; 4]; 3] = [[220, 120, 120, 255], [120, 200, 120, 255], [120, 140, 230, 255]];

fn col([r, g, b, a]: [u8; 4]) -> rerun::Color {
    rerun::Color::from_unmultiplied_rgba(r, g, b, a)
}

fn put(rec: &RecordingStream, static_: bool, path: String, a: &dyn rerun::AsComponents) -> Result<(), RerunError> {
    if static_ {
        rec.log_static(path, a)?;
    } else {
        rec.log(path, a)?;
    }
    Ok(())
}

/// Logs shapes as children `path/0`, `path/1`, ... of `path`: static, or at the current time.
/// A plane is drawn as a square of side `plane_m`.
fn log_shapes(
    rec: &RecordingStream,
    static_: bool,
    path: &str,
    shapes: &[ShapeRecord],
    rgba: [u8; 4],
    plane_m: f64,
) -> Result<(), RerunError> {
    let color = col(rgba);
    for (i, s) in shapes.iter().enumerate() {
        let p = format!("{path}/{i}");
        let center = f3(s.owner_from_shape.translation_m);
        let q = quat(&s.owner_from_shape);
        match &s.geometry {
            Geometry::Box { size_m } => put(
                rec,
                static_,
                p,
                &rerun::Boxes3D::from_centers_and_sizes([center], [f3(*size_m)])
                    .with_quaternions([q])
                    .with_colors([color])
                    .with_fill_mode(rerun::FillMode::Solid),
            )?,
            Geometry::Sphere { radius_m } => put(
                rec,
                static_,
                p,
                &rerun::Ellipsoids3D::from_centers_and_radii([center], [*radius_m as f32])
                    .with_colors([color])
                    .with_fill_mode(rerun::FillMode::Solid),
            )?,
            Geometry::Cylinder { radius_m, length_m } => put(
                rec,
                static_,
                p,
                &rerun::Cylinders3D::from_lengths_and_radii([*length_m as f32], [*radius_m as f32])
                    .with_centers([center])
                    .with_quaternions([q])
                    .with_colors([color])
                    .with_fill_mode(rerun::FillMode::Solid),
            )?,
            Geometry::Capsule { radius_m, length_m } => {
                // rerun's capsules start at their origin and extend along +z: start at -length/2
                let start = s.owner_from_shape.transform_point([0.0, 0.0, -length_m / 2.0]);
                put(
                    rec,
                    static_,
                    p,
                    &rerun::Capsules3D::from_lengths_and_radii([*length_m as f32], [*radius_m as f32])
                        .with_translations([f3(start)])
                        .with_quaternions([q])
                        .with_colors([color]),
                )?
            }
            Geometry::Mesh { vertices_m, triangles } => {
                let positions: Vec<[f32; 3]> =
                    vertices_m.iter().map(|v| f3(s.owner_from_shape.transform_point(*v))).collect();
                let normals = vertex_normals(&positions, triangles);
                put(
                    rec,
                    static_,
                    p,
                    &rerun::Mesh3D::new(positions)
                        .with_triangle_indices(triangles.clone())
                        .with_vertex_normals(normals)
                        .with_albedo_factor(rerun::datatypes::Rgba32::from_unmultiplied_rgba(
                            rgba[0], rgba[1], rgba[2], rgba[3],
                        )),
                )?
            }
            Geometry::Plane => put(
                rec,
                static_,
                p,
                // an outline (the view's grid is the floor): a filled square would catch the
                // pointer and cover the view with its tooltip
                &rerun::Boxes3D::from_centers_and_sizes([center], [[plane_m as f32, plane_m as f32, 0.0]])
                    .with_quaternions([q])
                    .with_colors([color])
                    .with_radii([rerun::components::Radius::new_ui_points(1.5)])
                    .with_fill_mode(rerun::FillMode::MajorWireframe),
            )?,
        }
    }
    Ok(())
}

/// Per-vertex normals of a triangle mesh (counter-clockwise seen from outside): the area-weighted
/// mean of the faces' normals around each vertex.
#[must_use]
pub fn vertex_normals(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> Vec<[f32; 3]> {
    let mut n = vec![[0.0f64; 3]; positions.len()];
    let p = |i: u32| positions[i as usize].map(f64::from);
    for t in triangles {
        if t.iter().any(|&i| i as usize >= positions.len()) {
            continue;
        }
        let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
        let (u, v) = ([0, 1, 2].map(|k| b[k] - a[k]), [0, 1, 2].map(|k| c[k] - a[k]));
        let f = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
        for &i in t {
            for k in 0..3 {
                n[i as usize][k] += f[k];
            }
        }
    }
    n.into_iter()
        .map(|v| {
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if l > 0.0 {
                [(v[0] / l) as f32, (v[1] / l) as f32, (v[2] / l) as f32]
            } else {
                [0.0, 0.0, 1.0]
            }
        })
        .collect()
}

/// How a case's 3D views look at it: the camera, its target and the case's scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CaseView {
    /// The drawing scale ([`CaseScale::of`]).
    pub scale: CaseScale,
    /// The object's sweep in the world: its bounds at every pose (and the arms holding its
    /// fingers), widened by the longest force arrow.
    pub sweep: Bounds,
    /// The camera's position, world, m.
    pub eye: [f64; 3],
    /// The point the camera looks at (and orbits), world, m.
    pub target: [f64; 3],
}

/// The motion's rotation axis in the world (first to last pose), if it turns.
fn motion_axis(case: &grasp_record::CaseRecord) -> Option<[f64; 3]> {
    let (a, b) = (case.poses.first()?, case.poses.last()?);
    let r = b.world_from_body.to_isometry().rotation * a.world_from_body.to_isometry().rotation.inverse();
    let (axis, angle) = r.axis_angle()?;
    (angle > 1e-6).then(|| [axis.x, axis.y, axis.z])
}

/// The common joint axis of the arms holding the fingers, world, when every joint of every
/// chain turns about parallel axes (planar chains: seen face-on along it).
fn planar_chains_axis(case: &grasp_record::CaseRecord) -> Option<[f64; 3]> {
    let pose = case.poses.first()?;
    let mut axes = pose.chains.iter().flat_map(|c| c.joint_axes_world.iter().copied());
    let first = axes.next()?;
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    axes.all(|a| dot(a, first).abs() > 1.0 - 1e-9).then_some(first)
}

impl CaseView {
    /// From the camera's target towards its eye, world (the line of sight, reversed).
    #[must_use]
    pub fn toward_eye(&self) -> [f64; 3] {
        [0, 1, 2].map(|i| self.eye[i] - self.target[i])
    }

    /// How the blueprint's camera sees labels, world: up is `+z`, a character
    /// [`LABEL_CHAR_PX`] and a line [`LABEL_LINE_PX`] wide and high in a model view
    /// [`MODEL_VIEW_PX`] high, at the target's distance.
    #[must_use]
    pub fn label_view(&self) -> Option<drawing::LabelView> {
        let t = self.toward_eye();
        let dist = (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt();
        let m_per_px = 2.0 * dist * (0.5 * VIEW_FOV_DEG).to_radians().tan() / MODEL_VIEW_PX;
        drawing::LabelView::new(t, [0.0, 0.0, 1.0], LABEL_CHAR_PX * m_per_px, LABEL_LINE_PX * m_per_px)
            .map(|v| v.with_eye(self.eye, dist))
    }

    /// The view of a case: the camera looks at the centre of the object's sweep along the
    /// motion's rotation axis (for a motion that does not turn: along the joint axis of planar
    /// arms holding the fingers; from above where the axis is vertical, else from the side
    /// where `-y` is), tilted so that the third dimension shows, from far enough that the sweep
    /// fits.
    #[must_use]
    pub fn of(scene: &grasp_record::SceneRecord, case: &grasp_record::CaseRecord) -> CaseView {
        let scale = CaseScale::of(scene, &case.poses);
        let start = scale.object.transformed(&scene.object.world_from_body_start);
        let sweep = case.poses.iter().fold(start, |b, p| b.union(&scale.object.transformed(&p.world_from_body)));
        // and the arms holding the fingers, at every pose
        let arms = case.poses.iter().flat_map(|p| {
            p.chains.iter().flat_map(|c| c.joint_points_world_m.iter().copied().chain([c.fingertip_world_m]))
        });
        let sweep = Bounds::of_points(arms).map_or(sweep, |a| sweep.union(&a));
        let m = 0.25 * scale.size_m;
        let sweep = Bounds { min: sweep.min.map(|x| x - m), max: sweep.max.map(|x| x + m) };
        let target = sweep.center();
        let dir = match motion_axis(case).or_else(|| planar_chains_axis(case)) {
            Some(a) if a[2].abs() >= 0.7 => {
                let a = if a[2] < 0.0 { a.map(|x| -x) } else { a };
                [a[0] + 0.25, a[1] - 0.5, a[2]]
            }
            Some(a) => {
                let a = if 0.3 * a[0] - a[1] < 0.0 { a.map(|x| -x) } else { a };
                // sideways: z x a (horizontal, perpendicular to the axis)
                let side = [-a[1], a[0], 0.0];
                [a[0] + 0.5 * side[0], a[1] + 0.5 * side[1], a[2] + 0.8]
            }
            None => [0.6, -1.0, 0.7],
        };
        let n = (dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]).sqrt();
        let half_diagonal = {
            let e = [0, 1, 2].map(|i| sweep.max[i] - sweep.min[i]);
            0.5 * (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt()
        };
        // the viewer's default vertical field of view is about 55 degrees
        let dist = 0.8 * half_diagonal / (27.5f64).to_radians().sin();
        let eye = [0, 1, 2].map(|i| target[i] + dist * dir[i] / n);
        CaseView { scale, sweep, eye, target }
    }
}

/// The viewer's vertical field of view, degrees (Rerun's default).
pub const VIEW_FOV_DEG: f64 = 55.0;
/// The height of a case's model view at the viewer's usual window sizes, px (labels are placed
/// for it; a larger window only separates them more).
pub const MODEL_VIEW_PX: f64 = 400.0;
/// The width of a label's character in the viewer, px.
pub const LABEL_CHAR_PX: f64 = 9.0;
/// The height of a label's box in the viewer, px (with a margin).
pub const LABEL_LINE_PX: f64 = 26.0;

/// The default layout (see the crate's notes): per case a tab (the model over the simulation
/// check), the `eta` curves over the verdict log and the scenario's text, the time panel.
pub(crate) fn layout(record: &RunRecord) -> Layout {
    let axis = MotionAxis::of(record);
    let mut tabs = Vec::new();
    for case in &record.cases {
        let Some(scene) = record.scenario.variants.get(case.variant) else { continue };
        let v = CaseView::of(scene, case);
        let origin = format!("world/{}", case_part(&case.id));
        let eye = bp::EyeControls3D::new()
            .with_kind(Eye3DKind::Orbital)
            .with_position(f3(v.eye))
            .with_look_target(f3(v.target))
            .with_eye_up([0.0f32, 0.0, 1.0]);
        let grid = bp::LineGrid3D::new().with_spacing((0.1 * v.scale.size_m) as f32);
        let model = View::new("3D", format!("{}: the model at the pose", case.id), origin.clone())
            .with_contents(["+ $origin/**", "- $origin/sim/**"])
            .with_property("EyeControls3D", &eye)
            .with_property("LineGrid3D", &grid);
        let sim = View::new("3D", format!("{}: the pose's simulation check", case.id), origin.clone())
            .with_contents(["+ $origin/sim/**", "+ $origin/supports/**"])
            .with_property("EyeControls3D", &eye)
            .with_property("LineGrid3D", &grid);
        tabs.push(Node::container(
            ContainerKind::Vertical,
            case.id.clone(),
            vec![Node::View(model), Node::View(sim)],
            vec![3.0, 2.0],
        ));
    }
    let x = if axis.timeline == S_MDEG { "s (millidegrees)" } else { "s (micrometres)" };
    let (first, last) = record
        .cases
        .first()
        .map_or((0, 1), |c| (c.poses.first().map_or(0, |p| axis.at(p.s)), c.poses.last().map_or(1, |p| axis.at(p.s))));
    let (lo, hi) = (first.min(last), first.max(last));
    let pad = ((hi - lo) / 50).max(1);
    let range = rerun::datatypes::TimeRange {
        start: rerun::datatypes::TimeRangeBoundary::Absolute((lo - pad).into()),
        end: rerun::datatypes::TimeRangeBoundary::Absolute((hi + pad).into()),
    };
    let etas = record.cases.iter().flat_map(|c| c.poses.iter().filter_map(|p| p.solution.eta));
    let (e_lo, e_hi) = etas.fold((0.0f64, 0.0f64), |(a, b), e| (a.min(e), b.max(e)));
    let span = (e_hi - e_lo).max(1e-3);
    let unit = eta_unit(record);
    let plot = View::new("TimeSeries", format!("eta ({unit}) over {x}"), "eta")
        .with_property(
            "TimeAxis",
            &bp::TimeAxis::new()
                .with_link(LinkAxis::Independent)
                .with_view_range(rerun::blueprint::components::TimeRange(range)),
        )
        // room at the top for the legend, so that it covers no curve
        .with_property("ScalarAxis", &bp::ScalarAxis::new().with_range([e_lo - 0.05 * span, e_hi + 0.6 * span]))
        .with_property("PlotLegend", &bp::PlotLegend::new().with_corner(Corner2D::RightTop));
    use rerun::blueprint::datatypes::{TextLogColumn, TextLogColumnKind, TimelineColumn};
    let columns = bp::TextLogColumns::new()
        .with_timeline_columns([TimelineColumn { visible: true.into(), timeline: axis.timeline.into() }])
        .with_text_log_columns([
            TextLogColumn { visible: false.into(), kind: TextLogColumnKind::EntityPath },
            TextLogColumn { visible: true.into(), kind: TextLogColumnKind::LogLevel },
            TextLogColumn { visible: true.into(), kind: TextLogColumnKind::Body },
        ]);
    let log =
        View::new("TextLog", "verdicts: non-passes and rollouts", "verdicts").with_property("TextLogColumns", &columns);
    let mut right = vec![Node::View(plot), Node::View(log)];
    let mut shares = vec![3.0, 2.0];
    if record.scenario.description.is_some() {
        right.push(Node::View(View::new("TextDocument", format!("scenario {}", record.scenario.name), "scenario")));
        shares.push(1.2);
    }
    let root = Node::container(
        ContainerKind::Horizontal,
        record.scenario.name.clone(),
        vec![
            Node::container(ContainerKind::Tabs, "cases", tabs, Vec::new()),
            Node::container(ContainerKind::Vertical, "eta and verdicts", right, shares),
        ],
        vec![3.0, 2.0],
    );
    let time_panel = bp::TimePanelBlueprint::new()
        .with_state(PanelState::Collapsed)
        .with_timeline(axis.timeline)
        .with_play_state(PlayState::Paused)
        .with_fps(POSES_PER_SECOND * axis.units_per_pose(record));
    Layout { root, blueprint_panel: PanelState::Expanded, selection_panel: PanelState::Collapsed, time_panel }
}

/// The unit of `eta` over the run's tasks, as the plots name it: N·m when every task is a pure
/// moment, N when none is, else `N or N·m`.
#[must_use]
pub fn eta_unit(record: &RunRecord) -> &'static str {
    let pitches: Vec<bool> =
        record.cases.iter().flat_map(|c| c.poses.iter().map(|p| p.problem.task.pitch_m.is_none())).collect();
    if !pitches.is_empty() && pitches.iter().all(|&m| m) {
        "N·m"
    } else if pitches.iter().all(|&m| !m) {
        "N"
    } else {
        "N or N·m"
    }
}

/// A recording id unique per written recording (`<scenario>-<ms>-<ns><pid><n>`), so that two runs
/// (or a run and its replay) opened together stay two recordings; nothing else in the recording
/// depends on it.
#[must_use]
pub fn unique_recording_id(record: &RunRecord) -> String {
    unique_id(&case_part(&record.scenario.name), record.created_unix_ms)
}

/// `<prefix>-<ms>-<ns><pid><n>`: the creation time (ms), the clock's nanoseconds, the process
/// id and a counter of the process.
pub(crate) fn unique_id(prefix: &str, created_unix_ms: u64) -> String {
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
    let ms = if created_unix_ms > 0 { u128::from(created_unix_ms) } else { now.as_millis() };
    format!("{prefix}-{ms}-{:09}{:x}{n}", now.subsec_nanos(), std::process::id())
}

/// The harness version written into the recording's properties.
pub const HARNESS_VERSION: &str = env!("CARGO_PKG_VERSION");

fn builder(record: &RunRecord) -> RecordingStreamBuilder {
    let mut b = RecordingStreamBuilder::new(APPLICATION_ID)
        .recording_id(unique_recording_id(record))
        // a fixed recording id switches the properties (name, start time) off: on again
        .send_properties(true)
        .recording_name(record.scenario.name.clone());
    if record.created_unix_ms > 0 {
        let ns = i64::try_from(record.created_unix_ms).unwrap_or(i64::MAX / 1_000_000).saturating_mul(1_000_000);
        b = b.recording_started(rerun::components::Timestamp::from(ns));
    }
    b
}

/// The recording's own properties (`__properties/scenario`): the scenario's name and file and
/// the harness version (the name is also the recording name).
fn log_properties(rec: &RecordingStream, record: &RunRecord) -> Result<(), RerunError> {
    use rerun::components::Text;
    rec.send_property(
        "scenario",
        &rerun::AnyValues::default()
            .with_component::<Text>("name", [record.scenario.name.clone()])
            .with_component::<Text>("file", [record.scenario.file.clone()])
            .with_component::<Text>("harness_version", [HARNESS_VERSION.to_string()]),
    )?;
    Ok(())
}

fn arrows(origins: Vec<[f32; 3]>, vectors: Vec<[f32; 3]>, labels: Vec<String>, rgba: [u8; 4]) -> rerun::Arrows3D {
    rerun::Arrows3D::from_vectors(vectors)
        .with_origins(origins)
        .with_labels(labels)
        .with_colors([col(rgba)])
        .with_radii([rerun::components::Radius::new_ui_points(FORCE_ARROW_UI)])
}

/// A simulated force below this has no label, N (every check starts at rest with none).
pub const SIM_LABEL_MIN_N: f64 = 1e-6;

/// Gap on `sim_time` between two checks, s.
pub const SIM_GAP_S: f64 = 0.01;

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
fn set_pose_time(rec: &RecordingStream, axis: &MotionAxis, pose: &grasp_record::PoseRecord) {
    rec.set_time_sequence("pose", pose.index as i64);
    rec.set_time_sequence(axis.timeline, axis.at(pose.s));
}

/// The text-log line and level of a verdict, as `results.json` judges it
/// ([`grasp_record::drawing::verdict_line`]): a pass is INFO, a non-pass the scenario expects
/// (documented) WARN, any other ERROR.
#[must_use]
pub fn verdict_line(case: &str, check: &str, v: &grasp_record::VerdictRecord) -> (String, rerun::TextLogLevel) {
    let (text, level) = drawing::verdict_line(case, check, v);
    (text, text_log_level(level))
}

fn text_log_level(level: drawing::LogLevel) -> rerun::TextLogLevel {
    match level {
        drawing::LogLevel::Info => rerun::TextLogLevel::INFO.into(),
        drawing::LogLevel::Warn => rerun::TextLogLevel::WARN.into(),
        drawing::LogLevel::Error => rerun::TextLogLevel::ERROR.into(),
    }
}

/// Logs one simulation check starting at `t0` on `sim_time`; returns where the next one starts.
///
/// A pose check `k` is drawn only at pose `k`: its entities (shapes included) are logged on
/// `pose` = k and cleared (recursively) at pose k + 1, and on `sim_time` cleared when it ends.
/// A rollout is on `sim_time` only. Passing pose checks are not listed in `verdicts`.
fn log_check(
    rec: &RecordingStream,
    case: &grasp_record::CaseRecord,
    scene: &grasp_record::SceneRecord,
    check: &grasp_record::SimCheckRecord,
    axis: &MotionAxis,
    view: &CaseView,
    t0: f64,
) -> Result<f64, RerunError> {
    let scale = &view.scale;
    let label_view = view.label_view();
    let at = check.pose.and_then(|k| case.poses.iter().find(|q| q.index == k));
    let root = format!("world/{}", case_part(&case.id));
    let name = drawing::check_name(check);
    let p = format!("{root}/sim/{name}");
    let set_time = |t_s: f64| {
        rec.reset_time();
        if let Some(pose) = at {
            set_pose_time(rec, axis, pose);
        }
        rec.set_duration_secs("sim_time", t0 + t_s);
    };
    set_time(0.0);
    log_shapes(rec, false, &format!("{p}/object/shape"), &scene.object.shapes, SIM, 0.0)?;
    let mut end = 0.0_f64;
    let last = check.steps.len().saturating_sub(1);
    for (i, step) in check.steps.iter().enumerate() {
        set_time(step.t_s);
        end = end.max(step.t_s);
        rec.log(format!("{p}/object"), &transform(&step.world_from_body))?;
        let scaled = |f: [f64; 3]| f.map(|x| x * scale.force_m_per_n);
        // ending at the point of application, as the model's arrows end at their contacts
        let ending = |point: [f64; 3], f: [f64; 3]| {
            let v = scaled(f);
            (f3([0, 1, 2].map(|i| point[i] - v[i])), f3(v))
        };
        let magnitude = |f: [f64; 3]| (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
        let a = &step.applied;
        let e = &step.environment_contacts;
        // (name, point, force, applied by the harness)
        type SimArrow<'a> = (&'a str, [f64; 3], [f64; 3], bool);
        let drawn: Vec<SimArrow<'_>> = a
            .iter()
            .map(|x| (x.name.as_str(), x.point_world_m, x.force_world_n, true))
            .chain(e.iter().map(|x| (x.name.as_str(), x.point_world_m, x.force_world_n, false)))
            .collect();
        // the labels of both groups kept clear of each other, beyond the arrows' tails
        let centre = step.world_from_body.transform_point(scale.object.center());
        let placed = drawing::place_labels(
            &drawn
                .iter()
                .map(|(name, point, f, _)| {
                    let (tail, v) = ending(*point, *f);
                    drawing::LabelItem {
                        tail_m: tail.map(f64::from),
                        vector_m: v.map(f64::from),
                        fallback: [0, 1, 2].map(|i| point[i] - centre[i]),
                        chars: name.len() + 8,
                    }
                })
                .collect::<Vec<_>>(),
            scale.size_m,
            label_view.as_ref(),
            &[],
        );
        for (group, applied, color) in [("applied", true, FINGER_FORCE), ("environment", false, SIM_ENV_FORCE)] {
            let mine: Vec<(&SimArrow<'_>, &[f64; 3])> =
                drawn.iter().zip(&placed).filter(|(d, _)| d.3 == applied).collect();
            let (o, v): (Vec<_>, Vec<_>) = mine.iter().map(|(d, _)| ending(d.1, d.2)).unzip();
            rec.log(format!("{p}/{group}"), &arrows(o, v, Vec::new(), color))?;
            // labelled at the check's last step only (what the pose timeline shows; labels at
            // every step doubled the recording), and a zero force has none
            if i != last {
                continue;
            }
            let shown: Vec<_> = mine.iter().filter(|(d, _)| magnitude(d.2) > SIM_LABEL_MIN_N).collect();
            // one labels entity per case for every check (an entity per check doubled the
            // recording's size), emptied when the check ends
            rec.log(
                format!("{root}/sim/labels/{group}"),
                &labels(
                    shown.iter().map(|(d, at)| (**at, format!("{} {} N", d.0, drawing::fmt3(magnitude(d.2))))),
                    vec![col(color)],
                ),
            )?;
        }
    }
    if let Some(v) = &check.verdict {
        if drawing::verdict_listed(check, v) {
            rec.reset_time();
            // a rollout's line: at the pose nearest to the zero crossing it checks (else the first)
            if let Some(pose) = at.or_else(|| rollout_pose(case)) {
                set_pose_time(rec, axis, pose);
            }
            rec.set_duration_secs("sim_time", t0 + end);
            let (text, level) = verdict_line(&case.id, &name, v);
            rec.log("verdicts", &rerun::TextLog::new(text).with_level(level))?;
        }
    }
    // gone when the check has ended (sim_time) and at the next pose (pose)
    rec.reset_time();
    if let Some(next) = check.pose.and_then(|k| case.poses.iter().find(|q| q.index == k + 1)) {
        set_pose_time(rec, axis, next);
    }
    rec.set_duration_secs("sim_time", t0 + end + SIM_GAP_S / 2.0);
    rec.log(p, &rerun::Clear::recursive())?;
    for group in ["applied", "environment"] {
        rec.log(format!("{root}/sim/labels/{group}"), &labels(std::iter::empty(), Vec::new()))?;
    }
    rec.reset_time();
    Ok(t0 + end + SIM_GAP_S)
}

/// The pose nearest to a case's zero crossing of `eta` (the first pose without one).
fn rollout_pose(case: &grasp_record::CaseRecord) -> Option<&grasp_record::PoseRecord> {
    let Some(s0) = case.global.zero_crossing_s else { return case.poses.first() };
    case.poses.iter().min_by(|a, b| (a.s - s0).abs().total_cmp(&(b.s - s0).abs()))
}

/// The tab10 palette (matplotlib's), one hue per variant (assignment of the swept parameters).
pub const TAB10: [[u8; 3]; 10] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
    [188, 189, 34],
    [23, 190, 207],
];

/// The colour of a case's `eta` curve: the variant's tab10 hue, lighter (then darker) for the
/// scene's second (third, ...) task.
#[must_use]
pub fn case_color(variant: usize, task: usize) -> [u8; 4] {
    let [r, g, b] = TAB10[variant % TAB10.len()];
    // 0: the hue; then towards white, towards black, further towards white, ...
    let mix: f64 = [0.0, 0.5, -0.4, 0.75, -0.65][task % 5];
    let shade = |c: u8| {
        let c = f64::from(c);
        (if mix >= 0.0 { c + (255.0 - c) * mix } else { c * (1.0 + mix) }).round() as u8
    };
    [shade(r), shade(g), shade(b), 255]
}

/// The entity of the `eta = 0` line: `eta/zero` (`eta/zero_`, ... should a case be called so).
#[must_use]
pub fn zero_line_entity(record: &RunRecord) -> String {
    let mut name = "zero".to_string();
    while record.cases.iter().any(|c| case_part(&c.id) == name) {
        name.push('_');
    }
    format!("eta/{name}")
}

const ZERO_LINE: [u8; 4] = [200, 200, 200, 255];

/// Logs the static part of a case: the object's, fingers' and supports' shapes.
fn log_case_statics(
    rec: &RecordingStream,
    root: &str,
    scene: &grasp_record::SceneRecord,
    scale: &CaseScale,
) -> Result<(), RerunError> {
    let d = scale.size_m;
    log_shapes(rec, true, &format!("{root}/object/shape"), &scene.object.shapes, OBJECT, 0.0)?;
    for f in &scene.fingers {
        let p = format!("{root}/object/fingers/{}", f.name);
        rec.log_static(p.clone(), &transform(&f.body_from_fingertip))?;
        log_shapes(rec, true, &format!("{p}/shape"), &f.shapes, FINGER, 0.0)?;
        rec.log_static(
            format!("{p}/marker"),
            &rerun::Points3D::new([[0.0f32; 3]])
                .with_radii([rerun::components::Radius::new_ui_points(FINGER_MARKER_UI)])
                .with_colors([col(FINGER)]),
        )?;
    }
    for s in &scene.supports {
        let p = format!("{root}/supports/{}", s.name);
        rec.log_static(p.clone(), &transform(&s.world_from_support))?;
        if s.shapes.is_empty() {
            rec.log_static(
                format!("{p}/axis"),
                &rerun::Arrows3D::from_vectors([[0.0, 0.0, (0.8 * d) as f32]])
                    .with_origins([[0.0, 0.0, (-0.4 * d) as f32]])
                    .with_colors([col(SUPPORT_AXIS)])
                    .with_radii([rerun::components::Radius::new_ui_points(1.5)]),
            )?;
        } else {
            let plane = drawing::plane_size_m(scene, &s.world_from_support);
            log_shapes(rec, true, &format!("{p}/shape"), &s.shapes, SUPPORT, plane)?;
        }
    }
    Ok(())
}

/// The timeline of a timed motion's poses: the time along the profile (SPEC section 12).
const PROFILE_TIMELINE: &str = "profile_time";

/// Colour of the inertial force arrow.
const INERTIAL: [u8; 4] = [148, 103, 189, 255];

/// A timed pose's `t`, `s'`, `s''` and inertial wrench as time series
/// (`timing/<case>/...`), and the inertial force as an arrow from the centre
/// of mass (`world/<case>/object/forces/inertial`); nothing for a
/// quasi-static pose.
fn log_timing(
    rec: &RecordingStream,
    root: &str,
    cp: &str,
    pose: &grasp_record::PoseRecord,
    com_m: [f64; 3],
    scale: &CaseScale,
) -> Result<(), RerunError> {
    let Some(t) = &pose.problem.timing else { return Ok(()) };
    let w = t.inertial_wrench;
    let norm = |a: &[f64]| a.iter().map(|x| x * x).sum::<f64>().sqrt();
    for (name, v) in [
        ("t_s", t.t_s),
        ("s_dot", t.s_dot),
        ("s_ddot", t.s_ddot),
        ("inertial_force_n", norm(&w[..3])),
        ("inertial_moment_nm", norm(&w[3..])),
    ] {
        rec.log(format!("timing/{cp}/{name}"), &rerun::Scalars::new([v]))?;
    }
    if let Some(a) = drawing::inertial_arrow(pose, com_m, scale) {
        rec.log(
            format!("{root}/object/forces/inertial"),
            &rerun::Arrows3D::from_vectors([f3(a.vector_m)])
                .with_origins([f3(a.origin_m)])
                .with_colors([col(INERTIAL)])
                .with_radii([rerun::components::Radius::new_ui_points(FORCE_ARROW_UI)])
                .with_labels([a.label])
                .with_show_labels(true),
        )?;
    }
    Ok(())
}

/// Logs one pose of a case in `{b}`: the object's pose, the contact frames, the force arrows and
/// the task screw.
fn log_pose(
    rec: &RecordingStream,
    root: &str,
    task: &str,
    pose: &grasp_record::PoseRecord,
    scale: &CaseScale,
    label_view: Option<&drawing::LabelView>,
) -> Result<(), RerunError> {
    rec.log(format!("{root}/object"), &transform(&pose.world_from_body))?;
    let axis = scale.frame_axis_m() as f32;
    for c in pose.problem.fingers.iter().chain(&pose.problem.environment) {
        let p = format!("{root}/object/contacts/{}", c.name);
        rec.log(p.clone(), &transform(&c.body_from_contact))?;
        rec.log(
            format!("{p}/axes"),
            &rerun::Arrows3D::from_vectors([[axis, 0.0, 0.0], [0.0, axis, 0.0], [0.0, 0.0, axis]])
                .with_colors(FRAME_AXES.map(col))
                .with_radii([rerun::components::Radius::new_ui_points(FRAME_AXIS_UI)]),
        )?;
    }
    let all = drawing::force_arrows_seen_from(pose, scale, label_view);
    for (group, finger) in [("fingers", true), ("environment", false)] {
        let mine: Vec<&drawing::ForceArrow> = all.iter().filter(|a| a.finger == finger).collect();
        // finger forces red; support reactions coloured by their contact's mode (sticking blue)
        let colors: Vec<rerun::Color> =
            mine.iter().map(|a| col(if a.finger { FINGER_FORCE } else { drawing::mode_rgba(a.mode) })).collect();
        let p = format!("{root}/object/forces/{group}");
        rec.log(
            p.clone(),
            &rerun::Arrows3D::from_vectors(mine.iter().map(|a| f3(a.vector_m)))
                .with_origins(mine.iter().map(|a| f3(a.tail_m)))
                .with_colors(colors.clone())
                .with_radii([rerun::components::Radius::new_ui_points(FORCE_ARROW_UI)]),
        )?;
        // the labels beyond the arrows' tails, clear of each other (drawing::place_labels)
        rec.log(format!("{p}/labels"), &labels(mine.iter().map(|a| (a.label_at_m, a.label.clone())), colors))?;
    }
    let marks = drawing::mode_marks(pose);
    rec.log(
        format!("{root}/object/modes"),
        &rerun::Points3D::new(marks.iter().map(|m| f3(m.contact_m)))
            .with_colors(marks.iter().map(|m| col(drawing::mode_rgba(Some(m.mode)))))
            .with_radii([rerun::components::Radius::new_ui_points(MODE_MARK_UI)])
            .with_labels(marks.iter().map(|m| m.label.clone()))
            .with_show_labels(true),
    )?;
    let t = drawing::task_drawing(pose, task, scale);
    let ts = format!("{root}/object/task_screw");
    let strips: Vec<Vec<[f32; 3]>> = t.line_m.iter().map(|l| vec![f3(l[0]), f3(l[1])]).collect();
    rec.log(
        format!("{ts}/line"),
        &rerun::LineStrips3D::new(strips)
            .with_colors([col(TASK)])
            .with_radii([rerun::components::Radius::new_ui_points(1.0)]),
    )?;
    let curl: Vec<Vec<[f32; 3]>> =
        if t.curl_m.is_empty() { Vec::new() } else { vec![t.curl_m.iter().map(|p| f3(*p)).collect()] };
    rec.log(
        format!("{ts}/curl"),
        &rerun::LineStrips3D::new(curl)
            .with_colors([col(TASK)])
            .with_radii([rerun::components::Radius::new_ui_points(FORCE_ARROW_UI)]),
    )?;
    let (head_o, head_v): (Vec<[f32; 3]>, Vec<[f32; 3]>) = t.curl_head_m.iter().map(|(o, v)| (f3(*o), f3(*v))).unzip();
    rec.log(
        format!("{ts}/curl/head"),
        &arrows(head_o, head_v, Vec::new(), TASK)
            .with_radii([rerun::components::Radius::new_ui_points(2.0 * FORCE_ARROW_UI)]),
    )?;
    rec.log(format!("{ts}/direction"), &arrows(vec![f3(t.point_m)], vec![f3(t.arrow_m)], Vec::new(), TASK))?;
    // the label where the drawing puts it (a moment's at its curl's head, a force's at its
    // arrow's tip), where the other labels keep clear of it
    rec.log(format!("{ts}/label"), &labels(std::iter::once((t.label_at_m, t.label.clone())), vec![col(TASK)]))?;
    Ok(())
}

/// Points carrying text labels (the dot under each label is small): shown whatever their count.
fn labels(items: impl Iterator<Item = ([f64; 3], String)>, colors: Vec<rerun::Color>) -> rerun::Points3D {
    let (at, text): (Vec<[f32; 3]>, Vec<String>) = items.map(|(p, t)| (f3(p), t)).unzip();
    rerun::Points3D::new(at)
        .with_labels(text)
        .with_colors(colors)
        .with_radii([rerun::components::Radius::new_ui_points(LABEL_DOT_UI)])
        .with_show_labels(true)
}

/// Logs the chains of a pose in the world (`<root>/arms/<finger>/links`, `/joints`,
/// `/fingertip`): links as one line strip from the first joint through every joint to the
/// fingertip, the joints as points labelled with their torque and the limit it reaches (those
/// joints red), the fingertip labelled where the pose is out of reach (and drawn red there).
fn log_chains(
    rec: &RecordingStream,
    root: &str,
    pose: &grasp_record::PoseRecord,
    scale: &CaseScale,
    label_view: Option<&drawing::LabelView>,
) -> Result<(), RerunError> {
    for c in drawing::chain_drawings_seen_from(pose, scale, label_view) {
        let p = format!("{root}/arms/{}", c.finger);
        rec.log(
            format!("{p}/links"),
            &rerun::LineStrips3D::new([c.links_m.iter().map(|x| f3(*x)).collect::<Vec<_>>()])
                .with_colors([col(if c.unreachable { UNREACHABLE } else { ARM })])
                .with_radii([rerun::components::Radius::new_ui_points(ARM_LINK_UI)]),
        )?;
        let colors: Vec<rerun::Color> =
            c.joints.iter().map(|j| col(if j.binding.is_some() { BINDING } else { ARM_JOINT })).collect();
        rec.log(
            format!("{p}/joints"),
            &rerun::Points3D::new(c.joints.iter().map(|j| f3(j.at_m)))
                .with_colors(colors.clone())
                .with_radii([rerun::components::Radius::new_ui_points(ARM_JOINT_UI)]),
        )?;
        // the labels a little away from the joints, away from the object
        rec.log(
            format!("{p}/joints/labels"),
            &labels(c.joints.iter().map(|j| (j.label_at_m, j.label.clone())), colors),
        )?;
        rec.log(
            format!("{p}/fingertip"),
            &rerun::Points3D::new([f3(c.fingertip_m)])
                .with_colors([col(if c.unreachable { UNREACHABLE } else { FINGER })])
                .with_radii([rerun::components::Radius::new_ui_points(ARM_JOINT_UI)])
                .with_labels([if c.unreachable { c.fingertip_label.clone() } else { String::new() }])
                .with_show_labels(c.unreachable),
        )?;
    }
    Ok(())
}

/// Logs the whole run into a recording stream (its default blueprint included).
pub fn log_run(rec: &RecordingStream, record: &RunRecord) -> Result<(), RerunError> {
    blueprint::send(rec, &layout(record), &record.scenario.name)?;
    log_properties(rec, record)?;
    rec.log_static("world", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
    let mut doc = format!("# {}\n\n", record.scenario.name);
    if let Some(d) = &record.scenario.description {
        doc.push_str(&format!("{d}\n\n"));
    }
    doc.push_str(&format!("file: `{}`\n\n", record.scenario.file));
    if let Some(src) = &record.scenario.source {
        doc.push_str(&format!("```toml\n{src}\n```\n"));
    }
    rec.log_static("scenario", &rerun::TextDocument::from_markdown(doc))?;
    // the checks follow each other on `sim_time`: each starts where the previous one ended
    let mut sim_t0 = 0.0;
    let axis = MotionAxis::of(record);
    // the eta = 0 line, from the first to the last pose of the motion
    let zero = zero_line_entity(record);
    rec.log_static(
        zero.clone(),
        &rerun::SeriesLines::new().with_names(["eta = 0"]).with_colors([col(ZERO_LINE)]).with_widths([1.0]),
    )?;
    let mut ends: Vec<&grasp_record::PoseRecord> = Vec::new();
    if let Some(c) = record.cases.first() {
        ends.extend(c.poses.first().into_iter().chain(c.poses.last()));
    }
    for pose in ends {
        set_pose_time(rec, &axis, pose);
        rec.log(zero.clone(), &rerun::Scalars::new([0.0]))?;
    }
    rec.reset_time();
    for case in &record.cases {
        let cp = case_part(&case.id);
        let root = format!("world/{cp}");
        let Some(scene) = record.scenario.variants.get(case.variant) else { continue };
        let view = CaseView::of(scene, case);
        let scale = view.scale;
        // the labels are kept apart as the blueprint's camera sees them
        let label_view = view.label_view();
        rec.reset_time();
        log_case_statics(rec, &root, scene, &scale)?;
        let task = scene.tasks.iter().position(|t| *t == case.task).unwrap_or(0);
        rec.log_static(
            format!("eta/{cp}"),
            &rerun::SeriesLines::new()
                .with_names([case.id.clone()])
                .with_colors([col(case_color(case.variant, task))])
                .with_widths([2.0]),
        )?;
        for pose in &case.poses {
            set_pose_time(rec, &axis, pose);
            if let Some(t) = &pose.problem.timing {
                rec.set_duration_secs(PROFILE_TIMELINE, t.t_s);
            }
            log_pose(rec, &root, &case.task, pose, &scale, label_view.as_ref())?;
            log_chains(rec, &root, pose, &scale, label_view.as_ref())?;
            if let Some(eta) = pose.solution.eta {
                rec.log(format!("eta/{cp}"), &rerun::Scalars::new([eta]))?;
            }
            log_timing(rec, &root, &cp, pose, scene.object.center_of_mass_m, &scale)?;
            if let Some(line) = drawing::pose_line(&case.id, pose) {
                rec.log("verdicts", &rerun::TextLog::new(line).with_level(text_log_level(drawing::LogLevel::Warn)))?;
            }
        }
        if let Some(sim) = &case.simulation {
            for check in &sim.checks {
                sim_t0 = log_check(rec, case, scene, check, &axis, &view, sim_t0)?;
            }
        }
    }
    rec.reset_time();
    Ok(())
}

/// Writes `path` (first as `.<name>.partial` beside it, renamed when complete).
pub fn write_rrd(path: &Path, record: &RunRecord) -> Result<PathBuf, RerunError> {
    let name = path.file_name().map_or_else(|| "run.rrd".into(), |n| n.to_string_lossy().to_string());
    let partial = path.with_file_name(format!(".{name}.partial"));
    {
        let rec = builder(record).save(&partial)?;
        log_run(&rec, record)?;
        rec.flush_blocking()
            .map_err(|e| RerunError::Flush { path: partial.display().to_string(), message: e.to_string() })?;
    }
    std::fs::rename(&partial, path).map_err(|source| RerunError::Io { path: path.display().to_string(), source })?;
    Ok(path.to_path_buf())
}

/// Streams the run to a Rerun viewer it starts (`rerun` must be on `PATH`,
/// version [`RERUN_VERSION`]); fails when no viewer can be started.
pub fn spawn(record: &RunRecord) -> Result<(), RerunError> {
    let rec = builder(record).spawn()?;
    log_run(&rec, record)?;
    rec.flush_blocking().map_err(|e| RerunError::Flush { path: "viewer".into(), message: e.to_string() })?;
    Ok(())
}
