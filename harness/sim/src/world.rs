//! The rapier world of one check: the object as a dynamic body, the supports
//! as static colliders and joints, gravity per body.
//!
//! Physics choices, each for a reason:
//! - fixed step (`dt`), single thread (no `parallel` feature): deterministic;
//! - rapier's simplified friction model (one friction cone and one twist per
//!   manifold of up to four points): its per-point Coulomb model leaves
//!   internal tangential components between the points of a sliding patch
//!   (a box sliding on its four corners got 0.468 m g of friction with
//!   mu = 0.5), the simplified one gives `mu f_n` exactly (tested below);
//! - contact recycling off, so that contact points are recomputed every step;
//! - stiffer contacts with static supports (`STATIC_CONTACT_HZ`) than rapier's
//!   default, and a 2 mm contact prediction distance (`PREDICTION_M`);
//! - joint springs are force-based motors (`MotorModel::ForceBased`), so the
//!   stiffness is N·m/rad (rapier's default model scales it by the inertia);
//! - a joint's dry friction is a velocity motor at rate zero whose force is
//!   clamped to the friction (a second joint between the same frames);
//! - user forces persist in rapier until reset: they are reset and re-added
//!   at the current pose before every step; the moment of a force is taken
//!   about the centre of mass computed here, not rapier's cached one.

use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};
use rapier3d_f64::dynamics::{
    FrictionModel, GenericJointBuilder, JointAxesMask, JointAxis, MassProperties, MotorModel, RigidBodyBuilder,
    RigidBodyHandle,
};
use rapier3d_f64::geometry::{ColliderBuilder, ColliderHandle, SharedShape};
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
    /// Rapier's contact prediction distance, m ([`PREDICTION_M`] unless the check's settings say otherwise).
    pub prediction_m: f64,
}

/// Natural frequency of the contacts with static supports, Hz. Rapier's
/// default (60 Hz, damping ratio 10) is overdamped: a loaded contact creeps
/// for about 0.1 s, which drifts a 50 ms check by about 1e-4 rad; 200 Hz at
/// critical damping settles within a few steps (the bracket check resolves
/// 1% of `eta` on the pivot with it).
const STATIC_CONTACT_HZ: f64 = 200.0;
/// Rapier's contact prediction distance, m (its default is 2 cm). The
/// simplified friction model applies a manifold's friction at the middle of
/// its points, speculative ones included: with 2 cm, the end face of the
/// pivoted cuboid near 80 degrees (1-2 cm above the ground) moved the edge's
/// friction off the edge and its moment took 1-2.6% of `eta` off the pivot's
/// acceleration.
pub(crate) const PREDICTION_M: f64 = 0.002;
/// The velocity gain of a joint's dry-friction motor, N·m·s/rad or N·s/m
/// (`attach_dry_friction`): rapier softens the motor's velocity constraint by
/// `1 / (dt gain)` against the joint's inverse effective mass `1 / m_eff`, so
/// at 1e12 and 1 ms a step takes the rate to zero but for `1e-9 m_eff` of it
/// (1e-6 up to 1000 kg or kg·m²): the friction's clamp is what limits it.
const DRY_FRICTION_GAIN: f64 = 1e12;
/// Damping ratio of the contacts with static supports.
const STATIC_CONTACT_DAMPING_RATIO: f64 = 1.0;

/// One contact point of the object with the environment after a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SimContact {
    /// The contact point on the object, world, m.
    pub point_world_m: Vector3<f64>,
    /// The contact normal, pointing into the object, world.
    pub normal_into_object: Vector3<f64>,
    /// The force the environment applied to the object there over the step, world, N.
    pub force_world_n: Vector3<f64>,
    /// Rapier's distance between the contact points (negative: penetration), m.
    pub separation_m: f64,
    /// The support whose collider the object touches there (its index in
    /// the world's supports), `None` for a collider that is no support's.
    pub support: Option<usize>,
}

