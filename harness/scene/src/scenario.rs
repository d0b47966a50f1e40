//! Reading a scenario file: syntax through serde (unknown fields rejected),
//! then every parameter variant built and checked, so that a scenario that
//! loads can be run. Every error names the file, line, column and field.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use grasp_metric::{toml_field_at, toml_locate_field};

use crate::build::build_model;
use crate::error::{FieldError, SceneError};
use crate::file::{ParamValue, ScenarioFile};
use crate::model::SceneModel;
use crate::motion::{poses, MotionPose};
use crate::settings::{OutputSettings, ValidationSettings};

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
    /// Simulation-check settings (read by later stages).
    pub validation: ValidationSettings,
    /// Output settings (read by later stages).
    pub output: OutputSettings,
    text: String,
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
        let file_name = path.display().to_string();
        let file: ScenarioFile = toml::from_str(text).map_err(|e| {
            let (field, line, column) = e.span().map_or((String::new(), 0, 0), |s| toml_field_at(text, s.start));
            SceneError::File { file: file_name.clone(), line, column, field, message: e.message().trim().to_string() }
        })?;
        let locate = |FieldError { path: field, message }: FieldError| {
            let (line, column) = toml_locate_field(text, &field);
            SceneError::File { file: file_name.clone(), line, column, field, message }
        };
        let name = match &file.name {
            Some(n) => n.clone(),
            None => path.file_stem().and_then(|s| s.to_str()).unwrap_or("scenario").to_string(),
        };
        if name.is_empty() || name.contains(['/', '\\']) {
            return Err(locate(FieldError {
                path: "name".into(),
                message: "must be non-empty and contain no '/' (it names the output directory)".into(),
            }));
        }
        let mut constants = BTreeMap::new();
        let mut parameters = Vec::new();
        for (k, v) in &file.parameters {
            let at = format!("parameters.{k}");
            let valid_name = k.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
                && k.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
            if !valid_name {
                return Err(locate(FieldError {
                    path: at,
                    message: "a parameter name is letters, digits and '_' (not starting with a digit)".into(),
                }));
            }
            let values = match v {
                ParamValue::One(x) => vec![*x],
                ParamValue::Many(xs) => xs.clone(),
            };
            if values.is_empty() {
                return Err(locate(FieldError {
                    path: at,
                    message: "an empty list of values: give at least one".into(),
                }));
            }
            if let Some(bad) = values.iter().find(|x| !x.is_finite()) {
                return Err(locate(FieldError { path: at, message: format!("must be finite numbers, got {bad}") }));
            }
            match v {
                ParamValue::One(x) => {
                    constants.insert(k.clone(), *x);
                }
                ParamValue::Many(_) => parameters.push(Parameter { name: k.clone(), values }),
            }
        }
        // file order of the swept parameters (BTreeMap sorted them): recover it from the text
        parameters.sort_by_key(|p| toml_locate_field(text, &format!("parameters.{}", p.name)));
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let mut asset_dirs = vec![base.clone(), base.join("..").join("assets"), PathBuf::from("assets")];
        asset_dirs.push(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets"));
        let mut variants = Vec::new();
        let n_variants: usize = parameters.iter().map(|p| p.values.len()).product();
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
        let ids: Vec<&str> = cases.iter().map(|c| c.id.as_str()).collect();
        let validation = ValidationSettings::from_file(file.validation.as_ref(), n_poses, &ids).map_err(locate)?;
        let output = OutputSettings::from_file(file.output.as_ref());
        let mut scenario = Scenario {
            name,
            path: path.to_path_buf(),
            description: file.description.clone(),
            parameters,
            variants,
            cases,
            validation,
            output,
            text: String::new(),
        };
        scenario.text = text.to_string();
        // every pose of every variant must compile (penetrations, missing contacts)
        for (vi, m) in scenario.variants.iter().enumerate() {
            for pose in scenario.poses(vi) {
                for t in &m.tasks {
                    crate::compile::compile_pose(m, t, &pose)
                        .map_err(|e| locate(FieldError { path: e.field, message: e.message }))?;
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

    /// The 1-based line and column of a field in the scenario's text.
    #[must_use]
    pub fn locate(&self, field: &str) -> (usize, usize) {
        toml_locate_field(&self.text, field)
    }
}
