//! The summary table `harness run` prints: case, global eta, where, status,
//! zero crossing, simulation verdict.

use grasp_pipeline::ScenarioEvaluation;

/// One row per case; `where` is the pose index and motion coordinate of the
/// minimum, or of the pose that makes the motion not optimal; `sim` is the
/// case's simulation status.
pub fn print_summary(evaluation: &ScenarioEvaluation<'_>, s_in_degrees: bool) {
    let unit = |s: f64| if s_in_degrees { format!("{:.1} deg", s.to_degrees()) } else { format!("{s:.4} m") };
    println!("{}", evaluation.scenario.name);
    println!("  {:<28} {:>12} {:>20} {:<14} {:<12} sim", "case", "global eta", "where", "status", "eta = 0 at");
    for (r, sim) in evaluation.results.iter().zip(&evaluation.simulations) {
        let at = |k: usize| r.poses.get(k).map_or("-".to_string(), |p| format!("pose {k} ({})", unit(p.s)));
        let (eta, place) = match (r.global.eta, r.global.argmin, r.global.first_not_optimal) {
            (Some(e), Some(k), _) => (format!("{e:.4}"), at(k)),
            (_, _, Some(k)) => ("-".to_string(), at(k)),
            _ => ("-".to_string(), "-".to_string()),
        };
        let cross = r.global.zero_crossing_s.map_or("-".to_string(), unit);
        println!(
            "  {:<28} {:>12} {:>20} {:<14} {:<12} {}",
            r.id, eta, place, r.global.status, cross, sim.report.status
        );
    }
}
