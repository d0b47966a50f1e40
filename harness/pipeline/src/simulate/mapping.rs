//! The scene-to-simulation mapping: the object, the supports, the finger
//! loads and the task screw of a compiled pose, as grasp-sim's world-frame
//! inputs.
//!
//! Rapier joints have no friction: a slide's Coulomb friction, which the
//! metric holds at `-friction` along the motion, is applied as a constant
//! load opposing the motion's direction along the slide axis, and a hinge's
//! friction moment and constant moment as a constant moment about its axis
//! (said in the notes). The scenario's `[[load]]`s are applied as the metric
//! holds them at the pose, fixed in the body over the short horizon (said in
//! the notes for world-frame loads). Shapes grasp-sim has no primitive for (compounds, triangle
//! meshes, capsules off their axis) are simulated as their convex hull (also
//! said in the notes).

use grasp_metric::{even_directions, joint_coordinate, ContactModel, GraspProblem, Pitch, Screw, Solution};
use grasp_scene::{from_parry_pose, from_parry_vec, JointKind, PlacedShape, SceneModel, SupportModel};
use grasp_sim::{FingerLoad, SimObject, SimShape, Support, TaskScrew};
use nalgebra::{Isometry3, Point3, Vector3};

use crate::error::PipelineError;

/// Directions whose support points stand for a convex shape that grasp-sim
/// has no primitive for: a Fibonacci sphere and the six axis directions.
const HULL_DIRECTIONS: usize = 96;

/// A shape for grasp-sim, placed in its owner's frame, and a note when it is an approximation.
pub(crate) struct MappedShape {
    shape: SimShape,
    owner_from_shape: Isometry3<f64>,
    note: Option<String>,
}

/// Points on the surface of a convex shape: its support points in the hull directions.
fn support_points(
    shape: &dyn parry3d_f64::shape::Shape,
    owner_from_part: &Isometry3<f64>,
    out: &mut Vec<Vector3<f64>>,
) -> bool {
    let Some(sm) = shape.as_support_map() else { return false };
    let mut dirs: Vec<Vector3<f64>> =
        even_directions(3, HULL_DIRECTIONS).into_iter().map(|d| Vector3::new(d[0], d[1], d[2])).collect();
    for k in 0..3 {
        for sign in [1.0, -1.0] {
            let mut d = Vector3::zeros();
            d[k] = sign;
            dirs.push(d);
        }
    }
    for d in dirs {
        let p = from_parry_vec(sm.local_support_point(parry3d_f64::math::Vector::new(d.x, d.y, d.z)));
        out.push((owner_from_part * Point3::from(p)).coords);
    }
    true
}

/// The grasp-sim shape of a scenario shape.
fn map_shape(placed: &PlacedShape) -> Result<MappedShape, PipelineError> {
    let s = placed.shape.as_ref();
    let exact = |shape: SimShape| MappedShape { shape, owner_from_shape: placed.owner_from_shape, note: None };
    if let Some(c) = s.as_cuboid() {
        return Ok(exact(SimShape::Box { half_extents_m: from_parry_vec(c.half_extents) }));
    }
    if let Some(b) = s.as_ball() {
        return Ok(exact(SimShape::Sphere { radius_m: b.radius }));
    }
    if let Some(c) = s.as_cylinder() {
        return Ok(exact(SimShape::Cylinder { half_height_m: c.half_height, radius_m: c.radius }));
    }
    if let Some(c) = s.as_capsule() {
        let (a, b) = (c.segment.a, c.segment.b);
        let on_y = a.x.abs() < 1e-12 && a.z.abs() < 1e-12 && b.x.abs() < 1e-12 && b.z.abs() < 1e-12;
        if on_y && (a.y + b.y).abs() < 1e-12 {
            return Ok(exact(SimShape::Capsule { half_height_m: (b.y - a.y).abs() / 2.0, radius_m: c.radius }));
        }
    }
    if let Some(p) = s.as_convex_polyhedron() {
        return Ok(exact(SimShape::ConvexHull { points_m: p.points().iter().map(|v| from_parry_vec(*v)).collect() }));
    }
    // no primitive in grasp-sim: the convex hull
    let mut points = Vec::new();
    let what = if let Some(c) = s.as_compound() {
        for (pose, part) in c.shapes() {
            if !support_points(part.as_ref(), &from_parry_pose(pose), &mut points) {
                return Err(PipelineError::Unsimulable(format!(
                    "a compound part of kind {:?} has no support map",
                    part.shape_type()
                )));
            }
        }
        "compound"
    } else if let Some(t) = s.as_trimesh() {
        points.extend(t.vertices().iter().map(|v| from_parry_vec(*v)));
        "triangle mesh"
    } else if support_points(s, &Isometry3::identity(), &mut points) {
        "shape"
    } else {
        return Err(PipelineError::Unsimulable(format!("cannot simulate a shape of kind {:?}", s.shape_type())));
    };
    Ok(MappedShape {
        shape: SimShape::ConvexHull { points_m: points },
        owner_from_shape: placed.owner_from_shape,
        note: Some(format!(
            "the {} is simulated as its convex hull (collisions and the uniform-density inertia of the hull)",
            if placed.kind == what { what.to_string() } else { format!("{} {what}", placed.kind) }
        )),
    })
}

