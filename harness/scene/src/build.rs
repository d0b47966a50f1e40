//! Building a [`SceneModel`] from the file under one assignment of the
//! parameters. Every error is a field path and a message (located by
//! `scenario.rs`); the limits are in [`crate::limits`].

use std::collections::BTreeMap;
use std::path::PathBuf;

use grasp_metric::{ContactModel, Exact, Friction, Pitch, Screw, Twist, MODE_TOLERANCE};
use nalgebra::{Unit, Vector3};

use crate::error::{field_err, FieldError};
use crate::expr::Num;
use crate::extract::finger_contact;
use crate::file::{
    ContactModesFile, ContactModesModelFile, FingerFile, ModelFile, ScenarioFile, SupportFile, SupportKind,
};
use crate::limits::{MAX_COORDINATE_M, MAX_LENGTH_M, MAX_POSES, MAX_STEPS_PER_SEGMENT};
use crate::manipulator::build_manipulator;
use crate::model::{
    ContactModes, JointKind, LoadModel, ObjectModel, SceneModel, Segment, SupportContact, SupportModel, TaskFrame,
    TaskModel,
};
use crate::resolve::Resolver;
use crate::shape::build_shape;

/// Default fingertip: a sphere of this radius, m.
pub const DEFAULT_FINGERTIP_RADIUS_M: f64 = 0.005;
/// Default contact tolerance, m.
pub const DEFAULT_CONTACT_TOLERANCE_M: f64 = 1e-6;

pub(crate) fn friction_model(
    r: &Resolver,
    model: ModelFile,
    mu: &Option<Num>,
    e: &Option<Vec<Num>>,
    sigma: &Option<Num>,
    at: &str,
) -> Result<ContactModel, FieldError> {
    if sigma.is_some() && model != ModelFile::Sfce {
        return field_err(format!("{at}.sigma"), "the torsion cap is read by sfce only; remove it");
    }
    if model == ModelFile::Frictionless {
        if mu.is_some() {
            return field_err(format!("{at}.mu"), "is not read by the frictionless model; remove it");
        }
        if e.is_some() {
            return field_err(format!("{at}.e"), "is not read by the frictionless model; remove it");
        }
        return Ok(ContactModel::Frictionless);
    }
    let Some(mu) = mu else {
        return field_err(format!("{at}.mu"), "is required for a frictional model (a number > 0)");
    };
    let mu = r.positive(mu, &format!("{at}.mu"))?;
    let sfce = model == ModelFile::Sfce;
    let e: Vec<f64> = match e {
        Some(e) => {
            e.iter().enumerate().map(|(k, x)| r.positive(x, &format!("{at}.e[{k}]"))).collect::<Result<_, _>>()?
        }
        None if sfce => {
            return field_err(format!("{at}.e"), "is required for sfce: [e_t, e_o, e_n] with e_n a length in m")
        }
        None => vec![1.0, 1.0],
    };
    let ok = if sfce { e.len() == 3 } else { e.len() == 2 || e.len() == 3 };
    if !ok {
        let what = if sfce { "[e_t, e_o, e_n]" } else { "[e_t, e_o]" };
        return field_err(format!("{at}.e"), format!("must be {what}, got {} entries", e.len()));
    }
    let sigma_m = sigma.as_ref().map(|v| r.non_negative(v, &format!("{at}.sigma"))).transpose()?;
    let fr = Friction { mu, e_t: e[0], e_o: e[1], e_n_m: if sfce { e[2] } else { 1.0 }, sigma_m };
    Ok(if sfce { ContactModel::Sfce(fr) } else { ContactModel::Pcwf(fr) })
}

