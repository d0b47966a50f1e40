//! The rapier world of one check: the object as a dynamic body, the supports
//! as static colliders and joints, gravity per body.
//!
//! Physics choices, each for a reason:
//! - fixed step (`dt`), single thread (no `parallel` feature): deterministic;
//! - Coulomb friction (one cone per contact point) instead of rapier's default
//!   "simplified" model that solves one cone per group of four points;
//! - contact recycling off, so that contact points are recomputed every step;
//! - joint springs are force-based motors (`MotorModel::ForceBased`), so the
//!   stiffness is N·m/rad (rapier's default model scales it by the inertia);
//! - user forces persist in rapier until reset: they are reset and re-added
//!   at the current pose before every step; the moment of a force is taken
//!   about the centre of mass computed here, not rapier's cached one.

use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};
use rapier3d_f64::dynamics::{
    FrictionModel, GenericJointBuilder, JointAxesMask, JointAxis, MassProperties, MotorModel, RigidBodyBuilder,
    RigidBodyHandle,
};
use rapier3d_f64::geometry::{ColliderBuilder, SharedShape};
use rapier3d_f64::pipeline::PhysicsWorld;

use crate::convert::{pose_from_glam, pose_to_glam, rot_to_glam, vec_from_glam, vec_to_glam};
use crate::error::SimError;
use crate::load::FingerLoad;
use crate::object::{MassModel, SimObject};
use crate::support::Support;
use crate::twist::SpatialTwist;

/// The parameters of the world itself (from the settings of a check or rollout).
pub(crate) struct WorldParams {
    pub dt_s: f64,
    pub gravity_world: Vector3<f64>,
    pub solver_iterations: usize,
    pub linear_damping_per_s: f64,
    pub angular_damping_per_s: f64,
}

pub(crate) struct SimWorld {
    world: PhysicsWorld,
    body: RigidBodyHandle,
    pub mass: MassModel,
    pub gravity_on: bool,
    time_s: f64,
}

/// The rotation taking `+x` to `axis` (the joint frames' principal axis is x).
fn frame_rotation(axis: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(&Vector3::x(), axis)
        .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI))
}

/// Rapier's mass properties of the object, in the frame of its collider
/// (`body_from_shape`). The principal axes are found here with nalgebra:
/// parry's `MassProperties::with_inertia_matrix` (glamx's symmetric
/// eigensolver) mis-assigns them for some diagonal tensors, e.g. a box or
/// cylinder whose largest moment is about `x`, which then turns about `x` as
/// if its moment were a transverse one (1.6-1.7 times too fast). Rapier calls
/// it whenever it adds two non-zero mass properties (a body's additional mass
/// properties and a collider's, even a massless one placed off the body
/// origin), so the whole mass is given to the one collider, whose props
/// rapier only moves into the body frame.
fn mass_properties(mass: &MassModel, body_from_shape: &Isometry3<f64>) -> MassProperties {
    let shape_from_body = body_from_shape.inverse();
    let r = shape_from_body.rotation.to_rotation_matrix().into_inner();
    let inertia_shape = r * mass.inertia_com_body * r.transpose();
    let com_shape = shape_from_body * Point3::from(mass.com_body);
    let eigen = nalgebra::SymmetricEigen::new(inertia_shape);
    let (mut vectors, mut values) = (eigen.eigenvectors, eigen.eigenvalues);
    if vectors.determinant() < 0.0 {
        vectors.swap_columns(1, 2);
        values.swap_rows(1, 2);
    }
    let frame = UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(vectors));
    MassProperties::with_principal_inertia_frame(
        vec_to_glam(&com_shape.coords),
        mass.mass_kg,
        vec_to_glam(&values.map(|e| e.max(0.0))),
        rot_to_glam(&frame),
    )
}

fn unit_axis(axis: &Vector3<f64>, field: String) -> Result<Vector3<f64>, SimError> {
    let n = axis.norm();
    if n.is_finite() && n > 1e-12 {
        Ok(axis / n)
    } else {
        Err(SimError::Invalid { field, message: "must be a finite, non-zero vector".into() })
    }
}

