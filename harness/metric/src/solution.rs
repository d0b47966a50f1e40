//! What one solve of the metric returns: the status (never an `Err` for an
//! infeasible or unbounded grasp), `eta`, and every wrench.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::modes::ModeReport;

/// What one solve found.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum MetricStatus {
    /// `eta` and the wrenches are optimal.
    Optimal,
    /// No admissible forces balance the external wrench for any `eta`.
    Infeasible,
    /// The supports (named) can produce an unlimited wrench along the task.
    Unbounded {
        /// The contacts or supports whose components make `eta` unbounded.
        supports: Vec<String>,
    },
    /// Numerical trouble on a problem that can hold the object.
    SolverFailure {
        /// Clarabel's own status.
        solver_status: String,
    },
    /// The task motion drives the object into the named supports' contacts
    /// (docs/contact-modes.md): the motion cannot happen, whatever the forces. No
    /// solver runs.
    Blocked {
        /// The environment contacts whose mode is blocked.
        contacts: Vec<String>,
    },
    /// A manipulator following the motion (`follow = "ik"`) cannot reach its
    /// contact: no solve, no `eta`.
    Unreachable {
        /// The finger whose chain is out of reach.
        finger: String,
        /// How far its fingertip stays from the contact, m.
        residual_m: f64,
    },
}

impl MetricStatus {
    /// The name the files use (docs/metric.md): `optimal`, `infeasible`, `unbounded`, `solver_failure`, `blocked`, `unreachable`.
    #[must_use]
    pub fn as_str(&self) -> &'static str {
        self.kind().as_str()
    }

    /// The status without its details.
    #[must_use]
    pub fn kind(&self) -> StatusKind {
        match self {
            MetricStatus::Optimal => StatusKind::Optimal,
            MetricStatus::Infeasible => StatusKind::Infeasible,
            MetricStatus::Unbounded { .. } => StatusKind::Unbounded,
            MetricStatus::SolverFailure { .. } => StatusKind::SolverFailure,
            MetricStatus::Blocked { .. } => StatusKind::Blocked,
            MetricStatus::Unreachable { .. } => StatusKind::Unreachable,
        }
    }
}

/// A [`MetricStatus`] without its details: what output files and golden
/// baselines store per pose and per case.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum StatusKind {
    /// `eta` and the wrenches are optimal.
    Optimal,
    /// No admissible forces balance the external wrench.
    Infeasible,
    /// The supports can produce an unlimited wrench along the task.
    Unbounded,
    /// Numerical trouble.
    SolverFailure,
    /// The task motion drives the object into a support (docs/contact-modes.md).
    Blocked,
    /// A manipulator cannot reach its contact.
    Unreachable,
}

impl StatusKind {
    /// Every kind, in the order docs/metric.md lists them.
    pub const ALL: [StatusKind; 6] = [
        StatusKind::Optimal,
        StatusKind::Infeasible,
        StatusKind::Unbounded,
        StatusKind::SolverFailure,
        StatusKind::Blocked,
        StatusKind::Unreachable,
    ];

    /// The name the files use (docs/metric.md): `optimal`, `infeasible`, `unbounded`, `solver_failure`, `blocked`, `unreachable`.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            StatusKind::Optimal => "optimal",
            StatusKind::Infeasible => "infeasible",
            StatusKind::Unbounded => "unbounded",
            StatusKind::SolverFailure => "solver_failure",
            StatusKind::Blocked => "blocked",
            StatusKind::Unreachable => "unreachable",
        }
    }

    /// The kind with this name (as the files spell it).
    #[must_use]
    pub fn from_name(name: &str) -> Option<StatusKind> {
        Self::ALL.into_iter().find(|k| k.as_str() == name)
    }
}

impl std::fmt::Display for StatusKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The wrench of one contact or support at the optimum.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct ContactWrench {
    /// The contact's name.
    pub name: String,
    /// `[f_t, f_o, f_n, m_t, m_o, m_n]` in the contact frame.
    pub wrench_contact: [f64; 6],
    /// The same wrench in `{b}` (`G wrench_contact`).
    pub wrench_body: [f64; 6],
}

/// Joint torques of one manipulator at the optimum, `J^T f_c + g`.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct JointTorques {
    /// The finger the manipulator holds.
    pub finger: String,
    /// One torque per joint, N·m.
    pub torque_nm: Vec<f64>,
}

