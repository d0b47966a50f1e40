//! The rollout of a timed case (docs/timed-motions.md): the object starts at rest
//! at the first pose; at every step the problem is compiled at the
//! simulated pose with the profile's `t`, `s'` and `s''` (the inertial
//! wrench of the profile there) and solved; the fingers apply the optimal
//! wrenches and a resistance takes back the surplus `eta > 0` along the
//! task, so the object must track the profile while `eta > 0` and fall
//! behind where `eta < 0` ([`grasp_sim::timed_rollout`]). A joint's spring
//! is applied as a load from the simulated angle at every step instead of
//! rapier's implicit motor spring, whose `k dt` damping the metric does not
//! have (it slows a moving hinge by `k dt s'`).

use std::collections::HashMap;

use grasp_metric::{JointMotion, MetricSettings, MetricSolver};
use grasp_scene::timing::{unit_twist_world, Boundary, PoseTiming, ProfilePoint, Timing};
use grasp_scene::{compile_pose, Case, CaseResult, MotionPose, SceneModel, TaskModel};
use grasp_sim::{
    timed_rollout, FingerLoad, ResolvedLoads, SpatialTwist, Support, TaskScrew, TimedRolloutReport,
    TimedRolloutSettings, TimedRolloutSpec, TimedStep, VerdictKind,
};
use nalgebra::{Isometry3, Unit, Vector3};
use schemars::JsonSchema;
use serde::Serialize;

use super::mapping::SimScene;
use crate::error::PipelineError;

/// A timed rollout's figures in `results.json` (`rollout.timed`).
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct TimedRolloutDetails {
    /// grasp-sim's report.
    #[serde(flatten)]
    pub report: TimedRolloutReport,
    /// The contact tolerance of the re-solved problems, m.
    pub contact_tolerance_m: f64,
    /// The first pose that could not be compiled or solved, when the rollout ended on one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub compile_error: Option<String>,
}

/// A joint spring taken out of rapier: at the start pose its coordinate,
/// rest, stiffness, anchor and axis (world).
pub(super) struct Spring {
    motion: JointMotion,
    anchor_m: Vector3<f64>,
    axis: Unit<Vector3<f64>>,
    start: f64,
    rest: f64,
    stiffness: f64,
}

impl Spring {
    /// The spring's load at `pose` (the object's start at `pose0`), fixed in the body.
    pub(super) fn load(&self, pose0: &Isometry3<f64>, pose: &Isometry3<f64>) -> FingerLoad {
        let q = self.start
            + grasp_metric::joint_coordinate(self.motion, &self.anchor_m, &self.axis, &(pose * pose0.inverse()));
        let along = self.axis.into_inner() * (-self.stiffness * (q - self.rest));
        // a moment about the axis for a hinge; a force along it for a slide (through the anchor: the body's origin here)
        let (f_world, m_world) = match self.motion {
            JointMotion::Revolute => (Vector3::zeros(), along),
            JointMotion::Prismatic => (along, Vector3::zeros()),
        };
        let (f, m) = (pose.rotation.inverse() * f_world, pose.rotation.inverse() * m_world);
        FingerLoad::new("spring", Isometry3::identity(), [f.x, f.y, f.z, m.x, m.y, m.z])
    }
}

/// The supports with their springs removed, and the springs.
pub(super) fn without_springs(mut supports: Vec<Support>) -> (Vec<Support>, Vec<Spring>) {
    let mut springs = Vec::new();
    for s in &mut supports {
        let (motion, anchor_m, axis, start, rest, stiffness) = match s {
            Support::Hinge { anchor_m, axis, angle_rad, rest_angle_rad, stiffness_nm_per_rad, .. } => {
                (JointMotion::Revolute, anchor_m, axis, angle_rad, rest_angle_rad, stiffness_nm_per_rad)
            }
            Support::Slide { anchor_m, axis, position_m, rest_position_m, stiffness_n_per_m, .. } => {
                (JointMotion::Prismatic, anchor_m, axis, position_m, rest_position_m, stiffness_n_per_m)
            }
            _ => continue,
        };
        if *stiffness != 0.0 {
            springs.push(Spring {
                motion,
                anchor_m: *anchor_m,
                axis: Unit::new_normalize(*axis),
                start: *start,
                rest: *rest,
                stiffness: *stiffness,
            });
            *stiffness = 0.0;
        }
    }
    (supports, springs)
}