impl SimWorld {
    pub fn build(object: &SimObject, supports: &[Support], params: &WorldParams) -> Result<Self, SimError> {
        let mass = object.mass_model()?;
        let mut world = PhysicsWorld::new();
        world.gravity = vec_to_glam(&params.gravity_world);
        let ip = &mut world.integration_parameters;
        ip.dt = params.dt_s;
        ip.num_solver_iterations = params.solver_iterations;
        ip.friction_model = FrictionModel::Coulomb;
        ip.contact_recycling = false;

        let world_from_body = object.world_from_body;
        let gravity_on = !object.weight_neglected;
        // the mass lives in the collider, in the collider's frame: rapier then moves it into the body
        // frame without re-diagonalising the inertia (see `mass_properties`)
        let mprops = mass_properties(&mass, &object.body_from_shape);
        let body = RigidBodyBuilder::dynamic()
            .pose(pose_to_glam(&world_from_body))
            .gravity_scale(if gravity_on { 1.0 } else { 0.0 })
            .linear_damping(params.linear_damping_per_s)
            .angular_damping(params.angular_damping_per_s)
            .can_sleep(false)
            .build();
        let collider = ColliderBuilder::new(object.shared_shape()?)
            .position(object.shape_pose_glam())
            .mass_properties(mprops)
            .friction(object.friction)
            .friction_combine_rule(rapier3d_f64::dynamics::CoefficientCombineRule::Average)
            .restitution(0.0)
            .build();
        let (body, _) = world.insert(body, collider);

        let mut anchor = None;
        for (i, support) in supports.iter().enumerate() {
            let mut anchor_body = || *anchor.get_or_insert_with(|| world.insert_body(RigidBodyBuilder::fixed()));
            let friction_ok = |mu: f64| {
                if mu.is_finite() && mu >= 0.0 {
                    Ok(mu)
                } else {
                    Err(SimError::Invalid {
                        field: format!("supports[{i}].friction"),
                        message: format!("must be finite and >= 0, got {mu}"),
                    })
                }
            };
            match support {
                Support::Ground { point_m, normal, friction, combine_rule } => {
                    let n = unit_axis(normal, format!("supports[{i}].normal"))?;
                    let collider = ColliderBuilder::new(SharedShape::halfspace(vec_to_glam(&n)))
                        .position(pose_to_glam(&Isometry3::from_parts(
                            Translation3::from(*point_m),
                            UnitQuaternion::identity(),
                        )))
                        .friction(friction_ok(*friction)?)
                        .friction_combine_rule(combine_rule.to_rapier())
                        .restitution(0.0);
                    let parent = anchor_body();
                    world.insert_collider(collider, Some(parent));
                }
                Support::StaticShape { shape, world_from_shape, friction, combine_rule } => {
                    let collider = ColliderBuilder::new(shape.shared_shape()?)
                        .position(pose_to_glam(world_from_shape))
                        .friction(friction_ok(*friction)?)
                        .friction_combine_rule(combine_rule.to_rapier())
                        .restitution(0.0);
                    let parent = anchor_body();
                    world.insert_collider(collider, Some(parent));
                }
                Support::Hinge {
                    anchor_m,
                    axis,
                    angle_rad,
                    rest_angle_rad,
                    stiffness_nm_per_rad,
                    damping_nms_per_rad,
                    limits_rad,
                } => {
                    let a = unit_axis(axis, format!("supports[{i}].axis"))?;
                    let world_from_frame1 = Isometry3::from_parts(Translation3::from(*anchor_m), frame_rotation(&a));
                    // frame 2 is frame 1 turned by the current angle: rapier then reads the coordinate as `angle_rad`.
                    let turn = Isometry3::rotation_wrt_point(
                        UnitQuaternion::from_axis_angle(&Unit::new_unchecked(a), *angle_rad),
                        Point3::from(*anchor_m),
                    );
                    let body_from_frame2 = world_from_body.inverse() * turn * world_from_frame1;
                    let mut joint = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                        .local_frame1(pose_to_glam(&world_from_frame1))
                        .local_frame2(pose_to_glam(&body_from_frame2));
                    if *stiffness_nm_per_rad != 0.0 || *damping_nms_per_rad != 0.0 {
                        joint = joint.motor_model(JointAxis::AngX, MotorModel::ForceBased).motor_position(
                            JointAxis::AngX,
                            *rest_angle_rad,
                            *stiffness_nm_per_rad,
                            *damping_nms_per_rad,
                        );
                    }
                    if let Some(l) = limits_rad {
                        joint = joint.limits(JointAxis::AngX, *l);
                    }
                    let parent = anchor_body();
                    world.insert_impulse_joint(parent, body, joint.build());
                }
                Support::Slide {
                    anchor_m,
                    axis,
                    position_m,
                    rest_position_m,
                    stiffness_n_per_m,
                    damping_ns_per_m,
                    limits_m,
                    ..
                } => {
                    let a = unit_axis(axis, format!("supports[{i}].axis"))?;
                    let world_from_frame1 = Isometry3::from_parts(Translation3::from(*anchor_m), frame_rotation(&a));
                    let shift = Isometry3::from_parts(Translation3::from(a * *position_m), UnitQuaternion::identity());
                    let body_from_frame2 = world_from_body.inverse() * shift * world_from_frame1;
                    let mut joint = GenericJointBuilder::new(JointAxesMask::LOCKED_PRISMATIC_AXES)
                        .local_frame1(pose_to_glam(&world_from_frame1))
                        .local_frame2(pose_to_glam(&body_from_frame2));
                    if *stiffness_n_per_m != 0.0 || *damping_ns_per_m != 0.0 {
                        joint = joint.motor_model(JointAxis::LinX, MotorModel::ForceBased).motor_position(
                            JointAxis::LinX,
                            *rest_position_m,
                            *stiffness_n_per_m,
                            *damping_ns_per_m,
                        );
                    }
                    if let Some(l) = limits_m {
                        joint = joint.limits(JointAxis::LinX, *l);
                    }
                    let parent = anchor_body();
                    world.insert_impulse_joint(parent, body, joint.build());
                }
                Support::Weld => {
                    let joint = GenericJointBuilder::new(JointAxesMask::LOCKED_FIXED_AXES)
                        .local_frame1(pose_to_glam(&world_from_body))
                        .local_frame2(pose_to_glam(&Isometry3::identity()));
                    let parent = anchor_body();
                    world.insert_impulse_joint(parent, body, joint.build());
                }
            }
        }
        Ok(Self { world, body, mass, gravity_on, time_s: 0.0 })
    }

