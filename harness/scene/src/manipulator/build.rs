//! A manipulator from its `[finger.manipulator]` table: the chain written
//! as revolute `joints` or read from a URDF file ([`super::urdf`]), the
//! joints' angle and torque limits, the grasp's angles checked against them,
//! and a URDF tip checked against the contact.

use grasp_metric::{JointMotion, Manipulator};
use nalgebra::{DVector, Isometry3, Translation3, Vector3};

use super::chain::{configuration, gravity_torque, jacobian, Axis, ChainSpec, Link};
use super::model::{Follow, ManipulatorModel};
use super::urdf::{find_urdf, read_chain};
use crate::error::{field_err, FieldError};
use crate::expr::Num;
use crate::file::{FollowFile, ManipulatorFile};
use crate::resolve::{show, Resolver};

/// The chain written in the scenario: revolute `joints`, `link` i moving with joints `0..=i`.
fn written_chain(r: &Resolver, m: &ManipulatorFile, at: &str) -> Result<ChainSpec, FieldError> {
    let k = m.joints.len();
    if k == 0 {
        return field_err(format!("{at}.joints"), "needs at least one joint (or a `urdf` chain)");
    }
    if m.link.len() > k {
        return field_err(format!("{at}.link"), format!("at most one link per joint ({k}), got {}", m.link.len()));
    }
    let mut home = Vec::with_capacity(k);
    for (i, j) in m.joints.iter().enumerate() {
        home.push(Axis {
            motion: JointMotion::Revolute,
            omega: r.direction(&j.axis, &format!("{at}.joints[{i}].axis"))?,
            point: r.point(&j.point, &format!("{at}.joints[{i}].point"))?,
        });
    }
    let mut links = Vec::with_capacity(m.link.len());
    for (li, link) in m.link.iter().enumerate() {
        links.push(Link {
            mass_kg: r.non_negative(&link.mass, &format!("{at}.link[{li}].mass"))?,
            center_of_mass_home_m: r.point(&link.center_of_mass, &format!("{at}.link[{li}].center_of_mass"))?,
            joint: li,
        });
    }
    Ok(ChainSpec {
        names: (0..k).map(|i| format!("joints[{i}]")).collect(),
        home,
        links,
        limit_source: Vec::new(),
        angle_min: vec![f64::NEG_INFINITY; k],
        angle_max: vec![f64::INFINITY; k],
        torque_min: vec![f64::NEG_INFINITY; k],
        torque_max: vec![f64::INFINITY; k],
        tip_home: None,
    })
}

/// The chain of a URDF file: `urdf`, `base_link`, `tip_link`, placed by
/// `base_position` and `base_rotation`; `joints` and `link` may not be written.
fn urdf_chain(r: &Resolver, m: &ManipulatorFile, file: &str, at: &str) -> Result<ChainSpec, FieldError> {
    if !m.joints.is_empty() {
        return field_err(format!("{at}.joints"), "give `joints` or a `urdf` chain, not both");
    }
    if !m.link.is_empty() {
        return field_err(format!("{at}.link"), "a `urdf` chain takes its links' masses from the file: remove `link`");
    }
    let need = |v: &Option<String>, name: &str| {
        v.clone().ok_or_else(|| FieldError {
            field: format!("{at}.{name}"),
            message: format!(
                "is required with `urdf` (the {} of the chain)",
                if name == "base_link" { "first link" } else { "link that touches" }
            ),
        })
    };
    let base_link = need(&m.base_link, "base_link")?;
    let tip_link = need(&m.tip_link, "tip_link")?;
    let path = find_urdf(r, file).map_err(|message| FieldError { field: format!("{at}.urdf"), message })?;
    let position = r.point_or(&m.base_position, &format!("{at}.base_position"), Vector3::zeros())?;
    let rotation = r.rotation(&m.base_rotation, &format!("{at}.base_rotation"))?;
    let world_from_base = Isometry3::from_parts(Translation3::from(position), rotation);
    read_chain(&path, file, &world_from_base, &base_link, &tip_link, at)
}

