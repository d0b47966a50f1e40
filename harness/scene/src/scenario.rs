//! Reading a scenario file: syntax through serde (unknown fields rejected,
//! arrays of exactly the length a field takes), then every parameter variant
//! built and checked, so that a scenario that loads can be run. Every error
//! is a [`grasp_metric::LocatedError`] naming the file, line, column and
//! field, located by one [`FieldLocator`]. The limits are in [`crate::limits`].

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use grasp_metric::{FieldLocator, LocatedError};

use crate::build::build_model;
use crate::error::{FieldError, SceneError};
use crate::file::{ParamValue, ScenarioFile};
use crate::limits::{MAX_CASES, MAX_CASE_POSES, MAX_NAME_CHARS};
use crate::model::SceneModel;
use crate::motion::{poses, MotionPose};
use crate::settings::{OutputSettings, ValidationSettings};

/// Why `name` is not a plain file name (it names `OUT/<name>/`), if it is not.
fn plain_name_problem(name: &str) -> Option<String> {
    if name.is_empty() {
        return Some("must not be empty".into());
    }
    if name == "." || name == ".." {
        return Some(format!("{name:?} is not a file name"));
    }
    let n = name.chars().count();
    if n > MAX_NAME_CHARS {
        return Some(format!("must be at most {MAX_NAME_CHARS} characters, got {n}"));
    }
    if let Some(c) = name.chars().find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))) {
        return Some(format!("{c:?} is not allowed: a name is letters, digits, '_', '-' and '.'"));
    }
    None
}

/// A swept parameter: one curve per value.
#[derive(Clone, Debug)]
pub struct Parameter {
    /// Its name.
    pub name: String,
    /// Its values, in file order.
    pub values: Vec<f64>,
}

/// A case: one value of every swept parameter and one task.
#[derive(Clone, Debug)]
pub struct Case {
    /// `x_c=0.05/turn` (parameters in file order, then the task).
    pub id: String,
    /// Index into [`Scenario::variants`].
    pub variant: usize,
    /// Index into the variant's tasks.
    pub task: usize,
}

/// A loaded, checked scenario.
#[derive(Debug)]
pub struct Scenario {
    /// Its name (the file's `name`, or the file stem).
    pub name: String,
    /// The file it came from.
    pub path: PathBuf,
    /// Its description.
    pub description: Option<String>,
    /// The swept parameters (constants are not listed).
    pub parameters: Vec<Parameter>,
    /// One scene per assignment of the swept parameters.
    pub variants: Vec<SceneModel>,
    /// The cases, variants outer, tasks inner.
    pub cases: Vec<Case>,
    /// Simulation-check settings (`[validation]`).
    pub validation: ValidationSettings,
    /// Output settings (`[output]`).
    pub output: OutputSettings,
    /// Where each field is written in the file.
    locator: FieldLocator,
}

/// Formats a parameter value for case ids: the shortest decimal that reads back.
#[must_use]
pub fn format_value(v: f64) -> String {
    format!("{v}")
}

