//! Shapes of the object, fingertips and static supports, built as parry
//! shapes. Boxes take full edge lengths (`size`), not parry's half-extents;
//! cylinders and capsules take a full `length` and an `axis` (x, y or z,
//! default z); meshes are read from OBJ or STL files.

use std::path::PathBuf;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::math::Vector;
use parry3d_f64::shape::{Capsule, Cylinder, SharedShape};

use crate::convert::{from_parry_vec, to_parry_pose, to_parry_vec, transform_point};
use crate::error::{field_err, FieldError};
use crate::file::{ShapeFile, ShapeKind};
use crate::limits::{MAX_COORDINATE_M, MIN_LENGTH_M};
use crate::mesh::read_mesh;
use crate::resolve::{check_length, show, Resolver};

/// A parry shape placed in its owner's frame.
#[derive(Clone)]
pub struct PlacedShape {
    /// The shape in its own local frame.
    pub shape: SharedShape,
    /// The shape's local frame in the owner's frame.
    pub owner_from_shape: Isometry3<f64>,
    /// The centroid (uniform density) in the owner's frame, m.
    pub centroid_m: Vector3<f64>,
    /// What the file asked for, for the simulation and the logs (e.g. `box`).
    pub kind: &'static str,
    /// The rotational inertia about the centroid per kg of mass (uniform
    /// density), axes of the owner's frame, m²: parry's mass properties of the
    /// shape itself (a compound's parts, not its hull).
    pub inertia_centroid_per_kg_m2: nalgebra::Matrix3<f64>,
}

impl std::fmt::Debug for PlacedShape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlacedShape")
            .field("kind", &self.kind)
            .field("owner_from_shape", &self.owner_from_shape)
            .finish()
    }
}

fn axis_rotation(axis: &Option<String>, path: &str) -> Result<UnitQuaternion<f64>, FieldError> {
    // parry's cylinders and capsules lie along their local y axis.
    match axis.as_deref().unwrap_or("z") {
        "y" => Ok(UnitQuaternion::identity()),
        "z" => Ok(UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2)),
        "x" => Ok(UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -std::f64::consts::FRAC_PI_2)),
        other => field_err(format!("{path}.axis"), format!("must be \"x\", \"y\" or \"z\", got {other:?}")),
    }
}

fn need<'a, T>(v: &'a Option<T>, path: &str, field: &str, kind: &str) -> Result<&'a T, FieldError> {
    v.as_ref()
        .ok_or_else(|| FieldError { field: format!("{path}.{field}"), message: format!("is required for a {kind}") })
}

fn find_asset(r: &Resolver, file: &str, path: &str) -> Result<PathBuf, FieldError> {
    let p = PathBuf::from(file);
    if p.is_absolute() && p.is_file() {
        return Ok(p);
    }
    for dir in r.asset_dirs {
        let c = dir.join(file);
        if c.is_file() {
            return Ok(c);
        }
    }
    let dirs: Vec<String> = r.asset_dirs.iter().map(|d| d.display().to_string()).collect();
    field_err(format!("{path}.file"), format!("asset {file:?} not found (looked in {dirs:?})"))
}

/// The largest edge of the points' axis-aligned bounding box, m.
fn bounding_extent(points: &[Vector3<f64>]) -> f64 {
    let Some(first) = points.first() else { return 0.0 };
    let (lo, hi) = points.iter().fold((*first, *first), |(lo, hi), p| (lo.inf(p), hi.sup(p)));
    (hi - lo).amax()
}

