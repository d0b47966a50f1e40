//! Contact frames through parry.
//!
//! Naming rule (as parry's): `[what]_[shape1]_[shape2]`-style verbs, object
//! always second in pairwise queries so that manifold points `local_p2` lie on
//! the object.
//! - Fingers: the fingertip is placed so that its support point along the
//!   approach direction lies at `at`, then `parry::query::contact(object,
//!   fingertip)` gives the point on the object and its outward normal; the
//!   contact normal `n` (into the object) is minus that normal.
//! - Ground and static supports: contact manifolds between the support and
//!   the object at the pose (an edge on the ground gives its two vertices, a
//!   face its manifold points); `n` is the support's outward normal.

use grasp_metric::{contact_frame, Contact, ContactModel, FrameError};
use nalgebra::{Isometry3, Translation3, Unit, Vector3};
use parry3d_f64::query::{self, ContactManifold, DefaultQueryDispatcher, PersistentQueryDispatcher};
use parry3d_f64::shape::{HalfSpace, Shape};

use crate::convert::{from_parry_vec, to_parry_pose, to_parry_vec, transform_point};
use crate::model::{FingerModel, ObjectModel, SupportContact};
use crate::shape::PlacedShape;

/// The outward normal of a shape's surface near `p` (owner frame), from the
/// gradient of the signed distance. Ill-defined on edges and corners: there
/// the finger must give `approach`.
fn outward_normal(shape: &PlacedShape, p: &Vector3<f64>) -> Option<Vector3<f64>> {
    let inv = shape.owner_from_shape.inverse();
    let signed = |x: Vector3<f64>| {
        let l = transform_point(&inv, &x);
        let proj = shape.shape.project_local_point(to_parry_vec(&l), false);
        let d = (from_parry_vec(proj.point) - l).norm();
        if proj.is_inside {
            -d
        } else {
            d
        }
    };
    let h = 1e-6;
    let g = Vector3::from_fn(|k, _| {
        let mut e = Vector3::zeros();
        e[k] = h;
        (signed(p + e) - signed(p - e)) / (2.0 * h)
    });
    (g.norm() > 0.5).then(|| g.normalize())
}

/// Why a finger cannot be placed where asked.
#[derive(Clone, Debug, PartialEq)]
pub enum PlacementError {
    /// The fingertip is farther from the surface, or deeper in it, than the
    /// scenario's contact tolerance.
    OffSurface {
        /// What and by how much.
        message: String,
    },
    /// The tangent hint is parallel to the contact normal.
    BadTangent(String),
    /// Anything else: no normal at an edge without `approach`, an `approach`
    /// out of the object, a `tangent` along the normal, a fingertip parry
    /// cannot pair with the object, a finger held by a manipulator.
    Other(String),
}

impl PlacementError {
    /// The message.
    #[must_use]
    pub fn message(&self) -> &str {
        match self {
            PlacementError::OffSurface { message }
            | PlacementError::BadTangent(message)
            | PlacementError::Other(message) => message,
        }
    }
}

/// `finger` moved to touch the object at `at` (in `{b}`, at the start of the
/// motion), pushing along `approach` (into the object; `None`: minus the
/// surface's outward normal at `at`, as a scenario finger without `approach`):
/// the same model, bounds, fingertip and tangent hint, the contact frame found
/// anew through parry exactly as the scenario reader does. A finger held by a
/// manipulator is not moved (its chain was solved for its own contact).
pub fn place_finger(
    finger: &FingerModel,
    object: &ObjectModel,
    at: Vector3<f64>,
    approach: Option<Unit<Vector3<f64>>>,
    tolerance_m: f64,
) -> Result<FingerModel, PlacementError> {
    if finger.manipulator.is_some() {
        return Err(PlacementError::Other(format!(
            "finger {:?} is held by a manipulator: its chain is solved for the scenario's contact, so plan does not move it",
            finger.contact.name
        )));
    }
    let place = |hint| {
        finger_contact(
            &finger.contact.name,
            object,
            finger.fingertip.clone(),
            at,
            approach,
            hint,
            finger.contact.model,
            tolerance_m,
        )
    };
    // a tangent hint along the new normal (the hint +x on a +x face) is dropped:
    // the frame then takes the default rule, and `tangent_hint` says so
    let mut placed = match place(finger.tangent_hint) {
        Err(PlacementError::BadTangent(_)) => place(None)?,
        other => other?,
    };
    placed.contact.fn_min_n = finger.contact.fn_min_n;
    placed.contact.fn_max_n = finger.contact.fn_max_n;
    Ok(placed)
}

