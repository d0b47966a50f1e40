//! The library crates' errors as Python exceptions: bad input (what the CLI
//! exits 2 for) is `grasp_harness.InputError`, a `ValueError` carrying the
//! CLI's message and its `file`, `line`, `column` and `field`; everything
//! else is `grasp_harness.InternalError` (a bug, or an output that could not
//! be written).

use grasp_metric::{LocatedError, MetricError};
use grasp_pipeline::PipelineError;
use grasp_plan::PlanError;
use grasp_scene::SceneError;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyType;

use crate::batch::BatchError;

static INPUT_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static INTERNAL_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();

/// What went wrong, before it is a Python exception.
#[derive(Debug)]
pub(crate) enum Failure {
    /// Bad input: the CLI's message and where.
    Input {
        /// The whole message, as the CLI prints it after `error: `.
        message: String,
        /// The file, when the input is one (or `<dict>`, `<text>`).
        file: Option<String>,
        /// 1-based line and column, when known.
        place: Option<(usize, usize)>,
        /// The field or the array (with its index).
        field: Option<String>,
    },
    /// A bug.
    Internal(String),
}

impl Failure {
    /// An error at a place in a file.
    pub(crate) fn located(le: &LocatedError) -> Self {
        Failure::Input {
            message: le.to_string(),
            file: Some(le.file.display().to_string()),
            place: le.is_located().then_some((le.line, le.column)),
            field: (!le.field.is_empty()).then(|| le.field.clone()),
        }
    }

    fn plain(message: String, file: Option<String>, field: Option<String>) -> Self {
        Failure::Input { message, file, place: None, field }
    }

    /// A problem or problem file the metric refused.
    pub(crate) fn metric(e: &MetricError) -> Self {
        match e {
            MetricError::File(le) => Self::located(le),
            MetricError::Invalid { field, .. } => Self::plain(e.to_string(), None, Some(field.clone())),
            MetricError::Io { path, .. } => Self::plain(e.to_string(), Some(path.clone()), None),
            _ => Failure::Internal(e.to_string()),
        }
    }

    /// A scenario that could not be read or compiled.
    pub(crate) fn scene(e: &SceneError) -> Self {
        match e {
            SceneError::File(le) => Self::located(le),
            SceneError::Io { path, .. } => Self::plain(e.to_string(), Some(path.clone()), None),
            SceneError::Metric(m) => Self::metric(m),
        }
    }

    /// The pipeline's errors, classified as the CLI classifies them.
    pub(crate) fn pipeline(e: &PipelineError) -> Self {
        match e {
            PipelineError::Scene(s) => Self::scene(s),
            PipelineError::Metric(m) => Self::metric(m),
            PipelineError::Request { what, .. } => Self::plain(e.to_string(), None, Some(what.clone())),
            other if other.is_bad_input() => Self::plain(other.to_string(), None, None),
            other => Failure::Internal(other.to_string()),
        }
    }

    /// The planner's errors.
    pub(crate) fn plan(e: &PlanError) -> Self {
        match e {
            PlanError::File(le) => Self::located(le),
            PlanError::Io { path, .. } => Self::plain(e.to_string(), Some(path.clone()), None),
            PlanError::Scene(s) => Self::scene(s),
            PlanError::Metric(m) => Self::metric(m),
        }
    }

    /// A batch whose arrays do not fit.
    pub(crate) fn batch(e: &BatchError) -> Self {
        Self::plain(e.to_string(), None, Some(e.field.clone()))
    }

    /// The Python exception.
    pub(crate) fn into_err(self) -> PyErr {
        match self {
            Failure::Input { message, file, place, field } => Python::attach(|py| {
                let class = match INPUT_ERROR.import(py, "grasp_harness._errors", "InputError") {
                    Ok(c) => c,
                    Err(e) => return e,
                };
                let (line, column) = place.unzip();
                match class.call1((message, file, line, column, field)) {
                    Ok(instance) => PyErr::from_value(instance),
                    Err(e) => e,
                }
            }),
            Failure::Internal(message) => internal_error(message),
        }
    }
}

impl From<Failure> for PyErr {
    fn from(f: Failure) -> Self {
        f.into_err()
    }
}

/// `grasp_harness.InputError(message, field=field)`.
pub(crate) fn input_error(message: impl Into<String>, field: Option<&str>) -> PyErr {
    Failure::Input { message: message.into(), file: None, place: None, field: field.map(str::to_string) }.into_err()
}

/// `grasp_harness.InternalError(message)`.
pub(crate) fn internal_error(message: impl Into<String>) -> PyErr {
    let message = message.into();
    Python::attach(|py| match INTERNAL_ERROR.import(py, "grasp_harness._errors", "InternalError") {
        Ok(class) => match class.call1((message,)) {
            Ok(instance) => PyErr::from_value(instance),
            Err(e) => e,
        },
        Err(_) => PyRuntimeError::new_err(message),
    })
}
