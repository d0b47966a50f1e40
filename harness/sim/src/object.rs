//! The simulated object: its shape, its mass and the inertia of that shape.
//!
//! The mass is spread uniformly over the shape (parry computes the volume
//! integrals); `com_body` may move the centre of mass, keeping the inertia
//! about the centre of mass of the uniform shape (an approximation, stated).

use nalgebra::{Isometry3, Matrix3, Point3, Vector3};
use rapier3d_f64::geometry::SharedShape;
use serde::Serialize;

use crate::convert::{mat_from_glam, pose_to_glam, vec_from_glam, vec_to_glam};
use crate::error::SimError;
use crate::twist::SpatialTwist;

/// A collision shape, in its own frame `{s}` (placed in `{b}` by
/// [`SimObject::body_from_shape`]). Axes follow parry: cylinders and capsules
/// are along the shape frame's `y`.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SimShape {
    /// A box centred on the origin of `{s}`.
    Box {
        /// Half-extents along x, y, z, m.
        half_extents_m: Vector3<f64>,
    },
    /// A cylinder along `y` of `{s}`, centred on its origin.
    Cylinder {
        /// Half of the height, m.
        half_height_m: f64,
        /// Radius, m.
        radius_m: f64,
    },
    /// A sphere centred on the origin of `{s}`.
    Sphere {
        /// Radius, m.
        radius_m: f64,
    },
    /// A capsule along `y` of `{s}` (segment of length `2 half_height_m`).
    Capsule {
        /// Half of the segment length, m.
        half_height_m: f64,
        /// Radius, m.
        radius_m: f64,
    },
    /// The convex hull of points given in `{s}`.
    ConvexHull {
        /// The points, m.
        points_m: Vec<Vector3<f64>>,
    },
}

impl SimShape {
    /// A box from its full dimensions, m.
    #[must_use]
    pub fn cuboid(size_x_m: f64, size_y_m: f64, size_z_m: f64) -> Self {
        SimShape::Box { half_extents_m: Vector3::new(size_x_m, size_y_m, size_z_m) / 2.0 }
    }

    pub(crate) fn shared_shape(&self) -> Result<SharedShape, SimError> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(SimError::Invalid {
                    field: format!("object.shape.{name}"),
                    message: format!("must be finite and > 0, got {v}"),
                })
            }
        };
        Ok(match self {
            SimShape::Box { half_extents_m: h } => SharedShape::cuboid(
                positive("half_extents_m.x", h.x)?,
                positive("half_extents_m.y", h.y)?,
                positive("half_extents_m.z", h.z)?,
            ),
            SimShape::Cylinder { half_height_m, radius_m } => {
                SharedShape::cylinder(positive("half_height_m", *half_height_m)?, positive("radius_m", *radius_m)?)
            }
            SimShape::Sphere { radius_m } => SharedShape::ball(positive("radius_m", *radius_m)?),
            SimShape::Capsule { half_height_m, radius_m } => {
                SharedShape::capsule_y(positive("half_height_m", *half_height_m)?, positive("radius_m", *radius_m)?)
            }
            SimShape::ConvexHull { points_m } => {
                let pts: Vec<_> = points_m.iter().map(vec_to_glam).collect();
                SharedShape::convex_hull(&pts).ok_or_else(|| SimError::Invalid {
                    field: "object.shape.points_m".into(),
                    message: format!(
                        "the convex hull of {} points is degenerate (need 4 non-coplanar points)",
                        points_m.len()
                    ),
                })?
            }
        })
    }
}

/// The object to simulate, at one pose.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimObject {
    /// Its shape.
    pub shape: SimShape,
    /// Where the shape frame sits in the body frame `{b}`.
    pub body_from_shape: Isometry3<f64>,
    /// Mass, kg (spread uniformly over the shape).
    pub mass_kg: f64,
    /// Centre of mass in `{b}`; `None`: the centroid of the shape.
    pub com_body: Option<Vector3<f64>>,
    /// The pose of `{b}` in the world.
    pub world_from_body: Isometry3<f64>,
    /// Weight neglected (as in the metric): gravity scale 0 for this body.
    pub weight_neglected: bool,
    /// Friction coefficient of the object's collider (combined with each
    /// support's by the support's rule; default 0 with the supports' `Max`
    /// rule gives the support's coefficient).
    pub friction: f64,
    /// The rotational inertia about the centre of mass (axes of `{b}`),
    /// kg·m², when the caller has it (the scene's mass model); `None`: the
    /// shape's own, uniform density.
    pub inertia_com_body: Option<Matrix3<f64>>,
}

impl SimObject {
    /// An object with the shape frame at the origin of `{b}`, the centre of
    /// mass at the centroid, weight acting and friction 0.
    #[must_use]
    pub fn new(shape: SimShape, mass_kg: f64, world_from_body: Isometry3<f64>) -> Self {
        Self {
            shape,
            body_from_shape: Isometry3::identity(),
            mass_kg,
            com_body: None,
            world_from_body,
            weight_neglected: false,
            friction: 0.0,
            inertia_com_body: None,
        }
    }

    /// With this rotational inertia about the centre of mass (axes of `{b}`, kg·m²).
    #[must_use]
    pub fn with_inertia_com_body(mut self, inertia: Matrix3<f64>) -> Self {
        self.inertia_com_body = Some(inertia);
        self
    }