/// `[contact_modes]`: the paper's sticking cones unless `model = "from_motion"`.
fn contact_modes_of(file: Option<&ContactModesFile>) -> Result<ContactModes, FieldError> {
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

fn bounds(
    r: &Resolver,
    fn_min: &Option<Num>,
    fn_max: &Option<Num>,
    at: &str,
) -> Result<(Option<f64>, Option<f64>), FieldError> {
    let lo = fn_min.as_ref().map(|v| r.non_negative(v, &format!("{at}.fn_min"))).transpose()?;
    let hi = fn_max.as_ref().map(|v| r.non_negative(v, &format!("{at}.fn_max"))).transpose()?;
    if let (Some(lo), Some(hi)) = (lo, hi) {
        if lo > hi {
            return field_err(format!("{at}.fn_min"), format!("fn_min ({lo}) must not exceed fn_max ({hi})"));
        }
    }
    Ok((lo, hi))
}

/// Builds the scene of one parameter assignment.
pub(crate) fn build_model(
    file: &ScenarioFile,
    params: &BTreeMap<String, f64>,
    swept: &BTreeMap<String, f64>,
    asset_dirs: &[PathBuf],
) -> Result<SceneModel, FieldError> {
    let r = Resolver { params, asset_dirs };
    let tol = file.contact_tolerance.unwrap_or(DEFAULT_CONTACT_TOLERANCE_M);
    if !(tol.is_finite() && tol > 0.0 && tol <= MAX_LENGTH_M) {
        return field_err(
            "contact_tolerance",
            format!("must be a number > 0 and at most {MAX_LENGTH_M} (m), got {tol}"),
        );
    }
    let gravity = r.vec3_or(&file.gravity, "gravity", Vector3::new(0.0, 0.0, -9.81))?;

    let o = &file.object;
    let shape = build_shape(&r, &o.shape, "object.shape")?;
    let mass = r.positive(&o.mass, "object.mass")?;
    let com = r.point_or(&o.center_of_mass, "object.center_of_mass", shape.centroid_m)?;
    let world_from_body_start = r.pose(&o.position, &o.rotation, "object")?;
    let weight = gravity * mass;
    if !(weight.iter().all(|v| v.is_finite()) && com.cross(&weight).iter().all(|v| v.is_finite())) {
        return field_err(
            "object.mass",
            format!("the weight mass * gravity ({} kg) overflows: use smaller numbers", crate::resolve::show(mass)),
        );
    }
    let object = ObjectModel {
        shape,
        mass_kg: mass,
        center_of_mass_m: com,
        weight_neglected: o.weight_neglected,
        world_from_body_start,
    };

    let mut names = std::collections::HashSet::new();
    let mut fingers = Vec::new();
    for (i, f) in file.finger.iter().enumerate() {
        let at = format!("finger[{i}]");
        if !names.insert(f.name.clone()) {
            return field_err(
                format!("{at}.name"),
                format!("duplicate name {:?}; finger and support names must be unique", f.name),
            );
        }
        fingers.push(build_finger(&r, f, &object, &gravity, tol, &at)?);
    }

    let mut supports = Vec::new();
    for (i, s) in file.support.iter().enumerate() {
        let at = format!("support[{i}]");
        if !names.insert(s.name.clone()) {
            return field_err(
                format!("{at}.name"),
                format!("duplicate name {:?}; finger and support names must be unique", s.name),
            );
        }
        supports.push(build_support(&r, s, &at)?);
    }

    if file.motion.is_empty() {
        return field_err(
            "motion",
            "the motion is empty: give at least one [[motion]] segment (axis, magnitude or angle_deg, steps)",
        );
    }
    let mut segments = Vec::new();
    for (i, m) in file.motion.iter().enumerate() {
        let at = format!("motion[{i}]");
        let axis = r.direction(&m.axis, &format!("{at}.axis"))?;
        let point = r.point_or(&m.point, &format!("{at}.point"), Vector3::zeros())?;
        let pitch = match &m.pitch {
            None => Some(0.0),
            Some(p) => r.pitch(p, &format!("{at}.pitch"))?,
        };
        let magnitude = match (&m.magnitude, &m.angle_deg) {
            (Some(v), None) => r.num(v, &format!("{at}.magnitude"))?,
            (None, Some(v)) if pitch.is_some() => r.num(v, &format!("{at}.angle_deg"))?.to_radians(),
            (None, Some(_)) => {
                return field_err(format!("{at}.angle_deg"), "a translation (pitch = \"inf\") takes `magnitude` in m")
            }
            (None, None) => return field_err(&at, "needs `magnitude` (rad, or m for a translation) or `angle_deg`"),
            (Some(_), Some(_)) => {
                return field_err(format!("{at}.angle_deg"), "give `magnitude` or `angle_deg`, not both")
            }
        };
        if m.steps == 0 || m.steps > MAX_STEPS_PER_SEGMENT {
            return field_err(
                format!("{at}.steps"),
                format!("must be from 1 to {MAX_STEPS_PER_SEGMENT}, got {}", m.steps),
            );
        }
        if magnitude == 0.0 {
            let field = if m.angle_deg.is_some() { "angle_deg" } else { "magnitude" };
            return field_err(
                format!("{at}.{field}"),
                "the segment does not move (0): an empty motion has no poses to evaluate",
            );
        }
        let wrench_pitch = m.wrench_pitch.as_ref().map(|p| r.pitch(p, &format!("{at}.wrench_pitch"))).transpose()?;
        let twist = Screw::new(axis.into_inner(), point, pitch.map_or(Pitch::Infinite, Pitch::Finite))
            .expect("a unit axis is a screw direction");
        let timing = match (&m.duration_s, m.profile.as_deref(), &m.accel_fraction) {
            (None, None, None) => None,
            (None, _, _) => {
                let field = if m.profile.is_some() { "profile" } else { "accel_fraction" };
                return field_err(format!("{at}.{field}"), "needs `duration_s` (a timed segment, SPEC section 12)");
            }
            (Some(d), profile, fraction) => {
                let duration_s = r.positive(d, &format!("{at}.duration_s"))?;
                if duration_s > crate::limits::MAX_DURATION_S {
                    return field_err(
                        format!("{at}.duration_s"),
                        format!(
                            "must be at most {:e} s, got {}",
                            crate::limits::MAX_DURATION_S,
                            crate::resolve::show(duration_s)
                        ),
                    );
                }
                let profile = match (profile.unwrap_or("trapezoid"), fraction) {
                    ("trapezoid", f) => {
                        let accel_fraction = match f {
                            None => crate::timing::ACCEL_FRACTION,
                            Some(f) => {
                                let v = r.num(f, &format!("{at}.accel_fraction"))?;
                                if !(v > 0.0 && v <= 0.5) {
                                    return field_err(
                                        format!("{at}.accel_fraction"),
                                        format!("must be in (0, 0.5], got {v}"),
                                    );
                                }
                                v
                            }
                        };
                        crate::timing::Profile::Trapezoid { accel_fraction }
                    }
                    ("minimum_jerk", None) => crate::timing::Profile::MinimumJerk,
                    ("minimum_jerk", Some(_)) => {
                        return field_err(format!("{at}.accel_fraction"), "only a trapezoid has an accel_fraction")
                    }
                    (other, _) => {
                        return field_err(
                            format!("{at}.profile"),
                            format!("unknown profile {other:?}; valid: \"trapezoid\", \"minimum_jerk\""),
                        )
                    }
                };
                Some(crate::timing::Timing { duration_s, profile })
            }
        };
        if i > 0 && timing.is_some() != segments.iter().all(|g: &Segment| g.timing.is_some()) {
            return field_err(
                format!("{at}.duration_s"),
                "either every [[motion]] segment is timed (duration_s) or none is",
            );
        }
        segments.push(Segment {
            timing,
            twist,
            magnitude,
            steps: m.steps,
            wrench_pitch: wrench_pitch.map(|p| p.map_or(Pitch::Infinite, Pitch::Finite)),
        });
    }
    let n_poses = 1 + segments.iter().map(|g| g.steps).sum::<usize>();
    if n_poses > MAX_POSES {
        return field_err("motion", format!("{n_poses} poses along the motion; at most {MAX_POSES}: use fewer steps"));
    }
    for p in crate::motion::poses(&segments, &world_from_body_start) {
        let far = p.world_from_body.translation.vector.amax();
        if !(far <= MAX_COORDINATE_M && p.world_from_body.rotation.coords.iter().all(|v| v.is_finite())) {
            return field_err(
                format!("motion[{}]", p.segment),
                format!(
                    "moves the object {} m from the world origin (pose {}); at most {MAX_COORDINATE_M} m",
                    crate::resolve::show(far),
                    p.index
                ),
            );
        }
    }
    // follow = "ik": the joint angles along the motion, each pose warm-started from the previous
    let motion_poses = crate::motion::poses(&segments, &world_from_body_start);
    for f in &mut fingers {
        if let Some(m) = &mut f.manipulator {
            m.solve_along(&motion_poses, &f.contact.body_from_contact);
        }
    }
    for (i, s) in supports.iter().enumerate() {
        let keep = match s {
            SupportModel::Ground { contact, .. } | SupportModel::Static { contact, .. } => contact.keep_motion_axis,
            SupportModel::Joint { .. } => false,
        };
        if keep && segments.iter().any(|g| g.twist.pitch == Pitch::Infinite) {
            return field_err(
                format!("support[{i}].keep"),
                "\"motion_axis\" needs rotation segments (a translation has no axis)",
            );
        }
    }

    let contact_modes = contact_modes_of(file.contact_modes.as_ref())?;
    if file.task.is_empty() {
        return field_err(
            "task",
            "give at least one [[task]] (a name; direction, point, pitch default from the motion)",
        );
    }
    let mut tasks = Vec::new();
    let mut task_names = std::collections::HashSet::new();
    for (i, t) in file.task.iter().enumerate() {
        let at = format!("task[{i}]");
        if !task_names.insert(t.name.clone()) {
            return field_err(format!("{at}.name"), format!("duplicate task name {:?}", t.name));
        }
        if t.name.is_empty()
            || t.name.contains(['/', '\\', '\0'])
            || t.name == "."
            || t.name == ".."
            || t.name.chars().count() > crate::limits::MAX_NAME_CHARS
        {
            return field_err(
                format!("{at}.name"),
                format!(
                    "must be 1 to {} characters, not \".\" or \"..\", with no '/', '\\' or NUL (it names output files)",
                    crate::limits::MAX_NAME_CHARS
                ),
            );
        }
        let frame = match t.frame.as_deref().unwrap_or("world") {
            "world" => TaskFrame::World,
            "body" => TaskFrame::Body,
            other => return field_err(format!("{at}.frame"), format!("must be \"world\" or \"body\", got {other:?}")),
        };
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
            for (k, g) in segments.iter().enumerate() {
                if matches!(g.twist.pitch, Pitch::Finite(h) if h != 0.0) && g.wrench_pitch.is_none() {
                    return field_err(
                        format!("motion[{k}].wrench_pitch"),
                        format!("task {:?} defaults from the motion, and a general screw motion must state its wrench pitch", t.name),
                    );
                }
            }
        }
        let twist = match &t.twist {
            Some(tw) => {
                let v: Vec<f64> = tw
                    .iter()
                    .enumerate()
                    .map(|(k, x)| r.num(x, &format!("{at}.twist[{k}]")))
                    .collect::<Result<_, _>>()?;
                let twist = Twist::new(Vector3::new(v[0], v[1], v[2]), Vector3::new(v[3], v[4], v[5]));
                if twist.to_vector().norm() == 0.0 {
                    return field_err(
                        format!("{at}.twist"),
                        "is zero: a task motion that moves nothing leaves every contact sticking; remove it (or give the motion)",
                    );
                }
                Some(twist)
            }
            None => None,
        };
        match contact_modes {
            ContactModes::Sticking if twist.is_some() => {
                return field_err(
                    format!("{at}.twist"),
                    "is read only with [contact_modes] model = \"from_motion\": add that, or remove twist",
                )
            }
            ContactModes::FromMotion { .. } if twist.is_none() => {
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
            }
            _ => {}
        }
        tasks.push(TaskModel { name: t.name.clone(), direction, point_m: point, pitch, frame, twist });
    }

    let mut loads = Vec::new();
    for (i, l) in file.load.iter().enumerate() {
        let at = format!("load[{i}]");
        if !names.insert(l.name.clone()) {
            return field_err(
                format!("{at}.name"),
                format!("duplicate name {:?}; finger, support and load names must be unique", l.name),
            );
        }
        loads.push(build_load(&r, l, &at)?);
    }

    let plan = file.plan.as_ref().map(|p| build_plan(&r, p, file, &fingers)).transpose()?;

    Ok(SceneModel {
        params: swept.clone(),
        object,
        fingers,
        supports,
        segments,
        tasks,
        loads,
        gravity_mps2: gravity,
        contact_tolerance_m: tol,
        contact_modes,
        plan,
    })
}

