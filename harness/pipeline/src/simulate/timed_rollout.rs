//! The rollout of a timed case (SPEC section 12): the object starts at rest
//! at the first pose; at every step the problem is compiled at the
//! simulated pose with the profile's `t`, `s'` and `s''` (the inertial
//! wrench of the profile there) and solved; the fingers apply the optimal
//! wrenches and a resistance takes back the surplus `eta > 0` along the
//! task, so the object must track the profile while `eta > 0` and fall
//! behind where `eta < 0` ([`grasp_sim::timed_rollout`]). A joint's spring
//! is applied as a load from the simulated angle at every step instead of
//! rapier's implicit motor spring, whose `k dt` damping the metric does not
//! have (it slows a moving hinge by `k dt s'`).

use grasp_metric::{JointMotion, MetricSettings, MetricSolver};
use grasp_scene::timing::{unit_twist_world, Boundary, PoseTiming};
use grasp_scene::{compile_pose, Case, CaseResult, MotionPose, SceneModel};
use grasp_sim::{
    timed_rollout, FingerLoad, SpatialTwist, Support, TaskScrew, TimedRolloutReport, TimedRolloutSettings,
    TimedRolloutSpec, TimedStep, VerdictKind,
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
        let xi_b = unit_world.transformed(&pose.inverse());
        let scaled = |k: f64| grasp_metric::Twist::new(xi_b.linear * k, xi_b.angular * k);
        let mp = MotionPose {
            index: 0,
            s: start.s + spec.task.displacement(&pose0, pose),
            segment: 0,
            world_from_body: *pose,
            timing: Some(PoseTiming {
                t_s: p.t_s,
                s_dot: p.s_dot,
                s_ddot: p.s_ddot,
                twist_body: scaled(p.s_dot),
                accel_body: scaled(p.s_ddot),
            }),
        };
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