/// The direction a finger without `approach` pushes at `at`: minus the
/// surface's outward normal there (`None` on an edge or a corner).
#[must_use]
pub fn default_approach(object: &ObjectModel, at: &Vector3<f64>) -> Option<Unit<Vector3<f64>>> {
    outward_normal(&object.shape, at).map(|n| Unit::new_normalize(-n))
}

/// Locates a finger on the object: the contact frame in `{b}` from parry.
/// Errors (a message for the finger's `at` field) when the fingertip is
/// farther from the surface, or deeper in it, than `tolerance_m`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn finger_contact(
    name: &str,
    object: &ObjectModel,
    fingertip: PlacedShape,
    at: Vector3<f64>,
    approach: Option<Unit<Vector3<f64>>>,
    tangent: Option<Vector3<f64>>,
    model: ContactModel,
    tolerance_m: f64,
) -> Result<FingerModel, PlacementError> {
    let other = PlacementError::Other;
    let off = |message: String| PlacementError::OffSurface { message };
    let push = match approach {
        Some(a) => a.into_inner(),
        None => -outward_normal(&object.shape, &at).ok_or_else(|| {
            other(format!(
                "finger {name:?}: cannot tell the surface normal at {at:?} (an edge or a corner?): give `approach`"
            ))
        })?,
    };
    let support_map = fingertip
        .shape
        .as_support_map()
        .ok_or_else(|| other(format!("finger {name:?}: the fingertip must be convex")))?;
    let local_dir = fingertip.owner_from_shape.rotation.inverse() * push;
    let tip_local = from_parry_vec(support_map.local_support_point(to_parry_vec(&local_dir)));
    let tip_in_tip_frame = transform_point(&fingertip.owner_from_shape, &tip_local);
    let body_from_fingertip =
        Isometry3::from_parts(Translation3::from(at - tip_in_tip_frame), nalgebra::UnitQuaternion::identity());
    let body_from_tip_shape = body_from_fingertip * fingertip.owner_from_shape;
    let found = query::contact(
        &to_parry_pose(&object.shape.owner_from_shape),
        object.shape.shape.as_ref(),
        &to_parry_pose(&body_from_tip_shape),
        fingertip.shape.as_ref(),
        1.0,
    )
    .map_err(|_| {
        other(format!("finger {name:?}: parry cannot compute contacts between this fingertip and the object's shape"))
    })?;
    let Some(c) = found else {
        return Err(off(format!("finger {name:?} at {at:?} is more than 1 m from the object's surface")));
    };
    if c.dist > tolerance_m {
        return Err(off(format!(
            "finger {name:?} is off the surface: its fingertip is {:.6} m from the object (tolerance {tolerance_m} m); put `at` on the surface",
            c.dist
        )));
    }
    if c.dist < -tolerance_m {
        // a reversed `approach` puts the fingertip inside although `at` is on the surface
        if let (Some(a), Some(out)) = (approach, outward_normal(&object.shape, &at)) {
            if a.dot(&out) > 0.0 {
                return Err(other(format!(
                    "finger {name:?}: `approach` {:?} points out of the object at `at` (the surface's outward normal there is \
                     {:?}); `approach` is the direction the finger moves INTO the object: reverse it",
                    a.into_inner(),
                    out
                )));
            }
        }
        return Err(off(format!(
            "finger {name:?} penetrates the object by {:.6} m (tolerance {tolerance_m} m); put `at` on the surface",
            -c.dist
        )));
    }
    let point = from_parry_vec(c.point1);
    let normal_in = -from_parry_vec(c.normal1);
    let frame = contact_frame(point, normal_in, tangent).map_err(|e| match e {
        FrameError::BadNormal => other(format!("finger {name:?}: degenerate contact normal")),
        FrameError::BadTangent => PlacementError::BadTangent(format!(
            "finger {name:?}: `tangent` is parallel to the contact normal {normal_in:?}"
        )),
    })?;
    Ok(FingerModel {
        contact: Contact::new(name, frame, model),
        fingertip,
        body_from_fingertip,
        gap_m: c.dist,
        manipulator: None,
        tangent_hint: tangent,
    })
}

