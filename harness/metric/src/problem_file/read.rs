//! A problem file's serde form turned into a [`GraspProblem`]: every number
//! checked where the file writes it, errors as the field's path and a
//! message ([`FieldError`]), located in the file by the caller.

use nalgebra::{DMatrix, DVector, Isometry3, Vector3};

use crate::contact::{contact_frame, Component, Contact, ContactModel, FrameError, Friction, COMPONENT_NAMES};
use crate::contact_mode::ContactMode;
use crate::error::MetricError;
use crate::located::{unit_direction, DirectionError, Exact};
use crate::modes::{modes_from_twist, MODE_TOLERANCE};
use crate::problem::{GraspProblem, Manipulator};
use crate::screw::{Pitch, Screw, Twist, Wrench};

use super::types::{
    FileContact, FileExternal, FileInertial, FileManipulator, FileMode, FileModel, FileModes, FilePitch, FileProblem,
    FileTask,
};

/// A semantic error before it is located in the file: the field's path and a message.
pub(super) struct FieldError {
    pub(super) field: String,
    pub(super) message: String,
}

fn field_err<T>(field: impl Into<String>, message: impl Into<String>) -> Result<T, FieldError> {
    Err(FieldError { field: field.into(), message: message.into() })
}

fn finite3(path: &str, v: Exact<f64, 3>) -> Result<Vector3<f64>, FieldError> {
    for (i, x) in v.iter().enumerate() {
        if !x.is_finite() {
            return field_err(format!("{path}[{i}]"), format!("must be a finite number, got {x}"));
        }
    }
    Ok(Vector3::from(v.0))
}

/// A finite, non-zero direction, normalised without overflow.
fn direction3(path: &str, v: Exact<f64, 3>, what: &str) -> Result<Vector3<f64>, FieldError> {
    let v = finite3(path, v)?;
    match unit_direction(v) {
        Ok(u) => Ok(u.into_inner()),
        Err(DirectionError::Zero) => field_err(path, format!("must be non-zero ({what})")),
        Err(e @ DirectionError::NotFinite) => field_err(path, e.to_string()),
    }
}

fn finite(path: &str, x: f64) -> Result<f64, FieldError> {
    if x.is_finite() {
        Ok(x)
    } else {
        field_err(path, format!("must be a finite number, got {x}"))
    }
}

fn finite_vec(path: &str, v: &[f64]) -> Result<DVector<f64>, FieldError> {
    for (i, x) in v.iter().enumerate() {
        finite(&format!("{path}[{i}]"), *x)?;
    }
    Ok(DVector::from_column_slice(v))
}

impl FileProblem {
    /// The problem, its fields checked in the order of the file's tables.
    pub(super) fn into_problem(self) -> Result<GraspProblem, FieldError> {
        let task = task_screw(&self.task)?;
        let mut problem = GraspProblem::new(task);
        for (i, c) in self.finger.into_iter().enumerate() {
            problem.fingers.push(c.into_contact(&format!("finger[{i}]"))?);
        }
        for (i, c) in self.environment.into_iter().enumerate() {
            problem.environment.push(c.into_contact(&format!("environment[{i}]"))?);
        }
        if let Some((twist, tol)) = twist_modes(&self.task, &problem.task)? {
            if let Some(i) = problem.environment.iter().position(|c| c.mode != ContactMode::Sticking) {
                return field_err(
                    format!("environment[{i}].mode"),
                    "the modes come from the task's twist (modes = \"from_twist\"): remove mode and slip here, \
                     or remove modes from [task]",
                );
            }
            problem = modes_from_twist(&problem, &twist, tol)
                .map_err(|e| match e {
                    MetricError::Invalid { field, message } => FieldError { field, message },
                    other => FieldError { field: "task".into(), message: other.to_string() },
                })?
                .0;
        }
        if let Some(ext) = self.external {
            problem.external = external_wrench(ext)?;
        }
        if let Some(inertial) = self.inertial {
            problem.inertial = inertial_wrench(inertial)?;
        }
        for (j, m) in self.manipulator.into_iter().enumerate() {
            let manipulator = m.into_manipulator(&problem.fingers, &|f: &str| format!("manipulator[{j}].{f}"))?;
            problem.manipulators.push(manipulator);
        }
        Ok(problem)
    }
}

