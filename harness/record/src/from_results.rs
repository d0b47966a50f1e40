//! Building a [`RunRecord`] from grasp-scene's scenario and case results
//! (parry shapes become [`Geometry`] here, at the crate boundary).

use grasp_metric::{Component, Contact, ContactModel, GraspProblem, MetricStatus, Pitch, Screw, Solution};
use grasp_scene::{from_parry_pose, CaseResult, PlacedShape, PoseResult, Scenario, SceneModel, SupportModel};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::shape::SharedShape;

use crate::model::*;

fn vec3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// parry's cylinders and capsules lie along their local y axis; the record's along z.
fn y_to_z() -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -std::f64::consts::FRAC_PI_2)
}

fn mesh(vertices: &[parry3d_f64::math::Vector], triangles: &[[u32; 3]]) -> Geometry {
    Geometry::Mesh { vertices_m: vertices.iter().map(|v| [v.x, v.y, v.z]).collect(), triangles: triangles.to_vec() }
}

fn push_shape(kind: &str, owner_from_shape: &Isometry3<f64>, shape: &SharedShape, out: &mut Vec<ShapeRecord>) {
    let mut place = *owner_from_shape;
    let geometry = if let Some(c) = shape.as_cuboid() {
        let h = c.half_extents;
        Geometry::Box { size_m: [2.0 * h.x, 2.0 * h.y, 2.0 * h.z] }
    } else if let Some(b) = shape.as_ball() {
        Geometry::Sphere { radius_m: b.radius }
    } else if let Some(c) = shape.as_cylinder() {
        place.rotation *= y_to_z();
        Geometry::Cylinder { radius_m: c.radius, length_m: 2.0 * c.half_height }
    } else if let Some(c) = shape.as_capsule() {
        let a = Vector3::new(c.segment.a.x, c.segment.a.y, c.segment.a.z);
        let b = Vector3::new(c.segment.b.x, c.segment.b.y, c.segment.b.z);
        let axis = b - a;
        let rot = UnitQuaternion::rotation_between(&Vector3::z(), &axis)
            .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI));
        place *= Isometry3::from_parts(Translation3::from((a + b) / 2.0), rot);
        Geometry::Capsule { radius_m: c.radius, length_m: axis.norm() }
    } else if let Some(m) = shape.as_trimesh() {
        mesh(m.vertices(), m.indices())
    } else if let Some(p) = shape.as_convex_polyhedron() {
        let (v, t) = p.to_trimesh();
        mesh(&v, &t)
    } else if let Some(c) = shape.as_compound() {
        for (pose, part) in c.shapes() {
            push_shape(kind, &(owner_from_shape * from_parry_pose(pose)), part, out);
        }
        return;
    } else {
        // any other parry shape: its bounding box, so that it is at least seen
        let aabb = shape.compute_local_aabb();
        let (lo, hi) = (aabb.mins, aabb.maxs);
        place *= Translation3::new((lo.x + hi.x) / 2.0, (lo.y + hi.y) / 2.0, (lo.z + hi.z) / 2.0);
        Geometry::Box { size_m: [hi.x - lo.x, hi.y - lo.y, hi.z - lo.z] }
    };
    out.push(ShapeRecord { kind: kind.to_string(), owner_from_shape: TransformRecord::from(&place), geometry });
}

fn shapes(p: &PlacedShape) -> Vec<ShapeRecord> {
    let mut out = Vec::new();
    push_shape(p.kind, &p.owner_from_shape, &p.shape, &mut out);
    out
}

/// A frame at `point` whose z axis is `axis`.
fn frame_on_axis(point: &Vector3<f64>, axis: &Vector3<f64>) -> TransformRecord {
    let rot = UnitQuaternion::rotation_between(&Vector3::z(), axis)
        .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI));
    TransformRecord::from(&Isometry3::from_parts(Translation3::from(*point), rot))
}

fn support(s: &SupportModel) -> SupportRecord {
    match s {
        SupportModel::Ground { name, point_m, normal, .. } => SupportRecord {
            name: name.clone(),
            kind: "ground".into(),
            world_from_support: frame_on_axis(point_m, normal),
            shapes: vec![ShapeRecord {
                kind: "plane".into(),
                owner_from_shape: TransformRecord::IDENTITY,
                geometry: Geometry::Plane,
            }],
            stiffness: None,
        },
        SupportModel::Static { name, shape, .. } => SupportRecord {
            name: name.clone(),
            kind: "static".into(),
            world_from_support: TransformRecord::IDENTITY,
            shapes: shapes(shape),
            stiffness: None,
        },
        SupportModel::Joint { name, kind, point_m, axis, stiffness, .. } => SupportRecord {
            name: name.clone(),
            kind: match kind {
                grasp_scene::JointKind::Hinge => "hinge",
                grasp_scene::JointKind::Slide => "slide",
                grasp_scene::JointKind::Screw => "screw",
                grasp_scene::JointKind::Weld => "weld",
            }
            .into(),
            world_from_support: frame_on_axis(point_m, axis),
            shapes: Vec::new(),
            stiffness: Some(*stiffness),
        },
    }
}

