//! The simulation check of `harness run` (SPEC section 6, issue 4): each
//! case's poses, as grasp-scene compiled and the metric solved them, mapped
//! into grasp-sim's world-frame checks, and one rollout per case.
//!
//! Per pose (`[validation]` picks them: every pose by default, `stride` or
//! `poses`): the object (shape, mass, centre of mass, pose, weight neglected),
//! the supports (ground planes and static shapes with their friction; hinges
//! and slides as joints with stiffness, rest, damping and limits at the joint
//! coordinate of the pose; welds), the environment contacts the SOCP treated
//! as friction cones as sticking contacts, the pose's optimal finger wrenches,
//! the task screw in the world, `eta`, and the expectation of the scenario.
//! Poses whose solve is not optimal are not simulated (recorded as skipped).
//!
//! Rapier joints have no friction: a slide's Coulomb friction, which the
//! metric holds at `-friction` along the motion, is applied as a constant
//! load opposing the motion's direction along the slide axis (said in the
//! details). Shapes grasp-sim has no primitive for (compounds, triangle
//! meshes, capsules off their axis) are simulated as their convex hull
//! (also said in the details).

use std::time::Instant;

use grasp_metric::{ContactModel, GraspProblem, MetricSettings, MetricSolver, MetricStatus, Pitch, Screw, Solution};
use grasp_scene::{
    compile_pose, Case, CaseResult, Expectation, JointKind, MotionPose, PlacedShape, Scenario, SceneModel,
    SupportModel, ValidationSettings,
};
use grasp_sim::{
    rollout, validate_pose, FingerLoad, PoseCheck, RolloutSettings, RolloutSpec, SimObject, SimSettings, SimShape,
    SimStep, StickingContact, Support, TaskScrew, Tolerances, VerdictKind,
};
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use serde_json::json;

use crate::sim_hook::{CaseCheck, CaseVerdict};

/// The contact tolerance of the problems re-solved at the simulated poses of
/// a rollout, m: rapier's soft contacts rest up to about a millimetre inside
/// a support, which the scenario's own tolerance (1 µm by default) would
/// reject as a penetration.
const ROLLOUT_CONTACT_TOLERANCE_M: f64 = 2e-3;

/// The built-in checker: grasp-sim on the scenario's poses.
#[derive(Default)]
pub struct SimBridge;

/// A shape for grasp-sim, placed in its owner's frame, and a note when it is an approximation.
struct MappedShape {
    shape: SimShape,
    owner_from_shape: Isometry3<f64>,
    note: Option<String>,
}

fn iso_from_parry(p: &parry3d_f64::math::Pose) -> Isometry3<f64> {
    let r = p.rotation;
    Isometry3::from_parts(
        Translation3::new(p.translation.x, p.translation.y, p.translation.z),
        UnitQuaternion::new_normalize(Quaternion::new(r.w, r.x, r.y, r.z)),
    )
}

