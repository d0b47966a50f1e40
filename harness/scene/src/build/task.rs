//! `[[task]]`s and `[contact_modes]`: each task's wrench screw (explicit, or
//! defaulted from the motion's segments), its frame, and with modes from the
//! motion its motion twist (given, or the default of a pure force or a pure
//! moment).

use std::collections::HashSet;

use grasp_metric::{Pitch, Twist, MODE_TOLERANCE};
use nalgebra::{Unit, Vector3};

use crate::error::{field_err, FieldError};
use crate::file::{ContactModesFile, ContactModesModelFile, TaskFile};
use crate::limits::MAX_NAME_CHARS;
use crate::model::{ContactModes, TaskFrame, TaskModel};
use crate::motion::Segment;
use crate::resolve::Resolver;

/// A task's or a load's `frame`: `"world"` (the default) or `"body"`.
pub(super) fn frame_of(frame: Option<&str>, at: &str) -> Result<TaskFrame, FieldError> {
    match frame.unwrap_or("world") {
        "world" => Ok(TaskFrame::World),
        "body" => Ok(TaskFrame::Body),
        other => field_err(format!("{at}.frame"), format!("must be \"world\" or \"body\", got {other:?}")),
    }
}

/// `[contact_modes]`: the paper's sticking cones unless `model = "from_motion"`.
pub(super) fn contact_modes_of(file: Option<&ContactModesFile>) -> Result<ContactModes, FieldError> {
    let Some(f) = file else { return Ok(ContactModes::Sticking) };
    let tolerance = f.tolerance.unwrap_or(MODE_TOLERANCE);
    if !(tolerance.is_finite() && tolerance >= 0.0) {
        return field_err(
            "contact_modes.tolerance",
            format!("must be a finite number >= 0 (m per unit of task motion), got {tolerance}"),
        );
    }
    match f.model.unwrap_or(ContactModesModelFile::Sticking) {
        ContactModesModelFile::Sticking if f.tolerance.is_some() => field_err(
            "contact_modes.tolerance",
            "is read only with model = \"from_motion\" (the sticking model has no modes): remove it",
        ),
        ContactModesModelFile::Sticking => Ok(ContactModes::Sticking),
        ContactModesModelFile::FromMotion => Ok(ContactModes::FromMotion { tolerance }),
    }
}

/// Every `[[task]]` (at least one, names unique).
pub(super) fn build_tasks(
    r: &Resolver,
    file: &[TaskFile],
    segments: &[Segment],
    contact_modes: ContactModes,
) -> Result<Vec<TaskModel>, FieldError> {
    if file.is_empty() {
        return field_err(
            "task",
            "give at least one [[task]] (a name; direction, point, pitch default from the motion)",
        );
    }
    let mut tasks = Vec::new();
    let mut task_names = HashSet::new();
    for (i, t) in file.iter().enumerate() {
        let at = format!("task[{i}]");
        if !task_names.insert(t.name.clone()) {
            return field_err(format!("{at}.name"), format!("duplicate task name {:?}", t.name));
        }
        tasks.push(build_task(r, t, &at, segments, contact_modes)?);
    }
    Ok(tasks)
}

