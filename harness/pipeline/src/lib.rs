//! The harness pipeline as a library: a scenario's cases through the metric
//! along the motion, the simulation check of each case, and the typed reports
//! (`results.json`), the golden baselines of `harness check`, and the
//! boundary of the grasp wrench space. The `harness` binary only parses
//! arguments, shows progress, writes output folders atomically, draws plots
//! and tables, and maps outcomes to exit codes.
//!
//! Data flow: [`grasp_scene::Scenario::load`] -> [`evaluate_scenario`] (per
//! case: [`grasp_scene::evaluate_case`], then [`simulate_case`]) ->
//! [`ScenarioEvaluation`] -> [`ScenarioEvaluation::report`] (the typed
//! [`ScenarioReport`], serialised as `results.json`; its schema is
//! [`results_schema`]) and [`ScenarioEvaluation::run_record`] (for the MCAP
//! and Rerun recorders). [`check::check_scenario`] compares a report with its
//! [`golden::Golden`]; [`gws::gws_boundary`] computes a wrench-space boundary.
//!
//! Evaluate a scenario with its simulation check and write `results.json`:
//!
//! ```
//! use grasp_pipeline::{evaluate_scenario, CaseSimStatus, EvaluateOptions, RecordingReport};
//! use grasp_scene::Scenario;
//!
//! let scenario = Scenario::load("../../scenarios/drawer.toml".as_ref())?;
//! let evaluation = evaluate_scenario(&scenario, &EvaluateOptions::default())?;
//! let report = evaluation.report(RecordingReport::disabled());
//! for case in &report.cases {
//!     println!("{}: eta* = {:?}, simulation {}", case.id, case.global.eta, case.simulation.status);
//!     assert_eq!(case.simulation.status, CaseSimStatus::Passed);
//! }
//! let out = std::env::temp_dir().join(format!("grasp-pipeline-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&out)?;
//! evaluation.write_results_json(&out, RecordingReport::disabled())?;
//! # std::fs::remove_dir_all(&out)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

mod case;
pub mod check;
mod error;
mod evaluate;
mod global_gradients;
pub mod golden;
pub mod gws;
mod inputs;
mod report;
mod simulate;
mod stream;

pub use case::EvaluateOptions;
pub use error::{is_bad_input, PipelineError};
pub use evaluate::{
    case_dir_name, evaluate_scenario, evaluate_scenario_cases_with, evaluate_scenario_with, ScenarioEvaluation,
    RESULTS_FILE_NAME,
};
pub use global_gradients::{GlobalGradients, TIE_TOLERANCE};
pub use inputs::{load_scenarios, scenario_files, DEFAULT_SCENARIO_DIR};
pub use report::{
    results_schema, BindingLimit, CaseReport, InfiniteName, ManipulatorReport, PitchReport, PoseReport,
    RecordingReport, RecordingStatus, ScenarioReport, TaskFrameName, TaskScrewReport, TaskSource, UnreachableReport,
    BINDING_TOLERANCE,
};
pub use simulate::{
    simulate_case, CaseSimStatus, CaseSimulation, CheckCounts, CheckDetails, CheckSettings, NotRunDetails,
    PoseCheckEntry, PoseCheckOutcome, RolloutEntry, RolloutStatus, SimulationDetails, SimulationReport, SkippedPose,
};
pub use stream::{evaluate_in_order, pose_count, shard_range, CHUNK_CASES, CHUNK_POSES};

/// The README's examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;
