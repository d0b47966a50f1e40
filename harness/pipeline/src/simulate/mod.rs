//! The simulation check of a case (SPEC section 6): each checked pose, as
//! grasp-scene compiled it and the metric solved it, mapped into grasp-sim's
//! world-frame checks ([`mapping`]), and one rollout along the task
//! ([`rollout`]); the typed [`SimulationReport`] that goes into
//! `results.json`, and the per-check records for the recorders.
//!
//! Per pose (`[validation]` picks them: every pose by default, `stride` or
//! `poses`): the object (shape, mass, centre of mass, pose, weight neglected),
//! the supports (ground planes and static shapes with their friction; hinges
//! and slides as joints with stiffness, rest, damping and limits at the joint
//! coordinate of the pose; welds), the environment contacts the SOCP treated
//! as friction cones as sticking contacts, the pose's optimal finger wrenches,
//! the task screw in the world, `eta`, and the expectation of the scenario.
//! Poses whose solve is not optimal are not simulated (reported as skipped).
//!
//! One rule decides "as expected": [`grasp_sim::VerdictKind::acceptable`] (a
//! pass always is; anything else only when the scenario expects it).

mod mapping;
mod rollout;

use std::time::Instant;

use grasp_metric::{ContactModel, GraspProblem, Solution, StatusKind};
use grasp_scene::{Case, CaseResult, Expectation, MotionPose, Scenario, SceneModel, ValidationSettings};
use grasp_sim::{validate_pose, EnvironmentContact, PoseCheck, SimSettings, SimStep, Tolerances, Verdict, VerdictKind};
use nalgebra::Vector3;
use schemars::JsonSchema;
use serde::Serialize;

use crate::error::PipelineError;
pub use rollout::{RolloutEntry, RolloutStatus};

use mapping::{friction_of, task_world, SimScene};

/// The simulation status of a case.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum CaseSimStatus {
    /// Every check passed.
    Passed,
    /// A check that was expected to pass did not: the run fails (exit 1).
    Failed,
    /// Every non-pass is one the scenario documents (`model_disagrees` or `fail` expected).
    ModelDisagrees,
    /// Nothing was simulated (turned off, skipped, or no optimal pose).
    NotRun,
}

impl CaseSimStatus {
    /// `passed`, `failed`, `model_disagrees`, `not_run`.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            CaseSimStatus::Passed => "passed",
            CaseSimStatus::Failed => "failed",
            CaseSimStatus::ModelDisagrees => "model_disagrees",
            CaseSimStatus::NotRun => "not_run",
        }
    }

    /// The status with this name.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        [Self::Passed, Self::Failed, Self::ModelDisagrees, Self::NotRun].into_iter().find(|s| s.as_str() == name)
    }
}

impl std::fmt::Display for CaseSimStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The simulation check of a case, as written to `results.json`.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct SimulationReport {
    /// The case's status.
    pub status: CaseSimStatus,
    /// What was checked and what each check found.
    pub details: SimulationDetails,
}

impl SimulationReport {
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
    check.environment = problem
        .environment
        .iter()
        .zip(&solution.environment)
        .filter(|(c, _)| !matches!(c.model, ContactModel::Fixed(_)))
        .map(|(c, e)| EnvironmentContact {
            model_force_world_n: Some(w.rotation * Vector3::new(e.wrench_body[0], e.wrench_body[1], e.wrench_body[2])),
            ..EnvironmentContact::sticking(c.name.clone(), c.position(), w.rotation * c.normal(), friction_of(&c.model))
        })
        .collect();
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
    Ok(check)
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
        kind: verdict.kind.as_str().to_string(),
        expected: verdict.expected.map(|k| k.as_str().to_string()),
        as_expected: verdict.as_expected,
        reason: verdict.reason.clone(),
        details,
    };
    grasp_record::SimCheckRecord { pose, steps, verdict: Some(verdict) }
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
        let (Some(eta), Expectation::Pass | Expectation::ModelDisagrees | Expectation::Fail) =
            (pr.solution.eta(), expect)
        else {
            counts.skipped += 1;
            let reason = if expect == Expectation::Skip {
                format!("expected skip: {}", why.unwrap_or("the scenario skips this pose"))
            } else {
                format!("the metric's status is {}: nothing to apply", pr.solution.status().as_str())
            };
            skipped.push(SkippedPose { index: k, s: pr.s, status: pr.solution.status().kind(), reason });
            continue;
        };
        let check = pose_check(&scene, mp, &pr.problem, &pr.solution, eta, expect)?;
        counts.validated += 1;
        let mut trajectory = Vec::new();
        let outcome = match validate_pose(&check, &settings) {
            Ok(mut report) => {
                trajectory = std::mem::take(&mut report.trajectory);
                worst_wall_us = worst_wall_us.max(report.wall_us);
                PoseCheckOutcome::Simulated(Box::new(report))
            }
            Err(err) => PoseCheckOutcome::NotSimulated {
                verdict: Verdict::new(
                    VerdictKind::Fail,
                    format!("the simulation could not run: {err}"),
                    expected_kind(expect),
                ),
            },
        };
        let verdict = outcome.verdict();
        match verdict.kind {
            VerdictKind::Pass => counts.pass += 1,
            VerdictKind::ModelDisagrees => counts.model_disagrees += 1,
            VerdictKind::Fail => counts.fail += 1,
        }
        if !verdict.as_expected {
            counts.not_as_expected += 1;
        } else if verdict.kind != VerdictKind::Pass {
            documented = true;
        }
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
        CaseSimStatus::ModelDisagrees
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
