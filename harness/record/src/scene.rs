//! Drawing a pose for the Foxglove 3D panel: shapes, force arrows and the
//! task screw as `foxglove.SceneUpdate` entities, and the frames as
//! `foxglove.FrameTransform`s.
//!
//! Frame ids: `world`; `object` (the object's `{b}`); `finger/<name>` (a
//! fingertip, child of `object`); `contact/<name>` (a contact frame
//! `(t, o, n)`, child of `object`, fingers and environment contacts alike);
//! `support/<name>` (child of `world`); `sim/object` (the simulated object,
//! child of `world`). Force arrows: 0.01 m per N (`FORCE_SCALE_M_PER_N`).

use nalgebra::{UnitQuaternion, Vector3 as NVector3};

use crate::foxglove::*;
use crate::model::{Geometry, PoseRecord, SceneRecord, ShapeRecord, TransformRecord};

/// Length of a force arrow per newton, m/N.
pub const FORCE_SCALE_M_PER_N: f64 = 0.01;
/// Half-length of the drawn task-screw axis, m.
pub const SCREW_HALF_LENGTH_M: f64 = 0.2;
/// Side of the square drawn for a ground plane, m.
pub const PLANE_SIZE_M: f64 = 1.0;

const OBJECT: Color = Color { r: 0.55, g: 0.6, b: 0.7, a: 0.8 };
const FINGER: Color = Color { r: 0.9, g: 0.6, b: 0.2, a: 0.9 };
const SUPPORT: Color = Color { r: 0.4, g: 0.4, b: 0.4, a: 0.5 };
const FINGER_FORCE: Color = Color { r: 0.9, g: 0.1, b: 0.1, a: 1.0 };
const ENV_FORCE: Color = Color { r: 0.1, g: 0.4, b: 0.9, a: 1.0 };
const TASK: Color = Color { r: 0.1, g: 0.7, b: 0.2, a: 1.0 };

fn pose_of(t: &TransformRecord) -> Pose {
    Pose::from(t)
}

fn offset_z(t: &TransformRecord, dz: f64) -> TransformRecord {
    t.then(&TransformRecord { translation_m: [0.0, 0.0, dz], rotation_xyzw: [0.0, 0.0, 0.0, 1.0] })
}

/// Adds a shape's primitives to an entity.
pub fn add_shape(e: &mut SceneEntity, s: &ShapeRecord, color: Color) {
    let place = &s.owner_from_shape;
    match &s.geometry {
        Geometry::Box { size_m } => e.cubes.push(CubePrimitive { pose: pose_of(place), size: (*size_m).into(), color }),
        Geometry::Sphere { radius_m } => {
            let d = 2.0 * radius_m;
            e.spheres.push(SpherePrimitive { pose: pose_of(place), size: [d, d, d].into(), color });
        }
        Geometry::Cylinder { radius_m, length_m } => e.cylinders.push(CylinderPrimitive {
            pose: pose_of(place),
            size: [2.0 * radius_m, 2.0 * radius_m, *length_m].into(),
            bottom_scale: 1.0,
            top_scale: 1.0,
            color,
        }),
        Geometry::Capsule { radius_m, length_m } => {
            let d = 2.0 * radius_m;
            e.cylinders.push(CylinderPrimitive {
                pose: pose_of(place),
                size: [d, d, *length_m].into(),
                bottom_scale: 1.0,
                top_scale: 1.0,
                color,
            });
            for dz in [-length_m / 2.0, length_m / 2.0] {
                e.spheres.push(SpherePrimitive { pose: pose_of(&offset_z(place, dz)), size: [d, d, d].into(), color });
            }
        }
        Geometry::Mesh { vertices_m, triangles } => e.triangles.push(TriangleListPrimitive {
            pose: pose_of(place),
            points: vertices_m.iter().map(|v| Point3::from(*v)).collect(),
            color,
            colors: Vec::new(),
            indices: triangles.iter().flatten().copied().collect(),
        }),
        Geometry::Plane => e.cubes.push(CubePrimitive {
            pose: pose_of(&offset_z(place, -0.0005)),
            size: [PLANE_SIZE_M, PLANE_SIZE_M, 0.001].into(),
            color,
        }),
    }
}

fn arrow(tail: [f64; 3], vector: [f64; 3], diameter: f64, color: Color) -> Option<ArrowPrimitive> {
    let v = NVector3::from(vector);
    let len = v.norm();
    if len < 1e-9 {
        return None;
    }
    let rot = UnitQuaternion::rotation_between(&NVector3::x(), &v)
        .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&NVector3::z_axis(), std::f64::consts::PI));
    let q = rot.quaternion();
    let head = (0.25 * len).min(0.03);
    Some(ArrowPrimitive {
        pose: Pose { position: tail.into(), orientation: Quaternion { x: q.i, y: q.j, z: q.k, w: q.w } },
        shaft_length: (len - head).max(0.0),
        shaft_diameter: diameter,
        head_length: head,
        head_diameter: 2.5 * diameter,
        color,
    })
}

/// The frames of one pose: `world -> object`, `object -> finger/*`,
/// `object -> contact/*`, `world -> support/*`.
#[must_use]
pub fn pose_frames(t: Time, scene: &SceneRecord, pose: &PoseRecord) -> Vec<FrameTransform> {
    let tf = |parent: &str, child: String, x: &TransformRecord| {
        let [qx, qy, qz, qw] = x.rotation_xyzw;
        FrameTransform {
            timestamp: t,
            parent_frame_id: parent.to_string(),
            child_frame_id: child,
            translation: x.translation_m.into(),
            rotation: Quaternion { x: qx, y: qy, z: qz, w: qw },
        }
    };
    let mut out = vec![tf("world", "object".into(), &pose.world_from_body)];
    for f in &scene.fingers {
        out.push(tf("object", format!("finger/{}", f.name), &f.body_from_fingertip));
    }
    for c in pose.problem.fingers.iter().chain(&pose.problem.environment) {
        out.push(tf("object", format!("contact/{}", c.name), &c.body_from_contact));
    }
    for s in &scene.supports {
        out.push(tf("world", format!("support/{}", s.name), &s.world_from_support));
    }
    out
}

