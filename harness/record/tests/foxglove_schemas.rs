//! Every `foxglove.*` message of a recorded run is valid against Foxglove's
//! official JSON Schemas (vendored in `schemas/foxglove/`, from
//! `@foxglove/schemas`), and the schema the recorder embeds in the MCAP
//! schema record declares every field the official one requires, with the
//! same JSON type.
//!
//! The validator is a small one written here for the subset of JSON Schema
//! those files use (`type`, `properties`, `required`, `items`, `minimum`,
//! `maximum`, `const`, `oneOf`, `enum`, `contentEncoding`, and the
//! annotations `title`, `description`, `$comment`): it refuses a schema with
//! any other keyword, so a new keyword in an updated vendored file fails the
//! test instead of being ignored.

mod common;

use std::collections::BTreeMap;

use common::*;
use grasp_record::foxglove::*;
use grasp_record::*;
use serde_json::Value;

fn official(name: &str) -> Value {
    let file = match name {
        "foxglove.FrameTransform" => "FrameTransform.json",
        "foxglove.SceneUpdate" => "SceneUpdate.json",
        "foxglove.Log" => "Log.json",
        other => panic!("no vendored schema for {other}"),
    };
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("schemas/foxglove").join(file);
    let schema: Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    assert_eq!(schema["title"], name, "{}", path.display());
    schema
}

fn type_matches(t: &str, v: &Value) -> bool {
    match t {
        "object" => v.is_object(),
        "array" => v.is_array(),
        "string" => v.is_string(),
        "boolean" => v.is_boolean(),
        "null" => v.is_null(),
        "number" => v.is_number(),
        // JSON Schema: a number with no fractional part
        "integer" => v.is_i64() || v.is_u64() || v.as_f64().is_some_and(|x| x.fract() == 0.0),
        other => panic!("unknown JSON Schema type {other}"),
    }
}

fn is_base64(s: &str) -> bool {
    s.len().is_multiple_of(4)
        && s.trim_end_matches('=').bytes().all(|b| b.is_ascii_alphanumeric() || b == b'+' || b == b'/')
        && s.len() - s.trim_end_matches('=').len() <= 2
}

/// Validates `v` against `schema`, pushing one line per violation.
fn validate(schema: &Value, v: &Value, at: &str, errors: &mut Vec<String>) {
    let schema = schema.as_object().unwrap_or_else(|| panic!("{at}: a schema is an object"));
    for (key, rule) in schema {
        match key.as_str() {
            "title" | "description" | "$comment" => {}
            "type" => {
                let types: Vec<&str> = match rule {
                    Value::String(s) => vec![s.as_str()],
                    Value::Array(a) => a.iter().map(|t| t.as_str().unwrap()).collect(),
                    _ => panic!("{at}: bad type {rule}"),
                };
                if !types.iter().any(|t| type_matches(t, v)) {
                    errors.push(format!("{at}: {v} is not of type {rule}"));
                }
            }
            "properties" => {
                if let Some(obj) = v.as_object() {
                    for (name, sub) in rule.as_object().unwrap() {
                        if let Some(x) = obj.get(name) {
                            validate(sub, x, &format!("{at}.{name}"), errors);
                        }
                    }
                }
            }
            "required" => {
                if let Some(obj) = v.as_object() {
                    for name in rule.as_array().unwrap() {
                        let name = name.as_str().unwrap();
                        if !obj.contains_key(name) {
                            errors.push(format!("{at}: required property {name} is missing"));
                        }
                    }
                }
            }
            "items" => {
                if let Some(a) = v.as_array() {
                    for (i, x) in a.iter().enumerate() {
                        validate(rule, x, &format!("{at}[{i}]"), errors);
                    }
                }
            }
            "minimum" => {
                if let (Some(x), Some(m)) = (v.as_f64(), rule.as_f64()) {
                    if x < m {
                        errors.push(format!("{at}: {x} < minimum {m}"));
                    }
                }
            }
            "maximum" => {
                if let (Some(x), Some(m)) = (v.as_f64(), rule.as_f64()) {
                    if x > m {
                        errors.push(format!("{at}: {x} > maximum {m}"));
                    }
                }
            }
            "const" => {
                if !json_eq(v, rule) {
                    errors.push(format!("{at}: {v} is not {rule}"));
                }
            }
            "enum" => {
                if !rule.as_array().unwrap().iter().any(|e| json_eq(v, e)) {
                    errors.push(format!("{at}: {v} is not one of {rule}"));
                }
            }
            "oneOf" => {
                let matching = rule
                    .as_array()
                    .unwrap()
                    .iter()
                    .filter(|sub| {
                        let mut e = Vec::new();
                        validate(sub, v, at, &mut e);
                        e.is_empty()
                    })
                    .count();
                if matching != 1 {
                    errors.push(format!("{at}: {v} matches {matching} of the oneOf alternatives, not 1"));
                }
            }
            "contentEncoding" => {
                assert_eq!(rule, "base64", "{at}: only base64 is known");
                if let Some(s) = v.as_str() {
                    if !is_base64(s) {
                        errors.push(format!("{at}: {s:?} is not base64"));
                    }
                }
            }
            other => panic!("{at}: the validator does not know the keyword {other}; extend it"),
        }
    }
}

