//! The problem file of SPEC section 7 (TOML, or JSON with the same fields):
//! reading with errors that name the file, line, column and field (a
//! [`LocatedError`], located by [`FieldLocator`]), and writing (what
//! `harness run --dump-problems` produces).
//!
//! Environment contacts may state their mode (`mode`, `slip`; SPEC section
//! 9), or `[task] modes = "from_twist"` derives them from `twist` (or the
//! task's default twist) with [`crate::modes_from_twist`]; `sfce` contacts
//! may carry the torsion cap `sigma`.
//!
//! Arrays have exactly the length the field takes, in TOML as in JSON.
//! Directions (`task.direction`, `normal`, `tangent`) are normalised without
//! overflow, so `[0, 0, 1e160]` reads as `[0, 0, 1]`; a zero or non-finite
//! direction is an error at its field.

use std::path::Path;

use nalgebra::{DMatrix, DVector, Vector3};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::contact::{contact_frame, Component, Contact, ContactModel, FrameError, Friction, COMPONENT_NAMES};
use crate::contact_mode::ContactMode;
use crate::error::MetricError;
use crate::located::{unit_direction, DirectionError, Exact, FieldLocator, LocatedError};
use crate::modes::{modes_from_twist, MODE_TOLERANCE};
use crate::problem::{GraspProblem, Manipulator};
use crate::screw::{Pitch, Screw, Twist, Wrench};

/// The syntax of a problem file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProblemFormat {
    /// TOML (the default).
    Toml,
    /// JSON with the same fields.
    Json,
}

impl ProblemFormat {
    /// JSON for a `.json` extension, TOML otherwise.
    #[must_use]
    pub fn from_path(path: &Path) -> Self {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("json") => ProblemFormat::Json,
            _ => ProblemFormat::Toml,
        }
    }
}

/// A problem file (SPEC section 7), TOML or JSON.
/// The JSON Schema (2020-12) of a problem file in its JSON form (a TOML
/// problem file is the same document), generated from the reader's types;
/// committed as `harness/metric/schema/problem.schema.json`. The reader
/// checks more than the schema can say (units, ranges, lengths of `e`).
#[must_use]
pub fn problem_schema() -> String {
    let schema = schemars::schema_for!(FileProblem);
    serde_json::to_string_pretty(&schema).expect("a schema serialises") + "\n"
}

#[derive(Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(title = "harness problem file")]
struct FileProblem {
    task: FileTask,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    finger: Vec<FileContact>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    environment: Vec<FileContact>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    external: Option<FileExternal>,
    /// The inertial wrench of a timed pose (SPEC section 12) in `{b}`: the
    /// contacts balance `external - inertial`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    inertial: Option<FileInertial>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    manipulator: Vec<FileManipulator>,
}

#[derive(Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
struct FileTask {
    direction: Exact<f64, 3>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    point: Option<Exact<f64, 3>>,
    pitch: FilePitch,
    /// The task's motion twist `[vx, vy, vz, wx, wy, wz]` in `{b}` (`v` the
    /// velocity of `{b}`'s origin), read with `modes = "from_twist"`; default
    /// SPEC section 9's (a translation along `l` for `h = 0`, a rotation about
    /// the axis for `h = inf`; required for any other pitch).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    twist: Option<Exact<f64, 6>>,
    /// `"from_twist"`: every environment contact's mode derived from the twist.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    modes: Option<FileModes>,
    /// The tolerance of `modes = "from_twist"`, m per unit of task motion (default 1e-9).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    mode_tolerance: Option<f64>,
}

/// How the environment contacts' modes are decided.
#[derive(Debug, Deserialize, Serialize, JsonSchema, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
enum FileModes {
    /// From `[task] twist` (or its default), SPEC section 9.
    FromTwist,
}

/// An environment contact's mode (SPEC section 9).
#[derive(Debug, Deserialize, Serialize, JsonSchema, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
enum FileMode {
    /// The paper's friction cone (the default).
    Sticking,
    /// Friction on the cone's boundary against `slip`.
    Sliding,
    /// Lifted off: no wrench, its bounds dropped.
    Separating,
    /// Driven into its support: the solve's status is `blocked` (what a dump of a blocked pose writes).
    Blocked,
}