/// Points on the surface of a convex shape: its support points in 102 directions (and the axes).
fn support_points(
    shape: &dyn parry3d_f64::shape::Shape,
    owner_from_part: &Isometry3<f64>,
    out: &mut Vec<Vector3<f64>>,
) -> bool {
    let Some(sm) = shape.as_support_map() else { return false };
    let n = 96;
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let mut dirs: Vec<Vector3<f64>> = (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let phi = golden * i as f64;
            Vector3::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect();
    for k in 0..3 {
        for sign in [1.0, -1.0] {
            let mut d = Vector3::zeros();
            d[k] = sign;
            dirs.push(d);
        }
    }
    for d in dirs {
        let p = sm.local_support_point(parry3d_f64::math::Vector::new(d.x, d.y, d.z));
        out.push((owner_from_part * Point3::new(p.x, p.y, p.z)).coords);
    }
    true
}

/// The grasp-sim shape of a scenario shape.
fn map_shape(placed: &PlacedShape) -> anyhow::Result<MappedShape> {
    let s = placed.shape.as_ref();
    let exact = |shape: SimShape| MappedShape { shape, owner_from_shape: placed.owner_from_shape, note: None };
    if let Some(c) = s.as_cuboid() {
        let h = c.half_extents;
        return Ok(exact(SimShape::Box { half_extents_m: Vector3::new(h.x, h.y, h.z) }));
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
        let points_m = p.points().iter().map(|v| Vector3::new(v.x, v.y, v.z)).collect();
        return Ok(exact(SimShape::ConvexHull { points_m }));
    }
    // no primitive in grasp-sim: the convex hull
    let mut points = Vec::new();
    let what = if let Some(c) = s.as_compound() {
        for (pose, part) in c.shapes() {
            if !support_points(part.as_ref(), &iso_from_parry(pose), &mut points) {
                anyhow::bail!("a compound part of kind {:?} has no support map", part.shape_type());
            }
        }
        "compound"
    } else if let Some(t) = s.as_trimesh() {
        points.extend(t.vertices().iter().map(|v| Vector3::new(v.x, v.y, v.z)));
        "triangle mesh"
    } else if support_points(s, &Isometry3::identity(), &mut points) {
        "shape"
    } else {
        anyhow::bail!("cannot simulate a shape of kind {:?}", s.shape_type());
    };
    Ok(MappedShape {
        shape: SimShape::ConvexHull { points_m: points },
        owner_from_shape: placed.owner_from_shape,
        note: Some(format!(
            "the {} {what} is simulated as its convex hull (collisions and the uniform-density inertia of the hull)",
            placed.kind
        )),
    })
}

fn friction_of(model: &ContactModel) -> f64 {
    match model {
        ContactModel::Sfce(f) | ContactModel::Pcwf(f) => f.mu,
        _ => 0.0,
    }
}

/// The hinge angle or slide position of a joint at a pose (as grasp-scene computes it).
fn joint_coordinate(
    model: &SceneModel,
    kind: JointKind,
    point_m: &Vector3<f64>,
    axis: &Vector3<f64>,
    pose: &Isometry3<f64>,
) -> f64 {
    let moved = pose * model.object.world_from_body_start.inverse();
    match kind {
        JointKind::Hinge => {
            let q = moved.rotation.quaternion();
            2.0 * q.imag().dot(axis).atan2(q.w)
        }
        JointKind::Slide => ((moved * Point3::from(*point_m)).coords - point_m).dot(axis),
        JointKind::Weld => 0.0,
    }
}

/// What every check of a scene shares: the object's shape and the supports'
/// static parts, and what was approximated.
struct Scene<'a> {
    model: &'a SceneModel,
    object_shape: MappedShape,
    static_shapes: Vec<Option<MappedShape>>,
    notes: Vec<String>,
}