impl Scenario {
    /// Reads and checks a scenario file.
    pub fn load(path: &Path) -> Result<Self, SceneError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| SceneError::Io { path: path.display().to_string(), source })?;
        Self::parse(&text, path)
    }

    /// Parses scenario text; `path` names it in errors and locates assets.
    pub fn parse(text: &str, path: &Path) -> Result<Self, SceneError> {
        let locator = FieldLocator::toml(text);
        let file: ScenarioFile = toml::from_str(text).map_err(|e| locator.toml_error(path, &e))?;
        let locate = |FieldError { field, message }: FieldError| SceneError::File(locator.error(path, field, message));
        let name = match &file.name {
            Some(n) => {
                if let Some(problem) = plain_name_problem(n) {
                    return Err(locate(FieldError {
                        field: "name".into(),
                        message: format!("{problem} (it names the output directory)"),
                    }));
                }
                n.clone()
            }
            None => {
                let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("scenario").to_string();
                if let Some(problem) = plain_name_problem(&stem) {
                    return Err(locate(FieldError {
                        field: "name".into(),
                        message: format!(
                            "the file's stem {stem:?} names the output directory when there is no `name`, and {problem}: give `name`"
                        ),
                    }));
                }
                stem
            }
        };
        let mut constants = BTreeMap::new();
        let mut parameters = Vec::new();
        for (k, v) in &file.parameters {
            let at = format!("parameters.{k}");
            let valid_name = k.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
                && k.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
            if !valid_name {
                return Err(locate(FieldError {
                    field: at,
                    message: "a parameter name is letters, digits and '_' (not starting with a digit)".into(),
                }));
            }
            let values = match v {
                ParamValue::One(x) => vec![*x],
                ParamValue::Many(xs) => xs.clone(),
            };
            if values.is_empty() {
                return Err(locate(FieldError {
                    field: at,
                    message: "an empty list of values: give at least one".into(),
                }));
            }
            if values.len() > MAX_CASES {
                return Err(locate(FieldError {
                    field: at,
                    message: format!(
                        "{} values are more than the {MAX_CASES} cases a scenario may have: sweep fewer values, or split the sweep over several scenario files",
                        values.len()
                    ),
                }));
            }
            for (i, x) in values.iter().enumerate() {
                let at_i = if matches!(v, ParamValue::Many(_)) { format!("{at}[{i}]") } else { at.clone() };
                if !x.is_finite() {
                    return Err(locate(FieldError {
                        field: at_i,
                        message: format!("must be a finite number, got {x}"),
                    }));
                }
                if let Some(j) = values[..i].iter().position(|y| y == x) {
                    return Err(locate(FieldError {
                        field: at_i,
                        message: format!(
                            "{x} is already value {j} of the list: each value gives one case, with one id"
                        ),
                    }));
                }
            }
            match v {
                ParamValue::One(x) => {
                    constants.insert(k.clone(), *x);
                }
                ParamValue::Many(_) => parameters.push(Parameter { name: k.clone(), values }),
            }
        }
        // file order of the swept parameters (BTreeMap sorted them): recover it from the text
        parameters.sort_by_key(|p| locator.offset(&format!("parameters.{}", p.name)));
        let n_variants = parameters.iter().try_fold(1usize, |n, p| n.checked_mul(p.values.len())).unwrap_or(usize::MAX);
        let n_cases = n_variants.saturating_mul(file.task.len().max(1));
        if n_cases > MAX_CASES {
            let counts: Vec<String> = parameters.iter().map(|p| format!("{} ({})", p.name, p.values.len())).collect();
            return Err(locate(FieldError {
                field: "parameters".into(),
                message: format!(
                    "{n_cases} cases ({} value counts x {} tasks) are more than {MAX_CASES}: sweep fewer values, or split the sweep over several scenario files",
                    counts.join(" x "),
                    file.task.len().max(1)
                ),
            }));
        }
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let mut asset_dirs = vec![base.clone(), base.join("..").join("assets"), PathBuf::from("assets")];
        asset_dirs.push(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets"));
        let mut variants = Vec::new();
        for v in 0..n_variants {
            let mut swept = BTreeMap::new();
            let mut rest = v;
            for p in parameters.iter().rev() {
                swept.insert(p.name.clone(), p.values[rest % p.values.len()]);
                rest /= p.values.len();
            }
            let mut all = constants.clone();
            all.extend(swept.clone());
            let model = build_model(&file, &all, &swept, &asset_dirs).map_err(|mut e| {
                if !swept.is_empty() {
                    let vals: Vec<String> =
                        parameters.iter().map(|p| format!("{}={}", p.name, format_value(swept[&p.name]))).collect();
                    e.message = format!("{} (with {})", e.message, vals.join(", "));
                }
                locate(e)
            })?;
            variants.push(model);
        }
        let mut cases = Vec::new();
        for (vi, m) in variants.iter().enumerate() {
            let prefix: Vec<String> =
                parameters.iter().map(|p| format!("{}={}", p.name, format_value(m.params[&p.name]))).collect();
            for (ti, t) in m.tasks.iter().enumerate() {
                let id = if prefix.is_empty() { t.name.clone() } else { format!("{}/{}", prefix.join(","), t.name) };
                cases.push(Case { id, variant: vi, task: ti });
            }
        }
        let n_poses = variants.first().map_or(0, |m| poses(&m.segments, &m.object.world_from_body_start).len());
        if cases.len().saturating_mul(n_poses) > MAX_CASE_POSES {
            return Err(locate(FieldError {
                field: "motion".into(),
                message: format!(
                    "{} cases of {n_poses} poses are {} poses to compile, more than {MAX_CASE_POSES}: use fewer steps or fewer cases",
                    cases.len(),
                    cases.len() * n_poses
                ),
            }));
        }
        let ids: Vec<&str> = cases.iter().map(|c| c.id.as_str()).collect();
        let validation = ValidationSettings::from_file(file.validation.as_ref(), n_poses, &ids).map_err(locate)?;
        let output = OutputSettings::from_file(file.output.as_ref());
        let scenario = Scenario {
            name,
            path: path.to_path_buf(),
            description: file.description.clone(),
            parameters,
            variants,
            cases,
            validation,
            output,
            locator,
        };
        // every pose of every variant must compile (penetrations, missing contacts)
        for (vi, m) in scenario.variants.iter().enumerate() {
            for pose in scenario.poses(vi) {
                for t in &m.tasks {
                    crate::compile::compile_pose(m, t, &pose)
                        .map_err(|e| SceneError::File(scenario.error_at(e.field, e.message)))?;
                }
            }
        }
        Ok(scenario)
    }

    /// The poses of a variant's motion.
    #[must_use]
    pub fn poses(&self, variant: usize) -> Vec<MotionPose> {
        let m = &self.variants[variant];
        poses(&m.segments, &m.object.world_from_body_start)
    }

    /// The scene of a case.
    #[must_use]
    pub fn model(&self, case: &Case) -> &SceneModel {
        &self.variants[case.variant]
    }

    /// The 1-based line and column of a field in the scenario's text (or of
    /// its nearest written ancestor: the table a missing field belongs in);
    /// `None` when the field is not written at all.
    #[must_use]
    pub fn locate(&self, field: &str) -> Option<(usize, usize)> {
        self.locator.locate(field)
    }

    /// An error about `field` of this scenario, located in its file.
    #[must_use]
    pub fn error_at(&self, field: impl Into<String>, message: impl Into<String>) -> LocatedError {
        self.locator.error(&self.path, field, message)
    }
}