/// Whether the points lie in a plane (or on a line, or at a point), to a
/// relative tolerance of 1e-9 of their extent: no solid convex hull.
fn is_flat(points: &[Vector3<f64>], extent: f64) -> bool {
    let tol = 1e-9 * extent;
    let Some(&a) = points.first() else { return true };
    let Some(&b) = points.iter().max_by(|p, q| (*p - a).norm().total_cmp(&(*q - a).norm())) else { return true };
    let ab = b - a;
    if ab.norm() <= tol {
        return true;
    }
    let off_line = |p: &Vector3<f64>| ab.cross(&(p - a)).norm() / ab.norm();
    let Some(&c) = points.iter().max_by(|p, q| off_line(p).total_cmp(&off_line(q))) else { return true };
    if off_line(&c) <= tol {
        return true;
    }
    let n = ab.cross(&(c - a)).normalize();
    points.iter().all(|p| n.dot(&(p - a)).abs() <= tol)
}

/// Builds a shape from its file description; `path` names the field.
pub(crate) fn build_shape(r: &Resolver, s: &ShapeFile, path: &str) -> Result<PlacedShape, FieldError> {
    let kind = s.kind;
    let name = match kind {
        ShapeKind::Box => "box",
        ShapeKind::Sphere => "sphere",
        ShapeKind::Cylinder => "cylinder",
        ShapeKind::Capsule => "capsule",
        ShapeKind::ConvexMesh => "convex_mesh",
        ShapeKind::TriMesh => "tri_mesh",
        ShapeKind::Compound => "compound",
    };
    check_fields(s, path, name)?;
    let mut placement = Isometry3::from_parts(
        Translation3::from(r.point_or(&s.center, &format!("{path}.center"), Vector3::zeros())?),
        r.rotation(&s.rotation, &format!("{path}.rotation"))?,
    );
    let shape = match kind {
        ShapeKind::Box => {
            let size = r.vec3(need(&s.size, path, "size", name)?, &format!("{path}.size"))?;
            for k in 0..3 {
                let at = format!("{path}.size[{k}]");
                if size[k] <= 0.0 {
                    return field_err(at, format!("must be > 0 (full edge length, m), got {}", size[k]));
                }
                check_length(size[k], &at)?;
            }
            SharedShape::cuboid(size.x / 2.0, size.y / 2.0, size.z / 2.0)
        }
        ShapeKind::Sphere => {
            SharedShape::ball(r.length(need(&s.radius, path, "radius", name)?, &format!("{path}.radius"))?)
        }
        ShapeKind::Cylinder | ShapeKind::Capsule => {
            let radius = r.length(need(&s.radius, path, "radius", name)?, &format!("{path}.radius"))?;
            let length = r.length(need(&s.length, path, "length", name)?, &format!("{path}.length"))?;
            placement.rotation *= axis_rotation(&s.axis, path)?;
            if kind == ShapeKind::Cylinder {
                SharedShape::new(Cylinder::new(length / 2.0, radius))
            } else {
                SharedShape::new(Capsule::new_y(length / 2.0, radius))
            }
        }
        ShapeKind::ConvexMesh | ShapeKind::TriMesh => mesh_shape(r, s, path, name)?,
        ShapeKind::Compound => {
            let parts = need(&s.parts, path, "parts", name)?;
            if parts.is_empty() {
                return field_err(format!("{path}.parts"), "a compound needs at least one part");
            }
            let mut list = Vec::new();
            for (i, p) in parts.iter().enumerate() {
                let pp = format!("{path}.parts[{i}]");
                if p.kind == ShapeKind::Compound || p.kind == ShapeKind::TriMesh {
                    return field_err(
                        format!("{pp}.type"),
                        "compound parts must be convex (box, sphere, cylinder, capsule, convex_mesh)",
                    );
                }
                let placed = build_shape(r, p, &pp)?;
                list.push((to_parry_pose(&placed.owner_from_shape), placed.shape));
            }
            SharedShape::compound(list)
        }
    };
    Ok(placed(shape, placement, name))
}