impl<'a> Scene<'a> {
    fn new(model: &'a SceneModel) -> anyhow::Result<Self> {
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
                         applied as a constant force opposing the motion along the slide"
                    ));
                    None
                }
                _ => None,
            });
        }
        Ok(Self { model, object_shape, static_shapes, notes })
    }

    fn object(&self, world_from_body: Isometry3<f64>) -> SimObject {
        let o = &self.model.object;
        SimObject::new(self.object_shape.shape.clone(), o.mass_kg, world_from_body)
            .with_body_from_shape(self.object_shape.owner_from_shape)
            .with_com_body(o.center_of_mass_m)
            .with_weight_neglected(o.weight_neglected)
    }

    fn supports(&self, world_from_body: &Isometry3<f64>) -> Vec<Support> {
        let mut out = Vec::new();
        for (s, shape) in self.model.supports.iter().zip(&self.static_shapes) {
            match s {
                SupportModel::Ground { point_m, normal, contact, .. } => {
                    out.push(Support::ground(*point_m, normal.into_inner(), friction_of(&contact.model)));
                }
                SupportModel::Static { contact, .. } => {
                    let m = shape.as_ref().expect("mapped in new");
                    out.push(Support::StaticShape {
                        shape: m.shape.clone(),
                        world_from_shape: m.owner_from_shape,
                        friction: friction_of(&contact.model),
                        combine_rule: Default::default(),
                    });
                }
                SupportModel::Joint { kind, point_m, axis, stiffness, rest, damping, limits, friction_n, .. } => {
                    let a = axis.into_inner();
                    let q = joint_coordinate(self.model, *kind, point_m, &a, world_from_body);
                    out.push(match kind {
                        JointKind::Hinge => Support::Hinge {
                            anchor_m: *point_m,
                            axis: a,
                            angle_rad: q,
                            rest_angle_rad: *rest,
                            stiffness_nm_per_rad: *stiffness,
                            damping_nms_per_rad: *damping,
                            limits_rad: *limits,
                        },
                        JointKind::Slide => Support::Slide {
                            anchor_m: *point_m,
                            axis: a,
                            position_m: q,
                            rest_position_m: *rest,
                            stiffness_n_per_m: *stiffness,
                            damping_ns_per_m: *damping,
                            limits_m: *limits,
                            friction_note: (*friction_n != 0.0).then(|| {
                                format!("{friction_n} N Coulomb friction applied as a load opposing the motion")
                            }),
                        },
                        JointKind::Weld => Support::Weld,
                    });
                }
            }
        }
        out
    }

    /// The optimal finger wrenches, plus each slide's friction as a load
    /// opposing the motion (as the metric holds it).
    fn loads(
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
        let seg = &self.model.segments[segment];
        for s in &self.model.supports {
            if let SupportModel::Joint { name, kind: JointKind::Slide, axis, friction_n, .. } = s {
                let along = match seg.twist.pitch {
                    Pitch::Infinite => seg.twist.direction.dot(axis) * seg.magnitude.signum(),
                    Pitch::Finite(_) => 0.0,
                };
                if *friction_n != 0.0 && along.abs() > 1e-9 {
                    let f_world = -axis.into_inner() * (*friction_n * along.signum());
                    let f_body = world_from_body.rotation.inverse() * f_world;
                    let com = Translation3::from(self.model.object.center_of_mass_m);
                    loads.push(FingerLoad::new(
                        format!("{name} friction"),
                        Isometry3::from_parts(com, UnitQuaternion::identity()),
                        [f_body.x, f_body.y, f_body.z, 0.0, 0.0, 0.0],
                    ));
                }
            }
        }
        loads
    }
}

fn task_world(task_body: &Screw, world_from_body: &Isometry3<f64>) -> anyhow::Result<TaskScrew> {
    let d = world_from_body.rotation * task_body.direction.into_inner();
    let q = (world_from_body * Point3::from(task_body.point_m)).coords;
    let pitch = match task_body.pitch {
        Pitch::Infinite => None,
        Pitch::Finite(h) => Some(h),
    };
    Ok(TaskScrew::new(d, q, pitch)?)
}

fn expected_kind(e: Expectation) -> Option<VerdictKind> {
    match e {
        Expectation::ModelDisagrees => Some(VerdictKind::ModelDisagrees),
        Expectation::Fail => Some(VerdictKind::Fail),
        Expectation::Pass | Expectation::Skip => None,
    }
}

/// The check of one solved pose.
fn pose_check(
    scene: &Scene<'_>,
    pose: &MotionPose,
    problem: &GraspProblem,
    solution: &Solution,
    eta: f64,
    expect: Expectation,
) -> anyhow::Result<PoseCheck> {
    let w = pose.world_from_body;
    let mut check = PoseCheck::new(
        scene.object(w),
        scene.loads(problem, solution, pose.segment, &w),
        task_world(&problem.task, &w)?,
        eta,
    );
    check.supports = scene.supports(&w);
    check.sticking = problem
        .environment
        .iter()
        .filter(|c| matches!(c.model, ContactModel::Sfce(f) | ContactModel::Pcwf(f) if f.mu > 0.0))
        .map(|c| StickingContact {
            name: c.name.clone(),
            body_point_m: c.position(),
            normal_world: w.rotation * c.normal(),
            friction: friction_of(&c.model),
        })
        .collect();
    if !problem.environment.is_empty() {
        check.model_environment_force_world_n = Some(
            solution
                .environment
                .iter()
                .map(|e| w.rotation * Vector3::new(e.wrench_body[0], e.wrench_body[1], e.wrench_body[2]))
                .sum(),
        );
    }
    check.expected = expected_kind(expect);
    Ok(check)
}

