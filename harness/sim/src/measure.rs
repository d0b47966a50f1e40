//! Measurement of one pose: runs rapier and collects every figure the
//! verdict needs into a [`PoseMeasurement`] (docs/simulation.md). Nothing here
//! decides anything, and nothing here reads `eta`: comparing the figures with
//! what `eta` predicts is [`crate::judge`]'s.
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
//! `fixed` moment, so the hinge sees `eta`, not the fingers' moment. This
//! module measures `s`, `s''`, `I_eff` and the applied power; the judge
//! divides `eta` by `I_eff`.

use nalgebra::{Isometry3, Point3, Vector3};
use schemars::JsonSchema;
use serde::Serialize;

use crate::check::PoseCheck;
use crate::constraint::constraint_of;
pub use crate::constraint::Constraint;
use crate::error::SimError;
use crate::figures::{contact_forces, ContactForce, FreeAcceleration, ReactionBasis};
use crate::load::FingerLoad;
use crate::settings::SimSettings;
use crate::support::{EnvironmentContact, Support};
use crate::trajectory::{sample, sampled, SimStep};
use crate::twist::{SpatialTwist, TaskScrew};
use crate::world::{SimContact, SimWorld, WorldParams};

/// Slip and separation of one environment contact of the metric's problem over the horizon.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct StickingReport {
    /// The contact's name.
    pub name: String,
    /// Largest tangential displacement of the contact point, m.
    pub max_slip_m: f64,
    /// Largest displacement along the inward normal (out of contact), m.
    pub max_separation_m: f64,
    /// The tangential displacement at the end of the horizon (world), m.
    #[schemars(with = "[f64; 3]")]
    pub slip_world_m: Vector3<f64>,
}

/// A rapier contact point farther apart than this is speculative, not
/// touching, m: the tolerance the settling holds. Rapier's soft contacts rest
/// 1-10 um inside a support, and settling under the loads may leave a
/// contact the metric places on a support up to about 10 um above it (the
/// pivot's far corners lowering at 0 deg: 6-9 um); a contact within this of
/// its support at the start counts as touching.
pub const TOUCHING_M: f64 = 1e-4;

/// A contact the simulation has and the metric's problem does not, which the
/// task motion drives the object into (a blocking contact), closing during
/// a run: its gap at the step it first touched (rapier's distance <= 0).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, JsonSchema)]
pub struct BlockingClosure {
    /// When it closed, s after the start of the run.
    pub t_s: f64,
    /// Where (world), m.
    pub point_world_m: [f64; 3],
}

/// Rapier contact points within this distance of a contact of the metric's
/// problem are that contact's, m.
pub const CONTACT_MATCH_M: f64 = 0.01;

/// Every figure of one pose's simulation that its verdict needs, and the
/// figures of the check's inputs at the start pose it compares them with
/// (the applied power, the metric's environment force). Independent of
/// `eta`: [`crate::judge_pose`] takes it separately.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PoseMeasurement {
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
    /// Displacement along the task at the end of the horizon (for a timed
    /// pose, beyond the profile's `s' T + s'' T² / 2`).
    pub task_displacement: f64,
    /// Displacement twist over the horizon: rotation vector (world), rad.
    pub rotation_rad: Vector3<f64>,
    /// Displacement twist over the horizon: translation of the centre of mass (world), m.
    pub com_translation_m: Vector3<f64>,
    /// Measured acceleration along the task (rate at the window / window);
    /// for a timed pose, the change of rate over the window less the
    /// profile's acceleration (the bracket's part).
    pub accel_measured: f64,
    /// `I_eff` of the constrained (or the model's) motion, kg·m² or kg; `None` without a task motion.
    pub effective_inertia: Option<f64>,
    /// Where the supports constrain the motion: the power of the applied
    /// loads (fingers, weight, joint springs) on the unit constrained motion
    /// at the start (the generalized force, which the metric's balance says
    /// is `eta`), N·m or N.
    pub applied_generalized_force: Option<f64>,
    /// The sticking contacts.
    pub sticking: Vec<StickingReport>,
    /// Largest slip of any sticking contact, m (0 without sticking contacts).
    pub max_slip_m: f64,
    /// Largest separation of any sticking contact, m (0 without sticking contacts).
    pub max_separation_m: f64,
    /// Environment force over the window (momentum balance), world, N.
    pub sim_environment_force_world_n: Vector3<f64>,
    /// Its component along the task direction, N.
    pub sim_environment_force_along_task_n: f64,
    /// The metric's environment force (given with the check) along the task direction, N.
    pub model_environment_force_along_task_n: Option<f64>,
    /// For [`Constraint::StickingAxis`]: the reaction the sticking contacts must supply, per acceleration.
    pub reaction: Option<ReactionBasis>,
    /// A free body (no supports, no environment contacts): its spatial acceleration and `M^-1 w`.
    pub free: Option<FreeAcceleration>,
    /// The coefficient `r` of the resisting wrench `-r w` applied along the task (0: none), N·m or N.
    pub resistance: f64,
    /// The simulated force per environment contact of the problem, then the unmodelled rest.
    pub contact_forces: Vec<ContactForce>,
    /// Points (world) where the simulation's contacts at the start are not the
    /// problem's and the task motion drives the object into the support.
    pub unmodelled_blocking_world_m: Vec<[f64; 3]>,
    /// The first contact the metric does not have that the task motion drives
    /// the object into and that closed during the run (at any step, not only
    /// within the acceleration window).
    pub blocking_closed: Option<BlockingClosure>,
    /// The sampled state, every [`SimSettings::trajectory_every_steps`] (the start and the last step always).
    pub trajectory: Vec<SimStep>,
}

