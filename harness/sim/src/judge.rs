//! Judgement: the verdict rules of a pose check and of a rollout
//! ([`judge_rollout`]), as pure functions of the measurements, the metric's
//! `eta` (or its predicted stop), the tolerances and the expected verdict. No
//! simulation, no rapier type: the figures come from [`crate::measure_pose`],
//! [`crate::measure_resisted`] or [`crate::measure_rollout`], or by hand.
//!
//! A pose's verdict (docs/simulation.md) is the bracket ([`judge_bracket`]) for
//! `eta > 0`: resisted by `(1 - delta) eta` the object accelerates at
//! `delta eta / I_eff` within `bracket_accel` of `eta / I_eff` where the
//! motion is constrained (else moves forward), the contacts in their modes;
//! resisted by `(1 + delta) eta` it does not accelerate (or move) forward.
//! For `eta <= 0` ([`judge_at_rest`]) it does not move forward with nothing
//! resisting. A non-pass is `model_disagrees` when the model leaves out what
//! decides it (sticking cones the motion slides, contacts the problem does
//! not have that carry force or block the motion), else `fail`.
//!
//! [`judge_pose`] assesses the run from rest with the full `eta` (the
//! `dynamic` figures, not the verdict), by these rules, in order:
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
use schemars::JsonSchema;
use serde::Serialize;

use crate::figures::DynamicReaction;
use crate::measure::{Constraint, PoseMeasurement};
use crate::reasons::{blocking_reason, carries_force, model_reason, total_normal_n};
use crate::rollout::{RolloutEnd, RolloutMeasurement};
use crate::settings::Tolerances;
use crate::support::{EnvironmentContact, ExpectedMode};
use crate::verdict::{Verdict, VerdictKind};

/// A `model_disagrees` explained by friction needs the sticking contacts to
/// have visibly slid: more than this fraction of the slip tolerance (the
/// poses that hold slide at most about 0.05 mm in 50 ms).
pub const SLIP_EVIDENCE: f64 = 0.1;

/// The figures of a disagreement between the metric's model and the physics.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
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

/// A friction ratio `|f_t| / f_n` in words: a number, or, where the normal
/// force is not positive (the ratio is infinite), that no friction can give it.
fn ratio_text(ratio: f64) -> String {
    if ratio.is_finite() {
        format!("|f_t|/f_n = {ratio:.3}")
    } else {
        "a normal force <= 0 (no friction ratio)".to_string()
    }
}

/// What following the motion asks of the sticking contacts, against their `mu`.
fn required_friction_text(dr: &DynamicReaction) -> String {
    if dr.friction_ratio.is_finite() {
        format!("needs |f_t|/f_n = {:.3} at the sticking contacts > mu = {:.3}", dr.friction_ratio, dr.friction)
    } else {
        format!(
            "would need the sticking contacts to pull on the object (normal force {:.3} N <= 0): no friction \
             coefficient (mu = {:.3}) can hold them",
            dr.normal_n, dr.friction
        )
    }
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
    let p = PoseFigures::new(measurement, eta, tolerances);
    let (s, unit) = (p.m.task_displacement, p.m.task_unit);
    let tol = tolerances;

    let (kind, reason, disagreement) = if p.m.constraint == Constraint::SlidingContacts {
        p.sliding()
    } else if eta > 0.0 {
        p.moving_forward()
    } else if p.moved {
        (
            VerdictKind::Fail,
            format!(
                "eta = {eta:.4} <= 0 but the object moved {s:.3e} {unit} in the task direction (> {:.1e})",
                tol.motion
            ),
            None,
        )
    } else {
        (
            VerdictKind::Pass,
            format!("eta = {eta:.4} <= 0 and the object did not move in the task direction ({s:.3e} {unit})"),
            None,
        )
    };

    PoseJudgement {
        verdict: Verdict::new(kind, reason, expected),
        accel_predicted: p.accel_predicted,
        accel_rel_error: p.accel_rel_error,
        dynamic_reaction: p.dynamic_reaction,
        disagreement,
    }
}

/// A pose's measurement with the figures [`judge_pose`] derives from it and `eta`.
struct PoseFigures<'a> {
    m: &'a PoseMeasurement,
    eta: f64,
    tol: &'a Tolerances,
    /// `eta / I_eff`, constrained or not.
    model_accel: Option<f64>,
    accel_predicted: Option<f64>,
    accel_rel_error: Option<f64>,
    /// The loads' generalized force along the constrained motion is `eta`.
    loads_consistent: bool,
    dynamic_reaction: Option<DynamicReaction>,
    moved: bool,
}

/// A verdict's kind, its reason and the disagreement's figures, if any.
type PoseOutcome = (VerdictKind, String, Option<Disagreement>);

impl<'a> PoseFigures<'a> {
    fn new(m: &'a PoseMeasurement, eta: f64, tol: &'a Tolerances) -> Self {
        let model_accel = m.effective_inertia.filter(|i| *i > 0.0).map(|i| eta / i);
        let accel_predicted = if m.constraint.constrains_the_motion() { model_accel } else { None };
        let loads_consistent =
            m.applied_generalized_force.is_some_and(|q| (q - eta).abs() <= tol.accel_rel * eta.abs());
        let dynamic_reaction = match (m.constraint, m.reaction, accel_predicted) {
            (Constraint::StickingAxis, Some(basis), Some(a)) => Some(basis.at(a)),
            _ => None,
        };
        let mut figures = PoseFigures {
            m,
            eta,
            tol,
            model_accel,
            accel_predicted,
            accel_rel_error: None,
            loads_consistent,
            dynamic_reaction,
            moved: m.task_displacement > tol.motion,
        };
        figures.accel_rel_error = accel_predicted.map(|pred| figures.rel(pred));
        figures
    }

    /// `|measured - pred| / |pred|`.
    fn rel(&self, pred: f64) -> f64 {
        (self.m.accel_measured - pred).abs() / pred.abs().max(1e-12)
    }

    fn disagreement_at(&self, assumption: &str, model: f64) -> Disagreement {
        let m = self.m;
        let horizon = m.horizon_s;
        Disagreement {
            assumption: assumption.into(),
            model_accel: model,
            sim_accel: m.accel_measured,
            model_displacement: 0.5 * model * horizon * horizon,
            sim_displacement: m.task_displacement,
            model_environment_force_along_task_n: m.model_environment_force_along_task_n,
            sim_environment_force_along_task_n: m.sim_environment_force_along_task_n,
            required_friction_ratio: None,
            friction: None,
        }
    }

