//! A whole-task rollout: the object driven along the task by finger loads
//! recomputed at the simulated pose, damped so that the motion stays
//! quasi-static; it must stop where `eta` crosses zero (docs/simulation.md).
//!
//! This file owns the rollout's inputs, its settings, its simulation loop
//! ([`measure_rollout`], which measures and decides nothing) and its report;
//! the verdict rule is [`crate::judge_rollout`]'s, and [`crate::rollout`] (in
//! `validate.rs`, beside the pose check) does both.

use grasp_metric::JointMotion;
use nalgebra::{Isometry3, Unit, Vector3};
use schemars::JsonSchema;
use serde::Serialize;

use crate::error::SimError;
use crate::load::FingerLoad;
use crate::object::SimObject;
use crate::settings::Tolerances;
use crate::support::Support;
use crate::trajectory::{sample, SimStep};
use crate::twist::TaskScrew;
use crate::verdict::{Verdict, VerdictKind};
use crate::world::{SimWorld, WorldParams};

/// Settings of a rollout. Every field's doc states its default.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RolloutSettings {
    /// Fixed time step, s. Default 1e-3.
    pub dt_s: f64,
    /// Longest simulated time, s. Default 5.
    pub max_duration_s: f64,
    /// Body linear damping (rapier, 1/s), for a quasi-static motion. Default 20.
    pub linear_damping_per_s: f64,
    /// Body angular damping (rapier, 1/s). Default 20.
    pub angular_damping_per_s: f64,
    /// The loads are recomputed (the caller's solve) every this many steps. Default 1.
    pub resolve_every_steps: usize,
    /// The object has stopped when the task-coordinate rate stays below this
    /// (rad/s or m/s) for `stop_hold_s`. Default 1e-3.
    pub stop_speed: f64,
    /// See `stop_speed`, s. Default 0.1.
    pub stop_hold_s: f64,
    /// No stop is declared before this time, s. Default 0.05.
    pub min_duration_s: f64,
    /// Trajectory samples are kept every this long, s. Default 0.01.
    pub sample_every_s: f64,
    /// The state trajectory ([`RolloutReport::trajectory`]) is sampled every
    /// this many steps (the start and the last step always); 0: none. Default 20.
    pub trajectory_every_steps: usize,
    /// Gravity in the world frame, m/s². Default `(0, 0, -9.81)`.
    pub gravity_world: Vector3<f64>,
    /// Rapier substeps per step. Default 4.
    pub solver_iterations: usize,
    /// The tolerances (`stop_rad`, `stop_m` apply).
    pub tolerances: Tolerances,
}

impl Default for RolloutSettings {
    fn default() -> Self {
        Self {
            dt_s: 1e-3,
            max_duration_s: 5.0,
            linear_damping_per_s: 20.0,
            angular_damping_per_s: 20.0,
            resolve_every_steps: 1,
            stop_speed: 1e-3,
            stop_hold_s: 0.1,
            min_duration_s: 0.05,
            sample_every_s: 0.01,
            trajectory_every_steps: 20,
            gravity_world: Vector3::new(0.0, 0.0, -9.81),
            solver_iterations: 4,
            tolerances: Tolerances::default(),
        }
    }
}

/// What a rollout simulates.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RolloutSpec {
    /// The object at the start pose of the task.
    pub object: SimObject,
    /// The environment supports at the start pose.
    pub supports: Vec<Support>,
    /// The task screw (world).
    pub task: TaskScrew,
    /// The motion coordinate `s` at the start pose (rad or m, as in `results.json`).
    pub s_start: f64,
    /// Where `eta` crosses zero along the motion (same coordinate), if it does.
    pub predicted_stop_s: Option<f64>,
    /// The verdict the scenario expects (`None`: pass).
    pub expected: Option<VerdictKind>,
}

/// One trajectory sample.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, JsonSchema)]
pub struct RolloutSample {
    /// Simulated time, s.
    pub t_s: f64,
    /// Motion coordinate (from the pose, [`TaskScrew::displacement`]).
    pub s: f64,
    /// Its rate.
    pub s_rate: f64,
}