/// Builds the manipulator of the finger whose contact frame is
/// `world_from_contact` (at the start of the motion), against the scenario's
/// `gravity`; a URDF chain's tip link must be within `tolerance_m` of the
/// contact at the grasp. The finger index is set by the compiler; `follow =
/// "ik"` needs [`ManipulatorModel::solve_along`] once the motion is known.
pub(crate) fn build_manipulator(
    r: &Resolver,
    m: &ManipulatorFile,
    world_from_contact: &Isometry3<f64>,
    gravity: &Vector3<f64>,
    tolerance_m: f64,
    at: &str,
) -> Result<ManipulatorModel, FieldError> {
    for (name, given) in [
        ("base_link", m.base_link.is_some()),
        ("tip_link", m.tip_link.is_some()),
        ("base_position", m.base_position.is_some()),
        ("base_rotation", m.base_rotation.is_some()),
    ] {
        if given && m.urdf.is_none() {
            return field_err(format!("{at}.{name}"), "is read only with a `urdf` chain");
        }
    }
    let chain = match &m.urdf {
        Some(file) => urdf_chain(r, m, file, at)?,
        None => written_chain(r, m, at)?,
    };
    let k = chain.home.len();
    let from = |q: usize| chain.limit_source.get(q).map_or(String::new(), |s| format!(" ({s})"));
    let list = |v: &Option<Vec<Num>>, name: &str, default: &[f64]| -> Result<DVector<f64>, FieldError> {
        match v {
            None => Ok(DVector::from_column_slice(default)),
            Some(v) if v.len() != k => {
                field_err(format!("{at}.{name}"), format!("must have {k} entries (one per joint), got {}", v.len()))
            }
            Some(v) => Ok(DVector::from_iterator(
                k,
                v.iter()
                    .enumerate()
                    .map(|(i, x)| r.num(x, &format!("{at}.{name}[{i}]")))
                    .collect::<Result<Vec<_>, _>>()?,
            )),
        }
    };
    // joint q's lower limit `lo_name` is at most its upper `hi_name`
    let ordered = |lo: &DVector<f64>, hi: &DVector<f64>, q: usize, lo_name: &str, hi_name: &str| {
        if lo[q] > hi[q] {
            return field_err(
                format!("{at}.{lo_name}[{q}]"),
                format!("exceeds {hi_name}[{q}] ({} > {}){}", lo[q], hi[q], from(q)),
            );
        }
        Ok(())
    };
    let angles = list(&m.angles, "angles", &vec![0.0; k])?;
    let tmin = list(&m.torque_min, "torque_min", &chain.torque_min)?;
    let tmax = list(&m.torque_max, "torque_max", &chain.torque_max)?;
    for q in 0..k {
        ordered(&tmin, &tmax, q, "torque_min", "torque_max")?;
    }
    let amin = list(&m.angle_min, "angle_min", &chain.angle_min)?;
    let amax = list(&m.angle_max, "angle_max", &chain.angle_max)?;
    for q in 0..k {
        ordered(&amin, &amax, q, "angle_min", "angle_max")?;
        if !(amin[q] <= angles[q] && angles[q] <= amax[q]) {
            return field_err(
                format!("{at}.angles[{q}]"),
                format!("{} is outside the joint's limits [{}, {}]{}", angles[q], amin[q], amax[q], from(q)),
            );
        }
    }
    let c = configuration(&chain.home, &angles);
    let last = c.link_frames.last().copied().unwrap_or_else(Isometry3::identity);
    if let Some(tip_home) = chain.tip_home {
        let tip = (last * tip_home).translation.vector;
        let gap = (tip - world_from_contact.translation.vector).norm();
        if gap > tolerance_m || gap.is_nan() {
            return field_err(
                format!("{at}.tip_link"),
                format!(
                    "the tip link's origin is {} m from the contact at the grasp's angles (at [{}, {}, {}], the contact at [{}, {}, {}]; contact_tolerance {} m): place the base (base_position, base_rotation) or set the angles so that the tip touches the contact",
                    show(gap),
                    show(tip.x),
                    show(tip.y),
                    show(tip.z),
                    show(world_from_contact.translation.x),
                    show(world_from_contact.translation.y),
                    show(world_from_contact.translation.z),
                    show(tolerance_m)
                ),
            );
        }
    }
    let jac = jacobian(&c.axes, world_from_contact);
    let g = gravity_torque(&c, &chain.links, gravity);
    Ok(ManipulatorModel {
        follow: match m.follow {
            None | Some(FollowFile::Held) => Follow::Held,
            Some(FollowFile::Ik) => Follow::Ik,
        },
        joint_names: chain.names,
        grasp_angles_rad: angles,
        angle_min_rad: amin,
        angle_max_rad: amax,
        gravity_mps2: *gravity,
        at_grasp: Manipulator {
            finger: 0,
            jacobian: jac,
            gravity_torque_nm: g,
            torque_min_nm: tmin,
            torque_max_nm: tmax,
        },
        home: chain.home,
        links: chain.links,
        home_from_tip: last.inverse() * world_from_contact,
        along: Vec::new(),
    })
}