/// The dampers' resistance to a timed pose's rate `rate0` (N·m or N; 0 from
/// rest or without a joint): the metric does not see it, so it is added back.
fn joint_damping(supports: &[Support], rate0: f64) -> f64 {
    supports
        .iter()
        .map(|s| match s {
            Support::Hinge { damping_nms_per_rad: c, .. } | Support::Slide { damping_ns_per_m: c, .. } => c * rate0,
            _ => 0.0,
        })
        .sum()
}

/// The motion reports of the contacts that must hold (sticking, with friction).
fn holding_reports<'a>(
    reports: &'a [StickingReport],
    contacts: &'a [EnvironmentContact],
) -> impl Iterator<Item = &'a StickingReport> {
    reports.iter().zip(contacts).filter(|(_, c)| c.holds()).map(|(r, _)| r)
}

/// The rotation over one step from `before` to `after` (world), rad: summed
/// step by step, the rotation over a horizon accumulates instead of wrapping
/// at pi (a light lid turns several times in 50 ms).
fn step_rotation(before: &Isometry3<f64>, after: &Isometry3<f64>) -> Vector3<f64> {
    (after.rotation * before.rotation.inverse()).scaled_axis()
}

/// [`applied_power`] at the pose `pose` the run reached from `pose0`: the
/// body-fixed loads and the weight where they are then, the springs at the
/// joint coordinate moved by the rotation (hinge) or translation (slide), and
/// a joint's dry friction against the forward motion (as the metric holds it:
/// the friction of a joint that `motion` moves resists it).
fn applied_power_at(
    check: &PoseCheck,
    loads: &[FingerLoad],
    gravity_force: &Vector3<f64>,
    com: &Vector3<f64>,
    pose0: &Isometry3<f64>,
    pose: &Isometry3<f64>,
    motion: &SpatialTwist,
) -> f64 {
    let (f, m_origin) = crate::load::resultant(loads, pose, &Vector3::zeros());
    let mut power = f.dot(&motion.linear) + m_origin.dot(&motion.angular) + gravity_force.dot(&motion.velocity_at(com));
    let phi = step_rotation(pose0, pose);
    let shift = pose.translation.vector - pose0.translation.vector;
    for support in &check.supports {
        match support {
            Support::Hinge { axis, angle_rad, rest_angle_rad, stiffness_nm_per_rad, friction_nm, .. } => {
                let a = axis.normalize();
                let rate = a.dot(&motion.angular);
                power += -stiffness_nm_per_rad * (angle_rad + a.dot(&phi) - rest_angle_rad) * rate;
                power -= friction_nm * rate.abs();
            }
            Support::Slide { axis, position_m, rest_position_m, stiffness_n_per_m, friction_n, .. } => {
                let a = axis.normalize();
                let rate = a.dot(&motion.linear);
                power += -stiffness_n_per_m * (position_m + a.dot(&shift) - rest_position_m) * rate;
                power -= friction_n * rate.abs();
            }
            _ => {}
        }
    }
    power
}

/// The power of the fingers, the weight, the joint springs and the joints' friction on `motion` at the start pose.
fn applied_power(
    check: &PoseCheck,
    loads: &[FingerLoad],
    gravity_force: &Vector3<f64>,
    com0: &Vector3<f64>,
    motion: &SpatialTwist,
) -> f64 {
    let pose0 = &check.object.world_from_body;
    applied_power_at(check, loads, gravity_force, com0, pose0, pose0, motion)
}

