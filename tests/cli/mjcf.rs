//! End-to-end tests of `harness export-mjcf` (docs/mujoco.md): the model of
//! a joint scenario (the door handle's hinge and spring, the drawer's slide
//! with its friction and limits), of a scenario with ground contacts (the
//! pivot) and of a convex mesh, parsed as XML and checked for what it must
//! carry; the bad inputs (an unknown case, a pose out of range, a mesh MuJoCo
//! cannot take) exit 2 naming the option or field, with nothing written.
//! Where a MuJoCo virtual environment exists (scripts/mujoco_compare.py makes
//! one), the models are also loaded by MuJoCo; nothing here needs the network.

use std::path::{Path, PathBuf};
use std::process::Command;

use super::common::{assert_code, root};

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("harness-mjcf-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn export(scenario: &Path, case: &str, pose: usize, xml: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["export-mjcf", scenario.to_str().unwrap(), "--case", case, "--pose", &pose.to_string(), "-o"])
        .arg(xml)
        .current_dir(root())
        .output()
        .unwrap()
}

/// The model's text, exported and checked to exit 0.
fn exported(scenario: &str, case: &str, pose: usize, dir: &Path) -> (String, PathBuf) {
    let xml = dir.join("model.xml");
    assert_code(&export(&root().join(scenario), case, pose, &xml), 0);
    (std::fs::read_to_string(&xml).unwrap(), xml)
}

fn element<'a>(doc: &'a roxmltree::Document<'_>, tag: &str, name: &str) -> roxmltree::Node<'a, 'a> {
    doc.descendants()
        .find(|n| n.has_tag_name(tag) && n.attribute("name") == Some(name))
        .unwrap_or_else(|| panic!("no <{tag} name=\"{name}\">"))
}

fn numbers(node: roxmltree::Node<'_, '_>, attribute: &str) -> Vec<f64> {
    node.attribute(attribute)
        .unwrap_or_else(|| panic!("no {attribute}"))
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect()
}

/// The JSON of `<custom><text name="grasp:check">`.
fn check_json(doc: &roxmltree::Document<'_>) -> serde_json::Value {
    serde_json::from_str(element(doc, "text", "grasp:check").attribute("data").unwrap()).unwrap()
}

/// MuJoCo's loader on the model, where a MuJoCo virtual environment exists: `Some(message)` when it refuses.
fn mujoco_refuses(xml: &Path) -> Option<String> {
    let home = std::env::var_os("HOME")?;
    let python = Path::new(&home).join(".cache/grasp-harness/venv-mujoco/bin/python");
    if !python.exists() {
        return None;
    }
    let o = Command::new(python)
        .args(["-c", "import sys, mujoco; m = mujoco.MjModel.from_xml_path(sys.argv[1]); print(m.nbody)"])
        .arg(xml)
        .output()
        .ok()?;
    (!o.status.success()).then(|| String::from_utf8_lossy(&o.stderr).to_string())
}

