//! The global metric of a case (docs/metric.md): the local `eta` at every
//! pose of the motion (`pose_loop.rs`: compile, solve, in order) and `eta*`,
//! their minimum, with the first pose that is not optimal and the zero
//! crossings (`eta_star.rs`); the results' types in `result.rs`.

mod eta_star;
mod pose_loop;
mod result;

pub use eta_star::{global_result, zero_crossings, Crossing, ZeroCrossing};
pub use pose_loop::{evaluate_case, evaluate_case_in, evaluate_cases};
pub use result::{CaseResult, GlobalResult, PoseResult};
