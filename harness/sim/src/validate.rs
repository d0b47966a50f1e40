//! One pose's check (SPEC section 6): the inputs ([`PoseCheck`]), the report
//! ([`PoseReport`]) and [`validate_pose`], which measures
//! ([`crate::measure_pose`]: the loads applied from rest over a short horizon
//! in rapier) and then judges ([`crate::judge_pose`]: the figures against
//! what `eta` predicts). The motion coordinate and the prediction
//! `s'' = eta / I_eff` are explained in `measure.rs`, the verdict rules in
//! `judge.rs`.

use std::time::Instant;

use nalgebra::Vector3;
use schemars::JsonSchema;
use serde::Serialize;

use crate::error::SimError;
use crate::judge::{judge_pose, Disagreement, DynamicReaction};
use crate::load::FingerLoad;
use crate::measure::{measure_pose, Constraint, StickingReport};
use crate::object::SimObject;
use crate::settings::{SimSettings, Tolerances};
use crate::support::{StickingContact, Support};
use crate::trajectory::SimStep;
use crate::twist::{SpatialTwist, TaskScrew};
use crate::verdict::{Verdict, VerdictKind};

/// Everything one pose's check needs, in the world frame at that pose.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PoseCheck {
    /// The object at the pose.
    pub object: SimObject,
    /// The environment supports.
    pub supports: Vec<Support>,
    /// The environment contacts the metric treated as sticking cones (tracked for slip and separation).
    pub sticking: Vec<StickingContact>,
    /// The optimal finger wrenches of the pose's solve.
    pub loads: Vec<FingerLoad>,
    /// The task screw (world).
    pub task: TaskScrew,
    /// The pose's metric `eta`.
    pub eta: f64,
    /// The motion the task means, as a world twist; `None`: derived (a joint's
    /// coordinate; for a pure moment with collinear sticking contacts parallel
    /// to `l`, the rotation about that edge; else [`TaskScrew::default_motion`]).
    pub motion: Option<SpatialTwist>,
    /// The metric's total environment force (world, N), for the figures of a disagreement.
    pub model_environment_force_world_n: Option<Vector3<f64>>,
    /// The verdict the scenario expects (`None`: pass).
    pub expected: Option<VerdictKind>,
}

impl PoseCheck {
    /// A check with no supports, no sticking contacts and nothing expected.
    #[must_use]
    pub fn new(object: SimObject, loads: Vec<FingerLoad>, task: TaskScrew, eta: f64) -> Self {
        Self {
            object,
            supports: Vec::new(),
            sticking: Vec::new(),
            loads,
            task,
            eta,
            motion: None,
            model_environment_force_world_n: None,
            expected: None,
        }
    }

    /// With a support.
    #[must_use]
    pub fn with_support(mut self, support: Support) -> Self {
        self.supports.push(support);
        self
    }

    /// With a sticking environment contact.
    #[must_use]
    pub fn with_sticking(mut self, contact: StickingContact) -> Self {
        self.sticking.push(contact);
        self
    }

    /// With an expected verdict (a documented, known disagreement).
    #[must_use]
    pub fn expecting(mut self, kind: VerdictKind) -> Self {
        self.expected = Some(kind);
        self
    }
}

/// The report of one pose.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct PoseReport {
    /// The verdict.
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
    /// Acceleration window, s.
    pub accel_window_s: f64,
    /// The tolerances applied.
    pub tolerances: Tolerances,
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
    /// `I_eff` of the constrained (or the model's) motion, kg·m² or kg.
    pub effective_inertia: Option<f64>,
    /// `|measured - predicted| / |predicted|`.
    pub accel_rel_error: Option<f64>,
    /// The power of the applied loads (fingers, weight, joint springs) on the
    /// unit constrained motion at the start: the generalized force, which the
    /// metric's balance says is `eta` (N·m or N). A frame or sign error in the
    /// loads shows here before any simulation.
    pub applied_generalized_force: Option<f64>,
    /// The sticking contacts.
    pub sticking: Vec<StickingReport>,
    /// Largest slip of any sticking contact, m.
    pub max_slip_m: f64,
    /// Largest separation of any sticking contact, m.
    pub max_separation_m: f64,
    /// Environment force over the window (momentum balance), world, N.
    #[schemars(with = "[f64; 3]")]
    pub sim_environment_force_world_n: Vector3<f64>,
    /// Where sticking contacts hold a constrained motion: the reaction they must supply.
    pub dynamic_reaction: Option<DynamicReaction>,
    /// Present for `model_disagrees`, and for sliding contacts whatever the verdict.
    pub disagreement: Option<Disagreement>,
    /// The sampled state, every [`SimSettings::trajectory_every_steps`] (the start and the last step always).
    #[serde(skip)]
    pub trajectory: Vec<SimStep>,
    /// Wall time of the simulation, µs.
    pub wall_us: f64,
}

/// Runs one pose's check: [`measure_pose`], then [`judge_pose`] with the
/// check's `eta` and expectation and the tolerances of `settings`. Errors
/// only on bad input or a diverging simulation; a failed check is a verdict.
pub fn validate_pose(check: &PoseCheck, settings: &SimSettings) -> Result<PoseReport, SimError> {
    let started = Instant::now();
    settings.validate()?;
    if !check.eta.is_finite() {
        return Err(SimError::Invalid { field: "eta".into(), message: format!("must be finite, got {}", check.eta) });
    }
    let m = measure_pose(check, settings)?;
    let tolerances = settings.tolerances;
    let judgement = judge_pose(&m, check.eta, check.expected, &tolerances);
    Ok(PoseReport {
        verdict: judgement.verdict,
        eta: check.eta,
        constraint: m.constraint,
        task_unit: m.task_unit,
        dt_s: m.dt_s,
        horizon_s: m.horizon_s,
        accel_window_s: m.accel_window_s,
        tolerances,
        task_displacement: m.task_displacement,
        rotation_rad: m.rotation_rad,
        com_translation_m: m.com_translation_m,
        accel_measured: m.accel_measured,
        accel_predicted: judgement.accel_predicted,
        effective_inertia: m.effective_inertia,
        accel_rel_error: judgement.accel_rel_error,
        applied_generalized_force: m.applied_generalized_force,
        sticking: m.sticking,
        max_slip_m: m.max_slip_m,
        max_separation_m: m.max_separation_m,
        sim_environment_force_world_n: m.sim_environment_force_world_n,
        dynamic_reaction: judgement.dynamic_reaction,
        disagreement: judgement.disagreement,
        trajectory: m.trajectory,
        wall_us: started.elapsed().as_secs_f64() * 1e6,
    })
}