/// The report of a rollout.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct RolloutReport {
    /// The verdict.
    pub verdict: Verdict,
    /// Unit of `s`.
    pub unit: &'static str,
    /// The predicted zero crossing of `eta`.
    pub predicted_stop_s: Option<f64>,
    /// Where the simulated object stopped (or was when the rollout ended).
    pub simulated_stop_s: f64,
    /// `simulated - predicted`.
    pub stop_error: Option<f64>,
    /// The tolerance on the stop.
    pub stop_tolerance: f64,
    /// `settled` (stopped), `max_duration`, or `no_solution` (the caller's solve found no loads).
    pub ended_by: &'static str,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Steps taken.
    pub steps: usize,
    /// Calls of the caller's solve.
    pub solves: usize,
    /// Time step, s.
    pub dt_s: f64,
    /// The trajectory, every `sample_every_s`.
    pub samples: Vec<RolloutSample>,
    /// The sampled state (pose, twist, loads), every `trajectory_every_steps`.
    #[serde(skip)]
    pub trajectory: Vec<SimStep>,
    /// Wall time, µs.
    pub wall_us: f64,
}

/// The first zero crossing of `eta` from positive to non-positive along
/// samples `(s, eta)` sorted by `s`, linearly interpolated.
#[must_use]
pub fn zero_crossing(samples: &[(f64, f64)]) -> Option<f64> {
    samples.windows(2).find_map(|w| {
        let ((s0, e0), (s1, e1)) = (w[0], w[1]);
        (e0 > 0.0 && e1 <= 0.0).then(|| s0 + (s1 - s0) * e0 / (e0 - e1))
    })
}

/// The joint coordinate of the first hinge or slide at `pose`, from the start pose.
fn joint_coordinate(supports: &[Support], pose0: &Isometry3<f64>, pose: &Isometry3<f64>) -> Option<f64> {
    supports.iter().find_map(|s| match s {
        Support::Hinge { anchor_m, axis, angle_rad, .. } => Some(
            angle_rad
                + grasp_metric::joint_coordinate(
                    JointMotion::Revolute,
                    anchor_m,
                    &Unit::new_normalize(*axis),
                    &(pose * pose0.inverse()),
                ),
        ),
        Support::Slide { anchor_m, axis, position_m, .. } => Some(
            position_m
                + grasp_metric::joint_coordinate(
                    JointMotion::Prismatic,
                    anchor_m,
                    &Unit::new_normalize(*axis),
                    &(pose * pose0.inverse()),
                ),
        ),
        _ => None,
    })
}

/// How a rollout's simulation ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RolloutEnd {
    /// The object stopped: the task-coordinate rate stayed below `stop_speed` for `stop_hold_s`.
    Settled,
    /// `max_duration_s` ran out first.
    MaxDuration,
    /// The caller's solve found no admissible loads.
    NoSolution,
}

impl RolloutEnd {
    /// `settled`, `max_duration`, `no_solution` (as in [`RolloutReport::ended_by`]).
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            RolloutEnd::Settled => "settled",
            RolloutEnd::MaxDuration => "max_duration",
            RolloutEnd::NoSolution => "no_solution",
        }
    }
}

/// What a rollout's simulation did: every figure its verdict needs
/// ([`crate::judge_rollout`]) and the trajectory.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RolloutMeasurement {
    /// Unit of `s`.
    pub unit: &'static str,
    /// How it ended.
    pub ended_by: RolloutEnd,
    /// Where the object stopped (the coordinate when its rate first fell below
    /// `stop_speed` in the final slow stretch), or where it was when the rollout ended otherwise.
    pub simulated_stop_s: f64,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Steps taken.
    pub steps: usize,
    /// Calls of the caller's solve.
    pub solves: usize,
    /// Time step, s.
    pub dt_s: f64,
    /// The trajectory, every `sample_every_s`.
    pub samples: Vec<RolloutSample>,
    /// The sampled state (pose, twist, loads), every `trajectory_every_steps`.
    pub trajectory: Vec<SimStep>,
}

