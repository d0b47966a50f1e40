//! Judgement: the verdict rules of a pose check ([`judge_pose`]) and of a
//! rollout ([`judge_rollout`]), as pure functions of the measurements, the
//! metric's `eta` (or its predicted stop), the tolerances and the expected
//! verdict (SPEC section 6). No simulation, no rapier type: the figures come
//! from [`crate::measure_pose`] or [`crate::measure_rollout`], or by hand.
//!
//! The rules of a pose, in order:
//! - sliding contacts ([`Constraint::SlidingContacts`]): the metric's cone
//!   model does not describe the motion. `pass` if the simulation agrees with
//!   `eta` anyway (`eta > 0`: moved, and the acceleration is within
//!   `accel_rel` of `eta / I_eff`; `eta <= 0`: did not move), else
//!   `model_disagrees`; the figures are reported either way;
//! - `eta > 0`: `pass` if it moved more than `motion`, the acceleration is
//!   within `accel_rel` of `eta / I_eff` (where the supports constrain the
//!   motion), slip and separation are within `slip_m` and `separation_m`, and
//!   the applied generalized force is within `accel_rel` of `eta`. Otherwise
//!   `model_disagrees` when friction explains it (the loads are consistent,
//!   the sticking contacts slid more than [`SLIP_EVIDENCE`] of `slip_m`, and
//!   following the motion at `eta / I_eff` needs more friction than they
//!   have), else `fail`;
//! - `eta <= 0`: `pass` if it did not move more than `motion`, else `fail`.
//!
//! A rollout passes when it settled within the stop tolerance of the
//! predicted zero crossing of `eta`, or kept moving when none is predicted.

use nalgebra::Vector3;
use serde::Serialize;

use crate::measure::{Constraint, PoseMeasurement};
use crate::rollout::{RolloutEnd, RolloutMeasurement};
use crate::settings::Tolerances;
use crate::verdict::{Verdict, VerdictKind};

/// A `model_disagrees` explained by friction needs the sticking contacts to
/// have visibly slid: more than this fraction of the slip tolerance (the
/// poses that hold slide at most about 0.05 mm in 50 ms).
pub const SLIP_EVIDENCE: f64 = 0.1;

/// The environment force that the sticking contacts must supply for the
/// object to accelerate from rest at `eta / I_eff` along the constrained
/// motion (Newton: `m a_com - f_fingers - m g`). The metric balances forces
/// quasi-statically: this force differs from the metric's by the inertial
/// term `m a_com`, and may leave the friction cone the metric kept it in.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DynamicReaction {
    /// The required total environment force (world), N.
    pub force_world_n: Vector3<f64>,
    /// Its component along the contacts' normal (into the object), N.
    pub normal_n: f64,
    /// Its tangential magnitude, N.
    pub tangential_n: f64,
    /// `tangential / normal` (infinite when the normal force is not positive).
    pub friction_ratio: f64,
    /// The smallest friction coefficient of the sticking contacts.
    pub friction: f64,
    /// The same ratio of the metric's environment force, when given.
    pub model_friction_ratio: Option<f64>,
}

/// The figures of a disagreement between the metric's model and the physics.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Disagreement {
    /// What the model assumes that the physics does not do.
    pub assumption: String,
    /// `eta / I_eff` along the task motion: what the model's balance implies.
    pub model_accel: f64,
    /// Measured acceleration along the task.
    pub sim_accel: f64,
    /// `0.5 model_accel T^2`.
    pub model_displacement: f64,
    /// Measured displacement along the task over the horizon.
    pub sim_displacement: f64,
    /// The metric's environment force along the task direction, N (when given).
    pub model_environment_force_along_task_n: Option<f64>,
    /// The simulated environment force along the task direction (momentum balance over the window), N.
    pub sim_environment_force_along_task_n: f64,
    /// For a quasi-static disagreement: `|f_t| / f_n` the sticking contacts need to follow the motion.
    pub required_friction_ratio: Option<f64>,
    /// Their friction coefficient.
    pub friction: Option<f64>,
}

/// The verdict of one pose and the model's figures it was decided on.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PoseJudgement {
    /// The verdict.
    pub verdict: Verdict,
    /// `eta / I_eff` where the supports constrain the motion.
    pub accel_predicted: Option<f64>,
    /// `|measured - predicted| / |predicted|`.
    pub accel_rel_error: Option<f64>,
    /// Where sticking contacts hold a constrained motion: the reaction they must supply at `accel_predicted`.
    pub dynamic_reaction: Option<DynamicReaction>,
    /// Present for `model_disagrees`, and for sliding contacts whatever the verdict.
    pub disagreement: Option<Disagreement>,
}