/// The resistance `-r w` along the task at `pose` (moment about the world origin), fixed in the body.
fn resistance(task: &TaskScrew, pose: &Isometry3<f64>, r: f64) -> FingerLoad {
    let (f, m) = task.unit_wrench();
    FingerLoad::new("resistance", pose.inverse(), [-r * f.x, -r * f.y, -r * f.z, -r * m.x, -r * m.y, -r * m.z])
}

/// The re-solve of a timed pose's check ([`grasp_sim::validate_pose_resolved`]):
/// at the simulated pose and a time after the pose, the problem compiled
/// with the profile's timing then (its inertial wrench) and solved, as the
/// timed rollout does at every step.
pub(super) struct PoseResolver<'a> {
    scene: &'a SimScene<'a>,
    /// The scene with the check's contact tolerance (the simulated pose is not the motion's).
    model: &'a SceneModel,
    task: &'a TaskModel,
    pose: &'a MotionPose,
    timing: Timing,
    /// The segment's length (rad or m) and the pose's time from the segment's start, s.
    total: f64,
    t_pose_s: f64,
    unit_world: grasp_metric::Twist,
    /// The task coordinate's rate per unit of the segment's (`w · xi`).
    task_rate: f64,
    springs: Vec<Spring>,
    solver: MetricSolver,
    /// The solves so far, by their time's bits: the pose and the loads.
    solved: HashMap<u64, (Isometry3<f64>, Option<ResolvedLoads>)>,
}

/// A solve at the same time is reused for a pose turned less than this from
/// its own, rad: the pivot's edge, on its friction cone's boundary, leaves it
/// by about 3.5 times the turn in friction ratio, and the bracket's margin
/// there is 6e-4; the bracket's two runs part by about 1e-6 rad.
const REUSE_TURN_RAD: f64 = 1e-5;
/// ... and moved less than this, m (the pivot's centre of mass, 0.16 m from
/// the edge, moves 1.6 um as it turns 1e-5 rad).
const REUSE_MOVE_M: f64 = 5e-6;

impl<'a> PoseResolver<'a> {
    /// The resolver of a timed pose (`None` for an untimed one).
    pub(super) fn new(
        scene: &'a SimScene<'a>,
        model: &'a SceneModel,
        task: &'a TaskModel,
        pose: &'a MotionPose,
        task_screw: &TaskScrew,
    ) -> Result<Option<Self>, PipelineError> {
        let (Some(seg), Some(pose_timing)) = (scene.model.segments.get(pose.segment), pose.timing.as_ref()) else {
            return Ok(None);
        };
        let Some(timing) = seg.timing else { return Ok(None) };
        let before: f64 =
            scene.model.segments[..pose.segment].iter().filter_map(|s| s.timing.map(|t| t.duration_s)).sum();
        let unit_world = unit_twist_world(&seg.twist, seg.magnitude.signum());
        let (_, springs) = without_springs(scene.supports(&pose.world_from_body));
        Ok(Some(Self {
            scene,
            model,
            task,
            pose,
            timing,
            total: seg.magnitude.abs(),
            t_pose_s: pose_timing.t_s - before,
            unit_world,
            task_rate: task_screw.power(&SpatialTwist { linear: unit_world.linear, angular: unit_world.angular }),
            springs,
            solver: MetricSolver::new(MetricSettings::default())?,
            solved: HashMap::new(),
        }))
    }

    /// The loads at `world_from_body`, `t_s` after the pose on the profile.
    /// The bracket's two runs (and a shortened horizon's reruns) ask at the
    /// same times for poses that differ by micro-radians: a solve at the same
    /// time for a pose within [`REUSE_TURN_RAD`] and [`REUSE_MOVE_M`] is
    /// reused (half the solves).
    pub(super) fn resolve(&mut self, world_from_body: &Isometry3<f64>, t_s: f64) -> Option<ResolvedLoads> {
        if let Some((pose, loads)) = self.solved.get(&t_s.to_bits()) {
            let moved = pose.inverse() * world_from_body;
            if moved.rotation.angle() < REUSE_TURN_RAD && moved.translation.vector.norm() < REUSE_MOVE_M {
                return loads.clone();
            }
        }
        let loads = self.solve(world_from_body, t_s);
        self.solved.insert(t_s.to_bits(), (*world_from_body, loads.clone()));
        loads
    }