/// One environment contact point found at a pose, world frame.
#[derive(Clone, Copy, Debug)]
pub struct ManifoldPoint {
    /// The point on the object's surface, world, m.
    pub point_m: Vector3<f64>,
    /// The normal into the object, world.
    pub normal: Vector3<f64>,
    /// Signed distance (negative: penetration), m.
    pub dist_m: f64,
}

/// Contact points between a support (shape at `world_from_support`) and the
/// object (its shape at `world_from_object`), from parry's contact manifolds,
/// keeping points within `prediction_m`.
pub fn contact_points(
    support: &dyn Shape,
    world_from_support: &Isometry3<f64>,
    object: &dyn Shape,
    world_from_object: &Isometry3<f64>,
    prediction_m: f64,
) -> Result<Vec<ManifoldPoint>, String> {
    let pos1 = to_parry_pose(world_from_support);
    let pos2 = to_parry_pose(world_from_object);
    let pos12 = pos1.inv_mul(&pos2);
    let mut manifolds: Vec<ContactManifold<(), ()>> = Vec::new();
    DefaultQueryDispatcher
        .contact_manifolds(&pos12, support, object, prediction_m, &mut manifolds, &mut None)
        .map_err(|_| {
            "parry cannot compute contact manifolds between this support and the object's shape".to_string()
        })?;
    let mut out: Vec<ManifoldPoint> = Vec::new();
    for m in &manifolds {
        let sub1 = m.subshape_pos1().copied();
        let sub2 = m.subshape_pos2().copied();
        let n_local = sub1.map_or(m.local_n1, |p| p.rotation * m.local_n1);
        let normal = from_parry_vec(pos1.rotation * n_local);
        for p in &m.points {
            if p.dist > prediction_m {
                continue;
            }
            let local = sub2.map_or(p.local_p2, |s| s.transform_point(p.local_p2));
            let point = from_parry_vec(pos2.transform_point(local));
            if out.iter().any(|q| (q.point_m - point).norm() < 1e-9) {
                continue;
            }
            out.push(ManifoldPoint { point_m: point, normal, dist_m: p.dist });
        }
    }
    Ok(out)
}

/// Contact points of a ground plane (point, outward normal, world).
pub fn contact_points_ground(
    point_m: &Vector3<f64>,
    normal: &Unit<Vector3<f64>>,
    object: &dyn Shape,
    world_from_object: &Isometry3<f64>,
    prediction_m: f64,
) -> Result<Vec<ManifoldPoint>, String> {
    let world_from_plane = Isometry3::from_parts(Translation3::from(*point_m), nalgebra::UnitQuaternion::identity());
    let half_space = HalfSpace::new(to_parry_vec(normal).normalize());
    contact_points(&half_space, &world_from_plane, object, world_from_object, prediction_m)
}

/// Environment contacts in `{b}` from manifold points, named `name1`,
/// `name2`, ... in a deterministic order (sorted by their `{b}` coordinates).
pub fn support_contacts(
    name: &str,
    points: &[ManifoldPoint],
    body_from_world: &Isometry3<f64>,
    params: &SupportContact,
) -> Result<Vec<Contact>, String> {
    let mut in_body: Vec<(Vector3<f64>, Vector3<f64>)> = points
        .iter()
        .map(|p| (transform_point(body_from_world, &p.point_m), body_from_world.rotation * p.normal))
        .collect();
    let key = |v: &Vector3<f64>| [(v.x * 1e9).round(), (v.y * 1e9).round(), (v.z * 1e9).round()];
    in_body.sort_by(|a, b| key(&a.0).partial_cmp(&key(&b.0)).unwrap_or(std::cmp::Ordering::Equal));
    let hint = params.tangent_world.map(|t| body_from_world.rotation * t);
    in_body
        .iter()
        .enumerate()
        .map(|(k, (p, n))| {
            let hint = hint.filter(|h| h.cross(n).norm() > 1e-6 * h.norm());
            let frame =
                contact_frame(*p, *n, hint).map_err(|e| format!("support {name:?}: bad contact frame ({e:?})"))?;
            let mut c = Contact::new(format!("{name}{}", k + 1), frame, params.model);
            c.fn_min_n = params.fn_min_n;
            c.fn_max_n = params.fn_max_n;
            Ok(c)
        })
        .collect()
}
