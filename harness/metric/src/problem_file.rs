//! The problem file of SPEC section 7 (TOML, or JSON with the same fields):
//! reading with errors that name the file, line, column and field, and
//! writing (what `harness run --dump-problems` produces).

use std::ops::Range;
use std::path::Path;

use nalgebra::{DMatrix, DVector, Vector3};
use serde::{Deserialize, Serialize};

use crate::contact::{contact_frame, Component, Contact, ContactModel, FrameError, Friction, COMPONENT_NAMES};
use crate::error::MetricError;
use crate::problem::{GraspProblem, Manipulator};
use crate::screw::{Pitch, Screw, Wrench};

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

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct FileProblem {
    task: FileTask,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    finger: Vec<FileContact>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    environment: Vec<FileContact>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    external: Option<FileExternal>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    manipulator: Vec<FileManipulator>,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct FileTask {
    direction: [f64; 3],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    point: Option<[f64; 3]>,
    pitch: FilePitch,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(untagged)]
enum FilePitch {
    Number(f64),
    Text(String),
}

#[derive(Debug, Deserialize, Serialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
enum FileModel {
    Sfce,
    Pcwf,
    Frictionless,
    Fixed,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct FileContact {
    name: String,
    model: FileModel,
    position: [f64; 3],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    normal: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    tangent: Option<[f64; 3]>,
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
    bounds: Option<FileComponents<[f64; 2]>>,
}

#[derive(Debug, Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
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

impl<T: Copy> FileComponents<T> {
    fn get(&self) -> [Option<T>; 6] {
        [self.fx, self.fy, self.fz, self.mx, self.my, self.mz]
    }

    fn from_array(a: [Option<T>; 6]) -> Self {
        Self { fx: a[0], fy: a[1], fz: a[2], mx: a[3], my: a[4], mz: a[5] }
    }
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct FileExternal {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    force: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    point: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    moment: Option<[f64; 3]>,
}

#[derive(Debug, Deserialize, Serialize)]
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

/// A semantic error before it is located in the file.
struct FieldError {
    path: String,
    message: String,
}

fn field_err<T>(path: impl Into<String>, message: impl Into<String>) -> Result<T, FieldError> {
    Err(FieldError { path: path.into(), message: message.into() })
}

fn finite3(path: &str, v: [f64; 3]) -> Result<Vector3<f64>, FieldError> {
    for (i, x) in v.iter().enumerate() {
        if !x.is_finite() {
            return field_err(format!("{path}[{i}]"), format!("must be a finite number, got {x}"));
        }
    }
    Ok(Vector3::from(v))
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
        let direction = finite3("task.direction", self.task.direction)?;
        let point = finite3("task.point", self.task.point.unwrap_or([0.0; 3]))?;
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
        if let Some(ext) = self.external {
            let force = finite3("external.force", ext.force.unwrap_or([0.0; 3]))?;
            let point = finite3("external.point", ext.point.unwrap_or([0.0; 3]))?;
            let moment = finite3("external.moment", ext.moment.unwrap_or([0.0; 3]))?;
            problem.external = Wrench::from_force_at_point(force, point, moment);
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
        let tangent = self.tangent.map(|t| finite3(&field("tangent"), t)).transpose()?;
        let is_fixed = self.model == FileModel::Fixed;
        let normal = match self.normal {
            Some(n) => finite3(&field("normal"), n)?,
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
                let fr = Friction { mu, e_t: e[0], e_o: e[1], e_n_m: if sfce { e[2] } else { 1.0 } };
                if sfce {
                    ContactModel::Sfce(fr)
                } else {
                    ContactModel::Pcwf(fr)
                }
            }
            FileModel::Frictionless => {
                not_read("mu", self.mu.is_some())?;
                not_read("e", self.e.is_some())?;
                not_read("fixed", self.fixed.is_some())?;
                not_read("bounds", self.bounds.is_some())?;
                ContactModel::Frictionless
            }
            FileModel::Fixed => {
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
                        (None, Some([lo, hi])) => {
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
                ContactModel::Fixed(comps)
            }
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
        Ok(Contact { name: self.name, body_from_contact: frame, model, fn_min_n: fn_min, fn_max_n: fn_max })
    }
}

/// Reads a problem file (TOML, or JSON for a `.json` extension).
pub fn read_problem(path: &Path) -> Result<GraspProblem, MetricError> {
    let text =
        std::fs::read_to_string(path).map_err(|source| MetricError::Io { path: path.display().to_string(), source })?;
    parse_problem(&text, &path.display().to_string(), ProblemFormat::from_path(path))
}

/// Parses a problem from text; `file` names it in errors.
pub fn parse_problem(text: &str, file: &str, format: ProblemFormat) -> Result<GraspProblem, MetricError> {
    let located = |span: Option<Range<usize>>, field: String, message: String| {
        let (line, column) = span.map(|s| line_col(text, s.start)).unwrap_or((0, 0));
        MetricError::File { file: file.to_string(), line, column, field, message }
    };
    let parsed: FileProblem = match format {
        ProblemFormat::Toml => toml::from_str(text).map_err(|e| {
            let span = e.span();
            let field = span.as_ref().map(|s| toml_path_at(text, s.start)).unwrap_or_default();
            located(span, field, e.message().trim().to_string())
        })?,
        ProblemFormat::Json => serde_json::from_str(text).map_err(|e| MetricError::File {
            file: file.to_string(),
            line: e.line(),
            column: e.column(),
            field: String::new(),
            message: e.to_string(),
        })?,
    };
    let problem = parsed.into_problem().map_err(|FieldError { path, message }| {
        let span = match format {
            ProblemFormat::Toml => toml_span_of(text, &path),
            ProblemFormat::Json => None,
        };
        located(span, path, message)
    })?;
    problem.validate().map_err(|e| match e {
        MetricError::Invalid { field, message } => {
            let span = if format == ProblemFormat::Toml { toml_span_of(text, &field) } else { None };
            located(span, field, message)
        }
        other => other,
    })?;
    Ok(problem)
}

/// Locates a field path (`finger[1].mu`, `object.shape.size[2]`) in TOML text:
/// the 1-based line and column of the deepest key or array element along the
/// path that exists, `(0, 0)` when nothing matches. Shared with the scenario
/// files of `grasp-scene` so that every file error names its place the same way.
#[must_use]
pub fn toml_locate_field(text: &str, path: &str) -> (usize, usize) {
    toml_span_of(text, path).map(|s| line_col(text, s.start)).unwrap_or((0, 0))
}

/// The field path and 1-based line and column of a byte offset in TOML text
/// (for a `toml::de::Error`'s span): the deepest key or value containing it.
#[must_use]
pub fn toml_field_at(text: &str, offset: usize) -> (String, usize, usize) {
    let (line, column) = line_col(text, offset);
    (toml_path_at(text, offset), line, column)
}

/// 1-based line and column of a byte offset.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rfind('\n').map_or(before.len(), |i| before.len() - i - 1) + 1;
    (line, column)
}

enum Seg {
    Key(String),
    Index(usize),
}

fn parse_path(path: &str) -> Vec<Seg> {
    let mut segs = Vec::new();
    for part in path.split('.') {
        let mut rest = part;
        if let Some(i) = rest.find('[') {
            if i > 0 {
                segs.push(Seg::Key(rest[..i].to_string()));
            }
            rest = &rest[i..];
            while let Some(stripped) = rest.strip_prefix('[') {
                let end = stripped.find(']').unwrap_or(stripped.len());
                if let Ok(n) = stripped[..end].parse() {
                    segs.push(Seg::Index(n));
                }
                rest = stripped.get(end + 1..).unwrap_or("");
            }
        } else if !rest.is_empty() {
            segs.push(Seg::Key(rest.to_string()));
        }
    }
    segs
}

/// The span of the deepest existing element along a field path.
fn toml_span_of(text: &str, path: &str) -> Option<Range<usize>> {
    use toml::de::{DeTable, DeValue};
    let root = DeTable::parse(text).ok()?;
    let segs = parse_path(path);
    let mut table: Option<&DeTable> = Some(root.get_ref());
    let mut value: Option<&toml::Spanned<DeValue>> = None;
    let mut best: Option<Range<usize>> = None;
    for seg in &segs {
        match seg {
            Seg::Key(k) => {
                let t = table?;
                let (key, v) = t.iter().find(|(key, _)| key.get_ref().as_ref() == k.as_str())?;
                best = Some(key.span());
                value = Some(v);
            }
            Seg::Index(i) => {
                let Some(DeValue::Array(a)) = value.map(|v| v.get_ref()) else { return best };
                let item = a.get(*i)?;
                let span = item.span();
                if span.start < span.end {
                    best = Some(span);
                }
                value = Some(item);
            }
        }
        table = match value.map(|v| v.get_ref()) {
            Some(DeValue::Table(t)) => Some(t),
            _ => None,
        };
    }
    best
}

/// The field path (`finger[1].mu`) of the deepest key or value containing `offset`.
fn toml_path_at(text: &str, offset: usize) -> String {
    use toml::de::{DeTable, DeValue};
    fn walk(t: &DeTable, offset: usize, prefix: &str, best: &mut Option<(usize, String)>) {
        for (k, v) in t.iter() {
            let path = if prefix.is_empty() { k.get_ref().to_string() } else { format!("{prefix}.{}", k.get_ref()) };
            let contains = |r: Range<usize>| r.start <= offset && offset <= r.end;
            for span in [k.span(), v.span()] {
                if contains(span.clone()) {
                    let width = span.end - span.start;
                    if best.as_ref().is_none_or(|(w, _)| width <= *w) {
                        *best = Some((width, path.clone()));
                    }
                }
            }
            visit(v.get_ref(), offset, &path, best);
        }
    }
    fn visit(v: &DeValue, offset: usize, path: &str, best: &mut Option<(usize, String)>) {
        match v {
            DeValue::Table(t) => walk(t, offset, path, best),
            DeValue::Array(a) => {
                for (i, item) in a.iter().enumerate() {
                    let p = format!("{path}[{i}]");
                    let s = item.span();
                    if s.start <= offset && offset <= s.end && s.start < s.end {
                        let width = s.end - s.start;
                        if best.as_ref().is_none_or(|(w, _)| width <= *w) {
                            *best = Some((width, p.clone()));
                        }
                    }
                    visit(item.get_ref(), offset, &p, best);
                }
            }
            _ => {}
        }
    }
    let Ok(root) = DeTable::parse(text) else { return String::new() };
    let mut best = None;
    walk(root.get_ref(), offset, "", &mut best);
    best.map(|(_, p)| p).unwrap_or_default()
}

/// Writes a problem as a TOML problem file that [`parse_problem`] reads back
/// to the same problem.
#[must_use]
pub fn problem_to_toml(problem: &GraspProblem) -> String {
    let v3 = |v: Vector3<f64>| [v.x, v.y, v.z];
    let contact = |c: &Contact| {
        let r = c.body_from_contact.rotation;
        let (mut mu, mut e, mut fixed, mut bounds) = (None, None, None, None);
        let model = match &c.model {
            ContactModel::Sfce(f) => {
                mu = Some(f.mu);
                e = Some(vec![f.e_t, f.e_o, f.e_n_m]);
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
                        Component::Boxed { min, max } => boxes[k] = Some([min, max]),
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
        },
        finger: problem.fingers.iter().map(contact).collect(),
        environment: problem.environment.iter().map(contact).collect(),
        external: Some(FileExternal {
            force: Some(v3(problem.external.force_n)),
            point: Some([0.0; 3]),
            moment: Some(v3(problem.external.moment_nm)),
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
