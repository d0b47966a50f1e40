//! The global metric `eta*` of a case from its poses' results (docs/metric.md): the minimum over the poses and where it is, the first infeasible pose
//! (which makes the whole motion infeasible), and where `eta` crosses zero.

use grasp_metric::{MetricStatus, StatusKind};

use super::result::{GlobalResult, PoseResult};

/// Which way `eta` crosses zero along the motion.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Crossing {
    /// From `> 0` to `<= 0` (the grasp stops holding the task), or `<= 0` at the start.
    Down,
    /// From `<= 0` to `> 0` (it holds again).
    Up,
}

/// A zero crossing of `eta`: where (the motion coordinate, interpolated
/// linearly between the two poses around it) and which way.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ZeroCrossing {
    /// Motion coordinate, rad or m.
    pub s: f64,
    /// Which way.
    pub direction: Crossing,
}

/// Every zero crossing of `eta` along the motion, in order. A motion that
/// starts at `eta <= 0` starts with a `Down` at its first pose; a pose
/// without `eta` (not optimal) breaks the curve: no crossing over it. The
/// first `Down` is [`GlobalResult::zero_crossing_s`].
#[must_use]
pub fn zero_crossings(poses: &[PoseResult]) -> Vec<ZeroCrossing> {
    let mut out = Vec::new();
    if let Some(p) = poses.first().filter(|p| p.solution.eta().is_some_and(|e| e <= 0.0)) {
        out.push(ZeroCrossing { s: p.s, direction: Crossing::Down });
    }
    for w in poses.windows(2) {
        if let (Some(a), Some(b)) = (w[0].solution.eta(), w[1].solution.eta()) {
            let s = w[0].s + (w[1].s - w[0].s) * a / (a - b);
            if a > 0.0 && b <= 0.0 {
                out.push(ZeroCrossing { s, direction: Crossing::Down });
            } else if a <= 0.0 && b > 0.0 {
                out.push(ZeroCrossing { s, direction: Crossing::Up });
            }
        }
    }
    out
}

/// The global metric of a list of pose results.
#[must_use]
pub fn global_result(poses: &[PoseResult]) -> GlobalResult {
    let first_bad = |pred: &dyn Fn(&MetricStatus) -> bool| poses.iter().find(|p| pred(p.solution.status()));
    let zero_crossing_s = zero_crossings(poses).into_iter().find(|c| c.direction == Crossing::Down).map(|c| c.s);
    let not_optimal =
        first_bad(&|s| *s == MetricStatus::Infeasible).or_else(|| first_bad(&|s| *s != MetricStatus::Optimal));
    if let Some(p) = not_optimal {
        return GlobalResult {
            eta: None,
            status: p.solution.status().kind(),
            argmin: None,
            first_not_optimal: Some(p.index),
            first_not_optimal_s: Some(p.s),
            zero_crossing_s,
            quasi_static_eta: None,
            quasi_static_argmin: None,
        };
    }
    let best = poses
        .iter()
        .filter_map(|p| p.solution.eta().map(|e| (p.index, e)))
        .min_by(|a, b| a.1.partial_cmp(&b.1).unwrap_or(std::cmp::Ordering::Equal));
    GlobalResult {
        eta: best.map(|b| b.1),
        status: StatusKind::Optimal,
        argmin: best.map(|b| b.0),
        first_not_optimal: None,
        first_not_optimal_s: None,
        zero_crossing_s,
        quasi_static_eta: None,
        quasi_static_argmin: None,
    }
}
