//! Drawing a pose for the Foxglove 3D panel: shapes, force arrows and the
//! task screw as `foxglove.SceneUpdate` entities, and the frames as
//! `foxglove.FrameTransform`s. The geometry is [`crate::drawing`]'s, the
//! same as the Rerun recording's.
//!
//! Frame ids: `world`; `object` (the object's `{b}`); `finger/<name>` (a
//! fingertip, child of `object`); `contact/<name>` (a contact frame
//! `(t, o, n)`, child of `object`, fingers and environment contacts alike);
//! `support/<name>` (child of `world`); `sim/object` (the simulated object,
//! child of `world`). Force arrows: scaled per case so that the longest is
//! half the object's size ([`CaseScale`]), outside the object, ending at their
//! contacts, labelled in N (the labels beyond the tails, clear of each other). Chains:
//! `arm/<finger>` entities in `world` on `/scene/arms`.

use nalgebra::{UnitQuaternion, Vector3 as NVector3};

use crate::drawing;
pub use crate::drawing::CaseScale;
use crate::foxglove::*;
use crate::model::{Geometry, PoseRecord, SceneRecord, ShapeRecord, TransformRecord};

const OBJECT: Color = Color { r: 0.55, g: 0.6, b: 0.7, a: 0.45 };
const FINGER: Color = Color { r: 0.9, g: 0.6, b: 0.2, a: 1.0 };
const SUPPORT: Color = Color { r: 0.4, g: 0.4, b: 0.4, a: 0.5 };
const FINGER_FORCE: Color = Color { r: 0.9, g: 0.1, b: 0.1, a: 1.0 };
const TASK: Color = Color { r: 0.1, g: 0.7, b: 0.2, a: 1.0 };
/// The contact frames' axes t, o, n (x, y, z of the frame): muted red, green, blue.
const FRAME_AXES: [Color; 3] = [
    Color { r: 0.85, g: 0.45, b: 0.45, a: 1.0 },
    Color { r: 0.45, g: 0.8, b: 0.45, a: 1.0 },
    Color { r: 0.45, g: 0.55, b: 0.9, a: 1.0 },
];
/// Diameter of the marker drawn at each fingertip, as a fraction of the object's size (a
/// fingertip of a few millimetres is lost next to a handle of 20 cm).
pub const FINGER_MARKER_FRACTION: f64 = 0.06;

fn pose_of(t: &TransformRecord) -> Pose {
    Pose::from(t)
}

fn offset_z(t: &TransformRecord, dz: f64) -> TransformRecord {
    t.then(&TransformRecord { translation_m: [0.0, 0.0, dz], rotation_xyzw: [0.0, 0.0, 0.0, 1.0] })
}

/// Adds a shape's primitives to an entity (a plane as a square of side `plane_m`).
pub fn add_shape(e: &mut SceneEntity, s: &ShapeRecord, color: Color, plane_m: f64) {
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
            size: [plane_m, plane_m, 0.001].into(),
            color,
        }),
    }
}

pub(crate) fn arrow(tail: [f64; 3], vector: [f64; 3], diameter: f64, color: Color) -> Option<ArrowPrimitive> {
    let v = NVector3::from(vector);
    let len = v.norm();
    if len < 1e-9 {
        return None;
    }
    let rot = UnitQuaternion::rotation_between(&NVector3::x(), &v)
        .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&NVector3::z_axis(), std::f64::consts::PI));
    let q = rot.quaternion();
    let head = (0.3 * len).min(4.0 * diameter);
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

/// The shapes of one pose (ids `object`, `finger/<name>`, `support/<name>`): a fingertip also
/// gets a marker ([`FINGER_MARKER_FRACTION`] of the object's size) so that it is seen, a joint
/// its axis with a label, a ground plane a square around the object ([`drawing::plane_size_m`]).
#[must_use]
pub fn shapes_update(t: Time, life: Duration, scene: &SceneRecord, scale: &CaseScale) -> SceneUpdate {
    let d = scale.size_m;
    let mut entities = Vec::new();
    let mut object = SceneEntity::new(t, "object", "object".into(), life);
    for s in &scene.object.shapes {
        add_shape(&mut object, s, OBJECT, 0.0);
    }
    entities.push(object);
    for f in &scene.fingers {
        let frame = format!("finger/{}", f.name);
        let mut e = SceneEntity::new(t, &frame, frame.clone(), life);
        for s in &f.shapes {
            add_shape(&mut e, s, FINGER, 0.0);
        }
        let m = FINGER_MARKER_FRACTION * d;
        e.spheres.push(SpherePrimitive {
            pose: pose_of(&TransformRecord::IDENTITY),
            size: [m, m, m].into(),
            color: Color { a: 0.6, ..FINGER },
        });
        entities.push(e);
    }
    for sup in &scene.supports {
        let frame = format!("support/{}", sup.name);
        let mut e = SceneEntity::new(t, &frame, frame.clone(), life);
        let plane = drawing::plane_size_m(scene, &sup.world_from_support);
        for s in &sup.shapes {
            add_shape(&mut e, s, SUPPORT, plane);
        }
        if sup.shapes.is_empty() {
            // a joint: its axis (z of the support frame), named
            e.arrows.extend(arrow([0.0, 0.0, -0.4 * d], [0.0, 0.0, 0.8 * d], 0.01 * d, SUPPORT));
            e.texts.push(text(
                [0.0, 0.0, 0.4 * d],
                format!("{} ({} axis)", sup.name, sup.kind),
                Color { a: 1.0, ..SUPPORT },
            ));
        }
        entities.push(e);
    }
    SceneUpdate { deletions: Vec::new(), entities }
}

