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
use crate::expr::{referenced_names, Num};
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

/// The derived parameters (`r_tip = "r + 0.002"`) in an order that evaluates
/// each after the parameters it reads; an unknown name or a cycle is an
/// error at the parameter.
fn derived_order(
    all: &BTreeMap<String, ParamValue>,
    derived: &BTreeMap<String, Num>,
    locator: &FieldLocator,
) -> Result<Vec<String>, FieldError> {
    let mut reads = BTreeMap::new();
    for (k, e) in derived {
        let Num::Expr(text) = e else { continue };
        let at = format!("parameters.{k}");
        let names = referenced_names(text).map_err(|m| FieldError { field: at.clone(), message: m })?;
        let mut deps = Vec::new();
        for n in names {
            if n == "pi" && !all.contains_key("pi") {
                continue;
            }
            if !all.contains_key(&n) {
                let known: Vec<&str> = all.keys().map(String::as_str).collect();
                return Err(FieldError {
                    field: at,
                    message: format!("unknown parameter {n:?}; parameters are {known:?} (and pi)"),
                });
            }
            if derived.contains_key(&n) {
                deps.push(n);
            }
        }
        reads.insert(k.as_str(), deps);
    }
    // depth-first, in file order, so that a cycle is reported from its first parameter in the file
    let mut names: Vec<&str> = derived.keys().map(String::as_str).collect();
    names.sort_by_key(|k| locator.offset(&format!("parameters.{k}")));
    let mut order = Vec::new();
    let mut done = std::collections::BTreeSet::new();
    for start in names {
        let mut path: Vec<&str> = Vec::new();
        visit(start, &reads, &mut path, &mut done, &mut order)?;
    }
    return Ok(order);

    fn visit<'a>(
        k: &'a str,
        reads: &BTreeMap<&'a str, Vec<String>>,
        path: &mut Vec<&'a str>,
        done: &mut std::collections::BTreeSet<&'a str>,
        order: &mut Vec<String>,
    ) -> Result<(), FieldError> {
        if done.contains(k) {
            return Ok(());
        }
        if let Some(i) = path.iter().position(|p| *p == k) {
            let mut cycle: Vec<&str> = path[i..].to_vec();
            cycle.push(k);
            return Err(FieldError {
                field: format!("parameters.{}", path[i]),
                message: format!(
                    "derived parameters read each other in a cycle: {} (give one of them a value)",
                    cycle.join(" -> ")
                ),
            });
        }
        path.push(k);
        let (key, deps) = reads.get_key_value(k).expect("every derived parameter is listed");
        for d in deps {
            let (d, _) = reads.get_key_value(d.as_str()).expect("a derived dependency is listed");
            visit(d, reads, path, done, order)?;
        }
        path.pop();
        done.insert(key);
        order.push((*key).to_string());
        Ok(())
    }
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
        let mut derived = BTreeMap::new();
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
                ParamValue::Derived(e) => {
                    derived.insert(k.clone(), Num::Expr(e.clone()));
                    continue;
                }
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
                ParamValue::Derived(_) => {}
            }
        }
        let derived_order = derived_order(&file.parameters, &derived, &locator).map_err(locate)?;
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
            let with = || {
                let vals: Vec<String> =
                    parameters.iter().map(|p| format!("{}={}", p.name, format_value(swept[&p.name]))).collect();
                if vals.is_empty() {
                    String::new()
                } else {
                    format!(" (with {})", vals.join(", "))
                }
            };
            for k in &derived_order {
                let at = format!("parameters.{k}");
                let v = derived[k]
                    .eval(&all)
                    .map_err(|m| locate(FieldError { field: at.clone(), message: m + &with() }))?;
                if !v.is_finite() {
                    return Err(locate(FieldError {
                        field: at,
                        message: format!("must be a finite number, got {v}{}", with()),
                    }));
                }
                all.insert(k.clone(), v);
            }
            let model = build_model(&file, &all, &swept, &asset_dirs).map_err(|mut e| {
                e.message += &with();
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
        // every pose of every variant must compile (penetrations, missing
        // contacts); a chain out of reach is the pose's status, not an error
        for (vi, m) in scenario.variants.iter().enumerate() {
            for pose in scenario.poses(vi) {
                for t in &m.tasks {
                    crate::compile::compile_pose_with_chains(m, t, &pose)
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
