//! Simulation check of the task-dependent grasp metric (docs/simulation.md), on
//! rapier (`rapier3d-f64`, glam-based; nalgebra at this crate's boundary).
//!
//! For one pose, [`validate_pose`] spawns the object as a dynamic body (mass
//! and the inertia of its shape), the environment supports as static
//! colliders and joints (springs as force-based joint motors), and applies
//! the optimal finger wrenches of the pose's solve at the contact points as
//! the object moves (the fingers do not collide). The verdict is the bracket
//! of docs/simulation.md: with a resisting wrench `-(1 - delta) eta` along the
//! task the object must move forward (at `delta eta / I_eff` where the
//! supports or the modelled contacts constrain the motion, the contacts in
//! the modes the metric used), with `-(1 + delta) eta` it must not; for
//! `eta <= 0` it must not move forward with nothing resisting. The run from
//! rest with the full `eta` (nothing resisting) is reported as `dynamic`
//! figures: it adds the inertial force `m a` the quasi-static metric never
//! had. Every run reports the environment's force per contact of the
//! problem, read from rapier's contact manifolds. [`rollout`] drives
//! the object along the task with forces recomputed at the simulated pose
//! and compares its stop with the predicted zero crossing of `eta`.
//!
//! Measure, then judge: each check first runs rapier and collects its
//! figures ([`measure_pose`] into a [`PoseMeasurement`], [`measure_rollout`]
//! into a [`RolloutMeasurement`]; nothing decided there), then decides the
//! verdict with a pure function of those figures, `eta` and the tolerances
//! ([`judge_pose`], [`judge_rollout`] in `judge.rs`, unit-tested without the
//! simulator). [`validate_pose`] and [`rollout`] do both.
//!
//! Files: `check.rs` (a pose's inputs), `validate.rs` (a pose's report, measure then judge, and the
//! rollout's), `measure.rs` (a pose's simulation and figures), `figures.rs` (the figures from a
//! run's totals), `judge.rs` (every verdict rule), `verdict.rs` (the verdict type), `rollout.rs` (a
//! rollout's inputs, loop and report), `timed_rollout.rs` (a timed motion's rollout along its
//! profile, docs/timed-motions.md), `world.rs` (the rapier world), `object.rs`, `support.rs`, `load.rs`,
//! `twist.rs` (the inputs' types), `trajectory.rs` (sampled states), `settings.rs`, `error.rs`,
//! `convert.rs` (nalgebra to glam and back). Only `world.rs`, `object.rs`, `support.rs` and
//! `convert.rs` see rapier's types.
//!
//! Everything here is in the WORLD frame at the pose, except finger loads,
//! which are fixed in the body frame `{b}` (`body_from_contact`, wrench in
//! the contact frame). Wrench `[f; tau]`, twist `[v; omega]`, SI units.
//!
//! ```
//! use grasp_sim::prelude::*;
//! use nalgebra::{Isometry3, Vector3};
//!
//! // A 1 kg ball hanging on nothing, pushed by 2 N along +x: eta = 2 N,
//! // no support constrains it, so only the direction is checked.
//! let ball = SimObject::new(SimShape::Sphere { radius_m: 0.05 }, 1.0, Isometry3::identity()).with_weight_neglected(true);
//! let push = FingerLoad::new("f", Isometry3::identity(), [2.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
//! let task = TaskScrew::force(Vector3::x(), Vector3::zeros()).unwrap();
//! let report = validate_pose(&PoseCheck::new(ball, vec![push], task, 2.0), &SimSettings::default()).unwrap();
//! assert_eq!(report.verdict.kind, VerdictKind::Pass);
//! assert!((report.dynamic.accel_measured - 2.0).abs() < 1e-9);
//! ```
//!
//! Naming: transforms are named by the frames they map (`world_from_body`),
//! quantities carry their unit (`_m`, `_n`, `_rad`, `_s`).
#![warn(missing_docs)]

mod check;
mod constraint;
mod convert;
mod error;
mod figures;
mod judge;
mod load;
mod measure;
mod object;
mod reasons;
mod rollout;
mod settings;
mod support;
mod timed_rollout;
mod trajectory;
mod twist;
mod validate;
mod verdict;
mod world;

pub use check::{PoseCheck, TimedStart};
pub use error::SimError;
pub use figures::{ContactForce, DynamicReaction, FreeAcceleration, ReactionBasis};
pub use judge::{
    judge_at_rest, judge_blocked, judge_bracket, judge_pose, judge_rollout, Bracket, BracketRun, Disagreement,
    PoseJudgement, SLIP_EVIDENCE,
};
pub use load::{resultant, FingerLoad};
pub use measure::{
    measure_pose, measure_resisted, measure_resisted_resolved, BlockingClosure, Constraint, PoseMeasurement, Resolve,
    ResolvedLoads, StickingReport, CONTACT_MATCH_M, TOUCHING_M,
};
pub use object::{MassModel, SimObject, SimShape};
pub use rollout::{
    measure_rollout, zero_crossing, RolloutEnd, RolloutMeasurement, RolloutReport, RolloutSample, RolloutSettings,
    RolloutSpec,
};
pub use settings::{SimSettings, Tolerances};
pub use support::{CombineRule, EnvironmentContact, ExpectedMode, Support};
pub use timed_rollout::{
    judge_timed_rollout, measure_timed_rollout, timed_rollout, FallsBehind, TimedRolloutMeasurement,
    TimedRolloutReport, TimedRolloutSample, TimedRolloutSettings, TimedRolloutSpec, TimedStep,
};
pub use trajectory::{AppliedLoad, ContactPoint, SimStep};
pub use twist::{SpatialTwist, TaskScrew};
pub use validate::{
    rollout, validate_blocked, validate_pose, validate_pose_resolved, BlockedReport, ContactReport, DynamicReport,
    HorizonShortened, PoseReport,
};
pub use verdict::{CaseSimStatus, Verdict, VerdictKind};

/// The types most users need.
pub mod prelude {
    pub use crate::{
        rollout, validate_pose, EnvironmentContact, FingerLoad, PoseCheck, RolloutSettings, RolloutSpec, SimObject,
        SimSettings, SimShape, Support, TaskScrew, VerdictKind,
    };
}
