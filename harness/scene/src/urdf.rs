//! URDF chains for manipulators: the joints on the path from `base_link` to
//! `tip_link` of a URDF file (parsed by `urdf-rs`; `roxmltree` only finds the
//! lines that messages name) as screw axes in the home pose (every joint at
//! 0), world frame, with the base link placed by the scenario.
//!
//! URDF kinematics: a joint's frame is its parent link's frame times its
//! `<origin xyz rpy>` (`rpy` fixed-axis roll about x, pitch about y, yaw about
//! z: `R = Rz(yaw) Ry(pitch) Rx(roll)`); the child link's frame is the joint's
//! frame moved by the joint's coordinate about (revolute, continuous) or along
//! (prismatic) the joint's `<axis xyz>`, expressed in the joint frame
//! (default `1 0 0`). Fixed joints fold into the frames. Every link that hangs
//! from the chain loads it: a link moves with the chain's movable joints
//! between the base and the chain link it hangs from (links on side branches
//! count with their own joints at 0); links that hang from the base link, or
//! are not below it, load no joint of the chain.

use std::collections::{HashMap, HashSet};
use std::ffi::OsStr;
use std::path::{Component, Path, PathBuf};

use grasp_metric::JointMotion;
use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::error::{field_err, FieldError};
use crate::limits::MAX_COORDINATE_M;
use crate::manipulator::{Axis, ChainSpec, Link};
use crate::resolve::{show, Resolver};

/// The joint types a URDF file may name.
const URDF_JOINT_TYPES: [&str; 7] = ["revolute", "continuous", "prismatic", "fixed", "floating", "planar", "spherical"];

/// Finds the URDF file `file` names: a relative path that stays inside the
/// scenario's folder (looked up next to the scenario, in `../assets/` and in
/// `assets/`, like meshes), or that leads into the `assets` folder beside it
/// (`../assets/...`). Absolute paths and any other `..` are refused, so a
/// scenario reads no file outside its tree and the assets.
pub(crate) fn find_urdf(r: &Resolver, file: &str) -> Result<PathBuf, String> {
    let p = Path::new(file);
    if file.trim().is_empty() {
        return Err("must name a URDF file".into());
    }
    if p.components().any(|c| matches!(c, Component::Prefix(_) | Component::RootDir)) {
        return Err(format!(
            "{file:?} is an absolute path: give a path relative to the scenario file (next to it, in ../assets/ or in assets/)"
        ));
    }
    let mut parts: Vec<&OsStr> = Vec::new();
    let mut up = 0usize;
    for c in p.components() {
        match c {
            Component::Normal(x) => parts.push(x),
            Component::ParentDir => up += usize::from(parts.pop().is_none()),
            _ => {}
        }
    }
    let into_assets = up == 1 && parts.first().is_some_and(|x| *x == "assets");
    if up > 0 && !into_assets {
        return Err(format!(
            "{file:?} leaves the scenario's folder: `..` may only lead into the assets folder beside it (../assets/...)"
        ));
    }
    let rel: PathBuf = parts.iter().collect();
    let candidates: Vec<PathBuf> = if into_assets {
        r.asset_dirs.first().map(|d| d.join("..").join(&rel)).into_iter().collect()
    } else {
        r.asset_dirs.iter().map(|d| d.join(&rel)).collect()
    };
    if let Some(found) = candidates.iter().find(|c| c.is_file()) {
        return Ok(found.clone());
    }
    let looked: Vec<String> = candidates.iter().map(|c| c.display().to_string()).collect();
    Err(format!("URDF file {file:?} not found (looked for {looked:?})"))
}

/// `<origin xyz rpy>` as a transform.
fn origin(pose: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = *pose.xyz;
    let [roll, pitch, yaw] = *pose.rpy;
    Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::from_euler_angles(roll, pitch, yaw))
}

/// Where each `<joint>` and `<link>` element starts in the file (1-based lines), by name.
struct Lines {
    joints: HashMap<String, usize>,
    links: HashMap<String, usize>,
}

