//! A placement written as a scenario file that `harness run` reads as it is:
//! the scenario's own file with the moved fingers' `at` and `approach`
//! replaced, the swept parameters fixed at the planned variant's values, and
//! the asset files it reads (`urdf`, meshes) to be copied beside it under the
//! names it gives them: the file is written elsewhere, and a URDF path may
//! not leave the folder of the scenario that names it.

use std::path::{Path, PathBuf};

use grasp_scene::Scenario;
use toml::{Table, Value};

use crate::error::PlanError;
use crate::planner::PlacedFinger;

fn array3(v: &nalgebra::Vector3<f64>) -> Value {
    Value::Array(v.iter().map(|x| Value::Float(*x)).collect())
}

/// A placement scenario: its text and the asset files it reads, each to be
/// copied to `relative` (a path below the folder the file is written into)
/// from `source`.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacementFile {
    /// The scenario file's text.
    pub text: String,
    /// `(relative, source)`: the assets to copy beside it.
    pub assets: Vec<(PathBuf, PathBuf)>,
}

/// The name an asset gets beside the written file: the scenario's own value,
/// without a leading `../assets/` (where the reader also looks); `None` for
/// a path that climbs elsewhere.
fn beside_name(value: &str) -> Option<PathBuf> {
    let p = Path::new(value);
    let p = p.strip_prefix("../assets").unwrap_or(p);
    let plain = p.components().all(|c| matches!(c, std::path::Component::Normal(_)));
    (plain && p.components().next().is_some()).then(|| p.to_path_buf())
}

/// Asset paths (`file`, `urdf`) relative to the scenario: renamed to where
/// they are copied (`assets`), or made absolute where they climb elsewhere.
fn relocate_assets(v: &mut Value, dirs: &[PathBuf], assets: &mut Vec<(PathBuf, PathBuf)>) {
    match v {
        Value::Table(t) => {
            for (k, x) in t.iter_mut() {
                if let (true, Value::String(s)) = (k == "file" || k == "urdf", &*x) {
                    if !Path::new(s).is_relative() {
                        continue;
                    }
                    let Some(found) = dirs.iter().map(|d| d.join(s.as_str())).find(|p| p.is_file()) else { continue };
                    match beside_name(s) {
                        Some(rel) => {
                            *x = Value::String(rel.display().to_string());
                            if !assets.iter().any(|(r, _)| *r == rel) {
                                assets.push((rel, found));
                            }
                        }
                        None => {
                            let abs = found.canonicalize().unwrap_or(found);
                            *x = Value::String(abs.display().to_string());
                        }
                    }
                } else {
                    relocate_assets(x, dirs, assets);
                }
            }
        }
        Value::Array(a) => a.iter_mut().for_each(|x| relocate_assets(x, dirs, assets)),
        _ => {}
    }
}

/// A scenario file: `scenario` (variant `variant`) with the fingers where
/// `fingers` puts them, named `name`. `header` is written as comment lines at
/// the top. The file runs as it is once its `assets` are copied beside it.
pub fn placement_scenario(
    scenario: &Scenario,
    variant: usize,
    fingers: &[PlacedFinger],
    name: &str,
    header: &str,
) -> Result<PlacementFile, PlanError> {
    let path = &scenario.path;
    let text =
        std::fs::read_to_string(path).map_err(|source| PlanError::Io { path: path.display().to_string(), source })?;
    let mut doc: Table =
        toml::from_str(&text).map_err(|e| scenario.error_at("", format!("cannot be read again: {e}")))?;
    doc.insert("name".into(), Value::String(name.into()));
    let model = &scenario.variants[variant];
    if let Some(Value::Table(params)) = doc.get_mut("parameters") {
        for p in &scenario.parameters {
            params.insert(p.name.clone(), Value::Float(model.params[&p.name]));
        }
    }
    if let Some(Value::Array(list)) = doc.get_mut("finger") {
        for f in fingers.iter().filter(|f| f.moved) {
            let Some(Value::Table(t)) = list.get_mut(f.finger) else { continue };
            t.insert("at".into(), array3(&f.at_m));
            t.insert("approach".into(), array3(&f.approach.into_inner()));
            match f.tangent_hint {
                Some(h) => {
                    t.insert("tangent".into(), array3(&h));
                }
                None => {
                    t.remove("tangent");
                }
            }
        }
    }
    doc.remove("plan");
    // expectations of the planned variant's cases carry over under their new
    // ids (the task's name: the swept parameters are constants now); the other
    // variants' are dropped
    let prefix: Vec<String> = scenario
        .parameters
        .iter()
        .map(|p| format!("{}={}", p.name, grasp_scene::format_value(model.params[&p.name])))
        .collect();
    let rename = |id: &str| -> Option<String> {
        if prefix.is_empty() {
            return Some(id.to_string());
        }
        id.strip_prefix(&format!("{}/", prefix.join(","))).map(str::to_string)
    };
    if let Some(Value::Table(v)) = doc.get_mut("validation") {
        if let Some(Value::Table(cases)) = v.get_mut("expect_cases") {
            let kept: Table = cases.iter().filter_map(|(k, x)| rename(k).map(|n| (n, x.clone()))).collect();
            *cases = kept;
        }
        if let Some(Value::Array(known)) = v.get_mut("known") {
            known.retain_mut(|k| {
                let Some(Value::Array(ids)) = k.get_mut("cases") else { return true };
                let kept: Vec<Value> =
                    ids.iter().filter_map(|i| i.as_str().and_then(rename)).map(Value::String).collect();
                *ids = kept;
                !ids.is_empty()
            });
        }
    }
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let dirs = [base.clone(), base.join("..").join("assets"), PathBuf::from("assets")];
    let mut root = Value::Table(doc);
    let mut assets = Vec::new();
    relocate_assets(&mut root, &dirs, &mut assets);
    let Value::Table(doc) = root else { unreachable!("the root stays a table") };
    let body = toml::to_string(&doc).map_err(|e| scenario.error_at("", format!("cannot be written again: {e}")))?;
    let mut out = String::new();
    for line in header.lines() {
        out.push_str("# ");
        out.push_str(line);
        out.push('\n');
    }
    out.push_str(&body);
    Ok(PlacementFile { text: out, assets })
}

/// A plain file name from a task's name (`+X` -> `plus_X`).
#[must_use]
pub fn file_safe(task: &str) -> String {
    task.chars()
        .map(|c| match c {
            '+' => "plus_".to_string(),
            c if c.is_ascii_alphanumeric() || c == '_' || c == '-' || c == '.' => c.to_string(),
            _ => "_".to_string(),
        })
        .collect()
}
