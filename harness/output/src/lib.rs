//! Every output file of the harness, written whole or not at all: what a
//! run writes for each scenario ([`run`]: `results.json`, `poses.csv.gz`,
//! `eta.csv`, the plots, the recordings, a shard's `shard.json`), the merge
//! of shards ([`merge`]), the plots ([`plot`]), the outputs of `harness
//! plan` ([`plan`]) and of `harness gws` ([`gws`]). The formats are
//! documented with their writers ([`results`], [`poses`], [`eta_csv`],
//! [`shard`]) and read back by the merge as typed records.
//!
//! Every file goes through [`grasp_io`]: files are written beside their
//! final name and renamed when complete, a scenario's folder is staged and
//! swapped into place with its lock held, so a failed or killed command
//! never leaves a half-written output under a complete name.
//!
//! ```
//! use grasp_output::run::{RunLayout, RunOptions, RunWriter};
//! use grasp_pipeline::{evaluate_in_order, EvaluateOptions};
//! use grasp_scene::Scenario;
//!
//! let scenario = Scenario::load("../../scenarios/drawer.toml".as_ref())?;
//! let out = std::env::temp_dir().join(format!("grasp-output-doc-{}", std::process::id()));
//! let options = RunOptions { out: out.clone(), plots: true, ..RunOptions::default() };
//! let scenarios = [scenario];
//! let layout = RunLayout::new(&scenarios, &[0..scenarios[0].cases.len()], &options);
//! let mut writer = RunWriter::create(&layout)?;
//! let staging = writer.staging_dirs();
//! let items: Vec<_> = (0..scenarios[0].cases.len()).map(|c| (&scenarios[0], c)).collect();
//! evaluate_in_order(
//!     &items,
//!     &EvaluateOptions::metric_only(),
//!     |s, c, result, sim| layout.format(&staging, s, c, result, sim),
//!     |case| writer.write(case).map(|_finished| ()),
//! )?;
//! writer.finish()?;
//! writer.commit()?;
//! assert!(out.join("drawer/results.json").is_file() && out.join("drawer/eta.png").is_file());
//! # std::fs::remove_dir_all(&out).unwrap();
//! # Ok::<(), grasp_output::OutputError>(())
//! ```
#![warn(missing_docs)]

mod error;
pub mod eta_csv;
pub mod gws;
pub mod merge;
pub mod mjcf;
pub mod plan;
pub mod plot;
pub mod poses;
pub mod results;
pub mod run;
pub mod shard;

pub use error::OutputError;