/// Runs one pose's simulation: the check's loads applied from rest over the
/// horizon of `settings`. Uses everything in `check` except `eta` and
/// `expected`. Errors on bad settings or input and on a diverging simulation.
pub fn measure_pose(check: &PoseCheck, settings: &SimSettings) -> Result<PoseMeasurement, SimError> {
    measure_resisted(check, settings, 0.0)
}

/// The resisting load `-r w` of the unit task wrench `w`
/// ([`TaskScrew::unit_wrench`], moment about the world origin), fixed in the
/// body at its pose `world_from_body0` (attached where the world origin is then).
fn resistance_load(task: &TaskScrew, world_from_body0: &Isometry3<f64>, r: f64) -> FingerLoad {
    let (f, m) = task.unit_wrench();
    FingerLoad::new(
        "resistance",
        world_from_body0.inverse(),
        [-r * f.x, -r * f.y, -r * f.z, -r * m.x, -r * m.y, -r * m.z],
    )
}

/// Assigns rapier's contact points to the problem's environment contacts:
/// each to the nearest within [`CONTACT_MATCH_M`] among the contacts of the
/// support whose collider it touches (any, for a contact that names no
/// support); the rest are `None`. Two supports touching the object at the
/// same points (a box in the corner of a wall and a table) stay apart.
fn assign(
    contacts: &[SimContact],
    environment: &[EnvironmentContact],
    points_world: &[Vector3<f64>],
) -> Vec<Option<usize>> {
    contacts
        .iter()
        .map(|c| {
            points_world
                .iter()
                .zip(environment)
                .enumerate()
                .filter(|(_, (_, e))| e.support.is_none() || e.support == c.support)
                .map(|(i, (p, _))| (i, (p - c.point_world_m).norm()))
                .filter(|(_, d)| *d <= CONTACT_MATCH_M)
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(i, _)| i)
        })
        .collect()
}

/// The lead-in of a timed check with re-solved loads, s: rapier's start-up
/// at speed, not measured (see [`measure_run`]); at most half the window.
const LEAD_IN_S: f64 = 1e-3;
/// The friction over the lead-in, times the scene's.
const LEAD_IN_FRICTION_FACTOR: f64 = 10.0;

/// A timed pose's loads re-solved at one step of its check: what the
/// caller's solve at the simulated pose and the profile's time gives.
#[derive(Clone, Debug, PartialEq)]
pub struct ResolvedLoads {
    /// The optimal finger wrenches there, and the joint springs (no resistance).
    pub loads: Vec<FingerLoad>,
    /// The local `eta` there.
    pub eta: f64,
    /// The profile's acceleration along the task coordinate there (rad/s² or m/s²).
    pub prescribed_accel: f64,
    /// The profile's spatial acceleration there (world, `s'' xi`; [`crate::TimedStart::accel_world`]).
    pub profile_accel_world: SpatialTwist,
}

/// The caller's solve of a timed pose's check: at the simulated pose
/// `world_from_body` and the time `t_s` after the pose (on the profile), the
/// loads, or `None` where it finds none (the last loads stay).
pub type Resolve<'a> = dyn FnMut(&Isometry3<f64>, f64) -> Option<ResolvedLoads> + 'a;

/// [`measure_pose`] with the resisting wrench `-r w` along the task added to
/// the check's loads (the bracket check of docs/simulation.md).
pub fn measure_resisted(check: &PoseCheck, settings: &SimSettings, r: f64) -> Result<PoseMeasurement, SimError> {
    measure_run(check, settings, r, None)
}

/// [`measure_resisted`] for a timed pose whose loads follow the motion: from
/// the second step on, `resolve` gives the optimal loads and the local `eta`
/// at the simulated pose and the profile's time, and the resistance is the
/// same fraction `r / eta` of that `eta`. The loads of one pose hold only at
/// that pose: held fixed in the body while it turns on, they leave a contact
/// the metric put on its friction cone's boundary outside it after a
/// fraction of the motion's step (the pivot's edge at 4.19 rad/s slipped, 0.6
/// rad/s² short of the profile). The acceleration is then measured against
/// the profile's and `eta`'s values along the window (see
/// [`PoseMeasurement::accel_measured`]).
pub fn measure_resisted_resolved(
    check: &PoseCheck,
    settings: &SimSettings,
    r: f64,
    resolve: &mut Resolve<'_>,
) -> Result<PoseMeasurement, SimError> {
    measure_run(check, settings, r, Some(resolve))
}