pub(crate) struct SimWorld {
    world: PhysicsWorld,
    body: RigidBodyHandle,
    collider: ColliderHandle,
    pub mass: MassModel,
    pub gravity_on: bool,
    time_s: f64,
    /// A screw joint's coupling, enforced after every step.
    helix: Option<Helix>,
    /// Every collider's friction coefficient as built ([`SimWorld::scale_friction`]).
    friction: Vec<(ColliderHandle, f64)>,
    /// The support each static collider is (its index in the supports the world was built with).
    support_colliders: Vec<(ColliderHandle, usize)>,
    /// The springs of joints with dry friction, applied as loads ([`LoadSpring`]).
    load_springs: Vec<LoadSpring>,
}

/// The spring of a joint with dry friction, applied as a load at the joint
/// coordinate of every step instead of as rapier's spring motor: a spring
/// motor and the friction motor on one axis fight in rapier's Gauss-Seidel
/// solve (a lever held by its friction against a turned spring crept 4e-4
/// rad in 50 ms, and more solver iterations only shrank it as 1/n).
#[derive(Clone, Copy, Debug)]
struct LoadSpring {
    /// A hinge (a moment about `axis`) or a slide (a force along it).
    revolute: bool,
    /// The joint axis (world, unit).
    axis: Vector3<f64>,
    /// The joint coordinate now, rad or m (the steps' motions along the axis, summed).
    coordinate: f64,
    /// The rest coordinate, rad or m.
    rest: f64,
    /// N·m/rad or N/m.
    stiffness: f64,
}

impl LoadSpring {
    /// The spring's force and moment on the object (world).
    fn wrench(&self) -> (Vector3<f64>, Vector3<f64>) {
        let along = self.axis * (-self.stiffness * (self.coordinate - self.rest));
        if self.revolute {
            (Vector3::zeros(), along)
        } else {
            (along, Vector3::zeros())
        }
    }

    /// The coordinate advanced by the object's motion from `before` to `after`.
    fn advance(&mut self, before: &Isometry3<f64>, after: &Isometry3<f64>) {
        self.coordinate += if self.revolute {
            self.axis.dot(&(after.rotation * before.rotation.inverse()).scaled_axis())
        } else {
            self.axis.dot(&(after.translation.vector - before.translation.vector))
        };
    }
}

/// The coupling of a screw joint that rapier's cylindrical joint leaves
/// free: the object's pose is `screw(q) * world_from_body0`, its twist a
/// multiple of the unit screw twist.
#[derive(Clone, Copy, Debug)]
struct Helix {
    anchor_m: Vector3<f64>,
    axis: Unit<Vector3<f64>>,
    pitch_m_per_rad: f64,
    /// The pose the turn is counted from.
    world_from_body0: Isometry3<f64>,
    /// The turn so far (the steps' rotations about the axis, summed).
    turn_rad: f64,
}

