//! A timed rollout (docs/timed-motions.md): the object starts at rest at the
//! start of a timed motion and the caller's solve, at the simulated pose and
//! the profile's `t`, `s'` and `s''`, gives the finger loads at every step.
//! The loads are the optimal finger wrenches with the surplus `eta` taken
//! back by a resistance `-eta w` along the task while `eta > 0`, so that the
//! net wrench is the profile's inertial wrench: the object must track the
//! profile. Where `eta < 0` the grasp falls short by `-eta` along the task:
//! the object falls behind, with `s''` short of the profile's by
//! `-eta / I_eff`.
//!
//! The reference the simulation is compared with (`s_model`) integrates
//! `s''_profile + min(eta, 0) / I_eff` with rapier's own scheme (symplectic
//! Euler on the step's loads), so the integrator's O(dt) bias is the same on
//! both sides, and does not fall back past the start (the motion starts from
//! a pose at rest); the profile itself (`s_profile`) is reported next to them.
//! Measured in [`measure_timed_rollout`], judged in [`judge_timed_rollout`]
//! (a pure function of the samples).

use std::time::Instant;

use nalgebra::Isometry3;
use schemars::JsonSchema;
use serde::Serialize;

use crate::error::SimError;
use crate::load::FingerLoad;
use crate::object::SimObject;
use crate::support::Support;
use crate::trajectory::{sample, SimStep};
use crate::twist::{normalise_to_unit_power, SpatialTwist, TaskScrew};
use crate::verdict::{Verdict, VerdictKind};
use crate::world::{SimWorld, WorldParams};

/// What a timed rollout simulates.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TimedRolloutSpec {
    /// The object at the start pose of the motion (at rest).
    pub object: SimObject,
    /// The environment supports at the start pose (a joint's spring is the
    /// caller's load, see [`TimedRolloutSpec`]'s module doc).
    pub supports: Vec<Support>,
    /// The task screw (world); its coordinate is the motion's.
    pub task: TaskScrew,
    /// The motion's unit twist (world), constant along a constant screw motion.
    pub motion_world: SpatialTwist,
    /// The motion coordinate at the start pose (rad or m).
    pub s_start: f64,
    /// The profile's duration, s: the rollout runs that long.
    pub duration_s: f64,
    /// The verdict the scenario expects (`None`: pass).
    pub expected: Option<VerdictKind>,
}

/// What the caller's solve gives at one step.
#[derive(Clone, Debug, PartialEq)]
pub struct TimedStep {
    /// The loads to apply over the step (fingers, the resistance, springs).
    pub loads: Vec<FingerLoad>,
    /// The local `eta` of the simulated pose at the profile's timing.
    pub eta: f64,
    /// The profile's coordinate at the step's time (rad or m, from the motion's start).
    pub s_profile: f64,
    /// The profile's `s''` at the step's time.
    pub s_ddot_profile: f64,
}

/// Settings of a timed rollout. Every field's doc states its default.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TimedRolloutSettings {
    /// Fixed time step, s. Default 2.5e-4.
    pub dt_s: f64,
    /// Rapier substeps per step. Default 4.
    pub solver_iterations: usize,
    /// Gravity in the world frame, m/s². Default `(0, 0, -9.81)`.
    pub gravity_world: nalgebra::Vector3<f64>,
    /// Samples are kept every this many steps (and the last). Default 20.
    pub sample_every_steps: usize,
    /// The state trajectory is sampled every this many steps; 0: none. Default 80.
    pub trajectory_every_steps: usize,
    /// Largest `|s - s_model|`, rad for a rotation (default 0.5 deg), and the
    /// lag behind the profile beyond which the object has fallen behind.
    pub tolerance_rad: f64,
    /// The same for a translation, m. Default 1e-3.
    pub tolerance_m: f64,
}

impl Default for TimedRolloutSettings {
    fn default() -> Self {
        Self {
            dt_s: 2.5e-4,
            solver_iterations: 4,
            gravity_world: nalgebra::Vector3::new(0.0, 0.0, -9.81),
            sample_every_steps: 20,
            trajectory_every_steps: 80,
            tolerance_rad: 0.5_f64.to_radians(),
            tolerance_m: 1e-3,
        }
    }
}

/// One sample of a timed rollout.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, JsonSchema)]
pub struct TimedRolloutSample {
    /// Time from the start, s.
    pub t_s: f64,
    /// Simulated motion coordinate (rad or m).
    pub s: f64,
    /// Its rate.
    pub s_rate: f64,
    /// The profile's coordinate.
    pub s_profile: f64,
    /// The reference: the profile's `s''` plus `min(eta, 0) / I_eff`, integrated.
    pub s_model: f64,
    /// The local `eta` of the step's solve.
    pub eta: f64,
}

