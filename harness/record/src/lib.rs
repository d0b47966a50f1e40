//! Recording a run of the grasp-metric harness: a plain record model
//! ([`RunRecord`]: the resolved scenario, per pose the problem, the solution
//! and the object's pose, the simulation's states and verdicts) and its MCAP
//! log (JSON messages with JSON Schemas; Foxglove's `FrameTransform` and
//! `SceneUpdate` for the 3D panel), written deterministically and read back
//! even when the file is damaged.
//!
//! ```
//! use grasp_record::{read_mcap, to_mcap_bytes, RunRecord};
//! use grasp_metric::{MetricSettings, MetricSolver};
//! use grasp_scene::{evaluate_case, Scenario};
//!
//! // the tests' door lever: one finger turning a lever against its hinge's spring
//! let fixture = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/fixtures/door_lever.toml");
//! let text = std::fs::read_to_string(fixture).unwrap();
//! let scenario = Scenario::parse(&text, std::path::Path::new("door.toml")).unwrap();
//! let mut solver = MetricSolver::new(MetricSettings::default()).unwrap();
//! let result = evaluate_case(&scenario, &scenario.cases[0], &mut solver).unwrap();
//! let record = RunRecord::from_results(&scenario, &[result]);
//! let bytes = to_mcap_bytes(&record).unwrap();
//! let back = read_mcap(&bytes).unwrap();
//! assert!(back.damage.is_none());
//! assert_eq!(back.record, record);
//! ```
//!
//! Names: transforms are named by the frames they map (`world_from_body`,
//! `body_from_contact`); quantities carry their unit (`_m`, `_n`, `_s`,
//! `_us`); one message type per topic, named `<Topic>Msg`, with schema
//! `grasp.<Topic>`. See [`messages`] for the topics and the log's clock, and
//! [`scene`] for the Foxglove frames and drawings ([`drawing`]: the geometry
//! both viewers draw).
#![warn(missing_docs)]

pub mod drawing;
mod error;
pub mod foxglove;
mod from_results;
mod gws;
mod json_mcap;
pub mod messages;
mod model;
mod plan;
mod read;
pub mod scene;
mod write;

pub use error::RecordError;
pub use from_results::{chain_records, problem_record, scene_record, screw_record, solution_record, timing_record};
/// The status vocabulary the records carry, from the crates that own it.
pub use grasp_sim::{CaseSimStatus, VerdictKind};
pub use gws::{
    clip_ranges, gws_scene, write_gws_mcap, GwsSurface, GwsTask, CLIP_PAD, CLIP_PERCENTILES, GWS_MCAP_FILE_NAME,
};
pub use messages::{NS_PER_POSE, TOPICS};
pub use model::*;
pub use plan::{
    best_label, plan_scene, viridis, write_plan_mcap, PlanMap, PlanMapBest, PlanMapCandidate, PlanMapTask,
    LABELS_APART, NO_ETA_RGB, PLAN_MCAP_FILE_NAME, PLAN_RANKING_TOPIC, PLAN_SCENE_TOPIC,
};
pub use read::{read_mcap, read_run, Damage, ReadOutcome, MAX_CHUNK_COMPRESSION_RATIO, MAX_CHUNK_UNCOMPRESSED_BYTES};
pub use write::{
    case_starts_ns, to_mcap_bytes, wall_clock_metadata, write_mcap, write_run, CHUNK_SIZE_BYTES, MCAP_FILE_NAME,
    METADATA_RUN, METADATA_WALL_CLOCK,
};
