//! The simulation check of a case (docs/simulation.md): each checked pose, as
//! grasp-scene compiled it and the metric solved it, mapped into grasp-sim's
//! world-frame checks ([`mapping`]), and one rollout along the task
//! ([`rollout`]); the typed [`SimulationReport`] that goes into
//! `results.json`, and the per-check records for the recorders.
//!
//! Per pose (`[validation]` picks them: every pose by default, `stride` or
//! `poses`): the object (shape, mass, centre of mass, pose, weight neglected),
//! the supports (ground planes and static shapes with their friction; hinges
//! and slides as joints with stiffness, rest, damping and limits at the joint
//! coordinate of the pose; welds), the environment contacts in the modes the
//! metric gave them (sticking, sliding with their slip in the world,
//! separating), the pose's optimal finger wrenches, the task screw in the
//! world, `eta`, and the expectation of the scenario. A `blocked` pose is
//! checked without fingers, held to the task's motion and driven along it
//! ([`grasp_sim::validate_blocked`]); other poses whose solve is not optimal
//! are not simulated (reported as skipped).
//!
//! One rule decides "as expected": [`grasp_sim::VerdictKind::acceptable`] (a
//! pass always is; anything else only when the scenario expects it).

mod mapping;
mod rollout;
mod timed_rollout;

use std::time::Instant;

use grasp_metric::{Contact, ContactMode, ContactModel, GraspProblem, MetricStatus, Solution, StatusKind};
use grasp_scene::{Case, CaseResult, Expectation, MotionPose, Scenario, SceneModel, TaskModel, ValidationSettings};
use grasp_sim::{
    validate_blocked, validate_pose, validate_pose_resolved, EnvironmentContact, ExpectedMode, PoseCheck, PoseReport,
    SimSettings, SimStep, Tolerances, Verdict, VerdictKind,
};
use nalgebra::{Isometry3, Vector3};
use schemars::JsonSchema;
use serde::Serialize;

use crate::error::PipelineError;
pub use grasp_sim::CaseSimStatus;
pub use rollout::{RolloutEntry, RolloutStatus};

use mapping::{friction_of, task_world, SimScene};
use timed_rollout::PoseResolver;

/// The simulation check of a case, as written to `results.json`.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct SimulationReport {
    /// The case's status.
    pub status: CaseSimStatus,
    /// What was checked and what each check found.
    pub details: SimulationDetails,
}

impl SimulationReport {
    /// What decides a case's status that is not `passed`, in one line: the
    /// first check not as expected (the rollout first, then the poses in
    /// order), else the first documented non-pass; `None` where every check
    /// passed or none ran. "the rollout: fail (not as expected): why" or
    /// "pose 12 (s = 0.2094): model_disagrees (documented): why", the
    /// reason's first line.
    #[must_use]
    pub fn deciding_non_pass(&self) -> Option<String> {
        let SimulationDetails::Checked(d) = &self.details else { return None };
        let rollout = d.rollout.verdict().map(|v| ("the rollout".to_string(), v));
        let poses = d.poses.iter().map(|p| (format!("pose {} (s = {:.4})", p.index, p.s), p.outcome.verdict()));
        let non_pass: Vec<(String, &Verdict)> =
            rollout.into_iter().chain(poses).filter(|(_, v)| v.kind != VerdictKind::Pass).collect();
        let (at, v) = non_pass.iter().find(|(_, v)| !v.as_expected).or_else(|| non_pass.first())?;
        let how = if v.as_expected { "documented" } else { "not as expected" };
        Some(format!("{at}: {} ({how}): {}", v.kind.as_str(), v.reason.lines().next().unwrap_or_default()))
    }

    /// A check that did not run, and why.
    #[must_use]
    pub fn not_run(reason: impl Into<String>, expectation: Option<Expectation>) -> Self {
        Self {
            status: CaseSimStatus::NotRun,
            details: SimulationDetails::NotRun(NotRunDetails { reason: reason.into(), expectation }),
        }
    }