/// Where an object falls behind its profile: the first time its lag
/// `s_profile - s` exceeds the tolerance.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, JsonSchema)]
pub struct FallsBehind {
    /// Time, s.
    pub t_s: f64,
    /// The coordinate there (rad or m).
    pub s: f64,
    /// The profile's coordinate there.
    pub s_profile: f64,
}

/// What a timed rollout measured (nothing decided).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TimedRolloutMeasurement {
    /// Unit of `s`.
    pub unit: &'static str,
    /// Time step, s.
    pub dt_s: f64,
    /// Steps taken.
    pub steps: usize,
    /// Whether the caller's solve found no loads (the run ended there).
    pub no_solution_at_s: Option<f64>,
    /// The samples (every step's figures are reduced into these and the fields below).
    pub samples: Vec<TimedRolloutSample>,
    /// Largest `|s - s_model|` over the run, and its time.
    pub max_model_error: f64,
    /// The time of that error, s.
    pub max_model_error_t_s: f64,
    /// The simulation's first lag beyond the tolerance.
    pub falls_behind: Option<FallsBehind>,
    /// The reference's first lag beyond the tolerance.
    pub model_falls_behind: Option<FallsBehind>,
    /// The first time `eta <= 0` at a step, s, and the profile's coordinate there.
    pub first_eta_not_positive: Option<(f64, f64)>,
    /// The tolerance (rad or m).
    pub tolerance: f64,
    /// The sampled state.
    pub trajectory: Vec<SimStep>,
}

/// Runs a timed rollout's simulation: `step_at(world_from_body, t_s)` is the
/// caller's solve at the simulated pose and the profile's time (`None`: no
/// admissible loads, the run ends). Errors on bad settings or input and on a
/// diverging simulation.
pub fn measure_timed_rollout<F>(
    spec: &TimedRolloutSpec,
    settings: &TimedRolloutSettings,
    mut step_at: F,
) -> Result<TimedRolloutMeasurement, SimError>
where
    F: FnMut(&Isometry3<f64>, f64) -> Option<TimedStep>,
{
    let dt = settings.dt_s;
    for (field, v) in [("dt_s", dt), ("duration_s", spec.duration_s)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(SimError::Invalid {
                field: format!("timed_rollout.{field}"),
                message: format!("must be finite and > 0, got {v}"),
            });
        }
    }
    let motion = normalise_to_unit_power(&spec.task, spec.motion_world).ok_or_else(|| SimError::Invalid {
        field: "timed_rollout.motion_world".into(),
        message: "the motion does no work along the task: its coordinate is not the task's".into(),
    })?;
    let params = WorldParams {
        dt_s: dt,
        gravity_world: settings.gravity_world,
        solver_iterations: settings.solver_iterations.max(1),
        linear_damping_per_s: 0.0,
        prediction_m: crate::world::PREDICTION_M,
        angular_damping_per_s: 0.0,
    };
    let mut world = SimWorld::build(&spec.object, &spec.supports, &params)?;
    let pose0 = spec.object.world_from_body;
    let n_steps = (spec.duration_s / dt).round().max(1.0) as usize;
    let tol = if spec.task.pitch_m.is_none() { settings.tolerance_rad } else { settings.tolerance_m };
    let (mut s, mut s_model, mut v_model) = (spec.s_start, spec.s_start, 0.0);
    let mut pose_before = pose0;
    let mut samples = Vec::new();
    let mut trajectory = Vec::new();
    let (mut max_err, mut max_err_t) = (0.0_f64, 0.0);
    let (mut falls_behind, mut model_falls_behind, mut first_not_positive) = (None, None, None);
    let mut no_solution_at_s = None;
    let mut steps = 0;
    let every = settings.trajectory_every_steps;
    while steps < n_steps {
        let t = steps as f64 * dt;
        let pose = world.pose();
        let Some(step) = step_at(&pose, t) else {
            no_solution_at_s = Some(s);
            break;
        };
        if step.eta <= 0.0 && first_not_positive.is_none() {
            first_not_positive = Some((t, step.s_profile));
        }
        let lag = |x: f64| step.s_profile - x;
        if falls_behind.is_none() && lag(s) > tol {
            falls_behind = Some(FallsBehind { t_s: t, s, s_profile: step.s_profile });
        }
        if model_falls_behind.is_none() && lag(s_model) > tol {
            model_falls_behind = Some(FallsBehind { t_s: t, s: s_model, s_profile: step.s_profile });
        }
        if (s - s_model).abs() > max_err {
            (max_err, max_err_t) = ((s - s_model).abs(), t);
        }
        if steps.is_multiple_of(settings.sample_every_steps.max(1)) {
            let rate = spec.task.power(&world.twist());
            samples.push(TimedRolloutSample {
                t_s: t,
                s,
                s_rate: rate,
                s_profile: step.s_profile,
                s_model,
                eta: step.eta,
            });
        }
        // the reference, integrated as rapier integrates (velocity first)
        let i_eff = world.mass.effective_inertia(&pose, &motion);
        let shortfall = if i_eff > 0.0 { step.eta.min(0.0) / i_eff } else { 0.0 };
        v_model += (step.s_ddot_profile + shortfall) * dt;
        s_model += v_model * dt;
        // the motion starts from a pose at rest: the reference does not fall
        // back past it (where the grasp cannot start the motion, the object
        // stays on what held it before: the pivot's ground, a joint's limit)
        if s_model < spec.s_start {
            (s_model, v_model) = (spec.s_start, v_model.max(0.0));
        }
        world.apply(&step.loads);
        if every > 0 && steps.is_multiple_of(every) {
            trajectory.push(sample(&world, t, &step.loads, &[], &pose0, &[]));
        }
        world.step()?;
        steps += 1;
        let pose_now = world.pose();
        s += spec.task.displacement(&pose_before, &pose_now);
        pose_before = pose_now;
    }
    Ok(TimedRolloutMeasurement {
        unit: spec.task.coordinate_unit(),
        dt_s: dt,
        steps,
        no_solution_at_s,
        samples,
        max_model_error: max_err,
        max_model_error_t_s: max_err_t,
        falls_behind,
        model_falls_behind,
        first_eta_not_positive: first_not_positive,
        tolerance: tol,
        trajectory,
    })
}