fn sim_settings(model: &SceneModel, v: &ValidationSettings) -> SimSettings {
    let tolerances = Tolerances {
        accel_rel: v.acceleration_tolerance,
        slip_m: v.slip_tolerance_m,
        separation_m: v.slip_tolerance_m,
        ..Tolerances::default()
    };
    let mut s = SimSettings::default().with_horizon_s(v.horizon_s).with_tolerances(tolerances);
    s.gravity_world = model.gravity_mps2;
    s.accel_window_s = s.accel_window_s.min(s.horizon_s);
    s
}

/// Whether a verdict is acceptable under an expectation: a pass always is, anything else only when expected.
fn acceptable(kind: VerdictKind, expect: Expectation) -> bool {
    kind == VerdictKind::Pass || Some(kind) == expected_kind(expect)
}

/// Why a case's rollout cannot be compared with the metric, or `None` when it can.
fn rollout_obstacle(model: &SceneModel, task: &TaskScrew, result: &CaseResult) -> Option<String> {
    if model.segments.len() != 1 {
        return Some(format!("the motion has {} segments; a rollout follows one constant screw", model.segments.len()));
    }
    let seg = &model.segments[0];
    let dir = seg.twist.direction.into_inner() * seg.magnitude.signum();
    let same_coordinate = match (task.pitch_m, seg.twist.pitch) {
        (None, Pitch::Finite(h)) => h == 0.0,
        (Some(h), Pitch::Infinite) => h == 0.0,
        _ => false,
    };
    if !same_coordinate || (task.direction - dir).norm() > 1e-9 {
        return Some(
            "the task's coordinate is not the motion's (the task screw does not drive the object along the scenario's motion), \
             so the zero crossing of eta along the motion is no stop of a motion along the task"
                .into(),
        );
    }
    if result.poses.first().is_none_or(|p| p.solution.status != MetricStatus::Optimal) {
        return Some("the first pose is not optimal".into());
    }
    if result.global.zero_crossing_s.is_none() {
        return Some("eta does not cross zero along the motion: there is no predicted stop to compare with (the per-pose checks cover the motion)".into());
    }
    None
}

/// A check's record for the recorders: its sampled states and its verdict
/// (`entry` is the check's results.json entry; its `verdict` becomes the
/// record's, the rest without wall-clock figures its details).
fn check_record(
    pose: Option<usize>,
    trajectory: &[SimStep],
    entry: &serde_json::Value,
) -> grasp_record::SimCheckRecord {
    let steps = trajectory
        .iter()
        .map(|st| grasp_record::SimStepRecord {
            t_s: st.t_s,
            world_from_body: grasp_record::TransformRecord::from(&st.world_from_body),
            twist_world: st.twist_world,
            applied: st
                .applied
                .iter()
                .map(|a| grasp_record::AppliedForceRecord {
                    name: a.name.clone(),
                    point_world_m: a.point_world_m,
                    force_world_n: a.force_world_n,
                    moment_world_nm: a.moment_world_nm,
                })
                .collect(),
            environment_contacts: st
                .environment
                .iter()
                .map(|c| grasp_record::EnvironmentContactRecord {
                    name: c.name.clone(),
                    point_world_m: c.point_world_m,
                    normal_world: c.normal_world,
                    // not resolved per contact by the simulation
                    force_world_n: [0.0; 3],
                })
                .collect(),
        })
        .collect();
    let v = &entry["verdict"];
    let verdict = v["kind"].as_str().map(|kind| {
        let mut details = grasp_record::without_wall_clock(entry);
        if let Some(o) = details.as_object_mut() {
            o.remove("verdict");
        }
        grasp_record::VerdictRecord {
            kind: kind.to_string(),
            expected: v["expected"].as_str().map(str::to_string),
            as_expected: v["as_expected"].as_bool().unwrap_or(false),
            reason: v["reason"].as_str().unwrap_or_default().to_string(),
            details,
        }
    });
    grasp_record::SimCheckRecord { pose, steps, verdict }
}

