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
//! `[A-Za-z0-9_.-]` replaced by `_`, e.g. `x_c_0.05_turn`):
//!
//! | path | what | timeline |
//! | --- | --- | --- |
//! | `__properties` | the recording's name (the scenario's) and start time (the run's) | static |
//! | `__properties/scenario` | `name`, `file`, `harness_version` (text) | static |
//! | `world` | `ViewCoordinates` right-handed, z up | static |
//! | `scenario` | `TextDocument`: the scenario file | static |
//! | `world/<case>/object` | `Transform3D` world_from_body | `pose` |
//! | `world/<case>/object/shape` | the object's shapes (`Boxes3D`, `Ellipsoids3D`, `Cylinders3D`, `Capsules3D`, `Mesh3D`) in `{b}` | static |
//! | `world/<case>/object/fingers/<finger>` | `Transform3D` body_from_fingertip, and `/shape` | static |
//! | `world/<case>/object/contacts/<contact>` | `Transform3D` body_from_contact and `TransformAxes3D` (t, o, n = x, y, z) | `pose` |
//! | `world/<case>/object/forces/fingers` | `Arrows3D`: optimal finger forces in `{b}`, 0.01 m/N, from the contact points | `pose` |
//! | `world/<case>/object/forces/environment` | `Arrows3D`: support reactions, same scale | `pose` |
//! | `world/<case>/object/task_screw/axis` | `LineStrips3D`: the task screw's axis through `q` | `pose` |
//! | `world/<case>/object/task_screw/direction` | `Arrows3D`: `l` at `q`, labelled with `eta` | `pose` |
//! | `world/<case>/supports/<support>` | `Transform3D` world_from_support, and `/shape` (ground: a 1 m square; joints: an axis arrow) | static |
//! | `world/<case>/sim/<check>/object` | `Transform3D` of the simulated object (`<check>` is `pose_<k>` or `rollout`), and `/shape`; a pose check only at pose `k` (a recursive `Clear` of `sim/pose_<k>` at pose `k + 1`), each check cleared on `sim_time` when it ends | `sim_time` (and `pose` for pose checks) |
//! | `world/<case>/sim/<check>/applied` | `Arrows3D`: forces the harness applies, world, 0.01 m/N | `sim_time` |
//! | `world/<case>/sim/<check>/environment` | `Arrows3D`: environment contact forces, world | `sim_time` |
//! | `eta/<case>` | `Scalars`: the local `eta` (`SeriesLines` named by the case id, coloured by [`case_color`]: a tab10 hue per variant, a lighter shade for a second task) | `pose`, motion coordinate |
//! | `eta/zero` | `Scalars` 0 at the first and the last pose: the `eta = 0` line | `pose`, motion coordinate |
//! | `verdicts` | `TextLog`: the non-passing simulation verdicts (WARN where the scenario expects them, ERROR where not), the rollouts' verdicts (a pass INFO) and the non-optimal poses (WARN) | `pose` |
//!
//! Timelines: `pose` (sequence: the pose index), the motion coordinate `s`
//! ([`S_MDEG`]: millidegrees where the motion turns, else [`S_UM`]:
//! micrometres; a sequence, since Rerun 0.36's time-series x axis is a
//! timeline and timelines are integers or times; every entity on `pose` is
//! on it too) and `sim_time` (duration, s:
//! the checks one after the other, each starting [`SIM_GAP_S`] after the
//! previous one ended, in case order). The default [`blueprint`]: a 3D
//! view per case in tabs on the left; the `eta` curves over the verdict log
//! (and the scenario's text, when it has a description) on the right; the
//! time panel on the motion coordinate.
#![warn(missing_docs)]

mod gws;

pub use gws::{write_gws_rrd, GWS_RRD_FILE_NAME};

use std::path::{Path, PathBuf};

