//! Candidates: a placement of some of the scenario's fingers, from a
//! candidates file (docs/plan.md) or from the sampler.
//!
//! The file is JSON: a list of `{"id": "...", "fingers": {"c1": {"at": [x,
//! y, z], "approach": [nx, ny, nz]}, ...}}`, positions in `{b}` at the start
//! of the motion (m), `approach` (into the object) optional. Every error
//! names the file, the field (`[3].fingers.c1.at[2]`), its line and column,
//! and what would be valid.

use std::collections::BTreeSet;
use std::path::Path;

use grasp_metric::{FieldLocator, LocatedError};
use grasp_scene::SceneModel;
use nalgebra::{Unit, Vector3};
use serde_json::Value;

use crate::error::PlanError;

/// Where one finger touches: a point of the surface and, optionally, the
/// direction it pushes.
#[derive(Clone, Debug, PartialEq)]
pub struct FingerPlacement {
    /// Index into [`SceneModel::fingers`].
    pub finger: usize,
    /// The point on the surface, `{b}` at the start of the motion, m.
    pub at_m: Vector3<f64>,
    /// The direction the finger pushes, into the object, `{b}`; `None`: minus
    /// the surface's outward normal at `at_m`.
    pub approach: Option<Unit<Vector3<f64>>>,
}

/// A candidate grasp: the fingers it places (the others keep the scenario's
/// placement).
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// Its id (from the file, or `s<k>` for the `k`-th sample).
    pub id: String,
    /// The fingers it places, in the scenario's finger order.
    pub fingers: Vec<FingerPlacement>,
}

/// At most this many characters in a candidate's id.
pub const MAX_ID_CHARS: usize = 100;

/// Reads a candidates file against the scene whose fingers it places.
pub fn read_candidates(path: &Path, model: &SceneModel) -> Result<Vec<Candidate>, PlanError> {
    let text =
        std::fs::read_to_string(path).map_err(|source| PlanError::Io { path: path.display().to_string(), source })?;
    parse_candidates(&text, path, model)
}

/// A field and what is wrong with it, located by the caller.
type Bad = (String, String);

/// Parses candidates text; `path` names it in errors.
pub fn parse_candidates(text: &str, path: &Path, model: &SceneModel) -> Result<Vec<Candidate>, PlanError> {
    let value: Value = serde_json::from_str(text).map_err(|e| {
        LocatedError::new(path, "", format!("not valid JSON: {e}")).at(e.line().max(1), e.column().max(1))
    })?;
    let locator = FieldLocator::json(text);
    let err = |(field, message): Bad| PlanError::File(locator.error(path, field, message));
    let Value::Array(list) = value else {
        return Err(err((
            String::new(),
            "must be a list of candidates: [{\"id\": \"...\", \"fingers\": {\"c1\": {\"at\": [x, y, z]}}}, ...]".into(),
        )));
    };
    if list.len() > grasp_scene::limits::MAX_PLAN_CANDIDATES {
        return Err(err((
            String::new(),
            format!(
                "{} candidates are more than {}: split the file",
                list.len(),
                grasp_scene::limits::MAX_PLAN_CANDIDATES
            ),
        )));
    }
    let names: Vec<&str> = model.fingers.iter().map(|f| f.contact.name.as_str()).collect();
    let mut ids = BTreeSet::new();
    let mut out = Vec::with_capacity(list.len());
    for (i, c) in list.iter().enumerate() {
        out.push(candidate(c, &format!("[{i}]"), model, &names, &mut ids).map_err(err)?);
    }
    Ok(out)
}

