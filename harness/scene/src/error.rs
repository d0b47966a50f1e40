//! The scene crate's error type.

use grasp_metric::LocatedError;
use thiserror::Error;

/// Everything that can go wrong while reading a scenario or compiling it into
/// problems. An infeasible pose is not an error: it is a result.
#[derive(Debug, Error)]
pub enum SceneError {
    /// A scenario file is not valid: its syntax, a field's type or value, a
    /// missing or unusable asset, or a pose that cannot be compiled (a finger
    /// off the surface, a support the object penetrates). Names the file,
    /// the field and, wherever the field is written, its line and column.
    #[error(transparent)]
    File(#[from] LocatedError),
    /// The scenario file itself could not be read (missing, unreadable, not
    /// UTF-8). Assets that cannot be read are [`SceneError::File`] errors at
    /// the field that names them.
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
    /// True when the error is the input's fault (exit code 2) rather than a
    /// bug or a solver failure: a scenario file that is not valid, or one
    /// that cannot be read (the user named it; an I/O error on it is bad
    /// input too), or a compiled problem the metric refuses as invalid
    /// ([`grasp_metric::MetricError::is_bad_input`]).
    #[must_use]
    pub fn is_bad_input(&self) -> bool {
        match self {
            SceneError::File(_) | SceneError::Io { .. } => true,
            SceneError::Metric(e) => e.is_bad_input(),
        }
    }
}

/// A semantic error before it is located in the file: the field's path
/// (`finger[0].mu`) and a message.
#[derive(Debug, Clone)]
pub(crate) struct FieldError {
    pub field: String,
    pub message: String,
}

/// Shorthand for a [`FieldError`].
pub(crate) fn field_err<T>(field: impl Into<String>, message: impl Into<String>) -> Result<T, FieldError> {
    Err(FieldError { field: field.into(), message: message.into() })
}