    /// True when a check that was expected to pass failed (the run exits 1).
    #[must_use]
    pub fn fails_run(&self) -> bool {
        self.status == CaseSimStatus::Failed
    }
}

/// The details of a case's simulation check.
#[derive(Clone, Debug, Serialize, JsonSchema)]
#[serde(untagged)]
pub enum SimulationDetails {
    /// The checks ran.
    Checked(Box<CheckDetails>),
    /// Nothing ran.
    NotRun(NotRunDetails),
}

/// Why a case's check did not run.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct NotRunDetails {
    /// Why.
    pub reason: String,
    /// The case's expectation, when the scenario states one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub expectation: Option<Expectation>,
}

/// Everything a case's checks found.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct CheckDetails {
    /// What the scenario expects of the case.
    pub expectation: Expectation,
    /// The simulation settings of every pose check.
    pub settings: CheckSettings,
    /// What the scene-to-simulation mapping approximated.
    pub notes: Vec<String>,
    /// How many checks gave what.
    pub counts: CheckCounts,
    /// Wall time of the slowest pose check, µs.
    pub max_pose_wall_us: f64,
    /// Wall time of the whole case check, ms.
    pub wall_ms: f64,
    /// The rollout along the task.
    pub rollout: RolloutEntry,
    /// Per checked pose.
    pub poses: Vec<PoseCheckEntry>,
    /// Poses not simulated, and why.
    pub skipped: Vec<SkippedPose>,
}

/// The settings of the pose checks.
#[derive(Clone, Copy, Debug, Serialize, JsonSchema)]
pub struct CheckSettings {
    /// Time step, s.
    pub dt_s: f64,
    /// Horizon, s.
    pub horizon_s: f64,
    /// Acceleration window, s.
    pub accel_window_s: f64,
    /// The tolerances.
    pub tolerances: Tolerances,
}

/// How many checks gave what.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, JsonSchema)]
pub struct CheckCounts {
    /// Poses simulated.
    pub validated: usize,
    /// Verdict `pass`.
    pub pass: usize,
    /// Verdict `model_disagrees`.
    pub model_disagrees: usize,
    /// Verdict `fail` (including simulations that could not run).
    pub fail: usize,
    /// Poses not simulated.
    pub skipped: usize,
    /// Verdicts the scenario does not accept.
    pub not_as_expected: usize,
}

/// One checked pose.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct PoseCheckEntry {
    /// Pose index.
    pub index: usize,
    /// Motion coordinate.
    pub s: f64,
    /// What the scenario expects at this pose.
    pub expectation: Expectation,
    /// Why, when a `[[validation.known]]` entry says so.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub why: Option<String>,
    /// The simulation's report, or why it could not run.
    #[serde(flatten)]
    pub outcome: PoseCheckOutcome,
}

/// The outcome of a pose check.
#[derive(Clone, Debug, Serialize, JsonSchema)]
#[serde(untagged)]
pub enum PoseCheckOutcome {
    /// The simulation ran: its figures and verdict.
    Simulated(Box<grasp_sim::PoseReport>),
    /// A `blocked` pose: the object held to the task's motion and driven
    /// along it must not move forward.
    Blocked(Box<grasp_sim::BlockedReport>),
    /// The simulation could not run: a `fail` verdict that says why.
    NotSimulated {
        /// The verdict.
        verdict: Verdict,
    },
}

impl PoseCheckOutcome {
    /// The verdict.
    #[must_use]
    pub fn verdict(&self) -> &Verdict {
        match self {
            PoseCheckOutcome::Simulated(r) => &r.verdict,
            PoseCheckOutcome::Blocked(r) => &r.verdict,
            PoseCheckOutcome::NotSimulated { verdict } => verdict,
        }
    }
}

/// A pose that was not simulated.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct SkippedPose {
    /// Pose index.
    pub index: usize,
    /// Motion coordinate.
    pub s: f64,
    /// The metric's status there.
    pub status: StatusKind,
    /// Why it was not simulated.
    pub reason: String,
}

