//! What one solve of the metric returns: the status (never an `Err` for an
//! infeasible or unbounded grasp), `eta`, and every wrench.

use serde::Serialize;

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
}

impl MetricStatus {
    /// The SPEC name: `optimal`, `infeasible`, `unbounded`, `solver_failure`.
    #[must_use]
    pub fn as_str(&self) -> &'static str {
        match self {
            MetricStatus::Optimal => "optimal",
            MetricStatus::Infeasible => "infeasible",
            MetricStatus::Unbounded { .. } => "unbounded",
            MetricStatus::SolverFailure { .. } => "solver_failure",
        }
    }
}

/// The wrench of one contact or support at the optimum.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ContactWrench {
    /// The contact's name.
    pub name: String,
    /// `[f_t, f_o, f_n, m_t, m_o, m_n]` in the contact frame.
    pub wrench_contact: [f64; 6],
    /// The same wrench in `{b}` (`G wrench_contact`).
    pub wrench_body: [f64; 6],
}

/// Joint torques of one manipulator at the optimum, `J^T f_c + g`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JointTorques {
    /// The finger the manipulator holds.
    pub finger: String,
    /// One torque per joint, N·m.
    pub torque_nm: Vec<f64>,
}

/// Which solver produced the answer (see `MetricSettings::dense_ipm`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SolverUsed {
    /// The dense interior-point method, with its optimality certificate.
    DenseIpm,
    /// clarabel (every non-optimal outcome, and what the dense method declined).
    Clarabel,
    /// No solver ran: the outcome was decided before (a task along free support components).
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

/// The outcome of one solve.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Solution {
    /// What the solve found.
    #[serde(flatten)]
    pub status: MetricStatus,
    /// The metric; `Some` exactly when optimal.
    pub eta: Option<f64>,
    /// Finger wrenches (empty unless optimal).
    pub fingers: Vec<ContactWrench>,
    /// Environment wrenches (empty unless optimal).
    pub environment: Vec<ContactWrench>,
    /// Joint torques per manipulator (empty unless optimal).
    pub joint_torques: Vec<JointTorques>,
    /// Which solver produced the answer.
    pub solver: SolverUsed,
    /// Interior-point iterations over every solver call of this solve.
    pub iterations: u32,
    /// Wall time of the whole solve (assembly, solver, recovery), microseconds.
    pub solve_us: f64,
}

impl Solution {
    /// True when optimal.
    #[must_use]
    pub fn is_optimal(&self) -> bool {
        self.status == MetricStatus::Optimal
    }
}