fn measure_run(
    check: &PoseCheck,
    settings: &SimSettings,
    r: f64,
    mut resolve: Option<&mut Resolve<'_>>,
) -> Result<PoseMeasurement, SimError> {
    let mut run = PoseRun::start(check, settings, r, resolve.is_some())?;
    for k in 1..=run.n_steps {
        run.step(k, resolve.as_deref_mut())?;
    }
    Ok(run.finish())
}

/// The run's steps and its acceleration window's: the settings', or for a
/// timed pose, whose loads hold only near the pose, until the profile
/// reaches the next pose (at least 5 steps, at most the horizon).
fn run_steps(check: &PoseCheck, settings: &SimSettings) -> Result<(usize, usize), SimError> {
    let (n_steps, n_window) = settings.validate()?;
    Ok(match check.timed.and_then(|t| t.horizon_s) {
        Some(h) => {
            let n = ((h / settings.dt_s).round() as usize).clamp(5, n_steps);
            (n, n_window.min(n))
        }
        None => (n_steps, n_window),
    })
}

/// One pose's run in progress: the world, the loads and what the steps add up.
struct PoseRun<'a> {
    check: &'a PoseCheck,
    settings: &'a SimSettings,
    /// The resistance's coefficient.
    r: f64,
    n_steps: usize,
    n_window: usize,
    world: SimWorld,
    loads: Vec<FingerLoad>,
    /// The loads at the start (resistance included).
    start_loads: Vec<FingerLoad>,
    /// Whether the loads are re-solved along the run.
    resolved: bool,
    /// Re-solved loads: the fraction of the local eta that resists.
    fraction: f64,
    /// The lead-in's steps (0 without re-solved loads).
    lead_in: usize,
    pose0: Isometry3<f64>,
    com0: Vector3<f64>,
    constraint: Constraint,
    motion: Option<SpatialTwist>,
    i_eff: Option<f64>,
    gravity_force: Vector3<f64>,
    finger_force0: Vector3<f64>,
    /// A timed pose's task rate and centre-of-mass velocity at the start.
    rate0: f64,
    v_com0: Vector3<f64>,
    /// The profile's acceleration at the start.
    prescribed: f64,
    start_points: Vec<Vector3<f64>>,
    sticking: Vec<StickingReport>,
    /// The force over the window per environment contact, then the unmodelled rest.
    force_sum: Vec<Vector3<f64>>,
    /// The rapier points per environment contact at the window's end, then the unmodelled rest.
    force_points: Vec<usize>,
    unmodelled_blocking: Vec<[f64; 3]>,
    blocking_closed: Option<BlockingClosure>,
    s: f64,
    s_rate_window: f64,
    rate_lead_in: f64,
    finger_impulse: Vector3<f64>,
    v_com_window: Vector3<f64>,
    omega_window: Vector3<f64>,
    rotation_rad: Vector3<f64>,
    pose_before: Isometry3<f64>,
    trajectory: Vec<SimStep>,
    /// A timed pose's applied power summed over the window.
    q_window: f64,
    /// Re-solved loads: the local eta and the profile's acceleration summed
    /// over the window after the lead-in.
    eta_window: f64,
    prescribed_window: f64,
    /// The local eta and the profile's acceleration at the step.
    eta_k: f64,
    prescribed_k: f64,
    /// A timed pose: the world twist at the lead-in's end (the start without
    /// one) and at the window's end, the profile's spatial acceleration at the
    /// step and summed over the window after the lead-in.
    twist_lead_in: SpatialTwist,
    twist_window: SpatialTwist,
    /// The profile's task rate and coordinate from the start, integrated step
    /// by step as rapier integrates (semi-implicit Euler): a profile whose
    /// `s''` switches within the run (a trapezoid's phase boundary) is
    /// followed where it switches.
    profile_rate: f64,
    profile_s: f64,
    profile_accel_k: SpatialTwist,
    profile_accel_window: SpatialTwist,
}

