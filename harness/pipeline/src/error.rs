//! The pipeline's error type, and the one rule that tells bad input (exit
//! code 2) from an internal error (exit code 3) for every command.

use std::path::PathBuf;

use thiserror::Error;

/// Everything that can go wrong in the pipeline. An infeasible grasp or a
/// failed simulation check is a result, never an error.
#[derive(Debug, Error)]
pub enum PipelineError {
    /// A scenario could not be read, or a pose could not be compiled.
    #[error(transparent)]
    Scene(#[from] grasp_scene::SceneError),
    /// The metric refused a problem or its solver failed.
    #[error(transparent)]
    Metric(#[from] grasp_metric::MetricError),
    /// The simulation could not be set up (not a failed check: that is a verdict).
    #[error("simulation: {0}")]
    Sim(#[from] grasp_sim::SimError),
    /// A shape the simulation cannot represent.
    #[error("simulation: {0}")]
    Unsimulable(String),
    /// A request that does not fit the scenario (a case id, a pose index,
    /// wrench axes): `what` names the option.
    #[error("{what}: {message}")]
    Request {
        /// The option or argument, e.g. `--case`.
        what: String,
        /// What is wrong and what would be valid.
        message: String,
    },
    /// An input that is not there or not what it must be (a missing scenario
    /// file, a folder without scenarios, two scenarios of one name): the
    /// message names the file and says what would be valid.
    #[error("{message}")]
    Input {
        /// What is wrong.
        message: String,
    },
    /// A file could not be written; names it.
    // its own message (not transparent): the file error stays in the error's
    // chain, where the binary finds it however deep it is wrapped
    #[error("{0}")]
    Write(#[from] grasp_io::IoError),
    /// A golden baseline file is malformed.
    #[error("{}:{line}: {message}", file.display())]
    Golden {
        /// The golden file.
        file: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong and what would be valid.
        message: String,
    },
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The path.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A report could not be serialised (a bug).
    #[error("serialising {what}: {source}")]
    Json {
        /// What was being written.
        what: &'static str,
        /// The underlying error.
        #[source]
        source: serde_json::Error,
    },
    /// A recording could not be written.
    #[error(transparent)]
    Record(#[from] grasp_record::RecordError),
}

impl PipelineError {
    /// A request error for option `what`.
    pub fn request(what: impl Into<String>, message: impl Into<String>) -> Self {
        PipelineError::Request { what: what.into(), message: message.into() }
    }

    /// True when the error is the input's fault (a bad scenario, problem or
    /// golden file, a missing input, a request that does not fit): exit code 2.
    /// Everything else (solver failures, outputs that cannot be written,
    /// serialisation) is internal: exit code 3.
    #[must_use]
    pub fn is_bad_input(&self) -> bool {
        match self {
            PipelineError::Scene(e) => e.is_bad_input(),
            PipelineError::Metric(e) => metric_is_bad_input(e),
            PipelineError::Request { .. }
            | PipelineError::Input { .. }
            | PipelineError::Golden { .. }
            | PipelineError::Unsimulable(_) => true,
            PipelineError::Sim(grasp_sim::SimError::Invalid { .. }) => true,
            PipelineError::Sim(_) | PipelineError::Io { .. } | PipelineError::Write(_) | PipelineError::Json { .. } => {
                false
            }
            PipelineError::Record(e) => record_is_bad_input(e),
        }
    }
}

fn metric_is_bad_input(e: &grasp_metric::MetricError) -> bool {
    use grasp_metric::MetricError;
    matches!(e, MetricError::Invalid { .. } | MetricError::File { .. } | MetricError::Io { .. })
}

/// Reading a log that is not MCAP is the input's fault; failing to write one
/// is not (`harness replay` classifies its own read errors).
fn record_is_bad_input(e: &grasp_record::RecordError) -> bool {
    matches!(e, grasp_record::RecordError::NotMcap { .. })
}

/// The one classification of every command's errors: true when some error in
/// the chain of `err` is the input's fault (see [`PipelineError::is_bad_input`];
/// the stage crates' errors are classified the same way wherever they appear).
#[must_use]
pub fn is_bad_input(err: &(dyn std::error::Error + 'static)) -> bool {
    let mut next = Some(err);
    while let Some(e) = next {
        if let Some(p) = e.downcast_ref::<PipelineError>() {
            return p.is_bad_input();
        }
        if let Some(s) = e.downcast_ref::<grasp_scene::SceneError>() {
            return s.is_bad_input();
        }
        if let Some(m) = e.downcast_ref::<grasp_metric::MetricError>() {
            return metric_is_bad_input(m);
        }
        if let Some(r) = e.downcast_ref::<grasp_record::RecordError>() {
            return record_is_bad_input(r);
        }
        next = e.source();
    }
    false
}
