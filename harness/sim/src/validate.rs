//! One pose's check (docs/simulation.md): the report ([`PoseReport`]) of
//! the inputs ([`PoseCheck`], in `check.rs`) and [`validate_pose`], which measures (the loads
//! applied from rest over a short horizon in rapier: [`crate::measure_pose`]
//! with nothing resisting, [`crate::measure_resisted`] for the bracket) and
//! then judges ([`crate::judge_bracket`], [`crate::judge_at_rest`]; the
//! `dynamic` figures by [`crate::judge_pose`]). The motion coordinate and the prediction
//! `s'' = eta / I_eff` are explained in `measure.rs`, the verdict rules in
//! `judge.rs`. [`rollout`] does the same for a rollout: [`measure_rollout`],
//! then [`crate::judge_rollout`].

use std::time::Instant;

use nalgebra::{Isometry3, Vector3};
use schemars::JsonSchema;
use serde::Serialize;

use crate::check::PoseCheck;
use crate::error::SimError;
use crate::figures::DynamicReaction;
use crate::judge::{judge_at_rest, judge_bracket, judge_pose, judge_rollout, Bracket, Disagreement};
use crate::load::FingerLoad;
use crate::measure::{
    measure_pose, measure_resisted, measure_resisted_resolved, Constraint, PoseMeasurement, Resolve, StickingReport,
};
use crate::rollout::{measure_rollout, RolloutReport, RolloutSettings, RolloutSpec};
use crate::settings::{SimSettings, Tolerances};
use crate::support::{EnvironmentContact, Support};
use crate::trajectory::SimStep;
use crate::verdict::{Verdict, VerdictKind};

/// The run from rest with the optimal loads and nothing resisting (the full
/// `eta` drives the object): figures for the user, not the verdict. It adds
/// the inertial forces `m a` the quasi-static metric never had, so its
/// failures are no evidence against `eta` (docs/simulation.md).
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct DynamicReport {
    /// What the rules of a run from rest would say (docs/simulation.md): information only.
    pub assessment: VerdictKind,
    /// Why.
    pub assessment_reason: String,
    /// Displacement along the task at the end of the horizon.
    pub task_displacement: f64,
    /// Displacement twist over the horizon: rotation vector (world), rad.
    #[schemars(with = "[f64; 3]")]
    pub rotation_rad: Vector3<f64>,
    /// Displacement twist over the horizon: translation of the centre of mass (world), m.
    #[schemars(with = "[f64; 3]")]
    pub com_translation_m: Vector3<f64>,
    /// Measured acceleration along the task (rate at the window / window).
    pub accel_measured: f64,
    /// `eta / I_eff` where the supports constrain the motion.
    pub accel_predicted: Option<f64>,
    /// `|measured - predicted| / |predicted|`.
    pub accel_rel_error: Option<f64>,
    /// The power of the applied loads (fingers, weight, joint springs) on the
    /// unit constrained motion at the start: the generalized force, which the
    /// metric's balance says is `eta` (N·m or N). A frame or sign error in the
    /// loads shows here before any simulation.
    pub applied_generalized_force: Option<f64>,
    /// The environment contacts' slip and separation.
    pub sticking: Vec<StickingReport>,
    /// Largest slip of a contact the metric holds, m.
    pub max_slip_m: f64,
    /// Largest separation of a contact the metric holds, m.
    pub max_separation_m: f64,
    /// Environment force over the window (momentum balance), world, N.
    #[schemars(with = "[f64; 3]")]
    pub sim_environment_force_world_n: Vector3<f64>,
    /// Where sticking contacts hold a constrained motion: the reaction they
    /// must supply to follow it at `eta / I_eff` (the friction ratio needed).
    pub dynamic_reaction: Option<DynamicReaction>,
    /// Present when the run disagrees with the quasi-static model, and for sliding contacts.
    pub disagreement: Option<Disagreement>,
}

/// One environment contact of the pose: its mode in the metric, the metric's
/// force and the simulation's (rapier's contact points near it, over the
/// acceleration window of the verdict's run).
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct ContactReport {
    /// The contact's name, or `unmodelled` for the simulation's contacts no contact of the problem is near.
    pub name: String,
    /// The mode the metric used (`sticking`, `sliding`, `separating`); `unmodelled` for the rest.
    pub mode: &'static str,
    /// The metric's force (world), N.
    #[schemars(with = "Option<[f64; 3]>")]
    pub model_force_world_n: Option<Vector3<f64>>,
    /// The simulation's force (world), N.
    #[schemars(with = "[f64; 3]")]
    pub sim_force_world_n: Vector3<f64>,
    /// Its normal component (into the object), N.
    pub sim_normal_n: f64,
    /// Its tangential magnitude, N.
    pub sim_tangential_n: f64,
    /// Rapier contact points it stands for.
    pub sim_points: usize,
}