    /// The task motion slides the environment contacts the metric held sticking.
    fn sliding(&self) -> PoseOutcome {
        let (eta, tol) = (self.eta, self.tol);
        let (s, accel_measured, unit) = (self.m.task_displacement, self.m.accel_measured, self.m.task_unit);
        let model = self.model_accel.unwrap_or(0.0);
        let d = self.disagreement_at(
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
        let agrees = if eta > 0.0 { self.moved && self.rel(model) <= tol.accel_rel } else { !self.moved };
        if agrees {
            (
                VerdictKind::Pass,
                format!("sliding contacts, yet the simulation agrees with eta = {eta:.4}: {figures}"),
                Some(d),
            )
        } else {
            (VerdictKind::ModelDisagrees, format!("eta = {eta:.4} but the contacts must slide: {figures}"), Some(d))
        }
    }

    /// What keeps a pose with `eta > 0` from passing (none: it passes).
    fn forward_problems(&self) -> Vec<String> {
        let tol = self.tol;
        let (s, accel_measured, unit) = (self.m.task_displacement, self.m.accel_measured, self.m.task_unit);
        let (max_slip_m, max_separation_m) = (self.m.max_slip_m, self.m.max_separation_m);
        let mut problems = Vec::new();
        if !self.moved {
            problems.push(format!(
                "did not move in the task direction (displacement {s:.3e} {unit} <= {:.1e})",
                tol.motion
            ));
        }
        if let (Some(pred), Some(err)) = (self.accel_predicted, self.accel_rel_error) {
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
        if let Some(q) = self.m.applied_generalized_force.filter(|_| !self.loads_consistent) {
            problems.push(format!("the loads' generalized force along the constrained motion is {q:.4}, not eta (a frame or sign error in the loads?)"));
        }
        problems
    }

    /// `eta > 0`: the object must move forward (at `eta / I_eff` where constrained).
    fn moving_forward(&self) -> PoseOutcome {
        let (eta, tol) = (self.eta, self.tol);
        let (s, accel_measured, unit) = (self.m.task_displacement, self.m.accel_measured, self.m.task_unit);
        let (max_slip_m, max_separation_m) = (self.m.max_slip_m, self.m.max_separation_m);
        let problems = self.forward_problems();
        if problems.is_empty() {
            let accel = match (self.accel_predicted, self.accel_rel_error) {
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
                None,
            )
        } else if let Some(dr) = self.dynamic_reaction.as_ref().filter(|d| {
            self.loads_consistent && max_slip_m > SLIP_EVIDENCE * tol.slip_m && d.friction_ratio > d.friction
        }) {
            let disagreement = Disagreement {
                required_friction_ratio: Some(dr.friction_ratio),
                friction: Some(dr.friction),
                ..self.disagreement_at(
                    "the metric balances forces quasi-statically; accelerating at eta/I from rest adds the inertial force \
                     m a_com, which takes the sticking contacts' force out of their friction cone",
                    self.model_accel.unwrap_or(0.0),
                )
            };
            (
                VerdictKind::ModelDisagrees,
                format!(
                    "eta = {eta:.4} > 0 but {}: following the motion at eta/I {} (the metric's quasi-static forces: {})",
                    problems.join("; "),
                    required_friction_text(dr),
                    dr.model_friction_ratio.map_or("n/a".to_string(), ratio_text),
                ),
                Some(disagreement),
            )
        } else {
            (VerdictKind::Fail, format!("eta = {eta:.4} > 0 but {}", problems.join("; ")), None)
        }
    }
}

/// One resisted run of the bracket check: the figures and whether its condition holds.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct BracketRun {
    /// The coefficient `r` of the resisting wrench `-r w` along the task (N·m or N).
    pub resistance: f64,
    /// Displacement along the task over the horizon (rad or m).
    pub displacement: f64,
    /// Measured acceleration along the task (per s²).
    pub accel_measured: f64,
    /// What the metric predicts: `(eta - r) / I_eff`, where the motion is constrained.
    pub accel_expected: Option<f64>,
    /// `|measured - expected| / (|eta| / I_eff)`: the error as a fraction of `eta`.
    pub accel_error: Option<f64>,
    /// A free body: its spatial acceleration against `(eta - r) M^-1 w`, the
    /// error as a fraction of `|eta M^-1 w|` (kinetic-energy norm).
    pub spatial_accel_error: Option<f64>,
    /// Largest slip of a contact the metric holds (sticking), m.
    pub max_slip_m: f64,
    /// Largest separation of a contact the metric holds, m.
    pub max_separation_m: f64,
    /// Whether the run does what `eta` says it must.
    pub holds: bool,
    /// What it did not do (empty when it holds).
    pub findings: Vec<String>,
}

/// The bracket check of docs/simulation.md: `-(1 - delta) eta` along the task
/// must let the object move forward, `-(1 + delta) eta` must not.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct Bracket {
    /// `delta`.
    pub delta: f64,
    /// The run resisted by `(1 - delta) eta`: it must move forward.
    pub forward: BracketRun,
    /// The run resisted by `(1 + delta) eta`: it must not move forward.
    pub backward: BracketRun,
}

/// `0.5 a T^2`.
fn displacement_of(accel: f64, horizon_s: f64) -> f64 {
    0.5 * accel * horizon_s * horizon_s
}

/// What the contacts of the metric's problem did in a run, against their modes.
fn contact_findings(m: &PoseMeasurement, contacts: &[EnvironmentContact], tol: &Tolerances) -> Vec<String> {
    let mut out = Vec::new();
    if m.max_slip_m > tol.slip_m {
        out.push(format!("sticking contacts slipped {:.3} mm > {:.3} mm", m.max_slip_m * 1e3, tol.slip_m * 1e3));
    }
    if m.max_separation_m > tol.separation_m {
        out.push(format!(
            "sticking contacts separated {:.3} mm > {:.3} mm",
            m.max_separation_m * 1e3,
            tol.separation_m * 1e3
        ));
    }
    let total_normal = total_normal_n(m);
    for (c, (motion, force)) in contacts.iter().zip(m.sticking.iter().zip(&m.contact_forces)) {
        match c.mode {
            ExpectedMode::Sliding { slip_world } => {
                let slip = motion.slip_world_m;
                let dir = slip_world.try_normalize(1e-12).unwrap_or_else(Vector3::zeros);
                // a contact that only spins has no slip direction to check
                if dir.norm() > 0.0 && slip.norm() > 0.0 && slip.dot(&dir) < 0.9 * slip.norm() {
                    out.push(format!(
                        "{} slid along ({:.2}, {:.2}, {:.2}), not the predicted ({:.2}, {:.2}, {:.2})",
                        c.name,
                        slip.x / slip.norm(),
                        slip.y / slip.norm(),
                        slip.z / slip.norm(),
                        dir.x,
                        dir.y,
                        dir.z
                    ));
                }
                if force.normal_n > 1e-6 && c.friction > 0.0 {
                    let ratio = force.tangential_n / force.normal_n;
                    if (ratio - c.friction).abs() > 0.1 * c.friction {
                        out.push(format!(
                            "{} slides with |f_t|/f_n = {ratio:.3}, not mu = {:.3} (kinetic friction)",
                            c.name, c.friction
                        ));
                    }
                }
            }
            ExpectedMode::Separating => {
                if carries_force(force.normal_n, total_normal) {
                    out.push(format!(
                        "{} should come apart but carries {:.3} N of the environment's {:.3} N",
                        c.name, force.normal_n, total_normal
                    ));
                }
            }
            ExpectedMode::Sticking | ExpectedMode::Blocked => {}
        }
    }
    out
}

