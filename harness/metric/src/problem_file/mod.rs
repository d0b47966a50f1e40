//! The problem file of docs/problem-format.md (TOML, or JSON with the same fields):
//! reading with errors that name the file, line, column and field (a
//! [`LocatedError`], located by [`FieldLocator`]), and writing (what
//! `harness run --dump-problems` produces).
//!
//! Environment contacts may state their mode (`mode`, `slip`; docs/contact-modes.md), or `[task] modes = "from_twist"` derives them from `twist` (or the
//! task's default twist) with [`crate::modes_from_twist`]; `sfce` contacts
//! may carry the torsion cap `sigma`.
//!
//! Arrays have exactly the length the field takes, in TOML as in JSON.
//! Directions (`task.direction`, `normal`, `tangent`) are normalised without
//! overflow, so `[0, 0, 1e160]` reads as `[0, 0, 1]`; a zero or non-finite
//! direction is an error at its field.

//!
//! # Files
//! `types` (the file's serde form, from which the JSON Schema is generated),
//! `read` (that form checked and turned into a [`GraspProblem`]), `write`
//! (a problem back into that form, [`problem_to_toml`]). This file holds the
//! entry points.

mod read;
mod types;
mod write;

use std::path::Path;

use crate::error::MetricError;
use crate::located::{FieldLocator, LocatedError};
use crate::problem::GraspProblem;

use read::FieldError;
use types::FileProblem;

pub use write::problem_to_toml;

/// The syntax of a problem file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProblemFormat {
    /// TOML (the default).
    Toml,
    /// JSON with the same fields.
    Json,
}

impl ProblemFormat {
    /// JSON for a `.json` extension, TOML otherwise.
    #[must_use]
    pub fn from_path(path: &Path) -> Self {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("json") => ProblemFormat::Json,
            _ => ProblemFormat::Toml,
        }
    }
}

/// A problem file (docs/problem-format.md), TOML or JSON.
/// The JSON Schema (2020-12) of a problem file in its JSON form (a TOML
/// problem file is the same document), generated from the reader's types;
/// committed as `harness/metric/schema/problem.schema.json`. The reader
/// checks more than the schema can say (units, ranges, lengths of `e`).
#[must_use]
pub fn problem_schema() -> String {
    let schema = schemars::schema_for!(FileProblem);
    serde_json::to_string_pretty(&schema).expect("a schema serialises") + "\n"
}

/// Reads a problem file (TOML, or JSON for a `.json` extension).
pub fn read_problem(path: &Path) -> Result<GraspProblem, MetricError> {
    let text =
        std::fs::read_to_string(path).map_err(|source| MetricError::Io { path: path.display().to_string(), source })?;
    parse_problem(&text, &path.display().to_string(), ProblemFormat::from_path(path))
}

/// Parses a problem from text; `file` names it in errors. Every error about
/// the text is a [`MetricError::File`] that names the file, the field and,
/// wherever the field (or the table it is missing from) is written, its line
/// and column, in TOML as in JSON.
pub fn parse_problem(text: &str, file: &str, format: ProblemFormat) -> Result<GraspProblem, MetricError> {
    let path = Path::new(file);
    let locator = match format {
        ProblemFormat::Toml => FieldLocator::toml(text),
        ProblemFormat::Json => FieldLocator::json(text),
    };
    let parsed: FileProblem = match format {
        ProblemFormat::Toml => toml::from_str(text).map_err(|e| locator.toml_error(path, &e))?,
        ProblemFormat::Json => serde_json::from_str(text).map_err(|e| {
            // serde_json's message ends in " at line L column C": the place goes in front instead
            let message = e.to_string();
            let message = message.rsplit_once(" at line ").map_or(message.as_str(), |(m, _)| m).to_string();
            let offset = locator.offset_of(e.line(), e.column());
            let (line, column) = locator.line_col(offset);
            LocatedError::new(path, locator.field_at(offset), message).at(line, column)
        })?,
    };
    let problem = parsed.into_problem().map_err(|FieldError { field, message }| locator.error(path, field, message))?;
    problem.validate().map_err(|e| match e {
        MetricError::Invalid { field, message } => MetricError::File(locator.error(path, field, message)),
        other => other,
    })?;
    Ok(problem)
}