impl Helix {
    /// The pose after turning by `q` from the start.
    fn pose_at(&self, q: f64) -> Isometry3<f64> {
        let a = self.axis.into_inner();
        let turn =
            Isometry3::rotation_wrt_point(UnitQuaternion::from_axis_angle(&self.axis, q), Point3::from(self.anchor_m));
        Isometry3::from_parts(Translation3::from(a * (self.pitch_m_per_rad * q)), UnitQuaternion::identity())
            * turn
            * self.world_from_body0
    }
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

/// Rapier's world with this crate's integration parameters (see the module docs).
fn physics_world(params: &WorldParams) -> PhysicsWorld {
    let mut world = PhysicsWorld::new();
    world.gravity = vec_to_glam(&params.gravity_world);
    let ip = &mut world.integration_parameters;
    ip.dt = params.dt_s;
    ip.num_solver_iterations = params.solver_iterations;
    ip.friction_model = FrictionModel::Simplified;
    ip.normalized_prediction_distance = params.prediction_m;
    ip.static_contact_softness =
        rapier3d_f64::dynamics::SpringCoefficients::new(STATIC_CONTACT_HZ, STATIC_CONTACT_DAMPING_RATIO);
    ip.contact_recycling = false;
    world
}

/// Inserts the object as a dynamic body with its collider, which carries its mass.
fn insert_object(
    world: &mut PhysicsWorld,
    object: &SimObject,
    mass: &MassModel,
    params: &WorldParams,
    gravity_on: bool,
) -> Result<(RigidBodyHandle, ColliderHandle), SimError> {
    // the mass lives in the collider, in the collider's frame: rapier then moves it into the body
    // frame without re-diagonalising the inertia (see `mass_properties`)
    let mprops = mass_properties(mass, &object.body_from_shape);
    let body = RigidBodyBuilder::dynamic()
        .pose(pose_to_glam(&object.world_from_body))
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
    Ok(world.insert(body, collider))
}

/// A joint's spring as a force-based motor on `axis` towards `rest` (none
/// when its stiffness and damping are zero), then its limits.
fn with_spring_and_limits(
    mut joint: GenericJointBuilder,
    axis: JointAxis,
    rest: f64,
    stiffness: f64,
    damping: f64,
    limits: Option<[f64; 2]>,
) -> GenericJointBuilder {
    if stiffness != 0.0 || damping != 0.0 {
        joint = joint.motor_model(axis, MotorModel::ForceBased).motor_position(axis, rest, stiffness, damping);
    }
    if let Some(l) = limits {
        joint = joint.limits(axis, l);
    }
    joint
}

/// The supports being added to a world: the object's body at its pose, the
/// fixed body they hang on (made at the first one) and a screw's coupling.
struct SupportBuilder<'w> {
    world: &'w mut PhysicsWorld,
    body: RigidBodyHandle,
    world_from_body: Isometry3<f64>,
    anchor: Option<RigidBodyHandle>,
    helix: Option<Helix>,
    /// The static colliders added so far, with their support's index.
    colliders: Vec<(ColliderHandle, usize)>,
    /// The springs of joints with dry friction.
    load_springs: Vec<LoadSpring>,
}