/// Decides one pose's verdict from its measurement, the metric's `eta`, the
/// tolerances and what the scenario expects (`None`: pass). Pure: the module
/// docs list the rules.
#[must_use]
pub fn judge_pose(
    measurement: &PoseMeasurement,
    eta: f64,
    expected: Option<VerdictKind>,
    tolerances: &Tolerances,
) -> PoseJudgement {
    let m = measurement;
    let tol = tolerances;
    let (s, accel_measured, unit) = (m.task_displacement, m.accel_measured, m.task_unit);
    let (max_slip_m, max_separation_m) = (m.max_slip_m, m.max_separation_m);
    let horizon = m.horizon_s;

    let model_accel = m.effective_inertia.filter(|i| *i > 0.0).map(|i| eta / i);
    let accel_predicted = if m.constraint.constrains_the_motion() { model_accel } else { None };
    let rel = |pred: f64| (accel_measured - pred).abs() / pred.abs().max(1e-12);
    let applied_generalized_force = m.applied_generalized_force;
    let loads_consistent = applied_generalized_force.is_some_and(|q| (q - eta).abs() <= tol.accel_rel * eta.abs());
    let dynamic_reaction = match (m.constraint, m.reaction, accel_predicted) {
        (Constraint::StickingAxis, Some(basis), Some(a)) => Some(basis.at(a)),
        _ => None,
    };
    let accel_rel_error = accel_predicted.map(rel);
    let moved = s > tol.motion;
    let disagreement_at = |assumption: &str, model: f64| Disagreement {
        assumption: assumption.into(),
        model_accel: model,
        sim_accel: accel_measured,
        model_displacement: 0.5 * model * horizon * horizon,
        sim_displacement: s,
        model_environment_force_along_task_n: m.model_environment_force_along_task_n,
        sim_environment_force_along_task_n: m.sim_environment_force_along_task_n,
        required_friction_ratio: None,
        friction: None,
    };

    let mut disagreement = None;
    let (kind, reason) = if m.constraint == Constraint::SlidingContacts {
        let model = model_accel.unwrap_or(0.0);
        let d = disagreement_at(
            "the metric treats the environment contacts as sticking friction cones, but the task motion slides them: \
             physics gives kinetic friction opposing the motion",
            model,
        );
        let figures = format!(
            "model: eta/I = {model:.4} {unit}/s², displacement {:.3e} {unit}; simulation: {accel_measured:.4} {unit}/s², {s:.3e} {unit}; \
             environment force along the task: model {}, simulation {:.3} N",
            d.model_displacement,
            d.model_environment_force_along_task_n.map_or("n/a".to_string(), |f| format!("{f:.3} N")),
            d.sim_environment_force_along_task_n
        );
        disagreement = Some(d);
        let agrees = if eta > 0.0 { moved && rel(model) <= tol.accel_rel } else { !moved };
        if agrees {
            (VerdictKind::Pass, format!("sliding contacts, yet the simulation agrees with eta = {eta:.4}: {figures}"))
        } else {
            (VerdictKind::ModelDisagrees, format!("eta = {eta:.4} but the contacts must slide: {figures}"))
        }
    } else if eta > 0.0 {
        let mut problems = Vec::new();
        if !moved {
            problems.push(format!(
                "did not move in the task direction (displacement {s:.3e} {unit} <= {:.1e})",
                tol.motion
            ));
        }
        if let (Some(pred), Some(err)) = (accel_predicted, accel_rel_error) {
            if err > tol.accel_rel {
                problems.push(format!(
                    "acceleration {accel_measured:.4} vs eta/I = {pred:.4} {unit}/s² (error {:.2}% > {:.0}%)",
                    err * 100.0,
                    tol.accel_rel * 100.0
                ));
            }
        }
        if max_slip_m > tol.slip_m {
            problems.push(format!("sticking contacts slipped {:.3} mm > {:.3} mm", max_slip_m * 1e3, tol.slip_m * 1e3));
        }
        if max_separation_m > tol.separation_m {
            problems.push(format!(
                "sticking contacts separated {:.3} mm > {:.3} mm",
                max_separation_m * 1e3,
                tol.separation_m * 1e3
            ));
        }
        if let Some(q) = applied_generalized_force.filter(|_| !loads_consistent) {
            problems.push(format!("the loads' generalized force along the constrained motion is {q:.4}, not eta (a frame or sign error in the loads?)"));
        }
        if problems.is_empty() {
            let accel = match (accel_predicted, accel_rel_error) {
                (Some(p), Some(e)) => {
                    format!(", acceleration {accel_measured:.4} vs eta/I = {p:.4} {unit}/s² ({:.2}%)", e * 100.0)
                }
                _ => String::new(),
            };
            (
                VerdictKind::Pass,
                format!(
                    "eta = {eta:.4} > 0: moved {s:.3e} {unit} along the task{accel}, slip {:.3} mm, separation {:.3} mm",
                    max_slip_m * 1e3,
                    max_separation_m * 1e3
                ),
            )
        } else if let Some(dr) = dynamic_reaction
            .as_ref()
            .filter(|d| loads_consistent && max_slip_m > SLIP_EVIDENCE * tol.slip_m && d.friction_ratio > d.friction)
        {
            disagreement = Some(Disagreement {
                required_friction_ratio: Some(dr.friction_ratio),
                friction: Some(dr.friction),
                ..disagreement_at(
                    "the metric balances forces quasi-statically; accelerating at eta/I from rest adds the inertial force \
                     m a_com, which takes the sticking contacts' force out of their friction cone",
                    model_accel.unwrap_or(0.0),
                )
            });
            (
                VerdictKind::ModelDisagrees,
                format!(
                    "eta = {eta:.4} > 0 but {}: following the motion at eta/I needs |f_t|/f_n = {:.3} at the sticking contacts \
                     (the metric's quasi-static forces: {}) > mu = {:.3}",
                    problems.join("; "),
                    dr.friction_ratio,
                    dr.model_friction_ratio.map_or("n/a".to_string(), |r| format!("{r:.3}")),
                    dr.friction
                ),
            )
        } else {
            (VerdictKind::Fail, format!("eta = {eta:.4} > 0 but {}", problems.join("; ")))
        }
    } else if moved {
        (
            VerdictKind::Fail,
            format!(
                "eta = {eta:.4} <= 0 but the object moved {s:.3e} {unit} in the task direction (> {:.1e})",
                tol.motion
            ),
        )
    } else {
        (
            VerdictKind::Pass,
            format!("eta = {eta:.4} <= 0 and the object did not move in the task direction ({s:.3e} {unit})"),
        )
    };

    PoseJudgement {
        verdict: Verdict::new(kind, reason, expected),
        accel_predicted,
        accel_rel_error,
        dynamic_reaction,
        disagreement,
    }
}