/// `[plan]`, checked against the fingers and the object's shape.
fn build_plan(
    r: &Resolver,
    p: &crate::file::PlanFile,
    file: &ScenarioFile,
    fingers: &[crate::model::FingerModel],
) -> Result<crate::model::PlanModel, FieldError> {
    use crate::model::{BoxFace, PlanFingerModel, PlanModel, SampleAmount};
    let names: Vec<&str> = fingers.iter().map(|f| f.contact.name.as_str()).collect();
    let index_of = |name: &str, at: &str| -> Result<usize, FieldError> {
        let i = names.iter().position(|n| *n == name).ok_or_else(|| FieldError {
            field: at.into(),
            message: format!("no finger {name:?}; fingers are {names:?}"),
        })?;
        if fingers[i].manipulator.is_some() {
            return field_err(
                at,
                format!("finger {name:?} is held by a manipulator, whose chain is solved for its own contact: plan cannot move it"),
            );
        }
        Ok(i)
    };
    let pair = match &p.pair {
        Some(Exact([a, b])) => {
            let (ia, ib) = (index_of(a, "plan.pair[0]")?, index_of(b, "plan.pair[1]")?);
            if ia == ib {
                return field_err("plan.pair", "a pair is two different fingers");
            }
            if !p.finger.contains_key(a) {
                return field_err(
                    "plan.pair[0]",
                    format!("the pair's first finger needs its region: add [plan.finger.{a}]"),
                );
            }
            if p.finger.contains_key(b) {
                return field_err(
                    format!("plan.finger.{b}"),
                    format!("{b:?} is the pair's second finger, placed opposite {a:?}: remove its region"),
                );
            }
            Some([ia, ib])
        }
        None => None,
    };
    let aperture_m = match &p.aperture_m {
        Some(Exact([lo, hi])) => {
            if pair.is_none() {
                return field_err("plan.aperture_m", "is read with `pair` only");
            }
            let lo = r.non_negative(lo, "plan.aperture_m[0]")?;
            let hi = r.positive(hi, "plan.aperture_m[1]")?;
            if lo > hi {
                return field_err("plan.aperture_m", format!("must be [min, max] with min <= max, got [{lo}, {hi}]"));
            }
            Some([lo, hi])
        }
        None => None,
    };
    let object_shape = &file.object.shape;
    let mut planned = Vec::new();
    // file order of the fingers' tables is not kept by the map: use the fingers' order
    let mut entries: Vec<(&String, &crate::file::PlanFingerFile)> = p.finger.iter().collect();
    entries.sort_by_key(|(n, _)| names.iter().position(|m| m == n));
    for (name, f) in entries {
        let at = format!("plan.finger.{name}");
        let finger = index_of(name, &at)?;
        let part_shape = match f.part {
            Some(k) => {
                let parts = match (&object_shape.kind, &object_shape.parts) {
                    (crate::file::ShapeKind::Compound, Some(parts)) => parts,
                    _ => return field_err(format!("{at}.part"), "the object is not a compound: remove `part`"),
                };
                if k >= parts.len() {
                    return field_err(
                        format!("{at}.part"),
                        format!("the compound has {} parts (0 to {}), got {k}", parts.len(), parts.len() - 1),
                    );
                }
                &parts[k]
            }
            None => object_shape,
        };
        let face = match f.face.as_deref() {
            Some(text) => {
                if part_shape.kind != crate::file::ShapeKind::Box {
                    let what = if f.part.is_some() { "the part" } else { "the object" };
                    return field_err(
                        format!("{at}.face"),
                        format!("{what} is not a box: a face needs a box (or give `part`)"),
                    );
                }
                let face = match text {
                    "+x" => BoxFace { axis: 0, sign: 1.0 },
                    "-x" => BoxFace { axis: 0, sign: -1.0 },
                    "+y" => BoxFace { axis: 1, sign: 1.0 },
                    "-y" => BoxFace { axis: 1, sign: -1.0 },
                    "+z" => BoxFace { axis: 2, sign: 1.0 },
                    "-z" => BoxFace { axis: 2, sign: -1.0 },
                    other => {
                        return field_err(
                            format!("{at}.face"),
                            format!("must be \"+x\", \"-x\", \"+y\", \"-y\", \"+z\" or \"-z\", got {other:?}"),
                        )
                    }
                };
                Some(face)
            }
            None => None,
        };
        let within_m = match &f.within {
            Some(b) => {
                let lo = r.point(&b.min, &format!("{at}.within.min"))?;
                let hi = r.point(&b.max, &format!("{at}.within.max"))?;
                if let Some(k) = (0..3).find(|&k| lo[k] > hi[k]) {
                    return field_err(
                        format!("{at}.within"),
                        format!("min[{k}] = {} is above max[{k}] = {}", lo[k], hi[k]),
                    );
                }
                Some([lo, hi])
            }
            None => None,
        };
        let amount = match (f.count, &f.spacing_m) {
            (Some(_), Some(_)) => return field_err(format!("{at}.spacing_m"), "give `count` or `spacing_m`, not both"),
            (None, None) => return field_err(at, "needs `count` (placements) or `spacing_m` (m)"),
            (Some(n), None) => {
                if n == 0 || n > crate::limits::MAX_PLAN_SAMPLES {
                    return field_err(
                        format!("{at}.count"),
                        format!("must be 1 to {}, got {n}", crate::limits::MAX_PLAN_SAMPLES),
                    );
                }
                SampleAmount::Count(n)
            }
            (None, Some(s)) => {
                let s = r.positive(s, &format!("{at}.spacing_m"))?;
                if s < crate::limits::MIN_LENGTH_M {
                    return field_err(
                        format!("{at}.spacing_m"),
                        format!("must be at least {} m, got {s}", crate::limits::MIN_LENGTH_M),
                    );
                }
                SampleAmount::Spacing(s)
            }
        };
        planned.push(PlanFingerModel { finger, field: at, part: f.part, face, within_m, amount });
    }
    if planned.is_empty() {
        return field_err("plan.finger", "names no finger: add [plan.finger.NAME] with a region and a count");
    }
    Ok(PlanModel { seed: p.seed.unwrap_or(0), pair, aperture_m, fingers: planned })
}

