//! The project's own message types, one per topic (JSON, with a JSON Schema
//! generated from these types and titled `grasp.<Name>`), the topic table and
//! the log's synthetic clock.

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::model::{
    ChainRecord, GlobalRecord, ProblemRecord, ScenarioRecord, SimStepRecord, SolutionRecord, TransformRecord,
    VerdictRecord,
};

/// Topic of the resolved scenario (once, at time 0).
pub const TOPIC_SCENARIO: &str = "/scenario";
/// Topic of the case headers (one per case, at its start).
pub const TOPIC_CASE: &str = "/case";
/// Topic of each pose's problem.
pub const TOPIC_POSE_PROBLEM: &str = "/pose/problem";
/// Topic of each pose's solution.
pub const TOPIC_POSE_SOLUTION: &str = "/pose/solution";
/// Topic of the frames (`foxglove.FrameTransform`).
pub const TOPIC_TF: &str = "/tf";
/// Topic of the object, finger and support shapes (`foxglove.SceneUpdate`).
pub const TOPIC_SCENE_SHAPES: &str = "/scene/shapes";
/// Topic of the optimal force arrows (`foxglove.SceneUpdate`).
pub const TOPIC_SCENE_FORCES: &str = "/scene/forces";
/// Topic of the task screw (`foxglove.SceneUpdate`).
pub const TOPIC_SCENE_TASK: &str = "/scene/task";
/// Topic of the fingers' serial chains (`foxglove.SceneUpdate`, frame `world`).
pub const TOPIC_SCENE_ARMS: &str = "/scene/arms";
/// Topic of the simulated object's shape (`foxglove.SceneUpdate`, frame `sim/object`).
pub const TOPIC_SCENE_SIM: &str = "/scene/sim";
/// Topic of a case's simulation summary.
pub const TOPIC_SIM_CASE: &str = "/sim/case";
/// Topic of the simulated state per step.
pub const TOPIC_SIM_STATE: &str = "/sim/state";
/// Topic of the simulation verdicts.
pub const TOPIC_SIM_VERDICT: &str = "/sim/verdict";
/// Topic of the verdict log for Foxglove's Log panel (`foxglove.Log`): the same lines and levels
/// as the Rerun recording's `verdicts` (non-passes, rollouts, poses that are not optimal).
pub const TOPIC_VERDICTS: &str = "/verdicts";

/// Every topic with its schema name, in channel-id order.
pub const TOPICS: [(&str, &str); 14] = [
    (TOPIC_SCENARIO, "grasp.Scenario"),
    (TOPIC_CASE, "grasp.Case"),
    (TOPIC_POSE_PROBLEM, "grasp.PoseProblem"),
    (TOPIC_POSE_SOLUTION, "grasp.PoseSolution"),
    (TOPIC_TF, "foxglove.FrameTransform"),
    (TOPIC_SCENE_SHAPES, "foxglove.SceneUpdate"),
    (TOPIC_SCENE_FORCES, "foxglove.SceneUpdate"),
    (TOPIC_SCENE_TASK, "foxglove.SceneUpdate"),
    (TOPIC_SCENE_SIM, "foxglove.SceneUpdate"),
    (TOPIC_SIM_CASE, "grasp.SimCase"),
    (TOPIC_SIM_STATE, "grasp.SimState"),
    (TOPIC_SIM_VERDICT, "grasp.SimVerdict"),
    (TOPIC_VERDICTS, "foxglove.Log"),
    (TOPIC_SCENE_ARMS, "foxglove.SceneUpdate"),
];

/// The log's clock: one second per pose; cases follow one another.
///
/// Case `c` occupies the window `[start_c, start_c + n_c + r_c + 1)` seconds,
/// with `n_c` its pose count and `r_c` its rollout's simulated duration
/// rounded up to whole seconds; `start_0 = 0`. Pose `k` of case `c` is at
/// `start_c + k` s; a pose check's simulated step at time `t` is at
/// `start_c + k + t` s (checks are shorter than a second); the rollout's step
/// at `t` is at `start_c + n_c + t` s.
pub const NS_PER_POSE: u64 = 1_000_000_000;

