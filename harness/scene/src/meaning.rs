//! What `harness validate` checks beyond the format: that the scenario means
//! what it says at the start of the motion. Each finding is a warning located
//! at the field to change (`harness validate --strict` makes them errors):
//! - a ground or static support that touches the object nowhere at pose 0
//!   (an object floating above its table finds no contact, and every pose
//!   would be `infeasible` without a word why);
//! - a hinge whose axis is not the line a motion segment turns about, or a
//!   slide whose axis is not the direction a segment translates along (the
//!   metric then reports `unbounded` or a different `eta`, and the
//!   simulation fails);
//! - what is implausible for a hand-sized task: an object whose mass and
//!   shape make a density outside [`DENSITY_KG_M3`] (a mass in g, a size in
//!   mm), a hinge, screw or slide further than [`JOINT_REACH_SIZES`] object
//!   sizes from the object, and a field in degrees written with `pi`
//!   (`angle_deg = "pi/2"` is 1.57 deg).

use grasp_metric::{LocatedError, Pitch};
use nalgebra::Vector3;

use crate::extract::{contact_points, contact_points_ground};
use crate::model::{JointKind, SceneModel, SupportModel};
use crate::motion::Segment;
use crate::scenario::Scenario;

/// The densities a real object has, kg/m^3 (foam to tungsten, with room).
pub const DENSITY_KG_M3: (f64, f64) = (10.0, 25_000.0);

/// How far from the object, in object sizes (its largest extent), a joint
/// still plausibly holds it.
pub const JOINT_REACH_SIZES: f64 = 10.0;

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
    pitch_m_per_rad: f64,
    seg: &Segment,
    tol_m: f64,
) -> Option<(&'static str, String)> {
    let d = seg.twist.direction.into_inner();
    let same_line = || {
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
    };
    match (kind, seg.twist.pitch) {
        (JointKind::Hinge, Pitch::Finite(0.0)) => same_line(),
        // the thread's handedness is the same for either direction of the axis
        (JointKind::Screw, Pitch::Finite(p)) if (p - pitch_m_per_rad).abs() <= 1e-9_f64.max(1e-6 * p.abs()) => {
            same_line()
        }
        (JointKind::Screw, Pitch::Finite(p)) => Some((
            "lead",
            format!(
                "advances {:.6} m per turn but the motion advances {:.6} m per turn (motion pitch {p:.6e} m/rad)",
                pitch_m_per_rad * std::f64::consts::TAU,
                p * std::f64::consts::TAU
            ),
        )),
        (JointKind::Screw, Pitch::Infinite) => {
            Some(("axis", "turns as it advances, but the motion only translates".into()))
        }
        (JointKind::Hinge, _) => Some(("axis", "only turns, but the motion does not (it translates or screws)".into())),
        (JointKind::Slide, Pitch::Infinite) => (!parallel(axis, &d))
            .then(|| ("axis", format!("slides along {} but the motion translates along {}", v(axis), v(&d)))),
        (JointKind::Slide, _) => Some(("axis", "only translates, but the motion turns".into())),
        (JointKind::Weld, _) => None,
    }
}

/// The object's density and the joints' distance from it, where implausible.
fn plausibility_warnings(scenario: &Scenario, model: &SceneModel, out: &mut Vec<LocatedError>) {
    let object = &model.object;
    let shape = object.shape.shape.as_ref();
    let volume_m3 = shape.mass_properties(1.0).mass();
    let density = object.mass_kg / volume_m3;
    let (lo, hi) = DENSITY_KG_M3;
    if volume_m3 > 0.0 && !(lo..=hi).contains(&density) {
        out.push(scenario.error_at(
            "object.mass",
            format!(
                "{} kg in {volume_m3:.3e} m^3 of shape is a density of {density:.3e} kg/m^3, outside {lo} to {hi} \
                 (foam to tungsten): check `mass` (kg) and the shape's sizes (m)",
                object.mass_kg
            ),
        ));
    }
    let aabb = shape.compute_local_aabb();
    let (mins, maxs) = (crate::from_parry_vec(aabb.mins), crate::from_parry_vec(aabb.maxs));
    let size_m = (maxs - mins).amax();
    let world_from_shape = object.world_from_body_start * object.shape.owner_from_shape;
    let centre = world_from_shape * nalgebra::Point3::from((mins + maxs) / 2.0);
    for (k, sup) in model.supports.iter().enumerate() {
        let SupportModel::Joint { name, kind, point_m, axis, .. } = sup else { continue };
        if *kind == JointKind::Weld {
            continue;
        }
        let d = distance_from_line(&centre.coords, point_m, axis);
        if size_m > 0.0 && d > JOINT_REACH_SIZES * size_m {
            out.push(scenario.error_at(
                format!("support[{k}].point"),
                format!(
                    "joint {name:?}'s axis passes {d:.3} m from the object's centre, more than {JOINT_REACH_SIZES} times \
                     its size ({size_m:.3} m): a joint holds the object where they meet; check the units and the \
                     frame of `point` (world, m)"
                ),
            ));
        }
    }
}