/// A case's check: the report for `results.json` and, per check, the sampled
/// trajectory and verdict for the recorders.
#[derive(Clone, Debug)]
pub struct CaseSimulation {
    /// What goes into `results.json`.
    pub report: SimulationReport,
    /// Per check (poses, then the rollout), for the recorders.
    pub checks: Vec<grasp_record::SimCheckRecord>,
}

fn expected_kind(e: Expectation) -> Option<VerdictKind> {
    match e {
        Expectation::ModelDisagrees => Some(VerdictKind::ModelDisagrees),
        Expectation::Fail => Some(VerdictKind::Fail),
        Expectation::Pass | Expectation::Skip => None,
    }
}

/// The check of one solved pose.
fn pose_check(
    scene: &SimScene<'_>,
    pose: &MotionPose,
    problem: &GraspProblem,
    solution: &Solution,
    eta: f64,
    expect: Expectation,
) -> Result<PoseCheck, PipelineError> {
    let w = pose.world_from_body;
    let mut check = PoseCheck::new(
        scene.object(w),
        scene.loads(problem, solution, pose.segment, &w),
        task_world(&problem.task, &w)?,
        eta,
    );
    check.supports = scene.supports(&w);
    if pose.timing.is_some() {
        // a timed pose starts moving: rapier's implicit motor spring would
        // also damp it by k dt per unit of rate, which the metric does not
        // have; the spring is the load the metric holds at the pose instead
        let (supports, springs) = timed_rollout::without_springs(std::mem::take(&mut check.supports));
        check.supports = supports;
        check.loads.extend(springs.iter().map(|s| s.load(&w, &w)));
    }
    check.environment = environment_contacts(scene.model, problem, Some(solution), &w);
    if !problem.environment.is_empty() {
        check.model_environment_force_world_n = Some(
            solution
                .environment
                .iter()
                .map(|e| w.rotation * Vector3::new(e.wrench_body[0], e.wrench_body[1], e.wrench_body[2]))
                .sum(),
        );
    }
    check.expected = expected_kind(expect);
    check.motion_step = scene.model.segments.get(pose.segment).and_then(|g| g.step_along(&problem.task));
    if let Some(t) = &pose.timing {
        // the pose's twist and the profile's acceleration along the task, world
        let twist = t.twist_body.transformed(&w);
        let accel = t.accel_body.transformed(&w);
        let to_sim = |t: &grasp_metric::Twist| grasp_sim::SpatialTwist { linear: t.linear, angular: t.angular };
        // the run lasts until the profile reaches the next pose (one step of the motion)
        let step = scene.model.segments[pose.segment].magnitude.abs() / scene.model.segments[pose.segment].steps as f64;
        check.timed = Some(grasp_sim::TimedStart {
            twist_world: to_sim(&twist),
            prescribed_accel: check.task.power(&to_sim(&accel)),
            accel_world: to_sim(&accel),
            horizon_s: Some(if t.s_dot > 0.0 { step / t.s_dot } else { f64::INFINITY }.min(TIMED_HORIZON_S)),
        });
    }
    Ok(check)
}

/// The problem's environment contacts that are not joints, as the
/// simulation tracks them: in the world at the pose, in their modes, with
/// the metric's force when there is a solution (a `blocked` pose has none),
/// each on its support ([`grasp_scene::environment_supports`]: the index of
/// the support in `model.supports` is its index in the check's supports,
/// [`SimScene::supports`]).
fn environment_contacts(
    model: &SceneModel,
    problem: &GraspProblem,
    solution: Option<&Solution>,
    w: &Isometry3<f64>,
) -> Vec<EnvironmentContact> {
    let owners = grasp_scene::environment_supports(model, problem);
    problem
        .environment
        .iter()
        .enumerate()
        .filter(|(_, c)| !matches!(c.model, ContactModel::Fixed(_)))
        .map(|(i, c)| EnvironmentContact {
            support: owners[i],
            model_force_world_n: solution
                .and_then(|s| s.environment.get(i))
                .map(|e| w.rotation * Vector3::new(e.wrench_body[0], e.wrench_body[1], e.wrench_body[2])),
            mode: expected_mode(c, w),
            ..EnvironmentContact::sticking(c.name.clone(), c.position(), w.rotation * c.normal(), friction_of(&c.model))
        })
        .collect()
}

