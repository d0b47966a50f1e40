//! The published JSON Schema of `results.json`
//! (`harness/pipeline/schema/results.schema.json`): generated from the report
//! types, committed, and every bundled scenario's report valid against it.
//! Regenerate after changing a report type with
//! `HARNESS_BLESS_SCHEMA=1 cargo test --release -p grasp-pipeline --test schema`.

use std::path::PathBuf;

use grasp_pipeline::{evaluate_scenario, results_schema, EvaluateOptions, RecordingReport};
use grasp_scene::Scenario;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn committed_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("schema/results.schema.json")
}

#[test]
fn the_committed_schema_is_the_one_the_report_types_generate() {
    let generated = results_schema();
    if std::env::var_os("HARNESS_BLESS_SCHEMA").is_some() {
        std::fs::write(committed_path(), &generated).unwrap();
    }
    let committed = std::fs::read_to_string(committed_path()).unwrap_or_default();
    assert!(
        committed == generated,
        "harness/pipeline/schema/results.schema.json is stale: regenerate it with \
         HARNESS_BLESS_SCHEMA=1 cargo test --release -p grasp-pipeline --test schema"
    );
}

#[test]
fn every_bundled_scenarios_results_json_is_valid_against_the_committed_schema() {
    let schema: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(committed_path()).unwrap()).unwrap();
    let validator = jsonschema::validator_for(&schema).expect("a valid JSON Schema");
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 6, "{files:?}");
    for file in files {
        let scenario = Scenario::load(&file).unwrap();
        let evaluation = evaluate_scenario(&scenario, &EvaluateOptions::default()).unwrap();
        let text = evaluation.report(RecordingReport::written()).to_json().unwrap();
        let value: serde_json::Value = serde_json::from_str(&text).unwrap();
        let errors: Vec<String> =
            validator.iter_errors(&value).take(5).map(|e| format!("{} at {}", e, e.instance_path)).collect();
        assert!(errors.is_empty(), "{}: {errors:#?}", file.display());
        // docs/outputs.md's fields keep their names and meaning
        let case = &value["cases"][0];
        for key in ["id", "params", "task", "poses", "global"] {
            assert!(case.get(key).is_some(), "{}: cases[0].{key}", file.display());
        }
        for key in ["index", "s", "eta", "status", "solve_us"] {
            assert!(case["poses"][0].get(key).is_some(), "{}: poses[0].{key}", file.display());
        }
        for key in ["eta", "status", "argmin"] {
            assert!(case["global"].get(key).is_some(), "{}: global.{key}", file.display());
        }
    }
}

/// A report that breaks the schema is caught: the schema is not vacuous.
#[test]
fn a_report_with_a_wrong_status_is_invalid() {
    let schema: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(committed_path()).unwrap()).unwrap();
    let validator = jsonschema::validator_for(&schema).unwrap();
    let scenario = Scenario::load(&root().join("scenarios/drawer.toml")).unwrap();
    let evaluation = evaluate_scenario(&scenario, &EvaluateOptions::metric_only()).unwrap();
    let mut value: serde_json::Value =
        serde_json::from_str(&evaluation.report(RecordingReport::disabled()).to_json().unwrap()).unwrap();
    assert!(validator.is_valid(&value));
    value["cases"][0]["poses"][0]["status"] = "optimus".into();
    assert!(!validator.is_valid(&value));
    value["cases"][0]["poses"][0]["status"] = "optimal".into();
    value["cases"][0]["global"]["argmin"] = "zero".into();
    assert!(!validator.is_valid(&value));
}

/// A report with gradients (`harness run --gradients`) is valid too, and a
/// gradient of the wrong shape is not.
#[test]
fn a_report_with_gradients_is_valid() {
    let schema: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(committed_path()).unwrap()).unwrap();
    let validator = jsonschema::validator_for(&schema).unwrap();
    for name in ["door_handle.toml", "screwdriver.toml", "pinch_hand.toml"] {
        let scenario = Scenario::load(&root().join("scenarios").join(name)).unwrap();
        let options = EvaluateOptions { gradients: true, ..EvaluateOptions::metric_only() };
        let evaluation = evaluate_scenario(&scenario, &options).unwrap();
        let mut value: serde_json::Value =
            serde_json::from_str(&evaluation.report(RecordingReport::disabled()).to_json().unwrap()).unwrap();
        assert!(value["cases"][0]["poses"][0].get("gradients").is_some(), "{name}");
        assert!(value["cases"][0].get("global_gradients").is_some(), "{name}");
        if let Err(e) = validator.validate(&value) {
            panic!("{name}: {e}");
        }
        value["cases"][0]["poses"][0]["gradients"]["fingers"][0]["position"] = "up".into();
        assert!(!validator.is_valid(&value), "{name}");
    }
}