impl<'a> PoseRun<'a> {
    /// The world built and settled under the loads, at the start of the run.
    fn start(check: &'a PoseCheck, settings: &'a SimSettings, r: f64, resolved: bool) -> Result<Self, SimError> {
        let (n_steps, n_window) = run_steps(check, settings)?;
        let params = WorldParams {
            dt_s: settings.dt_s,
            gravity_world: settings.gravity_world,
            solver_iterations: settings.solver_iterations,
            linear_damping_per_s: 0.0,
            prediction_m: settings.prediction_m,
            angular_damping_per_s: 0.0,
        };
        let mut world = SimWorld::build(&check.object, &check.supports, &params)?;
        let mut loads = check.loads.clone();
        if r != 0.0 {
            loads.push(resistance_load(&check.task, &check.object.world_from_body, r));
        }
        // Settle rapier's soft contacts under the loads (velocities zeroed after
        // every step), so that the run starts from rest with loaded contacts;
        // joints are exact and need none (each settling step moves a free body by
        // a dt^2 along its motion).
        let touches = check.supports.iter().any(|s| matches!(s, Support::Ground { .. } | Support::StaticShape { .. }));
        for _ in 0..if touches { settings.settle_steps } else { 0 } {
            world.apply(&loads);
            world.step()?;
            world.stop();
        }
        if let Some(t) = &check.timed {
            world.set_twist(&t.twist_world);
        }
        let pose0 = world.pose();
        let n_env = check.environment.len();
        let com0 = world.com_world(&pose0);
        // the model's geometry decides the motion and its inertia; the settled pose is where the run starts
        let pose_model = check.object.world_from_body;
        let (constraint, motion) =
            constraint_of(&check.task, &check.supports, &check.environment, &pose_model, check.motion);
        let i_eff = motion.map(|m| world.mass.effective_inertia(&pose_model, &m));
        let start_points: Vec<Vector3<f64>> =
            check.environment.iter().map(|c| (pose0 * Point3::from(c.body_point_m)).coords).collect();
        let sticking: Vec<StickingReport> = check
            .environment
            .iter()
            .map(|c| StickingReport {
                name: c.name.clone(),
                max_slip_m: 0.0,
                max_separation_m: 0.0,
                slip_world_m: Vector3::zeros(),
            })
            .collect();
        let finger_force0 = crate::load::resultant(&loads, &pose0, &com0).0;
        // a timed pose starts moving: its task rate and centre-of-mass velocity at the start
        let twist0 = world.twist();
        let (rate0, v_com0) = (check.task.power(&twist0), twist0.velocity_at(&com0));
        let prescribed = check.timed.map_or(0.0, |t| t.prescribed_accel);
        let every = settings.trajectory_every_steps;
        let mut trajectory = Vec::with_capacity(n_steps.checked_div(every).map_or(0, |n| n + 2));
        if sampled(0, n_steps, every) {
            trajectory.push(sample(&world, 0.0, &loads, &check.environment, &pose0, &[]));
        }
        let gravity_force =
            if world.gravity_on { settings.gravity_world * world.mass.mass_kg } else { Vector3::zeros() };
        let start_loads = loads.clone();
        let fraction = if check.eta != 0.0 { r / check.eta } else { 0.0 };
        let lead_in = lead_in_steps(settings, n_window, resolved);
        if lead_in > 0 {
            world.scale_friction(LEAD_IN_FRICTION_FACTOR);
        }
        Ok(PoseRun {
            check,
            settings,
            r,
            n_steps,
            n_window,
            world,
            loads,
            start_loads,
            resolved,
            fraction,
            lead_in,
            pose0,
            com0,
            constraint,
            motion,
            i_eff,
            gravity_force,
            finger_force0,
            rate0,
            v_com0,
            prescribed,
            start_points,
            sticking,
            force_sum: vec![Vector3::zeros(); n_env + 1],
            force_points: vec![0_usize; n_env + 1],
            unmodelled_blocking: Vec::new(),
            blocking_closed: None,
            s: 0.0,
            s_rate_window: 0.0,
            rate_lead_in: rate0,
            finger_impulse: Vector3::zeros(),
            v_com_window: Vector3::zeros(),
            omega_window: Vector3::zeros(),
            rotation_rad: Vector3::zeros(),
            pose_before: pose0,
            trajectory,
            q_window: 0.0,
            eta_window: 0.0,
            prescribed_window: 0.0,
            eta_k: check.eta,
            prescribed_k: prescribed,
            twist_lead_in: twist0,
            twist_window: twist0,
            profile_rate: rate0,
            profile_s: 0.0,
            profile_accel_k: check.timed.map_or(SpatialTwist::default(), |t| t.accel_world),
            profile_accel_window: SpatialTwist::default(),
        })
    }

