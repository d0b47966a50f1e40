//! Where to grasp (docs/plan.md): candidate finger placements evaluated
//! over a scenario's whole motion and ranked by the global metric `eta*` of
//! each task.
//!
//! Data flow: candidates from a file ([`read_candidates`]) or from the
//! scenario's `[plan]` table ([`sample_candidates`]: points and normals on
//! the surface through parry) -> [`Planner::evaluate_streamed`] (each
//! candidate's fingers placed through parry as the scenario reader places
//! them, then the run's own loop over the poses, in parallel, one chunk at a
//! time) -> [`Ranking`] (the best `K` per task and a counter per status) ->
//! optionally [`Planner::refine_all`] (projected gradient ascent on the
//! surface from each of them, `refine_gradient.rs`, or a compass search,
//! `refine.rs`) -> [`placement_scenario`] (the best placement as a scenario
//! file).
//!
//! ```
//! use grasp_plan::{parse_candidates, Planner};
//! use grasp_metric::MetricSettings;
//! use grasp_scene::Scenario;
//!
//! let scenario = Scenario::load("../../scenarios/door_handle.toml".as_ref())?;
//! let variant = 4; // x_c = 0.2
//! let planner = Planner::new(&scenario, variant, MetricSettings::default());
//! // the tip x = L is the edge of the top face: its normal is ill-defined, so `approach` is given
//! let file = r#"[{"id": "tip", "fingers": {
//!     "c1": {"at": [0.2, 0.02, 0.0], "approach": [0, -1, 0]},
//!     "c2": {"at": [0.2, -0.02, 0.0], "approach": [0, 1, 0]}}}]"#;
//! let candidates = parse_candidates(file, "candidates.json".as_ref(), planner.model())?;
//! let mut solver = planner.solver()?;
//! let outcome = planner.evaluate(0, &candidates[0], &mut solver)?;
//! // docs/paper-tasks.md: 20 N (x_c + mu H / 2) - k_t theta at theta = 60 degrees
//! let expected = 20.0 * (0.2 + 0.2 * 0.02) - 0.6 * 60f64.to_radians();
//! assert!((outcome.tasks[0].eta.unwrap() - expected).abs() < 1e-6);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

mod candidate;
mod error;
mod planner;
mod rank;
mod refine;
mod refine_gradient;
mod sample;
mod write;

pub use candidate::{parse_candidates, read_candidates, Candidate, FingerPlacement, MAX_ID_CHARS};
pub use error::PlanError;
pub use planner::{CandidateOutcome, CandidateStatus, PlacedFinger, Planner, TaskOutcome, CHUNK_CANDIDATES};
pub use rank::{Ranked, Ranking};
pub use refine::{best_placement, region_has_no_area, BestPlacement, RefineMethod, RefineSettings, Refined};
pub use refine_gradient::STATIONARY_PER_M;
pub use sample::{exit_point, region_points, sample_candidates, Sampled, SplitMix64, SurfacePoint};
pub use write::{file_safe, placement_scenario, PlacementFile};