/// The mode the metric gave an environment contact, as the simulation checks
/// it: a sliding contact's slip (its point's velocity along `t` and `o` under
/// the task twist) in the world. A contact that only spins (an `sfce` slip of
/// `[0, 0, w_n]`) slides without a direction to check: its friction moment
/// is the metric's, so it is checked as sliding with no slip direction.
fn expected_mode(c: &Contact, world_from_body: &Isometry3<f64>) -> ExpectedMode {
    match c.mode {
        ContactMode::Sticking => ExpectedMode::Sticking,
        ContactMode::Blocked => ExpectedMode::Blocked,
        ContactMode::Separating => ExpectedMode::Separating,
        ContactMode::Sliding { slip } => {
            let slip_contact = Vector3::new(slip[0], slip[1], 0.0);
            ExpectedMode::Sliding {
                slip_world: world_from_body.rotation * (c.body_from_contact.rotation * slip_contact),
            }
        }
    }
}

/// The check of a `blocked` pose (docs/contact-modes.md): the object with its
/// supports and the environment contacts in their modes, no fingers, held
/// to the task's motion twist by a joint on it (a hinge on the axis of a
/// rotation, a slide along a translation), and how hard to drive it
/// ([`blocked_drive`]); `None` for another motion.
fn blocked_check(
    scene: &SimScene<'_>,
    model: &SceneModel,
    case: &Case,
    pose: &MotionPose,
    problem: &GraspProblem,
    expect: Expectation,
) -> Result<Option<(PoseCheck, f64)>, PipelineError> {
    let w = pose.world_from_body;
    let Some(twist_body) = grasp_scene::task_twist_in_body(model, &model.tasks[case.task], pose) else {
        return Ok(None);
    };
    let twist = twist_body.transformed(&w);
    let (omega, v) = (twist.angular, twist.linear);
    let joint = if omega.norm() > 1e-12 && v.dot(&omega).abs() <= 1e-9 * v.norm().max(omega.norm()) {
        // a pure rotation about the axis through p = omega x v / |omega|^2
        let axis = omega.normalize();
        let anchor_m = omega.cross(&v) / omega.norm_squared();
        grasp_sim::Support::hinge(anchor_m, axis, 0.0, 0.0, 0.0)
    } else if omega.norm() <= 1e-12 && v.norm() > 1e-12 {
        grasp_sim::Support::Slide {
            anchor_m: w.translation.vector,
            axis: v.normalize(),
            position_m: 0.0,
            rest_position_m: 0.0,
            stiffness_n_per_m: 0.0,
            damping_ns_per_m: 0.0,
            limits_m: None,
            friction_n: 0.0,
        }
    } else {
        return Ok(None);
    };
    let mut check = PoseCheck::new(scene.object(w), Vec::new(), task_world(&problem.task, &w)?, 0.0);
    check.supports = scene.supports(&w);
    check.supports.push(joint);
    check.environment = environment_contacts(scene.model, problem, None, &w);
    check.expected = expected_kind(expect);
    let com_world = (w * nalgebra::Point3::from(model.object.center_of_mass_m)).coords;
    let drive = blocked_drive(model, &check.task, &com_world);
    Ok(Some((check, drive)))
}

/// How hard a `blocked` pose's check drives the object along the task: its
/// weight `m |g|` (N) for a force, times the distance from the task's axis to
/// the centre of mass (N·m, at least 1 cm) for a moment; 1 N (N·m) without
/// gravity.
fn blocked_drive(model: &SceneModel, task: &grasp_sim::TaskScrew, com_world: &Vector3<f64>) -> f64 {
    let weight_n = model.object.mass_kg * model.gravity_mps2.norm();
    if weight_n <= 0.0 || model.object.weight_neglected {
        return 1.0;
    }
    if task.pitch_m.is_some() {
        return weight_n;
    }
    let d = com_world - task.point_m;
    let lever_m = (d - task.direction * task.direction.dot(&d)).norm().max(0.01);
    weight_n * lever_m
}