#[test]
fn the_door_handle_exports_its_hinge_spring_fingers_and_eta_at_the_pose() {
    let dir = out_dir("door");
    let (text, xml) = exported("scenarios/door_handle.toml", "x_c=0.05/turn", 10, &dir);
    let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
    assert_eq!(doc.root_element().tag_name().name(), "mujoco");
    let option = doc.descendants().find(|n| n.has_tag_name("option")).unwrap();
    assert_eq!(numbers(option, "timestep"), [0.001]);
    assert_eq!(numbers(option, "gravity"), [0.0, 0.0, 0.0], "the handle's weight is neglected");
    let hinge = element(&doc, "joint", "hinge");
    assert_eq!(hinge.attribute("type"), Some("hinge"));
    assert_eq!(numbers(hinge, "axis"), [0.0, 0.0, 1.0]);
    // turned 10 deg about -z: the coordinate about +z is -10 deg
    assert!((numbers(hinge, "ref")[0] + 10f64.to_radians()).abs() < 1e-12);
    assert_eq!(numbers(hinge, "stiffness"), [0.6]);
    let inertial = doc.descendants().find(|n| n.has_tag_name("inertial")).unwrap();
    assert_eq!(numbers(inertial, "mass"), [0.3]);
    // I_zz of the 0.2 x 0.04 x 0.03 box about its centre, 0.3 kg
    assert!((numbers(inertial, "fullinertia")[2] - 0.3 * (0.04 + 0.0016) / 12.0).abs() < 1e-15);
    for name in ["finger:c1", "finger:c2", "resist"] {
        element(&doc, "site", name);
        assert_eq!(numbers(element(&doc, "motor", name), "gear").len(), 6);
    }
    // c1 pushes with fn_max = 20 N along its normal, the task's resistance is a moment about +z
    assert!((numbers(element(&doc, "motor", "finger:c1"), "gear")[2] - 20.0).abs() < 1e-6);
    assert_eq!(numbers(element(&doc, "motor", "resist"), "gear")[5], 1.0);
    let check = check_json(&doc);
    // the closed form of the scenario: eta = 20 (x_c + mu H/2) - k theta
    let eta = 20.0 * (0.05 + 0.2 * 0.02) - 0.6 * 10f64.to_radians();
    assert!((check["eta"].as_f64().unwrap() - eta).abs() < 1e-6, "{}", check["eta"]);
    assert_eq!(check["task"]["constraint"], "hinge");
    assert_eq!(check["task"]["motion_twist_world"][5], -1.0);
    assert_eq!(check["constant_actuators"], serde_json::json!(["finger:c1", "finger:c2"]));
    assert_eq!(check["settings"]["bracket_delta"], 0.02);
    assert_eq!(mujoco_refuses(&xml), None);
}

#[test]
fn the_drawer_exports_its_slide_with_friction_limits_and_a_compound_of_two_boxes() {
    let dir = out_dir("drawer");
    let (text, xml) = exported("scenarios/drawer.toml", "fn_max=10/pull", 10, &dir);
    let doc = roxmltree::Document::parse(&text).unwrap();
    let slide = element(&doc, "joint", "rails");
    assert_eq!(slide.attribute("type"), Some("slide"));
    assert_eq!(numbers(slide, "frictionloss"), [4.0]);
    assert_eq!(numbers(slide, "range"), [0.0, 0.35]);
    assert_eq!(numbers(slide, "damping"), [2.0]);
    assert!((numbers(slide, "ref")[0] - 0.1).abs() < 1e-12, "pose 10 of 30 over 0.3 m");
    assert_eq!(numbers(element(&doc, "geom", "object_0"), "size"), [0.2, 0.15, 0.075]);
    assert_eq!(numbers(element(&doc, "geom", "object_1"), "pos"), [0.23, 0.0, 0.0]);
    assert!(doc.descendants().all(|n| !n.has_tag_name("freejoint")));
    assert_eq!(check_json(&doc)["task"]["constraint"], "slide");
    assert_eq!(mujoco_refuses(&xml), None);
}

#[test]
fn the_pivot_exports_its_ground_plane_and_the_edge_contacts_it_sticks_on() {
    let dir = out_dir("pivot");
    let (text, xml) = exported("scenarios/cuboid_pivot.toml", "x_E=0/lift", 40, &dir);
    let doc = roxmltree::Document::parse(&text).unwrap();
    let plane = element(&doc, "geom", "support:e");
    assert_eq!(plane.attribute("type"), Some("plane"));
    assert_eq!(numbers(plane, "friction")[0], 0.25);
    assert!(doc.descendants().any(|n| n.has_tag_name("freejoint")));
    let option = doc.descendants().find(|n| n.has_tag_name("option")).unwrap();
    assert_eq!(numbers(option, "gravity"), [0.0, 0.0, -9.81]);
    let check = check_json(&doc);
    assert_eq!(check["task"]["constraint"], "sticking_axis");
    let env = check["environment"].as_array().unwrap();
    assert!(env.len() >= 2, "{env:?}");
    let mut total = [0.0; 3];
    for e in env {
        assert_eq!(e["support"], "e");
        element(&doc, "site", e["site"].as_str().unwrap());
        for (k, t) in total.iter_mut().enumerate() {
            *t += e["model_force_world_n"][k].as_f64().unwrap();
        }
    }
    // the ground carries the weight the fingers do not: up, less than m g
    assert!(total[2] > 0.0 && total[2] < 9.81, "{total:?}");
    assert_eq!(mujoco_refuses(&xml), None);
}

