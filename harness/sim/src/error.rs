//! The crate's error type.

use thiserror::Error;

/// Why a simulation could not be set up or run. A check that ran and failed
/// is a [`crate::Verdict`], never an error.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SimError {
    /// An input is out of range; `field` names it as a path (`supports[1].axis`).
    #[error("invalid {field}: {message}")]
    Invalid {
        /// The offending field.
        field: String,
        /// What is wrong and what would be valid.
        message: String,
    },
    /// The simulated state became non-finite (rapier quarantined the body).
    #[error("the simulation diverged at t = {time_s} s: {message}")]
    Diverged {
        /// Simulated time, s.
        time_s: f64,
        /// What was non-finite.
        message: String,
    },
}
