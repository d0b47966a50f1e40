//! The metric crate's error type.

use thiserror::Error;

/// Everything that can go wrong before or around a solve. An infeasible or
/// unbounded grasp is not an error: it is a [`crate::MetricStatus`].
#[derive(Debug, Error)]
pub enum MetricError {
    /// A problem field is out of its valid range.
    #[error("{field}: {message}")]
    Invalid {
        /// The field as a path, e.g. `finger[1].mu`.
        field: String,
        /// What is wrong and what would be valid.
        message: String,
    },
    /// A problem file could not be read as a problem.
    #[error("{file}:{line}:{column}: {field}{sep}{message}", sep = if field.is_empty() { "" } else { ": " })]
    File {
        /// The file's path.
        file: String,
        /// 1-based line (0 when unknown).
        line: usize,
        /// 1-based column (0 when unknown).
        column: usize,
        /// The field as a path (may be empty when the syntax itself is broken).
        field: String,
        /// What is wrong and what would be valid.
        message: String,
    },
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
