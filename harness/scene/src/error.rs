//! The scene crate's error type.

use thiserror::Error;

/// Everything that can go wrong while reading a scenario or compiling it into
/// problems. An infeasible pose is not an error: it is a result.
#[derive(Debug, Error)]
pub enum SceneError {
    /// A scenario file is not valid. `line`/`column` are 1-based (0 when unknown).
    #[error("{file}:{line}:{column}: {field}{sep}{message}", sep = if field.is_empty() { "" } else { ": " })]
    File {
        /// The scenario file's path.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The field as a path, e.g. `finger[1].mu`.
        field: String,
        /// What is wrong and what would be valid.
        message: String,
    },
    /// A file (scenario or asset) could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The metric refused a compiled problem or the solver failed.
    #[error(transparent)]
    Metric(#[from] grasp_metric::MetricError),
}

impl SceneError {
    /// True when the error is the input's fault (a bad file or a missing
    /// asset) rather than a bug or a solver failure.
    #[must_use]
    pub fn is_bad_input(&self) -> bool {
        match self {
            SceneError::File { .. } | SceneError::Io { .. } => true,
            SceneError::Metric(e) => {
                matches!(e, grasp_metric::MetricError::Invalid { .. } | grasp_metric::MetricError::File { .. })
            }
        }
    }
}

/// A semantic error before it is located in the file: a field path and a message.
#[derive(Debug, Clone)]
pub(crate) struct FieldError {
    pub path: String,
    pub message: String,
}

/// Shorthand for a [`FieldError`].
pub(crate) fn field_err<T>(path: impl Into<String>, message: impl Into<String>) -> Result<T, FieldError> {
    Err(FieldError { path: path.into(), message: message.into() })
}
