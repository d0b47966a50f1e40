//! The Python package `grasp_harness` (built by maturin with the `python`
//! feature: the module `grasp_harness._native`), and the batch engine it
//! solves arrays of problems with ([`batch`], plain Rust: the benchmark binary
//! `batch-throughput` uses it without Python).
//!
//! Everything goes through the library crates' public API, the code paths of
//! the `harness` binary: `solve` is `harness solve`, `Scenario.evaluate` is
//! the case loop of `harness run`, `plan` is the planner of `harness plan`.

pub mod batch;
#[cfg(feature = "python")]
mod py;