fn build_finger(
    r: &Resolver,
    f: &FingerFile,
    object: &ObjectModel,
    gravity: &Vector3<f64>,
    tol: f64,
    at: &str,
) -> Result<crate::model::FingerModel, FieldError> {
    let model = friction_model(r, f.model, &f.mu, &f.e, &f.sigma, at)?;
    let (fn_min, fn_max) = bounds(r, &f.fn_min, &f.fn_max, at)?;
    let point = r.point(&f.at, &format!("{at}.at"))?;
    let approach = f.approach.as_ref().map(|a| r.direction(a, &format!("{at}.approach"))).transpose()?;
    let tangent =
        f.tangent.as_ref().map(|t| r.direction(t, &format!("{at}.tangent")).map(Unit::into_inner)).transpose()?;
    let tip = match &f.fingertip {
        Some(s) => {
            if s.kind == crate::file::ShapeKind::Compound || s.kind == crate::file::ShapeKind::TriMesh {
                return field_err(
                    format!("{at}.fingertip.type"),
                    "a fingertip must be convex (box, sphere, cylinder, capsule, convex_mesh)",
                );
            }
            build_shape(r, s, &format!("{at}.fingertip"))?
        }
        None => crate::shape::PlacedShape {
            shape: parry3d_f64::shape::SharedShape::ball(DEFAULT_FINGERTIP_RADIUS_M),
            owner_from_shape: nalgebra::Isometry3::identity(),
            centroid_m: Vector3::zeros(),
            kind: "sphere",
            // a solid ball: 2/5 r^2 per kg
            inertia_centroid_per_kg_m2: nalgebra::Matrix3::identity()
                * (0.4 * DEFAULT_FINGERTIP_RADIUS_M * DEFAULT_FINGERTIP_RADIUS_M),
        },
    };
    let mut finger = finger_contact(&f.name, object, tip, point, approach, tangent, model, tol)
        .map_err(|e| FieldError { field: format!("{at}.at"), message: e.message().to_string() })?;
    finger.contact.fn_min_n = fn_min;
    finger.contact.fn_max_n = fn_max;
    if let Some(m) = &f.manipulator {
        let world_from_contact = object.world_from_body_start * finger.contact.body_from_contact;
        finger.manipulator =
            Some(build_manipulator(r, m, &world_from_contact, gravity, tol, &format!("{at}.manipulator"))?);
    }
    Ok(finger)
}