/// JSON equality with numbers compared by value (`0` equals `0.0`).
fn json_eq(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => x.as_f64() == y.as_f64(),
        _ => a == b,
    }
}

fn errors_of(schema_name: &str, v: &Value) -> Vec<String> {
    let mut errors = Vec::new();
    validate(&official(schema_name), v, schema_name, &mut errors);
    errors
}

#[test]
fn the_validator_rejects_what_the_official_schema_rejects() {
    let ok = serde_json::json!({
        "timestamp": { "sec": 1, "nsec": 5 },
        "parent_frame_id": "world",
        "child_frame_id": "object",
        "translation": { "x": 0.0, "y": 1, "z": 2.5 },
        "rotation": { "x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0 },
    });
    assert_eq!(errors_of("foxglove.FrameTransform", &ok), Vec::<String>::new());
    let mut bad = ok.clone();
    bad.as_object_mut().unwrap().remove("rotation");
    bad["timestamp"]["nsec"] = serde_json::json!(1_000_000_000u64);
    bad["translation"]["x"] = serde_json::json!("0");
    let e = errors_of("foxglove.FrameTransform", &bad);
    assert_eq!(e.len(), 3, "{e:#?}");
    let deletion = |kind: u64| {
        serde_json::json!({
            "deletions": [{ "timestamp": { "sec": 0, "nsec": 0 }, "type": kind, "id": "" }],
            "entities": [],
        })
    };
    assert!(errors_of("foxglove.SceneUpdate", &deletion(1)).is_empty());
    assert_eq!(errors_of("foxglove.SceneUpdate", &deletion(2)).len(), 1, "type is MATCHING_ID or ALL");
    assert!(is_base64("") && is_base64("Zm9vYg==") && !is_base64("Zm9vYg=") && !is_base64("a b="));
}

/// Issue 15: the recorded `foxglove.ModelPrimitive` lacked `color`, `data`,
/// `media_type`, `override_color` and `scale`, which the official schema requires.
#[test]
fn model_primitive_has_the_five_fields_foxglove_requires() {
    let pose = Pose {
        position: Vector3 { x: 0.0, y: 0.0, z: 0.0 },
        orientation: Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 },
    };
    let mut entity =
        SceneEntity::new(Time::from_ns(1_500_000_000), "world", "model".into(), Duration { sec: 1, nsec: 0 });
    entity.models.push(ModelPrimitive {
        pose,
        scale: Vector3 { x: 1.0, y: 1.0, z: 1.0 },
        color: Color { r: 1.0, g: 0.5, b: 0.0, a: 1.0 },
        override_color: false,
        url: String::new(),
        media_type: "model/gltf-binary".into(),
        data: "Z2xURg==".into(),
    });
    let update = SceneUpdate { deletions: Vec::new(), entities: vec![entity] };
    let v = serde_json::to_value(&update).unwrap();
    assert_eq!(errors_of("foxglove.SceneUpdate", &v), Vec::<String>::new());
    let model = &v["entities"][0]["models"][0];
    for field in ["pose", "scale", "color", "override_color", "url", "media_type", "data"] {
        assert!(model.get(field).is_some(), "{field}");
    }
    // and the embedded schema requires them too
    let embedded: Value = serde_json::from_slice(&messages::schema_json("foxglove.SceneUpdate")).unwrap();
    let model_schema = resolve(&embedded, &embedded["$defs"]["ModelPrimitive"]);
    let required: Vec<&str> =
        model_schema["required"].as_array().unwrap().iter().map(|r| r.as_str().unwrap()).collect();
    for field in ["color", "data", "media_type", "override_color", "scale"] {
        assert!(required.contains(&field), "{field} in {required:?}");
    }
    assert_eq!(model_schema["properties"]["data"]["contentEncoding"], "base64");
}

#[test]
fn every_foxglove_message_of_a_run_is_valid_against_the_official_schema() {
    let (scenario, results) = solve("door_handle.toml");
    let record = with_simulation(RunRecord::from_results(&scenario, &results), 50);
    let bytes = to_mcap_bytes(&record).unwrap();
    let schemas: BTreeMap<&str, Value> = ["foxglove.FrameTransform", "foxglove.SceneUpdate", "foxglove.Log"]
        .into_iter()
        .map(|n| (n, official(n)))
        .collect();
    let mut checked: BTreeMap<String, usize> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let name = m.channel.schema.as_ref().unwrap().name.clone();
        if !name.starts_with("foxglove.") {
            continue;
        }
        let schema = schemas.get(name.as_str()).unwrap_or_else(|| panic!("no official schema vendored for {name}"));
        let v: Value = serde_json::from_slice(&m.data).unwrap();
        let mut errors = Vec::new();
        validate(schema, &v, &m.channel.topic, &mut errors);
        assert!(errors.is_empty(), "{} at {} ns: {errors:#?}", m.channel.topic, m.log_time);
        *checked.entry(m.channel.topic.clone()).or_default() += 1;
    }
    let topics: Vec<&str> = checked.keys().map(String::as_str).collect();
    assert_eq!(topics, ["/scene/forces", "/scene/shapes", "/scene/sim", "/scene/task", "/tf", "/verdicts"]);
    assert!(checked.values().all(|n| *n > 0));
}