fn sim_settings(model: &SceneModel, v: &ValidationSettings) -> SimSettings {
    let tolerances = Tolerances {
        accel_rel: v.acceleration_tolerance,
        slip_m: v.slip_tolerance_m,
        separation_m: v.slip_tolerance_m,
        bracket_delta: v.bracket_delta,
        bracket_accel: v.bracket_tolerance,
        ..Tolerances::default()
    };
    let mut s = SimSettings::default().with_horizon_s(v.horizon_s).with_tolerances(tolerances);
    s.gravity_world = model.gravity_mps2;
    s.accel_window_s = s.accel_window_s.min(s.horizon_s);
    s
}

/// A timed pose's check runs with the step divided by this (1 kHz becomes
/// 16 kHz), one rapier substep per step ([`timed_settings`]). Rapier finds
/// the contact points and their lever arms once per step and its substeps
/// reuse them: at 4 kHz with 4 substeps the pivot's edge, held sticking
/// (friction tripled) at 4.19 rad/s, turned 0.11 rad/s² faster than the
/// profile plus `delta eta / I` (0.007 rad/s² at 20 deg); at 16 kHz with one
/// substep, the same substep length, 0.0004 rad/s² off. At 1 kHz with 4
/// substeps the timed door handle's hinge at 5.6 rad/s was 2% of `eta / I`
/// off where `eta` is 0.003 N·m.
const TIMED_STEP_DIVISOR: f64 = 16.0;

/// The contact tolerance of the problems a timed pose's check re-solves at
/// the simulated poses, m: above the depth of rapier's soft contacts (1 to
/// 10 um on the pivot), which the scene's default (1e-6 m) does not reach
/// (the re-solve then found no edge and the check kept the pose's loads), and
/// well below the nearest contact a pose's problem leaves out (the pivot's
/// end face at 89 deg, 1.7 mm off the ground).
const RESOLVE_CONTACT_TOLERANCE_M: f64 = 1e-4;

/// The longest run of a timed pose's check, s: until the profile reaches the
/// next pose, at most this (200 steps; the acceleration is measured over the
/// first 5 ms). The slow poses of a minimum-jerk profile's ends would
/// otherwise run the configured 50 ms, 800 steps of 62.5 us.
const TIMED_HORIZON_S: f64 = 0.0125;

/// Rapier's contact prediction distance of a timed pose's check, m (2 mm
/// otherwise). Rapier's simplified friction applies a manifold's friction at
/// the middle of its points, speculative ones included: with 2 mm, the far
/// edge of the pivot's end face at 89 deg (1.7 mm off the ground) moved the
/// edge's friction 5 cm off the edge, and the last lowering pose turned 3% of
/// `eta / I` off. A step of 62.5 us moves no point of the shipped scenes by
/// more than 0.1 mm.
const TIMED_PREDICTION_M: f64 = 1e-3;

/// The settings of a timed pose's check: [`TIMED_STEP_DIVISOR`] times shorter
/// steps, each one rapier substep, so that the contacts' points and lever arms
/// are found again at every substep.
fn timed_settings(settings: &SimSettings) -> SimSettings {
    let mut s = *settings;
    s.dt_s /= TIMED_STEP_DIVISOR;
    s.solver_iterations = 1;
    s.prediction_m = TIMED_PREDICTION_M;
    // the recorded states every 1.25 ms (4 samples over the pivot's 4.25 ms at cruise)
    s.trajectory_every_steps *= TIMED_STEP_DIVISOR as usize / 4;
    s
}