/// A wrench component within ±[`grasp_metric::MAX_WRENCH`].
fn wrench_part(
    r: &Resolver,
    v: &Option<crate::file::Vec3>,
    path: &str,
    unit: &str,
) -> Result<Vector3<f64>, FieldError> {
    let x = r.vec3_or(v, path, Vector3::zeros())?;
    for k in 0..3 {
        if x[k].abs() > grasp_metric::MAX_WRENCH {
            return field_err(
                format!("{path}[{k}]"),
                format!("must be within ±{:e} {unit}, got {}", grasp_metric::MAX_WRENCH, crate::resolve::show(x[k])),
            );
        }
    }
    Ok(x)
}

fn build_load(r: &Resolver, l: &crate::file::LoadFile, at: &str) -> Result<LoadModel, FieldError> {
    let frame = match l.frame.as_deref().unwrap_or("world") {
        "world" => TaskFrame::World,
        "body" => TaskFrame::Body,
        other => return field_err(format!("{at}.frame"), format!("must be \"world\" or \"body\", got {other:?}")),
    };
    if l.force.is_none() && l.moment.is_none() {
        return field_err(at, "needs `force` (N) or `moment` (N·m), in `frame`");
    }
    if l.force.is_none() && l.point.is_some() {
        return field_err(format!("{at}.point"), "locates a force's line of action: give `force`, or remove `point`");
    }
    let force_n = wrench_part(r, &l.force, &format!("{at}.force"), "N")?;
    let moment_nm = wrench_part(r, &l.moment, &format!("{at}.moment"), "N·m")?;
    let point_m = l.point.as_ref().map(|p| r.point(p, &format!("{at}.point"))).transpose()?;
    Ok(LoadModel { name: l.name.clone(), force_n, point_m, moment_nm, frame })
}

