//! One instantaneous grasp problem, everything expressed in `{b}`, and its
//! validation.

use nalgebra::{DMatrix, DVector};

use crate::contact::{Component, Contact, ContactModel, COMPONENT_NAMES};
use crate::error::MetricError;
use crate::modes::ContactMode;
use crate::screw::{Pitch, Screw, Wrench};

/// The largest magnitude of a force bound, a held or boxed support
/// component and an external wrench component (N or N·m). Beyond it the
/// solvers' tolerances no longer bound `eta`'s error (a `fn_max` of 1e15 N
/// came back as a wrong optimum): refused as bad input instead.
pub const MAX_WRENCH: f64 = 1e9;

/// The largest magnitude of a helical support's pitch, m/rad (a lead of
/// 6 m per turn: anything coarser is a slide, not a thread).
pub const MAX_PITCH: f64 = 1.0;

/// The largest friction coefficient `mu` (the same reason as [`MAX_WRENCH`]).
pub const MAX_FRICTION: f64 = 1e3;

/// The range of the friction-ellipse scales `e_t`, `e_o` (dimensionless) and
/// `e_n` (m): outside it the cone is numerically degenerate.
pub const ELLIPSE_RANGE: (f64, f64) = (1e-9, 1e9);

/// Joint-torque limits of the serial manipulator that holds one finger:
/// `tau = J^T f_c + g`, `torque_min <= tau <= torque_max` (SPEC section 2,
/// the physical sign convention).
#[derive(Clone, Debug, PartialEq)]
pub struct Manipulator {
    /// Index of the finger in [`GraspProblem::fingers`].
    pub finger: usize,
    /// `J` (6 x k): joint rates to the twist `[v; omega]` of the contact point,
    /// expressed in the contact frame `{c}`.
    pub jacobian: DMatrix<f64>,
    /// `g` (k): the joint torques that hold the links against gravity, N·m.
    pub gravity_torque_nm: DVector<f64>,
    /// Lower joint-torque limits (k), N·m; `-inf` for none.
    pub torque_min_nm: DVector<f64>,
    /// Upper joint-torque limits (k), N·m; `+inf` for none.
    pub torque_max_nm: DVector<f64>,
}

impl Manipulator {
    /// Number of joints `k`.
    #[must_use]
    pub fn joints(&self) -> usize {
        self.jacobian.ncols()
    }

    /// The joint torques `J^T f + g` for a finger wrench `f` in the contact frame.
    #[must_use]
    pub fn joint_torques(&self, wrench_contact: &[f64; 6]) -> DVector<f64> {
        let f = DVector::from_column_slice(wrench_contact);
        self.jacobian.transpose() * f + &self.gravity_torque_nm
    }
}

/// The instantaneous problem of SPEC section 7.
#[derive(Clone, Debug, PartialEq)]
pub struct GraspProblem {
    /// The task screw `S` in `{b}`.
    pub task: Screw,
    /// The manipulator contacts `f_c`.
    pub fingers: Vec<Contact>,
    /// The environment contacts and supports `f_e`.
    pub environment: Vec<Contact>,
    /// The external wrench `f_ext` in `{b}` (moment about the origin of `{b}`).
    pub external: Wrench,
    /// The inertial wrench `[f_in; tau_in]` in `{b}` (moment about the origin
    /// of `{b}`) that a timed motion needs (SPEC section 12): the contacts
    /// balance `f_ext - [f_in; tau_in]`; zero for a quasi-static pose.
    pub inertial: Wrench,
    /// Joint-torque limits, at most one per finger.
    pub manipulators: Vec<Manipulator>,
}

impl GraspProblem {
    /// A problem with only a task (add contacts to it).
    #[must_use]
    pub fn new(task: Screw) -> Self {
        Self {
            task,
            fingers: Vec::new(),
            environment: Vec::new(),
            external: Wrench::zero(),
            inertial: Wrench::zero(),
            manipulators: Vec::new(),
        }
    }

    /// What the contacts balance besides the task: `f_ext - [f_in; tau_in]`
    /// in `{b}` (SPEC sections 3 and 12).
    #[must_use]
    pub fn net_external(&self) -> Wrench {
        Wrench::from_vector(&(self.external.to_vector() - self.inertial.to_vector()))
    }

    /// All contacts, fingers first, with the file section each belongs to.
    pub fn contacts(&self) -> impl Iterator<Item = (&'static str, usize, &Contact)> {
        self.fingers
            .iter()
            .enumerate()
            .map(|(i, c)| ("finger", i, c))
            .chain(self.environment.iter().enumerate().map(|(i, c)| ("environment", i, c)))
    }