use grasp_record::{Geometry, RunRecord, ShapeRecord, TransformRecord};
use rerun::blueprint::{
    Blueprint, ContainerLike, Horizontal, Spatial3DView, Tabs, TextDocumentView, TextLogView, TimePanel,
    TimeSeriesView, Vertical,
};
use rerun::{RecordingStream, RecordingStreamBuilder};

/// The application id of every recording.
pub const APPLICATION_ID: &str = "grasp-harness";
/// The Rerun SDK version these recordings are written with; the viewer must be the same version.
pub const RERUN_VERSION: &str = "0.36.3";
/// File name of the recording in a run's output directory.
pub const RRD_FILE_NAME: &str = "run.rrd";
/// Length of a force arrow per newton, m/N.
pub const FORCE_SCALE_M_PER_N: f64 = 0.01;
/// Length of the contact-frame axes, m.
pub const AXIS_LENGTH_M: f32 = 0.02;
/// Half-length of the drawn task-screw axis, m.
pub const SCREW_HALF_LENGTH_M: f64 = 0.2;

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

const OBJECT: [u8; 4] = [140, 153, 178, 200];
const FINGER: [u8; 4] = [230, 153, 51, 230];
const SUPPORT: [u8; 4] = [102, 102, 102, 128];
const SIM: [u8; 4] = [204, 77, 204, 128];
const FINGER_FORCE: [u8; 4] = [230, 25, 25, 255];
const ENV_FORCE: [u8; 4] = [25, 102, 230, 255];
const TASK: [u8; 4] = [25, 178, 51, 255];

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
fn log_shapes(
    rec: &RecordingStream,
    static_: bool,
    path: &str,
    shapes: &[ShapeRecord],
    rgba: [u8; 4],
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
                put(
                    rec,
                    static_,
                    p,
                    &rerun::Mesh3D::new(positions).with_triangle_indices(triangles.clone()).with_albedo_factor(
                        rerun::datatypes::Rgba32::from_unmultiplied_rgba(rgba[0], rgba[1], rgba[2], rgba[3]),
                    ),
                )?
            }
            Geometry::Plane => put(
                rec,
                static_,
                p,
                &rerun::Boxes3D::from_centers_and_sizes([center], [[1.0, 1.0, 0.001]])
                    .with_quaternions([q])
                    .with_colors([color])
                    .with_fill_mode(rerun::FillMode::Solid),
            )?,
        }
    }
    Ok(())
}

/// The default layout: a 3D view per case (tabs: the model at the current pose, its forces, task
/// screw and the pose's simulation check) | the `eta` curves over the verdict log (and the
/// scenario's text, when it has a description); the time panel on the motion coordinate, so that
/// the `eta` plot's x axis is `s`.
#[must_use]
pub fn blueprint(record: &RunRecord) -> Blueprint {
    let views: Vec<ContainerLike> = record
        .cases
        .iter()
        .map(|c| Spatial3DView::new(c.id.clone()).with_origin(format!("world/{}", case_part(&c.id))).into())
        .collect();
    let axis = MotionAxis::of(record);
    let x = if axis.timeline == S_MDEG { "s (millidegrees)" } else { "s (micrometres)" };
    let mut right: Vec<ContainerLike> = vec![
        TimeSeriesView::new(format!("eta (N or N·m) over {x}")).with_origin("eta").into(),
        TextLogView::new("verdicts: non-passes and rollouts").with_origin("verdicts").into(),
    ];
    let mut shares = vec![3.0, 2.0];
    if record.scenario.description.is_some() {
        right.push(TextDocumentView::new(format!("scenario {}", record.scenario.name)).with_origin("scenario").into());
        shares.push(1.5);
    }
    Blueprint::new(Horizontal::new([Tabs::new(views).into(), Vertical::new(right).with_row_shares(shares).into()]))
        .with_time_panel(
            TimePanel::new()
                .with_timeline(axis.timeline)
                .with_play_state(rerun::blueprint::components::PlayState::Paused)
                .with_fps(POSES_PER_SECOND * axis.units_per_pose(record)),
        )
}