impl SupportBuilder<'_> {
    /// The fixed body the supports hang on.
    fn anchor_body(&mut self) -> RigidBodyHandle {
        *self.anchor.get_or_insert_with(|| self.world.insert_body(RigidBodyBuilder::fixed()))
    }

    /// Support `i`'s static collider on the fixed body.
    fn attach_collider(&mut self, i: usize, collider: ColliderBuilder) {
        let parent = self.anchor_body();
        let handle = self.world.insert_collider(collider, Some(parent));
        self.colliders.push((handle, i));
    }

    /// A joint from the fixed body to the object.
    fn attach_joint(&mut self, joint: GenericJointBuilder) {
        let parent = self.anchor_body();
        self.world.insert_impulse_joint(parent, self.body, joint.build());
    }

    /// The stiffness left to a joint's spring motor: all of it without
    /// friction; with friction none, the spring becoming a [`LoadSpring`].
    fn spring_of(&mut self, friction: f64, revolute: bool, axis: Vector3<f64>, q: f64, rest: f64, k: f64) -> f64 {
        if friction == 0.0 || k == 0.0 {
            return k;
        }
        self.load_springs.push(LoadSpring { revolute, axis, coordinate: q, rest, stiffness: k });
        0.0
    }

    /// A joint's dry friction `friction` (N·m or N; nothing when 0) on its
    /// free `axis`: a second joint between the same frames that locks
    /// nothing and carries a velocity motor driving the rate to zero with at
    /// most `friction` (rapier joints have no friction of their own). The
    /// motor's impulse is clamped to `friction dt`, so the joint sticks while
    /// the rest of the loads stay within `friction` and slides against its
    /// rate with `friction` otherwise: Coulomb's law with stiction.
    fn attach_dry_friction(
        &mut self,
        i: usize,
        (world_from_frame1, body_from_frame2): (Isometry3<f64>, Isometry3<f64>),
        axis: JointAxis,
        friction: f64,
    ) -> Result<(), SimError> {
        if !(friction.is_finite() && friction >= 0.0) {
            return Err(SimError::Invalid {
                field: format!("supports[{i}].friction"),
                message: format!("a joint's friction must be finite and >= 0, got {friction}"),
            });
        }
        if friction > 0.0 {
            let joint = GenericJointBuilder::new(JointAxesMask::empty())
                .local_frame1(pose_to_glam(&world_from_frame1))
                .local_frame2(pose_to_glam(&body_from_frame2))
                .motor_model(axis, MotorModel::ForceBased)
                .motor_velocity(axis, 0.0, DRY_FRICTION_GAIN)
                .motor_max_force(axis, friction);
            self.attach_joint(joint);
        }
        Ok(())
    }

    /// Support `i`, as a static collider or a joint.
    fn add(&mut self, i: usize, support: &Support) -> Result<(), SimError> {
        let world_from_body = self.world_from_body;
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
                self.attach_collider(i, collider);
            }
            Support::StaticShape { shape, world_from_shape, friction, combine_rule } => {
                let collider = ColliderBuilder::new(shape.shared_shape()?)
                    .position(pose_to_glam(world_from_shape))
                    .friction(friction_ok(*friction)?)
                    .friction_combine_rule(combine_rule.to_rapier())
                    .restitution(0.0);
                self.attach_collider(i, collider);
            }
            Support::Hinge {
                anchor_m,
                axis,
                angle_rad,
                rest_angle_rad,
                stiffness_nm_per_rad,
                damping_nms_per_rad,
                limits_rad,
                friction_nm,
            } => {
                let a = unit_axis(axis, format!("supports[{i}].axis"))?;
                let world_from_frame1 = Isometry3::from_parts(Translation3::from(*anchor_m), frame_rotation(&a));
                // frame 2 is frame 1 turned by the current angle: rapier then reads the coordinate as `angle_rad`.
                let turn = Isometry3::rotation_wrt_point(
                    UnitQuaternion::from_axis_angle(&Unit::new_unchecked(a), *angle_rad),
                    Point3::from(*anchor_m),
                );
                let body_from_frame2 = world_from_body.inverse() * turn * world_from_frame1;
                let frames = (world_from_frame1, body_from_frame2);
                let joint = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                    .local_frame1(pose_to_glam(&frames.0))
                    .local_frame2(pose_to_glam(&frames.1));
                let (rest, k, c) = (*rest_angle_rad, *stiffness_nm_per_rad, *damping_nms_per_rad);
                let k = self.spring_of(*friction_nm, true, a, *angle_rad, rest, k);
                self.attach_joint(with_spring_and_limits(joint, JointAxis::AngX, rest, k, c, *limits_rad));
                self.attach_dry_friction(i, frames, JointAxis::AngX, *friction_nm)?;
            }
            Support::Slide {
                anchor_m,
                axis,
                position_m,
                rest_position_m,
                stiffness_n_per_m,
                damping_ns_per_m,
                limits_m,
                friction_n,
            } => {
                let a = unit_axis(axis, format!("supports[{i}].axis"))?;
                let world_from_frame1 = Isometry3::from_parts(Translation3::from(*anchor_m), frame_rotation(&a));
                let shift = Isometry3::from_parts(Translation3::from(a * *position_m), UnitQuaternion::identity());
                let body_from_frame2 = world_from_body.inverse() * shift * world_from_frame1;
                let frames = (world_from_frame1, body_from_frame2);
                let joint = GenericJointBuilder::new(JointAxesMask::LOCKED_PRISMATIC_AXES)
                    .local_frame1(pose_to_glam(&frames.0))
                    .local_frame2(pose_to_glam(&frames.1));
                let (rest, k, c) = (*rest_position_m, *stiffness_n_per_m, *damping_ns_per_m);
                let k = self.spring_of(*friction_n, false, a, *position_m, rest, k);
                self.attach_joint(with_spring_and_limits(joint, JointAxis::LinX, rest, k, c, *limits_m));
                self.attach_dry_friction(i, frames, JointAxis::LinX, *friction_n)?;
            }
            Support::Screw { anchor_m, axis, pitch_m_per_rad, .. } => {
                self.add_screw(i, anchor_m, axis, *pitch_m_per_rad)?;
            }
            Support::Weld => {
                let joint = GenericJointBuilder::new(JointAxesMask::LOCKED_FIXED_AXES)
                    .local_frame1(pose_to_glam(&world_from_body))
                    .local_frame2(pose_to_glam(&Isometry3::identity()));
                self.attach_joint(joint);
            }
        }
        Ok(())
    }

    /// A screw joint (support `i`): rapier's cylindrical joint, and the coupling enforced after every step.
    fn add_screw(
        &mut self,
        i: usize,
        anchor_m: &Vector3<f64>,
        axis: &Vector3<f64>,
        pitch_m_per_rad: f64,
    ) -> Result<(), SimError> {
        if self.helix.is_some() {
            return Err(SimError::Invalid {
                field: format!("supports[{i}]"),
                message: "one screw joint per object: a second one would lock it".into(),
            });
        }
        let a = unit_axis(axis, format!("supports[{i}].axis"))?;
        if !(pitch_m_per_rad.is_finite()) {
            return Err(SimError::Invalid {
                field: format!("supports[{i}].pitch_m_per_rad"),
                message: format!("must be finite, got {pitch_m_per_rad}"),
            });
        }
        // rapier's cylindrical joint: x (the axis) free in translation and rotation
        let world_from_frame1 = Isometry3::from_parts(Translation3::from(*anchor_m), frame_rotation(&a));
        let body_from_frame2 = self.world_from_body.inverse() * world_from_frame1;
        let mask = JointAxesMask::LIN_Y | JointAxesMask::LIN_Z | JointAxesMask::ANG_Y | JointAxesMask::ANG_Z;
        let joint = GenericJointBuilder::new(mask)
            .local_frame1(pose_to_glam(&world_from_frame1))
            .local_frame2(pose_to_glam(&body_from_frame2));
        self.attach_joint(joint);
        self.helix = Some(Helix {
            anchor_m: *anchor_m,
            axis: Unit::new_normalize(a),
            pitch_m_per_rad,
            world_from_body0: self.world_from_body,
            turn_rad: 0.0,
        });
        Ok(())
    }
}

