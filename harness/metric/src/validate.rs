//! What a [`GraspProblem`] must satisfy before it is assembled: every number
//! finite and within the limits the solvers' tolerances bound, every
//! relation between fields (bounds in order, one manipulator per finger,
//! modes only where a contact can have one). Errors name the field as a
//! path (`finger[1].mu`).

use crate::contact::{Component, Contact, ContactModel, Friction, COMPONENT_NAMES};
use crate::contact_mode::ContactMode;
use crate::error::MetricError;
use crate::problem::{GraspProblem, Manipulator};
use crate::screw::Pitch;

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

/// A field that is not valid: its path and what is wrong with it.
type Bad = (String, String);

impl GraspProblem {
    /// Checks every number and relation the SOCP relies on. The error names
    /// the field as a path (`finger[1].mu`).
    pub fn validate(&self) -> Result<(), MetricError> {
        self.check().map_err(|(field, message)| MetricError::Invalid { field, message })
    }

    fn check(&self) -> Result<(), Bad> {
        check_task(self)?;
        for (n, (section, i, c)) in self.contacts().enumerate() {
            let at = |f: &str| format!("{section}[{i}].{f}");
            // Quadratic on purpose: a handful of contacts, no allocation.
            if self.contacts().take(n).any(|(_, _, other)| other.name == c.name) {
                return Err((at("name"), format!("duplicate contact name {:?}; names must be unique", c.name)));
            }
            check_placement_and_bounds(c, &at)?;
            check_mode(section, c).map_err(|(field, message)| (at(field), message))?;
            match &c.model {
                ContactModel::Sfce(fr) | ContactModel::Pcwf(fr) => {
                    check_friction(fr, matches!(c.model, ContactModel::Sfce(_)), &format!("{section}[{i}]"))?;
                }
                ContactModel::Frictionless => {}
                ContactModel::Fixed(components) => check_fixed(c, components, &format!("{section}[{i}]"))?,
            }
        }
        for (j, m) in self.manipulators.iter().enumerate() {
            check_manipulator(m, &self.manipulators[..j], &self.fingers, &|f: &str| format!("manipulator[{j}].{f}"))?;
        }
        Ok(())
    }
}

/// The task screw, the external and the inertial wrench.
fn check_task(problem: &GraspProblem) -> Result<(), Bad> {
    let bad = |field: &str, message: String| Err((field.to_string(), message));
    let d = problem.task.direction.into_inner();
    if !d.iter().all(|v| v.is_finite()) || (d.norm() - 1.0).abs() > 1e-9 {
        return bad("task.direction", "must be a finite, non-zero vector".into());
    }
    if !problem.task.point_m.iter().all(|v| v.is_finite()) {
        return bad("task.point", "must be finite".into());
    }
    if let Pitch::Finite(h) = problem.task.pitch {
        if !h.is_finite() {
            return bad("task.pitch", "must be a finite number or \"inf\"".into());
        }
    }
    for (field, w) in [("external", &problem.external), ("inertial", &problem.inertial)] {
        let v = w.to_vector();
        if !v.iter().all(|v| v.is_finite()) {
            return bad(field, "must be finite".into());
        }
        if v.iter().any(|v| v.abs() > MAX_WRENCH) {
            return bad(field, format!("every component must be within ±{MAX_WRENCH:e} (N, N·m)"));
        }
    }
    Ok(())
}

/// A contact's frame and its normal-force bounds.
fn check_placement_and_bounds(c: &Contact, at: &dyn Fn(&str) -> String) -> Result<(), Bad> {
    let t = c.body_from_contact.translation.vector;
    if !t.iter().all(|v| v.is_finite()) {
        return Err((at("position"), "must be finite".into()));
    }
    if !c.body_from_contact.rotation.coords.iter().all(|v| v.is_finite()) {
        return Err((at("normal"), "must be finite and non-zero".into()));
    }
    for (name, value) in [("fn_min", c.fn_min_n), ("fn_max", c.fn_max_n)] {
        if let Some(v) = value {
            if !v.is_finite() {
                return Err((at(name), format!("must be a finite number, got {v}")));
            }
            if v.abs() > MAX_WRENCH {
                return Err((at(name), format!("must be within ±{MAX_WRENCH:e} N, got {v:e}")));
            }
        }
    }
    if let Some(max) = c.fn_max_n {
        if max < 0.0 {
            return Err((at("fn_max"), format!("must be >= 0, got {max}")));
        }
    }
    if let (Some(min), Some(max)) = (c.fn_min_n, c.fn_max_n) {
        if min > max {
            return Err((at("fn_min"), format!("fn_min ({min}) must not exceed fn_max ({max})")));
        }
    }
    Ok(())
}

