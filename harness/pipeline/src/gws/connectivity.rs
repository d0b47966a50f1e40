//! The boundary's connectivity: the triangles of a 3D boundary (the convex
//! hull of its unit directions), the order of a 2D boundary's polygon.

use super::boundary::BoundaryPoint;

/// Triangles of a 3D boundary: the convex hull of the unit directions
/// (every direction of a Fibonacci sphere is a hull vertex), whose faces map
/// to the boundary points of the same directions.
pub(super) fn triangulate(points: &[BoundaryPoint]) -> Vec<[usize; 3]> {
    use parry3d_f64::math::Vector as PVector;
    let dirs: Vec<PVector> =
        points.iter().map(|p| PVector::new(p.direction[0], p.direction[1], p.direction[2])).collect();
    if dirs.len() < 4 {
        return Vec::new();
    }
    let (verts, faces) = parry3d_f64::transformation::convex_hull(&dirs);
    let index_of = |v: &PVector| {
        dirs.iter().position(|d| (d.x - v.x).abs() < 1e-12 && (d.y - v.y).abs() < 1e-12 && (d.z - v.z).abs() < 1e-12)
    };
    let map: Vec<Option<usize>> = verts.iter().map(index_of).collect();
    faces.iter().filter_map(|f| Some([map[f[0] as usize]?, map[f[1] as usize]?, map[f[2] as usize]?])).collect()
}

/// Points of a 2D boundary in angular order about their centroid.
#[must_use]
pub fn polygon_order(points: &[BoundaryPoint]) -> Vec<usize> {
    let n = points.len().max(1) as f64;
    let cx = points.iter().map(|p| p.coords[0]).sum::<f64>() / n;
    let cy = points.iter().map(|p| p.coords[1]).sum::<f64>() / n;
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| {
        let aa = (points[a].coords[1] - cy).atan2(points[a].coords[0] - cx);
        let bb = (points[b].coords[1] - cy).atan2(points[b].coords[0] - cx);
        aa.total_cmp(&bb)
    });
    order
}
