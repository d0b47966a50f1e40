//! One solved pose as a MuJoCo MJCF model (`harness export-mjcf`,
//! docs/mujoco.md): a second engine's view of what the harness's
//! simulation check tests.
//!
//! The model holds, at the pose: the object as a body placed at
//! `world_from_body` with the mass, centre of mass and inertia the harness
//! uses (`<inertial>`, `inertiafromgeom="false"`), its shape as MuJoCo geoms
//! ([`geom`]: primitives, a compound's parts, meshes as OBJ files beside the
//! model); the ground planes and static shapes with their friction; the
//! joint supports as MuJoCo joints on the object (hinge, slide; a screw as
//! a hinge and a slide coupled by an equality) with their coordinate at the
//! pose as `ref`, their springs (`stiffness`, `springref`), `damping`,
//! limits (`range`) and Coulomb friction (`frictionloss`, MuJoCo's own dry
//! friction); a free joint where there is none. The pose's loads are
//! actuators whose control is 1: each finger's optimal wrench (the metric's
//! contact forces at the pose) on a site at its contact frame with the
//! wrench as its 6-D `gear`, each `[[load]]` as the metric holds it at the
//! pose, each hinge's constant moment on its joint. One more actuator,
//! `resist`, carries the unit task wrench reversed (its control is the
//! resistance `r` of a bracket run). Gravity (off where the weight is
//! neglected) and the timestep are the harness's. What the bracket check
//! needs besides is the JSON of `<custom><text name="grasp:check">`
//! ([`check`]): `eta`, the tolerances, the task, the motion and what
//! constrains it, the environment contacts in their modes (each marked by a
//! site `env:NAME`).

mod check;
mod geom;
mod xml;

use std::path::{Path, PathBuf};

use grasp_metric::{GraspProblem, MetricSettings, MetricSolver, Solution};
use grasp_scene::{JointKind, MotionPose, Scenario, SceneModel, SupportModel};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use serde_json::json;

pub use geom::MeshFile;
use geom::{geoms_of, Geoms};
use xml::{number, numbers, vec3, Element};

use crate::error::OutputError;

/// `solref` of the constraints that stand for rigid ones (a joint's dry friction, a screw's thread):
/// the shortest time constant MuJoCo keeps stable, two steps of 1 ms, critically damped.
const HARD_SOLREF: &str = "0.002 1";

/// `solimp` of those constraints: impedance 0.9999 (MuJoCo's largest), so that they give way by 1e-4
/// of what they carry.
const HARD_SOLIMP: &str = "0.9999 0.9999 0.001";

/// The exported model: the MJCF text and the mesh files it names (beside it).
#[derive(Clone, Debug)]
pub struct MjcfModel {
    /// The MJCF XML.
    pub xml: String,
    /// The mesh files, named relative to the model's folder.
    pub meshes: Vec<MeshFile>,
}

impl MjcfModel {
    /// Writes the mesh files beside `xml_path`, then the model, each whole
    /// or not at all (grasp-io); returns the paths written, the model last.
    pub fn write(&self, xml_path: &Path) -> Result<Vec<PathBuf>, OutputError> {
        let dir = xml_path.parent().map_or_else(PathBuf::new, Path::to_path_buf);
        let mut written = Vec::new();
        for m in &self.meshes {
            let path = dir.join(&m.file_name);
            grasp_io::write_file(&path, m.text.as_bytes())?;
            written.push(path);
        }
        grasp_io::write_file(xml_path, self.xml.as_bytes())?;
        written.push(xml_path.to_path_buf());
        Ok(written)
    }
}

