//! The crate's one error type.

use grasp_io::IoError;

/// What can go wrong writing (or, for `merge`, reading) outputs.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// A file or folder could not be written or read; names it.
    // its own message (not transparent): the file error stays in the error's
    // chain, where the binary finds it however deep it is wrapped
    #[error("{0}")]
    Io(#[from] IoError),
    /// The pipeline failed (a scenario, a pose, a solve).
    #[error(transparent)]
    Pipeline(#[from] grasp_pipeline::PipelineError),
    /// A scenario could not be read back (a written placement).
    #[error(transparent)]
    Scene(#[from] grasp_scene::SceneError),
    /// Planning failed.
    #[error(transparent)]
    Plan(#[from] grasp_plan::PlanError),
    /// A recording could not be written or read.
    #[error(transparent)]
    Record(#[from] grasp_record::RecordError),
    /// A Rerun recording could not be written.
    #[cfg(feature = "rerun")]
    #[error(transparent)]
    Rerun(#[from] grasp_rerun::RerunError),
    /// A plot could not be drawn (a bug).
    #[error("drawing {file}: {message}")]
    Draw {
        /// The picture.
        file: String,
        /// The backend's message.
        message: String,
    },
    /// A report could not be serialised (a bug).
    #[error("serialising {what}: {source}")]
    Json {
        /// What was being written.
        what: &'static str,
        /// The cause.
        #[source]
        source: serde_json::Error,
    },
    /// An input that is not what it must be (the shards given to `merge`, a
    /// damaged shard file): the message names the file or folder and says
    /// what would be valid.
    #[error("{message}")]
    BadInput {
        /// What is wrong.
        message: String,
    },
}

impl OutputError {
    /// A bad-input error with this message.
    pub fn bad(message: impl Into<String>) -> Self {
        OutputError::BadInput { message: message.into() }
    }

    /// A serialisation error (a bug).
    pub fn json(what: &'static str) -> impl FnOnce(serde_json::Error) -> Self {
        move |source| OutputError::Json { what, source }
    }

    /// True when the error is the input's fault (exit code 2); everything
    /// else (a file that cannot be written, a bug) is internal (exit code 3).
    #[must_use]
    pub fn is_bad_input(&self) -> bool {
        match self {
            OutputError::BadInput { .. } => true,
            OutputError::Pipeline(e) => e.is_bad_input(),
            OutputError::Scene(e) => e.is_bad_input(),
            OutputError::Plan(e) => e.is_bad_input(),
            OutputError::Record(e) => grasp_pipeline::is_bad_input(e),
            _ => false,
        }
    }
}