/// The figures of a run of the bracket and its condition. `forward`: it must
/// move forward (at `(eta - r) / I_eff` where constrained); else it must not.
fn bracket_run(
    m: &PoseMeasurement,
    eta: f64,
    contacts: &[EnvironmentContact],
    tol: &Tolerances,
    forward: bool,
) -> BracketRun {
    let unit = m.task_unit;
    let inertia = m.effective_inertia.filter(|i| *i > 0.0);
    let accel_expected = inertia.filter(|_| m.constraint.constrains_the_motion()).map(|i| (eta - m.resistance) / i);
    let scale = inertia.map(|i| eta.abs() / i);
    let accel_error = accel_expected.zip(scale).map(|(e, s)| (m.accel_measured - e).abs() / s.max(1e-300));
    let mut findings = Vec::new();
    // the displacement a fraction bracket_accel of eta/I gives over the horizon
    let resolution = scale.map_or(0.0, |s| displacement_of(tol.bracket_accel * s, m.horizon_s));
    // with contacts, rapier's soft contacts settle by up to `motion` under the loads
    let floor = if m.contact_forces.is_empty() { resolution } else { resolution.max(tol.motion) };
    // a free body: the metric's balance says the net applied wrench is (eta - r) w
    let spatial_accel_error = m.free.as_ref().map(|fa| fa.error(eta - m.resistance, eta));
    if let Some(err) = spatial_accel_error.filter(|e| *e > tol.bracket_accel) {
        findings.push(format!(
            "spatial acceleration off (eta - r) M^-1 w by {:.2}% of |eta M^-1 w| (> {:.1}%)",
            err * 100.0,
            tol.bracket_accel * 100.0
        ));
    }
    if forward {
        if let (Some(e), Some(err)) = (accel_expected, accel_error) {
            // constrained: the acceleration at the start decides (a spring or a limit may stop it later)
            if err > tol.bracket_accel {
                findings.push(format!(
                    "acceleration {:.4} vs (eta - r)/I = {e:.4} {unit}/s²: off by {:.2}% of eta/I (> {:.1}%)",
                    m.accel_measured,
                    err * 100.0,
                    tol.bracket_accel * 100.0
                ));
            }
        } else if m.task_displacement <= floor {
            findings.push(format!(
                "did not move forward: displacement {:.3e} {unit} (<= {floor:.3e} {unit})",
                m.task_displacement
            ));
        }
        findings.extend(contact_findings(m, contacts, tol));
    } else {
        if let Some(s) = scale.filter(|_| accel_expected.is_some()) {
            if m.accel_measured > tol.bracket_accel * s {
                findings.push(format!(
                    "accelerated forward at {:.4} {unit}/s² (more than {:.4}) against a resistance above eta",
                    m.accel_measured,
                    tol.bracket_accel * s
                ));
            }
        }
        if accel_expected.is_none() && m.task_displacement > floor {
            findings.push(format!(
                "moved forward {:.3e} {unit} (more than {floor:.3e} {unit}) against a resistance above eta",
                m.task_displacement
            ));
        }
    }
    BracketRun {
        resistance: m.resistance,
        displacement: m.task_displacement,
        accel_measured: m.accel_measured,
        accel_expected,
        accel_error,
        spatial_accel_error,
        max_slip_m: m.max_slip_m,
        max_separation_m: m.max_separation_m,
        holds: findings.is_empty(),
        findings,
    }
}

/// Decides a pose's verdict by the bracket (docs/simulation.md) from the runs
/// resisted by `(1 - delta) eta` and `(1 + delta) eta` (`eta > 0`). Pure.
#[must_use]
pub fn judge_bracket(
    forward: &PoseMeasurement,
    backward: &PoseMeasurement,
    eta: f64,
    contacts: &[EnvironmentContact],
    expected: Option<VerdictKind>,
    tolerances: &Tolerances,
) -> (Verdict, Bracket) {
    let delta = tolerances.bracket_delta;
    let f = bracket_run(forward, eta, contacts, tolerances, true);
    let b = bracket_run(backward, eta, contacts, tolerances, false);
    let unit = forward.task_unit;
    let blocked = blocking_reason(forward);
    let (kind, reason) = if f.holds && b.holds && blocked.is_none() {
        let accel = match (f.accel_expected, f.accel_error, f.spatial_accel_error) {
            (Some(e), Some(err), _) => format!(
                " at {:.4} {unit}/s² (delta eta/I = {e:.4}, error {:.2}% of eta/I)",
                f.accel_measured,
                err * 100.0
            ),
            (_, _, Some(err)) => format!(
                " (a free body: spatial acceleration (eta - r) M^-1 w within {:.2}% of |eta M^-1 w|, resisted by more \
                 within {:.2}%)",
                err * 100.0,
                b.spatial_accel_error.unwrap_or(0.0) * 100.0
            ),
            _ => String::new(),
        };
        (
            VerdictKind::Pass,
            format!(
                "eta = {eta:.4} bracketed: resisted by {:.4} it moved forward {:.3e} {unit}{accel}; resisted by {:.4} it did not ({:.3e} {unit})",
                f.resistance, f.displacement, b.resistance, b.displacement
            ),
        )
    } else if f.holds && b.holds {
        let why = blocked.unwrap_or_default();
        (
            VerdictKind::ModelDisagrees,
            format!(
                "eta = {eta:.4} bracketed over the {:.1} ms acceleration window, but {why}",
                forward.accel_window_s * 1e3
            ),
        )
    } else {
        let findings: Vec<String> = f
            .findings
            .iter()
            .map(|s| format!("resisted by (1 - {delta}) eta: {s}"))
            .chain(b.findings.iter().map(|s| format!("resisted by (1 + {delta}) eta: {s}")))
            .collect();
        match model_reason(forward) {
            Some(why) => (VerdictKind::ModelDisagrees, format!("eta = {eta:.4}: {}; {why}", findings.join("; "))),
            None => (VerdictKind::Fail, format!("eta = {eta:.4}: {}", findings.join("; "))),
        }
    };
    (Verdict::new(kind, reason, expected), Bracket { delta, forward: f, backward: b })
}