    fn solve(&mut self, world_from_body: &Isometry3<f64>, t_s: f64) -> Option<ResolvedLoads> {
        let (_, p) = self.timing.at_time(self.t_pose_s + t_s, self.total);
        let mp = at_profile(*self.pose, world_from_body, &self.unit_world, &p);
        let problem = compile_pose(self.model, self.task, &mp).ok()?;
        let solution = self.solver.solve(&problem).ok()?;
        let eta = solution.eta()?;
        let mut loads = self.scene.loads(&problem, &solution, self.pose.segment, world_from_body);
        loads.extend(self.springs.iter().map(|s| s.load(&self.pose.world_from_body, world_from_body)));
        let profile_accel_world =
            SpatialTwist { linear: self.unit_world.linear * p.s_ddot, angular: self.unit_world.angular * p.s_ddot };
        Some(ResolvedLoads { loads, eta, prescribed_accel: self.task_rate * p.s_ddot, profile_accel_world })
    }
}

/// `base` at `world_from_body` with the profile's point `p` there: the body
/// twist `s' xi_b` and its derivative `s'' xi_b`, `xi_b` the segment's unit
/// twist (`unit_world`) seen from the body.
fn at_profile(
    base: MotionPose,
    world_from_body: &Isometry3<f64>,
    unit_world: &grasp_metric::Twist,
    p: &ProfilePoint,
) -> MotionPose {
    let xi_b = unit_world.transformed(&world_from_body.inverse());
    let scaled = |k: f64| grasp_metric::Twist::new(xi_b.linear * k, xi_b.angular * k);
    MotionPose {
        world_from_body: *world_from_body,
        timing: Some(PoseTiming {
            t_s: p.t_s,
            s_dot: p.s_dot,
            s_ddot: p.s_ddot,
            twist_body: scaled(p.s_dot),
            accel_body: scaled(p.s_ddot),
        }),
        ..base
    }
}

/// The timed rollout of a case whose single segment is timed (`None` for
/// another motion; the inner error when the simulation could not run).
pub(crate) fn run(
    scene: &SimScene<'_>,
    rollout_model: &SceneModel,
    case: &Case,
    result: &CaseResult,
    start: &MotionPose,
    task: TaskScrew,
    expected: Option<VerdictKind>,
) -> Result<Option<Result<TimedRolloutDetails, grasp_sim::SimError>>, PipelineError> {
    let model = scene.model;
    let [seg] = model.segments.as_slice() else { return Ok(None) };
    let Some(timing) = seg.timing else { return Ok(None) };
    let total = seg.magnitude.abs();
    let unit_world = unit_twist_world(&seg.twist, seg.magnitude.signum());
    let pose0 = start.world_from_body;
    let (supports, springs) = without_springs(scene.supports(&pose0));
    let spec = TimedRolloutSpec {
        object: scene.object(pose0),
        supports,
        task,
        motion_world: SpatialTwist { linear: unit_world.linear, angular: unit_world.angular },
        s_start: start.s,
        duration_s: timing.duration_s,
        expected,
    };
    let settings = TimedRolloutSettings { gravity_world: model.gravity_mps2, ..TimedRolloutSettings::default() };
    let crossing = result.global.zero_crossing_s.map(|s| (s, timing.at(s - start.s, total, Boundary::Begins).t_s));
    let task_model = &model.tasks[case.task];
    let mut solver = MetricSolver::new(MetricSettings::default())?;
    let mut compile_error = None;
    let report = timed_rollout(&spec, &settings, crossing, |pose, t_s| {
        let (d, p) = timing.at_time(t_s, total);
        let base = MotionPose { index: 0, s: start.s + spec.task.displacement(&pose0, pose), segment: 0, ..*start };
        let mp = at_profile(base, pose, &unit_world, &p);
        let problem = match compile_pose(rollout_model, task_model, &mp) {
            Ok(p) => p,
            Err(e) => {
                compile_error = Some(format!("t = {t_s:.4} s: {}: {}", e.field, e.message));
                return None;
            }
        };
        let solution = match solver.solve(&problem) {
            Ok(s) => s,
            Err(e) => {
                compile_error = Some(format!("t = {t_s:.4} s: {e}"));
                return None;
            }
        };
        let Some(eta) = solution.eta() else {
            compile_error = Some(format!("t = {t_s:.4} s: the solve is {:?}", solution.status().kind()));
            return None;
        };
        let mut loads = scene.loads(&problem, &solution, 0, pose);
        loads.extend(springs.iter().map(|s| s.load(&pose0, pose)));
        if eta > 0.0 {
            loads.push(resistance(&spec.task, pose, eta));
        }
        Some(TimedStep { loads, eta, s_profile: start.s + d, s_ddot_profile: p.s_ddot })
    });
    let contact_tolerance_m = rollout_model.contact_tolerance_m;
    Ok(Some(report.map(|report| TimedRolloutDetails { report, contact_tolerance_m, compile_error })))
}
