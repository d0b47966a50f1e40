//! Building a [`SceneModel`] from the file under one assignment of the
//! parameters. Every error is a field path and a message (located by
//! `scenario.rs`); the limits are in [`crate::limits`].
//!
//! One file a part of the scenario, in the order they are built: the
//! object (here), `finger.rs`, `support.rs` (with `contact.rs`, the friction
//! model and force bounds both share), `segments.rs` (`[[motion]]`: the
//! segments and the poses' limits), `task.rs` (with `[contact_modes]`), `load.rs`, `plan.rs`.

mod contact;
mod finger;
mod load;
mod plan;
mod segments;
mod support;
mod task;

use std::collections::{BTreeMap, HashSet};
use std::path::PathBuf;

use nalgebra::Vector3;

use crate::error::{field_err, FieldError};
use crate::file::{ObjectFile, ScenarioFile};
use crate::limits::MAX_LENGTH_M;
use crate::model::{ObjectModel, SceneModel};
use crate::resolve::{show, Resolver};

pub use finger::DEFAULT_FINGERTIP_RADIUS_M;

/// Default contact tolerance, m.
pub const DEFAULT_CONTACT_TOLERANCE_M: f64 = 1e-6;

/// Builds the scene of one parameter assignment.
pub(crate) fn build_model(
    file: &ScenarioFile,
    params: &BTreeMap<String, f64>,
    swept: &BTreeMap<String, f64>,
    asset_dirs: &[PathBuf],
) -> Result<SceneModel, FieldError> {
    let r = Resolver { params, asset_dirs };
    let tol = file.contact_tolerance.unwrap_or(DEFAULT_CONTACT_TOLERANCE_M);
    if !(tol.is_finite() && tol > 0.0 && tol <= MAX_LENGTH_M) {
        return field_err(
            "contact_tolerance",
            format!("must be a number > 0 and at most {MAX_LENGTH_M} (m), got {tol}"),
        );
    }
    let gravity = r.vec3_or(&file.gravity, "gravity", Vector3::new(0.0, 0.0, -9.81))?;
    let object = build_object(&r, &file.object, &gravity)?;

    let mut names = HashSet::new();
    let mut fingers = Vec::new();
    for (i, f) in file.finger.iter().enumerate() {
        let at = format!("finger[{i}]");
        unique(&mut names, &f.name, &at, "finger and support")?;
        fingers.push(finger::build_finger(&r, f, &object, &gravity, tol, &at)?);
    }
    let mut supports = Vec::new();
    for (i, s) in file.support.iter().enumerate() {
        let at = format!("support[{i}]");
        unique(&mut names, &s.name, &at, "finger and support")?;
        supports.push(support::build_support(&r, s, &at)?);
    }

    let segments = segments::build_segments(&r, &file.motion)?;
    segments::check_poses(&segments, &object.world_from_body_start)?;
    // follow = "ik": the joint angles along the motion, each pose warm-started from the previous
    let motion_poses = crate::motion::poses(&segments, &object.world_from_body_start);
    for f in &mut fingers {
        if let Some(m) = &mut f.manipulator {
            m.solve_along(&motion_poses, &f.contact.body_from_contact);
        }
    }
    support::check_keep(&supports, &segments)?;

    let contact_modes = task::contact_modes_of(file.contact_modes.as_ref())?;
    let tasks = task::build_tasks(&r, &file.task, &segments, contact_modes)?;
    let mut loads = Vec::new();
    for (i, l) in file.load.iter().enumerate() {
        let at = format!("load[{i}]");
        unique(&mut names, &l.name, &at, "finger, support and load")?;
        loads.push(load::build_load(&r, l, &at)?);
    }
    let plan = file.plan.as_ref().map(|p| plan::build_plan(&r, p, &file.object.shape, &fingers)).transpose()?;

    Ok(SceneModel {
        params: swept.clone(),
        object,
        fingers,
        supports,
        segments,
        tasks,
        loads,
        gravity_mps2: gravity,
        contact_tolerance_m: tol,
        contact_modes,
        plan,
    })
}

/// `name` (field `at.name`) is new among the `what` names.
fn unique(names: &mut HashSet<String>, name: &str, at: &str, what: &str) -> Result<(), FieldError> {
    if names.insert(name.to_string()) {
        return Ok(());
    }
    field_err(format!("{at}.name"), format!("duplicate name {name:?}; {what} names must be unique"))
}

/// `[object]`: its shape, mass, centre of mass and pose at the start of the motion.
fn build_object(r: &Resolver, o: &ObjectFile, gravity: &Vector3<f64>) -> Result<ObjectModel, FieldError> {
    let shape = crate::shape::build_shape(r, &o.shape, "object.shape")?;
    let mass = r.positive(&o.mass, "object.mass")?;
    let com = r.point_or(&o.center_of_mass, "object.center_of_mass", shape.centroid_m)?;
    let world_from_body_start = r.pose(&o.position, &o.rotation, "object")?;
    let weight = gravity * mass;
    if !(weight.iter().all(|v| v.is_finite()) && com.cross(&weight).iter().all(|v| v.is_finite())) {
        return field_err(
            "object.mass",
            format!("the weight mass * gravity ({} kg) overflows: use smaller numbers", show(mass)),
        );
    }
    Ok(ObjectModel {
        shape,
        mass_kg: mass,
        center_of_mass_m: com,
        weight_neglected: o.weight_neglected,
        world_from_body_start,
    })
}