/// A copy of the door handle whose object is the mesh `obj` (OBJ text) in a folder of its own.
fn mesh_scenario(name: &str, kind: &str, obj: &str) -> (PathBuf, PathBuf) {
    let dir = out_dir(name);
    let text = std::fs::read_to_string(root().join("scenarios/door_handle.toml")).unwrap();
    let text = &text[..text.find("[plan]").unwrap()];
    let line = text.lines().find(|l| l.starts_with("shape = { type = \"box\"")).unwrap();
    let text = text.replace(line, &format!("shape = {{ type = \"{kind}\", file = \"handle.obj\" }}"));
    std::fs::write(dir.join("handle.toml"), text).unwrap();
    std::fs::write(dir.join("handle.obj"), obj).unwrap();
    (dir.join("handle.toml"), dir)
}

#[test]
fn a_convex_mesh_is_written_beside_the_model_as_obj() {
    let mut obj = String::new();
    for x in [0.0, 0.2] {
        for y in [-0.02, 0.02] {
            for z in [-0.015, 0.015] {
                obj.push_str(&format!("v {x} {y} {z}\n"));
            }
        }
    }
    // the box's 12 triangles (vertex 4 ix + 2 iy + iz + 1)
    for f in
        ["1 2 4", "1 4 3", "5 7 8", "5 8 6", "1 5 6", "1 6 2", "3 4 8", "3 8 7", "1 3 7", "1 7 5", "2 6 8", "2 8 4"]
    {
        obj.push_str(&format!("f {f}\n"));
    }
    let (scenario, dir) = mesh_scenario("mesh", "convex_mesh", &obj);
    let xml = dir.join("out.xml");
    assert_code(&export(&scenario, "x_c=0.05/turn", 3, &xml), 0);
    let text = std::fs::read_to_string(&xml).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let mesh = doc.descendants().find(|n| n.has_tag_name("mesh")).unwrap();
    assert_eq!(mesh.attribute("file"), Some("out.object.obj"));
    assert_eq!(element(&doc, "geom", "object").attribute("mesh"), mesh.attribute("name"));
    let written = std::fs::read_to_string(dir.join("out.object.obj")).unwrap();
    assert_eq!(written.lines().filter(|l| l.starts_with("v ")).count(), 8);
    assert!(written.lines().filter(|l| l.starts_with("f ")).count() >= 12);
    assert_eq!(mujoco_refuses(&xml), None);
}

/// The folder's file names, sorted.
fn files(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().to_string()).collect();
    names.sort();
    names
}

#[test]
fn bad_input_exits_2_naming_the_option_or_field_and_writes_nothing() {
    let dir = out_dir("bad");
    let door = root().join("scenarios/door_handle.toml");
    let xml = dir.join("model.xml");
    let o = export(&door, "x_c=0.07/turn", 3, &xml);
    assert_code(&o, 2);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--case") && err.contains("x_c=0.05/turn"), "{err}");
    let o = export(&door, "x_c=0.05/turn", 61, &xml);
    assert_code(&o, 2);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--pose") && err.contains("61 poses (0 to 60)"), "{err}");
    assert!(files(&dir).is_empty(), "{:?}", files(&dir));
    // a flat plate: its fingers touch its edges, but MuJoCo's convex hull of it has no volume
    let plate = "v 0 -0.02 0\nv 0.2 -0.02 0\nv 0.2 0.02 0\nv 0 0.02 0\nf 1 2 3\nf 1 3 4\n";
    let (scenario, mesh_dir) = mesh_scenario("flat", "tri_mesh", plate);
    let before = files(&mesh_dir);
    let o = export(&scenario, "x_c=0.05/turn", 3, &mesh_dir.join("model.xml"));
    assert_code(&o, 2);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("handle.toml") && err.contains("object.shape") && err.contains("one plane"), "{err}");
    assert_eq!(files(&mesh_dir), before, "nothing written");
    let o = export(&door, "x_c=0.05/turn", 3, &dir.join("model.txt"));
    assert_code(&o, 2);
    assert!(String::from_utf8_lossy(&o.stderr).contains("-o/--out"));
}