/// Follows a schemars `$ref` (`#/$defs/Name`).
fn resolve<'a>(root: &'a Value, node: &'a Value) -> &'a Value {
    match node.get("$ref").and_then(Value::as_str) {
        Some(r) => {
            let name = r.strip_prefix("#/$defs/").unwrap_or_else(|| panic!("unexpected $ref {r}"));
            resolve(root, &root["$defs"][name])
        }
        None => node,
    }
}

fn json_types(node: &Value) -> Vec<String> {
    match &node["type"] {
        Value::String(s) => vec![s.clone()],
        Value::Array(a) => a.iter().map(|t| t.as_str().unwrap().to_string()).collect(),
        _ => Vec::new(),
    }
}

/// Checks that the embedded schema node `ours` declares what the official node requires.
fn covers(root: &Value, official: &Value, ours: &Value, at: &str, errors: &mut Vec<String>) {
    let ours = resolve(root, ours);
    if let Some(one_of) = official.get("oneOf") {
        // an enumeration of integer constants: ours is an integer
        assert!(one_of.as_array().unwrap().iter().all(|alt| alt["const"].is_u64()), "{at}");
        if json_types(ours) != ["integer"] {
            errors.push(format!("{at}: official enumeration of integers, embedded type {:?}", json_types(ours)));
        }
        return;
    }
    let theirs = json_types(official);
    if theirs != json_types(ours) {
        errors.push(format!("{at}: official type {theirs:?}, embedded {:?}", json_types(ours)));
        return;
    }
    if let Some(props) = official.get("properties").and_then(Value::as_object) {
        let our_required: Vec<&str> =
            ours["required"].as_array().map(|r| r.iter().filter_map(Value::as_str).collect()).unwrap_or_default();
        for name in official["required"].as_array().into_iter().flatten().filter_map(Value::as_str) {
            if !our_required.contains(&name) {
                errors.push(format!("{at}: {name} is required by the official schema, not by the embedded one"));
            }
        }
        for (name, sub) in props {
            match ours["properties"].get(name) {
                Some(o) => covers(root, sub, o, &format!("{at}.{name}"), errors),
                None => errors.push(format!("{at}: the embedded schema has no property {name}")),
            }
        }
    }
    if let Some(items) = official.get("items") {
        covers(root, items, &ours["items"], &format!("{at}[]"), errors);
    }
}

#[test]
fn the_embedded_foxglove_schemas_declare_every_official_field() {
    let (scenario, results) = solve("door_handle.toml");
    let record = RunRecord::from_results(&scenario, &results[..1]);
    let bytes = to_mcap_bytes(&record).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let mut seen = Vec::new();
    for schema in summary.schemas.values() {
        if !schema.name.starts_with("foxglove.") {
            continue;
        }
        assert_eq!(schema.encoding, "jsonschema");
        let ours: Value = serde_json::from_slice(&schema.data).unwrap();
        let mut errors = Vec::new();
        covers(&ours, &official(&schema.name), &ours, &schema.name, &mut errors);
        assert!(errors.is_empty(), "{errors:#?}");
        seen.push(schema.name.clone());
    }
    seen.sort();
    assert_eq!(seen, ["foxglove.FrameTransform", "foxglove.Log", "foxglove.SceneUpdate"]);
}

#[test]
fn the_arms_scene_of_a_run_with_manipulators_is_valid_against_the_official_schema() {
    let (scenario, results) = solve("door_handle_arm.toml");
    let record = RunRecord::from_results(&scenario, &results);
    let bytes = to_mcap_bytes(&record).unwrap();
    let schema = official("foxglove.SceneUpdate");
    let mut arms = 0;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.topic != "/scene/arms" {
            continue;
        }
        assert_eq!(m.channel.schema.as_ref().unwrap().name, "foxglove.SceneUpdate");
        let v: Value = serde_json::from_slice(&m.data).unwrap();
        let mut errors = Vec::new();
        validate(&schema, &v, &m.channel.topic, &mut errors);
        assert!(errors.is_empty(), "/scene/arms at {} ns: {errors:#?}", m.log_time);
        arms += 1;
    }
    assert_eq!(arms, record.cases.iter().map(|c| c.poses.len()).sum::<usize>(), "one update per pose");
}
