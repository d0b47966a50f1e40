//! The recording's look: sizes in ui points, colours, and the small helpers every entity uses.

use grasp_record::TransformRecord;
use rerun::RecordingStream;

use crate::RerunError;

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

/// The entity-path part of a case id.
#[must_use]
pub fn case_part(id: &str) -> String {
    id.chars().map(|c| if c.is_ascii_alphanumeric() || "_.-".contains(c) { c } else { '_' }).collect()
}

pub(crate) fn f3(v: [f64; 3]) -> [f32; 3] {
    v.map(|x| x as f32)
}

pub(crate) fn quat(t: &TransformRecord) -> rerun::Quaternion {
    rerun::Quaternion::from_xyzw(t.rotation_xyzw.map(|x| x as f32))
}

pub(crate) fn transform(t: &TransformRecord) -> rerun::Transform3D {
    rerun::Transform3D::from_translation_rotation(f3(t.translation_m), quat(t))
}

pub(crate) const OBJECT: [u8; 4] = [140, 153, 178, 110];

pub(crate) const FINGER: [u8; 4] = [230, 153, 51, 255];

pub(crate) const SUPPORT: [u8; 4] = [170, 170, 170, 255];

pub(crate) const SUPPORT_AXIS: [u8; 4] = [150, 150, 150, 255];

pub(crate) const SIM: [u8; 4] = [204, 77, 204, 150];

pub(crate) const FINGER_FORCE: [u8; 4] = [230, 25, 25, 255];

pub(crate) const TASK: [u8; 4] = [25, 178, 51, 255];

pub(crate) const ARM: [u8; 4] = [150, 165, 195, 255];

pub(crate) const ARM_JOINT: [u8; 4] = [215, 220, 230, 255];

pub(crate) const BINDING: [u8; 4] = [230, 25, 25, 255];

pub(crate) const UNREACHABLE: [u8; 4] = [230, 60, 60, 255];

/// The simulation's environment contact forces (the model's support reactions are blue).
pub(crate) const SIM_ENV_FORCE: [u8; 4] = [0, 190, 180, 255];

/// The contact frames' t, o, n axes: muted red, green, blue (the forces are saturated).
pub(crate) const FRAME_AXES: [[u8; 4]; 3] = [[220, 120, 120, 255], [120, 200, 120, 255], [120, 140, 230, 255]];

pub(crate) fn col([r, g, b, a]: [u8; 4]) -> rerun::Color {
    rerun::Color::from_unmultiplied_rgba(r, g, b, a)
}

pub(crate) fn put(
    rec: &RecordingStream,
    static_: bool,
    path: String,
    a: &dyn rerun::AsComponents,
) -> Result<(), RerunError> {
    if static_ {
        rec.log_static(path, a)?;
    } else {
        rec.log(path, a)?;
    }
    Ok(())
}

pub(crate) fn arrows(
    origins: Vec<[f32; 3]>,
    vectors: Vec<[f32; 3]>,
    labels: Vec<String>,
    rgba: [u8; 4],
) -> rerun::Arrows3D {
    rerun::Arrows3D::from_vectors(vectors)
        .with_origins(origins)
        .with_labels(labels)
        .with_colors([col(rgba)])
        .with_radii([rerun::components::Radius::new_ui_points(FORCE_ARROW_UI)])
}

/// Points carrying text labels (the dot under each label is small): shown whatever their count.
pub(crate) fn labels(items: impl Iterator<Item = ([f64; 3], String)>, colors: Vec<rerun::Color>) -> rerun::Points3D {
    let (at, text): (Vec<[f32; 3]>, Vec<String>) = items.map(|(p, t)| (f3(p), t)).unzip();
    rerun::Points3D::new(at)
        .with_labels(text)
        .with_colors(colors)
        .with_radii([rerun::components::Radius::new_ui_points(LABEL_DOT_UI)])
        .with_show_labels(true)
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

pub(crate) const ZERO_LINE: [u8; 4] = [200, 200, 200, 255];

/// Colour of a simulation verdict that passed: the marker on the `eta` curve and the simulated object.
pub(crate) const VERDICT_PASS: [u8; 4] = [44, 160, 44, 255];
/// Colour of a non-pass the scenario documents (expects).
pub(crate) const VERDICT_DOCUMENTED: [u8; 4] = [255, 165, 0, 255];
/// Colour of a non-pass the scenario does not expect.
pub(crate) const VERDICT_UNEXPECTED: [u8; 4] = [230, 25, 25, 255];

/// The colour of a verdict: passed, documented, or not as expected (as the verdict log's levels).
#[must_use]
pub(crate) fn verdict_color(v: &grasp_record::VerdictRecord) -> [u8; 4] {
    if v.kind == grasp_record::VerdictKind::Pass {
        VERDICT_PASS
    } else if v.as_expected {
        VERDICT_DOCUMENTED
    } else {
        VERDICT_UNEXPECTED
    }
}

/// `color` with opacity `alpha`.
#[must_use]
pub(crate) fn with_alpha(color: [u8; 4], alpha: u8) -> [u8; 4] {
    [color[0], color[1], color[2], alpha]
}

/// Colour of the inertial force arrow.
pub(crate) const INERTIAL: [u8; 4] = [148, 103, 189, 255];