/// The report of a timed rollout (`rollout.timed` in `results.json`).
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct TimedRolloutReport {
    /// The verdict.
    pub verdict: Verdict,
    /// Unit of `s`.
    pub unit: &'static str,
    /// The profile's duration, s.
    pub duration_s: f64,
    /// Time step, s.
    pub dt_s: f64,
    /// Steps taken (one solve each).
    pub steps: usize,
    /// Where `eta` first crosses zero from above along the motion (the
    /// metric's poses), rad or m; at the start when it starts at `eta <= 0`.
    pub eta_zero_crossing_s: Option<f64>,
    /// The profile's time there, s.
    pub eta_zero_crossing_t_s: Option<f64>,
    /// Where the simulated object fell behind the profile (its lag first beyond the tolerance).
    pub falls_behind: Option<FallsBehind>,
    /// Where the reference (the profile short of `-eta / I_eff` where `eta < 0`) does.
    pub model_falls_behind: Option<FallsBehind>,
    /// Largest `|s - s_model|`, rad or m.
    pub max_model_error: f64,
    /// Its time, s.
    pub max_model_error_t_s: f64,
    /// The tolerance on `|s - s_model|` and on the lag, rad or m.
    pub tolerance: f64,
    /// The samples.
    pub samples: Vec<TimedRolloutSample>,
    /// The sampled state, for the recorders.
    #[serde(skip)]
    pub trajectory: Vec<SimStep>,
    /// Wall time, µs.
    pub wall_us: f64,
}

/// The verdict of a timed rollout: a pass when the simulated coordinate
/// stays within the tolerance of the reference over the whole profile (it
/// tracks the profile while `eta > 0` and falls behind as `eta < 0` says),
/// a fail otherwise. A solve that finds no loads ends the run: a fail,
/// unless both the object and the reference had fallen behind the profile
/// by then (the profile's timing at a pose it lags is not the object's
/// motion, and no grasp need hold it there: on the pivot lifted in 0.5 s
/// the lagging edge would have to pull); the part before is judged.
#[must_use]
pub fn judge_timed_rollout(m: &TimedRolloutMeasurement, expected: Option<VerdictKind>) -> Verdict {
    let unit = m.unit;
    let behind = |f: &Option<FallsBehind>| {
        f.map_or("never falls behind".to_string(), |f| {
            format!("falls behind at t = {:.4} s (s = {:.5} {unit}, profile {:.5} {unit})", f.t_s, f.s, f.s_profile)
        })
    };
    let where_eta = m.first_eta_not_positive.map_or("eta > 0 throughout".to_string(), |(t, s)| {
        format!("eta <= 0 from t = {t:.4} s (profile s = {s:.5} {unit})")
    });
    let behind_both = m.falls_behind.is_some() && m.model_falls_behind.is_some();
    let end = match m.no_solution_at_s {
        Some(s) if behind_both => format!(
            "; it ends at s = {s:.5} {unit}, behind the profile, where the solve at the profile's timing finds no admissible loads"
        ),
        _ => String::new(),
    };
    let (kind, reason) = if let Some(s) = m.no_solution_at_s.filter(|_| !behind_both) {
        (
            VerdictKind::Fail,
            format!(
                "the solve found no admissible loads at s = {s:.5} {unit}, before the object fell behind the profile"
            ),
        )
    } else if m.max_model_error <= m.tolerance {
        (
            VerdictKind::Pass,
            format!(
                "follows the profile short of min(eta, 0) / I_eff within {:.2e} {unit} (largest {:.2e} at t = {:.4} s); {where_eta}; the object {}, the model {}{end}",
                m.tolerance,
                m.max_model_error,
                m.max_model_error_t_s,
                behind(&m.falls_behind),
                behind(&m.model_falls_behind)
            ),
        )
    } else {
        (
            VerdictKind::Fail,
            format!(
                "departs from the profile short of min(eta, 0) / I_eff by {:.2e} {unit} at t = {:.4} s (tolerance {:.2e}); {where_eta}; the object {}, the model {}",
                m.max_model_error,
                m.max_model_error_t_s,
                m.tolerance,
                behind(&m.falls_behind),
                behind(&m.model_falls_behind)
            ),
        )
    };
    Verdict::new(kind, reason, expected)
}

