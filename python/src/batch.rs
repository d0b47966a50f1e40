//! Many problems of one structure from flat arrays: what `solve_batch` of the
//! Python package solves, and what the benchmark binary times without Python.
//!
//! A template problem gives the structure (its contacts, their models and
//! names, the modes of the environment contacts, the manipulators); each
//! array, when given, replaces one kind of number of every problem. Contacts
//! are indexed fingers first, then environment contacts, in the template's
//! order (`C` of them). An array has its per-problem shape (the same value
//! for every problem) or a leading batch dimension `B`:
//!
//! | array | per problem | replaces |
//! | --- | --- | --- |
//! | `positions` | `(C, 3)` | contact points in `{b}`, m |
//! | `normals` | `(C, 3)` | inward normals (normalised as a problem file's are) |
//! | `tangents` | `(C, 3)` | tangent hints (default: the template frame's `t`) |
//! | `mu` | `(C,)` | friction coefficients (read for `sfce` and `pcwf`) |
//! | `e` | `(C, 3)` | `[e_t, e_o, e_n]` (`sfce`; `pcwf` reads the first two) |
//! | `fn_min` | `(C,)` | lower normal-force bounds, N (`-inf`: none) |
//! | `fn_max` | `(C,)` | upper normal-force bounds, N (`inf`: none) |
//! | `fixed` | `(C, 6)` | the values a `fixed` support holds (only its held components are read) |
//! | `task_direction` | `(3,)` | the task screw's `l` |
//! | `task_point` | `(3,)` | a point `q` on its axis, m |
//! | `task_pitch` | `()` | its pitch `h` (`inf`: a pure moment) |
//! | `external` | `(6,)` | the external wrench `[f; tau]` in `{b}`, moment about its origin |
//!
//! Every problem is built exactly as the problem-file reader builds the same
//! numbers (directions normalised by [`grasp_metric::unit_direction`], frames
//! by [`grasp_metric::contact_frame`]) and solved by
//! [`grasp_metric::MetricSolver::without_reuse`], as `harness solve` solves a
//! file: a batch gives the same bits as a loop over the problem files.

use std::ops::Range;

use grasp_metric::{
    contact_frame, unit_direction, Component, ContactModel, DirectionError, FrameError, GraspProblem, MetricError,
    MetricSettings, MetricSolver, Pitch, Screw, StatusKind, Wrench,
};
use nalgebra::{Isometry3, Vector3};
use rayon::iter::Either;
use rayon::prelude::*;

/// The arrays a batch reads, in the order of the table above.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Field {
    /// `positions`, `(C, 3)`.
    Positions,
    /// `normals`, `(C, 3)`.
    Normals,
    /// `tangents`, `(C, 3)`.
    Tangents,
    /// `mu`, `(C,)`.
    Mu,
    /// `e`, `(C, 3)`.
    E,
    /// `fn_min`, `(C,)`.
    FnMin,
    /// `fn_max`, `(C,)`.
    FnMax,
    /// `fixed`, `(C, 6)`.
    Fixed,
    /// `task_direction`, `(3,)`.
    TaskDirection,
    /// `task_point`, `(3,)`.
    TaskPoint,
    /// `task_pitch`, `()`.
    TaskPitch,
    /// `external`, `(6,)`.
    External,
}

impl Field {
    /// Every field, in table order.
    pub const ALL: [Field; 12] = [
        Field::Positions,
        Field::Normals,
        Field::Tangents,
        Field::Mu,
        Field::E,
        Field::FnMin,
        Field::FnMax,
        Field::Fixed,
        Field::TaskDirection,
        Field::TaskPoint,
        Field::TaskPitch,
        Field::External,
    ];

    /// The array's name (the keyword argument of `solve_batch`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Field::Positions => "positions",
            Field::Normals => "normals",
            Field::Tangents => "tangents",
            Field::Mu => "mu",
            Field::E => "e",
            Field::FnMin => "fn_min",
            Field::FnMax => "fn_max",
            Field::Fixed => "fixed",
            Field::TaskDirection => "task_direction",
            Field::TaskPoint => "task_point",
            Field::TaskPitch => "task_pitch",
            Field::External => "external",
        }
    }

    /// The field with this name.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Field> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }

    /// The per-problem shape for a template with `contacts` contacts.
    #[must_use]
    pub fn shape(self, contacts: usize) -> Vec<usize> {
        match self {
            Field::Positions | Field::Normals | Field::Tangents | Field::E => vec![contacts, 3],
            Field::Mu | Field::FnMin | Field::FnMax => vec![contacts],
            Field::Fixed => vec![contacts, 6],
            Field::TaskDirection | Field::TaskPoint => vec![3],
            Field::TaskPitch => vec![],
            Field::External => vec![6],
        }
    }
}