/// The model of pose `pose` of the case `case_id` of `scenario`, its mesh
/// files named `<mesh_stem>.<geom>.obj`. The case's poses are solved as
/// `harness run` solves them. Bad input (exit 2), naming the option: a case
/// the scenario does not have, a pose out of range or without an optimum, a
/// shape MuJoCo cannot take.
pub fn export_pose(scenario: &Scenario, case_id: &str, pose: usize, mesh_stem: &str) -> Result<MjcfModel, OutputError> {
    let Some(case) = scenario.cases.iter().find(|c| c.id == case_id) else {
        let ids: Vec<&str> = scenario.cases.iter().map(|c| c.id.as_str()).collect();
        return Err(OutputError::bad(format!(
            "--case: the scenario {} has no case {case_id:?}; its cases are {}",
            scenario.name,
            ids.join(", ")
        )));
    };
    let motion = scenario.poses(case.variant);
    if pose >= motion.len() {
        return Err(OutputError::bad(format!(
            "--pose: case {case_id:?} has {} poses (0 to {}), not pose {pose}",
            motion.len(),
            motion.len().saturating_sub(1)
        )));
    }
    let mut solver = MetricSolver::new(MetricSettings::default()).map_err(grasp_pipeline::PipelineError::from)?;
    let result = grasp_scene::evaluate_case(scenario, case, &mut solver)?;
    let pr = &result.poses[pose];
    let Some(eta) = pr.solution.eta() else {
        return Err(OutputError::bad(format!(
            "--pose: the metric's status at pose {pose} of case {case_id:?} is {}: no optimal contact forces to apply \
             (export a pose whose status is optimal)",
            pr.solution.status().as_str()
        )));
    };
    let (expectation, why) = scenario.validation.expectation_at(case_id, pose);
    let inputs = PoseInputs {
        title: format!("{} {case_id} pose {pose}", scenario.name),
        model: scenario.model(case),
        pose: &motion[pose],
        problem: &pr.problem,
        solution: &pr.solution,
        eta,
        header: json!({
            "scenario": scenario.name,
            "case": case_id,
            "pose": pose,
            "s": pr.s,
            "expectation": expectation.as_str(),
            "why": why,
        }),
        validation: &scenario.validation,
    };
    build(&inputs, mesh_stem).map_err(|e| match e {
        OutputError::BadInput { message } => {
            OutputError::bad(format!("{}: {message}", grasp_io::display_path(&scenario.path)))
        }
        other => other,
    })
}

/// Everything one pose's model is made of.
struct PoseInputs<'a> {
    title: String,
    model: &'a SceneModel,
    pose: &'a MotionPose,
    problem: &'a GraspProblem,
    solution: &'a Solution,
    eta: f64,
    header: serde_json::Value,
    validation: &'a grasp_scene::ValidationSettings,
}

/// `<geom>` friction of a support (sliding only: the harness's simulated contacts have no torsional
/// friction) and its contact's stiffness: at MuJoCo's default (`solref` 0.02 s) the pivot's edge was
/// still sinking into the ground after settling and the bracket's forward run turned 0.3 rad/s² faster
/// than `delta eta / I` (0.005 rad/s²) at 33 deg.
fn with_friction(geom: Element, mu: f64) -> Element {
    geom.attr("friction", numbers(&[mu, 0.0, 0.0]))
        .attr("condim", if mu > 0.0 { "3" } else { "1" })
        .attr("solref", HARD_SOLREF)
        .attr("solimp", HARD_SOLIMP)
}

/// A rotation taking `z` onto `n` (unit).
fn z_onto(n: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(&Vector3::z(), n)
        .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI))
}

/// The ground planes and static shapes, in the world body.
fn world_supports(model: &SceneModel, stem: &str, world: &mut Element, g: &mut Geoms) -> Result<(), OutputError> {
    for (k, s) in model.supports.iter().enumerate() {
        match s {
            SupportModel::Ground { name, point_m, normal, contact } => {
                let pose = Isometry3::from_parts(Translation3::from(*point_m), z_onto(normal));
                let plane = Element::new("geom")
                    .attr("name", format!("support:{name}"))
                    .attr("type", "plane")
                    .attr("size", "0 0 1")
                    .pose(&pose);
                world.push(with_friction(plane, check::friction_of(&contact.model)));
            }
            SupportModel::Static { name, shape, contact } => {
                let mut own = Geoms::default();
                geoms_of(shape, &format!("support:{name}"), &format!("support[{k}].shape"), stem, &mut own)?;
                for geom in own.geoms {
                    world.push(with_friction(geom, check::friction_of(&contact.model)));
                }
                g.assets.extend(own.assets);
                g.meshes.extend(own.meshes);
            }
            SupportModel::Joint { .. } => {}
        }
    }
    Ok(())
}

