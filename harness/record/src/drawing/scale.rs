//! A case's drawing scale: the object's bounds in `{b}` and its size, the
//! force scale (the longest arrow of the case is [`FORCE_ARROW_FRACTION`] of
//! the object's size), and the size of a ground plane's square.

use super::vector::{add, norm, scale};
use crate::model::{Geometry, PoseRecord, SceneRecord, ShapeRecord, TransformRecord};

/// The longest force arrow of a case is this fraction of the object's size.
pub const FORCE_ARROW_FRACTION: f64 = 0.5;
/// Length of the contact-frame axes, as a fraction of the object's size.
pub const FRAME_AXIS_FRACTION: f64 = 0.2;
/// Size used when the object has no extent (no shapes), m.
pub const FALLBACK_SIZE_M: f64 = 0.1;
/// A ground plane is drawn as a square reaching this many object sizes beyond the object.
pub const PLANE_MARGIN_SIZES: f64 = 0.5;

/// An axis-aligned box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// Lower corner.
    pub min: [f64; 3],
    /// Upper corner.
    pub max: [f64; 3],
}

impl Bounds {
    /// The bounds of some points (`None` when there are none).
    #[must_use]
    pub fn of_points(points: impl IntoIterator<Item = [f64; 3]>) -> Option<Bounds> {
        points.into_iter().fold(None, |b: Option<Bounds>, p| {
            Some(match b {
                None => Bounds { min: p, max: p },
                Some(b) => {
                    Bounds { min: [0, 1, 2].map(|i| b.min[i].min(p[i])), max: [0, 1, 2].map(|i| b.max[i].max(p[i])) }
                }
            })
        })
    }

    /// The centre.
    #[must_use]
    pub fn center(&self) -> [f64; 3] {
        scale(add(self.min, self.max), 0.5)
    }

    /// The largest edge, m.
    #[must_use]
    pub fn size(&self) -> f64 {
        (0..3).map(|i| self.max[i] - self.min[i]).fold(0.0, f64::max)
    }

    /// The eight corners.
    #[must_use]
    pub fn corners(&self) -> [[f64; 3]; 8] {
        let (a, b) = (self.min, self.max);
        std::array::from_fn(|k| {
            [
                if k & 1 == 0 { a[0] } else { b[0] },
                if k & 2 == 0 { a[1] } else { b[1] },
                if k & 4 == 0 { a[2] } else { b[2] },
            ]
        })
    }

    /// The bounds of the box's corners mapped by `t`.
    #[must_use]
    pub fn transformed(&self, t: &TransformRecord) -> Bounds {
        Bounds::of_points(self.corners().map(|c| t.transform_point(c))).unwrap_or(*self)
    }

    /// The smallest box holding both.
    #[must_use]
    pub fn union(&self, other: &Bounds) -> Bounds {
        Bounds {
            min: [0, 1, 2].map(|i| self.min[i].min(other.min[i])),
            max: [0, 1, 2].map(|i| self.max[i].max(other.max[i])),
        }
    }
}

/// Points bounding a shape in its owner's frame (a plane has none: it is infinite).
fn shape_points(s: &ShapeRecord) -> Vec<[f64; 3]> {
    let local: Vec<[f64; 3]> = match &s.geometry {
        Geometry::Box { size_m } => {
            let h = scale(*size_m, 0.5);
            Bounds { min: scale(h, -1.0), max: h }.corners().to_vec()
        }
        Geometry::Sphere { radius_m } => {
            let r = *radius_m;
            Bounds { min: [-r; 3], max: [r; 3] }.corners().to_vec()
        }
        Geometry::Cylinder { radius_m, length_m } => {
            let (r, h) = (*radius_m, length_m / 2.0);
            Bounds { min: [-r, -r, -h], max: [r, r, h] }.corners().to_vec()
        }
        Geometry::Capsule { radius_m, length_m } => {
            let (r, h) = (*radius_m, length_m / 2.0 + radius_m);
            Bounds { min: [-r, -r, -h], max: [r, r, h] }.corners().to_vec()
        }
        Geometry::Mesh { vertices_m, .. } => vertices_m.clone(),
        Geometry::Plane => Vec::new(),
    };
    local.into_iter().map(|p| s.owner_from_shape.transform_point(p)).collect()
}