/// Decides a rollout's verdict from its measurement, the predicted zero
/// crossing of `eta` (`None`: none predicted), the tolerance on the stop
/// (rad or m, the unit of the coordinate), the rollout's longest duration
/// (s, for the reason) and what the scenario expects (`None`: pass). Pure.
#[must_use]
pub fn judge_rollout(
    measurement: &RolloutMeasurement,
    predicted_stop_s: Option<f64>,
    stop_tolerance: f64,
    max_duration_s: f64,
    expected: Option<VerdictKind>,
) -> Verdict {
    let stop_s = measurement.simulated_stop_s;
    let unit = measurement.unit;
    let tol = stop_tolerance;
    let stop_error = predicted_stop_s.map(|p| stop_s - p);
    let (kind, reason) = match (measurement.ended_by, predicted_stop_s, stop_error) {
        (RolloutEnd::Settled, Some(p), Some(e)) if e.abs() <= tol => {
            (VerdictKind::Pass, format!("stopped at s = {stop_s:.5} {unit}, predicted zero crossing {p:.5} {unit} (error {e:+.2e}, tolerance {tol:.2e})"))
        }
        (RolloutEnd::Settled, Some(p), Some(e)) => (
            VerdictKind::Fail,
            format!("stopped at s = {stop_s:.5} {unit}, predicted zero crossing {p:.5} {unit}: error {e:+.2e} exceeds {tol:.2e}"),
        ),
        (RolloutEnd::Settled, _, _) => (VerdictKind::Fail, format!("stopped at s = {stop_s:.5} {unit} although eta has no predicted zero crossing")),
        (RolloutEnd::NoSolution, _, _) => (VerdictKind::Fail, format!("the solve found no admissible loads at s = {stop_s:.5} {unit}")),
        (RolloutEnd::MaxDuration, Some(p), _) => (
            VerdictKind::Fail,
            format!("did not settle within {max_duration_s} s (at s = {stop_s:.5} {unit}, predicted stop {p:.5} {unit})"),
        ),
        (RolloutEnd::MaxDuration, None, _) => (VerdictKind::Pass, format!("no zero crossing predicted and the object kept moving (s = {stop_s:.5} {unit})")),
    };
    Verdict::new(kind, reason, expected)
}