/// A frame transform `world -> child`.
#[must_use]
pub fn world_frame(t: Time, child: &str, x: &TransformRecord) -> FrameTransform {
    let [qx, qy, qz, qw] = x.rotation_xyzw;
    FrameTransform {
        timestamp: t,
        parent_frame_id: "world".into(),
        child_frame_id: child.into(),
        translation: x.translation_m.into(),
        rotation: Quaternion { x: qx, y: qy, z: qz, w: qw },
    }
}

/// The shapes of one pose (ids `object`, `finger/<name>`, `support/<name>`).
#[must_use]
pub fn shapes_update(t: Time, life: Duration, scene: &SceneRecord) -> SceneUpdate {
    let mut entities = Vec::new();
    let mut object = SceneEntity::new(t, "object", "object".into(), life);
    for s in &scene.object.shapes {
        add_shape(&mut object, s, OBJECT);
    }
    entities.push(object);
    for f in &scene.fingers {
        let frame = format!("finger/{}", f.name);
        let mut e = SceneEntity::new(t, &frame, frame.clone(), life);
        for s in &f.shapes {
            add_shape(&mut e, s, FINGER);
        }
        entities.push(e);
    }
    for sup in &scene.supports {
        let frame = format!("support/{}", sup.name);
        let mut e = SceneEntity::new(t, &frame, frame.clone(), life);
        for s in &sup.shapes {
            add_shape(&mut e, s, SUPPORT);
        }
        if sup.shapes.is_empty() {
            // a joint: its axis (z of the support frame)
            e.arrows.extend(arrow([0.0, 0.0, -0.05], [0.0, 0.0, 0.1], 0.004, SUPPORT));
        }
        entities.push(e);
    }
    SceneUpdate { deletions: Vec::new(), entities }
}

/// The optimal forces of one pose, in `object`: finger forces red, support
/// reactions blue, tails at the contact points, 0.01 m per N.
#[must_use]
pub fn forces_update(t: Time, life: Duration, pose: &PoseRecord) -> SceneUpdate {
    let mut e = SceneEntity::new(t, "object", "forces".into(), life);
    let contacts = pose.problem.fingers.iter().chain(&pose.problem.environment);
    let wrenches: Vec<_> = pose.solution.fingers.iter().chain(&pose.solution.environment).collect();
    for c in contacts {
        let is_finger = pose.problem.fingers.iter().any(|f| f.name == c.name);
        if let Some(w) = wrenches.iter().find(|w| w.name == c.name) {
            let f = [w.wrench_body[0], w.wrench_body[1], w.wrench_body[2]];
            let v = f.map(|x| x * FORCE_SCALE_M_PER_N);
            let color = if is_finger { FINGER_FORCE } else { ENV_FORCE };
            e.arrows.extend(arrow(c.body_from_contact.translation_m, v, 0.003, color));
            e.metadata.push(KeyValuePair { key: c.name.clone(), value: format!("{:?} N", f) });
        }
    }
    SceneUpdate { deletions: Vec::new(), entities: vec![e] }
}

/// The task screw of one pose, in `object`: its axis, an arrow along `l`, a label with `eta`.
#[must_use]
pub fn task_update(t: Time, life: Duration, pose: &PoseRecord) -> SceneUpdate {
    let s = &pose.problem.task;
    let mut e = SceneEntity::new(t, "object", "task".into(), life);
    let at = |k: f64| {
        [s.point_m[0] + k * s.direction[0], s.point_m[1] + k * s.direction[1], s.point_m[2] + k * s.direction[2]]
    };
    e.lines.push(LinePrimitive {
        kind: 0,
        pose: Pose::from(&TransformRecord::IDENTITY),
        thickness: 0.002,
        scale_invariant: false,
        points: vec![at(-SCREW_HALF_LENGTH_M).into(), at(SCREW_HALF_LENGTH_M).into()],
        color: TASK,
        colors: Vec::new(),
        indices: Vec::new(),
    });
    e.arrows.extend(arrow(s.point_m, s.direction.map(|x| 0.1 * x), 0.005, TASK));
    let eta = pose.solution.eta.map_or_else(|| pose.solution.status.clone(), |v| format!("eta = {v:.4}"));
    let pitch = s.pitch_m.map_or("inf".to_string(), |h| format!("{h}"));
    e.texts.push(TextPrimitive {
        pose: Pose::from(&TransformRecord { translation_m: at(0.12), rotation_xyzw: [0.0, 0.0, 0.0, 1.0] }),
        billboard: true,
        font_size: 14.0,
        scale_invariant: true,
        color: TASK,
        text: format!("pose {} s = {:.4}: {eta} (h = {pitch})", pose.index, pose.s),
    });
    SceneUpdate { deletions: Vec::new(), entities: vec![e] }
}

/// The simulated object's shape, in `sim/object`.
#[must_use]
pub fn sim_update(t: Time, life: Duration, scene: &SceneRecord) -> SceneUpdate {
    let mut e = SceneEntity::new(t, "sim/object", "sim/object".into(), life);
    for s in &scene.object.shapes {
        add_shape(&mut e, s, Color { r: 0.8, g: 0.3, b: 0.8, a: 0.5 });
    }
    SceneUpdate { deletions: Vec::new(), entities: vec![e] }
}