/// Which solver produced the answer (see `MetricSettings::dense_ipm`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum SolverUsed {
    /// The dense interior-point method, with its optimality certificate.
    DenseIpm,
    /// clarabel (every non-optimal outcome, and what the dense method declined).
    Clarabel,
    /// No solver ran: the outcome was decided before (a task along free support
    /// components, or a blocked contact).
    None,
}

impl SolverUsed {
    /// The name used in output files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::DenseIpm => "dense_ipm",
            Self::Clarabel => "clarabel",
            Self::None => "none",
        }
    }
}

/// The outcome of one solve. `eta` and the wrenches exist exactly when the
/// status is optimal, by construction: the two are private and set only by
/// [`Solution::optimal`] and [`Solution::not_optimal`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Solution {
    /// What the solve found.
    #[serde(flatten)]
    status: MetricStatus,
    /// The metric; `Some` exactly when optimal.
    eta: Option<f64>,
    /// Finger wrenches (empty unless optimal).
    pub fingers: Vec<ContactWrench>,
    /// Environment wrenches (empty unless optimal).
    pub environment: Vec<ContactWrench>,
    /// Joint torques per manipulator (empty unless optimal).
    pub joint_torques: Vec<JointTorques>,
    /// The mode of every environment contact that is not a `fixed` support,
    /// in the problem's order, whatever the status (docs/contact-modes.md).
    pub modes: Vec<ModeReport>,
    /// Which solver produced the answer.
    pub solver: SolverUsed,
    /// Interior-point iterations over every solver call of this solve.
    pub iterations: u32,
    /// Wall time of the whole solve (assembly, solver, recovery), microseconds.
    pub solve_us: f64,
}

/// Why a solve has no optimum: every [`MetricStatus`] but `Optimal`.
#[derive(Clone, Debug, PartialEq)]
pub enum NoOptimum {
    /// See [`MetricStatus::Infeasible`].
    Infeasible,
    /// See [`MetricStatus::Unbounded`].
    Unbounded {
        /// The contacts or supports whose components make `eta` unbounded.
        supports: Vec<String>,
    },
    /// See [`MetricStatus::SolverFailure`].
    SolverFailure {
        /// Clarabel's own status.
        solver_status: String,
    },
    /// See [`MetricStatus::Blocked`].
    Blocked {
        /// The environment contacts whose mode is blocked.
        contacts: Vec<String>,
    },
    /// See [`MetricStatus::Unreachable`].
    Unreachable {
        /// The finger whose chain is out of reach.
        finger: String,
        /// How far its fingertip stays from the contact, m.
        residual_m: f64,
    },
}

impl From<NoOptimum> for MetricStatus {
    fn from(n: NoOptimum) -> Self {
        match n {
            NoOptimum::Infeasible => MetricStatus::Infeasible,
            NoOptimum::Unbounded { supports } => MetricStatus::Unbounded { supports },
            NoOptimum::SolverFailure { solver_status } => MetricStatus::SolverFailure { solver_status },
            NoOptimum::Blocked { contacts } => MetricStatus::Blocked { contacts },
            NoOptimum::Unreachable { finger, residual_m } => MetricStatus::Unreachable { finger, residual_m },
        }
    }
}

impl Solution {
    /// An optimal solution: `eta` and the wrenches at the optimum.
    #[must_use]
    pub fn optimal(
        eta: f64,
        fingers: Vec<ContactWrench>,
        environment: Vec<ContactWrench>,
        joint_torques: Vec<JointTorques>,
        iterations: u32,
        solve_us: f64,
    ) -> Self {
        Self {
            status: MetricStatus::Optimal,
            eta: Some(eta),
            fingers,
            environment,
            joint_torques,
            modes: Vec::new(),
            solver: SolverUsed::None,
            iterations,
            solve_us,
        }
    }

    /// A solve without an optimum: no `eta`, no wrenches.
    #[must_use]
    pub fn not_optimal(why: NoOptimum, iterations: u32, solve_us: f64) -> Self {
        Self {
            status: why.into(),
            eta: None,
            fingers: Vec::new(),
            environment: Vec::new(),
            joint_torques: Vec::new(),
            modes: Vec::new(),
            solver: SolverUsed::None,
            iterations,
            solve_us,
        }
    }

    /// What the solve found.
    #[must_use]
    pub fn status(&self) -> &MetricStatus {
        &self.status
    }

    /// `eta` (N·m for a pure moment task, N otherwise): `Some` exactly when optimal.
    #[must_use]
    pub fn eta(&self) -> Option<f64> {
        self.eta
    }

    /// True when optimal.
    #[must_use]
    pub fn is_optimal(&self) -> bool {
        self.status == MetricStatus::Optimal
    }
}