/// The record of one scene (one parameter variant).
#[must_use]
pub fn scene_record(m: &SceneModel) -> SceneRecord {
    SceneRecord {
        params: m.params.clone(),
        object: ObjectRecord {
            shapes: shapes(&m.object.shape),
            mass_kg: m.object.mass_kg,
            center_of_mass_m: vec3(&m.object.center_of_mass_m),
            weight_neglected: m.object.weight_neglected,
            world_from_body_start: TransformRecord::from(&m.object.world_from_body_start),
        },
        fingers: m
            .fingers
            .iter()
            .map(|f| FingerRecord {
                name: f.contact.name.clone(),
                body_from_fingertip: TransformRecord::from(&f.body_from_fingertip),
                shapes: shapes(&f.fingertip),
            })
            .collect(),
        supports: m.supports.iter().map(support).collect(),
        tasks: m.tasks.iter().map(|t| t.name.clone()).collect(),
        gravity_mps2: vec3(&m.gravity_mps2),
    }
}

/// The record of a screw.
#[must_use]
pub fn screw_record(s: &Screw) -> ScrewRecord {
    ScrewRecord {
        direction: vec3(&s.direction),
        point_m: vec3(&s.point_m),
        pitch_m: match s.pitch {
            Pitch::Finite(h) => Some(h),
            Pitch::Infinite => None,
        },
    }
}

fn contact(c: &Contact) -> ContactRecord {
    let (mu, e, fixed) = match &c.model {
        ContactModel::Sfce(f) | ContactModel::Pcwf(f) => (Some(f.mu), Some([f.e_t, f.e_o, f.e_n_m]), None),
        ContactModel::Frictionless => (None, None, None),
        ContactModel::Fixed(comps) => (
            None,
            None,
            Some(
                comps
                    .iter()
                    .map(|k| match *k {
                        Component::Free => ComponentRecord::Free,
                        Component::Value(value) => ComponentRecord::Value { value },
                        Component::Boxed { min, max } => ComponentRecord::Boxed { min, max },
                        Component::Helical { pitch_m_per_rad } => ComponentRecord::Helical { pitch_m_per_rad },
                    })
                    .collect(),
            ),
        ),
    };
    ContactRecord {
        name: c.name.clone(),
        model: c.model.name().to_string(),
        mu,
        e,
        fixed,
        fn_min_n: c.fn_min_n,
        fn_max_n: c.fn_max_n,
        body_from_contact: TransformRecord::from(&c.body_from_contact),
    }
}

/// The record of a problem.
#[must_use]
pub fn problem_record(p: &GraspProblem) -> ProblemRecord {
    let w = p.external.to_vector();
    ProblemRecord {
        task: screw_record(&p.task),
        fingers: p.fingers.iter().map(contact).collect(),
        environment: p.environment.iter().map(contact).collect(),
        external_wrench: [w[0], w[1], w[2], w[3], w[4], w[5]],
        manipulators: p
            .manipulators
            .iter()
            .map(|m| ManipulatorRecord {
                finger: m.finger,
                jacobian: m.jacobian.row_iter().map(|r| r.iter().copied().collect()).collect(),
                gravity_torque_nm: m.gravity_torque_nm.iter().copied().collect(),
                torque_min_nm: m.torque_min_nm.iter().copied().collect(),
                torque_max_nm: m.torque_max_nm.iter().copied().collect(),
            })
            .collect(),
        timing: None,
    }
}

/// The record of a timed pose's timing (docs/timed-motions.md), with the problem's inertial wrench.
#[must_use]
pub fn timing_record(timing: &grasp_scene::timing::PoseTiming, problem: &GraspProblem) -> TimingRecord {
    let w = problem.inertial.to_vector();
    TimingRecord {
        t_s: timing.t_s,
        s_dot: timing.s_dot,
        s_ddot: timing.s_ddot,
        inertial_wrench: [w[0], w[1], w[2], w[3], w[4], w[5]],
    }
}

/// The record of a solution.
#[must_use]
pub fn solution_record(s: &Solution) -> SolutionRecord {
    let wrench = |w: &grasp_metric::ContactWrench| WrenchRecord {
        name: w.name.clone(),
        wrench_contact: w.wrench_contact,
        wrench_body: w.wrench_body,
    };
    SolutionRecord {
        status: s.status().kind(),
        eta: s.eta(),
        unbounded_supports: match s.status() {
            MetricStatus::Unbounded { supports } => supports.clone(),
            _ => Vec::new(),
        },
        solver_status: match s.status() {
            MetricStatus::SolverFailure { solver_status } => Some(solver_status.clone()),
            _ => None,
        },
        fingers: s.fingers.iter().map(wrench).collect(),
        environment: s.environment.iter().map(wrench).collect(),
        joint_torques: s
            .joint_torques
            .iter()
            .map(|j| JointTorqueRecord { finger: j.finger.clone(), torque_nm: j.torque_nm.clone() })
            .collect(),
        modes: s.modes.iter().map(|m| ModeRecord { name: m.name.clone(), mode: m.mode, slip: m.slip }).collect(),
        iterations: s.iterations,
        solve_us: s.solve_us,
    }
}