/// The friction coefficient of a contact model (0 for frictionless and fixed supports).
pub(crate) fn friction_of(model: &ContactModel) -> f64 {
    match model {
        ContactModel::Sfce(f) | ContactModel::Pcwf(f) => f.mu,
        _ => 0.0,
    }
}

/// What every check of a scene shares: the object's shape and the supports'
/// static parts, and what was approximated.
pub(crate) struct SimScene<'a> {
    pub model: &'a SceneModel,
    object_shape: MappedShape,
    static_shapes: Vec<Option<MappedShape>>,
    /// What the mapping approximated, one sentence each.
    pub notes: Vec<String>,
}

impl<'a> SimScene<'a> {
    pub fn new(model: &'a SceneModel) -> Result<Self, PipelineError> {
        let object_shape = map_shape(&model.object.shape)?;
        let mut notes: Vec<String> = object_shape.note.iter().map(|n| format!("object: {n}")).collect();
        let mut static_shapes = Vec::new();
        for s in &model.supports {
            static_shapes.push(match s {
                SupportModel::Static { name, shape, .. } => {
                    let m = map_shape(shape)?;
                    if let Some(n) = &m.note {
                        notes.push(format!("support {name}: {n}"));
                    }
                    Some(m)
                }
                SupportModel::Joint { name, kind: JointKind::Slide, friction_n, .. } if *friction_n != 0.0 => {
                    notes.push(format!(
                        "support {name}: rapier joints have no friction; the slide's {friction_n} N Coulomb friction is \
                         a velocity motor at rest whose force is clamped to {friction_n} N (it holds the slide up to it, \
                         and opposes its motion with it)"
                    ));
                    None
                }
                SupportModel::Joint { name, kind: JointKind::Hinge, friction_nm, moment_nm, .. }
                    if *friction_nm != 0.0 || *moment_nm != 0.0 =>
                {
                    let mut note = format!("support {name}:");
                    if *friction_nm != 0.0 {
                        note += &format!(
                            " rapier joints have no friction; the hinge's {friction_nm} N·m Coulomb friction is a \
                             velocity motor at rest whose moment is clamped to {friction_nm} N·m (it holds the hinge \
                             up to it, and opposes its turning with it)"
                        );
                    }
                    if *moment_nm != 0.0 {
                        note += &format!(" its {moment_nm} N·m constant moment is applied about the hinge axis");
                    }
                    notes.push(note);
                    None
                }
                SupportModel::Joint { name, kind: JointKind::Screw, pitch_m_per_rad, friction_nm, moment_nm, .. } => {
                    notes.push(format!(
                        "support {name}: rapier has no helical joint; the screw ({:.6} m per turn) is a cylindrical \
                         joint (rapier's, free to turn about and slide along its axis) whose two rates are projected \
                         onto the helical twist in the body's mass metric after every step (an ideal, workless thread \
                         impulse), with the advance set from the turn{}",
                        pitch_m_per_rad * std::f64::consts::TAU,
                        if *friction_nm != 0.0 || *moment_nm != 0.0 {
                            format!(
                                "; its {friction_nm} N·m Coulomb friction (opposing the motion) and {moment_nm} N·m \
                                 constant moment are applied as a constant moment about the axis"
                            )
                        } else {
                            String::new()
                        }
                    ));
                    None
                }
                _ => None,
            });
        }
        for l in &model.loads {
            if l.frame == grasp_scene::TaskFrame::World {
                notes.push(format!(
                    "load {}: fixed in the world in the metric; the simulation applies it as the metric holds it at \
                     the pose, fixed in the body over the check's short horizon",
                    l.name
                ));
            }
        }
        Ok(Self { model, object_shape, static_shapes, notes })
    }

    /// The object at a pose.
    pub fn object(&self, world_from_body: Isometry3<f64>) -> SimObject {
        let o = &self.model.object;
        SimObject::new(self.object_shape.shape.clone(), o.mass_kg, world_from_body)
            .with_body_from_shape(self.object_shape.owner_from_shape)
            .with_com_body(o.center_of_mass_m)
            .with_weight_neglected(o.weight_neglected)
            // the one mass model: the metric's inertial wrench uses the same
            .with_inertia_com_body(o.inertia().inertia_com_kgm2)
    }