fn text(at: [f64; 3], text: String, color: Color) -> TextPrimitive {
    TextPrimitive {
        pose: Pose::from(&TransformRecord { translation_m: at, rotation_xyzw: [0.0, 0.0, 0.0, 1.0] }),
        billboard: true,
        font_size: LABEL_FONT_PX,
        scale_invariant: true,
        color,
        text,
    }
}

fn line(points: &[[f64; 3]], thickness_px: f64, color: Color) -> LinePrimitive {
    LinePrimitive {
        kind: 0,
        pose: Pose::from(&TransformRecord::IDENTITY),
        thickness: thickness_px,
        scale_invariant: true,
        points: points.iter().map(|p| Point3::from(*p)).collect(),
        color,
        colors: Vec::new(),
        indices: Vec::new(),
    }
}

/// Font size of the labels, px.
pub const LABEL_FONT_PX: f64 = 14.0;

/// The optimal forces of one pose, in `object` ([`drawing::force_arrows`]): finger forces red,
/// support reactions blue, outside the object and ending at their contacts, each labelled with
/// its magnitude in N at its tail; the contact frames' axes (t, o, n) beside them.
#[must_use]
pub fn forces_update(t: Time, life: Duration, pose: &PoseRecord, scale: &CaseScale) -> SceneUpdate {
    let mut e = SceneEntity::new(t, "object", "forces".into(), life);
    let d = scale.size_m;
    for a in drawing::force_arrows(pose, scale) {
        let color = if a.finger { FINGER_FORCE } else { rgba(drawing::mode_rgba(a.mode)) };
        e.arrows.extend(arrow(a.tail_m, a.vector_m, 0.015 * d, color));
        e.texts.push(text(a.label_at_m, a.label.clone(), color));
        e.metadata.push(KeyValuePair { key: a.name.clone(), value: a.label });
    }
    // environment contacts that do not stick: a marker at the contact, coloured by the mode
    for m in drawing::mode_marks(pose) {
        let color = rgba(drawing::mode_rgba(Some(m.mode)));
        let size = 0.5 * FINGER_MARKER_FRACTION * d;
        e.spheres.push(SpherePrimitive {
            pose: pose_of(&TransformRecord { translation_m: m.contact_m, rotation_xyzw: [0.0, 0.0, 0.0, 1.0] }),
            size: [size, size, size].into(),
            color,
        });
        if !m.label.is_empty() {
            e.texts.push(text(m.contact_m, m.label.clone(), color));
        }
        e.metadata.push(KeyValuePair { key: format!("{}.mode", m.name), value: m.mode.to_string() });
    }
    let axis = scale.frame_axis_m();
    for c in pose.problem.fingers.iter().chain(&pose.problem.environment) {
        let o = c.body_from_contact.translation_m;
        for (k, color) in FRAME_AXES.iter().enumerate() {
            let mut v = [0.0; 3];
            v[k] = axis;
            let v = c.body_from_contact.transform_vector(v);
            e.arrows.extend(arrow(o, v, 0.006 * d, *color));
        }
    }
    SceneUpdate { deletions: Vec::new(), entities: vec![e] }
}

/// The task screw of one pose, in `object`, where it acts ([`drawing::task_drawing`]): a pure
/// moment as a curl about its axis through `q` and a short arrow along `l`; a force (or a
/// screw of finite pitch) as its line of action through `q` and an arrow along `l`; the label
/// names the task and `eta` with its unit.
#[must_use]
pub fn task_update(t: Time, life: Duration, pose: &PoseRecord, task: &str, scale: &CaseScale) -> SceneUpdate {
    let drawing = drawing::task_drawing(pose, task, scale);
    let d = scale.size_m;
    let mut e = SceneEntity::new(t, "object", "task".into(), life);
    if let Some(l) = &drawing.line_m {
        e.lines.push(line(l, 2.0, TASK));
    }
    if !drawing.curl_m.is_empty() {
        e.lines.push(line(&drawing.curl_m, 3.0, TASK));
    }
    if let Some((tail, v)) = drawing.curl_head_m {
        e.arrows.extend(arrow(tail, v, 0.015 * d, TASK));
    }
    e.arrows.extend(arrow(drawing.point_m, drawing.arrow_m, 0.015 * d, TASK));
    e.texts.push(text(drawing.label_at_m, format!("pose {}: {}", pose.index, drawing.label), TASK));
    SceneUpdate { deletions: Vec::new(), entities: vec![e] }
}

