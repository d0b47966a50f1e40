//! The problem file's serde form: every table and field as written, with
//! the file's names. `read.rs` turns it into a [`crate::GraspProblem`],
//! `write.rs` builds it from one; the JSON Schema is generated from it.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::located::Exact;

#[derive(Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(title = "harness problem file")]
pub(super) struct FileProblem {
    pub(super) task: FileTask,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(super) finger: Vec<FileContact>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(super) environment: Vec<FileContact>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) external: Option<FileExternal>,
    /// The inertial wrench of a timed pose (docs/timed-motions.md) in `{b}`: the
    /// contacts balance `external - inertial`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) inertial: Option<FileInertial>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(super) manipulator: Vec<FileManipulator>,
}

#[derive(Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(super) struct FileTask {
    pub(super) direction: Exact<f64, 3>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) point: Option<Exact<f64, 3>>,
    pub(super) pitch: FilePitch,
    /// The task's motion twist `[vx, vy, vz, wx, wy, wz]` in `{b}` (`v` the
    /// velocity of `{b}`'s origin), read with `modes = "from_twist"`; default
    /// docs/contact-modes.md's (a translation along `l` for `h = 0`, a rotation about
    /// the axis for `h = inf`; required for any other pitch).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) twist: Option<Exact<f64, 6>>,
    /// `"from_twist"`: every environment contact's mode derived from the twist.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) modes: Option<FileModes>,
    /// The tolerance of `modes = "from_twist"`, m per unit of task motion (default 1e-9).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) mode_tolerance: Option<f64>,
}

/// How the environment contacts' modes are decided.
#[derive(Debug, Deserialize, Serialize, JsonSchema, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub(super) enum FileModes {
    /// From `[task] twist` (or its default), docs/contact-modes.md.
    FromTwist,
}

/// An environment contact's mode (docs/contact-modes.md).
#[derive(Debug, Deserialize, Serialize, JsonSchema, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub(super) enum FileMode {
    /// The paper's friction cone (the default).
    Sticking,
    /// Friction on the cone's boundary against `slip`.
    Sliding,
    /// Lifted off: no wrench, its bounds dropped.
    Separating,
    /// Driven into its support: the solve's status is `blocked` (what a dump of a blocked pose writes).
    Blocked,
}

#[derive(Debug, Deserialize, Serialize, JsonSchema)]
#[serde(untagged)]
pub(super) enum FilePitch {
    Number(f64),
    Text(String),
}

#[derive(Debug, Deserialize, Serialize, JsonSchema, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub(super) enum FileModel {
    Sfce,
    Pcwf,
    Frictionless,
    Fixed,
}

#[derive(Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(super) struct FileContact {
    pub(super) name: String,
    pub(super) model: FileModel,
    pub(super) position: Exact<f64, 3>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) normal: Option<Exact<f64, 3>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) tangent: Option<Exact<f64, 3>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) mu: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) e: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) fn_max: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) fn_min: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) fixed: Option<FileComponents<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) bounds: Option<FileComponents<Exact<f64, 2>>>,
    /// fixed only: a helical (screw) joint about the frame's z axis, m/rad:
    /// fz is free (or bounded by fn_min/fn_max) and m_z moves with it by
    /// `-helical_pitch fz` (the thread's reaction does no work along its twist).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) helical_pitch: Option<f64>,
    /// sfce only: the torsion cap `|m_n| <= sigma f_n`, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) sigma: Option<f64>,
    /// Environment contacts only: `sticking` (default), `sliding`, `separating` or `blocked`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) mode: Option<FileMode>,
    /// With `mode = "sliding"`: `[s_t, s_o]` or `[s_t, s_o, w_n]` in the contact frame (only its direction matters).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) slip: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields, bound(deserialize = "T: Deserialize<'de>"))]
pub(super) struct FileComponents<T> {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) fx: Option<T>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) fy: Option<T>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) fz: Option<T>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) mx: Option<T>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) my: Option<T>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) mz: Option<T>,
}

impl<T> Default for FileComponents<T> {
    fn default() -> Self {
        Self { fx: None, fy: None, fz: None, mx: None, my: None, mz: None }
    }
}

impl<T: Copy> FileComponents<T> {
    pub(super) fn get(&self) -> [Option<T>; 6] {
        [self.fx, self.fy, self.fz, self.mx, self.my, self.mz]
    }

    pub(super) fn from_array(a: [Option<T>; 6]) -> Self {
        Self { fx: a[0], fy: a[1], fz: a[2], mx: a[3], my: a[4], mz: a[5] }
    }
}

/// `[f_in; tau_in]` in `{b}`, moment about the origin of `{b}`.
#[derive(Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(super) struct FileInertial {
    /// `f_in`, N.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) force: Option<Exact<f64, 3>>,
    /// `tau_in`, N·m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) moment: Option<Exact<f64, 3>>,
}

#[derive(Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(super) struct FileExternal {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) force: Option<Exact<f64, 3>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) point: Option<Exact<f64, 3>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) moment: Option<Exact<f64, 3>>,
}

#[derive(Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(super) struct FileManipulator {
    pub(super) finger: String,
    pub(super) jacobian: Vec<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) gravity_torque: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) torque_min: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(super) torque_max: Option<Vec<f64>>,
}