/// A bad batch: the array (with an index where one element is at fault, as
/// `normals[12, 1, 0]`) or the template field, and what is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BatchError {
    /// `positions`, `mu[3, 0]`, or `problem 7: finger[0].fn_min`.
    pub field: String,
    /// What is wrong and what would be valid.
    pub message: String,
}

impl std::fmt::Display for BatchError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.field, self.message)
    }
}

impl std::error::Error for BatchError {}

fn bad<T>(field: impl Into<String>, message: impl Into<String>) -> Result<T, BatchError> {
    Err(BatchError { field: field.into(), message: message.into() })
}

/// One array: its values (row-major) and whether it has the batch dimension.
#[derive(Clone, Copy, Debug)]
struct Column<'a> {
    data: &'a [f64],
    batched: bool,
    /// Values per problem.
    stride: usize,
}

/// A template and the arrays that vary it: `count` problems.
#[derive(Debug)]
pub struct Batch<'a> {
    template: GraspProblem,
    columns: [Option<Column<'a>>; 12],
    count: usize,
}

fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!("({})", shape.iter().map(usize::to_string).collect::<Vec<_>>().join(", ")),
    }
}

impl<'a> Batch<'a> {
    /// Checks the arrays' shapes against the template: each has its
    /// per-problem shape or a leading batch dimension, and the batch
    /// dimensions agree. `arrays` holds `(field, shape, values)` with the
    /// values row-major. At least one array must have the batch dimension,
    /// and it must not be empty.
    pub fn new(template: GraspProblem, arrays: &[(Field, Vec<usize>, &'a [f64])]) -> Result<Self, BatchError> {
        let contacts = template.fingers.len() + template.environment.len();
        let mut columns: [Option<Column<'a>>; 12] = [None; 12];
        let mut count: Option<(usize, Field)> = None;
        for (field, shape, data) in arrays {
            let name = field.name();
            let per = field.shape(contacts);
            let batched = if *shape == per {
                false
            } else if shape.len() == per.len() + 1 && shape[1..] == per[..] {
                true
            } else {
                return bad(
                    name,
                    format!(
                        "shape {}, expected {} or (B, {}) for a template with {contacts} contacts ({} fingers, then {} environment contacts)",
                        shape_text(shape),
                        shape_text(&per),
                        per.iter().map(usize::to_string).collect::<Vec<_>>().join(", "),
                        template.fingers.len(),
                        template.environment.len()
                    )
                    .replace("(B, )", "(B,)"),
                );
            };
            let stride: usize = per.iter().product();
            let expected = if batched { shape[0] * stride } else { stride };
            if data.len() != expected {
                return bad(
                    name,
                    format!("{} values for shape {} (a bug in the caller)", data.len(), shape_text(shape)),
                );
            }
            if batched {
                match count {
                    Some((n, other)) if n != shape[0] => {
                        return bad(
                            name,
                            format!(
                                "{} problems, but {} has {n}: every batched array has the same first dimension",
                                shape[0],
                                other.name()
                            ),
                        )
                    }
                    _ => count = Some((shape[0], *field)),
                }
            }
            if columns[*field as usize].is_some() {
                return bad(name, "given twice");
            }
            columns[*field as usize] = Some(Column { data, batched, stride });
        }
        let Some((count, field)) = count else {
            return bad(
                "solve_batch",
                "no array has the batch dimension: give at least one array of shape (B, ...) (B problems)",
            );
        };
        if count == 0 {
            return bad(field.name(), "the batch is empty (its first dimension is 0): give at least one problem");
        }
        Ok(Self { template, columns, count })
    }

    /// The number of problems.
    #[must_use]
    pub fn len(&self) -> usize {
        self.count
    }

    /// Always false: an empty batch is refused by [`Batch::new`].
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// The template.
    #[must_use]
    pub fn template(&self) -> &GraspProblem {
        &self.template
    }

    /// The values of `field` for problem `i`, if the array is given.
    fn values(&self, field: Field, i: usize) -> Option<&'a [f64]> {
        self.columns[field as usize].map(|c| {
            let start = if c.batched { i * c.stride } else { 0 };
            &c.data[start..start + c.stride]
        })
    }

    fn index(&self, field: Field, i: usize, rest: &[usize]) -> String {
        let batched = self.columns[field as usize].is_some_and(|c| c.batched);
        let mut idx: Vec<String> = Vec::new();
        if batched {
            idx.push(i.to_string());
        }
        idx.extend(rest.iter().map(usize::to_string));
        if idx.is_empty() {
            field.name().to_string()
        } else {
            format!("{}[{}]", field.name(), idx.join(", "))
        }
    }

    /// A finite value of `field` at `rest` of problem `i`.
    fn finite(&self, field: Field, i: usize, rest: &[usize], v: f64) -> Result<f64, BatchError> {
        if v.is_finite() {
            Ok(v)
        } else {
            bad(self.index(field, i, rest), format!("must be a finite number, got {v}"))
        }
    }

    fn vector(&self, field: Field, i: usize, c: usize) -> Result<Option<Vector3<f64>>, BatchError> {
        let Some(v) = self.values(field, i) else { return Ok(None) };
        let mut out = [0.0; 3];
        for (k, x) in out.iter_mut().enumerate() {
            *x = self.finite(field, i, &[c, k], v[3 * c + k])?;
        }
        Ok(Some(Vector3::from(out)))
    }

    fn direction(&self, field: Field, i: usize, c: usize, what: &str) -> Result<Option<Vector3<f64>>, BatchError> {
        let Some(v) = self.vector(field, i, c)? else { return Ok(None) };
        match unit_direction(v) {
            Ok(u) => Ok(Some(u.into_inner())),
            Err(DirectionError::Zero) => bad(self.index(field, i, &[c]), format!("must be non-zero ({what})")),
            Err(e @ DirectionError::NotFinite) => bad(self.index(field, i, &[c]), e.to_string()),
        }
    }

    /// Problem `i` (0-based), checked as the metric checks a problem.
    pub fn problem(&self, i: usize) -> Result<GraspProblem, BatchError> {
        let mut p = self.template.clone();
        self.fill(&mut p, i)?;
        p.validate().map_err(|e| self.locate(e, i))?;
        Ok(p)
    }

    /// Writes problem `i`'s array values into `p`, a working copy of the
    /// template (a clone of it, then filled for any other problems of this
    /// batch, successfully or not): what [`Batch::problem`] builds from a
    /// fresh clone, without the clone and unchecked (the solver checks).
    ///
    /// Every field an array controls is written for every problem, whatever
    /// the row holds (`fn_min = -inf` writes `None`), and every default it
    /// needs (a frame's position or tangent hint where only normals are
    /// given, the task screw's parts no array gives) is read from the
    /// template, never from `p`: nothing of an earlier problem survives
    /// into this one. The checks run in [`Batch::problem`]'s order, so the
    /// first bad value found is the same one.
    fn fill(&self, p: &mut GraspProblem, i: usize) -> Result<(), BatchError> {
        let templates = self.template.fingers.iter().chain(&self.template.environment);
        let contacts = p.fingers.iter_mut().chain(p.environment.iter_mut());
        for (c, (template, contact)) in templates.zip(contacts).enumerate() {
            debug_assert_eq!(contact.name, template.name, "a working copy of the template");
            let position = self.vector(Field::Positions, i, c)?;
            let normal = self.direction(Field::Normals, i, c, "the surface normal into the object")?;
            let tangent = self.direction(Field::Tangents, i, c, "a hint for the tangent axis t")?;
            if normal.is_some() || tangent.is_some() {
                let r = template.body_from_contact.rotation;
                let n = normal.unwrap_or_else(|| r * Vector3::z());
                let t = tangent.unwrap_or_else(|| r * Vector3::x());
                let at = position.unwrap_or_else(|| template.position());
                contact.body_from_contact = contact_frame(at, n, Some(t)).or_else(|e| {
                    let field = match (e, tangent.is_some()) {
                        (FrameError::BadNormal, _) | (FrameError::BadTangent, false) => Field::Normals,
                        (FrameError::BadTangent, true) => Field::Tangents,
                    };
                    bad(self.index(field, i, &[c]), "the tangent hint must not be parallel to the normal")
                })?;
            } else if let Some(at) = position {
                contact.body_from_contact = Isometry3::from_parts(at.into(), template.body_from_contact.rotation);
            }
            if let Some(v) = self.values(Field::Mu, i) {
                if let ContactModel::Sfce(fr) | ContactModel::Pcwf(fr) = &mut contact.model {
                    fr.mu = self.finite(Field::Mu, i, &[c], v[c])?;
                }
            }
            if let Some(v) = self.values(Field::E, i) {
                let e = |k: usize| self.finite(Field::E, i, &[c, k], v[3 * c + k]);
                match &mut contact.model {
                    ContactModel::Sfce(fr) => (fr.e_t, fr.e_o, fr.e_n_m) = (e(0)?, e(1)?, e(2)?),
                    ContactModel::Pcwf(fr) => (fr.e_t, fr.e_o) = (e(0)?, e(1)?),
                    _ => {}
                }
            }
            if let Some(v) = self.values(Field::FnMin, i) {
                contact.fn_min_n = match v[c] {
                    f64::NEG_INFINITY => None,
                    x => Some(self.finite(Field::FnMin, i, &[c], x)?),
                };
            }
            if let Some(v) = self.values(Field::FnMax, i) {
                contact.fn_max_n = match v[c] {
                    f64::INFINITY => None,
                    x => Some(self.finite(Field::FnMax, i, &[c], x)?),
                };
            }
            if let (Some(v), ContactModel::Fixed(comps)) = (self.values(Field::Fixed, i), &mut contact.model) {
                for (k, comp) in comps.iter_mut().enumerate() {
                    if let Component::Value(held) = comp {
                        *held = self.finite(Field::Fixed, i, &[c, k], v[6 * c + k])?;
                    }
                }
            }
        }
        p.task = self.task(i)?;
        if let Some(v) = self.values(Field::External, i) {
            let mut w = [0.0; 6];
            for (k, x) in w.iter_mut().enumerate() {
                *x = self.finite(Field::External, i, &[k], v[k])?;
            }
            p.external = Wrench::new(Vector3::new(w[0], w[1], w[2]), Vector3::new(w[3], w[4], w[5]));
        }
        Ok(())
    }

    /// Problem `i`'s task screw: the arrays' parts, the template's for the rest.
    fn task(&self, i: usize) -> Result<Screw, BatchError> {
        let template = &self.template.task;
        let direction = match self.direction(Field::TaskDirection, i, 0, "the task screw's direction l")? {
            Some(d) => d,
            None => template.direction.into_inner(),
        };
        let point = match self.values(Field::TaskPoint, i) {
            Some(v) => {
                let mut q = [0.0; 3];
                for (k, x) in q.iter_mut().enumerate() {
                    *x = self.finite(Field::TaskPoint, i, &[k], v[k])?;
                }
                Vector3::from(q)
            }
            None => template.point_m,
        };
        let pitch = match self.values(Field::TaskPitch, i) {
            Some([h]) if *h == f64::INFINITY => Pitch::Infinite,
            Some([h]) => Pitch::Finite(self.finite(Field::TaskPitch, i, &[], *h)?),
            _ => template.pitch,
        };
        Screw::new(direction, point, pitch).ok_or_else(|| BatchError {
            field: self.index(Field::TaskDirection, i, &[]),
            message: "must be non-zero (the task screw's direction l)".into(),
        })
    }

    /// The metric's complaint about problem `i` at the array it came from
    /// (`finger[1].mu` -> `mu[i, 1]`), or at the template's field.
    fn locate(&self, e: MetricError, i: usize) -> BatchError {
        let MetricError::Invalid { field, message } = e else {
            return BatchError { field: format!("problem {i}"), message: e.to_string() };
        };
        let fingers = self.template.fingers.len();
        let contact = |section: &str, rest: &str| -> Option<(usize, String)> {
            let (idx, tail) = rest.split_once("].")?;
            let k: usize = idx.parse().ok()?;
            Some((if section == "finger" { k } else { fingers + k }, tail.to_string()))
        };
        let mapped = if let Some(rest) = field.strip_prefix("finger[") {
            contact("finger", rest)
        } else if let Some(rest) = field.strip_prefix("environment[") {
            contact("environment", rest)
        } else {
            None
        };
        let array = match mapped.as_ref().map(|(c, tail)| (*c, tail.as_str())) {
            Some((c, "mu")) => Some((Field::Mu, vec![c])),
            Some((c, "fn_min")) => Some((Field::FnMin, vec![c])),
            Some((c, "fn_max")) => Some((Field::FnMax, vec![c])),
            Some((c, "position")) => Some((Field::Positions, vec![c])),
            Some((c, "normal")) => Some((Field::Normals, vec![c])),
            Some((c, tail)) if tail.starts_with("e[") => {
                tail[2..tail.len() - 1].parse().ok().map(|k: usize| (Field::E, vec![c, k]))
            }
            Some((c, tail)) => {
                grasp_metric::COMPONENT_NAMES.iter().position(|n| *n == tail).map(|k| (Field::Fixed, vec![c, k]))
            }
            None => match field.as_str() {
                "task.direction" => Some((Field::TaskDirection, vec![])),
                "task.point" => Some((Field::TaskPoint, vec![])),
                "task.pitch" => Some((Field::TaskPitch, vec![])),
                "external" => Some((Field::External, vec![])),
                _ => None,
            },
        };
        match array {
            Some((f, rest)) if self.columns[f as usize].is_some() => {
                BatchError { field: self.index(f, i, &rest), message }
            }
            _ => BatchError { field: format!("problem {i}: {field}"), message },
        }
    }

    /// Solves the problems `range` on rayon's current pool and writes each
    /// one's `eta` (NaN unless optimal), status code ([`status_code`]) and
    /// iterations into the outputs at the same index relative to
    /// `range.start`; with `wrenches` (`C x 6` per problem, `NaN` unless
    /// optimal) also every contact's wrench in its own frame. The first bad
    /// problem (lowest index) is the error (the outputs are then
    /// unspecified).
    ///
    /// Each worker keeps a solver and one working copy of the template that
    /// [`Batch::fill`] overwrites for each of its problems (no clone, no
    /// allocation of the batch's own per problem), and writes its outputs
    /// itself: the bits of [`Batch::problem`] solved on its own.
    pub fn solve_range(
        &self,
        range: Range<usize>,
        settings: &MetricSettings,
        out: Outputs<'_>,
    ) -> Result<(), BatchError> {
        let n = range.len();
        let contacts = self.template.fingers.len() + self.template.environment.len();
        assert!(out.eta.len() == n && out.status.len() == n && out.iterations.len() == n);
        if let Some(w) = &out.wrenches {
            assert_eq!(w.len(), n * contacts * 6);
        }
        // Each problem's `C x 6` wrenches, or nothing to write (none asked
        // for, or a template with no contacts).
        let wrenches = match out.wrenches {
            Some(w) if contacts > 0 => Either::Left(w.par_chunks_mut(contacts * 6).map(Some)),
            _ => Either::Right(rayon::iter::repeat_n((), n).map(|()| None)),
        };
        let rows = range.into_par_iter().zip(out.eta.par_iter_mut()).zip(out.status.par_iter_mut());
        let rows = rows.zip(out.iterations.par_iter_mut()).zip(wrenches);
        let first_error = rows
            .map_init(
                || (MetricSolver::without_reuse(settings.clone()), self.template.clone()),
                |(solver, problem), ((((i, eta), status), iterations), wrench)| {
                    let solved = self.fill(problem, i).and_then(|()| match solver {
                        Ok(s) => s.solve(problem).map_err(|e| self.locate(e, i)),
                        Err(e) => {
                            // A bad problem before bad settings, as `problem(i)` then the solver.
                            problem.validate().map_err(|e| self.locate(e, i))?;
                            Err(BatchError { field: "settings".into(), message: e.to_string() })
                        }
                    });
                    let s = match solved {
                        Ok(s) => s,
                        Err(e) => return Some(e),
                    };
                    *eta = s.eta().unwrap_or(f64::NAN);
                    *status = status_code(s.status().kind());
                    *iterations = s.iterations;
                    if let Some(w) = wrench {
                        if s.is_optimal() {
                            for (c, cw) in s.fingers.iter().chain(&s.environment).enumerate() {
                                w[6 * c..6 * c + 6].copy_from_slice(&cw.wrench_contact);
                            }
                        } else {
                            w.fill(f64::NAN);
                        }
                    }
                    None
                },
            )
            .find_map_first(|e| e);
        match first_error {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

/// Where [`Batch::solve_range`] writes.
pub struct Outputs<'o> {
    /// `eta` per problem.
    pub eta: &'o mut [f64],
    /// Status code per problem.
    pub status: &'o mut [u8],
    /// Interior-point iterations per problem.
    pub iterations: &'o mut [u32],
    /// Contact-frame wrenches, `C x 6` per problem.
    pub wrenches: Option<&'o mut [f64]>,
}

/// The status code of a status: its position in [`StatusKind::ALL`]
/// (0 optimal, 1 infeasible, 2 unbounded, 3 solver_failure, 4 blocked, 5 unreachable).
#[must_use]
pub fn status_code(kind: StatusKind) -> u8 {
    StatusKind::ALL.iter().position(|k| *k == kind).expect("every kind is listed") as u8
}

mod arrays;
#[cfg(test)]
mod tests;

pub use arrays::arrays_of;

/// One array of a batch: its field, its shape (the batch dimension first)
/// and its values, row-major.
pub type FieldArray = (Field, Vec<usize>, Vec<f64>);
