//! Shared fixtures: the door-handle scenario solved, and a synthetic
//! simulation record (the simulation crate does not record steps yet).

#![allow(dead_code)]

use std::path::PathBuf;

use grasp_metric::MetricSettings;
use grasp_record::*;
use grasp_scene::{evaluate_cases, CaseResult, Scenario};

pub fn scenario_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios").join(name)
}

pub fn solve(name: &str) -> (Scenario, Vec<CaseResult>) {
    let scenario = Scenario::load(&scenario_path(name)).expect("bundled scenario loads");
    let results = evaluate_cases(&scenario, &MetricSettings::default()).unwrap_or_else(|e| panic!("{e}"));
    (scenario, results)
}

/// A pose check of `steps` steps at pose 3 and a rollout of 1.5 s on case 0.
pub fn with_simulation(mut record: RunRecord, steps: usize) -> RunRecord {
    let step = |t_s: f64| SimStepRecord {
        t_s,
        world_from_body: TransformRecord { translation_m: [t_s, 0.0, 0.0], rotation_xyzw: [0.0, 0.0, 0.0, 1.0] },
        twist_world: [1.0, 0.0, 0.0, 0.0, 0.0, -0.5],
        applied: vec![AppliedForceRecord {
            name: "c1".into(),
            point_world_m: [0.05, 0.02, 0.0],
            force_world_n: [0.0, -20.0, 0.0],
            moment_world_nm: [0.0; 3],
        }],
        environment_contacts: vec![EnvironmentContactRecord {
            name: "ground1".into(),
            point_world_m: [0.0; 3],
            normal_world: [0.0, 0.0, 1.0],
            force_world_n: [0.0, 0.0, 9.81],
        }],
    };
    let verdict = |kind: &str| VerdictRecord {
        kind: grasp_sim::VerdictKind::from_name(kind).expect("a verdict kind"),
        expected: None,
        as_expected: kind == "pass",
        reason: format!("synthetic {kind}"),
        details: serde_json::json!({ "accel_measured": 1.25, "accel_predicted": 1.25 }),
    };
    record.cases[0].simulation = Some(SimRecord {
        status: grasp_sim::CaseSimStatus::Passed,
        details: serde_json::json!({ "poses_checked": 1 }),
        checks: vec![
            SimCheckRecord {
                pose: Some(3),
                steps: (0..steps).map(|i| step(0.001 * (i + 1) as f64)).collect(),
                verdict: Some(verdict("pass")),
            },
            SimCheckRecord {
                pose: None,
                steps: (0..15).map(|i| step(0.1 * (i + 1) as f64)).collect(),
                verdict: Some(verdict("model_disagrees")),
            },
        ],
    });
    record
}