/// The bounds of shapes in their owner's frame (`None` when they have no extent).
#[must_use]
pub fn shapes_bounds(shapes: &[ShapeRecord]) -> Option<Bounds> {
    Bounds::of_points(shapes.iter().flat_map(shape_points))
}

/// How one case is drawn: the object's bounds in `{b}`, its size and the force scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CaseScale {
    /// The object's bounds in `{b}`.
    pub object: Bounds,
    /// The object's size (largest edge of its bounds), m.
    pub size_m: f64,
    /// Length of a force arrow per newton, m/N.
    pub force_m_per_n: f64,
    /// The largest contact force of the case, N.
    pub max_force_n: f64,
}

impl CaseScale {
    /// The scale of a case: the longest force arrow over all its poses is
    /// [`FORCE_ARROW_FRACTION`] of the object's size.
    #[must_use]
    pub fn of(scene: &SceneRecord, poses: &[PoseRecord]) -> CaseScale {
        let object = shapes_bounds(&scene.object.shapes)
            .unwrap_or(Bounds { min: [-FALLBACK_SIZE_M / 2.0; 3], max: [FALLBACK_SIZE_M / 2.0; 3] });
        let size_m = if object.size() > 1e-9 { object.size() } else { FALLBACK_SIZE_M };
        let max_force_n = poses
            .iter()
            .flat_map(|p| p.solution.fingers.iter().chain(&p.solution.environment))
            .map(|w| norm(force_of(&w.wrench_body)))
            .fold(0.0, f64::max);
        let longest = FORCE_ARROW_FRACTION * size_m;
        let force_m_per_n = if max_force_n > 1e-9 { longest / max_force_n } else { longest };
        CaseScale { object, size_m, force_m_per_n, max_force_n }
    }

    /// Length of the contact-frame axes, m.
    #[must_use]
    pub fn frame_axis_m(&self) -> f64 {
        FRAME_AXIS_FRACTION * self.size_m
    }
}

/// The force of a wrench `[f; tau]`.
pub(super) fn force_of(w: &[f64; 6]) -> [f64; 3] {
    [w[0], w[1], w[2]]
}

/// The side of the square drawn for a ground plane of `scene`, m: it reaches
/// [`PLANE_MARGIN_SIZES`] object sizes beyond the object at the start of the motion.
#[must_use]
pub fn plane_size_m(scene: &SceneRecord, world_from_support: &TransformRecord) -> f64 {
    let object = shapes_bounds(&scene.object.shapes);
    let size = object.map_or(FALLBACK_SIZE_M, |b| b.size().max(1e-9));
    let reach = object
        .map(|b| {
            let support_from_world = TransformRecord::from(&world_from_support.to_isometry().inverse());
            let in_support = b.transformed(&scene.object.world_from_body_start).transformed(&support_from_world);
            in_support.corners().iter().map(|c| c[0].abs().max(c[1].abs())).fold(0.0, f64::max)
        })
        .unwrap_or(0.0);
    2.0 * (reach + PLANE_MARGIN_SIZES * size)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_of_a_rotated_box() {
        let s = ShapeRecord {
            kind: "box".into(),
            owner_from_shape: TransformRecord {
                translation_m: [0.1, 0.0, 0.0],
                rotation_xyzw: [0.0, 0.0, std::f64::consts::FRAC_1_SQRT_2, std::f64::consts::FRAC_1_SQRT_2],
            },
            geometry: Geometry::Box { size_m: [0.2, 0.04, 0.02] },
        };
        let b = shapes_bounds(&[s]).unwrap();
        for (got, want) in b.min.iter().zip([0.08, -0.1, -0.01]).chain(b.max.iter().zip([0.12, 0.1, 0.01])) {
            assert!((got - want).abs() < 1e-12, "{b:?}");
        }
        assert!((b.size() - 0.2).abs() < 1e-12);
    }
}
