//! A `[[finger]]`: its contact on the object, its friction model and force
//! bounds, its fingertip shape (a 5 mm sphere by default) and its manipulator.

use nalgebra::{Isometry3, Matrix3, Unit, Vector3};
use parry3d_f64::shape::SharedShape;

use super::contact::{bounds, friction_model};
use crate::error::{field_err, FieldError};
use crate::extract::finger_contact;
use crate::file::{FingerFile, ShapeKind};
use crate::manipulator::build_manipulator;
use crate::model::{FingerModel, ObjectModel};
use crate::resolve::Resolver;
use crate::shape::{build_shape, PlacedShape};

/// Default fingertip: a sphere of this radius, m.
pub const DEFAULT_FINGERTIP_RADIUS_M: f64 = 0.005;

/// A finger: its contact frame found on the object (`at`, `approach`,
/// `tangent`), its model and bounds, its fingertip, its manipulator.
pub(super) fn build_finger(
    r: &Resolver,
    f: &FingerFile,
    object: &ObjectModel,
    gravity: &Vector3<f64>,
    tol: f64,
    at: &str,
) -> Result<FingerModel, FieldError> {
    let model = friction_model(r, f.model, &f.mu, &f.e, &f.sigma, at)?;
    let (fn_min, fn_max) = bounds(r, &f.fn_min, &f.fn_max, at)?;
    let point = r.point(&f.at, &format!("{at}.at"))?;
    let approach = f.approach.as_ref().map(|a| r.direction(a, &format!("{at}.approach"))).transpose()?;
    let tangent =
        f.tangent.as_ref().map(|t| r.direction(t, &format!("{at}.tangent")).map(Unit::into_inner)).transpose()?;
    let tip = match &f.fingertip {
        Some(s) => {
            if s.kind == ShapeKind::Compound || s.kind == ShapeKind::TriMesh {
                return field_err(
                    format!("{at}.fingertip.type"),
                    "a fingertip must be convex (box, sphere, cylinder, capsule, convex_mesh)",
                );
            }
            build_shape(r, s, &format!("{at}.fingertip"))?
        }
        None => PlacedShape {
            shape: SharedShape::ball(DEFAULT_FINGERTIP_RADIUS_M),
            owner_from_shape: Isometry3::identity(),
            centroid_m: Vector3::zeros(),
            kind: "sphere",
            // a solid ball: 2/5 r^2 per kg
            inertia_centroid_per_kg_m2: Matrix3::identity()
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