/// A recording id unique per written recording (`<scenario>-<ms>-<ns><pid><n>`), so that two runs
/// (or a run and its replay) opened together stay two recordings; nothing else in the recording
/// depends on it.
#[must_use]
pub fn unique_recording_id(record: &RunRecord) -> String {
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.subsec_nanos());
    format!("{}-{}-{nanos:09}{:x}{n}", case_part(&record.scenario.name), record.created_unix_ms, std::process::id())
}

/// The harness version written into the recording's properties.
pub const HARNESS_VERSION: &str = env!("CARGO_PKG_VERSION");

fn builder(record: &RunRecord) -> RecordingStreamBuilder {
    let mut b = RecordingStreamBuilder::new(APPLICATION_ID)
        .recording_id(unique_recording_id(record))
        // a fixed recording id switches the properties (name, start time) off: on again
        .send_properties(true)
        .recording_name(record.scenario.name.clone())
        .with_default_blueprint(blueprint(record));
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
    rerun::Arrows3D::from_vectors(vectors).with_origins(origins).with_labels(labels).with_colors([col(rgba)])
}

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

/// The text-log line and level of a verdict, as `results.json` judges it: a pass is INFO, a
/// non-pass the scenario expects (documented) WARN, any other ERROR.
#[must_use]
pub fn verdict_line(case: &str, check: &str, v: &grasp_record::VerdictRecord) -> (String, rerun::TextLogLevel) {
    if v.kind == "pass" {
        (format!("{case} {check}: pass ({})", v.reason), rerun::TextLogLevel::INFO.into())
    } else {
        let expected = v.expected.as_deref().unwrap_or("pass");
        let level = if v.as_expected { rerun::TextLogLevel::WARN } else { rerun::TextLogLevel::ERROR };
        let how = if v.as_expected { "documented" } else { "not as expected" };
        (format!("{case} {check}: {} ({how}: expected {expected}, got {}): {}", v.kind, v.kind, v.reason), level.into())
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
    t0: f64,
) -> Result<f64, RerunError> {
    let at = check.pose.and_then(|k| case.poses.iter().find(|q| q.index == k));
    let root = format!("world/{}", case_part(&case.id));
    let name = check.pose.map_or("rollout".to_string(), |k| format!("pose_{k}"));
    let p = format!("{root}/sim/{name}");
    let set_time = |t_s: f64| {
        rec.reset_time();
        if let Some(pose) = at {
            set_pose_time(rec, axis, pose);
        }
        rec.set_duration_secs("sim_time", t0 + t_s);
    };
    set_time(0.0);
    log_shapes(rec, false, &format!("{p}/object/shape"), &scene.object.shapes, SIM)?;
    let mut end = 0.0_f64;
    for step in &check.steps {
        set_time(step.t_s);
        end = end.max(step.t_s);
        rec.log(format!("{p}/object"), &transform(&step.world_from_body))?;
        let scaled = |f: [f64; 3]| f3(f.map(|x| x * FORCE_SCALE_M_PER_N));
        let a = &step.applied;
        rec.log(
            format!("{p}/applied"),
            &arrows(
                a.iter().map(|x| f3(x.point_world_m)).collect(),
                a.iter().map(|x| scaled(x.force_world_n)).collect(),
                a.iter().map(|x| x.name.clone()).collect(),
                FINGER_FORCE,
            ),
        )?;
        let e = &step.environment_contacts;
        rec.log(
            format!("{p}/environment"),
            &arrows(
                e.iter().map(|x| f3(x.point_world_m)).collect(),
                e.iter().map(|x| scaled(x.force_world_n)).collect(),
                e.iter().map(|x| x.name.clone()).collect(),
                ENV_FORCE,
            ),
        )?;
    }
    if let Some(v) = &check.verdict {
        let listed = v.kind != "pass" || check.pose.is_none();
        if listed {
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

/// Logs the whole run into a recording stream.
pub fn log_run(rec: &RecordingStream, record: &RunRecord) -> Result<(), RerunError> {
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
        rec.reset_time();
        log_shapes(rec, true, &format!("{root}/object/shape"), &scene.object.shapes, OBJECT)?;
        for f in &scene.fingers {
            let p = format!("{root}/object/fingers/{}", f.name);
            rec.log_static(p.clone(), &transform(&f.body_from_fingertip))?;
            log_shapes(rec, true, &format!("{p}/shape"), &f.shapes, FINGER)?;
        }
        for s in &scene.supports {
            let p = format!("{root}/supports/{}", s.name);
            rec.log_static(p.clone(), &transform(&s.world_from_support))?;
            if s.shapes.is_empty() {
                rec.log_static(
                    format!("{p}/axis"),
                    &rerun::Arrows3D::from_vectors([[0.0, 0.0, 0.1]])
                        .with_origins([[0.0, 0.0, -0.05]])
                        .with_labels([format!("{} ({})", s.name, s.kind)])
                        .with_colors([col(SUPPORT)]),
                )?;
            } else {
                log_shapes(rec, true, &format!("{p}/shape"), &s.shapes, SUPPORT)?;
            }
        }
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
            rec.log(format!("{root}/object"), &transform(&pose.world_from_body))?;
            for c in pose.problem.fingers.iter().chain(&pose.problem.environment) {
                let p = format!("{root}/object/contacts/{}", c.name);
                rec.log(p.clone(), &transform(&c.body_from_contact))?;
                rec.log(p, &rerun::TransformAxes3D::new(AXIS_LENGTH_M))?;
            }
            for (group, contacts, wrenches, color) in [
                ("fingers", &pose.problem.fingers, &pose.solution.fingers, FINGER_FORCE),
                ("environment", &pose.problem.environment, &pose.solution.environment, ENV_FORCE),
            ] {
                let (mut o, mut v, mut l) = (Vec::new(), Vec::new(), Vec::new());
                for w in wrenches.iter() {
                    if let Some(c) = contacts.iter().find(|c| c.name == w.name) {
                        o.push(f3(c.body_from_contact.translation_m));
                        v.push(f3(
                            [w.wrench_body[0], w.wrench_body[1], w.wrench_body[2]].map(|x| x * FORCE_SCALE_M_PER_N)
                        ));
                        l.push(w.name.clone());
                    }
                }
                rec.log(format!("{root}/object/forces/{group}"), &arrows(o, v, l, color))?;
            }
            let s = &pose.problem.task;
            let at = |k: f64| f3([0, 1, 2].map(|i| s.point_m[i] + k * s.direction[i]));
            rec.log(
                format!("{root}/object/task_screw/axis"),
                &rerun::LineStrips3D::new([[at(-SCREW_HALF_LENGTH_M), at(SCREW_HALF_LENGTH_M)]])
                    .with_colors([col(TASK)]),
            )?;
            let label = match pose.solution.eta {
                Some(eta) => format!("eta = {eta:.4}"),
                None => pose.solution.status.clone(),
            };
            rec.log(
                format!("{root}/object/task_screw/direction"),
                &arrows(vec![f3(s.point_m)], vec![f3(s.direction.map(|x| 0.1 * x))], vec![label], TASK),
            )?;
            match pose.solution.eta {
                Some(eta) => rec.log(format!("eta/{cp}"), &rerun::Scalars::new([eta]))?,
                None => rec.log(
                    "verdicts",
                    &rerun::TextLog::new(format!("{} pose {}: {}", case.id, pose.index, pose.solution.status))
                        .with_level(rerun::TextLogLevel::WARN),
                )?,
            }
        }
        if let Some(sim) = &case.simulation {
            for check in &sim.checks {
                sim_t0 = log_check(rec, case, scene, check, &axis, sim_t0)?;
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
