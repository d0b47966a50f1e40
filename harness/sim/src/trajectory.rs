//! The sampled trajectory of a check: the object's state, the applied finger
//! loads and the sticking environment contacts, every few steps (no
//! wall-clock values: two runs give the same samples).

use nalgebra::{Isometry3, Point3, Vector3};
use serde::Serialize;

use crate::load::FingerLoad;
use crate::support::EnvironmentContact;
use crate::world::SimWorld;

/// One applied load at a sample (world).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AppliedLoad {
    /// The load's name (a finger, or a slide's friction).
    pub name: String,
    /// Point of application, world, m.
    pub point_world_m: [f64; 3],
    /// Force, world, N.
    pub force_world_n: [f64; 3],
    /// Free moment, world, N·m (besides the force's moment about the point).
    pub moment_world_nm: [f64; 3],
}

/// A sticking environment contact at a sample: where its body point is now.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ContactPoint {
    /// The contact's name.
    pub name: String,
    /// The contact's body point, world, m.
    pub point_world_m: [f64; 3],
    /// Its normal into the object, world (the normal at the start pose, turned with the object).
    pub normal_world: [f64; 3],
    /// The force the environment applied there over the step (rapier's
    /// contact points near it), world, N; zero at the start (nothing solved yet).
    pub force_world_n: [f64; 3],
}

/// The simulated state at one step.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimStep {
    /// Simulated time since the check's start, s (0: the start pose, at rest).
    pub t_s: f64,
    /// The object's pose.
    pub world_from_body: Isometry3<f64>,
    /// `[v; omega]`: the velocity of the origin of `{b}` and the angular velocity, world, m/s and rad/s.
    pub twist_world: [f64; 6],
    /// The finger loads at this pose (what is applied over the next step).
    pub applied: Vec<AppliedLoad>,
    /// The environment contacts of the metric's problem: their body points and simulated forces.
    pub environment: Vec<ContactPoint>,
}

/// Whether step `k` of `n` is sampled every `every` steps (0: none); the first and last always are.
pub(crate) fn sampled(k: usize, n: usize, every: usize) -> bool {
    every > 0 && (k.is_multiple_of(every) || k == n)
}

/// The state of `world` at `t_s` under `loads`.
pub(crate) fn sample(
    world: &SimWorld,
    t_s: f64,
    loads: &[FingerLoad],
    sticking: &[EnvironmentContact],
    world_from_body0: &Isometry3<f64>,
    forces_world_n: &[Vector3<f64>],
) -> SimStep {
    let pose = world.pose();
    let tw = world.twist();
    let v = tw.velocity_at(&pose.translation.vector);
    let turn = pose.rotation * world_from_body0.rotation.inverse();
    SimStep {
        t_s,
        world_from_body: pose,
        twist_world: [v.x, v.y, v.z, tw.angular.x, tw.angular.y, tw.angular.z],
        applied: loads
            .iter()
            .map(|l| {
                let (p, f, m) = l.world(&pose);
                AppliedLoad {
                    name: l.name.clone(),
                    point_world_m: p.into(),
                    force_world_n: f.into(),
                    moment_world_nm: m.into(),
                }
            })
            .collect(),
        environment: sticking
            .iter()
            .enumerate()
            .map(|(i, c)| ContactPoint {
                name: c.name.clone(),
                point_world_m: (pose * Point3::from(c.body_point_m)).coords.into(),
                normal_world: (turn * c.normal_world.normalize()).into(),
                force_world_n: forces_world_n.get(i).copied().unwrap_or_else(Vector3::zeros).into(),
            })
            .collect(),
    }
}