    /// With the shape placed in `{b}`.
    #[must_use]
    pub fn with_body_from_shape(mut self, body_from_shape: Isometry3<f64>) -> Self {
        self.body_from_shape = body_from_shape;
        self
    }

    /// With its weight neglected (gravity off for this body).
    #[must_use]
    pub fn with_weight_neglected(mut self, neglected: bool) -> Self {
        self.weight_neglected = neglected;
        self
    }

    /// With an explicit centre of mass in `{b}`.
    #[must_use]
    pub fn with_com_body(mut self, com_body: Vector3<f64>) -> Self {
        self.com_body = Some(com_body);
        self
    }

    /// At another pose.
    #[must_use]
    pub fn at(mut self, world_from_body: Isometry3<f64>) -> Self {
        self.world_from_body = world_from_body;
        self
    }

    /// The mass model: mass, centre of mass and inertia about it, in `{b}`.
    pub fn mass_model(&self) -> Result<MassModel, SimError> {
        if !(self.mass_kg.is_finite() && self.mass_kg > 0.0) {
            return Err(SimError::Invalid {
                field: "object.mass_kg".into(),
                message: format!("must be finite and > 0, got {}", self.mass_kg),
            });
        }
        let shape = self.shared_shape()?;
        let unit = shape.mass_properties(1.0);
        let unit_mass = unit.mass();
        if !(unit_mass.is_finite() && unit_mass > 0.0) {
            return Err(SimError::Invalid { field: "object.shape".into(), message: "the shape has no volume".into() });
        }
        let scale = self.mass_kg / unit_mass;
        let inertia_shape = mat_from_glam(&unit.reconstruct_inertia_matrix()) * scale;
        let r = self.body_from_shape.rotation.to_rotation_matrix().into_inner();
        let centroid_body = self.body_from_shape * Point3::from(vec_from_glam(unit.local_com));
        Ok(MassModel {
            mass_kg: self.mass_kg,
            com_body: self.com_body.unwrap_or(centroid_body.coords),
            inertia_com_body: self.inertia_com_body.unwrap_or_else(|| r * inertia_shape * r.transpose()),
        })
    }

    pub(crate) fn shared_shape(&self) -> Result<SharedShape, SimError> {
        self.shape.shared_shape()
    }

    pub(crate) fn shape_pose_glam(&self) -> rapier3d_f64::math::Pose {
        pose_to_glam(&self.body_from_shape)
    }
}

/// Mass, centre of mass and rotational inertia about the centre of mass, in `{b}`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MassModel {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Centre of mass in `{b}`, m.
    pub com_body: Vector3<f64>,
    /// Inertia tensor about the centre of mass, axes of `{b}`, kg·m².
    pub inertia_com_body: Matrix3<f64>,
}

impl MassModel {
    /// The kinetic-energy metric of a world-frame twist at the pose
    /// `world_from_body`: `xi^T M xi = m |v_com|^2 + omega^T I omega`
    /// (twice the kinetic energy). For a unit rotation about an axis this is
    /// the moment of inertia about that axis (parallel-axis theorem included).
    #[must_use]
    pub fn effective_inertia(&self, world_from_body: &Isometry3<f64>, twist_world: &SpatialTwist) -> f64 {
        self.kinetic_product(world_from_body, twist_world, twist_world)
    }

    /// The kinetic-energy inner product of two world-frame twists at the pose
    /// `world_from_body`: `a^T M b = m v_com(a) . v_com(b) + omega_a^T I omega_b`.
    #[must_use]
    pub fn kinetic_product(&self, world_from_body: &Isometry3<f64>, a: &SpatialTwist, b: &SpatialTwist) -> f64 {
        let com_world = (world_from_body * Point3::from(self.com_body)).coords;
        let r = world_from_body.rotation.to_rotation_matrix().into_inner();
        let inertia_world = r * self.inertia_com_body * r.transpose();
        self.mass_kg * a.velocity_at(&com_world).dot(&b.velocity_at(&com_world))
            + a.angular.dot(&(inertia_world * b.angular))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Translation3;

    #[test]
    fn box_inertia_about_its_edge_uses_the_parallel_axis_theorem() {
        // 1 kg box 0.3 x 0.2 x 0.1: about the y edge at x = -L/2, z = -H/2, I = m (L^2 + H^2) / 3.
        let obj = SimObject::new(SimShape::cuboid(0.3, 0.2, 0.1), 1.0, Isometry3::identity());
        let mm = obj.mass_model().unwrap();
        assert!((mm.inertia_com_body[(1, 1)] - (0.09 + 0.01) / 12.0).abs() < 1e-12);
        let edge = SpatialTwist::rotation_about(Vector3::y(), Vector3::new(-0.15, 0.0, -0.05));
        assert!((mm.effective_inertia(&Isometry3::identity(), &edge) - 0.1 / 3.0).abs() < 1e-12);
        // door handle: box x in [0, 0.2], about the z axis through the origin
        let handle = SimObject::new(SimShape::cuboid(0.2, 0.04, 0.03), 0.3, Isometry3::identity())
            .with_body_from_shape(Isometry3::from_parts(Translation3::new(0.1, 0.0, 0.0), Default::default()));
        let mm = handle.mass_model().unwrap();
        let hinge = SpatialTwist::rotation_about(-Vector3::z(), Vector3::zeros());
        let expected = 0.3 * (0.04 + 0.0016) / 12.0 + 0.3 * 0.01;
        assert!((mm.effective_inertia(&Isometry3::identity(), &hinge) - expected).abs() < 1e-12);
    }
}
