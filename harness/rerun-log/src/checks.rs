//! The simulation checks: the simulated object, the forces applied and resolved, the verdict log.

use grasp_record::drawing::{self};
use rerun::RecordingStream;

use crate::shapes::log_shapes;
use crate::style::{
    arrows, case_part, col, f3, labels, transform, verdict_color, with_alpha, FINGER_FORCE, SIM, SIM_ENV_FORCE,
};
use crate::timeline::{set_pose_time, MotionAxis};
use crate::view::CaseView;
use crate::RerunError;

/// A simulated force below this has no label, N (every check starts at rest with none).
pub const SIM_LABEL_MIN_N: f64 = 1e-6;

/// The size of a passing pose's mark on the `eta` curve (Rerun's marker size, ui points).
pub const PASS_MARK_SIZE: f32 = 1.5;

/// The size of a non-passing pose's mark on the `eta` curve.
pub const NON_PASS_MARK_SIZE: f32 = 5.0;

/// Gap on `sim_time` between two checks, s.
pub const SIM_GAP_S: f64 = 0.01;

/// The text-log line and level of a verdict, as `results.json` judges it
/// ([`grasp_record::drawing::verdict_line`]): a pass is INFO, a non-pass the scenario expects
/// (documented) WARN, any other ERROR.
#[must_use]
pub fn verdict_line(case: &str, check: &str, v: &grasp_record::VerdictRecord) -> (String, rerun::TextLogLevel) {
    let (text, level) = drawing::verdict_line(case, check, v);
    (text, text_log_level(level))
}

pub(crate) fn text_log_level(level: drawing::LogLevel) -> rerun::TextLogLevel {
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
pub(crate) fn log_check(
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
    // the simulated object in its verdict's colour: passed, documented, not as expected
    let body_color = check.verdict.as_ref().map_or(SIM, |v| with_alpha(verdict_color(v), SIM[3]));
    log_shapes(rec, false, &format!("{p}/object/shape"), &scene.object.shapes, body_color, 0.0)?;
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
        if let (Some(v), true) = (&check.verdict, i == last) {
            // the verdict above the object, in its colour
            let above = [centre[0], centre[1], centre[2] + 0.6 * scale.size_m];
            let text = drawing::verdict_label(&name, v);
            rec.log(
                format!("{root}/sim/labels/verdict"),
                &labels([(above, text)].into_iter(), vec![col(verdict_color(v))]),
            )?;
            log_unmodelled(rec, &p, v)?;
        }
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
    for group in ["applied", "environment", "verdict"] {
        rec.log(format!("{root}/sim/labels/{group}"), &labels(std::iter::empty(), Vec::new()))?;
    }
    rec.reset_time();
    Ok(t0 + end + SIM_GAP_S)
}

/// A non-passing pose check's contacts the metric does not have where the task motion drives
/// the object into the support (`unmodelled_blocking_world_m` of its figures, world, at the
/// start): what made it disagree, drawn in its verdict's colour at `<check>/unmodelled`,
/// labelled with the force the simulation's unmodelled contacts carried over the window.
fn log_unmodelled(rec: &RecordingStream, p: &str, v: &grasp_record::VerdictRecord) -> Result<(), RerunError> {
    if v.kind == grasp_record::VerdictKind::Pass {
        return Ok(());
    }
    let points: Vec<[f64; 3]> = v.details["unmodelled_blocking_world_m"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|q| {
                    let q = q.as_array()?;
                    Some([q.first()?.as_f64()?, q.get(1)?.as_f64()?, q.get(2)?.as_f64()?])
                })
                .collect()
        })
        .unwrap_or_default();
    if points.is_empty() {
        return Ok(());
    }
    let force_n = v.details["environment"].as_array().and_then(|cs| {
        cs.iter()
            .find(|c| c["mode"] == "unmodelled")
            .and_then(|c| c["sim_force_world_n"].as_array())
            .map(|f| f.iter().filter_map(|x| x.as_f64()).map(|x| x * x).sum::<f64>().sqrt())
    });
    let text = match force_n {
        Some(f) if f > SIM_LABEL_MIN_N => format!("not in the model: blocking, {} N", drawing::fmt3(f)),
        _ => "not in the model: blocking".to_string(),
    };
    let texts: Vec<String> = (0..points.len()).map(|i| if i == 0 { text.clone() } else { String::new() }).collect();
    rec.log(
        format!("{p}/unmodelled"),
        &rerun::Points3D::new(points.iter().map(|q| f3(*q)))
            .with_radii([rerun::components::Radius::new_ui_points(UNMODELLED_MARK_UI)])
            .with_colors([col(verdict_color(v))])
            .with_labels(texts)
            .with_show_labels(true),
    )?;
    Ok(())
}

/// The size of a contact the metric does not have, in the check's view (ui points).
pub const UNMODELLED_MARK_UI: f32 = 7.0;

/// The verdict marks of a case's pose checks on its `eta` curve (`eta/<case>/sim`, a point at
/// the pose's `eta` in its verdict's colour; its style is logged statically by the run).
pub(crate) fn log_verdict_marks(
    rec: &RecordingStream,
    case: &grasp_record::CaseRecord,
    axis: &MotionAxis,
) -> Result<(), RerunError> {
    let Some(sim) = &case.simulation else { return Ok(()) };
    let entity = format!("eta/{}/sim", case_part(&case.id));
    for check in &sim.checks {
        let (Some(k), Some(v)) = (check.pose, &check.verdict) else { continue };
        let Some(pose) = case.poses.iter().find(|q| q.index == k) else { continue };
        let Some(eta) = pose.solution.eta else { continue };
        rec.reset_time();
        set_pose_time(rec, axis, pose);
        // a pass small on the curve, a non-pass large enough to find
        let size = if v.kind == grasp_record::VerdictKind::Pass { PASS_MARK_SIZE } else { NON_PASS_MARK_SIZE };
        let mark = rerun::SeriesPoints::new().with_colors([col(verdict_color(v))]).with_marker_sizes([size]);
        rec.log(entity.clone(), &[&rerun::Scalars::new([eta]) as &dyn rerun::AsComponents, &mark])?;
    }
    rec.reset_time();
    Ok(())
}

/// The pose nearest to a case's zero crossing of `eta` (the first pose without one).
pub(crate) fn rollout_pose(case: &grasp_record::CaseRecord) -> Option<&grasp_record::PoseRecord> {
    let Some(s0) = case.global.zero_crossing_s else { return case.poses.first() };
    case.poses.iter().min_by(|a, b| (a.s - s0).abs().total_cmp(&(b.s - s0).abs()))
}
