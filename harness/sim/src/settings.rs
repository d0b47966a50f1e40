//! Time stepping and the tolerances of the checks (docs/simulation.md). Every
//! field's doc states its default.

use nalgebra::Vector3;
use schemars::JsonSchema;
use serde::Serialize;

use crate::error::SimError;

/// Tolerances of the checks; printed with every report.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, JsonSchema)]
pub struct Tolerances {
    /// Largest relative error of the acceleration along the task against
    /// `eta / I_eff` where the supports constrain the motion. Default 0.05.
    pub accel_rel: f64,
    /// Largest tangential slip of a sticking environment contact over the horizon, m. Default 1e-3.
    pub slip_m: f64,
    /// Largest separation (motion along the contact normal, out of contact) over the horizon, m. Default 1e-3.
    pub separation_m: f64,
    /// Displacement along the task over the horizon below which the object
    /// "did not move in the task direction" (rad for a pure-moment task, m
    /// otherwise). Default 1e-4: above the settling of rapier's soft contacts
    /// under the finger loads (about 2e-5 rad seen on the cuboid lying flat).
    pub motion: f64,
    /// Largest error of a rollout's stop against the predicted zero crossing
    /// of `eta`, rad (pure-moment tasks). Default 0.5 degree.
    pub stop_rad: f64,
    /// The same for force and screw tasks, m. Default 1e-3.
    pub stop_m: f64,
    /// The bracket's `delta` (docs/simulation.md): the resisting wrenches are
    /// `(1 - delta) eta` (must move forward) and `(1 + delta) eta` (must not).
    /// Default 0.02.
    pub bracket_delta: f64,
    /// Largest error of the acceleration of the `(1 - delta) eta` run against
    /// `delta eta / I_eff`, as a fraction of `eta / I_eff` (an error in `eta`
    /// itself), where the supports or the modelled contacts constrain the
    /// motion; also the forward drift the `(1 + delta) eta` run may show, as
    /// the displacement that fraction of `eta / I_eff` gives over the horizon.
    /// Default 0.015: below `delta`, so the `(1 - delta) eta` run must still
    /// accelerate forward; what rapier resolves on the shipped scenarios (the
    /// pivot's worst pose is off by 1.02%).
    pub bracket_accel: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Self {
            accel_rel: 0.05,
            slip_m: 1e-3,
            separation_m: 1e-3,
            motion: 1e-4,
            stop_rad: 0.5_f64.to_radians(),
            stop_m: 1e-3,
            bracket_delta: 0.02,
            bracket_accel: 0.015,
        }
    }
}

/// Settings of one pose's validation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SimSettings {
    /// Fixed time step, s. Default 1e-3 (1 kHz).
    pub dt_s: f64,
    /// Horizon over which the loads are applied from rest, s. Default 0.05.
    pub horizon_s: f64,
    /// The acceleration along the task is measured as the task-coordinate
    /// rate at this time divided by it (from rest), s. Default 0.005.
    pub accel_window_s: f64,
    /// Gravity in the world frame, m/s². Default `(0, 0, -9.81)`.
    pub gravity_world: Vector3<f64>,
    /// Rapier substeps per step (`num_solver_iterations`). Default 4.
    pub solver_iterations: usize,
    /// The trajectory of the report is sampled every this many steps (the
    /// start and the last step always); 0: no trajectory. Default 5 (every 5 ms at 1 kHz).
    pub trajectory_every_steps: usize,
    /// Steps run before a check with ground or static supports, with the
    /// object's velocity zeroed after each, so that rapier's soft contacts
    /// carry the loads when the check starts from rest. Default 20.
    pub settle_steps: usize,
    /// Rapier's contact prediction distance, m. Default 2e-3 (see `world.rs`).
    pub prediction_m: f64,
    /// The tolerances.
    pub tolerances: Tolerances,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self {
            dt_s: 1e-3,
            horizon_s: 0.05,
            accel_window_s: 0.005,
            gravity_world: Vector3::new(0.0, 0.0, -9.81),
            solver_iterations: 4,
            trajectory_every_steps: 5,
            settle_steps: 20,
            prediction_m: crate::world::PREDICTION_M,
            tolerances: Tolerances::default(),
        }
    }
}

impl SimSettings {
    /// With another horizon, s.
    #[must_use]
    pub fn with_horizon_s(mut self, horizon_s: f64) -> Self {
        self.horizon_s = horizon_s;
        self
    }

    /// With another time step, s.
    #[must_use]
    pub fn with_dt_s(mut self, dt_s: f64) -> Self {
        self.dt_s = dt_s;
        self
    }

    /// With other tolerances.
    #[must_use]
    pub fn with_tolerances(mut self, tolerances: Tolerances) -> Self {
        self.tolerances = tolerances;
        self
    }

    /// Checks the settings; returns the step counts of the horizon and of the acceleration window.
    pub fn validate(&self) -> Result<(usize, usize), SimError> {
        let bad = |field: &str, message: String| Err(SimError::Invalid { field: format!("settings.{field}"), message });
        if !(self.dt_s.is_finite() && self.dt_s > 0.0) {
            return bad("dt_s", format!("must be finite and > 0, got {}", self.dt_s));
        }
        if !(self.horizon_s.is_finite() && self.horizon_s >= self.dt_s) {
            return bad("horizon_s", format!("must be at least one step ({} s), got {}", self.dt_s, self.horizon_s));
        }
        if !(self.accel_window_s.is_finite()
            && self.accel_window_s >= self.dt_s
            && self.accel_window_s <= self.horizon_s)
        {
            return bad("accel_window_s", format!("must lie in [dt_s, horizon_s], got {}", self.accel_window_s));
        }
        if !(self.prediction_m.is_finite() && self.prediction_m > 0.0) {
            return bad("prediction_m", format!("must be finite and > 0, got {}", self.prediction_m));
        }
        if self.solver_iterations == 0 {
            return bad("solver_iterations", "must be at least 1".into());
        }
        if !self.gravity_world.iter().all(|v| v.is_finite()) {
            return bad("gravity_world", "must be finite".into());
        }
        let steps = |t: f64| ((t / self.dt_s).round() as usize).max(1);
        Ok((steps(self.horizon_s), steps(self.accel_window_s)))
    }
}