/// Every field written is one the shape's type reads.
fn check_fields(s: &ShapeFile, path: &str, name: &str) -> Result<(), FieldError> {
    let kind = s.kind;
    let allowed: &[&str] = match kind {
        ShapeKind::Box => &["size"],
        ShapeKind::Sphere => &["radius"],
        ShapeKind::Cylinder | ShapeKind::Capsule => &["radius", "length", "axis"],
        ShapeKind::ConvexMesh | ShapeKind::TriMesh => &["file", "scale"],
        ShapeKind::Compound => &["parts"],
    };
    let present = [
        ("size", s.size.is_some()),
        ("radius", s.radius.is_some()),
        ("length", s.length.is_some()),
        ("axis", s.axis.is_some()),
        ("file", s.file.is_some()),
        ("scale", s.scale.is_some()),
        ("parts", s.parts.is_some()),
    ];
    for (f, p) in present {
        if p && !allowed.contains(&f) {
            return field_err(format!("{path}.{f}"), format!("is not read for a {name} (it reads {allowed:?})"));
        }
    }
    Ok(())
}

/// A convex or triangle mesh read from its `file`, scaled by `scale`.
fn mesh_shape(r: &Resolver, s: &ShapeFile, path: &str, name: &str) -> Result<SharedShape, FieldError> {
    let kind = s.kind;
    let file = need(&s.file, path, "file", name)?;
    let found = find_asset(r, file, path)?;
    let mesh = read_mesh(&found).map_err(|m| FieldError { field: format!("{path}.file"), message: m })?;
    let scale = s.scale.unwrap_or(1.0);
    if !(scale.is_finite() && scale > 0.0) {
        return field_err(format!("{path}.scale"), format!("must be a finite number > 0, got {scale}"));
    }
    let scaled: Vec<Vector3<f64>> = mesh.vertices.iter().map(|v| Vector3::from(*v) * scale).collect();
    let far = scaled.iter().map(|v| v.amax()).fold(0.0, f64::max);
    if far > MAX_COORDINATE_M {
        return field_err(
            format!("{path}.scale"),
            format!("the scaled mesh reaches {} m from its origin; at most {MAX_COORDINATE_M} m", show(far)),
        );
    }
    let extent = bounding_extent(&scaled);
    if extent < MIN_LENGTH_M {
        return field_err(
            format!("{path}.scale"),
            format!("the scaled mesh is {} m across; at least {MIN_LENGTH_M:e} m", show(extent)),
        );
    }
    let pts: Vec<Vector> = scaled.iter().map(to_parry_vec).collect();
    let flat = || FieldError {
        field: format!("{path}.file"),
        message: "the mesh's convex hull is degenerate (flat or fewer than 4 points)".into(),
    };
    if kind == ShapeKind::ConvexMesh {
        if is_flat(&scaled, extent) {
            return Err(flat());
        }
        SharedShape::convex_hull(&pts).ok_or_else(flat)
    } else {
        SharedShape::trimesh(pts, mesh.triangles.clone()).map_err(|e| FieldError {
            field: format!("{path}.file"),
            message: format!("not a valid triangle mesh: {e:?}"),
        })
    }
}

/// A shape at `placement` with its centroid and its inertia per kg about it.
fn placed(shape: SharedShape, placement: Isometry3<f64>, name: &'static str) -> PlacedShape {
    let unit = shape.mass_properties(1.0);
    let local_com = from_parry_vec(unit.local_com);
    let m = unit.reconstruct_inertia_matrix();
    let col = |v: parry3d_f64::math::Vector| from_parry_vec(v);
    let inertia_local = nalgebra::Matrix3::from_columns(&[col(m.x_axis), col(m.y_axis), col(m.z_axis)]);
    let r = placement.rotation.to_rotation_matrix().into_inner();
    let per_kg = if unit.mass() > 0.0 { 1.0 / unit.mass() } else { 0.0 };
    PlacedShape {
        inertia_centroid_per_kg_m2: r * inertia_local * r.transpose() * per_kg,
        centroid_m: transform_point(&placement, &local_com),
        shape,
        owner_from_shape: placement,
        kind: name,
    }
}
