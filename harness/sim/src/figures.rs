//! What one pose's run adds up to once its loop is over (docs/simulation.md):
//! the simulated force per environment contact ([`ContactForce`]), the
//! reaction the sticking contacts of a pivot must supply ([`ReactionBasis`],
//! evaluated by the judge into a [`DynamicReaction`]) and a free body's
//! acceleration ([`FreeAcceleration`]). `measure.rs` runs the simulation and
//! calls these on its totals; nothing here decides anything.

use nalgebra::{Isometry3, Matrix3, Vector3};
use schemars::JsonSchema;
use serde::Serialize;

use crate::check::PoseCheck;
use crate::object::MassModel;
use crate::support::EnvironmentContact;
use crate::twist::{SpatialTwist, TaskScrew};

/// The simulated force at one environment contact of the metric's problem
/// (the rapier contact points on its own support's collider nearest to it),
/// or at the points no contact of their support is near (`unmodelled`),
/// averaged over the acceleration window.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct ContactForce {
    /// The contact's name, or `unmodelled`.
    pub name: String,
    /// Whether the metric's problem has this contact.
    pub modelled: bool,
    /// Rapier contact points assigned to it at the end of the window.
    pub points: usize,
    /// The force the environment applied to the object there (world), N.
    #[schemars(with = "[f64; 3]")]
    pub force_world_n: Vector3<f64>,
    /// Its component along the contact's normal (into the object), N.
    pub normal_n: f64,
    /// Its tangential magnitude, N.
    pub tangential_n: f64,
}

/// A free body's spatial acceleration from rest (world, at the centre of
/// mass) and `M^-1` of the unit task wrench: with nothing touching the
/// object, the metric's balance says the applied wrench (fingers, weight,
/// loads) is `eta w`, so a run resisted by `r w` must accelerate at
/// `(eta - r) M^-1 w` ([`crate::judge_bracket`] compares them in the
/// kinetic-energy norm `sqrt(m |a|^2 + alpha^T I alpha)`).
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct FreeAcceleration {
    /// Measured acceleration of the centre of mass (velocity at the window /
    /// window; a timed pose's beyond the profile's), m/s².
    #[schemars(with = "[f64; 3]")]
    pub linear_mps2: Vector3<f64>,
    /// Measured angular acceleration (world), rad/s².
    #[schemars(with = "[f64; 3]")]
    pub angular_radps2: Vector3<f64>,
    /// `M^-1 w`, linear part: the centre of mass's acceleration per unit of task wrench, m/s² per N (or N·m).
    #[schemars(with = "[f64; 3]")]
    pub unit_linear_mps2: Vector3<f64>,
    /// `M^-1 w`, angular part, rad/s² per N (or N·m).
    #[schemars(with = "[f64; 3]")]
    pub unit_angular_radps2: Vector3<f64>,
    /// The object's mass, kg.
    pub mass_kg: f64,
    /// Its inertia about the centre of mass (world, at the start), kg·m².
    #[schemars(with = "[[f64; 3]; 3]")]
    pub inertia_com_world: Matrix3<f64>,
}

impl FreeAcceleration {
    /// `sqrt(m |a|^2 + alpha^T I alpha)` of a spatial acceleration.
    #[must_use]
    pub fn kinetic_norm(&self, linear: &Vector3<f64>, angular: &Vector3<f64>) -> f64 {
        (self.mass_kg * linear.norm_squared() + angular.dot(&(self.inertia_com_world * angular))).max(0.0).sqrt()
    }

    /// `|a_measured - k M^-1 w| / |eta M^-1 w|` in the kinetic norm: the error
    /// of the run against a net task wrench `k w`, a fraction of `eta`'s.
    #[must_use]
    pub fn error(&self, k: f64, eta: f64) -> f64 {
        let scale = self.kinetic_norm(&(self.unit_linear_mps2 * eta), &(self.unit_angular_radps2 * eta));
        self.kinetic_norm(
            &(self.linear_mps2 - self.unit_linear_mps2 * k),
            &(self.angular_radps2 - self.unit_angular_radps2 * k),
        ) / scale.max(1e-300)
    }
}

/// The environment force that the sticking contacts must supply for the
/// object to accelerate from rest at `eta / I_eff` along the constrained
/// motion (Newton: `m a_com - f_fingers - m g`). The metric balances forces
/// quasi-statically: this force differs from the metric's by the inertial
/// term `m a_com`, and may leave the friction cone the metric kept it in.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct DynamicReaction {
    /// The required total environment force (world), N.
    #[schemars(with = "[f64; 3]")]
    pub force_world_n: Vector3<f64>,
    /// Its component along the contacts' normal (into the object), N.
    pub normal_n: f64,
    /// Its tangential magnitude, N.
    pub tangential_n: f64,
    /// `tangential / normal` (infinite when the normal force is not positive).
    pub friction_ratio: f64,
    /// The smallest friction coefficient of the sticking contacts.
    pub friction: f64,
    /// The same ratio of the metric's environment force, when given.
    pub model_friction_ratio: Option<f64>,
}