    /// Step `k` (from 1): the loads (re-solved), the world's step, and what it adds up.
    fn step(&mut self, k: usize, resolve: Option<&mut Resolve<'_>>) -> Result<(), SimError> {
        let (check, settings, n_window) = (self.check, self.settings, self.n_window);
        if let Some(resolve) = resolve.filter(|_| k > 1) {
            let pose = self.world.pose();
            if let Some(step) = resolve(&pose, (k - 1) as f64 * settings.dt_s) {
                self.loads = step.loads;
                if self.r != 0.0 {
                    self.loads.push(resistance_load(&check.task, &pose, self.fraction * step.eta));
                }
                (self.eta_k, self.prescribed_k) = (step.eta, step.prescribed_accel);
                self.profile_accel_k = step.profile_accel_world;
            }
        }
        if k > self.lead_in && k <= n_window {
            self.eta_window += self.eta_k;
            self.prescribed_window += self.prescribed_k;
            self.profile_accel_window = self.profile_accel_window.plus(&self.profile_accel_k);
        }
        self.profile_rate += self.prescribed_k * settings.dt_s;
        self.profile_s += self.profile_rate * settings.dt_s;
        if k <= n_window && check.timed.is_some() && !self.resolved {
            if let Some(m) = self.motion {
                let pose = self.world.pose();
                let com = self.world.com_world(&pose);
                self.q_window +=
                    applied_power_at(check, &self.loads, &self.gravity_force, &com, &self.pose0, &pose, &m);
            }
        }
        let f = self.world.apply(&self.loads);
        if k <= n_window {
            self.finger_impulse += f * settings.dt_s;
        }
        self.world.step()?;
        let pose = self.world.pose();
        let sample_now = sampled(k, self.n_steps, settings.trajectory_every_steps);
        // a blocking contact may close at any step of the run
        let watch_blocking = self.motion.is_some() && self.blocking_closed.is_none();
        let (contacts, owners) = if k <= n_window || sample_now || watch_blocking {
            let points_world: Vec<Vector3<f64>> =
                check.environment.iter().map(|c| (pose * Point3::from(c.body_point_m)).coords).collect();
            let contacts = self.world.contacts();
            let owners = assign(&contacts, &check.environment, &points_world);
            (contacts, owners)
        } else {
            (Vec::new(), Vec::new())
        };
        self.find_unmodelled_blocking(k, &contacts, &owners);
        self.add_contact_forces(k, &contacts, &owners);
        self.follow_motion(k, &pose);
        self.follow_sticking(&pose);
        if sample_now {
            self.sample(k, &contacts, &owners);
        }
        Ok(())
    }

    /// The simulation's contacts that are not the problem's and that the task
    /// motion drives the object into: at the first step those touching
    /// (within [`TOUCHING_M`]); at every step the first that closes.
    fn find_unmodelled_blocking(&mut self, k: usize, contacts: &[SimContact], owners: &[Option<usize>]) {
        let Some(m) = self.motion else { return };
        let scale = m.angular.norm() + m.linear.norm();
        let blocking = contacts.iter().zip(owners).filter(|(c, owner)| {
            owner.is_none() && m.velocity_at(&c.point_world_m).dot(&c.normal_into_object) < -1e-9 * scale.max(1e-12)
        });
        for (c, _) in blocking {
            if k == 1 && c.separation_m <= TOUCHING_M {
                self.unmodelled_blocking.push(c.point_world_m.into());
            }
            if self.blocking_closed.is_none() && c.separation_m <= 0.0 {
                let t_s = k as f64 * self.settings.dt_s;
                self.blocking_closed = Some(BlockingClosure { t_s, point_world_m: c.point_world_m.into() });
            }
        }
    }

    /// The contact forces over the window and their points at its end.
    fn add_contact_forces(&mut self, k: usize, contacts: &[SimContact], owners: &[Option<usize>]) {
        let n_env = self.check.environment.len();
        if k <= self.n_window {
            for (c, owner) in contacts.iter().zip(owners) {
                self.force_sum[owner.unwrap_or(n_env)] += c.force_world_n;
            }
        }
        if k == self.n_window {
            for owner in owners {
                self.force_points[owner.unwrap_or(n_env)] += 1;
            }
        }
    }

    /// The task coordinate, the rotation, and the rates at the lead-in's and the window's end.
    fn follow_motion(&mut self, k: usize, pose: &Isometry3<f64>) {
        let tw = self.world.twist();
        let rate = self.check.task.power(&tw);
        // accumulated step by step: a rotation past pi does not wrap
        self.s += self.check.task.displacement(&self.pose_before, pose);
        self.rotation_rad += step_rotation(&self.pose_before, pose);
        self.pose_before = *pose;
        if k == self.lead_in {
            self.rate_lead_in = rate;
            self.twist_lead_in = tw;
            self.world.scale_friction(1.0);
        }
        if k == self.n_window {
            self.s_rate_window = rate;
            self.twist_window = tw;
            self.v_com_window = tw.velocity_at(&self.world.com_world(pose));
            self.omega_window = tw.angular;
        }
    }