/// One task: its name (it names output files), frame, screw and twist.
fn build_task(
    r: &Resolver,
    t: &TaskFile,
    at: &str,
    segments: &[Segment],
    contact_modes: ContactModes,
) -> Result<TaskModel, FieldError> {
    if t.name.is_empty()
        || t.name.contains(['/', '\\', '\0'])
        || t.name == "."
        || t.name == ".."
        || t.name.chars().count() > MAX_NAME_CHARS
    {
        return field_err(
            format!("{at}.name"),
            format!(
                "must be 1 to {MAX_NAME_CHARS} characters, not \".\" or \"..\", with no '/', '\\' or NUL (it names output files)"
            ),
        );
    }
    let frame = frame_of(t.frame.as_deref(), at)?;
    let direction = t.direction.as_ref().map(|d| r.direction(d, &format!("{at}.direction"))).transpose()?;
    let point = t.point.as_ref().map(|p| r.point(p, &format!("{at}.point"))).transpose()?;
    let pitch = t
        .pitch
        .as_ref()
        .map(|p| r.pitch(p, &format!("{at}.pitch")))
        .transpose()?
        .map(|p| p.map_or(Pitch::Infinite, Pitch::Finite));
    if direction.is_some() && pitch.is_none() {
        return field_err(
            format!("{at}.pitch"),
            "is required with an explicit direction: a number (m) or \"inf\" (a pure moment)",
        );
    }
    if direction.is_none() {
        if pitch.is_some() || point.is_some() {
            return field_err(format!("{at}.direction"), "is required when `pitch` or `point` is given");
        }
        if segments.is_empty() {
            return field_err(
                format!("{at}.direction"),
                format!(
                    "task {:?} would take its screw from the motion, and there is no [[motion]] (a static hold): \
                     give `direction` and `pitch` (and `point`)",
                    t.name
                ),
            );
        }
        for (k, g) in segments.iter().enumerate() {
            if matches!(g.twist.pitch, Pitch::Finite(h) if h != 0.0) && g.wrench_pitch.is_none() {
                return field_err(
                    format!("motion[{k}].wrench_pitch"),
                    format!(
                        "task {:?} defaults from the motion, and a general screw motion must state its wrench pitch",
                        t.name
                    ),
                );
            }
        }
    }
    let twist = task_twist(r, t, at)?;
    check_twist(t, at, segments, contact_modes, twist.is_some(), direction, pitch)?;
    Ok(TaskModel { name: t.name.clone(), direction, point_m: point, pitch, frame, twist })
}

/// The task's `twist`, if written: six numbers, not all zero.
fn task_twist(r: &Resolver, t: &TaskFile, at: &str) -> Result<Option<Twist>, FieldError> {
    let Some(tw) = &t.twist else { return Ok(None) };
    let v: Vec<f64> =
        tw.iter().enumerate().map(|(k, x)| r.num(x, &format!("{at}.twist[{k}]"))).collect::<Result<_, _>>()?;
    let twist = Twist::new(Vector3::new(v[0], v[1], v[2]), Vector3::new(v[3], v[4], v[5]));
    if twist.to_vector().norm() == 0.0 {
        return field_err(
            format!("{at}.twist"),
            "is zero: a task motion that moves nothing leaves every contact sticking; remove it (or give the motion)",
        );
    }
    Ok(Some(twist))
}

/// A twist is read with modes from the motion only, and is needed there
/// when the task's wrench pitch (or a defaulted one) is neither 0 nor inf.
fn check_twist(
    t: &TaskFile,
    at: &str,
    segments: &[Segment],
    contact_modes: ContactModes,
    has_twist: bool,
    direction: Option<Unit<Vector3<f64>>>,
    pitch: Option<Pitch>,
) -> Result<(), FieldError> {
    match contact_modes {
        ContactModes::Sticking if has_twist => field_err(
            format!("{at}.twist"),
            "is read only with [contact_modes] model = \"from_motion\": add that, or remove twist",
        ),
        ContactModes::FromMotion { .. } if !has_twist => {
            // the default twist exists for a pure force (h = 0) and a pure moment (h = inf) only
            let pitches: Vec<Option<Pitch>> = match (direction, pitch) {
                (Some(_), p) => vec![p],
                (None, _) => segments
                    .iter()
                    .map(|g| match g.twist.pitch {
                        Pitch::Infinite => Some(Pitch::Finite(0.0)),
                        Pitch::Finite(0.0) => Some(Pitch::Infinite),
                        Pitch::Finite(_) => Some(g.wrench_pitch.unwrap_or(Pitch::Infinite)),
                    })
                    .collect(),
            };
            if let Some(Some(Pitch::Finite(h))) =
                pitches.iter().find(|p| matches!(p, Some(Pitch::Finite(h)) if *h != 0.0))
            {
                return field_err(
                    format!("{at}.twist"),
                    format!(
                        "is required with [contact_modes] model = \"from_motion\" for task {:?}: its wrench pitch {h} m \
                         has no default motion (only a pure force, h = 0, and a pure moment, h = \"inf\", do); give \
                         [vx, vy, vz, wx, wy, wz] in the task's frame",
                        t.name
                    ),
                );
            }
            Ok(())
        }
        _ => Ok(()),
    }
}