/// The joint supports as joints of the object's body (in `{b}` at the pose
/// `w`), the equalities of screws, and the actuators of constant joint
/// moments; `true` when there is any (else the body gets a free joint), or
/// a weld (the body is then fixed to the world).
fn joints(
    model: &SceneModel,
    w: &Isometry3<f64>,
    body: &mut Element,
    equality: &mut Element,
    actuators: &mut Element,
    constant: &mut Vec<String>,
) -> bool {
    let displaced_from_start = w * model.object.world_from_body_start.inverse();
    let body_from_world = w.inverse();
    let mut any = false;
    for s in &model.supports {
        let SupportModel::Joint {
            name,
            kind,
            point_m,
            axis,
            stiffness,
            rest,
            damping,
            limits,
            friction_n,
            friction_nm,
            moment_nm,
            pitch_m_per_rad,
            ..
        } = s
        else {
            continue;
        };
        any = true;
        let Some(motion) = kind.motion() else { continue };
        let q = grasp_metric::joint_coordinate(motion, point_m, axis, &displaced_from_start);
        let pos = (body_from_world * Point3::from(*point_m)).coords;
        let axis_b = body_from_world.rotation * axis.into_inner();
        let friction = if *kind == JointKind::Slide { *friction_n } else { *friction_nm };
        let mut joint = Element::new("joint")
            .attr("name", name.clone())
            .attr("type", if *kind == JointKind::Slide { "slide" } else { "hinge" })
            .attr("pos", vec3(&pos))
            .attr("axis", vec3(&axis_b))
            .attr("ref", number(q))
            .attr("stiffness", number(*stiffness))
            .attr("springref", number(*rest))
            .attr("damping", number(*damping))
            .attr("frictionloss", number(friction))
            // MuJoCo's dry friction is a soft constraint: at its default impedance (0.9-0.95) a drawer
            // held by 3.88 N against 4 N of friction crept forward at 0.13 m/s²
            .attr("solreffriction", HARD_SOLREF)
            .attr("solimpfriction", HARD_SOLIMP);
        if let Some([lo, hi]) = limits {
            joint = joint.attr("limited", "true").attr("range", numbers(&[*lo, *hi]));
        }
        body.push(joint);
        if *kind == JointKind::Screw {
            let advance = format!("{name}:advance");
            body.push(
                Element::new("joint")
                    .attr("name", advance.clone())
                    .attr("type", "slide")
                    .attr("pos", vec3(&pos))
                    .attr("axis", vec3(&axis_b)),
            );
            equality.push(
                Element::new("joint")
                    .attr("name", format!("{name}:thread"))
                    .attr("joint1", advance)
                    .attr("joint2", name.clone())
                    .attr("polycoef", numbers(&[0.0, *pitch_m_per_rad, 0.0, 0.0, 0.0]))
                    .attr("solref", HARD_SOLREF)
                    .attr("solimp", HARD_SOLIMP),
            );
        }
        if *kind != JointKind::Slide && *moment_nm != 0.0 {
            let actuator = format!("moment:{name}");
            actuators.push(
                Element::new("motor")
                    .attr("name", actuator.clone())
                    .attr("joint", name.clone())
                    .attr("gear", number(*moment_nm)),
            );
            constant.push(actuator);
        }
    }
    any
}

/// A site on the object and the motor that applies `wrench` (`[f; m]` in the site's frame) through it.
fn wrench_actuator(name: &str, body_from_site: &Isometry3<f64>, wrench: &[f64; 6]) -> (Element, Element) {
    let site = Element::new("site").attr("name", name).attr("size", "0.002").pose(body_from_site);
    let motor = Element::new("motor").attr("name", name).attr("site", name).attr("gear", numbers(wrench));
    (site, motor)
}

/// The object's body: joints, inertia, geoms, the sites of the fingers,
/// loads, environment contacts and the resistance, and their actuators.
fn object_body(
    p: &PoseInputs<'_>,
    stem: &str,
    task: &grasp_sim::TaskScrew,
    g: &mut Geoms,
    equality: &mut Element,
    actuators: &mut Element,
    constant: &mut Vec<String>,
) -> Result<Element, OutputError> {
    let (model, w) = (p.model, &p.pose.world_from_body);
    let mut body = Element::new("body").attr("name", "object").pose(w);
    if !joints(model, w, &mut body, equality, actuators, constant) {
        body.push(Element::new("freejoint").attr("name", "object"));
    }
    let inertia = model.object.inertia();
    let i = inertia.inertia_com_kgm2;
    body.push(
        Element::new("inertial")
            .attr("pos", vec3(&inertia.com_m))
            .attr("mass", number(inertia.mass_kg))
            .attr("fullinertia", numbers(&[i[(0, 0)], i[(1, 1)], i[(2, 2)], i[(0, 1)], i[(0, 2)], i[(1, 2)]])),
    );
    let mut own = Geoms::default();
    geoms_of(&model.object.shape, "object", "object.shape", stem, &mut own)?;
    for geom in own.geoms {
        // the support's coefficient decides (MuJoCo takes the larger of the two)
        body.push(geom.attr("friction", "0 0 0").attr("condim", "1"));
    }
    g.assets.extend(own.assets);
    g.meshes.extend(own.meshes);
    for (wrench, contact) in p.solution.fingers.iter().zip(&p.problem.fingers) {
        let name = format!("finger:{}", wrench.name);
        let (site, motor) = wrench_actuator(&name, &contact.body_from_contact, &wrench.wrench_contact);
        body.push(site);
        actuators.push(motor);
        constant.push(name);
    }
    for l in &model.loads {
        let name = format!("load:{}", l.name);
        let lw = l.in_body(w);
        let wrench = [lw.force_n.x, lw.force_n.y, lw.force_n.z, lw.moment_nm.x, lw.moment_nm.y, lw.moment_nm.z];
        let (site, motor) = wrench_actuator(&name, &Isometry3::identity(), &wrench);
        body.push(site);
        actuators.push(motor);
        constant.push(name);
    }
    for (_, c) in check::tracked(p.problem) {
        body.push(
            Element::new("site")
                .attr("name", format!("env:{}", c.name))
                .attr("size", "0.002")
                .pose(&Isometry3::from_parts(Translation3::from(c.position()), c.body_from_contact.rotation)),
        );
    }
    // the resistance: the unit task wrench (moment about the world origin), reversed, on a site where
    // the world's origin is at the pose, with the world's axes
    let (f, m) = task.unit_wrench();
    let reversed = [-f.x, -f.y, -f.z, -m.x, -m.y, -m.z];
    let (site, motor) = wrench_actuator("resist", &w.inverse(), &reversed);
    body.push(site);
    actuators.push(motor);
    Ok(body)
}