fn model_warnings(scenario: &Scenario, model: &SceneModel, out: &mut Vec<LocatedError>) {
    plausibility_warnings(scenario, model, out);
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
            SupportModel::Joint { name, kind, point_m, axis, pitch_m_per_rad, .. } => {
                for (j, seg) in model.segments.iter().enumerate() {
                    if let Some((what, why)) = joint_against_segment(*kind, point_m, axis, *pitch_m_per_rad, seg, tol) {
                        out.push(scenario.error_at(
                            format!("{field}.{what}"),
                            format!(
                                "{} {name:?} (axis {} through {}) {why} in motion[{j}]; make the joint's axis and point \
                                 those of the motion, or change the motion",
                                match kind {
                                    JointKind::Hinge => "hinge",
                                    JointKind::Screw => "screw",
                                    _ => "slide",
                                },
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
    for (field, expression) in scenario.degrees_with_pi() {
        out.push(scenario.error_at(
            field.clone(),
            format!(
                "{expression:?} is in degrees and uses `pi`: it is {} deg; write degrees (90, not pi/2), or give the \
                 radians to a field in radians (`magnitude`)",
                scenario
                    .variants
                    .first()
                    .and_then(|m| crate::Num::Expr(expression.clone()).eval(&m.params).ok())
                    .map_or("not a number".to_string(), crate::format_value)
            ),
        ));
    }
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

/// Where a `follow = "ik"` chain cannot reach its contact: per finger and parameter variant,
/// one warning located at the finger's `manipulator`, with the poses, their motion coordinate
/// and the largest residual. Unlike [`semantic_warnings`] these are results, not mistakes in
/// the file (those poses' status is `unreachable`), so `harness validate --strict` reports them
/// without failing.
#[must_use]
pub fn reach_warnings(scenario: &Scenario) -> Vec<LocatedError> {
    let mut out = Vec::new();
    for (vi, model) in scenario.variants.iter().enumerate() {
        let poses = scenario.poses(vi);
        for (i, f) in model.fingers.iter().enumerate() {
            let Some(chain) = f.manipulator.as_ref().filter(|c| c.follow == crate::Follow::Ik) else { continue };
            let out_of_reach: Vec<(usize, f64, f64)> = poses
                .iter()
                .filter_map(|p| {
                    let r = chain.at_pose(p, &f.contact.body_from_contact).unreachable_residual_m?;
                    Some((p.index, p.s, r))
                })
                .collect();
            let (Some(first), Some(last)) = (out_of_reach.first(), out_of_reach.last()) else { continue };
            let worst = out_of_reach.iter().map(|x| x.2).fold(0.0, f64::max);
            let variant = if model.params.is_empty() {
                String::new()
            } else {
                let p: Vec<String> = model.params.iter().map(|(k, v)| format!("{k}={v}")).collect();
                format!(" ({})", p.join(", "))
            };
            let which = if out_of_reach.len() == 1 {
                format!("pose {} (s = {:.4})", first.0, first.1)
            } else {
                format!("poses {} to {} (s = {:.4} to {:.4})", first.0, last.0, first.1, last.1)
            };
            out.push(scenario.error_at(
                format!("finger[{i}].manipulator"),
                format!(
                    "finger {:?}{variant}: {} of {} poses are out of the chain's reach, {which}; the fingertip \
                     stays up to {:.3} mm from its contact; their status is `unreachable` (move the base, or \
                     shorten the motion)",
                    f.contact.name,
                    out_of_reach.len(),
                    poses.len(),
                    1e3 * worst
                ),
            ));
        }
    }
    out
}
