//! A whole run: the scene of each case once, then every pose and every check.

use grasp_record::drawing::{self, CaseScale};
use grasp_record::RunRecord;
use rerun::RecordingStream;

use crate::checks::{log_check, text_log_level};
use crate::layout::layout;
use crate::pose::{log_chains, log_pose, log_timing, zero_line_entity};
use crate::shapes::log_shapes;
use crate::stream::log_properties;
use crate::style::{
    case_color, case_part, col, transform, FINGER, FINGER_MARKER_UI, OBJECT, SUPPORT, SUPPORT_AXIS, ZERO_LINE,
};
use crate::timeline::{set_pose_time, MotionAxis, PROFILE_TIMELINE};
use crate::view::CaseView;
use crate::RerunError;

/// Logs the whole run into a recording stream (its default blueprint included).
pub fn log_run(rec: &RecordingStream, record: &RunRecord) -> Result<(), RerunError> {
    crate::blueprint::send(rec, &layout(record), &record.scenario.name)?;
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
        if case.simulation.is_some() {
            rec.log_static(
                format!("eta/{cp}/sim"),
                &rerun::SeriesPoints::new()
                    .with_names([format!("{} simulated", case.id)])
                    .with_markers([rerun::components::MarkerShape::Circle]),
            )?;
            crate::checks::log_verdict_marks(rec, case, &axis)?;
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

/// Logs the static part of a case: the object's, fingers' and supports' shapes.
pub(crate) fn log_case_statics(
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
