//! Tolerances and limits of the metric solve, in clarabel's spirit: a
//! `Default`, by-value setters, and a `validate`.

use clarabel::solver::{DefaultSettings, DefaultSettingsBuilder};

use crate::error::MetricError;

/// Tolerances and limits of the metric solve. Build with `Default` and the
/// `with_*` setters.
#[derive(Clone, Debug, PartialEq)]
pub struct MetricSettings {
    /// Interior-point iteration limit. Default 100.
    pub max_iter: u32,
    /// Clarabel's gap and feasibility tolerances (absolute and relative). Default 1e-8.
    pub tolerance: f64,
    /// Relative residual of the phase-one problem below which the grasp
    /// counts as able to hold the object. Default 1e-6.
    pub feasibility_tolerance: f64,
    /// Relative eigenvalue threshold that decides the rank of the free
    /// support components. Default 1e-10.
    pub rank_tolerance: f64,
    /// Time limit per clarabel call, s. Default unlimited.
    pub time_limit_s: f64,
    /// Iterative-refinement steps per KKT solve inside clarabel (0 turns
    /// refinement off). Default 0: on these small, well-scaled problems
    /// refinement costs a third of the solve time and changes `eta` by less
    /// than 1e-10 (see `examples/settings_probe.rs`).
    pub refinement_steps: u32,
    /// Let clarabel equilibrate (rescale) the data. Default true.
    pub equilibrate: bool,
    /// Print clarabel's progress. Default false.
    pub verbose: bool,
    /// Try the dense interior-point method first (see the `ipm` module):
    /// its answer is taken only with a primal-dual optimality certificate at
    /// `tolerance`; every other outcome is clarabel's. Default true; false
    /// solves every problem with clarabel alone.
    pub dense_ipm: bool,
}

impl Default for MetricSettings {
    fn default() -> Self {
        Self {
            max_iter: 100,
            tolerance: 1e-8,
            feasibility_tolerance: 1e-6,
            rank_tolerance: 1e-10,
            time_limit_s: f64::INFINITY,
            refinement_steps: 0,
            equilibrate: true,
            verbose: false,
            dense_ipm: true,
        }
    }
}

impl MetricSettings {
    /// With an iteration limit.
    #[must_use]
    pub fn with_max_iter(mut self, max_iter: u32) -> Self {
        self.max_iter = max_iter;
        self
    }

    /// With clarabel's tolerances.
    #[must_use]
    pub fn with_tolerance(mut self, tolerance: f64) -> Self {
        self.tolerance = tolerance;
        self
    }

    /// With verbose solver output.
    #[must_use]
    pub fn with_verbose(mut self, verbose: bool) -> Self {
        self.verbose = verbose;
        self
    }

    /// With or without the dense interior-point method tried first.
    #[must_use]
    pub fn with_dense_ipm(mut self, dense_ipm: bool) -> Self {
        self.dense_ipm = dense_ipm;
        self
    }

    /// Checks the settings.
    pub fn validate(&self) -> Result<(), MetricError> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if self.max_iter == 0 {
            return Err(MetricError::Settings("max_iter must be at least 1".into()));
        }
        if !positive(self.tolerance) || !positive(self.feasibility_tolerance) || !positive(self.rank_tolerance) {
            return Err(MetricError::Settings("tolerances must be finite and > 0".into()));
        }
        if self.time_limit_s.is_nan() || self.time_limit_s <= 0.0 {
            return Err(MetricError::Settings("time_limit_s must be > 0".into()));
        }
        Ok(())
    }

    pub(crate) fn clarabel(&self, max_iter: u32) -> DefaultSettings<f64> {
        DefaultSettingsBuilder::default()
            .verbose(self.verbose)
            .max_iter(max_iter)
            .time_limit(self.time_limit_s)
            .tol_gap_abs(self.tolerance)
            .tol_gap_rel(self.tolerance)
            .tol_feas(self.tolerance)
            .tol_infeas_abs(self.tolerance)
            .tol_infeas_rel(self.tolerance)
            .iterative_refinement_enable(self.refinement_steps > 0)
            .iterative_refinement_max_iter(self.refinement_steps.max(1))
            .equilibrate_enable(self.equilibrate)
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .build()
            .expect("metric settings map to valid clarabel settings")
    }
}