fn build_support(r: &Resolver, s: &SupportFile, at: &str) -> Result<SupportModel, FieldError> {
    let is_contact = matches!(s.kind, SupportKind::Ground | SupportKind::Static);
    let present: [(&str, bool); 16] = [
        ("point", s.point.is_some()),
        ("normal", s.normal.is_some()),
        ("axis", s.axis.is_some()),
        ("shape", s.shape.is_some()),
        ("position", s.position.is_some()),
        ("rotation", s.rotation.is_some()),
        ("model", s.model.is_some()),
        ("mu", s.mu.is_some()),
        ("e", s.e.is_some()),
        ("tangent", s.tangent.is_some()),
        ("fn_max", s.fn_max.is_some()),
        ("fn_min", s.fn_min.is_some()),
        ("keep", s.keep.is_some()),
        ("stiffness", s.stiffness.is_some()),
        ("rest", s.rest.is_some()),
        ("damping", s.damping.is_some()),
    ];
    let allowed: &[&str] = match s.kind {
        SupportKind::Ground => &["point", "normal", "model", "mu", "e", "tangent", "fn_max", "fn_min", "keep"],
        SupportKind::Static => {
            &["shape", "position", "rotation", "model", "mu", "e", "tangent", "fn_max", "fn_min", "keep"]
        }
        SupportKind::Hinge | SupportKind::Slide => &["point", "axis", "stiffness", "rest", "damping"],
        SupportKind::Screw => &["point", "axis", "fn_min", "fn_max"],
        SupportKind::Weld => &["point"],
    };
    let mut extra: Vec<(&str, bool)> = present.to_vec();
    extra.push(("limits", s.limits.is_some()));
    extra.push(("friction", s.friction.is_some()));
    extra.push(("sigma", s.sigma.is_some()));
    extra.push(("moment", s.moment.is_some()));
    extra.push(("lead", s.lead.is_some()));
    let allowed_extra: &[&str] = match s.kind {
        SupportKind::Hinge => &["limits", "friction", "moment"],
        SupportKind::Screw => &["lead", "friction", "moment"],
        SupportKind::Slide => &["limits", "friction"],
        SupportKind::Ground | SupportKind::Static => &["sigma"],
        SupportKind::Weld => &[],
    };
    for (f, p) in extra {
        if p && !allowed.contains(&f) && !allowed_extra.contains(&f) {
            return field_err(format!("{at}.{f}"), format!("is not read by a {:?} support", s.kind).to_lowercase());
        }
    }
    let name = s.name.clone();
    if is_contact {
        let model = friction_model(r, s.model.unwrap_or(ModelFile::Pcwf), &s.mu, &s.e, &s.sigma, at)?;
        let (fn_min_n, fn_max_n) = bounds(r, &s.fn_min, &s.fn_max, at)?;
        let tangent_world =
            s.tangent.as_ref().map(|t| r.direction(t, &format!("{at}.tangent")).map(Unit::into_inner)).transpose()?;
        let keep_motion_axis = match s.keep.as_deref().unwrap_or("all") {
            "all" => false,
            "motion_axis" => true,
            other => {
                return field_err(format!("{at}.keep"), format!("must be \"all\" or \"motion_axis\", got {other:?}"))
            }
        };
        let contact = SupportContact { model, tangent_world, fn_min_n, fn_max_n, keep_motion_axis };
        if s.kind == SupportKind::Ground {
            let point_m = r.point_or(&s.point, &format!("{at}.point"), Vector3::zeros())?;
            let normal = match &s.normal {
                Some(n) => r.direction(n, &format!("{at}.normal"))?,
                None => Vector3::z_axis(),
            };
            return Ok(SupportModel::Ground { name, point_m, normal, contact });
        }
        let Some(sf) = &s.shape else {
            return field_err(format!("{at}.shape"), "is required for a static support");
        };
        let mut shape = build_shape(r, sf, &format!("{at}.shape"))?;
        let world_from_owner = r.pose(&s.position, &s.rotation, at)?;
        shape.owner_from_shape = world_from_owner * shape.owner_from_shape;
        shape.centroid_m = crate::convert::transform_point(&world_from_owner, &shape.centroid_m);
        return Ok(SupportModel::Static { name, shape, contact });
    }
    let point_m = r.point_or(&s.point, &format!("{at}.point"), Vector3::zeros())?;
    let kind = match s.kind {
        SupportKind::Hinge => JointKind::Hinge,
        SupportKind::Slide => JointKind::Slide,
        SupportKind::Screw => JointKind::Screw,
        _ => JointKind::Weld,
    };
    let axis = match (&s.axis, kind) {
        (Some(a), _) => r.direction(a, &format!("{at}.axis"))?,
        (None, JointKind::Weld) => Vector3::z_axis(),
        (None, _) => {
            return field_err(format!("{at}.axis"), "is required for a hinge, a slide or a screw (world frame)")
        }
    };
    let stiffness =
        s.stiffness.as_ref().map(|v| r.non_negative(v, &format!("{at}.stiffness"))).transpose()?.unwrap_or(0.0);
    let rest = r.opt(&s.rest, &format!("{at}.rest"))?.unwrap_or(0.0);
    let damping = s.damping.as_ref().map(|v| r.non_negative(v, &format!("{at}.damping"))).transpose()?.unwrap_or(0.0);
    let friction =
        s.friction.as_ref().map(|v| r.non_negative(v, &format!("{at}.friction"))).transpose()?.unwrap_or(0.0);
    let (friction_n, friction_nm) =
        if matches!(kind, JointKind::Hinge | JointKind::Screw) { (0.0, friction) } else { (friction, 0.0) };
    let pitch_m_per_rad = match (&s.lead, kind) {
        (Some(lead), _) => {
            let lead = r.num(lead, &format!("{at}.lead"))?;
            let max = grasp_metric::MAX_PITCH * std::f64::consts::TAU;
            if lead == 0.0 || lead.abs() > max {
                return field_err(
                    format!("{at}.lead"),
                    format!(
                        "must be a non-zero advance per turn within ±{max:.3} m (right-handed > 0), got {}; a joint that only turns is a hinge",
                        crate::resolve::show(lead)
                    ),
                );
            }
            lead / std::f64::consts::TAU
        }
        (None, JointKind::Screw) => {
            return field_err(
                format!("{at}.lead"),
                "is required for a screw: the advance along axis per turn about it, m (right-handed > 0)",
            )
        }
        (None, _) => 0.0,
    };
    let (fn_min_n, fn_max_n) =
        if kind == JointKind::Screw { bounds(r, &s.fn_min, &s.fn_max, at)? } else { (None, None) };
    let moment_nm = r.opt(&s.moment, &format!("{at}.moment"))?.unwrap_or(0.0);
    for (v, f) in [(friction, "friction"), (moment_nm, "moment")] {
        if v.abs() > grasp_metric::MAX_WRENCH {
            return field_err(
                format!("{at}.{f}"),
                format!("must be within ±{:e}, got {}", grasp_metric::MAX_WRENCH, crate::resolve::show(v)),
            );
        }
    }
    let limits = match &s.limits {
        Some(Exact([lo, hi])) => {
            let (lo, hi) = (r.num(lo, &format!("{at}.limits[0]"))?, r.num(hi, &format!("{at}.limits[1]"))?);
            if lo >= hi {
                return field_err(
                    format!("{at}.limits"),
                    format!("must be [min, max] with min < max, got [{lo}, {hi}]"),
                );
            }
            Some([lo, hi])
        }
        None => None,
    };
    Ok(SupportModel::Joint {
        name,
        kind,
        point_m,
        axis: Unit::new_normalize(axis.into_inner()),
        stiffness,
        rest,
        damping,
        limits,
        friction_n,
        friction_nm,
        moment_nm,
        pitch_m_per_rad,
        fn_min_n,
        fn_max_n,
    })
}