/// Runs the bracket check of a pose with `eta` (docs/simulation.md). A timed
/// pose starts at its twist and its loads are re-solved as it moves on
/// ([`PoseResolver`] on `resolve_model`), at the timed settings.
fn check_pose(
    scene: &SimScene<'_>,
    resolve_model: &SceneModel,
    task: &TaskModel,
    pose: &MotionPose,
    check: &PoseCheck,
    settings: &SimSettings,
) -> Result<Result<PoseReport, grasp_sim::SimError>, PipelineError> {
    if pose.timing.is_none() {
        return Ok(validate_pose(check, settings));
    }
    let timed = timed_settings(settings);
    Ok(match PoseResolver::new(scene, resolve_model, task, pose, &check.task)? {
        Some(mut r) => validate_pose_resolved(check, &timed, &mut |p, t| r.resolve(p, t)),
        None => validate_pose(check, &timed),
    })
}

/// A check's record for the recorders: its sampled states, its verdict and
/// its figures without wall-clock times.
fn check_record(
    pose: Option<usize>,
    trajectory: &[SimStep],
    verdict: &Verdict,
    figures: &impl Serialize,
) -> grasp_record::SimCheckRecord {
    let steps = trajectory
        .iter()
        .map(|st| grasp_record::SimStepRecord {
            t_s: st.t_s,
            world_from_body: grasp_record::TransformRecord::from(&st.world_from_body),
            twist_world: st.twist_world,
            applied: st
                .applied
                .iter()
                .map(|a| grasp_record::AppliedForceRecord {
                    name: a.name.clone(),
                    point_world_m: a.point_world_m,
                    force_world_n: a.force_world_n,
                    moment_world_nm: a.moment_world_nm,
                })
                .collect(),
            environment_contacts: st
                .environment
                .iter()
                .map(|c| grasp_record::EnvironmentContactRecord {
                    name: c.name.clone(),
                    point_world_m: c.point_world_m,
                    normal_world: c.normal_world,
                    force_world_n: c.force_world_n,
                })
                .collect(),
        })
        .collect();
    let mut details =
        serde_json::to_value(figures).map_or(serde_json::Value::Null, |v| grasp_record::without_wall_clock(&v));
    if let Some(o) = details.as_object_mut() {
        o.remove("verdict");
    }
    let verdict = grasp_record::VerdictRecord {
        kind: verdict.kind,
        expected: verdict.expected,
        as_expected: verdict.as_expected,
        reason: verdict.reason.clone(),
        details,
    };
    grasp_record::SimCheckRecord { pose, steps, verdict: Some(verdict) }
}

/// Why a pose is not simulated: the scenario skips it, a `blocked` pose's
/// task motion has no joint to hold it to, or the metric gave nothing to apply.
fn skip_reason(expect: Expectation, why: Option<&str>, blocked: bool, solution: &Solution) -> String {
    if expect == Expectation::Skip {
        format!("expected skip: {}", why.unwrap_or("the scenario skips this pose"))
    } else if blocked {
        "blocked, but the task's motion is neither a rotation nor a translation: no joint to hold the object to it"
            .into()
    } else {
        format!("the metric's status is {}: nothing to apply", solution.status().as_str())
    }
}

/// The outcome of a pose check whose simulation could not run: a `fail`.
fn not_simulated(err: &grasp_sim::SimError, expect: Expectation) -> PoseCheckOutcome {
    PoseCheckOutcome::NotSimulated {
        verdict: Verdict::new(VerdictKind::Fail, format!("the simulation could not run: {err}"), expected_kind(expect)),
    }
}

impl CheckCounts {
    /// Counts one pose's verdict; returns whether the scenario documents it
    /// (accepted, but not a pass).
    fn add(&mut self, verdict: &Verdict) -> bool {
        match verdict.kind {
            VerdictKind::Pass => self.pass += 1,
            VerdictKind::ModelDisagrees => self.model_disagrees += 1,
            VerdictKind::Fail => self.fail += 1,
        }
        if !verdict.as_expected {
            self.not_as_expected += 1;
            false
        } else {
            verdict.kind != VerdictKind::Pass
        }
    }
}