/// `[task]`'s screw: direction, point and pitch.
fn task_screw(task: &FileTask) -> Result<Screw, FieldError> {
    let direction = direction3("task.direction", task.direction, "the task screw's direction l")?;
    let point = finite3("task.point", task.point.unwrap_or(Exact([0.0; 3])))?;
    let pitch = match &task.pitch {
        FilePitch::Number(h) => Pitch::Finite(finite("task.pitch", *h)?),
        FilePitch::Text(s) if matches!(s.trim().to_ascii_lowercase().as_str(), "inf" | "infinity" | "+inf") => {
            Pitch::Infinite
        }
        FilePitch::Text(s) => return field_err("task.pitch", format!("must be a number or \"inf\", got {s:?}")),
    };
    match Screw::new(direction, point, pitch) {
        Some(task) => Ok(task),
        None => field_err("task.direction", "must be non-zero (the task screw's direction l)"),
    }
}

/// With `modes = "from_twist"`, the twist (given, or the screw's default)
/// and the tolerance the modes are decided with; `None` without it (and
/// then neither `twist` nor `mode_tolerance` may be given).
fn twist_modes(task: &FileTask, screw: &Screw) -> Result<Option<(Twist, f64)>, FieldError> {
    match (task.modes, task.twist, task.mode_tolerance) {
        (Some(FileModes::FromTwist), twist, tol) => {
            let twist = match twist {
                Some(t) => {
                    let v: Vec<f64> = t
                        .iter()
                        .enumerate()
                        .map(|(k, x)| finite(&format!("task.twist[{k}]"), *x))
                        .collect::<Result<_, _>>()?;
                    Twist::new(Vector3::new(v[0], v[1], v[2]), Vector3::new(v[3], v[4], v[5]))
                }
                None => match screw.task_motion_twist() {
                    Some(t) => t,
                    None => {
                        return field_err(
                            "task.twist",
                            "is required with modes = \"from_twist\" for a finite wrench pitch other than 0 \
                             (the twist defaults only for h = 0, a translation along l, and h = \"inf\", a rotation \
                             about the axis): give [vx, vy, vz, wx, wy, wz] in {b}",
                        )
                    }
                },
            };
            let tol = tol.unwrap_or(MODE_TOLERANCE);
            if !(tol.is_finite() && tol >= 0.0) {
                return field_err(
                    "task.mode_tolerance",
                    format!("must be a finite number >= 0 (m per unit of task motion), got {tol}"),
                );
            }
            Ok(Some((twist, tol)))
        }
        (None, Some(_), _) => {
            field_err("task.twist", "is read only with modes = \"from_twist\": add it, or remove twist")
        }
        (None, None, Some(_)) => field_err(
            "task.mode_tolerance",
            "is read only with modes = \"from_twist\": add it, or remove mode_tolerance",
        ),
        (None, None, None) => Ok(None),
    }
}

/// `[external]`: a force at a point plus a moment, about `{b}`'s origin.
fn external_wrench(ext: FileExternal) -> Result<Wrench, FieldError> {
    let zero = Exact([0.0; 3]);
    let force = finite3("external.force", ext.force.unwrap_or(zero))?;
    let point = finite3("external.point", ext.point.unwrap_or(zero))?;
    let moment = finite3("external.moment", ext.moment.unwrap_or(zero))?;
    let wrench = Wrench::from_force_at_point(force, point, moment);
    if !wrench.to_vector().iter().all(|v| v.is_finite()) {
        return field_err("external.point", "the moment of `force` about {b}'s origin overflows: use smaller numbers");
    }
    Ok(wrench)
}

