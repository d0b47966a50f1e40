//! The gradients' public types: what `harness solve --gradients` prints (as
//! JSON, the `gradients` object beside `eta`) and `results.json` holds per
//! pose with `harness run --gradients`. Every number is a derivative of
//! `eta`; a derivative that exists for the problem but that a degenerate
//! optimum does not determine is `None` (JSON `null`), and a parameter the
//! problem does not have (a frictionless contact's `mu`, an absent `fn_max`)
//! is left out.

use std::borrow::Cow;
use std::collections::BTreeMap;

use schemars::{json_schema, JsonSchema, Schema, SchemaGenerator};
use serde::{Serialize, Serializer};

use crate::solution::StatusKind;

/// Whether the optimum is degenerate, and why: JSON `false` when it is not,
/// else the reasons joined by `"; "`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Degeneracy {
    /// Why the optimum is degenerate (empty: it is not), one sentence each.
    pub reasons: Vec<String>,
}

impl Degeneracy {
    /// True when some derivative is not given because of the optimum.
    #[must_use]
    pub fn is_degenerate(&self) -> bool {
        !self.reasons.is_empty()
    }
}

impl Serialize for Degeneracy {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        if self.reasons.is_empty() {
            serializer.serialize_bool(false)
        } else {
            serializer.serialize_str(&self.reasons.join("; "))
        }
    }
}

impl JsonSchema for Degeneracy {
    fn schema_name() -> Cow<'static, str> {
        "Degeneracy".into()
    }

    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "description": "false, or why the optimum is degenerate (the derivatives it leaves undetermined are null)",
            "anyOf": [{ "const": false }, { "type": "string" }]
        })
    }
}

/// The derivatives of `eta` with respect to one contact's (or support's)
/// parameters, all in `{b}` where they are vectors.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct ContactGradient {
    /// The contact's name.
    pub name: String,
    /// `d eta / d position`, per m.
    pub position: Option<[f64; 3]>,
    /// Along the tangent plane of the unit sphere at `n`: the derivative when
    /// the frame turns by the smallest rotation that takes `n` to `n + dn`
    /// (the tangent hint at the frame's `t`). Perpendicular to `n`.
    pub normal: Option<[f64; 3]>,
    /// Along the tangent plane of the unit sphere at `t`, with `n` held:
    /// the frame turning about `n`. Along `o`.
    pub tangent: Option<[f64; 3]>,
    /// `d eta / d theta` for the frame turned by the small rotation `theta`
    /// (a rotation vector in `{b}`): what `normal` and `tangent` split.
    #[serde(skip)]
    pub rotation: Option<[f64; 3]>,
    /// `d eta / d mu` (frictional models only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mu: Option<Option<f64>>,
    /// `d eta / d e_t`, `d e_o` (and `d e_n` for `sfce`), frictional models only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub e: Option<Option<Vec<f64>>>,
    /// `d eta / d sigma`, the torsion cap (when the contact has one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sigma: Option<Option<f64>>,
    /// `d eta / d fn_max` (when the contact has the bound).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fn_max: Option<Option<f64>>,
    /// `d eta / d fn_min` (when the contact has the bound).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fn_min: Option<Option<f64>>,
    /// A `fixed` support: `d eta / d value` of each component held at a
    /// value, by component name (`fx` .. `mz`).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub held: BTreeMap<String, Option<f64>>,
    /// A `fixed` support: `[d eta / d min, d eta / d max]` of each boxed
    /// component (0 for an infinite end), by component name.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub bounds: BTreeMap<String, Option<[f64; 2]>>,
}

/// The derivatives of `eta` with respect to the task screw.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct TaskGradient {
    /// Along the tangent plane of the unit sphere at `l`.
    pub direction: Option<[f64; 3]>,
    /// `d eta / d q`, perpendicular to `l` (zero for an infinite pitch).
    pub point: Option<[f64; 3]>,
    /// `d eta / d h`; left out for an infinite pitch.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pitch: Option<Option<f64>>,
}

/// The derivatives of `eta` with respect to one manipulator's data (0 for
/// a limit that is not finite: it never binds).
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct ManipulatorGradient {
    /// The finger it holds.
    pub finger: String,
    /// `d eta / d torque_min`, per joint.
    pub torque_min: Option<Vec<f64>>,
    /// `d eta / d torque_max`, per joint.
    pub torque_max: Option<Vec<f64>>,
    /// `d eta / d gravity_torque`, per joint.
    pub gravity_torque: Option<Vec<f64>>,
    /// `d eta / d J`, 6 rows by one column per joint.
    pub jacobian: Option<Vec<Vec<f64>>>,
}

/// The derivatives of `eta` at an optimum (see [`crate::MetricSolver::solve_with_gradients`]).
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct Gradients {
    /// `false`, or why the optimum is degenerate.
    pub degenerate: Degeneracy,
    /// One entry per finger, in order.
    pub fingers: Vec<ContactGradient>,
    /// One entry per environment contact or support, in order.
    pub environment: Vec<ContactGradient>,
    /// The task screw.
    pub task: TaskGradient,
    /// `d eta / d f_ext`, `[f; tau]` in `{b}` (moment about its origin): the
    /// twist `xi` of the equilibrium's multiplier, with `w . xi = 1` for the
    /// task's unit wrench `w`. (The inertial wrench's is its negative.)
    pub external_wrench: Option<[f64; 6]>,
    /// One entry per manipulator (left out without one).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub manipulators: Vec<ManipulatorGradient>,
    /// `eta` at the optimum refined on its active set (Newton's method on
    /// its first-order conditions, to machine precision: what the
    /// derivatives are taken at; at a degenerate optimum the minimum-norm
    /// steps onto the optimal set); `None` when it could not be refined.
    #[serde(skip)]
    pub eta_refined: Option<f64>,
    /// Wall time of the gradients on top of the solve, microseconds.
    #[serde(skip)]
    pub gradients_us: f64,
}

/// Why a solve has no gradients.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum NoGradients {
    /// The status is not optimal: there is no optimum to differentiate.
    NotOptimal(StatusKind),
    /// Clarabel reached reduced accuracy only: no dual point to trust.
    ReducedAccuracy,
}

impl std::fmt::Display for NoGradients {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NoGradients::NotOptimal(kind) => {
                write!(f, "the status is {kind}: there is no optimum to differentiate")
            }
            NoGradients::ReducedAccuracy => {
                f.write_str("the solver reached reduced accuracy only: its multipliers do not determine derivatives")
            }
        }
    }
}
