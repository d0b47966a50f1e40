//! Shapes (boxes, spheres, cylinders, capsules, meshes, planes) as Rerun archetypes.

use grasp_record::{Geometry, ShapeRecord};
use rerun::RecordingStream;

use crate::style::{col, f3, put, quat};
use crate::RerunError;

/// Logs shapes as children `path/0`, `path/1`, ... of `path`: static, or at the current time.
/// A plane is drawn as a square of side `plane_m`.
pub(crate) fn log_shapes(
    rec: &RecordingStream,
    static_: bool,
    path: &str,
    shapes: &[ShapeRecord],
    rgba: [u8; 4],
    plane_m: f64,
) -> Result<(), RerunError> {
    let color = col(rgba);
    for (i, s) in shapes.iter().enumerate() {
        let p = format!("{path}/{i}");
        let center = f3(s.owner_from_shape.translation_m);
        let q = quat(&s.owner_from_shape);
        match &s.geometry {
            Geometry::Box { size_m } => put(
                rec,
                static_,
                p,
                &rerun::Boxes3D::from_centers_and_sizes([center], [f3(*size_m)])
                    .with_quaternions([q])
                    .with_colors([color])
                    .with_fill_mode(rerun::FillMode::Solid),
            )?,
            Geometry::Sphere { radius_m } => put(
                rec,
                static_,
                p,
                &rerun::Ellipsoids3D::from_centers_and_radii([center], [*radius_m as f32])
                    .with_colors([color])
                    .with_fill_mode(rerun::FillMode::Solid),
            )?,
            Geometry::Cylinder { radius_m, length_m } => put(
                rec,
                static_,
                p,
                &rerun::Cylinders3D::from_lengths_and_radii([*length_m as f32], [*radius_m as f32])
                    .with_centers([center])
                    .with_quaternions([q])
                    .with_colors([color])
                    .with_fill_mode(rerun::FillMode::Solid),
            )?,
            Geometry::Capsule { radius_m, length_m } => {
                // rerun's capsules start at their origin and extend along +z: start at -length/2
                let start = s.owner_from_shape.transform_point([0.0, 0.0, -length_m / 2.0]);
                put(
                    rec,
                    static_,
                    p,
                    &rerun::Capsules3D::from_lengths_and_radii([*length_m as f32], [*radius_m as f32])
                        .with_translations([f3(start)])
                        .with_quaternions([q])
                        .with_colors([color]),
                )?
            }
            Geometry::Mesh { vertices_m, triangles } => {
                let positions: Vec<[f32; 3]> =
                    vertices_m.iter().map(|v| f3(s.owner_from_shape.transform_point(*v))).collect();
                let normals = vertex_normals(&positions, triangles);
                put(
                    rec,
                    static_,
                    p,
                    &rerun::Mesh3D::new(positions)
                        .with_triangle_indices(triangles.clone())
                        .with_vertex_normals(normals)
                        .with_albedo_factor(rerun::datatypes::Rgba32::from_unmultiplied_rgba(
                            rgba[0], rgba[1], rgba[2], rgba[3],
                        )),
                )?
            }
            Geometry::Plane => put(
                rec,
                static_,
                p,
                // an outline (the view's grid is the floor): a filled square would catch the
                // pointer and cover the view with its tooltip
                &rerun::Boxes3D::from_centers_and_sizes([center], [[plane_m as f32, plane_m as f32, 0.0]])
                    .with_quaternions([q])
                    .with_colors([color])
                    .with_radii([rerun::components::Radius::new_ui_points(1.5)])
                    .with_fill_mode(rerun::FillMode::MajorWireframe),
            )?,
        }
    }
    Ok(())
}

/// Per-vertex normals of a triangle mesh (counter-clockwise seen from outside): the area-weighted
/// mean of the faces' normals around each vertex.
#[must_use]
pub fn vertex_normals(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> Vec<[f32; 3]> {
    let mut n = vec![[0.0f64; 3]; positions.len()];
    let p = |i: u32| positions[i as usize].map(f64::from);
    for t in triangles {
        if t.iter().any(|&i| i as usize >= positions.len()) {
            continue;
        }
        let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
        let (u, v) = ([0, 1, 2].map(|k| b[k] - a[k]), [0, 1, 2].map(|k| c[k] - a[k]));
        let f = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
        for &i in t {
            for k in 0..3 {
                n[i as usize][k] += f[k];
            }
        }
    }
    n.into_iter()
        .map(|v| {
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if l > 0.0 {
                [(v[0] / l) as f32, (v[1] / l) as f32, (v[2] / l) as f32]
            } else {
                [0.0, 0.0, 1.0]
            }
        })
        .collect()
}