/// The check shortened its horizon: over the configured one a bracket run
/// moved further along the task than the motion's step (a light object, a
/// large `eta / I_eff`), so it would have left the pose the metric solved.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct HorizonShortened {
    /// The configured horizon, s.
    pub configured_horizon_s: f64,
    /// The horizon the check used, s (the displacement grows as its square).
    pub horizon_s: f64,
    /// The motion's step along the task (rad or m).
    pub motion_step: f64,
    /// The larger displacement of the two bracket runs over the configured horizon (rad or m).
    pub configured_displacement: f64,
    /// Why, in words.
    pub reason: String,
}

/// The larger displacement of the two bracket runs along the task.
fn bracket_displacement(forward: &PoseMeasurement, backward: &PoseMeasurement) -> f64 {
    forward.task_displacement.abs().max(backward.task_displacement.abs())
}

/// A shorter horizon at which the bracket runs stay within the motion's
/// step, when the current one lets them move further (`None`: keep it). The
/// displacement from rest grows about as `T^2`; 10% below that, a whole
/// number of steps, at least the acceleration window.
fn shorter_horizon(settings: &SimSettings, step: f64, moved: f64) -> Option<f64> {
    if moved <= step {
        return None;
    }
    let t = 0.9 * settings.horizon_s * (step / moved).sqrt();
    let t = ((t / settings.dt_s).floor() * settings.dt_s).max(settings.accel_window_s).max(settings.dt_s);
    (t < settings.horizon_s).then_some(t)
}

/// The report of one pose.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct PoseReport {
    /// The verdict: the bracket's for `eta > 0`, the run at rest's otherwise (docs/simulation.md).
    pub verdict: Verdict,
    /// The pose's `eta`.
    pub eta: f64,
    /// What constrains the motion.
    pub constraint: Constraint,
    /// Unit of the task coordinate (`rad` or `m`); accelerations are per s².
    pub task_unit: &'static str,
    /// Time step, s.
    pub dt_s: f64,
    /// Horizon, s.
    pub horizon_s: f64,
    /// When the check shortened the configured horizon, and why.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub horizon_shortened: Option<HorizonShortened>,
    /// Acceleration window, s.
    pub accel_window_s: f64,
    /// The tolerances applied (the bracket's `delta` among them).
    pub tolerances: Tolerances,
    /// `I_eff` of the constrained (or the model's) motion, kg·m² or kg.
    pub effective_inertia: Option<f64>,
    /// For `eta > 0`: the two resisted runs.
    pub bracket: Option<Bracket>,
    /// The run from rest with the full `eta` (information).
    pub dynamic: DynamicReport,
    /// Per environment contact: mode, the metric's and the simulation's force.
    pub environment: Vec<ContactReport>,
    /// Where the task motion drives the object into a support at contacts the metric does not model (world, m).
    pub unmodelled_blocking_world_m: Vec<[f64; 3]>,
    /// The sampled state of the verdict's run (the forward bracket run for
    /// `eta > 0`), every [`SimSettings::trajectory_every_steps`].
    #[serde(skip)]
    pub trajectory: Vec<SimStep>,
    /// Wall time of the simulations, µs.
    pub wall_us: f64,
}

fn contact_reports(m: &PoseMeasurement, contacts: &[EnvironmentContact]) -> Vec<ContactReport> {
    m.contact_forces
        .iter()
        .map(|f| {
            let c = contacts.iter().find(|c| f.modelled && c.name == f.name);
            ContactReport {
                name: f.name.clone(),
                mode: c.map_or("unmodelled", |c| c.mode.as_str()),
                model_force_world_n: c.and_then(|c| c.model_force_world_n),
                sim_force_world_n: f.force_world_n,
                sim_normal_n: f.normal_n,
                sim_tangential_n: f.tangential_n,
                sim_points: f.points,
            }
        })
        .collect()
}

/// Runs one pose's check (docs/simulation.md): the run from rest with the full
/// `eta` ([`DynamicReport`], information), and for `eta > 0` the bracket:
/// the runs resisted by `(1 - delta) eta` and `(1 + delta) eta`
/// ([`judge_bracket`]); for `eta <= 0` the verdict is the run at rest's
/// ([`judge_at_rest`]). Errors only on bad input or a diverging simulation; a
/// failed check is a verdict.
pub fn validate_pose(check: &PoseCheck, settings: &SimSettings) -> Result<PoseReport, SimError> {
    validate_pose_with(check, settings, None)
}

/// [`validate_pose`] of a timed pose whose bracket runs re-solve their loads
/// as the object moves on ([`crate::measure_resisted_resolved`]): `resolve`
/// gives the optimal loads and the local `eta` at the simulated pose and the
/// profile's time after the pose.
pub fn validate_pose_resolved(
    check: &PoseCheck,
    settings: &SimSettings,
    resolve: &mut Resolve<'_>,
) -> Result<PoseReport, SimError> {
    validate_pose_with(check, settings, Some(resolve))
}

