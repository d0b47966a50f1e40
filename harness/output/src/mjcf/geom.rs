//! A scenario shape as MuJoCo geoms: boxes, spheres, cylinders and capsules
//! as MuJoCo's own primitives (parry's cylinders and capsules lie along `y`,
//! MuJoCo's along `z`), a compound as one geom per part, a convex or
//! triangle mesh as a mesh asset written beside the model as Wavefront OBJ
//! (MuJoCo collides with its convex hull, as the harness's simulation does).

use std::fmt::Write as _;

use grasp_scene::{from_parry_pose, from_parry_vec, PlacedShape};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::shape::Shape;

use super::xml::{numbers, vec3, Element};
use crate::error::OutputError;

/// A mesh file the model refers to: its file name (beside the model) and its text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MeshFile {
    /// The file name, relative to the model's folder.
    pub file_name: String,
    /// The OBJ text.
    pub text: String,
}

/// What a shape becomes: the geoms (with `name`, `type`, size and pose set)
/// and the mesh assets they use.
#[derive(Default)]
pub(crate) struct Geoms {
    pub geoms: Vec<Element>,
    pub assets: Vec<Element>,
    pub meshes: Vec<MeshFile>,
}

/// Parry's `y` axis onto MuJoCo's `z`: a shape frame rotated by -90 deg about `x`.
fn z_to_y() -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -std::f64::consts::FRAC_PI_2),
    )
}

/// The geoms of `placed` in its owner's frame, named `name` (`name_0`, ... for a compound's parts).
/// `field` names the shape in messages (`object.shape`, `support[1].shape`); `mesh_stem` prefixes
/// the mesh files' names.
pub(crate) fn geoms_of(
    placed: &PlacedShape,
    name: &str,
    field: &str,
    mesh_stem: &str,
    out: &mut Geoms,
) -> Result<(), OutputError> {
    let shape = placed.shape.as_ref();
    if let Some(c) = shape.as_compound() {
        for (i, (pose, part)) in c.shapes().iter().enumerate() {
            let owner_from_part = placed.owner_from_shape * from_parry_pose(pose);
            let part_field = format!("{field}.parts[{i}]");
            part_geom(part.as_ref(), &owner_from_part, &format!("{name}_{i}"), &part_field, mesh_stem, out)?;
        }
        return Ok(());
    }
    part_geom(shape, &placed.owner_from_shape, name, field, mesh_stem, out)
}

/// One primitive or mesh geom.
fn part_geom(
    shape: &dyn Shape,
    owner_from_shape: &Isometry3<f64>,
    name: &str,
    field: &str,
    mesh_stem: &str,
    out: &mut Geoms,
) -> Result<(), OutputError> {
    let geom = Element::new("geom").attr("name", name);
    if let Some(c) = shape.as_cuboid() {
        let h = from_parry_vec(c.half_extents);
        out.geoms.push(geom.attr("type", "box").attr("size", vec3(&h)).pose(owner_from_shape));
    } else if let Some(b) = shape.as_ball() {
        out.geoms.push(geom.attr("type", "sphere").attr("size", numbers(&[b.radius])).pose(owner_from_shape));
    } else if let Some(c) = shape.as_cylinder() {
        out.geoms.push(
            geom.attr("type", "cylinder")
                .attr("size", numbers(&[c.radius, c.half_height]))
                .pose(&(owner_from_shape * z_to_y())),
        );
    } else if let Some(c) = shape.as_capsule() {
        let a = owner_from_shape * nalgebra::Point3::from(from_parry_vec(c.segment.a));
        let b = owner_from_shape * nalgebra::Point3::from(from_parry_vec(c.segment.b));
        out.geoms.push(
            geom.attr("type", "capsule")
                .attr("size", numbers(&[c.radius]))
                .attr("fromto", numbers(&[a.x, a.y, a.z, b.x, b.y, b.z])),
        );
    } else {
        let (vertices, triangles) = if let Some(p) = shape.as_convex_polyhedron() {
            let (v, t) = p.to_trimesh();
            (v.into_iter().map(from_parry_vec).collect::<Vec<_>>(), t)
        } else if let Some(t) = shape.as_trimesh() {
            (t.vertices().iter().map(|v| from_parry_vec(*v)).collect(), t.indices().to_vec())
        } else {
            return Err(OutputError::bad(format!(
                "{field}: a shape of kind {:?} has no MJCF form (box, sphere, cylinder, capsule, compound, convex or \
                 triangle mesh)",
                shape.shape_type()
            )));
        };
        check_mesh(&vertices, field)?;
        let file_name = format!("{mesh_stem}.{name}.obj");
        out.assets.push(Element::new("mesh").attr("name", name).attr("file", file_name.clone()));
        out.meshes.push(MeshFile { file_name, text: obj_text(&vertices, &triangles) });
        out.geoms.push(geom.attr("type", "mesh").attr("mesh", name).pose(owner_from_shape));
    }
    Ok(())
}