/// Candidate `at` of the list: an id not in `ids` yet, and its fingers' placements.
fn candidate(
    c: &Value,
    at: &str,
    model: &SceneModel,
    names: &[&str],
    ids: &mut BTreeSet<String>,
) -> Result<Candidate, Bad> {
    let at = at.to_string();
    let Value::Object(obj) = c else {
        return Err((at, "a candidate is an object {\"id\": ..., \"fingers\": {...}}".into()));
    };
    if let Some(k) = obj.keys().find(|k| *k != "id" && *k != "fingers") {
        return Err((format!("{at}.{k}"), format!("unknown field {k:?}; a candidate has `id` and `fingers`")));
    }
    let id = match obj.get("id") {
        Some(Value::String(s)) => s.clone(),
        Some(_) => return Err((format!("{at}.id"), "must be a string".into())),
        None => return Err((at, "needs an `id` (a string, unique in the file)".into())),
    };
    let problem = if id.is_empty() {
        Some("must not be empty".to_string())
    } else if id.chars().count() > MAX_ID_CHARS {
        Some(format!("must be at most {MAX_ID_CHARS} characters"))
    } else if id.chars().any(|ch| ch.is_control() || ch == ',' || ch == '"') {
        Some("must not contain control characters, commas or quotes (it is a column of candidates.csv.gz)".into())
    } else {
        None
    };
    if let Some(p) = problem {
        return Err((format!("{at}.id"), format!("{p}, got {id:?}")));
    }
    if !ids.insert(id.clone()) {
        return Err((format!("{at}.id"), format!("{id:?} is the id of an earlier candidate: ids are unique")));
    }
    let Some(Value::Object(fingers)) = obj.get("fingers") else {
        let field = if obj.contains_key("fingers") { format!("{at}.fingers") } else { at };
        return Err((
            field,
            format!(
                "needs `fingers`: an object naming fingers of the scenario ({names:?}), each {{\"at\": [x, y, z]}}"
            ),
        ));
    };
    let mut placed = Vec::new();
    for (name, f) in fingers {
        placed.push(placement(f, name, &format!("{at}.fingers.{name}"), &id, model, names)?);
    }
    placed.sort_by_key(|p| p.finger);
    Ok(Candidate { id, fingers: placed })
}

/// Finger `name` of candidate `id` (field `fat`): `at` and an optional `approach`.
fn placement(
    f: &Value,
    name: &str,
    fat: &str,
    id: &str,
    model: &SceneModel,
    names: &[&str],
) -> Result<FingerPlacement, Bad> {
    let fat = fat.to_string();
    let Some(finger) = names.iter().position(|n| *n == name) else {
        return Err((fat, format!("candidate {id:?}: no finger {name:?} in the scenario; fingers are {names:?}")));
    };
    if model.fingers[finger].manipulator.is_some() {
        return Err((
            fat,
            format!(
                "candidate {id:?}: finger {name:?} is held by a manipulator, whose chain is solved for its own contact: plan cannot move it"
            ),
        ));
    }
    let Value::Object(fo) = f else {
        return Err((fat, format!("candidate {id:?}: a finger is {{\"at\": [x, y, z], \"approach\": [nx, ny, nz]}}")));
    };
    if let Some(k) = fo.keys().find(|k| *k != "at" && *k != "approach") {
        return Err((
            format!("{fat}.{k}"),
            format!("candidate {id:?}: unknown field {k:?}; a finger has `at` and `approach`"),
        ));
    }
    let Some(at_v) = fo.get("at") else {
        return Err((fat, format!("candidate {id:?}: needs `at`, the point it touches in {{b}}, m")));
    };
    let at_m = vec3(at_v).map_err(|m| (format!("{fat}.at"), format!("candidate {id:?}: {m}")))?;
    if let Some(k) = (0..3).find(|&k| at_m[k].abs() > grasp_scene::limits::MAX_COORDINATE_M) {
        return Err((
            format!("{fat}.at[{k}]"),
            format!("candidate {id:?}: must be within ±{} m, got {}", grasp_scene::limits::MAX_COORDINATE_M, at_m[k]),
        ));
    }
    let approach = match fo.get("approach") {
        None | Some(Value::Null) => None,
        Some(a) => {
            let v = vec3(a).map_err(|m| (format!("{fat}.approach"), format!("candidate {id:?}: {m}")))?;
            Some(grasp_metric::unit_direction(v).map_err(|_| {
                (format!("{fat}.approach"), format!("candidate {id:?}: must be a nonzero direction, got {v:?}"))
            })?)
        }
    };
    Ok(FingerPlacement { finger, at_m, approach })
}

fn vec3(v: &Value) -> Result<Vector3<f64>, String> {
    let Value::Array(a) = v else { return Err("must be a list of three numbers [x, y, z]".into()) };
    if a.len() != 3 {
        return Err(format!("must have exactly 3 entries, got {}", a.len()));
    }
    let mut out = Vector3::zeros();
    for (k, x) in a.iter().enumerate() {
        match x.as_f64() {
            Some(f) if f.is_finite() => out[k] = f,
            _ => return Err(format!("entry {k} must be a finite number, got {x}")),
        }
    }
    Ok(out)
}