fn validate_pose_with(
    check: &PoseCheck,
    settings: &SimSettings,
    mut resolve: Option<&mut Resolve<'_>>,
) -> Result<PoseReport, SimError> {
    let started = Instant::now();
    settings.validate()?;
    if !check.eta.is_finite() {
        return Err(SimError::Invalid { field: "eta".into(), message: format!("must be finite, got {}", check.eta) });
    }
    let tolerances = settings.tolerances;
    let delta = tolerances.bracket_delta;
    if !(delta.is_finite() && delta > 0.0 && delta < 1.0) {
        return Err(SimError::Invalid {
            field: "tolerances.bracket_delta".into(),
            message: format!("must lie in (0, 1), got {delta}"),
        });
    }
    let eta = check.eta;
    let mut horizon_shortened = None;
    let mut runs = None;
    let mut used = *settings;
    let mut resisted = |used: &SimSettings, r: f64| match resolve.as_deref_mut() {
        Some(resolve) => measure_resisted_resolved(check, used, r, resolve),
        None => measure_resisted(check, used, r),
    };
    if eta > 0.0 {
        let mut forward = resisted(&used, (1.0 - delta) * eta)?;
        let mut backward = resisted(&used, (1.0 + delta) * eta)?;
        let configured_displacement = bracket_displacement(&forward, &backward);
        if let Some(step) = check.motion_step.filter(|s| s.is_finite() && *s > 0.0) {
            // at most a few shortenings: a spring or a limit makes the displacement grow more slowly than T^2
            for _ in 0..4 {
                let Some(t) = shorter_horizon(&used, step, bracket_displacement(&forward, &backward)) else { break };
                used = used.with_horizon_s(t);
                used.accel_window_s = used.accel_window_s.min(t);
                forward = resisted(&used, (1.0 - delta) * eta)?;
                backward = resisted(&used, (1.0 + delta) * eta)?;
            }
            if used.horizon_s < settings.horizon_s {
                let unit = forward.task_unit;
                horizon_shortened = Some(HorizonShortened {
                    configured_horizon_s: settings.horizon_s,
                    horizon_s: used.horizon_s,
                    motion_step: step,
                    configured_displacement,
                    reason: format!(
                        "over the configured {} s a bracket run moved {configured_displacement:.3e} {unit}, more than \
                         the motion's step {step:.3e} {unit}: the check used {:.3} s (moved {:.3e} {unit}), so that \
                         the object stays near the pose the metric solved",
                        settings.horizon_s,
                        used.horizon_s,
                        bracket_displacement(&forward, &backward)
                    ),
                });
            }
        }
        runs = Some((forward, backward));
    }
    let mut rest = measure_pose(check, &used)?;
    let judgement = judge_pose(&rest, eta, None, &tolerances);
    let (verdict, bracket, mut decisive) = if let Some((forward, backward)) = runs {
        let (verdict, bracket) =
            judge_bracket(&forward, &backward, eta, &check.environment, check.expected, &tolerances);
        (verdict, Some(bracket), forward)
    } else {
        let verdict = judge_at_rest(&rest, eta, check.expected, &tolerances);
        let decisive = PoseMeasurement { trajectory: std::mem::take(&mut rest.trajectory), ..rest.clone() };
        (verdict, None, decisive)
    };
    let dynamic = DynamicReport {
        assessment: judgement.verdict.kind,
        assessment_reason: judgement.verdict.reason,
        task_displacement: rest.task_displacement,
        rotation_rad: rest.rotation_rad,
        com_translation_m: rest.com_translation_m,
        accel_measured: rest.accel_measured,
        accel_predicted: judgement.accel_predicted,
        accel_rel_error: judgement.accel_rel_error,
        applied_generalized_force: rest.applied_generalized_force,
        sticking: rest.sticking,
        max_slip_m: rest.max_slip_m,
        max_separation_m: rest.max_separation_m,
        sim_environment_force_world_n: rest.sim_environment_force_world_n,
        dynamic_reaction: judgement.dynamic_reaction,
        disagreement: judgement.disagreement,
    };
    Ok(PoseReport {
        verdict,
        eta,
        constraint: decisive.constraint,
        task_unit: decisive.task_unit,
        dt_s: decisive.dt_s,
        horizon_s: decisive.horizon_s,
        horizon_shortened,
        accel_window_s: decisive.accel_window_s,
        tolerances,
        effective_inertia: decisive.effective_inertia,
        bracket,
        dynamic,
        environment: contact_reports(&decisive, &check.environment),
        unmodelled_blocking_world_m: std::mem::take(&mut decisive.unmodelled_blocking_world_m),
        trajectory: std::mem::take(&mut decisive.trajectory),
        wall_us: started.elapsed().as_secs_f64() * 1e6,
    })
}