/// Checks one case whose metric results are `result` in simulation.
pub fn simulate_case(scenario: &Scenario, case: &Case, result: &CaseResult) -> Result<CaseSimulation, PipelineError> {
    let started = Instant::now();
    let v = &scenario.validation;
    let model = scenario.model(case);
    let case_expect = v.expectation(&case.id);
    if !v.simulate {
        return Ok(CaseSimulation {
            report: SimulationReport::not_run("validation.simulate = false", None),
            checks: Vec::new(),
        });
    }
    if case_expect == Expectation::Skip {
        return Ok(CaseSimulation {
            report: SimulationReport::not_run("the scenario expects `skip` for this case", Some(Expectation::Skip)),
            checks: Vec::new(),
        });
    }
    let scene = SimScene::new(model)?;
    // a timed pose's check re-solves at the simulated poses
    let mut resolve_model = model.clone();
    resolve_model.contact_tolerance_m = model.contact_tolerance_m.max(RESOLVE_CONTACT_TOLERANCE_M);
    let settings = sim_settings(model, v);
    let motion = scenario.poses(case.variant);
    let mut counts = CheckCounts::default();
    let mut poses = Vec::new();
    let mut skipped = Vec::new();
    let mut documented = false;
    let mut worst_wall_us: f64 = 0.0;
    let mut checks = Vec::new();
    for k in v.poses_to_check(result.poses.len()) {
        let (Some(pr), Some(mp)) = (result.poses.get(k), motion.get(k)) else { continue };
        let (expect, why) = v.expectation_at(&case.id, k);
        let simulable = matches!(expect, Expectation::Pass | Expectation::ModelDisagrees | Expectation::Fail);
        let blocked = matches!(pr.solution.status(), MetricStatus::Blocked { .. });
        let check = match (pr.solution.eta(), simulable) {
            (Some(eta), true) => Some((pose_check(&scene, mp, &pr.problem, &pr.solution, eta, expect)?, None)),
            (None, true) if blocked => {
                blocked_check(&scene, model, case, mp, &pr.problem, expect)?.map(|(c, drive)| (c, Some(drive)))
            }
            _ => None,
        };
        let Some((check, drive)) = check else {
            counts.skipped += 1;
            let reason = skip_reason(expect, why, blocked, &pr.solution);
            skipped.push(SkippedPose { index: k, s: pr.s, status: pr.solution.status().kind(), reason });
            continue;
        };
        counts.validated += 1;
        let ran = match drive {
            Some(drive) => validate_blocked(&check, &settings, drive).map(|mut report| {
                let trajectory = std::mem::take(&mut report.trajectory);
                (trajectory, report.wall_us, PoseCheckOutcome::Blocked(Box::new(report)))
            }),
            None => {
                check_pose(&scene, &resolve_model, &model.tasks[case.task], mp, &check, &settings)?.map(|mut report| {
                    let trajectory = std::mem::take(&mut report.trajectory);
                    (trajectory, report.wall_us, PoseCheckOutcome::Simulated(Box::new(report)))
                })
            }
        };
        let (trajectory, outcome) = match ran {
            Ok((trajectory, wall_us, outcome)) => {
                worst_wall_us = worst_wall_us.max(wall_us);
                (trajectory, outcome)
            }
            Err(err) => (Vec::new(), not_simulated(&err, expect)),
        };
        documented |= counts.add(outcome.verdict());
        let entry = PoseCheckEntry { index: k, s: pr.s, expectation: expect, why: why.map(str::to_string), outcome };
        checks.push(check_record(Some(k), &trajectory, entry.outcome.verdict(), &entry));
        poses.push(entry);
    }

    let rollout = rollout::check(v.rollout, &scene, case, result, &motion, &settings, expected_kind(case_expect))?;
    if let Some(record) = rollout.record {
        checks.push(record);
    }
    documented |= rollout.documented;
    let rollout_fails = rollout.fails_run;

    let failed = counts.not_as_expected > 0 || rollout_fails;
    let status = if failed {
        CaseSimStatus::Failed
    } else if counts.validated == 0 && rollout.entry.report.is_none() {
        CaseSimStatus::NotRun
    } else if documented {
        CaseSimStatus::AsDocumented
    } else {
        CaseSimStatus::Passed
    };
    let details = CheckDetails {
        expectation: case_expect,
        settings: CheckSettings {
            dt_s: settings.dt_s,
            horizon_s: settings.horizon_s,
            accel_window_s: settings.accel_window_s,
            tolerances: settings.tolerances,
        },
        notes: scene.notes.clone(),
        counts,
        max_pose_wall_us: worst_wall_us,
        wall_ms: started.elapsed().as_secs_f64() * 1e3,
        rollout: rollout.entry,
        poses,
        skipped,
    };
    Ok(CaseSimulation {
        report: SimulationReport { status, details: SimulationDetails::Checked(Box::new(details)) },
        checks,
    })
}