/// Runs a rollout's simulation (see [`crate::rollout`] for `loads_at`) and
/// measures it; decides nothing. Errors on bad settings or input and on a
/// diverging simulation.
pub fn measure_rollout<F>(
    spec: &RolloutSpec,
    settings: &RolloutSettings,
    mut loads_at: F,
) -> Result<RolloutMeasurement, SimError>
where
    F: FnMut(&Isometry3<f64>, f64) -> Option<Vec<FingerLoad>>,
{
    let positive = |name: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(SimError::Invalid {
                field: format!("rollout.{name}"),
                message: format!("must be finite and > 0, got {v}"),
            })
        }
    };
    let dt = positive("dt_s", settings.dt_s)?;
    positive("max_duration_s", settings.max_duration_s)?;
    positive("stop_speed", settings.stop_speed)?;
    if settings.resolve_every_steps == 0 {
        return Err(SimError::Invalid {
            field: "rollout.resolve_every_steps".into(),
            message: "must be at least 1".into(),
        });
    }
    let params = WorldParams {
        dt_s: dt,
        gravity_world: settings.gravity_world,
        solver_iterations: settings.solver_iterations.max(1),
        linear_damping_per_s: settings.linear_damping_per_s,
        prediction_m: crate::world::PREDICTION_M,
        angular_damping_per_s: settings.angular_damping_per_s,
    };
    let mut world = SimWorld::build(&spec.object, &spec.supports, &params)?;
    let pose0 = spec.object.world_from_body;
    let max_steps = (settings.max_duration_s / dt).ceil() as usize;
    let hold_steps = ((settings.stop_hold_s / dt).round() as usize).max(1);
    let min_steps = (settings.min_duration_s / dt).round() as usize;
    let sample_steps = ((settings.sample_every_s / dt).round() as usize).max(1);

    let mut s = spec.s_start;
    let mut pose_before = pose0;
    let mut loads: Vec<FingerLoad> = Vec::new();
    let (mut solves, mut slow_for, mut steps) = (0usize, 0usize, 0usize);
    let mut ended_by = RolloutEnd::MaxDuration;
    let mut samples = vec![RolloutSample { t_s: 0.0, s, s_rate: 0.0 }];
    let mut stop_s = s;
    let every = settings.trajectory_every_steps;
    let mut trajectory = Vec::new();
    while steps < max_steps {
        if steps % settings.resolve_every_steps == 0 {
            let pose = world.pose();
            let coordinate = joint_coordinate(&spec.supports, &pose0, &pose).unwrap_or(s);
            solves += 1;
            match loads_at(&pose, coordinate) {
                Some(l) => loads = l,
                None => {
                    ended_by = RolloutEnd::NoSolution;
                    break;
                }
            }
        }
        world.apply(&loads);
        if steps == 0 && every > 0 {
            trajectory.push(sample(&world, 0.0, &loads, &[], &pose0, &[]));
        }
        world.step()?;
        steps += 1;
        if every > 0 && steps.is_multiple_of(every) {
            trajectory.push(sample(&world, steps as f64 * dt, &loads, &[], &pose0, &[]));
        }
        let rate = spec.task.power(&world.twist());
        // accumulated step by step: a rotation past pi does not wrap
        let pose_now = world.pose();
        s += spec.task.displacement(&pose_before, &pose_now);
        pose_before = pose_now;
        if steps % sample_steps == 0 {
            samples.push(RolloutSample { t_s: steps as f64 * dt, s, s_rate: rate });
        }
        slow_for = if rate.abs() < settings.stop_speed { slow_for + 1 } else { 0 };
        if slow_for == 1 {
            stop_s = s;
        }
        if steps >= min_steps && slow_for >= hold_steps {
            ended_by = RolloutEnd::Settled;
            break;
        }
    }
    if ended_by != RolloutEnd::Settled {
        stop_s = s;
    }
    let t_end = steps as f64 * dt;
    if every > 0 && trajectory.last().is_none_or(|l: &SimStep| l.t_s != t_end) {
        trajectory.push(sample(&world, t_end, &loads, &[], &pose0, &[]));
    }
    Ok(RolloutMeasurement {
        unit: spec.task.coordinate_unit(),
        ended_by,
        simulated_stop_s: stop_s,
        duration_s: t_end,
        steps,
        solves,
        dt_s: dt,
        samples,
        trajectory,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_crossing_interpolates_the_first_sign_change() {
        let c = zero_crossing(&[(0.0, 0.16), (0.1, 0.1), (0.3, -0.02), (0.4, 0.5)]).unwrap();
        assert!((c - (0.1 + 0.2 * 0.1 / 0.12)).abs() < 1e-12);
        assert!(zero_crossing(&[(0.0, 1.0), (1.0, 0.5)]).is_none());
    }
}