/// The report of a pose the metric found `blocked` (docs/contact-modes.md): the
/// object held to the task's motion by a joint on it, driven along the task,
/// with the environment's supports.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct BlockedReport {
    /// The verdict (`pass`: the object did not move forward along the task).
    pub verdict: Verdict,
    /// The driving wrench's coefficient along the unit task wrench, N·m or N.
    pub drive: f64,
    /// What constrains the motion (the joint on the task's motion).
    pub constraint: Constraint,
    /// Unit of the task coordinate (`rad` or `m`).
    pub task_unit: &'static str,
    /// Time step, s.
    pub dt_s: f64,
    /// Horizon, s.
    pub horizon_s: f64,
    /// The tolerances.
    pub tolerances: Tolerances,
    /// Displacement along the task at the end of the horizon.
    pub task_displacement: f64,
    /// Measured acceleration along the task.
    pub accel_measured: f64,
    /// Per environment contact: its mode, the simulated force.
    pub environment: Vec<ContactReport>,
    /// The sampled trajectory (not serialized).
    #[serde(skip)]
    pub trajectory: Vec<SimStep>,
    /// Wall time, µs.
    pub wall_us: f64,
}

/// Checks a `blocked` pose: `check` holds the object, its supports and the
/// task, and `check.supports` the joint that holds the object to the task's
/// motion (a hinge on a rotation, a slide on a translation; the caller adds
/// it); no finger loads are needed. The object is driven along the task by
/// `drive` times the unit task wrench over the horizon; the supports must
/// stop it: it must not move forward ([`crate::judge_blocked`]).
pub fn validate_blocked(check: &PoseCheck, settings: &SimSettings, drive: f64) -> Result<BlockedReport, SimError> {
    let started = Instant::now();
    settings.validate()?;
    if !(drive.is_finite() && drive > 0.0) {
        return Err(SimError::Invalid { field: "drive".into(), message: format!("must be positive, got {drive}") });
    }
    if !check.supports.iter().any(|s| matches!(s, Support::Hinge { .. } | Support::Slide { .. })) {
        return Err(SimError::Invalid {
            field: "supports".into(),
            message: "a blocked pose's check needs a hinge or a slide on the task's motion".into(),
        });
    }
    let tolerances = settings.tolerances;
    let mut m = measure_resisted(check, settings, -drive)?;
    let verdict = crate::judge::judge_blocked(&m, drive, &check.environment, check.expected, &tolerances);
    Ok(BlockedReport {
        verdict,
        drive,
        constraint: m.constraint,
        task_unit: m.task_unit,
        dt_s: m.dt_s,
        horizon_s: m.horizon_s,
        tolerances,
        task_displacement: m.task_displacement,
        accel_measured: m.accel_measured,
        environment: contact_reports(&m, &check.environment),
        trajectory: std::mem::take(&mut m.trajectory),
        wall_us: started.elapsed().as_secs_f64() * 1e6,
    })
}

/// Runs a rollout: [`measure_rollout`], then [`crate::judge_rollout`] against
/// `spec.predicted_stop_s` with the tolerance `stop_rad` (pure-moment task)
/// or `stop_m`. `loads_at(world_from_body, coordinate)` is the caller's
/// solve at the simulated pose: `coordinate` is the first hinge's or slide's
/// joint coordinate, or the task coordinate `s` without joints; `None` (no
/// admissible loads) ends the rollout.
pub fn rollout<F>(spec: &RolloutSpec, settings: &RolloutSettings, loads_at: F) -> Result<RolloutReport, SimError>
where
    F: FnMut(&Isometry3<f64>, f64) -> Option<Vec<FingerLoad>>,
{
    let started = Instant::now();
    let m = measure_rollout(spec, settings, loads_at)?;
    let tol = if spec.task.pitch_m.is_none() { settings.tolerances.stop_rad } else { settings.tolerances.stop_m };
    let verdict = judge_rollout(&m, spec.predicted_stop_s, tol, settings.max_duration_s, spec.expected);
    Ok(RolloutReport {
        verdict,
        unit: m.unit,
        predicted_stop_s: spec.predicted_stop_s,
        simulated_stop_s: m.simulated_stop_s,
        stop_error: spec.predicted_stop_s.map(|p| m.simulated_stop_s - p),
        stop_tolerance: tol,
        ended_by: m.ended_by.as_str(),
        duration_s: m.duration_s,
        steps: m.steps,
        solves: m.solves,
        dt_s: m.dt_s,
        samples: m.samples,
        trajectory: m.trajectory,
        wall_us: started.elapsed().as_secs_f64() * 1e6,
    })
}