/// A frictional model's `mu`, ellipse scales `e` and torsion cap `sigma`
/// (`sfce` reads three scales and the cap, `pcwf` two); `at` is the contact's path.
fn check_friction(fr: &Friction, sfce: bool, at: &str) -> Result<(), Bad> {
    if !(fr.mu.is_finite() && fr.mu > 0.0) {
        return Err((format!("{at}.mu"), format!("must be a finite number > 0, got {}", fr.mu)));
    }
    if fr.mu > MAX_FRICTION {
        return Err((format!("{at}.mu"), format!("must be at most {MAX_FRICTION:e}, got {:e}", fr.mu)));
    }
    let n_e = if sfce { 3 } else { 2 };
    for (k, e) in [fr.e_t, fr.e_o, fr.e_n_m].iter().take(n_e).enumerate() {
        if !(e.is_finite() && *e > 0.0) {
            return Err((format!("{at}.e[{k}]"), format!("must be a finite number > 0, got {e}")));
        }
        if !(ELLIPSE_RANGE.0..=ELLIPSE_RANGE.1).contains(e) {
            return Err((
                format!("{at}.e[{k}]"),
                format!("must be within {:e}..={:e}, got {e:e}", ELLIPSE_RANGE.0, ELLIPSE_RANGE.1),
            ));
        }
    }
    if let Some(sigma) = fr.sigma_m {
        if !sfce {
            return Err((
                format!("{at}.sigma"),
                "the torsion cap is read by sfce only (a pcwf contact carries no m_n); remove it".into(),
            ));
        }
        if !(sigma.is_finite() && (0.0..=ELLIPSE_RANGE.1).contains(&sigma)) {
            return Err((
                format!("{at}.sigma"),
                format!(
                    "must be a finite length >= 0 and at most {:e} m (|m_n| <= sigma f_n), got {sigma}",
                    ELLIPSE_RANGE.1
                ),
            ));
        }
    }
    Ok(())
}

/// A `fixed` support's components; `at` is the contact's path.
fn check_fixed(c: &Contact, components: &[Component; 6], at: &str) -> Result<(), Bad> {
    for (k, comp) in components.iter().enumerate() {
        let field = || format!("{at}.{}", COMPONENT_NAMES[k]);
        check_component(*comp, k).map_err(|message| (field(), message))?;
    }
    if (c.fn_min_n.is_some() || c.fn_max_n.is_some()) && matches!(components[2], Component::Value(_)) {
        return Err((
            format!("{at}.fn_max"),
            "a fixed support whose fz is held at a value cannot also bound fz".into(),
        ));
    }
    Ok(())
}

/// Component `k` of a `fixed` support; `Err` is the message.
fn check_component(comp: Component, k: usize) -> Result<(), String> {
    match comp {
        Component::Free => {}
        Component::Helical { .. } if k != 2 => {
            return Err("only fz (component 2) can be helical: it carries m_z with it by -pitch fz".into())
        }
        Component::Helical { pitch_m_per_rad: p } if !(p.is_finite() && p.abs() <= MAX_PITCH) => {
            return Err(format!("a helical pitch must be finite and within ±{MAX_PITCH:e} m/rad, got {p}"))
        }
        Component::Helical { .. } => {}
        Component::Value(v) if !v.is_finite() => return Err(format!("a fixed value must be finite, got {v}")),
        Component::Value(v) if v.abs() > MAX_WRENCH => {
            return Err(format!("a fixed value must be within ±{MAX_WRENCH:e}, got {v:e}"))
        }
        Component::Value(_) => {}
        Component::Boxed { min, max } => {
            if min.is_nan() || max.is_nan() || min > max || min == f64::INFINITY || max == f64::NEG_INFINITY {
                return Err(format!("bounds must satisfy min <= max, got [{min}, {max}]"));
            }
            if [min, max].iter().any(|b| b.is_finite() && b.abs() > MAX_WRENCH) {
                return Err(format!("finite bounds must be within ±{MAX_WRENCH:e}, got [{min:e}, {max:e}]"));
            }
        }
    }
    Ok(())
}

/// One manipulator's finger index (in range, not held by an `earlier` one),
/// Jacobian and torque vectors; `at` gives a field's path.
fn check_manipulator(
    m: &Manipulator,
    earlier: &[Manipulator],
    fingers: &[Contact],
    at: &dyn Fn(&str) -> String,
) -> Result<(), Bad> {
    if m.finger >= fingers.len() {
        return Err((at("finger"), format!("finger index {} out of range ({} fingers)", m.finger, fingers.len())));
    }
    if earlier.iter().any(|o| o.finger == m.finger) {
        return Err((at("finger"), format!("finger {:?} already has a manipulator", fingers[m.finger].name)));
    }
    let k = m.jacobian.ncols();
    if m.jacobian.nrows() != 6 || k == 0 {
        return Err((
            at("jacobian"),
            format!("must have 6 rows (twist v then omega) and at least one column, got {}x{k}", m.jacobian.nrows()),
        ));
    }
    if !m.jacobian.iter().all(|v| v.is_finite()) {
        return Err((at("jacobian"), "must be finite".into()));
    }
    for (name, v) in
        [("gravity_torque", &m.gravity_torque_nm), ("torque_min", &m.torque_min_nm), ("torque_max", &m.torque_max_nm)]
    {
        if v.len() != k {
            return Err((at(name), format!("must have {k} entries (one per Jacobian column), got {}", v.len())));
        }
        if v.iter().any(|x| x.is_nan()) {
            return Err((at(name), "must not be NaN".into()));
        }
    }
    if !m.gravity_torque_nm.iter().all(|v| v.is_finite()) {
        return Err((at("gravity_torque"), "must be finite".into()));
    }
    for q in 0..k {
        if m.torque_min_nm[q] > m.torque_max_nm[q] {
            return Err((
                at("torque_min"),
                format!("joint {q}: torque_min ({}) exceeds torque_max ({})", m.torque_min_nm[q], m.torque_max_nm[q]),
            ));
        }
    }
    Ok(())
}

/// Which contacts may have which mode: fingers and `fixed` supports only
/// sticking; a sliding contact a finite slip that its model reads (not zero).
/// `Err((field, message))`.
fn check_mode(section: &str, c: &Contact) -> Result<(), (&'static str, String)> {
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
