//! The metric crate's error type.

use thiserror::Error;

use crate::located::LocatedError;

/// Everything that can go wrong before or around a solve. An infeasible or
/// unbounded grasp is not an error: it is a [`crate::MetricStatus`].
#[derive(Debug, Error)]
pub enum MetricError {
    /// A problem field is out of its valid range (a problem built in code;
    /// a problem file's errors are [`MetricError::File`]).
    #[error("{field}: {message}")]
    Invalid {
        /// The field as a path, e.g. `finger[1].mu`.
        field: String,
        /// What is wrong and what would be valid.
        message: String,
    },
    /// A problem file is not a valid problem: its syntax, a field's type or
    /// a field's value. Names the file, line, column and field.
    #[error(transparent)]
    File(#[from] LocatedError),
    /// A problem file could not be read from disk.
    #[error("{path}: {source}")]
    Io {
        /// The file's path.
        path: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// Invalid metric settings.
    #[error("invalid metric settings: {0}")]
    Settings(String),
    /// Clarabel refused the problem data (a bug in the assembly, not the input).
    #[error("clarabel: {0}")]
    Clarabel(#[from] clarabel::solver::SolverError),
    /// Clarabel refused a data update.
    #[error("clarabel data update: {0}")]
    Solver(String),
}

impl MetricError {
    /// True when the error is the input's fault (exit code 2): an invalid
    /// problem, a problem file that is not valid, or one that cannot be read.
    /// Settings and solver errors are not (they are the caller's or a bug).
    #[must_use]
    pub fn is_bad_input(&self) -> bool {
        matches!(self, MetricError::Invalid { .. } | MetricError::File(_) | MetricError::Io { .. })
    }
}