#[derive(Debug, Deserialize, Serialize, JsonSchema)]
#[serde(untagged)]
enum FilePitch {
    Number(f64),
    Text(String),
}

#[derive(Debug, Deserialize, Serialize, JsonSchema, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
enum FileModel {
    Sfce,
    Pcwf,
    Frictionless,
    Fixed,
}

#[derive(Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
struct FileContact {
    name: String,
    model: FileModel,
    position: Exact<f64, 3>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    normal: Option<Exact<f64, 3>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    tangent: Option<Exact<f64, 3>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    mu: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    e: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    fn_max: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    fn_min: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    fixed: Option<FileComponents<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    bounds: Option<FileComponents<Exact<f64, 2>>>,
    /// fixed only: a helical (screw) joint about the frame's z axis, m/rad:
    /// fz is free (or bounded by fn_min/fn_max) and m_z moves with it by
    /// `-helical_pitch fz` (the thread's reaction does no work along its twist).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    helical_pitch: Option<f64>,
    /// sfce only: the torsion cap `|m_n| <= sigma f_n`, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    sigma: Option<f64>,
    /// Environment contacts only: `sticking` (default), `sliding`, `separating` or `blocked`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    mode: Option<FileMode>,
    /// With `mode = "sliding"`: `[s_t, s_o]` or `[s_t, s_o, w_n]` in the contact frame (only its direction matters).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    slip: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields, bound(deserialize = "T: Deserialize<'de>"))]
struct FileComponents<T> {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    fx: Option<T>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    fy: Option<T>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    fz: Option<T>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    mx: Option<T>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    my: Option<T>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    mz: Option<T>,
}

impl<T> Default for FileComponents<T> {
    fn default() -> Self {
        Self { fx: None, fy: None, fz: None, mx: None, my: None, mz: None }
    }
}

impl<T: Copy> FileComponents<T> {
    fn get(&self) -> [Option<T>; 6] {
        [self.fx, self.fy, self.fz, self.mx, self.my, self.mz]
    }