/// What the sticking contacts of a pivot ([`crate::Constraint::StickingAxis`]) must
/// supply for the object to accelerate from rest at `a` along the constrained
/// motion, as a function of `a` (Newton: `m a v_com - f_fingers - m g`, with
/// `v_com` the centre of mass's velocity on the unit motion). The figures are
/// of the start pose; [`ReactionBasis::at`] evaluates it at the acceleration
/// the judge predicts.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ReactionBasis {
    /// The object's mass, kg.
    pub mass_kg: f64,
    /// Velocity of the centre of mass on the unit constrained motion (world),
    /// m per unit of the task coordinate.
    pub com_velocity_per_unit: Vector3<f64>,
    /// Total finger force at the start pose (world), N.
    pub finger_force_world_n: Vector3<f64>,
    /// The weight (world), N; zero when it is neglected.
    pub weight_world_n: Vector3<f64>,
    /// The sticking contacts' normal into the object (world, unit; the first contact's).
    pub normal_world: Vector3<f64>,
    /// The smallest friction coefficient of the sticking contacts.
    pub friction: f64,
    /// `|f_t| / f_n` of the metric's environment force, when the check gives it.
    pub model_friction_ratio: Option<f64>,
}

/// Normal component, tangential magnitude and their ratio (infinite when the
/// normal component is not positive) of `force` against the unit `normal`.
fn friction_ratio(force: &Vector3<f64>, normal: &Vector3<f64>) -> (f64, f64, f64) {
    let fn_ = force.dot(normal);
    let ft = (force - normal * fn_).norm();
    (fn_, ft, if fn_ > 0.0 { ft / fn_ } else { f64::INFINITY })
}

impl ReactionBasis {
    /// The environment force the sticking contacts must supply at the acceleration `accel` along the motion.
    #[must_use]
    pub fn at(&self, accel: f64) -> DynamicReaction {
        let a_com = self.com_velocity_per_unit * accel;
        let force = self.mass_kg * a_com - self.finger_force_world_n - self.weight_world_n;
        let (normal_n, tangential_n, friction_ratio) = friction_ratio(&force, &self.normal_world);
        DynamicReaction {
            force_world_n: force,
            normal_n,
            tangential_n,
            friction_ratio,
            friction: self.friction,
            model_friction_ratio: self.model_friction_ratio,
        }
    }
}

/// The force per environment contact of the problem, averaged over the
/// window of `n_window` steps, then the unmodelled rest when rapier had any:
/// `force_sum[i]` is the force summed over the window at contact `i` (the
/// last entry the unmodelled points'), `force_points[i]` its rapier points at
/// the window's end.
pub(crate) fn contact_forces(
    environment: &[EnvironmentContact],
    force_sum: &[Vector3<f64>],
    force_points: &[usize],
    n_window: usize,
) -> Vec<ContactForce> {
    let n_env = environment.len();
    force_sum
        .iter()
        .zip(force_points)
        .enumerate()
        .filter(|(i, (f, n))| *i < n_env || **n > 0 || f.norm() > 0.0)
        .map(|(i, (f, n))| {
            let force = f / n_window as f64;
            let (name, modelled, normal) = match environment.get(i) {
                Some(c) => (c.name.clone(), true, c.normal_world.normalize()),
                None => ("unmodelled".to_string(), false, force.try_normalize(1e-12).unwrap_or_else(Vector3::z)),
            };
            let (normal_n, tangential_n, _) = friction_ratio(&force, &normal);
            ContactForce { name, modelled, points: *n, force_world_n: force, normal_n, tangential_n }
        })
        .collect()
}

impl ReactionBasis {
    /// The basis of a pivot's sticking contacts at the start pose: the object
    /// of mass `mass_kg` moving on the unit `motion` with its centre of mass
    /// at `com0`, the fingers' total force and the weight there.
    pub(crate) fn of_pivot(
        check: &PoseCheck,
        mass_kg: f64,
        motion: &SpatialTwist,
        com0: &Vector3<f64>,
        finger_force0: Vector3<f64>,
        gravity_force: Vector3<f64>,
    ) -> Self {
        let first = check.environment.iter().find(|c| c.holds()).unwrap_or(&check.environment[0]);
        let normal_world = first.normal_world.normalize();
        ReactionBasis {
            mass_kg,
            com_velocity_per_unit: motion.velocity_at(com0),
            finger_force_world_n: finger_force0,
            weight_world_n: gravity_force,
            normal_world,
            friction: check.environment.iter().filter(|c| c.holds()).map(|c| c.friction).fold(f64::INFINITY, f64::min),
            model_friction_ratio: check.model_environment_force_world_n.map(|f| friction_ratio(&f, &normal_world).2),
        }
    }
}

impl FreeAcceleration {
    /// A free body's figures: its measured accelerations `linear_mps2`
    /// (centre of mass) and `angular_radps2`, and `M^-1` of the unit task
    /// wrench at the start pose `pose0` (centre of mass at `com0`).
    pub(crate) fn of_run(
        mass: &MassModel,
        task: &TaskScrew,
        pose0: &Isometry3<f64>,
        com0: &Vector3<f64>,
        linear_mps2: Vector3<f64>,
        angular_radps2: Vector3<f64>,
    ) -> Self {
        let r = pose0.rotation.to_rotation_matrix();
        let inertia_com_world = r.matrix() * mass.inertia_com_body * r.matrix().transpose();
        let (f_u, m_u) = task.unit_wrench();
        let tau_com = m_u - com0.cross(&f_u);
        FreeAcceleration {
            linear_mps2,
            angular_radps2,
            unit_linear_mps2: f_u / mass.mass_kg,
            unit_angular_radps2: inertia_com_world.try_inverse().map_or_else(Vector3::zeros, |inv| inv * tau_com),
            mass_kg: mass.mass_kg,
            inertia_com_world,
        }
    }
}
