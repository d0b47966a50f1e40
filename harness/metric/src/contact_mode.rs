//! The mode of a contact under the task motion (docs/contact-modes.md), as types:
//! [`ContactMode`] (with a sliding contact's slip) and [`ModeKind`] (without).
//! Below the contacts and problems that carry a mode; the rules that decide
//! a mode from a motion live in `modes.rs`.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// How an environment contact behaves under the task motion. Fingers and
/// `fixed` supports are always [`ContactMode::Sticking`] (validated).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum ContactMode {
    /// The paper's friction cone (the default).
    #[default]
    Sticking,
    /// The contact slides: friction lies on the cone's boundary against
    /// `slip`, by maximum dissipation, and the contact contributes one
    /// variable `f_n >= 0` (with its bounds). Only the direction of `slip`
    /// matters.
    Sliding {
        /// `[s_t, s_o, w_n]` in the contact frame: the slip velocity along
        /// `t` and `o` and the spin about `n` (read by `sfce` only; 0 when a
        /// file gives two entries).
        slip: [f64; 3],
    },
    /// The contact lifts off: it carries nothing (no variables, no rows; its
    /// force bounds are dropped).
    Separating,
    /// The task motion drives the object into the support: the motion cannot
    /// happen, whatever the forces (the solve's status is `blocked`).
    Blocked,
}

impl ContactMode {
    /// The mode without its slip.
    #[must_use]
    pub fn kind(&self) -> ModeKind {
        match self {
            ContactMode::Sticking => ModeKind::Sticking,
            ContactMode::Sliding { .. } => ModeKind::Sliding,
            ContactMode::Separating => ModeKind::Separating,
            ContactMode::Blocked => ModeKind::Blocked,
        }
    }

    /// The file name of the mode: `sticking`, `sliding`, `separating`, `blocked`.
    #[must_use]
    pub fn name(&self) -> &'static str {
        self.kind().as_str()
    }
}

/// A [`ContactMode`] without its slip: what reports store.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ModeKind {
    /// The paper's friction cone.
    Sticking,
    /// Friction on the cone's boundary against the slip.
    Sliding,
    /// Lifted off: no wrench.
    Separating,
    /// Driven into its support: the motion cannot happen.
    Blocked,
}

impl ModeKind {
    /// `sticking`, `sliding`, `separating` or `blocked`.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            ModeKind::Sticking => "sticking",
            ModeKind::Sliding => "sliding",
            ModeKind::Separating => "separating",
            ModeKind::Blocked => "blocked",
        }
    }
}

impl std::fmt::Display for ModeKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}