    /// Slip and separation of the environment contacts since the start.
    fn follow_sticking(&mut self, pose: &Isometry3<f64>) {
        for ((c, p0), rep) in self.check.environment.iter().zip(&self.start_points).zip(self.sticking.iter_mut()) {
            let d = (pose * Point3::from(c.body_point_m)).coords - p0;
            let n = c.normal_world.normalize();
            let along = d.dot(&n);
            rep.slip_world_m = d - n * along;
            rep.max_slip_m = rep.max_slip_m.max(rep.slip_world_m.norm());
            rep.max_separation_m = rep.max_separation_m.max(along);
        }
    }

    /// The state after step `k`, with the force per environment contact.
    fn sample(&mut self, k: usize, contacts: &[SimContact], owners: &[Option<usize>]) {
        let mut per_contact = vec![Vector3::zeros(); self.check.environment.len()];
        for (c, owner) in contacts.iter().zip(owners) {
            if let Some(i) = owner {
                per_contact[*i] += c.force_world_n;
            }
        }
        let t_s = k as f64 * self.settings.dt_s;
        self.trajectory.push(sample(&self.world, t_s, &self.loads, &self.check.environment, &self.pose0, &per_contact));
    }

    /// A timed pose moves during the window: the applied loads' generalized
    /// force there (the weight's moment, the springs) is not the start's,
    /// where the metric balanced it; the difference, and the dampers'
    /// resistance, are added back so that the bracket compares like with like.
    /// With re-solved loads, the surplus `eta_k - r_k` of each step is
    /// `(1 - r / eta) eta_k`: the window's mean is taken back to the pose's
    /// `eta`, and the profile's acceleration is the window's mean. Returns
    /// that drift of the acceleration and the profile's acceleration over the
    /// window.
    fn profile_terms(&self) -> (f64, f64) {
        let check = self.check;
        match (check.timed, self.motion, self.i_eff.filter(|i| *i > 0.0)) {
            (Some(_), Some(_), Some(i)) if self.resolved => {
                let measured_steps = (self.n_window - self.lead_in) as f64;
                let eta_mean = self.eta_window / measured_steps;
                (
                    (-(1.0 - self.fraction) * (eta_mean - check.eta) + joint_damping(&check.supports, self.rate0)) / i,
                    self.prescribed_window / measured_steps,
                )
            }
            (Some(_), Some(m), Some(i)) => {
                let (pose0, com0) = (&self.pose0, &self.com0);
                let q0 = applied_power_at(check, &self.start_loads, &self.gravity_force, com0, pose0, pose0, &m);
                let drift =
                    (q0 - self.q_window / self.n_window as f64 + joint_damping(&check.supports, self.rate0)) / i;
                (drift, self.prescribed)
            }
            _ => (0.0, self.prescribed),
        }
    }

    /// A free body's acceleration. From rest: its velocities at the window's
    /// end over the window. A timed pose (docs/timed-motions.md): the change
    /// of its world twist from the lead-in's end to the window's, less the
    /// profile's spatial acceleration `s'' xi` there (the velocity terms are
    /// in that twist's derivative: `d/dt (s' xi) = s'' xi`), and with
    /// re-solved loads less the part of `eta`'s drift along the window, so
    /// that what is left is the bracket's `(eta - r) M^-1 w`.
    fn free_acceleration(&self, t_window: f64) -> FreeAcceleration {
        let (mass, task, pose0, com0) = (&self.world.mass, &self.check.task, &self.pose0, &self.com0);
        if self.check.timed.is_none() {
            let (v, omega) = (self.v_com_window, self.omega_window);
            return FreeAcceleration::of_run(mass, task, pose0, com0, v / t_window, omega / t_window);
        }
        let measured_steps = (self.n_window - self.lead_in) as f64;
        let dt = measured_steps * self.settings.dt_s;
        let change = self.twist_window.plus(&self.twist_lead_in.scaled(-1.0)).scaled(1.0 / dt);
        let beyond = change.plus(&self.profile_accel_window.scaled(-1.0 / measured_steps));
        let com = self.world.com_world(&self.world.pose());
        let mut free = FreeAcceleration::of_run(mass, task, pose0, com0, beyond.velocity_at(&com), beyond.angular);
        if self.resolved {
            // the window's net task wrench is (1 - r / eta) eta_k: taken back to the pose's eta
            let drift = (1.0 - self.fraction) * (self.eta_window / measured_steps - self.check.eta);
            free.linear_mps2 -= free.unit_linear_mps2 * drift;
            free.angular_radps2 -= free.unit_angular_radps2 * drift;
        }
        free
    }