/// Reads the chain from `base_link` to `tip_link` of the URDF file at `path`
/// (`file` as the scenario wrote it), with the base link's frame at
/// `world_from_base`. Errors name the scenario's field under `at` (`urdf`,
/// `base_link`, `tip_link`) and, for what is wrong inside the file, the
/// URDF's line.
pub(crate) fn read_chain(
    path: &Path,
    file: &str,
    world_from_base: &Isometry3<f64>,
    base_link: &str,
    tip_link: &str,
    at: &str,
) -> Result<ChainSpec, FieldError> {
    let urdf_field = format!("{at}.urdf");
    let text = std::fs::read_to_string(path).map_err(|e| FieldError {
        field: urdf_field.clone(),
        message: format!("cannot read URDF {}: {e}", path.display()),
    })?;
    let bad = |message: String| FieldError { field: urdf_field.clone(), message };
    // the lines, and every joint type, from the XML itself (urdf-rs keeps no positions)
    let doc = roxmltree::Document::parse(&text).map_err(|e| bad(format!("URDF {file}: not valid XML: {e}")))?;
    let robot = doc.root_element();
    if !robot.has_tag_name("robot") {
        return Err(bad(format!("URDF {file}: the root element is <{}>, not <robot>", robot.tag_name().name())));
    }
    let line = |n: roxmltree::Node| doc.text_pos_at(n.range().start).row as usize;
    let mut lines = Lines { joints: HashMap::new(), links: HashMap::new() };
    for n in robot.children().filter(roxmltree::Node::is_element) {
        let name = n.attribute("name").unwrap_or("").to_string();
        if n.has_tag_name("joint") {
            let kind = n.attribute("type").unwrap_or("");
            if !URDF_JOINT_TYPES.contains(&kind) {
                return Err(bad(format!(
                    "{file} line {}: joint {name:?} has type {kind:?}; URDF joint types are {}",
                    line(n),
                    URDF_JOINT_TYPES.join(", ")
                )));
            }
            lines.joints.insert(name, line(n));
        } else if n.has_tag_name("link") {
            lines.links.insert(name, line(n));
        }
    }
    let robot = urdf_rs::read_from_string(&text).map_err(|e| bad(format!("URDF {file}: {e}")))?;
    let joint_at = |name: &str| lines.joints.get(name).map_or(String::new(), |l| format!(" ({file} line {l})"));

    let link_names: HashSet<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
    let known = |field: &str, name: &str| -> Result<(), FieldError> {
        if link_names.contains(name) {
            return Ok(());
        }
        let mut all: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
        all.truncate(20);
        field_err(format!("{at}.{field}"), format!("no link {name:?} in {file} (its links: {})", all.join(", ")))
    };
    known("base_link", base_link)?;
    known("tip_link", tip_link)?;
    // each link's parent joint: a tree has at most one
    let mut parent_joint: HashMap<&str, usize> = HashMap::new();
    for (i, j) in robot.joints.iter().enumerate() {
        for end in [&j.parent.link, &j.child.link] {
            if !link_names.contains(end.as_str()) {
                return Err(bad(format!(
                    "joint {:?}{} names link {end:?}, which {file} does not define",
                    j.name,
                    joint_at(&j.name)
                )));
            }
        }
        if let Some(&other) = parent_joint.get(j.child.link.as_str()) {
            return Err(bad(format!(
                "link {:?} is the child of two joints, {:?} and {:?}{}: a URDF is a tree",
                j.child.link,
                robot.joints[other].name,
                j.name,
                joint_at(&j.name)
            )));
        }
        parent_joint.insert(j.child.link.as_str(), i);
    }
    // the path from the tip up to the base
    let mut path_joints = Vec::new();
    let mut ancestors = vec![tip_link];
    let mut link = tip_link;
    while link != base_link {
        let Some(&j) = parent_joint.get(link) else {
            return field_err(
                format!("{at}.tip_link"),
                format!(
                    "link {tip_link:?} does not hang from base_link {base_link:?} in {file}: the links from it up to the root are {}",
                    ancestors.join(" <- ")
                ),
            );
        };
        if path_joints.len() > robot.joints.len() {
            return Err(bad(format!("the joints above link {tip_link:?} form a loop: a URDF is a tree")));
        }
        path_joints.push(j);
        link = robot.joints[j].parent.link.as_str();
        ancestors.push(link);
    }
    path_joints.reverse();
    // the movable joints of the chain, base to tip, and their index
    let mut chain_index: HashMap<usize, usize> = HashMap::new();
    for &j in &path_joints {
        let joint = &robot.joints[j];
        let movable = match joint.joint_type {
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous | urdf_rs::JointType::Prismatic => true,
            urdf_rs::JointType::Fixed => false,
            ref other => {
                return Err(bad(format!(
                    "joint {:?}{} on the chain from {base_link:?} to {tip_link:?} is {}: a chain takes revolute, continuous, prismatic and fixed joints",
                    joint.name,
                    joint_at(&joint.name),
                    format!("{other:?}").to_lowercase()
                )))
            }
        };
        if movable && joint.mimic.is_some() {
            return Err(bad(format!(
                "joint {:?}{} on the chain mimics another joint: a chain's joints move independently",
                joint.name,
                joint_at(&joint.name)
            )));
        }
        if movable {
            let n = chain_index.len();
            chain_index.insert(j, n);
        }
    }
    let k = chain_index.len();
    if k == 0 {
        return Err(bad(format!("the chain from {base_link:?} to {tip_link:?} has no movable joint")));
    }
    // every link below the base at the home pose (every joint at 0), with the
    // last movable chain joint it moves with
    let mut children: HashMap<&str, Vec<usize>> = HashMap::new();
    for (i, j) in robot.joints.iter().enumerate() {
        children.entry(j.parent.link.as_str()).or_default().push(i);
    }
    let mut frames: HashMap<&str, (Isometry3<f64>, Option<usize>)> = HashMap::new();
    frames.insert(base_link, (*world_from_base, None));
    let mut home = vec![None; k];
    let mut names = vec![String::new(); k];
    let mut limit_source = vec![String::new(); k];
    let (mut angle_min, mut angle_max) = (vec![f64::NEG_INFINITY; k], vec![f64::INFINITY; k]);
    let (mut torque_min, mut torque_max) = (vec![f64::NEG_INFINITY; k], vec![f64::INFINITY; k]);
    let mut stack = vec![base_link];
    while let Some(parent) = stack.pop() {
        let (world_from_parent, moves_with) = frames[parent];
        for &j in children.get(parent).map_or(&[][..], Vec::as_slice) {
            let joint = &robot.joints[j];
            let world_from_joint = world_from_parent * origin(&joint.origin);
            let far = world_from_joint.translation.vector.amax();
            if !(far <= MAX_COORDINATE_M && world_from_joint.rotation.coords.iter().all(|v| v.is_finite())) {
                return Err(bad(format!(
                    "joint {:?}{}: its frame is {} m from the world origin; at most {MAX_COORDINATE_M} m",
                    joint.name,
                    joint_at(&joint.name),
                    show(far)
                )));
            }
            let child_moves_with = chain_index.get(&j).copied().or(moves_with);
            if let Some(&i) = chain_index.get(&j) {
                let axis_joint = Vector3::from(*joint.axis.xyz);
                let Some(axis_joint) =
                    Unit::try_new(axis_joint, 1e-12).filter(|_| axis_joint.iter().all(|v| v.is_finite()))
                else {
                    return Err(bad(format!(
                        "joint {:?}{}: its axis must be a non-zero direction",
                        joint.name,
                        joint_at(&joint.name)
                    )));
                };
                let motion = if joint.joint_type == urdf_rs::JointType::Prismatic {
                    JointMotion::Prismatic
                } else {
                    JointMotion::Revolute
                };
                home[i] = Some(Axis {
                    motion,
                    omega: world_from_joint.rotation * axis_joint,
                    point: world_from_joint.translation.vector,
                });
                names[i] = joint.name.clone();
                limit_source[i] = format!("URDF joint {:?}{}", joint.name, joint_at(&joint.name));
                let l = &joint.limit;
                if joint.joint_type != urdf_rs::JointType::Continuous {
                    if l.lower.is_nan() || l.upper.is_nan() || l.lower > l.upper {
                        return Err(bad(format!(
                            "joint {:?}{}: its limits lower = {} and upper = {} are not an interval",
                            joint.name,
                            joint_at(&joint.name),
                            l.lower,
                            l.upper
                        )));
                    }
                    angle_min[i] = l.lower;
                    angle_max[i] = l.upper;
                }
                // effort 0 (or no <limit>) gives no torque limit
                if l.effort.is_nan() || l.effort < 0.0 {
                    return Err(bad(format!(
                        "joint {:?}{}: its effort limit {} must be >= 0",
                        joint.name,
                        joint_at(&joint.name),
                        l.effort
                    )));
                }
                if l.effort > 0.0 {
                    torque_min[i] = -l.effort;
                    torque_max[i] = l.effort;
                }
            }
            if frames.contains_key(joint.child.link.as_str()) {
                return Err(bad(format!(
                    "joint {:?}{} closes a loop at link {:?}: a URDF is a tree",
                    joint.name,
                    joint_at(&joint.name),
                    joint.child.link
                )));
            }
            // the child link's frame at coordinate 0 is the joint's frame
            frames.insert(joint.child.link.as_str(), (world_from_joint, child_moves_with));
            stack.push(joint.child.link.as_str());
        }
    }
    let mut links = Vec::new();
    for l in &robot.links {
        let Some(&(world_from_link, Some(joint))) = frames.get(l.name.as_str()) else { continue };
        let mass = l.inertial.mass.value;
        let at_link = lines.links.get(&l.name).map_or(String::new(), |n| format!(" ({file} line {n})"));
        if !(mass.is_finite() && mass >= 0.0) {
            return Err(bad(format!("link {:?}{at_link}: its mass {mass} must be a finite number >= 0", l.name)));
        }
        let com = (world_from_link * Point3::from(Vector3::from(*l.inertial.origin.xyz))).coords;
        if com.amax() > MAX_COORDINATE_M || com.iter().any(|v| !v.is_finite()) {
            return Err(bad(format!(
                "link {:?}{at_link}: its centre of mass is {} m from the world origin; at most {MAX_COORDINATE_M} m",
                l.name,
                show(com.amax())
            )));
        }
        if mass > 0.0 {
            links.push(Link { mass_kg: mass, center_of_mass_home_m: com, joint });
        }
    }
    Ok(ChainSpec {
        names,
        home: home.into_iter().map(|a| a.expect("every chain joint is below the base")).collect(),
        links,
        limit_source,
        angle_min,
        angle_max,
        torque_min,
        torque_max,
        tip_home: Some(frames[tip_link].0),
    })
}