/// `[inertial]`: `[f_in; tau_in]` in `{b}`.
fn inertial_wrench(inertial: FileInertial) -> Result<Wrench, FieldError> {
    let zero = Exact([0.0; 3]);
    Ok(Wrench {
        force_n: finite3("inertial.force", inertial.force.unwrap_or(zero))?,
        moment_nm: finite3("inertial.moment", inertial.moment.unwrap_or(zero))?,
    })
}

impl FileManipulator {
    /// The manipulator of the finger it names among `fingers`; `at` gives a field's path.
    fn into_manipulator(self, fingers: &[Contact], at: &dyn Fn(&str) -> String) -> Result<Manipulator, FieldError> {
        let Some(finger) = fingers.iter().position(|c| c.name == self.finger) else {
            let names: Vec<&str> = fingers.iter().map(|c| c.name.as_str()).collect();
            return field_err(at("finger"), format!("no finger named {:?}; fingers are {names:?}", self.finger));
        };
        if self.jacobian.len() != 6 {
            return field_err(
                at("jacobian"),
                format!("must have 6 rows (twist v then omega in the contact frame), got {}", self.jacobian.len()),
            );
        }
        let k = self.jacobian[0].len();
        if k == 0 {
            return field_err(at("jacobian"), "rows must have at least one column (one per joint)");
        }
        for (r, row) in self.jacobian.iter().enumerate() {
            if row.len() != k {
                return field_err(
                    format!("{}[{r}]", at("jacobian")),
                    format!("has {} columns, row 0 has {k}", row.len()),
                );
            }
            for (q, x) in row.iter().enumerate() {
                finite(&format!("{}[{r}][{q}]", at("jacobian")), *x)?;
            }
        }
        let jacobian = DMatrix::from_fn(6, k, |r, q| self.jacobian[r][q]);
        let vec_or = |name: &str, v: Option<Vec<f64>>, default: f64| -> Result<DVector<f64>, FieldError> {
            match v {
                None => Ok(DVector::from_element(k, default)),
                Some(v) if v.len() != k => {
                    field_err(at(name), format!("must have {k} entries (one per Jacobian column), got {}", v.len()))
                }
                Some(v) => finite_vec(&at(name), &v),
            }
        };
        Ok(Manipulator {
            finger,
            gravity_torque_nm: vec_or("gravity_torque", self.gravity_torque, 0.0)?,
            torque_min_nm: vec_or("torque_min", self.torque_min, f64::NEG_INFINITY)?,
            torque_max_nm: vec_or("torque_max", self.torque_max, f64::INFINITY)?,
            jacobian,
        })
    }
}

impl FileContact {
    /// The contact at path `at` (`finger[0]`): frame, model, mode, normal-force bounds.
    fn into_contact(self, at: &str) -> Result<Contact, FieldError> {
        let field = |f: &str| format!("{at}.{f}");
        let frame = self.frame(at)?;
        let model = match self.model {
            FileModel::Sfce => ContactModel::Sfce(self.friction(at)?),
            FileModel::Pcwf => ContactModel::Pcwf(self.friction(at)?),
            FileModel::Frictionless => {
                self.not_read(at, &["sigma", "mu", "e", "fixed", "helical_pitch", "bounds"])?;
                ContactModel::Frictionless
            }
            FileModel::Fixed => {
                self.not_read(at, &["sigma", "mu", "e"])?;
                ContactModel::Fixed(self.fixed_components(at)?)
            }
        };
        let mode = file_mode(self.mode, self.slip.as_deref(), at)?;
        let fn_min = self.fn_min.map(|v| finite(&field("fn_min"), v)).transpose()?;
        let fn_max = self.fn_max.map(|v| finite(&field("fn_max"), v)).transpose()?;
        if let Some(v) = fn_max {
            if v < 0.0 {
                return field_err(field("fn_max"), format!("must be >= 0, got {v}"));
            }
        }
        if let (Some(lo), Some(hi)) = (fn_min, fn_max) {
            if lo > hi {
                return field_err(field("fn_min"), format!("fn_min ({lo}) must not exceed fn_max ({hi})"));
            }
        }
        Ok(Contact { name: self.name, body_from_contact: frame, model, fn_min_n: fn_min, fn_max_n: fn_max, mode })
    }

