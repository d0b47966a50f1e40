//! Finger loads: the optimal contact wrenches of a solve, applied to the
//! object at the contact points as it moves (the fingers do not collide).

use nalgebra::{Isometry3, Point3, Vector3};
use serde::Serialize;

/// One finger's wrench, fixed in the object.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FingerLoad {
    /// The finger's name.
    pub name: String,
    /// The contact frame `{c}` (axes t, o, n; n into the object) in `{b}`.
    pub body_from_contact: Isometry3<f64>,
    /// `[f_t, f_o, f_n, m_t, m_o, m_n]` in `{c}`, moment about the contact
    /// point: what the finger applies TO the object (N, N·m).
    pub wrench_contact: [f64; 6],
}

impl FingerLoad {
    /// A load.
    #[must_use]
    pub fn new(name: impl Into<String>, body_from_contact: Isometry3<f64>, wrench_contact: [f64; 6]) -> Self {
        Self { name: name.into(), body_from_contact, wrench_contact }
    }

    /// At the object pose `world_from_body`: the contact point (world), the
    /// force and the free moment (world axes).
    #[must_use]
    pub fn world(&self, world_from_body: &Isometry3<f64>) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let world_from_contact = world_from_body * self.body_from_contact;
        let w = &self.wrench_contact;
        let point = (world_from_contact * Point3::origin()).coords;
        let force = world_from_contact.rotation * Vector3::new(w[0], w[1], w[2]);
        let moment = world_from_contact.rotation * Vector3::new(w[3], w[4], w[5]);
        (point, force, moment)
    }
}

/// The resultant of loads at a pose: force and moment about `about_m` (world).
#[must_use]
pub fn resultant(
    loads: &[FingerLoad],
    world_from_body: &Isometry3<f64>,
    about_m: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    loads.iter().fold((Vector3::zeros(), Vector3::zeros()), |(f, m), load| {
        let (p, force, moment) = load.world(world_from_body);
        (f + force, m + (p - about_m).cross(&force) + moment)
    })
}