fn rgba([r, g, b, a]: [u8; 4]) -> Color {
    Color { r: f64::from(r) / 255.0, g: f64::from(g) / 255.0, b: f64::from(b) / 255.0, a: f64::from(a) / 255.0 }
}

const ARM: Color = Color { r: 0.47, g: 0.51, b: 0.59, a: 1.0 };
const ARM_JOINT: Color = Color { r: 0.24, g: 0.25, b: 0.31, a: 1.0 };
const BINDING: Color = Color { r: 0.9, g: 0.1, b: 0.1, a: 1.0 };

/// The chains of one pose, in `world` ([`drawing::chain_drawings`]), one entity `arm/<finger>`
/// per chain: the links as a line strip from the first joint through every joint to the
/// fingertip, the joints as spheres (red where the torque reaches a limit) labelled with their
/// torque and the limit, the fingertip labelled where the pose is out of reach.
#[must_use]
pub fn arms_update(t: Time, life: Duration, pose: &PoseRecord, scale: &CaseScale) -> SceneUpdate {
    let d = scale.size_m;
    let entities = drawing::chain_drawings(pose, scale)
        .into_iter()
        .map(|c| {
            let mut e = SceneEntity::new(t, "world", format!("arm/{}", c.finger), life);
            let link = if c.unreachable { BINDING } else { ARM };
            e.lines.push(line(&c.links_m, 4.0, link));
            let at = |p: [f64; 3]| pose_of(&TransformRecord { translation_m: p, rotation_xyzw: [0.0, 0.0, 0.0, 1.0] });
            let size = 0.8 * FINGER_MARKER_FRACTION * d;
            for j in &c.joints {
                let color = if j.binding.is_some() { BINDING } else { ARM_JOINT };
                e.spheres.push(SpherePrimitive { pose: at(j.at_m), size: [size, size, size].into(), color });
                e.texts.push(text(j.label_at_m, j.label.clone(), color));
            }
            e.spheres.push(SpherePrimitive {
                pose: at(c.fingertip_m),
                size: [size, size, size].into(),
                color: if c.unreachable { BINDING } else { FINGER },
            });
            if c.unreachable {
                e.texts.push(text(c.fingertip_m, c.fingertip_label.clone(), BINDING));
            }
            e
        })
        .collect();
    SceneUpdate { deletions: Vec::new(), entities }
}

/// The forces of a simulation check at its last step, in `world` (entity `sim/forces`): the
/// forces the harness applies (red) and the environment's contact forces as the simulation
/// resolves them (teal), each ending at its point, scaled as the model's arrows, labelled in N
/// (a zero force has no label).
#[must_use]
pub fn sim_forces_update(t: Time, life: Duration, step: &crate::SimStepRecord, scale: &CaseScale) -> SceneUpdate {
    let d = scale.size_m;
    let mut e = SceneEntity::new(t, "world", "sim/forces".into(), life);
    let drawn = step.applied.iter().map(|a| (a.name.as_str(), a.point_world_m, a.force_world_n, FINGER_FORCE)).chain(
        step.environment_contacts.iter().map(|c| (c.name.as_str(), c.point_world_m, c.force_world_n, SIM_ENV_FORCE)),
    );
    for (name, point, force, color) in drawn {
        let v = force.map(|f| f * scale.force_m_per_n);
        let tail = [0, 1, 2].map(|i| point[i] - v[i]);
        e.arrows.extend(arrow(tail, v, 0.015 * d, color));
        let magnitude = (force[0] * force[0] + force[1] * force[1] + force[2] * force[2]).sqrt();
        if magnitude > 1e-6 {
            e.texts.push(text(tail, format!("{name} {} N", drawing::fmt3(magnitude)), color));
        }
    }
    SceneUpdate { deletions: Vec::new(), entities: vec![e] }
}

/// The simulation's environment forces (the model's support reactions are blue).
const SIM_ENV_FORCE: Color = Color { r: 0.0, g: 0.75, b: 0.7, a: 1.0 };

/// The simulated object's shape, in `sim/object`.
#[must_use]
pub fn sim_update(t: Time, life: Duration, scene: &SceneRecord) -> SceneUpdate {
    let mut e = SceneEntity::new(t, "sim/object", "sim/object".into(), life);
    for s in &scene.object.shapes {
        add_shape(&mut e, s, Color { r: 0.8, g: 0.3, b: 0.8, a: 0.5 }, 0.0);
    }
    SceneUpdate { deletions: Vec::new(), entities: vec![e] }
}