    /// Checks every number and relation the SOCP relies on. The error names
    /// the field as a path (`finger[1].mu`).
    pub fn validate(&self) -> Result<(), MetricError> {
        let bad = |field: String, message: String| Err(MetricError::Invalid { field, message });
        let d = self.task.direction.into_inner();
        if !d.iter().all(|v| v.is_finite()) || (d.norm() - 1.0).abs() > 1e-9 {
            return bad("task.direction".into(), "must be a finite, non-zero vector".into());
        }
        if !self.task.point_m.iter().all(|v| v.is_finite()) {
            return bad("task.point".into(), "must be finite".into());
        }
        if let Pitch::Finite(h) = self.task.pitch {
            if !h.is_finite() {
                return bad("task.pitch".into(), "must be a finite number or \"inf\"".into());
            }
        }
        for (field, w) in [("external", &self.external), ("inertial", &self.inertial)] {
            let v = w.to_vector();
            if !v.iter().all(|v| v.is_finite()) {
                return bad(field.into(), "must be finite".into());
            }
            if v.iter().any(|v| v.abs() > MAX_WRENCH) {
                return bad(field.into(), format!("every component must be within ±{MAX_WRENCH:e} (N, N·m)"));
            }
        }
        for (n, (section, i, c)) in self.contacts().enumerate() {
            let at = |f: &str| format!("{section}[{i}].{f}");
            // Quadratic on purpose: a handful of contacts, no allocation.
            if self.contacts().take(n).any(|(_, _, other)| other.name == c.name) {
                return bad(at("name"), format!("duplicate contact name {:?}; names must be unique", c.name));
            }
            let t = c.body_from_contact.translation.vector;
            if !t.iter().all(|v| v.is_finite()) {
                return bad(at("position"), "must be finite".into());
            }
            if !c.body_from_contact.rotation.coords.iter().all(|v| v.is_finite()) {
                return bad(at("normal"), "must be finite and non-zero".into());
            }
            for (name, value) in [("fn_min", c.fn_min_n), ("fn_max", c.fn_max_n)] {
                if let Some(v) = value {
                    if !v.is_finite() {
                        return bad(at(name), format!("must be a finite number, got {v}"));
                    }
                    if v.abs() > MAX_WRENCH {
                        return bad(at(name), format!("must be within ±{MAX_WRENCH:e} N, got {v:e}"));
                    }
                }
            }
            if let Some(max) = c.fn_max_n {
                if max < 0.0 {
                    return bad(at("fn_max"), format!("must be >= 0, got {max}"));
                }
            }
            if let (Some(min), Some(max)) = (c.fn_min_n, c.fn_max_n) {
                if min > max {
                    return bad(at("fn_min"), format!("fn_min ({min}) must not exceed fn_max ({max})"));
                }
            }
            validate_mode(section, c).or_else(|(field, message)| bad(at(field), message))?;
            match &c.model {
                ContactModel::Sfce(fr) | ContactModel::Pcwf(fr) => {
                    if !(fr.mu.is_finite() && fr.mu > 0.0) {
                        return bad(at("mu"), format!("must be a finite number > 0, got {}", fr.mu));
                    }
                    if fr.mu > MAX_FRICTION {
                        return bad(at("mu"), format!("must be at most {MAX_FRICTION:e}, got {:e}", fr.mu));
                    }
                    let n_e = if matches!(c.model, ContactModel::Sfce(_)) { 3 } else { 2 };
                    for (k, e) in [fr.e_t, fr.e_o, fr.e_n_m].iter().take(n_e).enumerate() {
                        if !(e.is_finite() && *e > 0.0) {
                            return bad(
                                format!("{section}[{i}].e[{k}]"),
                                format!("must be a finite number > 0, got {e}"),
                            );
                        }
                        if !(ELLIPSE_RANGE.0..=ELLIPSE_RANGE.1).contains(e) {
                            return bad(
                                format!("{section}[{i}].e[{k}]"),
                                format!("must be within {:e}..={:e}, got {e:e}", ELLIPSE_RANGE.0, ELLIPSE_RANGE.1),
                            );
                        }
                    }
                    if let Some(sigma) = fr.sigma_m {
                        if n_e == 2 {
                            return bad(
                                at("sigma"),
                                "the torsion cap is read by sfce only (a pcwf contact carries no m_n); remove it"
                                    .into(),
                            );
                        }
                        if !(sigma.is_finite() && (0.0..=ELLIPSE_RANGE.1).contains(&sigma)) {
                            return bad(
                                at("sigma"),
                                format!(
                                    "must be a finite length >= 0 and at most {:e} m (|m_n| <= sigma f_n), got {sigma}",
                                    ELLIPSE_RANGE.1
                                ),
                            );
                        }
                    }
                }
                ContactModel::Frictionless => {}
                ContactModel::Fixed(components) => {
                    for (k, comp) in components.iter().enumerate() {
                        let field = || format!("{section}[{i}].{}", COMPONENT_NAMES[k]);
                        match *comp {
                            Component::Free => {}
                            Component::Helical { .. } if k != 2 => {
                                return bad(
                                    field(),
                                    "only fz (component 2) can be helical: it carries m_z with it by -pitch fz".into(),
                                )
                            }
                            Component::Helical { pitch_m_per_rad: p } if !(p.is_finite() && p.abs() <= MAX_PITCH) => {
                                return bad(
                                    field(),
                                    format!("a helical pitch must be finite and within ±{MAX_PITCH:e} m/rad, got {p}"),
                                )
                            }
                            Component::Helical { .. } => {}
                            Component::Value(v) if !v.is_finite() => {
                                return bad(field(), format!("a fixed value must be finite, got {v}"))
                            }
                            Component::Value(v) if v.abs() > MAX_WRENCH => {
                                return bad(field(), format!("a fixed value must be within ±{MAX_WRENCH:e}, got {v:e}"))
                            }
                            Component::Value(_) => {}
                            Component::Boxed { min, max } => {
                                if min.is_nan()
                                    || max.is_nan()
                                    || min > max
                                    || min == f64::INFINITY
                                    || max == f64::NEG_INFINITY
                                {
                                    return bad(field(), format!("bounds must satisfy min <= max, got [{min}, {max}]"));
                                }
                                if [min, max].iter().any(|b| b.is_finite() && b.abs() > MAX_WRENCH) {
                                    return bad(
                                        field(),
                                        format!("finite bounds must be within ±{MAX_WRENCH:e}, got [{min:e}, {max:e}]"),
                                    );
                                }
                            }
                        }
                    }
                    if (c.fn_min_n.is_some() || c.fn_max_n.is_some()) && matches!(components[2], Component::Value(_)) {
                        return bad(
                            at("fn_max"),
                            "a fixed support whose fz is held at a value cannot also bound fz".into(),
                        );
                    }
                }
            }
        }
        for (j, m) in self.manipulators.iter().enumerate() {
            let at = |f: &str| format!("manipulator[{j}].{f}");
            if m.finger >= self.fingers.len() {
                return bad(
                    at("finger"),
                    format!("finger index {} out of range ({} fingers)", m.finger, self.fingers.len()),
                );
            }
            if self.manipulators[..j].iter().any(|o| o.finger == m.finger) {
                return bad(
                    at("finger"),
                    format!("finger {:?} already has a manipulator", self.fingers[m.finger].name),
                );
            }
            let k = m.jacobian.ncols();
            if m.jacobian.nrows() != 6 || k == 0 {
                return bad(
                    at("jacobian"),
                    format!(
                        "must have 6 rows (twist v then omega) and at least one column, got {}x{k}",
                        m.jacobian.nrows()
                    ),
                );
            }
            if !m.jacobian.iter().all(|v| v.is_finite()) {
                return bad(at("jacobian"), "must be finite".into());
            }
            for (name, v) in [
                ("gravity_torque", &m.gravity_torque_nm),
                ("torque_min", &m.torque_min_nm),
                ("torque_max", &m.torque_max_nm),
            ] {
                if v.len() != k {
                    return bad(at(name), format!("must have {k} entries (one per Jacobian column), got {}", v.len()));
                }
                if v.iter().any(|x| x.is_nan()) {
                    return bad(at(name), "must not be NaN".into());
                }
            }
            if !m.gravity_torque_nm.iter().all(|v| v.is_finite()) {
                return bad(at("gravity_torque"), "must be finite".into());
            }
            for q in 0..k {
                if m.torque_min_nm[q] > m.torque_max_nm[q] {
                    return bad(
                        at("torque_min"),
                        format!(
                            "joint {q}: torque_min ({}) exceeds torque_max ({})",
                            m.torque_min_nm[q], m.torque_max_nm[q]
                        ),
                    );
                }
            }
        }
        Ok(())
    }
}