#[derive(Default)]
struct Counts {
    validated: usize,
    pass: usize,
    model_disagrees: usize,
    fail: usize,
    skipped: usize,
    unexpected: usize,
}

impl CaseCheck for SimBridge {
    fn validate_case(&mut self, scenario: &Scenario, case: &Case, result: &CaseResult) -> anyhow::Result<CaseVerdict> {
        let started = Instant::now();
        let v = &scenario.validation;
        let model = scenario.model(case);
        let case_expect = v.expectation(&case.id);
        if case_expect == Expectation::Skip {
            return Ok(CaseVerdict {
                status: "not_run",
                fails_run: false,
                details: json!({ "reason": "the scenario expects `skip` for this case", "expectation": "skip" }),
                checks: Vec::new(),
            });
        }
        let scene = Scene::new(model)?;
        let settings = sim_settings(model, v);
        let motion = scenario.poses(case.variant);
        let mut counts = Counts::default();
        let mut poses = Vec::new();
        let mut skipped = Vec::new();
        let mut documented = false;
        let mut worst_wall_us: f64 = 0.0;
        let mut checks = Vec::new();
        for k in v.poses_to_check(result.poses.len()) {
            let (pr, mp) = (&result.poses[k], &motion[k]);
            let (expect, why) = v.expectation_at(&case.id, k);
            let (Some(eta), Expectation::Pass | Expectation::ModelDisagrees | Expectation::Fail) =
                (pr.solution.eta.filter(|_| pr.solution.status == MetricStatus::Optimal), expect)
            else {
                counts.skipped += 1;
                let reason = if expect == Expectation::Skip {
                    format!("expected skip: {}", why.unwrap_or("the scenario skips this pose"))
                } else {
                    format!("the metric's status is {}: nothing to apply", pr.solution.status.as_str())
                };
                skipped.push(json!({ "index": k, "s": pr.s, "status": pr.solution.status.as_str(), "reason": reason }));
                continue;
            };
            let check = pose_check(&scene, mp, &pr.problem, &pr.solution, eta, expect)?;
            counts.validated += 1;
            let mut trajectory = Vec::new();
            let mut entry = match validate_pose(&check, &settings) {
                Ok(mut report) => {
                    trajectory = std::mem::take(&mut report.trajectory);
                    worst_wall_us = worst_wall_us.max(report.wall_us);
                    let kind = report.verdict.kind;
                    match kind {
                        VerdictKind::Pass => counts.pass += 1,
                        VerdictKind::ModelDisagrees => counts.model_disagrees += 1,
                        VerdictKind::Fail => counts.fail += 1,
                    }
                    if !acceptable(kind, expect) {
                        counts.unexpected += 1;
                    } else if kind != VerdictKind::Pass {
                        documented = true;
                    }
                    let mut e = serde_json::to_value(&report)?;
                    if let Some(o) = e.as_object_mut() {
                        for key in ["tolerances", "dt_s", "horizon_s", "accel_window_s", "trajectory"] {
                            o.remove(key);
                        }
                    }
                    e
                }
                Err(err) => {
                    counts.fail += 1;
                    counts.unexpected += 1;
                    json!({ "verdict": { "kind": "fail", "reason": format!("the simulation could not run: {err}"), "as_expected": false } })
                }
            };
            if let Some(o) = entry.as_object_mut() {
                let mut head = serde_json::Map::new();
                head.insert("index".into(), json!(k));
                head.insert("s".into(), json!(pr.s));
                head.insert("expectation".into(), json!(expect.as_str()));
                if let Some(w) = why {
                    head.insert("why".into(), json!(w));
                }
                head.append(o);
                *o = head;
            }
            checks.push(check_record(Some(k), &trajectory, &entry));
            poses.push(entry);
        }

        // the rollout
        let task_name = &model.tasks[case.task];
        let task0 =
            result.poses.first().map(|p| task_world(&p.problem.task, &motion[0].world_from_body)).transpose()?;
        let mut rollout_fails = false;
        let rollout_json = match (v.rollout, task0) {
            (false, _) => json!({ "status": "not_run", "reason": "validation.rollout = false" }),
            (true, None) => json!({ "status": "not_run", "reason": "no poses" }),
            (true, Some(task)) => match rollout_obstacle(model, &task, result) {
                Some(reason) => json!({ "status": "not_run", "reason": reason }),
                None => {
                    let spec = RolloutSpec {
                        object: scene.object(motion[0].world_from_body),
                        supports: scene.supports(&motion[0].world_from_body),
                        task,
                        s_start: motion[0].s,
                        predicted_stop_s: result.global.zero_crossing_s,
                        expected: expected_kind(case_expect),
                    };
                    let rs = RolloutSettings {
                        gravity_world: model.gravity_mps2,
                        tolerances: settings.tolerances,
                        ..RolloutSettings::default()
                    };
                    let mut solver = MetricSolver::new(MetricSettings::default())?;
                    let pose0 = motion[0].world_from_body;
                    // rapier's contacts rest slightly inside the ground: find the environment
                    // contacts of the simulated pose within a simulation-sized tolerance
                    let mut rollout_model = model.clone();
                    rollout_model.contact_tolerance_m = model.contact_tolerance_m.max(ROLLOUT_CONTACT_TOLERANCE_M);
                    let model = &rollout_model;
                    let mut compile_error = None;
                    let report = rollout(&spec, &rs, |pose, _coordinate| {
                        let s = spec.s_start + spec.task.displacement(&pose0, pose);
                        let mp = MotionPose { index: 0, s, segment: 0, world_from_body: *pose };
                        let problem = match compile_pose(model, task_name, &mp) {
                            Ok(p) => p,
                            Err(e) => {
                                compile_error = Some(format!("{}: {}", e.field, e.message));
                                return None;
                            }
                        };
                        let solution = solver.solve(&problem).ok()?;
                        solution.eta?;
                        Some(scene.loads(&problem, &solution, 0, pose))
                    });
                    match report {
                        Ok(mut r) => {
                            let trajectory = std::mem::take(&mut r.trajectory);
                            let kind = r.verdict.kind;
                            if !acceptable(kind, case_expect) {
                                rollout_fails = true;
                            } else if kind != VerdictKind::Pass {
                                documented = true;
                            }
                            let mut j = serde_json::to_value(&r)?;
                            if let Some(o) = j.as_object_mut() {
                                o.remove("trajectory");
                                o.insert("contact_tolerance_m".into(), json!(model.contact_tolerance_m));
                                if let Some(e) = compile_error {
                                    o.insert("compile_error".into(), json!(e));
                                }
                            }
                            checks.push(check_record(None, &trajectory, &j));
                            json!({ "status": kind.as_str(), "report": j })
                        }
                        Err(e) => {
                            rollout_fails = true;
                            json!({ "status": "fail", "reason": format!("the rollout could not run: {e}") })
                        }
                    }
                }
            },
        };

        let failed = counts.unexpected > 0 || rollout_fails;
        let ran_rollout = rollout_json["report"].is_object();
        let status = if failed {
            "failed"
        } else if counts.validated == 0 && !ran_rollout {
            "not_run"
        } else if documented {
            "model_disagrees"
        } else {
            "passed"
        };
        let details = json!({
            "expectation": case_expect.as_str(),
            "settings": {
                "dt_s": settings.dt_s, "horizon_s": settings.horizon_s, "accel_window_s": settings.accel_window_s,
                "tolerances": settings.tolerances,
            },
            "notes": scene.notes,
            "counts": {
                "validated": counts.validated, "pass": counts.pass, "model_disagrees": counts.model_disagrees,
                "fail": counts.fail, "skipped": counts.skipped, "not_as_expected": counts.unexpected,
            },
            "max_pose_wall_us": worst_wall_us,
            "wall_ms": started.elapsed().as_secs_f64() * 1e3,
            "rollout": rollout_json,
            "poses": poses,
            "skipped": skipped,
        });
        Ok(CaseVerdict { status, fails_run: failed, details, checks })
    }
}
