//! A `[[support]]`: a ground plane or a static shape the object touches
//! (contacts found at every pose, with a friction model), or a joint (hinge,
//! slide, screw, weld: one `fixed` support with a spring, a constant moment,
//! Coulomb friction, limits); the fields each type reads.

use std::f64::consts::TAU;

use grasp_metric::{Exact, Pitch, MAX_PITCH, MAX_WRENCH};
use nalgebra::{Unit, Vector3};

use super::contact::{bounds, friction_model};
use crate::convert::transform_point;
use crate::error::{field_err, FieldError};
use crate::file::{ModelFile, SupportFile, SupportKind};
use crate::model::{JointKind, SupportContact, SupportModel};
use crate::motion::Segment;
use crate::resolve::{show, Resolver};
use crate::shape::build_shape;

/// A support of any type, its fields checked against the type.
pub(super) fn build_support(r: &Resolver, s: &SupportFile, at: &str) -> Result<SupportModel, FieldError> {
    check_fields(s, at)?;
    if matches!(s.kind, SupportKind::Ground | SupportKind::Static) {
        touching_support(r, s, at)
    } else {
        joint_support(r, s, at)
    }
}

/// Every field written is one the support's type reads.
fn check_fields(s: &SupportFile, at: &str) -> Result<(), FieldError> {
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
    Ok(())
}

/// A ground plane or a static shape.
fn touching_support(r: &Resolver, s: &SupportFile, at: &str) -> Result<SupportModel, FieldError> {
    let name = s.name.clone();
    let model = friction_model(r, s.model.unwrap_or(ModelFile::Pcwf), &s.mu, &s.e, &s.sigma, at)?;
    let (fn_min_n, fn_max_n) = bounds(r, &s.fn_min, &s.fn_max, at)?;
    let tangent_world =
        s.tangent.as_ref().map(|t| r.direction(t, &format!("{at}.tangent")).map(Unit::into_inner)).transpose()?;
    let keep_motion_axis = match s.keep.as_deref().unwrap_or("all") {
        "all" => false,
        "motion_axis" => true,
        other => return field_err(format!("{at}.keep"), format!("must be \"all\" or \"motion_axis\", got {other:?}")),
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
    shape.centroid_m = transform_point(&world_from_owner, &shape.centroid_m);
    Ok(SupportModel::Static { name, shape, contact })
}

/// A hinge, slide, screw or weld.
fn joint_support(r: &Resolver, s: &SupportFile, at: &str) -> Result<SupportModel, FieldError> {
    let name = s.name.clone();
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
    let pitch_m_per_rad = screw_lead(r, s, kind, at)?;
    let (fn_min_n, fn_max_n) =
        if kind == JointKind::Screw { bounds(r, &s.fn_min, &s.fn_max, at)? } else { (None, None) };
    let moment_nm = r.opt(&s.moment, &format!("{at}.moment"))?.unwrap_or(0.0);
    for (v, f) in [(friction, "friction"), (moment_nm, "moment")] {
        if v.abs() > MAX_WRENCH {
            return field_err(format!("{at}.{f}"), format!("must be within ±{:e}, got {}", MAX_WRENCH, show(v)));
        }
    }
    let limits = joint_limits(r, s, at)?;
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

/// A screw's `lead` as its pitch, m/rad (0 for other joints).
fn screw_lead(r: &Resolver, s: &SupportFile, kind: JointKind, at: &str) -> Result<f64, FieldError> {
    match (&s.lead, kind) {
        (Some(lead), _) => {
            let lead = r.num(lead, &format!("{at}.lead"))?;
            let max = MAX_PITCH * TAU;
            if lead == 0.0 || lead.abs() > max {
                return field_err(
                    format!("{at}.lead"),
                    format!(
                        "must be a non-zero advance per turn within ±{max:.3} m (right-handed > 0), got {}; a joint that only turns is a hinge",
                        show(lead)
                    ),
                );
            }
            Ok(lead / TAU)
        }
        (None, JointKind::Screw) => field_err(
            format!("{at}.lead"),
            "is required for a screw: the advance along axis per turn about it, m (right-handed > 0)",
        ),
        (None, _) => Ok(0.0),
    }
}

/// A hinge's or slide's `limits` `[min, max]`, `min < max`.
fn joint_limits(r: &Resolver, s: &SupportFile, at: &str) -> Result<Option<[f64; 2]>, FieldError> {
    Ok(match &s.limits {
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
    })
}

/// `keep = "motion_axis"` needs rotation segments.
pub(super) fn check_keep(supports: &[SupportModel], segments: &[Segment]) -> Result<(), FieldError> {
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
    Ok(())
}