/// Which contacts may have which mode: fingers and `fixed` supports only
/// sticking; a sliding contact a finite slip that its model reads (not zero).
/// `Err((field, message))`.
fn validate_mode(section: &str, c: &Contact) -> Result<(), (&'static str, String)> {
    if c.mode == ContactMode::Sticking {
        return Ok(());
    }
    if section == "finger" {
        return Err((
            "mode",
            format!(
                "is {:?}, but a finger moves with the object and has no mode: only environment contacts may be \
                 sliding, separating or blocked (remove it, or make it sticking)",
                c.mode.name()
            ),
        ));
    }
    if let ContactModel::Fixed(_) = c.model {
        return Err((
            "mode",
            format!(
                "is {:?}, but a fixed support (a joint) has no mode: only sfce, pcwf and frictionless contacts may be \
                 sliding, separating or blocked (remove it)",
                c.mode.name()
            ),
        ));
    }
    if let ContactMode::Sliding { slip } = c.mode {
        if let Some(k) = slip.iter().position(|v| !v.is_finite()) {
            return Err(("slip", format!("entry {k} must be a finite number, got {}", slip[k])));
        }
        let read = match &c.model {
            ContactModel::Sfce(fr) => (fr.e_t * slip[0]).hypot(fr.e_o * slip[1]).hypot(fr.e_n_m * slip[2]),
            ContactModel::Pcwf(fr) => (fr.e_t * slip[0]).hypot(fr.e_o * slip[1]),
            _ => 1.0,
        };
        if read == 0.0 {
            let what = if matches!(c.model, ContactModel::Sfce(_)) {
                "[s_t, s_o, w_n] must not be all zero"
            } else {
                "[s_t, s_o] must not be zero (a pcwf contact ignores the spin w_n)"
            };
            return Err((
                "slip",
                format!("{what}: friction opposes the slip's direction; a contact that does not slip is sticking"),
            ));
        }
    }
    Ok(())
}