/// Runs a timed rollout: [`measure_timed_rollout`], then [`judge_timed_rollout`].
/// `eta_zero_crossing` is the metric's first down-crossing of `eta` along
/// the motion and the profile's time there, reported beside the simulation's.
pub fn timed_rollout<F>(
    spec: &TimedRolloutSpec,
    settings: &TimedRolloutSettings,
    eta_zero_crossing: Option<(f64, f64)>,
    step_at: F,
) -> Result<TimedRolloutReport, SimError>
where
    F: FnMut(&Isometry3<f64>, f64) -> Option<TimedStep>,
{
    let started = Instant::now();
    let m = measure_timed_rollout(spec, settings, step_at)?;
    let verdict = judge_timed_rollout(&m, spec.expected);
    Ok(TimedRolloutReport {
        verdict,
        unit: m.unit,
        duration_s: spec.duration_s,
        dt_s: m.dt_s,
        steps: m.steps,
        eta_zero_crossing_s: eta_zero_crossing.map(|c| c.0),
        eta_zero_crossing_t_s: eta_zero_crossing.map(|c| c.1),
        falls_behind: m.falls_behind,
        model_falls_behind: m.model_falls_behind,
        max_model_error: m.max_model_error,
        max_model_error_t_s: m.max_model_error_t_s,
        tolerance: m.tolerance,
        samples: m.samples,
        trajectory: m.trajectory,
        wall_us: started.elapsed().as_secs_f64() * 1e6,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn measurement(max_model_error: f64) -> TimedRolloutMeasurement {
        TimedRolloutMeasurement {
            unit: "rad",
            dt_s: 1e-3,
            steps: 10,
            no_solution_at_s: None,
            samples: Vec::new(),
            max_model_error,
            max_model_error_t_s: 0.1,
            falls_behind: Some(FallsBehind { t_s: 0.2, s: 0.3, s_profile: 0.31 }),
            model_falls_behind: Some(FallsBehind { t_s: 0.2, s: 0.3, s_profile: 0.31 }),
            first_eta_not_positive: Some((0.1, 0.2)),
            tolerance: 0.01,
            trajectory: Vec::new(),
        }
    }

    #[test]
    fn a_timed_rollout_passes_within_the_tolerance_of_the_reference_and_fails_beyond() {
        let pass = judge_timed_rollout(&measurement(0.009), None);
        assert_eq!(pass.kind, VerdictKind::Pass, "{}", pass.reason);
        assert!(pass.reason.contains("falls behind at t = 0.2000 s"), "{}", pass.reason);
        assert_eq!(judge_timed_rollout(&measurement(0.011), None).kind, VerdictKind::Fail);
        // no loads before the object fell behind: a fail; after it and the reference did, the run's end
        let mut early = measurement(0.0);
        early.no_solution_at_s = Some(0.5);
        early.falls_behind = None;
        assert_eq!(judge_timed_rollout(&early, None).kind, VerdictKind::Fail);
        let mut reference_on_track = measurement(0.0);
        reference_on_track.no_solution_at_s = Some(0.5);
        reference_on_track.model_falls_behind = None;
        assert_eq!(judge_timed_rollout(&reference_on_track, None).kind, VerdictKind::Fail);
        let mut late = measurement(0.009);
        late.no_solution_at_s = Some(0.5);
        let v = judge_timed_rollout(&late, None);
        assert_eq!(v.kind, VerdictKind::Pass, "{}", v.reason);
        assert!(v.reason.contains("it ends at s = 0.50000 rad, behind the profile"), "{}", v.reason);
        late.max_model_error = 0.011;
        assert_eq!(judge_timed_rollout(&late, None).kind, VerdictKind::Fail);
    }
}