/// Decides a pose's verdict for `eta <= 0` from the run with the optimal
/// loads and nothing resisting: the object must not move forward. Pure.
#[must_use]
pub fn judge_at_rest(m: &PoseMeasurement, eta: f64, expected: Option<VerdictKind>, tolerances: &Tolerances) -> Verdict {
    let (s, unit) = (m.task_displacement, m.task_unit);
    let (kind, reason) = if s <= tolerances.motion {
        (VerdictKind::Pass, format!("eta = {eta:.4} <= 0 and the object did not move forward ({s:.3e} {unit})"))
    } else {
        let what =
            format!("eta = {eta:.4} <= 0 but the object moved forward {s:.3e} {unit} (> {:.1e})", tolerances.motion);
        match model_reason(m) {
            Some(why) => (VerdictKind::ModelDisagrees, format!("{what}; {why}")),
            None => (VerdictKind::Fail, what),
        }
    };
    Verdict::new(kind, reason, expected)
}

/// Decides a `blocked` pose's verdict (docs/contact-modes.md) from the run driven
/// along the task by `drive` (N·m or N) with the object held to the task's
/// motion: the supports must stop it, so it must not move forward, and the
/// contacts the metric found blocked must be what stops it (at least one
/// carries force). Pure.
#[must_use]
pub fn judge_blocked(
    m: &PoseMeasurement,
    drive: f64,
    contacts: &[EnvironmentContact],
    expected: Option<VerdictKind>,
    tolerances: &Tolerances,
) -> Verdict {
    let (s, unit) = (m.task_displacement, m.task_unit);
    let total = total_normal_n(m);
    let idle: Vec<&str> = contacts
        .iter()
        .zip(&m.contact_forces)
        .filter(|(c, f)| c.mode == ExpectedMode::Blocked && !carries_force(f.normal_n, total))
        .map(|(c, _)| c.name.as_str())
        .collect();
    let any_blocked = contacts.iter().any(|c| c.mode == ExpectedMode::Blocked);
    let (kind, reason) = if s > tolerances.motion {
        (
            VerdictKind::Fail,
            format!(
                "the metric says blocked, but driven along the task by {drive:.4} the object moved forward {s:.3e} {unit} (> {:.1e})",
                tolerances.motion
            ),
        )
    } else if any_blocked && idle.len() == contacts.iter().filter(|c| c.mode == ExpectedMode::Blocked).count() {
        (
            VerdictKind::Fail,
            format!(
                "driven along the task by {drive:.4} the object did not move ({s:.3e} {unit}), but none of the blocked contacts ({}) carries force: something else stopped it",
                idle.join(", ")
            ),
        )
    } else {
        (
            VerdictKind::Pass,
            format!("blocked: driven along the task by {drive:.4}, the object did not move forward ({s:.3e} {unit}) and the blocked contacts push back"),
        )
    };
    Verdict::new(kind, reason, expected)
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
        // eta <= 0 from the start (the predicted stop is the start): the grasp
        // cannot move the object forward; where it goes backwards (a lid
        // falling shut under its weight) the metric predicts nothing, so only
        // a forward motion past the tolerance fails
        (RolloutEnd::Settled, Some(p), Some(_)) if p <= tol && stop_s < p - tol => (
            VerdictKind::Pass,
            format!(
                "did not move forward: eta <= 0 from the start (predicted stop {p:.5} {unit}); moved back to s = {stop_s:.5} {unit}, which the metric does not predict"
            ),
        ),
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

/// The verdict rules, each on measurements built by hand (no simulation).
#[cfg(test)]
mod tests {
    use super::*;
    use crate::figures::ReactionBasis;
    use crate::measure::StickingReport;
    use crate::rollout::RolloutMeasurement;

    const TOL: Tolerances = Tolerances {
        accel_rel: 0.05,
        slip_m: 1e-3,
        separation_m: 1e-3,
        motion: 1e-4,
        stop_rad: 0.25,
        stop_m: 1e-3,
        bracket_delta: 0.02,
        bracket_accel: 0.01,
    };

    /// A hinge turned from rest exactly as `eta = 20` predicts with `I_eff = 1`.
    fn hinge() -> PoseMeasurement {
        PoseMeasurement {
            constraint: Constraint::Hinge,
            task_unit: "rad",
            dt_s: 1e-3,
            horizon_s: 0.05,
            accel_window_s: 0.005,
            task_displacement: 0.025,
            rotation_rad: Vector3::new(0.0, 0.0, -0.025),
            com_translation_m: Vector3::zeros(),
            accel_measured: 20.0,
            effective_inertia: Some(1.0),
            applied_generalized_force: Some(20.0),
            sticking: Vec::new(),
            max_slip_m: 0.0,
            max_separation_m: 0.0,
            sim_environment_force_world_n: Vector3::zeros(),
            sim_environment_force_along_task_n: 0.0,
            model_environment_force_along_task_n: None,
            reaction: None,
            free: None,
            resistance: 0.0,
            contact_forces: Vec::new(),
            unmodelled_blocking_world_m: Vec::new(),
            blocking_closed: None,
            trajectory: Vec::new(),
        }
    }

    /// A pivot edge: at `a = eta / I = 20` the edge must supply `(20, 0, 80)` N: `|f_t| / f_n = 0.25`.
    fn pivot(slip_m: f64) -> PoseMeasurement {
        PoseMeasurement {
            constraint: Constraint::StickingAxis,
            sticking: vec![StickingReport {
                name: "e1".into(),
                max_slip_m: slip_m,
                max_separation_m: 0.0,
                slip_world_m: Vector3::zeros(),
            }],
            max_slip_m: slip_m,
            reaction: Some(ReactionBasis {
                mass_kg: 1.0,
                com_velocity_per_unit: Vector3::x(),
                finger_force_world_n: Vector3::zeros(),
                weight_world_n: Vector3::new(0.0, 0.0, -80.0),
                normal_world: Vector3::z(),
                friction: 0.2,
                model_friction_ratio: Some(0.2),
            }),
            ..hinge()
        }
    }

    /// A translation along the task that slides the sticking contacts, `m = 1 kg`.
    fn sliding() -> PoseMeasurement {
        PoseMeasurement {
            constraint: Constraint::SlidingContacts,
            task_unit: "m",
            applied_generalized_force: None,
            max_slip_m: 0.01,
            sim_environment_force_along_task_n: -0.5,
            model_environment_force_along_task_n: Some(1.5),
            ..hinge()
        }
    }

    fn kind(m: &PoseMeasurement, eta: f64) -> VerdictKind {
        judge_pose(m, eta, None, &TOL).verdict.kind
    }

    #[test]
    fn positive_eta_that_moves_at_eta_over_i_passes() {
        let j = judge_pose(&hinge(), 20.0, None, &TOL);
        assert_eq!(j.verdict.kind, VerdictKind::Pass, "{}", j.verdict.reason);
        assert!(j.verdict.as_expected);
        assert_eq!(j.accel_predicted, Some(20.0));
        assert_eq!(j.accel_rel_error, Some(0.0));
        assert!(j.dynamic_reaction.is_none() && j.disagreement.is_none());
        assert!(
            j.verdict.reason.starts_with("eta = 20.0000 > 0: moved 2.500e-2 rad along the task"),
            "{}",
            j.verdict.reason
        );
    }

    #[test]
    fn positive_eta_needs_a_displacement_strictly_above_the_motion_tolerance() {
        let m = PoseMeasurement { task_displacement: TOL.motion, ..hinge() };
        let j = judge_pose(&m, 20.0, None, &TOL);
        assert_eq!(j.verdict.kind, VerdictKind::Fail);
        assert!(j.verdict.reason.contains("did not move in the task direction"), "{}", j.verdict.reason);
        let m = PoseMeasurement { task_displacement: TOL.motion.next_up(), ..hinge() };
        assert_eq!(kind(&m, 20.0), VerdictKind::Pass);
        // moving backwards is not moving along the task
        let m = PoseMeasurement { task_displacement: -0.025, ..hinge() };
        assert_eq!(kind(&m, 20.0), VerdictKind::Fail);
    }

    #[test]
    fn acceleration_error_up_to_accel_rel_passes_and_beyond_fails() {
        // |21 - 20| / 20 is 0.05 exactly
        let m = PoseMeasurement { accel_measured: 21.0, ..hinge() };
        let j = judge_pose(&m, 20.0, None, &TOL);
        assert_eq!(j.accel_rel_error, Some(TOL.accel_rel));
        assert_eq!(j.verdict.kind, VerdictKind::Pass, "{}", j.verdict.reason);
        let m = PoseMeasurement { accel_measured: 21.0_f64.next_up(), ..hinge() };
        let j = judge_pose(&m, 20.0, None, &TOL);
        assert_eq!(j.verdict.kind, VerdictKind::Fail);
        assert!(j.verdict.reason.contains("acceleration 21.0000 vs eta/I = 20.0000 rad/s²"), "{}", j.verdict.reason);
    }

    #[test]
    fn slip_up_to_slip_m_passes_and_beyond_fails() {
        let m = PoseMeasurement { max_slip_m: TOL.slip_m, ..hinge() };
        assert_eq!(kind(&m, 20.0), VerdictKind::Pass);
        let m = PoseMeasurement { max_slip_m: TOL.slip_m.next_up(), ..hinge() };
        let j = judge_pose(&m, 20.0, None, &TOL);
        assert_eq!(j.verdict.kind, VerdictKind::Fail);
        assert!(j.verdict.reason.contains("sticking contacts slipped"), "{}", j.verdict.reason);
    }

    #[test]
    fn separation_up_to_separation_m_passes_and_beyond_fails() {
        let m = PoseMeasurement { max_separation_m: TOL.separation_m, ..hinge() };
        assert_eq!(kind(&m, 20.0), VerdictKind::Pass);
        let m = PoseMeasurement { max_separation_m: TOL.separation_m.next_up(), ..hinge() };
        let j = judge_pose(&m, 20.0, None, &TOL);
        assert_eq!(j.verdict.kind, VerdictKind::Fail);
        assert!(j.verdict.reason.contains("sticking contacts separated"), "{}", j.verdict.reason);
    }

    #[test]
    fn applied_generalized_force_within_accel_rel_of_eta_passes_and_beyond_fails() {
        // |21 - 20| <= 0.05 * 20 exactly
        let m = PoseMeasurement { applied_generalized_force: Some(21.0), ..hinge() };
        assert_eq!(kind(&m, 20.0), VerdictKind::Pass);
        let m = PoseMeasurement { applied_generalized_force: Some(21.0_f64.next_up()), ..hinge() };
        let j = judge_pose(&m, 20.0, None, &TOL);
        assert_eq!(j.verdict.kind, VerdictKind::Fail);
        assert!(
            j.verdict.reason.contains("generalized force along the constrained motion is 21.0000"),
            "{}",
            j.verdict.reason
        );
    }

    #[test]
    fn every_problem_of_a_failure_is_named() {
        let m = PoseMeasurement {
            task_displacement: 0.0,
            accel_measured: 0.0,
            max_slip_m: 0.01,
            max_separation_m: 0.01,
            applied_generalized_force: Some(-20.0),
            ..hinge()
        };
        let j = judge_pose(&m, 20.0, None, &TOL);
        assert_eq!(j.verdict.kind, VerdictKind::Fail);
        assert_eq!(j.verdict.reason.matches("; ").count(), 4, "{}", j.verdict.reason);
    }

    #[test]
    fn free_motion_checks_the_displacement_only() {
        let m = PoseMeasurement {
            constraint: Constraint::Free,
            accel_measured: 3.0,
            applied_generalized_force: None,
            ..hinge()
        };
        let j = judge_pose(&m, 20.0, None, &TOL);
        assert_eq!(j.verdict.kind, VerdictKind::Pass, "{}", j.verdict.reason);
        assert_eq!((j.accel_predicted, j.accel_rel_error), (None, None));
        assert!(!j.verdict.reason.contains("acceleration"));
        // a weld leaves no motion to predict either
        let m = PoseMeasurement { constraint: Constraint::Weld, ..m };
        assert_eq!(judge_pose(&m, 20.0, None, &TOL).accel_predicted, None);
    }

    #[test]
    fn no_positive_effective_inertia_predicts_no_acceleration() {
        for i in [None, Some(0.0), Some(-1.0)] {
            let m = PoseMeasurement { effective_inertia: i, accel_measured: 3.0, ..hinge() };
            let j = judge_pose(&m, 20.0, None, &TOL);
            assert_eq!(j.accel_predicted, None);
            assert_eq!(j.verdict.kind, VerdictKind::Pass, "{i:?}: {}", j.verdict.reason);
        }
    }

    #[test]
    fn non_positive_eta_passes_when_the_object_does_not_move_along_the_task() {
        for s in [TOL.motion, 0.0, -0.3] {
            let m = PoseMeasurement { task_displacement: s, accel_measured: -5.0, ..hinge() };
            let j = judge_pose(&m, -1.0, None, &TOL);
            assert_eq!(j.verdict.kind, VerdictKind::Pass, "{s}: {}", j.verdict.reason);
            assert!(j.verdict.reason.contains("<= 0 and the object did not move"), "{}", j.verdict.reason);
        }
        // zero counts as non-positive
        let m = PoseMeasurement { task_displacement: 0.0, ..hinge() };
        assert_eq!(kind(&m, 0.0), VerdictKind::Pass);
    }

    #[test]
    fn non_positive_eta_fails_when_the_object_moves_along_the_task() {
        let m = PoseMeasurement { task_displacement: TOL.motion.next_up(), ..hinge() };
        let j = judge_pose(&m, -1.0, None, &TOL);
        assert_eq!(j.verdict.kind, VerdictKind::Fail);
        assert!(j.verdict.reason.contains("<= 0 but the object moved"), "{}", j.verdict.reason);
        assert_eq!(kind(&hinge(), 0.0), VerdictKind::Fail);
    }

    #[test]
    fn non_positive_eta_does_not_check_slip_separation_or_acceleration() {
        let m = PoseMeasurement { task_displacement: 0.0, max_slip_m: 1.0, max_separation_m: 1.0, ..pivot(1.0) };
        let j = judge_pose(&m, -1.0, None, &TOL);
        assert_eq!(j.verdict.kind, VerdictKind::Pass, "{}", j.verdict.reason);
        assert!(j.accel_predicted.is_some() && j.dynamic_reaction.is_some(), "the figures are still reported");
    }

    #[test]
    fn sliding_contacts_that_agree_with_eta_pass_with_the_figures() {
        // eta / m = 20 m/s², measured 21: the 5% edge
        let m = PoseMeasurement { accel_measured: 21.0, ..sliding() };
        let j = judge_pose(&m, 20.0, None, &TOL);
        assert_eq!(j.verdict.kind, VerdictKind::Pass, "{}", j.verdict.reason);
        assert!(j.verdict.reason.starts_with("sliding contacts, yet the simulation agrees"), "{}", j.verdict.reason);
        assert!(j.disagreement.is_some(), "sliding contacts carry the figures whatever the verdict");
        assert_eq!(j.accel_predicted, None, "sliding contacts do not constrain the motion");
        // slip is expected of sliding contacts: it does not count
        assert!(m.max_slip_m > TOL.slip_m);
    }

    #[test]
    fn sliding_contacts_that_do_not_follow_eta_over_i_disagree_with_the_model() {
        let m = PoseMeasurement { accel_measured: 21.0_f64.next_up(), ..sliding() };
        let j = judge_pose(&m, 20.0, None, &TOL);
        assert_eq!(j.verdict.kind, VerdictKind::ModelDisagrees);
        assert!(j.verdict.reason.starts_with("eta = 20.0000 but the contacts must slide"), "{}", j.verdict.reason);
        let d = j.disagreement.unwrap();
        assert_eq!(d.model_accel, 20.0);
        assert_eq!(d.sim_accel, m.accel_measured);
        assert!((d.model_displacement - 0.5 * 20.0 * 0.05 * 0.05).abs() < 1e-15);
        assert_eq!(d.sim_displacement, 0.025);
        assert_eq!(d.model_environment_force_along_task_n, Some(1.5));
        assert_eq!(d.sim_environment_force_along_task_n, -0.5);
        assert_eq!((d.required_friction_ratio, d.friction), (None, None));
        // not moving at all disagrees too, and without an inertia the model's acceleration is 0
        let m = PoseMeasurement { task_displacement: TOL.motion, ..sliding() };
        assert_eq!(kind(&m, 20.0), VerdictKind::ModelDisagrees);
        let m = PoseMeasurement { effective_inertia: None, ..sliding() };
        let j = judge_pose(&m, 20.0, None, &TOL);
        assert_eq!(j.verdict.kind, VerdictKind::ModelDisagrees);
        assert_eq!(j.disagreement.unwrap().model_accel, 0.0);
    }

    #[test]
    fn sliding_contacts_with_non_positive_eta_pass_only_without_motion() {
        let m = PoseMeasurement { task_displacement: TOL.motion, ..sliding() };
        assert_eq!(kind(&m, -1.0), VerdictKind::Pass);
        let m = PoseMeasurement { task_displacement: TOL.motion.next_up(), ..sliding() };
        assert_eq!(kind(&m, -1.0), VerdictKind::ModelDisagrees);
    }

    #[test]
    fn reaction_basis_is_newtons_environment_force_at_the_predicted_acceleration() {
        let r = pivot(0.0).reaction.unwrap().at(20.0);
        assert_eq!(r.force_world_n, Vector3::new(20.0, 0.0, 80.0));
        assert_eq!((r.normal_n, r.tangential_n, r.friction_ratio), (80.0, 20.0, 0.25));
        assert_eq!((r.friction, r.model_friction_ratio), (0.2, Some(0.2)));
        // a pull off the surface needs infinite friction
        let mut basis = pivot(0.0).reaction.unwrap();
        basis.weight_world_n = Vector3::zeros();
        assert_eq!(basis.at(20.0).friction_ratio, f64::INFINITY);
    }

    #[test]
    fn a_pivot_that_holds_passes_and_reports_its_dynamic_reaction() {
        let j = judge_pose(&pivot(0.0), 20.0, None, &TOL);
        assert_eq!(j.verdict.kind, VerdictKind::Pass, "{}", j.verdict.reason);
        // the reaction leaves the cone (0.25 > 0.2), but nothing failed: no disagreement
        assert_eq!(j.dynamic_reaction.unwrap().friction_ratio, 0.25);
        assert!(j.disagreement.is_none());
    }

    /// Issue 27: a bracket that holds within the acceleration window is no pass
    /// when a contact the metric does not have, which the task motion drives
    /// the object into, closes later in the run (the pivot lowered at 0 deg:
    /// rapier's settling left its far corners 8 um up, closing just after the
    /// 5 ms window).
    #[test]
    fn a_blocking_contact_closing_after_the_window_makes_a_held_bracket_disagree() {
        let forward = PoseMeasurement { resistance: 19.6, accel_measured: 0.4, task_displacement: 5e-4, ..hinge() };
        let backward = PoseMeasurement { resistance: 20.4, accel_measured: 0.0, task_displacement: 0.0, ..hinge() };
        let (v, bracket) = judge_bracket(&forward, &backward, 20.0, &[], None, &TOL);
        assert_eq!(v.kind, VerdictKind::Pass, "{}", v.reason);
        let closing = PoseMeasurement {
            blocking_closed: Some(crate::measure::BlockingClosure { t_s: 0.0057, point_world_m: [0.15, 0.1, 0.0] }),
            unmodelled_blocking_world_m: vec![[0.15, 0.1, 0.0], [0.15, -0.1, 0.0]],
            ..forward.clone()
        };
        let (v, closed_bracket) = judge_bracket(&closing, &backward, 20.0, &[], None, &TOL);
        assert_eq!(v.kind, VerdictKind::ModelDisagrees, "{}", v.reason);
        assert!(v.reason.contains("closes at 5.7 ms") && v.reason.contains("does not model"), "{}", v.reason);
        assert!(v.reason.contains("2 such point(s) within 0.1 mm"), "{}", v.reason);
        // the bracket's figures are the same: only the verdict changes
        assert_eq!(closed_bracket, bracket);
        // one that touches at the start but never closes (a profile carrying the object away) does not decide
        let touching = PoseMeasurement { blocking_closed: None, ..closing };
        assert_eq!(judge_bracket(&touching, &backward, 20.0, &[], None, &TOL).0.kind, VerdictKind::Pass);
    }

    /// Issue 17: where the contacts would have to pull (a normal force <= 0),
    /// the reason read "needs |f_t|/f_n = inf", like a false inequality.
    #[test]
    fn a_friction_ratio_that_cannot_be_met_is_worded_as_such_not_as_inf() {
        // the weight points up: following the motion needs the edge to pull the object down
        let mut m = PoseMeasurement { accel_measured: 30.0, ..pivot(2e-3) };
        if let Some(r) = m.reaction.as_mut() {
            r.weight_world_n = Vector3::new(0.0, 0.0, 80.0);
            r.model_friction_ratio = Some(f64::INFINITY);
        }
        let j = judge_pose(&m, 20.0, None, &TOL);
        assert_eq!(j.verdict.kind, VerdictKind::ModelDisagrees, "{}", j.verdict.reason);
        let reason = &j.verdict.reason;
        assert!(!reason.contains("inf"), "{reason}");
        assert!(reason.contains("would need the sticking contacts to pull on the object"), "{reason}");
        assert!(reason.contains("no friction coefficient (mu = 0.200) can hold them"), "{reason}");
        assert!(reason.contains("quasi-static forces: a normal force <= 0"), "{reason}");
    }

    #[test]
    fn a_failure_explained_by_friction_is_a_model_disagreement() {
        // the edge slid 2 mm and the object turned faster than eta / I: the inertial force left the cone
        let m = PoseMeasurement { accel_measured: 30.0, ..pivot(2e-3) };
        let j = judge_pose(&m, 20.0, Some(VerdictKind::ModelDisagrees), &TOL);
        assert_eq!(j.verdict.kind, VerdictKind::ModelDisagrees, "{}", j.verdict.reason);
        assert!(j.verdict.as_expected);
        assert!(
            j.verdict.reason.contains(
                "needs |f_t|/f_n = 0.250 at the sticking contacts > mu = 0.200 (the metric's quasi-static forces: |f_t|/f_n = 0.200)"
            ),
            "{}",
            j.verdict.reason
        );
        assert!(
            j.verdict.reason.contains("slipped") && j.verdict.reason.contains("acceleration"),
            "{}",
            j.verdict.reason
        );
        let d = j.disagreement.unwrap();
        assert_eq!((d.required_friction_ratio, d.friction), (Some(0.25), Some(0.2)));
        assert_eq!((d.model_accel, d.sim_accel), (20.0, 30.0));
        assert!(d.assumption.contains("quasi-statically"));
    }

    #[test]
    fn friction_explains_a_failure_only_with_slip_above_the_evidence_threshold() {
        let at = SLIP_EVIDENCE * TOL.slip_m;
        let m = PoseMeasurement { accel_measured: 30.0, ..pivot(at) };
        let j = judge_pose(&m, 20.0, None, &TOL);
        assert_eq!(j.verdict.kind, VerdictKind::Fail, "{}", j.verdict.reason);
        assert!(j.disagreement.is_none());
        let m = PoseMeasurement { accel_measured: 30.0, ..pivot(at.next_up()) };
        assert_eq!(kind(&m, 20.0), VerdictKind::ModelDisagrees);
    }

    #[test]
    fn friction_explains_a_failure_only_when_the_motion_needs_more_than_mu() {
        let mut m = PoseMeasurement { accel_measured: 30.0, ..pivot(2e-3) };
        m.reaction.as_mut().unwrap().friction = 0.25; // the required ratio, exactly
        assert_eq!(kind(&m, 20.0), VerdictKind::Fail);
        m.reaction.as_mut().unwrap().friction = 0.25_f64.next_down();
        assert_eq!(kind(&m, 20.0), VerdictKind::ModelDisagrees);
    }

    #[test]
    fn friction_does_not_explain_loads_inconsistent_with_eta() {
        let m = PoseMeasurement { accel_measured: 30.0, applied_generalized_force: Some(30.0), ..pivot(2e-3) };
        let j = judge_pose(&m, 20.0, None, &TOL);
        assert_eq!(j.verdict.kind, VerdictKind::Fail, "{}", j.verdict.reason);
        assert!(j.verdict.reason.contains("generalized force"), "{}", j.verdict.reason);
    }

    #[test]
    fn only_a_sticking_axis_has_a_dynamic_reaction() {
        let m = PoseMeasurement { constraint: Constraint::Hinge, accel_measured: 30.0, ..pivot(2e-3) };
        let j = judge_pose(&m, 20.0, None, &TOL);
        assert!(j.dynamic_reaction.is_none());
        assert_eq!(j.verdict.kind, VerdictKind::Fail, "{}", j.verdict.reason);
    }

    #[test]
    fn without_an_expectation_only_a_pass_is_as_expected() {
        let j = judge_pose(&hinge(), 20.0, None, &TOL);
        assert_eq!((j.verdict.kind, j.verdict.expected, j.verdict.as_expected), (VerdictKind::Pass, None, true));
        let j = judge_pose(&hinge(), -1.0, None, &TOL);
        assert_eq!((j.verdict.kind, j.verdict.as_expected), (VerdictKind::Fail, false));
        let j = judge_pose(&sliding(), 1.0, None, &TOL);
        assert_eq!((j.verdict.kind, j.verdict.as_expected), (VerdictKind::ModelDisagrees, false));
    }

    #[test]
    fn a_verdict_is_as_expected_when_it_is_a_pass_or_the_expected_kind() {
        let j = judge_pose(&hinge(), -1.0, Some(VerdictKind::Fail), &TOL);
        assert_eq!(
            (j.verdict.kind, j.verdict.expected, j.verdict.as_expected),
            (VerdictKind::Fail, Some(VerdictKind::Fail), true)
        );
        let j = judge_pose(&sliding(), 1.0, Some(VerdictKind::ModelDisagrees), &TOL);
        assert!(j.verdict.as_expected);
        // a pass is always as expected (VerdictKind::acceptable): a documented
        // disagreement that does not show up is no failure
        let j = judge_pose(&hinge(), 20.0, Some(VerdictKind::ModelDisagrees), &TOL);
        assert_eq!((j.verdict.kind, j.verdict.as_expected), (VerdictKind::Pass, true));
        // the expectation does not change the verdict
        let plain = judge_pose(&sliding(), 1.0, None, &TOL);
        let expecting = judge_pose(&sliding(), 1.0, Some(VerdictKind::Pass), &TOL);
        assert_eq!((plain.verdict.kind, &plain.verdict.reason), (expecting.verdict.kind, &expecting.verdict.reason));
    }

    // ------------------------------------------------------------------ rollouts

    fn ended(ended_by: RolloutEnd, stop_s: f64) -> RolloutMeasurement {
        RolloutMeasurement {
            unit: "rad",
            ended_by,
            simulated_stop_s: stop_s,
            duration_s: 1.0,
            steps: 1000,
            solves: 1000,
            dt_s: 1e-3,
            samples: Vec::new(),
            trajectory: Vec::new(),
        }
    }

    #[test]
    fn a_rollout_that_settles_within_the_stop_tolerance_passes() {
        // |0.75 - 0.5| is 0.25 exactly
        let v = judge_rollout(&ended(RolloutEnd::Settled, 0.75), Some(0.5), 0.25, 5.0, None);
        assert_eq!(v.kind, VerdictKind::Pass, "{}", v.reason);
        assert!(v.as_expected);
        assert_eq!(
            v.reason,
            "stopped at s = 0.75000 rad, predicted zero crossing 0.50000 rad (error +2.50e-1, tolerance 2.50e-1)"
        );
        let v = judge_rollout(&ended(RolloutEnd::Settled, 0.25), Some(0.5), 0.25, 5.0, None);
        assert_eq!(v.kind, VerdictKind::Pass, "{}", v.reason);
    }

    #[test]
    fn a_rollout_that_settles_beyond_the_stop_tolerance_fails() {
        let v = judge_rollout(&ended(RolloutEnd::Settled, 0.75_f64.next_up()), Some(0.5), 0.25, 5.0, None);
        assert_eq!(v.kind, VerdictKind::Fail);
        assert!(v.reason.contains("exceeds 2.50e-1"), "{}", v.reason);
    }

    #[test]
    fn a_rollout_with_eta_negative_from_the_start_passes_moving_back_and_fails_moving_forward() {
        // predicted stop at the start: a lid the finger cannot hold falls shut (s < 0)
        let v = judge_rollout(&ended(RolloutEnd::Settled, -0.37), Some(0.0), 0.01, 5.0, None);
        assert_eq!(v.kind, VerdictKind::Pass, "{}", v.reason);
        assert!(v.reason.starts_with("did not move forward"), "{}", v.reason);
        // within the tolerance of the start: the usual rule
        let v = judge_rollout(&ended(RolloutEnd::Settled, 0.005), Some(0.0), 0.01, 5.0, None);
        assert_eq!(v.kind, VerdictKind::Pass, "{}", v.reason);
        assert!(v.reason.starts_with("stopped at"), "{}", v.reason);
        // forward past the tolerance fails
        let v = judge_rollout(&ended(RolloutEnd::Settled, 0.05), Some(0.0), 0.01, 5.0, None);
        assert_eq!(v.kind, VerdictKind::Fail, "{}", v.reason);
        // a stop predicted further on is not this rule's: short of it fails
        let v = judge_rollout(&ended(RolloutEnd::Settled, -0.37), Some(0.5), 0.01, 5.0, None);
        assert_eq!(v.kind, VerdictKind::Fail, "{}", v.reason);
    }

    #[test]
    fn a_rollout_that_settles_without_a_predicted_zero_crossing_fails() {
        let v = judge_rollout(&ended(RolloutEnd::Settled, 0.5), None, 0.25, 5.0, None);
        assert_eq!(v.kind, VerdictKind::Fail);
        assert!(v.reason.contains("although eta has no predicted zero crossing"), "{}", v.reason);
    }

    #[test]
    fn a_rollout_whose_solve_found_no_loads_fails_wherever_it_stopped() {
        for predicted in [Some(0.5), None] {
            let v = judge_rollout(&ended(RolloutEnd::NoSolution, 0.5), predicted, 0.25, 5.0, None);
            assert_eq!(v.kind, VerdictKind::Fail);
            assert_eq!(v.reason, "the solve found no admissible loads at s = 0.50000 rad");
        }
    }

    #[test]
    fn a_rollout_that_runs_out_of_time_fails_only_when_a_stop_is_predicted() {
        let v = judge_rollout(&ended(RolloutEnd::MaxDuration, 0.5), Some(0.5), 0.25, 5.0, None);
        assert_eq!(v.kind, VerdictKind::Fail);
        assert_eq!(v.reason, "did not settle within 5 s (at s = 0.50000 rad, predicted stop 0.50000 rad)");
        let v = judge_rollout(&ended(RolloutEnd::MaxDuration, 0.5), None, 0.25, 5.0, None);
        assert_eq!(v.kind, VerdictKind::Pass);
        assert!(v.reason.starts_with("no zero crossing predicted and the object kept moving"), "{}", v.reason);
    }

    #[test]
    fn a_rollout_verdict_is_as_expected_when_it_is_a_pass_or_the_expected_one() {
        let v = judge_rollout(&ended(RolloutEnd::NoSolution, 0.5), None, 0.25, 5.0, Some(VerdictKind::Fail));
        assert_eq!((v.kind, v.expected, v.as_expected), (VerdictKind::Fail, Some(VerdictKind::Fail), true));
        let v = judge_rollout(&ended(RolloutEnd::MaxDuration, 0.5), None, 0.25, 5.0, Some(VerdictKind::Fail));
        assert_eq!((v.kind, v.as_expected), (VerdictKind::Pass, true));
        let v = judge_rollout(&ended(RolloutEnd::NoSolution, 0.5), None, 0.25, 5.0, Some(VerdictKind::ModelDisagrees));
        assert_eq!((v.kind, v.as_expected), (VerdictKind::Fail, false));
    }

    #[test]
    fn rollout_ends_read_as_in_the_report() {
        let names = [RolloutEnd::Settled, RolloutEnd::MaxDuration, RolloutEnd::NoSolution].map(RolloutEnd::as_str);
        assert_eq!(names, ["settled", "max_duration", "no_solution"]);
        assert_eq!(serde_json::to_value(RolloutEnd::MaxDuration).unwrap(), "max_duration");
    }
}
