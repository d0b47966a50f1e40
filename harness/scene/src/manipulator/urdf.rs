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

use super::chain::{Axis, ChainSpec, Link};
use crate::error::{field_err, FieldError};
use crate::limits::MAX_COORDINATE_M;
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

/// A URDF file read: the robot, where its elements are, how the scenario
/// names the file and the field errors inside it belong to.
struct Urdf<'a> {
    robot: urdf_rs::Robot,
    lines: Lines,
    file: &'a str,
    field: String,
}

/// The movable joints of a chain as they are found, base to tip.
struct Joints {
    home: Vec<Option<Axis>>,
    names: Vec<String>,
    limit_source: Vec<String>,
    angle_min: Vec<f64>,
    angle_max: Vec<f64>,
    torque_min: Vec<f64>,
    torque_max: Vec<f64>,
}

/// Each link below the base: its frame at the home pose, world, and the
/// last movable chain joint it moves with (`None`: it hangs from the base).
type Frames<'r> = HashMap<&'r str, (Isometry3<f64>, Option<usize>)>;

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
    let urdf = Urdf::read(path, file, at)?;
    let link_names: HashSet<&str> = urdf.robot.links.iter().map(|l| l.name.as_str()).collect();
    let known = |field: &str, name: &str| -> Result<(), FieldError> {
        if link_names.contains(name) {
            return Ok(());
        }
        let mut all: Vec<&str> = urdf.robot.links.iter().map(|l| l.name.as_str()).collect();
        all.truncate(20);
        field_err(format!("{at}.{field}"), format!("no link {name:?} in {file} (its links: {})", all.join(", ")))
    };
    known("base_link", base_link)?;
    known("tip_link", tip_link)?;
    let parent_joint = urdf.parent_joints(&link_names)?;
    let path_joints = urdf.path_joints(&parent_joint, base_link, tip_link, at)?;
    let chain_index = urdf.movable(&path_joints, base_link, tip_link)?;
    let (frames, joints) = urdf.walk(&chain_index, world_from_base, base_link)?;
    let links = urdf.links(&frames)?;
    Ok(ChainSpec {
        names: joints.names,
        home: joints.home.into_iter().map(|a| a.expect("every chain joint is below the base")).collect(),
        links,
        limit_source: joints.limit_source,
        angle_min: joints.angle_min,
        angle_max: joints.angle_max,
        torque_min: joints.torque_min,
        torque_max: joints.torque_max,
        tip_home: Some(frames[tip_link].0),
    })
}

impl<'a> Urdf<'a> {
    /// Reads and parses the file; the lines and every joint type come from
    /// the XML itself (urdf-rs keeps no positions).
    fn read(path: &Path, file: &'a str, at: &str) -> Result<Self, FieldError> {
        let field = format!("{at}.urdf");
        let text = std::fs::read_to_string(path).map_err(|e| FieldError {
            field: field.clone(),
            message: format!("cannot read URDF {}: {e}", path.display()),
        })?;
        let bad = |message: String| FieldError { field: field.clone(), message };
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
        Ok(Self { robot, lines, file, field })
    }

    /// An error inside the file.
    fn bad(&self, message: String) -> FieldError {
        FieldError { field: self.field.clone(), message }
    }

    /// ` (FILE line N)` of a joint, for messages.
    fn joint_at(&self, name: &str) -> String {
        self.lines.joints.get(name).map_or(String::new(), |l| format!(" ({} line {l})", self.file))
    }

    /// Each link's parent joint: a tree has at most one.
    fn parent_joints(&self, link_names: &HashSet<&str>) -> Result<HashMap<&str, usize>, FieldError> {
        let file = self.file;
        let mut parent_joint: HashMap<&str, usize> = HashMap::new();
        for (i, j) in self.robot.joints.iter().enumerate() {
            for end in [&j.parent.link, &j.child.link] {
                if !link_names.contains(end.as_str()) {
                    return Err(self.bad(format!(
                        "joint {:?}{} names link {end:?}, which {file} does not define",
                        j.name,
                        self.joint_at(&j.name)
                    )));
                }
            }
            if let Some(&other) = parent_joint.get(j.child.link.as_str()) {
                return Err(self.bad(format!(
                    "link {:?} is the child of two joints, {:?} and {:?}{}: a URDF is a tree",
                    j.child.link,
                    self.robot.joints[other].name,
                    j.name,
                    self.joint_at(&j.name)
                )));
            }
            parent_joint.insert(j.child.link.as_str(), i);
        }
        Ok(parent_joint)
    }

