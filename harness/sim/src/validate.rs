//! One pose: apply the optimal finger wrenches from rest for a short horizon
//! and compare the motion with what `eta` predicts (SPEC section 6).
//!
//! The motion coordinate along the task is `s = ∫ w·xi dt`, the work-conjugate
//! coordinate of the unit task wrench `w` (world frame): the rotation about `l`
//! for a pure moment (rad), the displacement of `q` along `l` for a pure force
//! (m). Where the supports leave one degree of freedom with unit twist `xi_u`
//! (scaled so that `w·xi_u = 1`), the supports do no work on it, and the
//! metric's balance says the applied wrench (fingers, springs, weight) does
//! power `eta` on it, so `s'' = eta / I_eff` with `I_eff = xi_u^T M xi_u` (the
//! moment of inertia about a hinge or pivot edge, parallel-axis theorem
//! included). A hinge spring is a joint motor: it is part of the applied
//! wrench in the simulation, just as the metric holds it in the hinge's
//! `fixed` moment, so the hinge sees `eta`, not the fingers' moment.

use std::time::Instant;

use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use serde::Serialize;

use crate::error::SimError;
use crate::load::FingerLoad;
use crate::object::SimObject;
use crate::settings::{SimSettings, Tolerances};
use crate::support::{StickingContact, Support};
use crate::trajectory::{sample, sampled, SimStep};
use crate::twist::{normalise_to_unit_power, SpatialTwist, TaskScrew};
use crate::verdict::{Verdict, VerdictKind};
use crate::world::{SimWorld, WorldParams};

/// A `model_disagrees` explained by friction needs the sticking contacts to
/// have visibly slid: more than this fraction of the slip tolerance (the
/// poses that hold slide at most about 0.05 mm in 50 ms).
const SLIP_EVIDENCE: f64 = 0.1;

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

/// What constrains the motion along the task.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Constraint {
    /// A hinge leaves one rotation.
    Hinge,
    /// A slide leaves one translation.
    Slide,
    /// A weld leaves nothing.
    Weld,
    /// The sticking contacts lie on the axis of the task motion (a pivot edge).
    StickingAxis,
    /// The task motion moves sticking contacts along the surface: they must
    /// slide, which the metric's cone model does not describe.
    SlidingContacts,
    /// Nothing constrains the motion to the task screw (no acceleration check).
    Free,
}

/// Slip and separation of one sticking contact over the horizon.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StickingReport {
    /// The contact's name.
    pub name: String,
    /// Largest tangential displacement of the contact point, m.
    pub max_slip_m: f64,
    /// Largest displacement along the inward normal (out of contact), m.
    pub max_separation_m: f64,
}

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

/// The report of one pose.
#[derive(Clone, Debug, PartialEq, Serialize)]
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
    pub rotation_rad: Vector3<f64>,
    /// Displacement twist over the horizon: translation of the centre of mass (world), m.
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
    pub sim_environment_force_world_n: Vector3<f64>,
    /// Where sticking contacts hold a constrained motion: the reaction they must supply.
    pub dynamic_reaction: Option<DynamicReaction>,
    /// Present for `model_disagrees`, and for sliding contacts whatever the verdict.
    pub disagreement: Option<Disagreement>,
    /// The sampled state, every [`SimSettings::trajectory_every_steps`] (the start and the last step always).
    pub trajectory: Vec<SimStep>,
    /// Wall time of the simulation, µs.
    pub wall_us: f64,
}

/// The motion the task means and what constrains it.
pub(crate) fn constraint_of(
    task: &TaskScrew,
    supports: &[Support],
    sticking: &[StickingContact],
    world_from_body: &Isometry3<f64>,
    motion: Option<SpatialTwist>,
) -> (Constraint, Option<SpatialTwist>) {
    if let Some((joint, twist)) = supports.iter().find_map(|s| s.joint_motion().map(|(t, _)| (s, t))) {
        let kind = match joint {
            Support::Hinge { .. } => Constraint::Hinge,
            Support::Slide { .. } => Constraint::Slide,
            _ => Constraint::Weld,
        };
        return (kind, twist.and_then(|t| normalise_to_unit_power(task, t)));
    }
    let points: Vec<Vector3<f64>> =
        sticking.iter().map(|c| (world_from_body * Point3::from(c.body_point_m)).coords).collect();
    let motion = motion.and_then(|m| normalise_to_unit_power(task, m)).or_else(|| {
        edge_of(&points)
            .filter(|(_, dir)| task.pitch_m.is_none() && dir.cross(&task.direction).norm() < 1e-9)
            .and_then(|(p, dir)| normalise_to_unit_power(task, SpatialTwist::rotation_about(dir, p)))
            .or_else(|| task.default_motion())
    });
    let Some(m) = motion else {
        return (Constraint::Free, None);
    };
    if points.is_empty() {
        return (Constraint::Free, Some(m));
    }
    let scale = m.angular.norm() + m.linear.norm();
    let all_fixed = points.iter().all(|p| m.velocity_at(p).norm() <= 1e-9 * scale.max(1e-12) * (1.0 + p.norm()));
    (if all_fixed { Constraint::StickingAxis } else { Constraint::SlidingContacts }, Some(m))
}