    /// The measurement of the finished run.
    fn finish(self) -> PoseMeasurement {
        let (check, settings, world) = (self.check, self.settings, &self.world);
        let pose_t = world.pose();
        let t_window = self.n_window as f64 * settings.dt_s;
        let contact_forces = contact_forces(&check.environment, &self.force_sum, &self.force_points, self.n_window);
        let sim_env_force = world.mass.mass_kg * (self.v_com_window - self.v_com0) / t_window
            - self.finger_impulse / t_window
            - self.gravity_force;
        let (drift, prescribed) = self.profile_terms();
        // relative to the profile of a timed pose (zero from rest)
        let s = self.s - self.profile_s;
        let constrained = self.constraint.constrains_the_motion();
        let (com0, gravity_force) = (self.com0, self.gravity_force);
        let reaction = match (self.constraint, self.motion) {
            (Constraint::StickingAxis, Some(m)) => {
                Some(ReactionBasis::of_pivot(check, world.mass.mass_kg, &m, &com0, self.finger_force0, gravity_force))
            }
            _ => None,
        };
        let free = (self.constraint == Constraint::Free && check.supports.is_empty() && check.environment.is_empty())
            .then(|| self.free_acceleration(t_window));
        let lead_in_s = self.lead_in as f64 * settings.dt_s;
        PoseMeasurement {
            constraint: self.constraint,
            task_unit: check.task.coordinate_unit(),
            dt_s: settings.dt_s,
            horizon_s: self.n_steps as f64 * settings.dt_s,
            accel_window_s: t_window,
            task_displacement: s,
            rotation_rad: self.rotation_rad,
            com_translation_m: world.com_world(&pose_t) - com0,
            accel_measured: (self.s_rate_window - self.rate_lead_in) / (t_window - lead_in_s) - prescribed + drift,
            effective_inertia: self.i_eff,
            applied_generalized_force: self
                .motion
                .filter(|_| constrained)
                .map(|m| applied_power(check, &self.start_loads, &gravity_force, &com0, &m)),
            max_slip_m: holding_reports(&self.sticking, &check.environment).map(|r| r.max_slip_m).fold(0.0, f64::max),
            max_separation_m: holding_reports(&self.sticking, &check.environment)
                .map(|r| r.max_separation_m)
                .fold(0.0, f64::max),
            sticking: self.sticking,
            sim_environment_force_world_n: sim_env_force,
            sim_environment_force_along_task_n: sim_env_force.dot(&check.task.direction),
            model_environment_force_along_task_n: check
                .model_environment_force_world_n
                .map(|f| f.dot(&check.task.direction)),
            reaction,
            free,
            resistance: self.r,
            contact_forces,
            unmodelled_blocking_world_m: self.unmodelled_blocking,
            blocking_closed: self.blocking_closed,
            trajectory: self.trajectory,
        }
    }
}

/// The lead-in of a check with re-solved loads, in steps (0 without).
///
/// With re-solved loads the check starts with a lead-in (LEAD_IN_S) whose
/// end the acceleration is measured from: it is rapier's start-up. Its
/// first steps solve the contacts with the lever arms of a body that has
/// not turned yet, so the centripetal unloading of a pivot's edge comes a
/// step late: the edge is asked for the friction of the body at rest (a
/// ratio of 0.72 at the pivot's edge at 20 deg and 4.19 rad/s, where the
/// turning body needs 0.249 < mu = 0.25) and the soft contacts ring for
/// about 0.5 ms. At the scene's friction that start-up sets off a slip the
/// motion itself would not (the edge then slid on at its cone's boundary,
/// 0.12 rad/s² off against delta eta / I = 0.007 rad/s²), so the lead-in
/// runs with the friction raised (LEAD_IN_FRICTION_FACTOR); a run from
/// rest has no start-up.
fn lead_in_steps(settings: &SimSettings, n_window: usize, resolved: bool) -> usize {
    if resolved {
        ((LEAD_IN_S / settings.dt_s).round() as usize).max(1).min(n_window / 2)
    } else {
        0
    }
}