/// MuJoCo takes a mesh whose convex hull has a volume: at least four points, finite, not all in one plane.
fn check_mesh(vertices: &[Vector3<f64>], field: &str) -> Result<(), OutputError> {
    let bad = |why: String| {
        Err(OutputError::bad(format!(
            "{field}: MuJoCo cannot take this mesh: {why} (it needs at least 4 finite vertices not all in one plane)"
        )))
    };
    if vertices.len() < 4 {
        return bad(format!("{} vertices", vertices.len()));
    }
    if let Some(i) = vertices.iter().position(|v| !v.iter().all(|c| c.is_finite())) {
        return bad(format!("vertex {i} is not finite"));
    }
    // the largest tetrahedron on the first vertex, the farthest from it and the farthest from that line
    let p0 = vertices[0];
    let far = |f: &dyn Fn(&Vector3<f64>) -> f64| vertices.iter().copied().max_by(|a, b| f(a).total_cmp(&f(b)));
    let p1 = far(&|v| (v - p0).norm()).unwrap_or(p0);
    let line = (p1 - p0).try_normalize(1e-15);
    let Some(line) = line else { return bad("every vertex is at one point".into()) };
    let p2 = far(&|v| (v - p0).cross(&line).norm()).unwrap_or(p0);
    let Some(normal) = line.cross(&(p2 - p0)).try_normalize(1e-15) else {
        return bad("every vertex lies on one line".into());
    };
    let size = (p1 - p0).norm();
    let thickness = vertices.iter().map(|v| (v - p0).dot(&normal).abs()).fold(0.0, f64::max);
    if thickness <= 1e-9 * size {
        return bad(format!("every vertex lies in one plane (thickness {thickness:.3e} m over {size:.3e} m)"));
    }
    Ok(())
}

/// Wavefront OBJ text: `v x y z` lines, then `f i j k` (1-based).
fn obj_text(vertices: &[Vector3<f64>], triangles: &[[u32; 3]]) -> String {
    let mut out = String::from("# written by harness export-mjcf (metres, the shape's own frame)\n");
    for v in vertices {
        let _ = writeln!(out, "v {}", vec3(v));
    }
    for t in triangles {
        let _ = writeln!(out, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flat_or_short_mesh_is_refused_and_a_tetrahedron_is_taken() {
        let tet = [Vector3::zeros(), Vector3::x(), Vector3::y(), Vector3::z()];
        assert!(check_mesh(&tet, "object.shape").is_ok());
        let flat = [Vector3::zeros(), Vector3::x(), Vector3::y(), Vector3::new(1.0, 1.0, 0.0)];
        let e = check_mesh(&flat, "object.shape").unwrap_err().to_string();
        assert!(e.contains("object.shape") && e.contains("one plane"), "{e}");
        assert!(check_mesh(&tet[..3], "object.shape").unwrap_err().to_string().contains("3 vertices"));
        assert!(obj_text(&tet, &[[0, 1, 2]]).ends_with("f 1 2 3\n"));
    }
}