impl SimWorld {
    pub fn build(object: &SimObject, supports: &[Support], params: &WorldParams) -> Result<Self, SimError> {
        let mass = object.mass_model()?;
        let mut world = physics_world(params);
        let gravity_on = !object.weight_neglected;
        let (body, object_collider) = insert_object(&mut world, object, &mass, params, gravity_on)?;
        let mut builder = SupportBuilder {
            world: &mut world,
            body,
            world_from_body: object.world_from_body,
            anchor: None,
            helix: None,
            colliders: Vec::new(),
            load_springs: Vec::new(),
        };
        for (i, support) in supports.iter().enumerate() {
            builder.add(i, support)?;
        }
        let (helix, support_colliders, load_springs) = (builder.helix, builder.colliders, builder.load_springs);
        let friction = world.colliders.iter().map(|(h, c)| (h, c.friction())).collect();
        let mut out = Self {
            world,
            body,
            collider: object_collider,
            mass,
            gravity_on,
            time_s: 0.0,
            helix,
            friction,
            support_colliders,
            load_springs,
        };
        out.enforce_helix(0.0);
        Ok(out)
    }

    /// Sets the object's velocity to zero.
    pub fn stop(&mut self) {
        let rb = &mut self.world.bodies[self.body];
        rb.set_linvel(rapier3d_f64::math::Vector::ZERO, true);
        rb.set_angvel(rapier3d_f64::math::Vector::ZERO, true);
    }

    /// Sets the object's velocity to the world twist `twist` (`linear`: the
    /// velocity of the point at the world origin).
    pub fn set_twist(&mut self, twist: &SpatialTwist) {
        self.set_twist_unconstrained(twist);
        self.enforce_helix(0.0);
    }

    /// Every collider's friction coefficient, as built, times `factor` (1:
    /// as built); the pair's coefficient follows by its combine rule.
    pub fn scale_friction(&mut self, factor: f64) {
        for (h, mu) in &self.friction {
            if let Some(c) = self.world.colliders.get_mut(*h) {
                c.set_friction(mu * factor);
            }
        }
    }

