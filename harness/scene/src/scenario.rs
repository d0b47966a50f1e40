//! Reading a scenario file: syntax through serde (unknown fields rejected,
//! arrays of exactly the length a field takes), then every parameter variant
//! built and checked, so that a scenario that loads can be run. Every error
//! is a [`grasp_metric::LocatedError`] naming the file, line, column and
//! field, located by one [`FieldLocator`]. The limits are in [`crate::limits`].

use std::path::{Path, PathBuf};

use grasp_metric::{FieldLocator, LocatedError};

use crate::build::build_model;
use crate::compile::compile_pose_with_chains;
use crate::error::{field_err, FieldError, SceneError};
use crate::file::ScenarioFile;
use crate::limits::{MAX_CASES, MAX_CASE_POSES, MAX_NAME_CHARS};
use crate::model::SceneModel;
use crate::motion::{poses, MotionPose};
use crate::parameters::{format_value, Parameter, Sweep};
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
        let name = scenario_name(&file, path).map_err(locate)?;
        let sweep = Sweep::read(&file.parameters, &locator).map_err(locate)?;
        let n_variants = sweep.variants();
        check_case_count(&sweep, n_variants, file.task.len().max(1)).map_err(locate)?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        // where `urdf = ...` and meshes are looked up (docs/scenario-format.md):
        // next to the file, in `../assets/` beside its folder, in `./assets/`
        let asset_dirs = vec![base.clone(), base.join("..").join("assets"), PathBuf::from("assets")];
        let mut variants = Vec::new();
        for v in 0..n_variants {
            let (swept, all) = sweep.variant(v).map_err(locate)?;
            let model = build_model(&file, &all, &swept, &asset_dirs).map_err(|mut e| {
                e.message += &sweep.with(&swept);
                locate(e)
            })?;
            variants.push(model);
        }
        let parameters = sweep.parameters;
        let cases = cases_of(&parameters, &variants);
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
        // every pose of every variant must compile (penetrations, missing
        // contacts); a chain out of reach is the pose's status, not an error
        for (vi, m) in scenario.variants.iter().enumerate() {
            for pose in scenario.poses(vi) {
                for t in &m.tasks {
                    compile_pose_with_chains(m, t, &pose)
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

    /// The fields in degrees (`..._deg`) whose expression uses `pi`, with
    /// the expression, as the file writes them (`validate` warns about them).
    #[must_use]
    pub fn degrees_with_pi(&self) -> Vec<(String, String)> {
        let names_pi = |e: &str| e.split(|c: char| !(c.is_alphanumeric() || c == '_')).any(|w| w == "pi");
        self.locator
            .written_values()
            .filter(|(path, _)| path.ends_with("_deg"))
            .filter_map(|(path, raw)| {
                let expression = raw.strip_prefix(['"', '\''])?.strip_suffix(['"', '\''])?;
                names_pi(expression).then(|| (path.to_string(), expression.to_string()))
            })
            .collect()
    }

    /// An error about `field` of this scenario, located in its file.
    #[must_use]
    pub fn error_at(&self, field: impl Into<String>, message: impl Into<String>) -> LocatedError {
        self.locator.error(&self.path, field, message)
    }
}

/// The scenario's name: its `name`, else the file's stem, either a plain file name.
fn scenario_name(file: &ScenarioFile, path: &Path) -> Result<String, FieldError> {
    if let Some(n) = &file.name {
        return match plain_name_problem(n) {
            Some(problem) => field_err("name", format!("{problem} (it names the output directory)")),
            None => Ok(n.clone()),
        };
    }
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("scenario").to_string();
    match plain_name_problem(&stem) {
        Some(problem) => field_err(
            "name",
            format!(
                "the file's stem {stem:?} names the output directory when there is no `name`, and {problem}: give `name`"
            ),
        ),
        None => Ok(stem),
    }
}

/// At most [`MAX_CASES`] cases: `n_variants` assignments times `n_tasks` tasks.
fn check_case_count(sweep: &Sweep, n_variants: usize, n_tasks: usize) -> Result<(), FieldError> {
    let n_cases = n_variants.saturating_mul(n_tasks);
    if n_cases <= MAX_CASES {
        return Ok(());
    }
    let counts: Vec<String> = sweep.parameters.iter().map(|p| format!("{} ({})", p.name, p.values.len())).collect();
    field_err(
        "parameters",
        format!(
            "{n_cases} cases ({} value counts x {n_tasks} tasks) are more than {MAX_CASES}: sweep fewer values, or split the sweep over several scenario files",
            counts.join(" x ")
        ),
    )
}

/// The cases, variants outer, tasks inner: `x_c=0.05/turn`.
fn cases_of(parameters: &[Parameter], variants: &[SceneModel]) -> Vec<Case> {
    let mut cases = Vec::new();
    for (vi, m) in variants.iter().enumerate() {
        let prefix: Vec<String> =
            parameters.iter().map(|p| format!("{}={}", p.name, format_value(m.params[&p.name]))).collect();
        for (ti, t) in m.tasks.iter().enumerate() {
            let id = if prefix.is_empty() { t.name.clone() } else { format!("{}/{}", prefix.join(","), t.name) };
            cases.push(Case { id, variant: vi, task: ti });
        }
    }
    cases
}
