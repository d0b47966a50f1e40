//! One pose of the model: the object, contact frames, forces, task screw, arms, a timed pose's inertial wrench.

use grasp_record::drawing::{self, CaseScale};
use grasp_record::RunRecord;
use rerun::RecordingStream;

use crate::style::{
    arrows, case_part, col, f3, labels, transform, ARM, ARM_JOINT, ARM_JOINT_UI, ARM_LINK_UI, BINDING, FINGER,
    FINGER_FORCE, FORCE_ARROW_UI, FRAME_AXES, FRAME_AXIS_UI, INERTIAL, MODE_MARK_UI, TASK, UNREACHABLE,
};
use crate::RerunError;

/// Logs one pose of a case in `{b}`: the object's pose, the contact frames, the force arrows and
/// the task screw.
pub(crate) fn log_pose(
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

/// Logs the chains of a pose in the world (`<root>/arms/<finger>/links`, `/joints`,
/// `/fingertip`): links as one line strip from the first joint through every joint to the
/// fingertip, the joints as points labelled with their torque and the limit it reaches (those
/// joints red), the fingertip labelled where the pose is out of reach (and drawn red there).
pub(crate) fn log_chains(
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

/// A timed pose's `t`, `s'`, `s''` and inertial wrench as time series
/// (`timing/<case>/...`), and the inertial force as an arrow from the centre
/// of mass (`world/<case>/object/forces/inertial`); nothing for a
/// quasi-static pose.
pub(crate) fn log_timing(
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

/// The entity of the `eta = 0` line: `eta/zero` (`eta/zero_`, ... should a case be called so).
#[must_use]
pub fn zero_line_entity(record: &RunRecord) -> String {
    let mut name = "zero".to_string();
    while record.cases.iter().any(|c| case_part(&c.id) == name) {
        name.push('_');
    }
    format!("eta/{name}")
}