#[cfg(test)]
mod tests {
    use grasp_metric::{MetricSettings, MetricSolver};
    use grasp_sim::VerdictKind;

    use super::*;

    /// The timed pivot (0.5 s trapezoid) at x_E = 0: its lifts at cruise
    /// speed (4.19 rad/s) put the edge on its friction cone's boundary, where
    /// the bracket's margin is 0.06% of the edge's friction. Poses 20 and 30
    /// (eta 0.0117 and 0.104 N·m) pass with the loads re-solved as the cuboid
    /// turns; they fail with `eta` overstated or understated by 5% (the
    /// re-solve's `eta` scaled alike), and with the pose's loads held in the
    /// body, which leaves the edge outside its cone part way to the next pose.
    #[test]
    fn a_timed_pivot_pose_passes_with_its_loads_re_solved_and_not_with_eta_off_or_its_loads_held() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/cuboid_pivot_timed.toml");
        let scenario = Scenario::load(&path).unwrap();
        let case = scenario.cases.iter().find(|c| c.id == "x_E=0/lift").unwrap();
        let result =
            grasp_scene::evaluate_case(&scenario, case, &mut MetricSolver::new(MetricSettings::default()).unwrap())
                .unwrap();
        let model = scenario.model(case);
        let scene = SimScene::new(model).unwrap();
        let mut resolve_model = model.clone();
        resolve_model.contact_tolerance_m = RESOLVE_CONTACT_TOLERANCE_M;
        let settings = sim_settings(model, &scenario.validation);
        let motion = scenario.poses(case.variant);
        let task = &model.tasks[case.task];
        for k in [20, 30] {
            let (pr, mp) = (&result.poses[k], &motion[k]);
            let eta = pr.solution.eta().unwrap();
            let check = pose_check(&scene, mp, &pr.problem, &pr.solution, eta, Expectation::Pass).unwrap();
            let report = check_pose(&scene, &resolve_model, task, mp, &check, &settings).unwrap().unwrap();
            assert_eq!(report.verdict.kind, VerdictKind::Pass, "pose {k}: {}", report.verdict.reason);
            assert_eq!(report.constraint, grasp_sim::Constraint::StickingAxis);
            let forward = &report.bracket.as_ref().unwrap().forward;
            assert!(forward.accel_error.is_some_and(|e| e < 0.01), "pose {k}: {forward:?}");
            for scale in [1.05, 0.95] {
                let mut off = check.clone();
                off.eta = eta * scale;
                let mut r = PoseResolver::new(&scene, &resolve_model, task, mp, &check.task).unwrap().unwrap();
                let report = validate_pose_resolved(&off, &timed_settings(&settings), &mut |p, t| {
                    r.resolve(p, t).map(|l| grasp_sim::ResolvedLoads { eta: l.eta * scale, ..l })
                })
                .unwrap();
                assert_eq!(
                    report.verdict.kind,
                    VerdictKind::Fail,
                    "pose {k}, eta x {scale}: {}",
                    report.verdict.reason
                );
            }
            let held = validate_pose(&check, &timed_settings(&settings)).unwrap();
            assert_eq!(held.verdict.kind, VerdictKind::Fail, "pose {k}, loads held: {}", held.verdict.reason);
        }
    }
}
