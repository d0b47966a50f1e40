//! The summary table `harness run` prints: case, global eta, where, status,
//! zero crossing, simulation verdict.

use grasp_scene::CaseResult;

use crate::sim_hook::CaseVerdict;

/// One row per case; `where` is the pose index and motion coordinate of the
/// minimum, or of the first infeasible pose; `sim` is the case's simulation status.
pub fn print_summary(scenario: &str, results: &[CaseResult], verdicts: &[CaseVerdict], s_in_degrees: bool) {
    let unit = |s: f64| if s_in_degrees { format!("{:.1} deg", s.to_degrees()) } else { format!("{s:.4} m") };
    println!("{scenario}");
    println!("  {:<28} {:>12} {:>20} {:<14} {:<12} sim", "case", "global eta", "where", "status", "eta = 0 at");
    for (r, v) in results.iter().zip(verdicts) {
        let (eta, at) = match (r.global.eta, r.global.argmin, r.global.first_infeasible) {
            (Some(e), Some(k), _) => (format!("{e:.4}"), format!("pose {k} ({})", unit(r.poses[k].s))),
            (_, _, Some(k)) => ("-".to_string(), format!("pose {k} ({})", unit(r.poses[k].s))),
            _ => ("-".to_string(), "-".to_string()),
        };
        let cross = r.global.zero_crossing_s.map_or("-".to_string(), unit);
        println!("  {:<28} {:>12} {:>20} {:<14} {:<12} {}", r.id, eta, at, r.global.status, cross, v.status);
    }
}