    /// The joints on the path from the base down to the tip.
    fn path_joints(
        &self,
        parent_joint: &HashMap<&str, usize>,
        base_link: &str,
        tip_link: &'a str,
        at: &str,
    ) -> Result<Vec<usize>, FieldError> {
        let file = self.file;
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
            if path_joints.len() > self.robot.joints.len() {
                return Err(self.bad(format!("the joints above link {tip_link:?} form a loop: a URDF is a tree")));
            }
            path_joints.push(j);
            link = self.robot.joints[j].parent.link.as_str();
            ancestors.push(link);
        }
        path_joints.reverse();
        Ok(path_joints)
    }

    /// The movable joints of the path, base to tip, and their index in the chain.
    fn movable(
        &self,
        path_joints: &[usize],
        base_link: &str,
        tip_link: &str,
    ) -> Result<HashMap<usize, usize>, FieldError> {
        let mut chain_index: HashMap<usize, usize> = HashMap::new();
        for &j in path_joints {
            let joint = &self.robot.joints[j];
            let movable = match joint.joint_type {
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous | urdf_rs::JointType::Prismatic => true,
                urdf_rs::JointType::Fixed => false,
                ref other => {
                    return Err(self.bad(format!(
                        "joint {:?}{} on the chain from {base_link:?} to {tip_link:?} is {}: a chain takes revolute, continuous, prismatic and fixed joints",
                        joint.name,
                        self.joint_at(&joint.name),
                        format!("{other:?}").to_lowercase()
                    )))
                }
            };
            if movable && joint.mimic.is_some() {
                return Err(self.bad(format!(
                    "joint {:?}{} on the chain mimics another joint: a chain's joints move independently",
                    joint.name,
                    self.joint_at(&joint.name)
                )));
            }
            if movable {
                let n = chain_index.len();
                chain_index.insert(j, n);
            }
        }
        if chain_index.is_empty() {
            return Err(self.bad(format!("the chain from {base_link:?} to {tip_link:?} has no movable joint")));
        }
        Ok(chain_index)
    }

    /// Every link below the base at the home pose (every joint at 0), with
    /// the last movable chain joint it moves with, and the chain's joints.
    fn walk(
        &self,
        chain_index: &HashMap<usize, usize>,
        world_from_base: &Isometry3<f64>,
        base_link: &'a str,
    ) -> Result<(Frames<'_>, Joints), FieldError> {
        let k = chain_index.len();
        let mut children: HashMap<&str, Vec<usize>> = HashMap::new();
        for (i, j) in self.robot.joints.iter().enumerate() {
            children.entry(j.parent.link.as_str()).or_default().push(i);
        }
        let mut frames: Frames<'_> = HashMap::new();
        frames.insert(base_link, (*world_from_base, None));
        let mut joints = Joints {
            home: vec![None; k],
            names: vec![String::new(); k],
            limit_source: vec![String::new(); k],
            angle_min: vec![f64::NEG_INFINITY; k],
            angle_max: vec![f64::INFINITY; k],
            torque_min: vec![f64::NEG_INFINITY; k],
            torque_max: vec![f64::INFINITY; k],
        };
        let mut stack = vec![base_link];
        while let Some(parent) = stack.pop() {
            let (world_from_parent, moves_with) = frames[parent];
            for &j in children.get(parent).map_or(&[][..], Vec::as_slice) {
                let joint = &self.robot.joints[j];
                let world_from_joint = world_from_parent * origin(&joint.origin);
                let far = world_from_joint.translation.vector.amax();
                if !(far <= MAX_COORDINATE_M && world_from_joint.rotation.coords.iter().all(|v| v.is_finite())) {
                    return Err(self.bad(format!(
                        "joint {:?}{}: its frame is {} m from the world origin; at most {MAX_COORDINATE_M} m",
                        joint.name,
                        self.joint_at(&joint.name),
                        show(far)
                    )));
                }
                let child_moves_with = chain_index.get(&j).copied().or(moves_with);
                if let Some(&i) = chain_index.get(&j) {
                    self.chain_joint(joint, &world_from_joint, i, &mut joints)?;
                }
                if frames.contains_key(joint.child.link.as_str()) {
                    return Err(self.bad(format!(
                        "joint {:?}{} closes a loop at link {:?}: a URDF is a tree",
                        joint.name,
                        self.joint_at(&joint.name),
                        joint.child.link
                    )));
                }
                // the child link's frame at coordinate 0 is the joint's frame
                frames.insert(joint.child.link.as_str(), (world_from_joint, child_moves_with));
                stack.push(joint.child.link.as_str());
            }
        }
        Ok((frames, joints))
    }

    /// Joint `i` of the chain: its axis in the home pose, world, its name and limits.
    fn chain_joint(
        &self,
        joint: &urdf_rs::Joint,
        world_from_joint: &Isometry3<f64>,
        i: usize,
        joints: &mut Joints,
    ) -> Result<(), FieldError> {
        let axis_joint = Vector3::from(*joint.axis.xyz);
        let Some(axis_joint) = Unit::try_new(axis_joint, 1e-12).filter(|_| axis_joint.iter().all(|v| v.is_finite()))
        else {
            return Err(self.bad(format!(
                "joint {:?}{}: its axis must be a non-zero direction",
                joint.name,
                self.joint_at(&joint.name)
            )));
        };
        let motion = if joint.joint_type == urdf_rs::JointType::Prismatic {
            JointMotion::Prismatic
        } else {
            JointMotion::Revolute
        };
        joints.home[i] = Some(Axis {
            motion,
            omega: world_from_joint.rotation * axis_joint,
            point: world_from_joint.translation.vector,
        });
        joints.names[i] = joint.name.clone();
        joints.limit_source[i] = format!("URDF joint {:?}{}", joint.name, self.joint_at(&joint.name));
        let l = &joint.limit;
        if joint.joint_type != urdf_rs::JointType::Continuous {
            if l.lower.is_nan() || l.upper.is_nan() || l.lower > l.upper {
                return Err(self.bad(format!(
                    "joint {:?}{}: its limits lower = {} and upper = {} are not an interval",
                    joint.name,
                    self.joint_at(&joint.name),
                    l.lower,
                    l.upper
                )));
            }
            joints.angle_min[i] = l.lower;
            joints.angle_max[i] = l.upper;
        }
        // effort 0 (or no <limit>) gives no torque limit
        if l.effort.is_nan() || l.effort < 0.0 {
            return Err(self.bad(format!(
                "joint {:?}{}: its effort limit {} must be >= 0",
                joint.name,
                self.joint_at(&joint.name),
                l.effort
            )));
        }
        if l.effort > 0.0 {
            joints.torque_min[i] = -l.effort;
            joints.torque_max[i] = l.effort;
        }
        Ok(())
    }

    /// The links that load the chain: those that move with one of its joints, with mass.
    fn links(&self, frames: &Frames<'_>) -> Result<Vec<Link>, FieldError> {
        let file = self.file;
        let mut links = Vec::new();
        for l in &self.robot.links {
            let Some(&(world_from_link, Some(joint))) = frames.get(l.name.as_str()) else { continue };
            let mass = l.inertial.mass.value;
            let at_link = self.lines.links.get(&l.name).map_or(String::new(), |n| format!(" ({file} line {n})"));
            if !(mass.is_finite() && mass >= 0.0) {
                return Err(
                    self.bad(format!("link {:?}{at_link}: its mass {mass} must be a finite number >= 0", l.name))
                );
            }
            let com = (world_from_link * Point3::from(Vector3::from(*l.inertial.origin.xyz))).coords;
            if com.amax() > MAX_COORDINATE_M || com.iter().any(|v| !v.is_finite()) {
                return Err(self.bad(format!(
                    "link {:?}{at_link}: its centre of mass is {} m from the world origin; at most {MAX_COORDINATE_M} m",
                    l.name,
                    show(com.amax())
                )));
            }
            if mass > 0.0 {
                links.push(Link { mass_kg: mass, center_of_mass_home_m: com, joint });
            }
        }
        Ok(links)
    }
}