/// The chains of one pose, in the world: each finger's manipulator at the joint coordinates the
/// metric used ([`grasp_scene::ManipulatorModel::joint_axes`] and `fingertip` there), with the
/// torque limit each joint reaches at the optimum ([`grasp_scene::binding_limit`]).
#[must_use]
pub fn chain_records(model: &SceneModel, pose: &PoseResult) -> Vec<ChainRecord> {
    pose.chains
        .iter()
        .filter_map(|c| {
            let chain = model.fingers.get(c.finger_index)?.manipulator.as_ref()?;
            let angles = nalgebra::DVector::from_column_slice(&c.angles_rad);
            if angles.len() != chain.joints() {
                return None;
            }
            let axes = chain.joint_axes(&angles);
            let limits = pose.problem.manipulators.iter().find(|m| m.finger == c.finger_index);
            let torques = pose.solution.joint_torques.iter().find(|t| t.finger == c.finger);
            let binding = match (torques, limits) {
                (Some(t), Some(m)) => t
                    .torque_nm
                    .iter()
                    .enumerate()
                    .map(|(j, &tau)| {
                        grasp_scene::binding_limit(
                            tau,
                            m.torque_min_nm.get(j).copied(),
                            m.torque_max_nm.get(j).copied(),
                        )
                        .map(|side| side.as_str().to_string())
                    })
                    .collect(),
                _ => Vec::new(),
            };
            Some(ChainRecord {
                finger: c.finger.clone(),
                joints: c.joint_names.clone(),
                angles_rad: c.angles_rad.clone(),
                joint_points_world_m: axes.iter().map(|(_, _, p)| vec3(p)).collect(),
                joint_axes_world: axes.iter().map(|(_, d, _)| vec3(d)).collect(),
                prismatic: axes.iter().map(|(m, _, _)| *m == grasp_metric::JointMotion::Prismatic).collect(),
                fingertip_world_m: vec3(&chain.fingertip(&angles).translation.vector),
                unreachable_residual_m: c.unreachable_residual_m,
                binding,
            })
        })
        .collect()
}

impl RunRecord {
    /// The record of a run: the resolved scenario, and per case (in the
    /// order of `results`) every pose's problem, solution and object pose.
    /// `simulation` is left empty: the caller fills it per case (see
    /// [`CaseRecord::simulation`]). `created_unix_ms` is the current time.
    #[must_use]
    pub fn from_results(scenario: &Scenario, results: &[CaseResult]) -> RunRecord {
        let variants: Vec<SceneRecord> = scenario.variants.iter().map(scene_record).collect();
        let cases = results
            .iter()
            .map(|r| {
                let variant = scenario.cases.iter().find(|c| c.id == r.id).map_or(0, |c| c.variant);
                let motion = scenario.poses(variant);
                let poses = r
                    .poses
                    .iter()
                    .map(|p| {
                        let m = motion.iter().find(|m| m.index == p.index);
                        PoseRecord {
                            index: p.index,
                            s: p.s,
                            segment: m.map_or(0, |m| m.segment),
                            world_from_body: m
                                .map_or(TransformRecord::IDENTITY, |m| TransformRecord::from(&m.world_from_body)),
                            problem: ProblemRecord {
                                timing: p.timing.as_ref().map(|t| timing_record(t, &p.problem)),
                                ..problem_record(&p.problem)
                            },
                            solution: solution_record(&p.solution),
                            chains: scenario.variants.get(variant).map_or_else(Vec::new, |m| chain_records(m, p)),
                        }
                    })
                    .collect();
                CaseRecord {
                    id: r.id.clone(),
                    variant,
                    task: r.task.clone(),
                    params: r.params.clone(),
                    poses,
                    global: GlobalRecord {
                        eta: r.global.eta,
                        status: r.global.status,
                        argmin: r.global.argmin,
                        first_not_optimal: r.global.first_not_optimal,
                        zero_crossing_s: r.global.zero_crossing_s,
                    },
                    simulation: None,
                }
            })
            .collect();
        let mut record = RunRecord {
            scenario: ScenarioRecord {
                name: scenario.name.clone(),
                file: scenario.path.display().to_string(),
                description: scenario.description.clone(),
                source: std::fs::read_to_string(&scenario.path).ok(),
                parameters: scenario
                    .parameters
                    .iter()
                    .map(|p| ParameterRecord { name: p.name.clone(), values: p.values.clone() })
                    .collect(),
                variants,
                cases: Vec::new(),
            },
            cases,
            created_unix_ms: std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_millis() as u64),
        };
        record.scenario.cases = record.case_infos();
        record
    }
}