    /// The contact frame from `position`, `normal` and `tangent` (a `fixed`
    /// support's normal defaults to `+z`, its tangent hint to `x`, or `y`
    /// along `x`).
    fn frame(&self, at: &str) -> Result<Isometry3<f64>, FieldError> {
        let field = |f: &str| format!("{at}.{f}");
        let position = finite3(&field("position"), self.position)?;
        let tangent =
            self.tangent.map(|t| direction3(&field("tangent"), t, "a hint for the tangent axis t")).transpose()?;
        let is_fixed = self.model == FileModel::Fixed;
        let normal = match self.normal {
            Some(n) => direction3(&field("normal"), n, "the surface normal into the object")?,
            None if is_fixed => Vector3::z(),
            None => {
                return field_err(field("normal"), "is required for this model (the surface normal into the object)")
            }
        };
        let tangent = match (tangent, is_fixed) {
            (None, true) => Some(if normal.cross(&Vector3::x()).norm() > 1e-6 { Vector3::x() } else { Vector3::y() }),
            (t, _) => t,
        };
        contact_frame(position, normal, tangent).or_else(|e| match e {
            FrameError::BadNormal => field_err(field("normal"), "must be finite and non-zero"),
            FrameError::BadTangent => {
                field_err(field("tangent"), "must be finite, non-zero and not parallel to the normal")
            }
        })
    }

    /// An error at the first of `fields` the contact gives (its model does not read them).
    fn not_read(&self, at: &str, fields: &[&str]) -> Result<(), FieldError> {
        for &name in fields {
            let present = match name {
                "sigma" => self.sigma.is_some(),
                "mu" => self.mu.is_some(),
                "e" => self.e.is_some(),
                "fixed" => self.fixed.is_some(),
                "helical_pitch" => self.helical_pitch.is_some(),
                "bounds" => self.bounds.is_some(),
                other => unreachable!("{other} is not an optional field of a contact"),
            };
            if present {
                return field_err(
                    format!("{at}.{name}"),
                    format!("is not read by the {:?} model; remove it", self.model),
                );
            }
        }
        Ok(())
    }

    /// An `sfce` or `pcwf` contact's `mu`, `e` and (`sfce`) `sigma`.
    fn friction(&self, at: &str) -> Result<Friction, FieldError> {
        let field = |f: &str| format!("{at}.{f}");
        self.not_read(at, &["fixed", "helical_pitch", "bounds"])?;
        let Some(mu) = self.mu else {
            return field_err(field("mu"), "is required for a frictional model (a number > 0)");
        };
        let mu = finite(&field("mu"), mu)?;
        if mu <= 0.0 {
            return field_err(field("mu"), format!("must be > 0, got {mu}"));
        }
        let sfce = self.model == FileModel::Sfce;
        let e = match (&self.e, sfce) {
            (Some(e), _) => e.clone(),
            (None, true) => {
                return field_err(field("e"), "is required for sfce: [e_t, e_o, e_n] with e_n a length in m")
            }
            (None, false) => vec![1.0, 1.0],
        };
        let (need, what) = if sfce { (3, "[e_t, e_o, e_n]") } else { (2, "[e_t, e_o] (a third entry is ignored)") };
        let accepted = e.len() == need || (!sfce && e.len() == 3);
        if !accepted {
            return field_err(field("e"), format!("must be {what}, got {} entries", e.len()));
        }
        for (k, x) in e.iter().enumerate() {
            let x = finite(&format!("{}[{k}]", field("e")), *x)?;
            if x <= 0.0 {
                return field_err(format!("{}[{k}]", field("e")), format!("must be > 0, got {x}"));
            }
        }
        if !sfce {
            self.not_read(at, &["sigma"])?;
        }
        let sigma_m = self.sigma.map(|v| finite(&field("sigma"), v)).transpose()?;
        if let Some(v) = sigma_m {
            if v < 0.0 {
                return field_err(field("sigma"), format!("must be >= 0 (m: |m_n| <= sigma f_n), got {v}"));
            }
        }
        Ok(Friction { mu, e_t: e[0], e_o: e[1], e_n_m: if sfce { e[2] } else { 1.0 }, sigma_m })
    }