/// Seconds to nanoseconds of log time.
#[must_use]
pub fn ns(seconds: f64) -> u64 {
    (seconds.max(0.0) * 1e9).round() as u64
}

/// `/case`: a case's header and global result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct CaseMsg {
    /// Case index in run order.
    pub case: usize,
    /// Case id.
    pub id: String,
    /// Variant index.
    pub variant: usize,
    /// Task name.
    pub task: String,
    /// Swept parameters.
    pub params: BTreeMap<String, f64>,
    /// Number of poses that follow.
    pub pose_count: usize,
    /// Global result.
    pub global: GlobalRecord,
    /// Log time of the case's first pose, ns.
    pub start_ns: u64,
}

/// `/pose/problem`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PoseProblemMsg {
    /// Case index.
    pub case: usize,
    /// Case id.
    pub id: String,
    /// Pose index.
    pub pose: usize,
    /// Motion coordinate, rad or m.
    pub s: f64,
    /// Motion segment.
    pub segment: usize,
    /// The object in the world.
    pub world_from_body: TransformRecord,
    /// The problem, in `{b}`.
    pub problem: ProblemRecord,
    /// Every finger's serial chain at the pose, world (left out without manipulators).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub chains: Vec<ChainRecord>,
}

/// `/pose/solution`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PoseSolutionMsg {
    /// Case index.
    pub case: usize,
    /// Case id.
    pub id: String,
    /// Pose index.
    pub pose: usize,
    /// Motion coordinate, rad or m.
    pub s: f64,
    /// The solve (without its wall-clock time).
    pub solution: SolutionRecord,
}

/// `/sim/case`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SimCaseMsg {
    /// Case index.
    pub case: usize,
    /// Case id.
    pub id: String,
    /// `passed`, `failed`, `as_documented` (read as `model_disagrees` too) or `not_run`.
    pub status: grasp_sim::CaseSimStatus,
    /// Details as in results.json.
    pub details: serde_json::Value,
    /// Number of checks.
    pub check_count: usize,
}

/// `/sim/state`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SimStateMsg {
    /// Case index.
    pub case: usize,
    /// Case id.
    pub id: String,
    /// Index of the check within the case.
    pub check: usize,
    /// The pose checked; `null` for the rollout.
    pub pose: Option<usize>,
    /// Step index within the check.
    pub step: usize,
    /// The state.
    pub state: SimStepRecord,
}

/// `/sim/verdict`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SimVerdictMsg {
    /// Case index.
    pub case: usize,
    /// Case id.
    pub id: String,
    /// Index of the check within the case.
    pub check: usize,
    /// The pose checked; `null` for the rollout.
    pub pose: Option<usize>,
    /// The verdict.
    pub verdict: VerdictRecord,
}

fn schema_of<T: JsonSchema>(title: &str) -> Vec<u8> {
    let mut schema = serde_json::to_value(schemars::schema_for!(T)).expect("schemas serialise");
    if let Some(obj) = schema.as_object_mut() {
        obj.insert("title".into(), serde_json::Value::String(title.into()));
    }
    serde_json::to_vec(&schema).expect("schemas serialise")
}

/// The JSON Schema of a schema name of [`TOPICS`].
#[must_use]
pub fn schema_json(name: &str) -> Vec<u8> {
    match name {
        "grasp.Scenario" => schema_of::<ScenarioRecord>(name),
        "grasp.Case" => schema_of::<CaseMsg>(name),
        "grasp.PoseProblem" => schema_of::<PoseProblemMsg>(name),
        "grasp.PoseSolution" => schema_of::<PoseSolutionMsg>(name),
        "grasp.SimCase" => schema_of::<SimCaseMsg>(name),
        "grasp.SimState" => schema_of::<SimStateMsg>(name),
        "grasp.SimVerdict" => schema_of::<SimVerdictMsg>(name),
        "foxglove.FrameTransform" => schema_of::<crate::foxglove::FrameTransform>(name),
        "foxglove.SceneUpdate" => schema_of::<crate::foxglove::SceneUpdate>(name),
        "foxglove.Log" => schema_of::<crate::foxglove::Log>(name),
        other => panic!("no schema named {other}"),
    }
}