/// The whole model.
fn build(p: &PoseInputs<'_>, stem: &str) -> Result<MjcfModel, OutputError> {
    let (model, w) = (p.model, &p.pose.world_from_body);
    let settings = grasp_sim::SimSettings::default();
    let tolerances = grasp_sim::Tolerances::default();
    let task = check::task_world(p.problem, w)?;
    let mut g = Geoms::default();
    let mut world = Element::new("worldbody");
    world_supports(model, stem, &mut world, &mut g)?;
    let (mut equality, mut actuators) = (Element::new("equality"), Element::new("actuator"));
    let mut constant = Vec::new();
    let body = object_body(p, stem, &task, &mut g, &mut equality, &mut actuators, &mut constant)?;
    world.push(body);

    let (constraint, motion) = check::motion(model, p.problem, &task, w);
    let mut header = p.header.clone();
    let v = p.validation;
    let extra = json!({
        "format": "grasp-harness export-mjcf 1",
        "eta": p.eta,
        "settings": {
            "dt_s": settings.dt_s,
            "horizon_s": v.horizon_s,
            "accel_window_s": settings.accel_window_s.min(v.horizon_s),
            "settle_steps": settings.settle_steps,
            "bracket_delta": v.bracket_delta,
            "bracket_tolerance": v.bracket_tolerance,
            "acceleration_tolerance": v.acceleration_tolerance,
            "slip_tolerance_m": v.slip_tolerance_m,
            "motion_tolerance": tolerances.motion,
        },
        "task": check::task_json(&task, constraint, motion.as_ref()),
        "timed": check::timed_json(p.pose, &task),
        "motion_step": model.segments.get(p.pose.segment).and_then(|g| g.step_along(&p.problem.task)),
        "environment": check::environment_json(model, p.problem, p.solution, w),
        "supports": model.supports.iter().map(|s| s.name().to_string()).collect::<Vec<_>>(),
        "constant_actuators": constant,
        "resistance_actuator": "resist",
    });
    if let (Some(h), Some(e)) = (header.as_object_mut(), extra.as_object()) {
        h.extend(e.clone());
    }
    let gravity = if model.object.weight_neglected { Vector3::zeros() } else { model.gravity_mps2 };
    let mut root = Element::new("mujoco")
        .attr("model", p.title.clone())
        .child(Element::new("compiler").attr("angle", "radian").attr("inertiafromgeom", "false"))
        .child(
            Element::new("option")
                .attr("timestep", number(settings.dt_s))
                .attr("gravity", vec3(&gravity))
                .attr("integrator", "implicitfast")
                .attr("cone", "elliptic"),
        );
    let mut asset = Element::new("asset");
    for a in std::mem::take(&mut g.assets) {
        asset.push(a);
    }
    if !asset.is_empty() {
        root.push(asset);
    }
    root.push(world);
    if !equality.is_empty() {
        root.push(equality);
    }
    root.push(actuators);
    let check_text = serde_json::to_string(&header).map_err(OutputError::json("the check's JSON"))?;
    root.push(Element::new("custom").child(Element::new("text").attr("name", "grasp:check").attr("data", check_text)));
    let mut xml = String::from("<!-- written by harness export-mjcf (docs/mujoco.md) -->\n");
    root.write(0, &mut xml);
    Ok(MjcfModel { xml, meshes: g.meshes })
}
