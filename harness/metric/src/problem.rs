//! One instantaneous grasp problem, everything expressed in `{b}` (its
//! validation is `validate.rs`).

use nalgebra::{DMatrix, DVector};

use crate::contact::Contact;
use crate::screw::{Screw, Wrench};

/// Joint-torque limits of the serial manipulator that holds one finger:
/// `tau = J^T f_c + g`, `torque_min <= tau <= torque_max` (docs/models.md,
/// the physical sign convention).
#[derive(Clone, Debug, PartialEq)]
pub struct Manipulator {
    /// Index of the finger in [`GraspProblem::fingers`].
    pub finger: usize,
    /// `J` (6 x k): joint rates to the twist `[v; omega]` of the contact point,
    /// expressed in the contact frame `{c}`.
    pub jacobian: DMatrix<f64>,
    /// `g` (k): the joint torques that hold the links against gravity, N·m.
    pub gravity_torque_nm: DVector<f64>,
    /// Lower joint-torque limits (k), N·m; `-inf` for none.
    pub torque_min_nm: DVector<f64>,
    /// Upper joint-torque limits (k), N·m; `+inf` for none.
    pub torque_max_nm: DVector<f64>,
}

impl Manipulator {
    /// Number of joints `k`.
    #[must_use]
    pub fn joints(&self) -> usize {
        self.jacobian.ncols()
    }

    /// The joint torques `J^T f + g` for a finger wrench `f` in the contact frame.
    #[must_use]
    pub fn joint_torques(&self, wrench_contact: &[f64; 6]) -> DVector<f64> {
        let f = DVector::from_column_slice(wrench_contact);
        self.jacobian.transpose() * f + &self.gravity_torque_nm
    }
}

/// The instantaneous problem of docs/problem-format.md.
#[derive(Clone, Debug, PartialEq)]
pub struct GraspProblem {
    /// The task screw `S` in `{b}`.
    pub task: Screw,
    /// The manipulator contacts `f_c`.
    pub fingers: Vec<Contact>,
    /// The environment contacts and supports `f_e`.
    pub environment: Vec<Contact>,
    /// The external wrench `f_ext` in `{b}` (moment about the origin of `{b}`).
    pub external: Wrench,
    /// The inertial wrench `[f_in; tau_in]` in `{b}` (moment about the origin
    /// of `{b}`) that a timed motion needs (docs/timed-motions.md): the contacts
    /// balance `f_ext - [f_in; tau_in]`; zero for a quasi-static pose.
    pub inertial: Wrench,
    /// Joint-torque limits, at most one per finger.
    pub manipulators: Vec<Manipulator>,
}

impl GraspProblem {
    /// A problem with only a task (add contacts to it).
    #[must_use]
    pub fn new(task: Screw) -> Self {
        Self {
            task,
            fingers: Vec::new(),
            environment: Vec::new(),
            external: Wrench::zero(),
            inertial: Wrench::zero(),
            manipulators: Vec::new(),
        }
    }

    /// What the contacts balance besides the task: `f_ext - [f_in; tau_in]`
    /// in `{b}` (docs/metric.md and docs/timed-motions.md).
    #[must_use]
    pub fn net_external(&self) -> Wrench {
        Wrench::from_vector(&(self.external.to_vector() - self.inertial.to_vector()))
    }

    /// All contacts, fingers first, with the file section each belongs to.
    pub fn contacts(&self) -> impl Iterator<Item = (&'static str, usize, &Contact)> {
        self.fingers
            .iter()
            .enumerate()
            .map(|(i, c)| ("finger", i, c))
            .chain(self.environment.iter().enumerate().map(|(i, c)| ("environment", i, c)))
    }
}