    /// The supports with the object at a pose (joints at their coordinate there).
    pub fn supports(&self, world_from_body: &Isometry3<f64>) -> Vec<Support> {
        let displaced_from_start = world_from_body * self.model.object.world_from_body_start.inverse();
        let mut out = Vec::new();
        for (s, shape) in self.model.supports.iter().zip(&self.static_shapes) {
            match (s, shape) {
                (SupportModel::Ground { point_m, normal, contact, .. }, _) => {
                    out.push(Support::ground(*point_m, normal.into_inner(), friction_of(&contact.model)));
                }
                (SupportModel::Static { contact, .. }, Some(m)) => {
                    out.push(Support::StaticShape {
                        shape: m.shape.clone(),
                        world_from_shape: m.owner_from_shape,
                        friction: friction_of(&contact.model),
                        combine_rule: Default::default(),
                    });
                }
                (SupportModel::Static { .. }, None) => unreachable!("static shapes are mapped in SimScene::new"),
                (
                    SupportModel::Joint {
                        kind,
                        point_m,
                        axis,
                        stiffness,
                        rest,
                        damping,
                        limits,
                        friction_n,
                        friction_nm,
                        pitch_m_per_rad,
                        ..
                    },
                    _,
                ) => {
                    let q = kind.motion().map_or(0.0, |m| joint_coordinate(m, point_m, axis, &displaced_from_start));
                    let a = axis.into_inner();
                    out.push(match kind {
                        JointKind::Hinge => Support::Hinge {
                            anchor_m: *point_m,
                            axis: a,
                            angle_rad: q,
                            rest_angle_rad: *rest,
                            stiffness_nm_per_rad: *stiffness,
                            damping_nms_per_rad: *damping,
                            limits_rad: *limits,
                            friction_nm: *friction_nm,
                        },
                        JointKind::Slide => Support::Slide {
                            anchor_m: *point_m,
                            axis: a,
                            position_m: q,
                            rest_position_m: *rest,
                            stiffness_n_per_m: *stiffness,
                            damping_ns_per_m: *damping,
                            limits_m: *limits,
                            friction_n: *friction_n,
                        },
                        JointKind::Screw => Support::Screw {
                            anchor_m: *point_m,
                            axis: a,
                            pitch_m_per_rad: *pitch_m_per_rad,
                            angle_rad: q,
                        },
                        JointKind::Weld => Support::Weld,
                    });
                }
            }
        }
        out
    }

    /// The optimal finger wrenches, plus each hinge's constant moment and
    /// each screw's friction and constant moment as a moment about its axis,
    /// and the scenario's `[[load]]`s (as the metric holds them at the pose).
    /// A hinge's or slide's friction is no load: it is the joint's own dry
    /// friction in the simulation ([`SimScene::supports`]).
    pub fn loads(
        &self,
        problem: &GraspProblem,
        solution: &Solution,
        segment: usize,
        world_from_body: &Isometry3<f64>,
    ) -> Vec<FingerLoad> {
        let mut loads: Vec<FingerLoad> = solution
            .fingers
            .iter()
            .zip(&problem.fingers)
            .map(|(w, c)| FingerLoad::new(w.name.clone(), c.body_from_contact, w.wrench_contact))
            .collect();
        let seg = self.model.segments.get(segment);
        for s in &self.model.supports {
            if let SupportModel::Joint {
                name,
                kind: kind @ (JointKind::Hinge | JointKind::Screw),
                axis,
                friction_nm,
                moment_nm,
                ..
            } = s
            {
                let along = seg.map_or(0.0, |g| g.rotation_about(axis));
                let friction = match kind {
                    JointKind::Screw if along.abs() > 1e-9 => -friction_nm * along.signum(),
                    _ => 0.0,
                };
                let moment = moment_nm + friction;
                if moment != 0.0 {
                    let m_body = world_from_body.rotation.inverse() * (axis.into_inner() * moment);
                    loads.push(FingerLoad::new(
                        format!("{name} moment"),
                        Isometry3::identity(),
                        [0.0, 0.0, 0.0, m_body.x, m_body.y, m_body.z],
                    ));
                }
            }
        }
        for l in &self.model.loads {
            let w = l.in_body(world_from_body);
            loads.push(FingerLoad::new(
                l.name.clone(),
                Isometry3::identity(),
                [w.force_n.x, w.force_n.y, w.force_n.z, w.moment_nm.x, w.moment_nm.y, w.moment_nm.z],
            ));
        }
        loads
    }
}

/// The task screw of `{b}` in the world at a pose.
pub(crate) fn task_world(task_body: &Screw, world_from_body: &Isometry3<f64>) -> Result<TaskScrew, PipelineError> {
    let d = world_from_body.rotation * task_body.direction.into_inner();
    let q = (world_from_body * Point3::from(task_body.point_m)).coords;
    let pitch = match task_body.pitch {
        Pitch::Infinite => None,
        Pitch::Finite(h) => Some(h),
    };
    Ok(TaskScrew::new(d, q, pitch)?)
}