/// The line through the points when there are at least two and they are collinear.
fn edge_of(points: &[Vector3<f64>]) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let first = *points.first()?;
    let far = points.iter().map(|p| p - first).max_by(|a, b| a.norm().total_cmp(&b.norm()))?;
    if far.norm() < 1e-9 {
        return None;
    }
    let dir = far.normalize();
    points.iter().all(|p| (p - first).cross(&dir).norm() < 1e-9).then_some((first, dir))
}

/// The rotation vector of a unit quaternion, rad.
pub(crate) fn rotation_vector(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    q.scaled_axis()
}

/// The power of the fingers, the weight and the joint springs on `motion` at the start pose.
fn applied_power(check: &PoseCheck, gravity_force: &Vector3<f64>, com0: &Vector3<f64>, motion: &SpatialTwist) -> f64 {
    let pose0 = &check.object.world_from_body;
    let (f, m_origin) = crate::load::resultant(&check.loads, pose0, &Vector3::zeros());
    let mut power =
        f.dot(&motion.linear) + m_origin.dot(&motion.angular) + gravity_force.dot(&motion.velocity_at(com0));
    for support in &check.supports {
        match support {
            Support::Hinge { axis, angle_rad, rest_angle_rad, stiffness_nm_per_rad, .. } => {
                power += -stiffness_nm_per_rad * (angle_rad - rest_angle_rad) * axis.normalize().dot(&motion.angular);
            }
            Support::Slide { axis, position_m, rest_position_m, stiffness_n_per_m, .. } => {
                power += -stiffness_n_per_m * (position_m - rest_position_m) * axis.normalize().dot(&motion.linear);
            }
            _ => {}
        }
    }
    power
}

