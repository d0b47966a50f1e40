//! The plan crate's error type.

use grasp_metric::LocatedError;
use thiserror::Error;

/// What can go wrong while planning. A candidate off the surface or one
/// whose grasp is infeasible is not an error: it is a result.
#[derive(Debug, Error)]
pub enum PlanError {
    /// A candidates file or the scenario's `[plan]` is not valid: names the
    /// file, the field (`[3].fingers.c1.at`) and, where it is written, its
    /// line and column.
    #[error(transparent)]
    File(#[from] LocatedError),
    /// A file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The scenario could not be evaluated.
    #[error(transparent)]
    Scene(#[from] grasp_scene::SceneError),
    /// The metric's solver could not be made.
    #[error(transparent)]
    Metric(#[from] grasp_metric::MetricError),
}

impl PlanError {
    /// True when the error is the input's fault (exit code 2).
    #[must_use]
    pub fn is_bad_input(&self) -> bool {
        match self {
            PlanError::File(_) | PlanError::Io { .. } => true,
            PlanError::Scene(e) => e.is_bad_input(),
            PlanError::Metric(e) => e.is_bad_input(),
        }
    }
}