    /// A `fixed` support's components from `fixed`, `bounds` and `helical_pitch`.
    fn fixed_components(&self, at: &str) -> Result<[Component; 6], FieldError> {
        let values = self.fixed.as_ref().map(|f| f.get()).unwrap_or_default();
        let bounds = self.bounds.as_ref().map(|b| b.get()).unwrap_or_default();
        let mut comps = [Component::Free; 6];
        for k in 0..6 {
            let name = COMPONENT_NAMES[k];
            comps[k] = match (values[k], bounds[k]) {
                (Some(_), Some(_)) => {
                    return field_err(format!("{at}.bounds.{name}"), format!("{name} is already held by fixed.{name}"))
                }
                (Some(v), None) => Component::Value(finite(&format!("{at}.fixed.{name}"), v)?),
                (None, Some(Exact([lo, hi]))) => {
                    let p = format!("{at}.bounds.{name}");
                    let (lo, hi) = (finite(&p, lo)?, finite(&p, hi)?);
                    if lo > hi {
                        return field_err(p, format!("must be [min, max] with min <= max, got [{lo}, {hi}]"));
                    }
                    Component::Boxed { min: lo, max: hi }
                }
                (None, None) => Component::Free,
            };
        }
        if let Some(p) = self.helical_pitch {
            let path = format!("{at}.helical_pitch");
            if !matches!(comps[2], Component::Free) {
                return field_err(
                    path,
                    "a helical joint's fz is its thread's reaction: remove fixed.fz and bounds.fz (fn_min and fn_max bound it)",
                );
            }
            comps[2] = Component::Helical { pitch_m_per_rad: finite(&path, p)? };
        }
        Ok(comps)
    }
}

/// A contact's `mode` and `slip` (`slip` only with `sliding`, which needs it).
fn file_mode(mode: Option<FileMode>, slip: Option<&[f64]>, at: &str) -> Result<ContactMode, FieldError> {
    let field = |f: &str| format!("{at}.{f}");
    Ok(match (mode, slip) {
        (Some(FileMode::Sliding), None) => {
            return field_err(
                field("mode"),
                "\"sliding\" needs slip = [s_t, s_o] or [s_t, s_o, w_n] (the slip direction in the contact frame)",
            )
        }
        (Some(FileMode::Sliding), Some(slip)) => {
            if !(slip.len() == 2 || slip.len() == 3) {
                return field_err(
                    field("slip"),
                    format!("must be [s_t, s_o] or [s_t, s_o, w_n] (contact frame), got {} entries", slip.len()),
                );
            }
            let mut s = [0.0; 3];
            for (k, x) in slip.iter().enumerate() {
                s[k] = finite(&format!("{}[{k}]", field("slip")), *x)?;
            }
            ContactMode::Sliding { slip: s }
        }
        (_, Some(_)) => {
            return field_err(field("slip"), "is read only with mode = \"sliding\"; remove it, or set the mode")
        }
        (None | Some(FileMode::Sticking), None) => ContactMode::Sticking,
        (Some(FileMode::Separating), None) => ContactMode::Separating,
        (Some(FileMode::Blocked), None) => ContactMode::Blocked,
    })
}