/// Runs one pose's check. Errors only on bad input or a diverging simulation;
/// a failed check is a verdict.
pub fn validate_pose(check: &PoseCheck, settings: &SimSettings) -> Result<PoseReport, SimError> {
    let started = Instant::now();
    let (n_steps, n_window) = settings.validate()?;
    if !check.eta.is_finite() {
        return Err(SimError::Invalid { field: "eta".into(), message: format!("must be finite, got {}", check.eta) });
    }
    let tol = settings.tolerances;
    let params = WorldParams {
        dt_s: settings.dt_s,
        gravity_world: settings.gravity_world,
        solver_iterations: settings.solver_iterations,
        linear_damping_per_s: 0.0,
        angular_damping_per_s: 0.0,
    };
    let mut world = SimWorld::build(&check.object, &check.supports, &params)?;
    let pose0 = check.object.world_from_body;
    let com0 = world.com_world(&pose0);
    let (constraint, motion) = constraint_of(&check.task, &check.supports, &check.sticking, &pose0, check.motion);
    let i_eff = motion.map(|m| world.mass.effective_inertia(&pose0, &m));

    let start_points: Vec<Vector3<f64>> =
        check.sticking.iter().map(|c| (pose0 * Point3::from(c.body_point_m)).coords).collect();
    let mut sticking: Vec<StickingReport> = check
        .sticking
        .iter()
        .map(|c| StickingReport { name: c.name.clone(), max_slip_m: 0.0, max_separation_m: 0.0 })
        .collect();
    let (mut s, mut s_rate_window) = (0.0_f64, 0.0);
    let mut finger_impulse = Vector3::zeros();
    let finger_force0 = crate::load::resultant(&check.loads, &pose0, &com0).0;
    let mut v_com_window = Vector3::zeros();
    let every = settings.trajectory_every_steps;
    let mut trajectory = Vec::with_capacity(n_steps.checked_div(every).map_or(0, |n| n + 2));
    if sampled(0, n_steps, every) {
        trajectory.push(sample(&world, 0.0, &check.loads, &check.sticking, &pose0));
    }
    for k in 1..=n_steps {
        let f = world.apply(&check.loads);
        if k <= n_window {
            finger_impulse += f * settings.dt_s;
        }
        world.step()?;
        let tw = world.twist();
        let rate = check.task.power(&tw);
        let pose = world.pose();
        s = check.task.displacement(&pose0, &pose);
        if k == n_window {
            s_rate_window = rate;
            v_com_window = tw.velocity_at(&world.com_world(&pose));
        }
        for ((c, p0), rep) in check.sticking.iter().zip(&start_points).zip(sticking.iter_mut()) {
            let d = (pose * Point3::from(c.body_point_m)).coords - p0;
            let n = c.normal_world.normalize();
            let along = d.dot(&n);
            rep.max_slip_m = rep.max_slip_m.max((d - n * along).norm());
            rep.max_separation_m = rep.max_separation_m.max(along);
        }
        if sampled(k, n_steps, every) {
            trajectory.push(sample(&world, k as f64 * settings.dt_s, &check.loads, &check.sticking, &pose0));
        }
    }
    let pose_t = world.pose();
    let t_window = n_window as f64 * settings.dt_s;
    let horizon = n_steps as f64 * settings.dt_s;
    let accel_measured = s_rate_window / t_window;
    let gravity_force = if world.gravity_on { settings.gravity_world * world.mass.mass_kg } else { Vector3::zeros() };
    let sim_env_force = world.mass.mass_kg * v_com_window / t_window - finger_impulse / t_window - gravity_force;
    let max_slip_m = sticking.iter().map(|r| r.max_slip_m).fold(0.0, f64::max);
    let max_separation_m = sticking.iter().map(|r| r.max_separation_m).fold(0.0, f64::max);

    let model_accel = i_eff.filter(|i| *i > 0.0).map(|i| check.eta / i);
    let constrained = matches!(constraint, Constraint::Hinge | Constraint::Slide | Constraint::StickingAxis);
    let accel_predicted = if constrained { model_accel } else { None };
    let rel = |pred: f64| (accel_measured - pred).abs() / pred.abs().max(1e-12);
    let applied_generalized_force =
        motion.filter(|_| constrained).map(|m| applied_power(check, &gravity_force, &com0, &m));
    let loads_consistent =
        applied_generalized_force.is_some_and(|q| (q - check.eta).abs() <= tol.accel_rel * check.eta.abs());
    let dynamic_reaction = match (constraint, motion, accel_predicted) {
        (Constraint::StickingAxis, Some(m), Some(a)) => {
            let a_com = m.velocity_at(&com0) * a;
            let force = world.mass.mass_kg * a_com - finger_force0 - gravity_force;
            let n = check.sticking[0].normal_world.normalize();
            let ratio = |f: &Vector3<f64>| {
                let fn_ = f.dot(&n);
                let ft = (f - n * fn_).norm();
                (fn_, ft, if fn_ > 0.0 { ft / fn_ } else { f64::INFINITY })
            };
            let (normal_n, tangential_n, friction_ratio) = ratio(&force);
            Some(DynamicReaction {
                force_world_n: force,
                normal_n,
                tangential_n,
                friction_ratio,
                friction: check.sticking.iter().map(|c| c.friction).fold(f64::INFINITY, f64::min),
                model_friction_ratio: check.model_environment_force_world_n.map(|f| ratio(&f).2),
            })
        }
        _ => None,
    };
    let accel_rel_error = accel_predicted.map(rel);
    let moved = s > tol.motion;
    let unit = check.task.coordinate_unit();
    let eta = check.eta;

    let mut disagreement = None;
    let (kind, reason) = if constraint == Constraint::SlidingContacts {
        let model = model_accel.unwrap_or(0.0);
        let d = Disagreement {
            assumption: "the metric treats the environment contacts as sticking friction cones, but the task motion slides them: \
                         physics gives kinetic friction opposing the motion"
                .into(),
            model_accel: model,
            sim_accel: accel_measured,
            model_displacement: 0.5 * model * horizon * horizon,
            sim_displacement: s,
            model_environment_force_along_task_n: check.model_environment_force_world_n.map(|f| f.dot(&check.task.direction)),
            sim_environment_force_along_task_n: sim_env_force.dot(&check.task.direction),
            required_friction_ratio: None,
            friction: None,
        };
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
            let model = model_accel.unwrap_or(0.0);
            disagreement = Some(Disagreement {
                assumption: "the metric balances forces quasi-statically; accelerating at eta/I from rest adds the inertial force \
                             m a_com, which takes the sticking contacts' force out of their friction cone"
                    .into(),
                model_accel: model,
                sim_accel: accel_measured,
                model_displacement: 0.5 * model * horizon * horizon,
                sim_displacement: s,
                model_environment_force_along_task_n: check.model_environment_force_world_n.map(|f| f.dot(&check.task.direction)),
                sim_environment_force_along_task_n: sim_env_force.dot(&check.task.direction),
                required_friction_ratio: Some(dr.friction_ratio),
                friction: Some(dr.friction),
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

    Ok(PoseReport {
        verdict: Verdict::new(kind, reason, check.expected),
        eta,
        constraint,
        task_unit: unit,
        dt_s: settings.dt_s,
        horizon_s: horizon,
        accel_window_s: t_window,
        tolerances: tol,
        task_displacement: s,
        rotation_rad: rotation_vector(&(pose_t.rotation * pose0.rotation.inverse())),
        com_translation_m: world.com_world(&pose_t) - com0,
        accel_measured,
        accel_predicted,
        effective_inertia: i_eff,
        accel_rel_error,
        applied_generalized_force,
        sticking,
        max_slip_m,
        max_separation_m,
        sim_environment_force_world_n: sim_env_force,
        dynamic_reaction,
        disagreement,
        trajectory,
        wall_us: started.elapsed().as_secs_f64() * 1e6,
    })
}