    fn set_twist_unconstrained(&mut self, twist: &SpatialTwist) {
        let c = self.com_world(&self.pose());
        let v_com = twist.velocity_at(&c);
        let rb = &mut self.world.bodies[self.body];
        rb.set_linvel(rapier3d_f64::math::Vector::new(v_com.x, v_com.y, v_com.z), true);
        rb.set_angvel(rapier3d_f64::math::Vector::new(twist.angular.x, twist.angular.y, twist.angular.z), true);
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

    /// Replaces the applied loads by `loads` at the current pose, with the
    /// [`LoadSpring`]s at the current joint coordinates; returns the total
    /// force of `loads` (world).
    pub fn apply(&mut self, loads: &[FingerLoad]) -> Vector3<f64> {
        let pose = self.pose();
        let c = self.com_world(&pose);
        let (mut force, mut torque) = (Vector3::zeros(), Vector3::zeros());
        for load in loads {
            let (p, f, m) = load.world(&pose);
            force += f;
            torque += (p - c).cross(&f) + m;
        }
        // a spring's force acts along a slide (whose joint takes any moment): through the centre of mass
        let (spring_force, spring_torque) = self
            .load_springs
            .iter()
            .map(LoadSpring::wrench)
            .fold((Vector3::zeros(), Vector3::zeros()), |(f, m), (df, dm)| (f + df, m + dm));
        let rb = &mut self.world.bodies[self.body];
        rb.reset_forces(false);
        rb.reset_torques(false);
        rb.add_force(vec_to_glam(&(force + spring_force)), true);
        rb.add_torque(vec_to_glam(&(torque + spring_torque)), true);
        force
    }

    /// The contact points of the object with the environment after the last
    /// step, each with the support whose collider it touches and the force
    /// the environment applied to the object over that step. The normal force is rapier's total normal impulse of the
    /// point over the step divided by the step. Rapier's simplified friction
    /// model solves one friction cone (and one twist) per manifold: its
    /// friction impulse, stored in world axes for the last substep, times the
    /// substeps per step, over the step, is the manifold's friction force,
    /// shared among its points in proportion to their normal forces (exact
    /// for a sliding patch, where every point's friction is `mu f_n` against
    /// the common slip).
    pub fn contacts(&self) -> Vec<SimContact> {
        let ip = &self.world.integration_parameters;
        let (dt, substeps) = (ip.dt, ip.num_solver_iterations.max(1) as f64);
        let mut out = Vec::new();
        let Some(object_collider) = self.world.colliders.get(self.collider) else { return out };
        let object_pose = pose_from_glam(object_collider.position());
        for pair in self.world.contact_pairs_with(self.collider) {
            let object_is_first = pair.collider1 == self.collider;
            // Rapier's impulses act on the first collider: its normal impulse along -n (n points
            // from the first collider to the second), its friction impulse as stored (both
            // pinned by the tests below).
            let sign = if object_is_first { -1.0 } else { 1.0 };
            let other = if object_is_first { pair.collider2 } else { pair.collider1 };
            let support = self.support_colliders.iter().find(|(h, _)| *h == other).map(|(_, i)| *i);
            for manifold in pair.manifolds() {
                let n = vec_from_glam(manifold.data.normal);
                if n.norm() < 0.5 {
                    continue;
                }
                let total_normal: f64 = manifold.points.iter().map(|p| p.data.impulse.max(0.0)).sum();
                let friction = manifold
                    .points
                    .first()
                    .map_or(Vector3::zeros(), |p| vec_from_glam(p.data.warmstart_tangent_world) * substeps / dt);
                for point in &manifold.points {
                    let d = &point.data;
                    let local = if object_is_first { point.local_p1 } else { point.local_p2 };
                    let share = if total_normal > 0.0 { d.impulse.max(0.0) / total_normal } else { 0.0 };
                    out.push(SimContact {
                        point_world_m: (object_pose * Point3::from(vec_from_glam(local))).coords,
                        normal_into_object: n * sign,
                        force_world_n: n * (sign * d.impulse / dt) - friction * (sign * share),
                        separation_m: point.dist,
                        support,
                    });
                }
            }
        }
        out
    }

    /// A screw joint's coupling over a step of `dt_s` (0: now): the twist
    /// projected onto the unit screw twist in the mass metric, `u <- xi
    /// (xi^T M u) / (xi^T M xi)` (the velocity change is an impulse
    /// reciprocal to `xi`, what an ideal thread applies), then the pose put
    /// on the helix at the turn advanced by that rate over the step (rapier's
    /// semi-implicit Euler, on the constrained coordinate).
    fn enforce_helix(&mut self, dt_s: f64) {
        let Some(mut helix) = self.helix else { return };
        let a = helix.axis.into_inner();
        let xi = SpatialTwist::screw_about(a, helix.anchor_m, helix.pitch_m_per_rad);
        let u = self.twist();
        let start = helix.pose_at(helix.turn_rad);
        let rate = self.mass.kinetic_product(&start, &xi, &u) / self.mass.effective_inertia(&start, &xi);
        helix.turn_rad += rate * dt_s;
        let pose = helix.pose_at(helix.turn_rad);
        self.helix = Some(helix);
        self.world.bodies[self.body].set_position(pose_to_glam(&pose), true);
        self.set_twist_unconstrained(&xi.scaled(rate));
    }

    pub fn step(&mut self) -> Result<(), SimError> {
        let before = self.pose();
        self.world.step();
        self.enforce_helix(self.world.integration_parameters.dt);
        let after = self.pose();
        for spring in &mut self.load_springs {
            spring.advance(&before, &after);
        }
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

/// Rapier's per-contact impulses read back as forces on the object.
#[cfg(test)]
mod tests {
    use super::*;
    use crate::object::SimShape;

    fn resting_box(push_x_n: f64) -> (SimWorld, Vec<FingerLoad>) {
        let object = SimObject::new(
            SimShape::Box { half_extents_m: Vector3::new(0.15, 0.1, 0.05) },
            1.0,
            Isometry3::translation(0.0, 0.0, 0.05),
        );
        let params = WorldParams {
            dt_s: 1e-3,
            gravity_world: Vector3::new(0.0, 0.0, -9.81),
            solver_iterations: 4,
            linear_damping_per_s: 0.0,
            prediction_m: PREDICTION_M,
            angular_damping_per_s: 0.0,
        };
        let ground = Support::ground(Vector3::zeros(), Vector3::z(), 0.5);
        let world = SimWorld::build(&object, &[ground], &params).unwrap();
        let push = FingerLoad::new("push", Isometry3::identity(), [push_x_n, 0.0, 0.0, 0.0, 0.0, 0.0]);
        (world, vec![push])
    }

    fn settle(world: &mut SimWorld, loads: &[FingerLoad]) -> Vec<SimContact> {
        for _ in 0..50 {
            world.apply(loads);
            world.step().unwrap();
        }
        world.contacts()
    }

    #[test]
    fn a_resting_box_carries_its_weight_on_its_contacts() {
        let (mut world, loads) = resting_box(0.0);
        let contacts = settle(&mut world, &loads);
        assert!(contacts.len() >= 4, "{contacts:?}");
        let total: Vector3<f64> = contacts.iter().map(|c| c.force_world_n).sum();
        assert!((total - Vector3::new(0.0, 0.0, 9.81)).norm() < 5e-3, "{total}");
        for c in &contacts {
            assert!((c.normal_into_object - Vector3::z()).norm() < 1e-9, "{c:?}");
            assert!(c.point_world_m.z.abs() < 1e-3, "{c:?}");
        }
    }

    #[test]
    fn scaled_friction_holds_a_push_the_scene_s_friction_does_not_and_scale_1_restores_it() {
        // 6 N > mu m g = 4.9 N slides the box; with the friction doubled (9.8 N) it holds
        let (mut world, loads) = resting_box(6.0);
        world.scale_friction(2.0);
        let total: Vector3<f64> = settle(&mut world, &loads).iter().map(|c| c.force_world_n).sum();
        assert!((total - Vector3::new(-6.0, 0.0, 9.81)).norm() < 5e-3, "{total}");
        assert!(world.twist().linear.norm() < 1e-6, "{:?}", world.twist());
        world.scale_friction(1.0);
        let total: Vector3<f64> = settle(&mut world, &loads).iter().map(|c| c.force_world_n).sum();
        assert!((total - Vector3::new(-0.5 * 9.81, 0.0, 9.81)).norm() < 5e-3, "{total}");
    }

    #[test]
    fn friction_opposes_a_push_that_the_box_resists() {
        // 2 N < mu m g = 4.9 N: the box sticks and the ground's friction is -2 N along x
        let (mut world, loads) = resting_box(2.0);
        let contacts = settle(&mut world, &loads);
        let total: Vector3<f64> = contacts.iter().map(|c| c.force_world_n).sum();
        assert!((total - Vector3::new(-2.0, 0.0, 9.81)).norm() < 5e-3, "{total}");
        // 6 N > 4.9 N: the box slides and kinetic friction is mu f_n against the slip at every point
        let (mut world, loads) = resting_box(6.0);
        let contacts = settle(&mut world, &loads);
        let total: Vector3<f64> = contacts.iter().map(|c| c.force_world_n).sum();
        assert!((total - Vector3::new(-0.5 * 9.81, 0.0, 9.81)).norm() < 5e-3, "{total}");
        for c in &contacts {
            let f = c.force_world_n;
            assert!(f.y.abs() < 1e-6 * f.z && (f.x + 0.5 * f.z).abs() < 1e-6 * f.z, "{c:?}");
        }
        // and the box accelerates at (6 - mu m g) / m
        let v0 = world.twist().velocity_at(&world.com_world(&world.pose()));
        settle(&mut world, &loads);
        let v1 = world.twist().velocity_at(&world.com_world(&world.pose()));
        let accel = (v1 - v0) / 0.05;
        assert!((accel.x - (6.0 - 0.5 * 9.81)).abs() < 5e-3, "{accel}");
    }

    /// A ball on a screw joint (axis z through its centre, pitch p):
    /// twisted by tau it turns at `tau / (I_zz + m p^2)` and advances `p q`;
    /// under its weight alone (a frictionless thread back-drives) it turns
    /// at `-m g p / (I_zz + m p^2)`, the weight's power along the screw.
    #[test]
    fn a_screw_joint_turns_and_advances_as_one_coordinate() {
        let (radius, mass) = (0.02, 0.5);
        let i_zz = 0.4 * mass * radius * radius;
        for (pitch, tau, g) in [(0.002, 0.01, 0.0), (-0.004, 0.01, 0.0), (0.003, 0.0, -9.81)] {
            let object = SimObject::new(SimShape::Sphere { radius_m: radius }, mass, Isometry3::identity());
            let params = WorldParams {
                dt_s: 1e-3,
                gravity_world: Vector3::new(0.0, 0.0, g),
                solver_iterations: 4,
                linear_damping_per_s: 0.0,
                prediction_m: PREDICTION_M,
                angular_damping_per_s: 0.0,
            };
            let screw = Support::Screw {
                anchor_m: Vector3::zeros(),
                axis: Vector3::z(),
                pitch_m_per_rad: pitch,
                angle_rad: 0.0,
            };
            let mut world = SimWorld::build(&object, &[screw], &params).unwrap();
            let load = FingerLoad::new("twist", Isometry3::identity(), [0.0, 0.0, 0.0, 0.0, 0.0, tau]);
            let steps = 100;
            for _ in 0..steps {
                world.apply(std::slice::from_ref(&load));
                world.step().unwrap();
            }
            let (n, dt) = (steps as f64, 1e-3);
            let alpha = (tau + mass * g * pitch) / (i_zz + mass * pitch * pitch);
            let pose = world.pose();
            let turn = pose.rotation.scaled_axis().z;
            // semi-implicit Euler: the rate after k steps is alpha k dt, the turn the sum of the rates times dt
            let expected = alpha * dt * dt * n * (n + 1.0) / 2.0;
            assert!((turn - expected).abs() < 1e-6 * expected.abs(), "pitch {pitch}: turn {turn} vs {expected}");
            let t = n * dt;
            assert!((pose.translation.vector.z - pitch * turn).abs() < 1e-12, "advance {:?}", pose.translation.vector);
            assert!(pose.translation.vector.xy().norm() < 1e-9 && pose.rotation.scaled_axis().xy().norm() < 1e-9);
            let tw = world.twist();
            assert!((tw.angular.z - alpha * t).abs() < 1e-6 * (1.0 + (alpha * t).abs()), "{tw:?}");
            assert!((tw.linear.z - pitch * tw.angular.z).abs() < 1e-12, "{tw:?}");
        }
    }
}
