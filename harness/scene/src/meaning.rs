//! What `harness validate` checks beyond the format: that the scenario means
//! what it says at the start of the motion. Each finding is a warning located
//! at the field to change (`harness validate --strict` makes them errors):
//! - a ground or static support that touches the object nowhere at pose 0
//!   (an object floating above its table finds no contact, and every pose
//!   would be `infeasible` without a word why);
//! - a hinge whose axis is not the line a motion segment turns about, or a
//!   slide whose axis is not the direction a segment translates along (the
//!   metric then reports `unbounded` or a different `eta`, and the
//!   simulation fails).

use grasp_metric::{LocatedError, Pitch};
use nalgebra::Vector3;

use crate::extract::{contact_points, contact_points_ground};
use crate::model::{JointKind, SceneModel, Segment, SupportModel};
use crate::scenario::Scenario;

/// Two unit directions are the same line's direction (either sense).
fn parallel(a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
    a.dot(b).abs() > 1.0 - 1e-9
}

/// Distance of `p` from the line through `q` along the unit `d`.
fn distance_from_line(p: &Vector3<f64>, q: &Vector3<f64>, d: &Vector3<f64>) -> f64 {
    let r = p - q;
    (r - d * d.dot(&r)).norm()
}

fn v(x: &Vector3<f64>) -> String {
    format!("[{:.4}, {:.4}, {:.4}]", x.x, x.y, x.z)
}

/// Why a joint cannot follow a motion segment, with the joint's field to
/// change (`axis` or `point`), or `None` when it can.
fn joint_against_segment(
    kind: JointKind,
    point_m: &Vector3<f64>,
    axis: &Vector3<f64>,
    seg: &Segment,
    tol_m: f64,
) -> Option<(&'static str, String)> {
    let d = seg.twist.direction.into_inner();
    match (kind, seg.twist.pitch) {
        (JointKind::Hinge, Pitch::Finite(0.0)) => {
            if !parallel(axis, &d) {
                Some(("axis", format!("turns about {} but the motion turns about {}", v(axis), v(&d))))
            } else {
                let off = distance_from_line(point_m, &seg.twist.point_m, &d);
                (off > tol_m.max(1e-9)).then(|| {
                    (
                        "point",
                        format!(
                            "passes {off:.4} m from the line the motion turns about (through {}): they must be the same line",
                            v(&seg.twist.point_m)
                        ),
                    )
                })
            }
        }
        (JointKind::Hinge, _) => Some(("axis", "only turns, but the motion does not (it translates or screws)".into())),
        (JointKind::Slide, Pitch::Infinite) => (!parallel(axis, &d))
            .then(|| ("axis", format!("slides along {} but the motion translates along {}", v(axis), v(&d)))),
        (JointKind::Slide, _) => Some(("axis", "only translates, but the motion turns".into())),
        (JointKind::Weld, _) => None,
    }
}

fn model_warnings(scenario: &Scenario, model: &SceneModel, out: &mut Vec<LocatedError>) {
    let tol = model.contact_tolerance_m;
    let object = &model.object;
    let world_from_object = object.world_from_body_start * object.shape.owner_from_shape;
    for (k, s) in model.supports.iter().enumerate() {
        let field = format!("support[{k}]");
        match s {
            SupportModel::Ground { name, point_m, normal, .. } => {
                let points =
                    contact_points_ground(point_m, normal, object.shape.shape.as_ref(), &world_from_object, tol);
                if points.is_ok_and(|p| p.is_empty()) {
                    out.push(scenario.error_at(
                        field,
                        format!(
                            "ground {name:?} touches the object nowhere at pose 0 (no point within contact_tolerance = {tol} m): \
                             the object floats above it or lies elsewhere; move the object onto it or remove the support"
                        ),
                    ));
                }
            }
            SupportModel::Static { name, shape, .. } => {
                let points = contact_points(
                    shape.shape.as_ref(),
                    &shape.owner_from_shape,
                    object.shape.shape.as_ref(),
                    &world_from_object,
                    tol,
                );
                if points.is_ok_and(|p| p.is_empty()) {
                    out.push(scenario.error_at(
                        field,
                        format!(
                            "static support {name:?} touches the object nowhere at pose 0 (no point within contact_tolerance = {tol} m): \
                             move it or the object so that they touch, or remove it"
                        ),
                    ));
                }
            }
            SupportModel::Joint { name, kind, point_m, axis, .. } => {
                for (j, seg) in model.segments.iter().enumerate() {
                    if let Some((what, why)) = joint_against_segment(*kind, point_m, axis, seg, tol) {
                        out.push(scenario.error_at(
                            format!("{field}.{what}"),
                            format!(
                                "{} {name:?} (axis {} through {}) {why} in motion[{j}]; make the joint's axis and point \
                                 those of the motion, or change the motion",
                                if *kind == JointKind::Hinge { "hinge" } else { "slide" },
                                v(axis),
                                v(point_m)
                            ),
                        ));
                    }
                }
            }
        }
    }
}

/// Every meaning problem of a scenario, in the order of the file, each once.
#[must_use]
pub fn semantic_warnings(scenario: &Scenario) -> Vec<LocatedError> {
    let mut out: Vec<LocatedError> = Vec::new();
    for model in &scenario.variants {
        let mut found = Vec::new();
        model_warnings(scenario, model, &mut found);
        for w in found {
            if !out.iter().any(|o| o.to_string() == w.to_string()) {
                out.push(w);
            }
        }
    }
    out
}