    fn from_array(a: [Option<T>; 6]) -> Self {
        Self { fx: a[0], fy: a[1], fz: a[2], mx: a[3], my: a[4], mz: a[5] }
    }
}

/// `[f_in; tau_in]` in `{b}`, moment about the origin of `{b}`.
#[derive(Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
struct FileInertial {
    /// `f_in`, N.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    force: Option<Exact<f64, 3>>,
    /// `tau_in`, N·m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    moment: Option<Exact<f64, 3>>,
}

#[derive(Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
struct FileExternal {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    force: Option<Exact<f64, 3>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    point: Option<Exact<f64, 3>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    moment: Option<Exact<f64, 3>>,
}

#[derive(Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
struct FileManipulator {
    finger: String,
    jacobian: Vec<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    gravity_torque: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    torque_min: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    torque_max: Option<Vec<f64>>,
}

/// A semantic error before it is located in the file: the field's path and a message.
struct FieldError {
    field: String,
    message: String,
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
    fn into_problem(self) -> Result<GraspProblem, FieldError> {
        let direction = direction3("task.direction", self.task.direction, "the task screw's direction l")?;
        let point = finite3("task.point", self.task.point.unwrap_or(Exact([0.0; 3])))?;
        let pitch = match self.task.pitch {
            FilePitch::Number(h) => Pitch::Finite(finite("task.pitch", h)?),
            FilePitch::Text(s) if matches!(s.trim().to_ascii_lowercase().as_str(), "inf" | "infinity" | "+inf") => {
                Pitch::Infinite
            }
            FilePitch::Text(s) => return field_err("task.pitch", format!("must be a number or \"inf\", got {s:?}")),
        };
        let Some(task) = Screw::new(direction, point, pitch) else {
            return field_err("task.direction", "must be non-zero (the task screw's direction l)");
        };
        let mut problem = GraspProblem::new(task);
        for (i, c) in self.finger.into_iter().enumerate() {
            problem.fingers.push(c.into_contact(&format!("finger[{i}]"))?);
        }
        for (i, c) in self.environment.into_iter().enumerate() {
            problem.environment.push(c.into_contact(&format!("environment[{i}]"))?);
        }
        let mut from_twist = None;
        match (self.task.modes, self.task.twist, self.task.mode_tolerance) {
            (Some(FileModes::FromTwist), twist, tol) => {
                let twist = match twist {
                    Some(t) => {
                        let v: Vec<f64> =
                            t.iter().enumerate().map(|(k, x)| finite(&format!("task.twist[{k}]"), *x)).collect::<Result<_, _>>()?;
                        Twist::new(Vector3::new(v[0], v[1], v[2]), Vector3::new(v[3], v[4], v[5]))
                    }
                    None => match task.task_motion_twist() {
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
                from_twist = Some((twist, tol));
            }
            (None, Some(_), _) => {
                return field_err("task.twist", "is read only with modes = \"from_twist\": add it, or remove twist")
            }
            (None, None, Some(_)) => {
                return field_err(
                    "task.mode_tolerance",
                    "is read only with modes = \"from_twist\": add it, or remove mode_tolerance",
                )
            }
            (None, None, None) => {}
        }
        if let Some((twist, tol)) = from_twist {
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
            let zero = Exact([0.0; 3]);
            let force = finite3("external.force", ext.force.unwrap_or(zero))?;
            let point = finite3("external.point", ext.point.unwrap_or(zero))?;
            let moment = finite3("external.moment", ext.moment.unwrap_or(zero))?;
            problem.external = Wrench::from_force_at_point(force, point, moment);
            if !problem.external.to_vector().iter().all(|v| v.is_finite()) {
                return field_err(
                    "external.point",
                    "the moment of `force` about {b}'s origin overflows: use smaller numbers",
                );
            }
        }
        if let Some(inertial) = self.inertial {
            let zero = Exact([0.0; 3]);
            problem.inertial = Wrench {
                force_n: finite3("inertial.force", inertial.force.unwrap_or(zero))?,
                moment_nm: finite3("inertial.moment", inertial.moment.unwrap_or(zero))?,
            };
        }
        for (j, m) in self.manipulator.into_iter().enumerate() {
            let at = |f: &str| format!("manipulator[{j}].{f}");
            let Some(finger) = problem.fingers.iter().position(|c| c.name == m.finger) else {
                let names: Vec<&str> = problem.fingers.iter().map(|c| c.name.as_str()).collect();
                return field_err(at("finger"), format!("no finger named {:?}; fingers are {names:?}", m.finger));
            };
            if m.jacobian.len() != 6 {
                return field_err(
                    at("jacobian"),
                    format!("must have 6 rows (twist v then omega in the contact frame), got {}", m.jacobian.len()),
                );
            }
            let k = m.jacobian[0].len();
            if k == 0 {
                return field_err(at("jacobian"), "rows must have at least one column (one per joint)");
            }
            for (r, row) in m.jacobian.iter().enumerate() {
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
            let jacobian = DMatrix::from_fn(6, k, |r, q| m.jacobian[r][q]);
            let vec_or = |name: &str, v: Option<Vec<f64>>, default: f64| -> Result<DVector<f64>, FieldError> {
                match v {
                    None => Ok(DVector::from_element(k, default)),
                    Some(v) if v.len() != k => {
                        field_err(at(name), format!("must have {k} entries (one per Jacobian column), got {}", v.len()))
                    }
                    Some(v) => finite_vec(&at(name), &v),
                }
            };
            problem.manipulators.push(Manipulator {
                finger,
                gravity_torque_nm: vec_or("gravity_torque", m.gravity_torque, 0.0)?,
                torque_min_nm: vec_or("torque_min", m.torque_min, f64::NEG_INFINITY)?,
                torque_max_nm: vec_or("torque_max", m.torque_max, f64::INFINITY)?,
                jacobian,
            });
        }
        Ok(problem)
    }
}

impl FileContact {
    fn into_contact(self, at: &str) -> Result<Contact, FieldError> {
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
        let frame = contact_frame(position, normal, tangent).or_else(|e| match e {
            FrameError::BadNormal => field_err(field("normal"), "must be finite and non-zero"),
            FrameError::BadTangent => {
                field_err(field("tangent"), "must be finite, non-zero and not parallel to the normal")
            }
        })?;
        let not_read = |name: &str, present: bool| -> Result<(), FieldError> {
            if present {
                field_err(field(name), format!("is not read by the {:?} model; remove it", self.model))
            } else {
                Ok(())
            }
        };
        let model = match self.model {
            FileModel::Sfce | FileModel::Pcwf => {
                not_read("fixed", self.fixed.is_some())?;
                not_read("helical_pitch", self.helical_pitch.is_some())?;
                not_read("bounds", self.bounds.is_some())?;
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
                let (need, what) =
                    if sfce { (3, "[e_t, e_o, e_n]") } else { (2, "[e_t, e_o] (a third entry is ignored)") };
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
                    not_read("sigma", self.sigma.is_some())?;
                }
                let sigma_m = self.sigma.map(|v| finite(&field("sigma"), v)).transpose()?;
                if let Some(v) = sigma_m {
                    if v < 0.0 {
                        return field_err(field("sigma"), format!("must be >= 0 (m: |m_n| <= sigma f_n), got {v}"));
                    }
                }
                let fr = Friction { mu, e_t: e[0], e_o: e[1], e_n_m: if sfce { e[2] } else { 1.0 }, sigma_m };
                if sfce {
                    ContactModel::Sfce(fr)
                } else {
                    ContactModel::Pcwf(fr)
                }
            }
            FileModel::Frictionless => {
                not_read("sigma", self.sigma.is_some())?;
                not_read("mu", self.mu.is_some())?;
                not_read("e", self.e.is_some())?;
                not_read("fixed", self.fixed.is_some())?;
                not_read("helical_pitch", self.helical_pitch.is_some())?;
                not_read("bounds", self.bounds.is_some())?;
                ContactModel::Frictionless
            }
            FileModel::Fixed => {
                not_read("sigma", self.sigma.is_some())?;
                not_read("mu", self.mu.is_some())?;
                not_read("e", self.e.is_some())?;
                let values = self.fixed.unwrap_or_default().get();
                let bounds = self.bounds.unwrap_or_default().get();
                let mut comps = [Component::Free; 6];
                for k in 0..6 {
                    let name = COMPONENT_NAMES[k];
                    comps[k] = match (values[k], bounds[k]) {
                        (Some(_), Some(_)) => {
                            return field_err(
                                format!("{at}.bounds.{name}"),
                                format!("{name} is already held by fixed.{name}"),
                            )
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
                ContactModel::Fixed(comps)
            }
        };
        let mode = match (self.mode, self.slip) {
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
        };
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
}

/// Reads a problem file (TOML, or JSON for a `.json` extension).
pub fn read_problem(path: &Path) -> Result<GraspProblem, MetricError> {
    let text =
        std::fs::read_to_string(path).map_err(|source| MetricError::Io { path: path.display().to_string(), source })?;
    parse_problem(&text, &path.display().to_string(), ProblemFormat::from_path(path))
}

/// Parses a problem from text; `file` names it in errors. Every error about
/// the text is a [`MetricError::File`] that names the file, the field and,
/// wherever the field (or the table it is missing from) is written, its line
/// and column, in TOML as in JSON.
pub fn parse_problem(text: &str, file: &str, format: ProblemFormat) -> Result<GraspProblem, MetricError> {
    let path = Path::new(file);
    let locator = match format {
        ProblemFormat::Toml => FieldLocator::toml(text),
        ProblemFormat::Json => FieldLocator::json(text),
    };
    let parsed: FileProblem = match format {
        ProblemFormat::Toml => toml::from_str(text).map_err(|e| locator.toml_error(path, &e))?,
        ProblemFormat::Json => serde_json::from_str(text).map_err(|e| {
            // serde_json's message ends in " at line L column C": the place goes in front instead
            let message = e.to_string();
            let message = message.rsplit_once(" at line ").map_or(message.as_str(), |(m, _)| m).to_string();
            let offset = locator.offset_of(e.line(), e.column());
            let (line, column) = locator.line_col(offset);
            LocatedError::new(path, locator.field_at(offset), message).at(line, column)
        })?,
    };
    let problem = parsed.into_problem().map_err(|FieldError { field, message }| locator.error(path, field, message))?;
    problem.validate().map_err(|e| match e {
        MetricError::Invalid { field, message } => MetricError::File(locator.error(path, field, message)),
        other => other,
    })?;
    Ok(problem)
}

/// Writes a problem as a TOML problem file that [`parse_problem`] reads back
/// to the same problem.
#[must_use]
pub fn problem_to_toml(problem: &GraspProblem) -> String {
    let v3 = |v: Vector3<f64>| Exact([v.x, v.y, v.z]);
    let contact = |c: &Contact| {
        let r = c.body_from_contact.rotation;
        let (mut mu, mut e, mut fixed, mut bounds, mut sigma, mut helical_pitch) = (None, None, None, None, None, None);
        let model = match &c.model {
            ContactModel::Sfce(f) => {
                mu = Some(f.mu);
                e = Some(vec![f.e_t, f.e_o, f.e_n_m]);
                sigma = f.sigma_m;
                FileModel::Sfce
            }
            ContactModel::Pcwf(f) => {
                mu = Some(f.mu);
                e = Some(vec![f.e_t, f.e_o]);
                FileModel::Pcwf
            }
            ContactModel::Frictionless => FileModel::Frictionless,
            ContactModel::Fixed(comps) => {
                let mut values = [None; 6];
                let mut boxes = [None; 6];
                for (k, comp) in comps.iter().enumerate() {
                    match *comp {
                        Component::Free => {}
                        Component::Value(v) => values[k] = Some(v),
                        Component::Boxed { min, max } => boxes[k] = Some(Exact([min, max])),
                        Component::Helical { pitch_m_per_rad } => helical_pitch = Some(pitch_m_per_rad),
                    }
                }
                fixed = values.iter().any(Option::is_some).then(|| FileComponents::from_array(values));
                bounds = boxes.iter().any(Option::is_some).then(|| FileComponents::from_array(boxes));
                FileModel::Fixed
            }
        };
        FileContact {
            name: c.name.clone(),
            model,
            position: v3(c.position()),
            normal: Some(v3(r * Vector3::z())),
            tangent: Some(v3(r * Vector3::x())),
            mu,
            e,
            fn_max: c.fn_max_n,
            fn_min: c.fn_min_n,
            fixed,
            bounds,
            helical_pitch,
            sigma,
            mode: match c.mode {
                ContactMode::Sticking => None,
                ContactMode::Sliding { .. } => Some(FileMode::Sliding),
                ContactMode::Separating => Some(FileMode::Separating),
                ContactMode::Blocked => Some(FileMode::Blocked),
            },
            slip: match c.mode {
                ContactMode::Sliding { slip } => Some(slip.to_vec()),
                _ => None,
            },
        }
    };
    let finite_or_none = |v: &DVector<f64>| v.iter().all(|x| x.is_finite()).then(|| v.iter().copied().collect());
    let file = FileProblem {
        task: FileTask {
            direction: v3(problem.task.direction.into_inner()),
            point: Some(v3(problem.task.point_m)),
            pitch: match problem.task.pitch {
                Pitch::Finite(h) => FilePitch::Number(h),
                Pitch::Infinite => FilePitch::Text("inf".into()),
            },
            twist: None,
            modes: None,
            mode_tolerance: None,
        },
        finger: problem.fingers.iter().map(contact).collect(),
        environment: problem.environment.iter().map(contact).collect(),
        external: Some(FileExternal {
            force: Some(v3(problem.external.force_n)),
            point: Some(Exact([0.0; 3])),
            moment: Some(v3(problem.external.moment_nm)),
        }),
        inertial: (problem.inertial.to_vector().norm() > 0.0).then(|| FileInertial {
            force: Some(v3(problem.inertial.force_n)),
            moment: Some(v3(problem.inertial.moment_nm)),
        }),
        manipulator: problem
            .manipulators
            .iter()
            .map(|m| FileManipulator {
                finger: problem.fingers[m.finger].name.clone(),
                jacobian: (0..6).map(|r| m.jacobian.row(r).iter().copied().collect()).collect(),
                gravity_torque: Some(m.gravity_torque_nm.iter().copied().collect()),
                torque_min: finite_or_none(&m.torque_min_nm),
                torque_max: finite_or_none(&m.torque_max_nm),
            })
            .collect(),
    };
    toml::to_string(&file).expect("a problem always serialises to TOML")
}