    /// The object's pose.
    pub fn pose(&self) -> Isometry3<f64> {
        pose_from_glam(self.world.bodies[self.body].position())
    }

    /// The object's centre of mass (world).
    pub fn com_world(&self, pose: &Isometry3<f64>) -> Vector3<f64> {
        (pose * Point3::from(self.mass.com_body)).coords
    }

    /// The object's twist in the world frame (velocity of the world origin, angular velocity).
    pub fn twist(&self) -> SpatialTwist {
        let rb = &self.world.bodies[self.body];
        let v_com = vec_from_glam(rb.linvel());
        let w = vec_from_glam(rb.angvel());
        let c = self.com_world(&self.pose());
        SpatialTwist { linear: v_com - w.cross(&c), angular: w }
    }

    /// Replaces the applied loads by `loads` at the current pose; returns the
    /// total finger force applied (world).
    pub fn apply(&mut self, loads: &[FingerLoad]) -> Vector3<f64> {
        let pose = self.pose();
        let c = self.com_world(&pose);
        let (mut force, mut torque) = (Vector3::zeros(), Vector3::zeros());
        for load in loads {
            let (p, f, m) = load.world(&pose);
            force += f;
            torque += (p - c).cross(&f) + m;
        }
        let rb = &mut self.world.bodies[self.body];
        rb.reset_forces(false);
        rb.reset_torques(false);
        rb.add_force(vec_to_glam(&force), true);
        rb.add_torque(vec_to_glam(&torque), true);
        force
    }

    pub fn step(&mut self) -> Result<(), SimError> {
        self.world.step();
        self.time_s += self.world.integration_parameters.dt;
        let pose = self.pose();
        let finite = pose.translation.vector.iter().chain(pose.rotation.coords.iter()).all(|v| v.is_finite());
        let tw = self.twist();
        if !finite || !tw.linear.iter().chain(tw.angular.iter()).all(|v| v.is_finite()) {
            return Err(SimError::Diverged {
                time_s: self.time_s,
                message: "the object's pose or velocity is not finite".into(),
            });
        }
        Ok(())
    }
}
