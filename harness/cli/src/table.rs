//! The summary table `harness run` prints: case, global eta, where, status,
//! zero crossings, simulation verdict.

use grasp_io::outln;
use grasp_metric::ModeKind;
use grasp_pipeline::{ScenarioEvaluation, SimulationDetails, SimulationReport};
use grasp_scene::{zero_crossings, Crossing, PoseResult};

/// The "eta = 0 at" column: every crossing, `down 15.3 deg, up 40.1 deg`, or `-`.
fn crossings_text(poses: &[PoseResult], unit: &dyn Fn(f64) -> String) -> String {
    let c = zero_crossings(poses);
    if c.is_empty() {
        return "-".into();
    }
    c.iter()
        .map(|c| format!("{} {}", if c.direction == Crossing::Down { "down" } else { "up" }, unit(c.s)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// With contact modes from the motion, the line under a case's row: how many
/// poses have a sliding, a separating or a blocked environment contact, and
/// where the blocked ones are; `None` when every contact sticks.
fn modes_text(poses: &[PoseResult], unit: &dyn Fn(f64) -> String) -> Option<String> {
    let with = |kind: ModeKind| -> Vec<&PoseResult> {
        poses.iter().filter(|p| p.solution.modes.iter().any(|m| m.mode == kind)).collect()
    };
    let (sliding, separating, blocked) = (with(ModeKind::Sliding), with(ModeKind::Separating), with(ModeKind::Blocked));
    if sliding.is_empty() && separating.is_empty() && blocked.is_empty() {
        return None;
    }
    let n = |v: &[&PoseResult]| format!("{} pose{}", v.len(), if v.len() == 1 { "" } else { "s" });
    let mut parts = vec![format!("sliding at {}", n(&sliding)), format!("separating at {}", n(&separating))];
    if !blocked.is_empty() {
        let at: Vec<String> = blocked.iter().take(4).map(|p| format!("pose {} ({})", p.index, unit(p.s))).collect();
        let more = if blocked.len() > 4 { ", ..." } else { "" };
        parts.push(format!("blocked at {}: {}{more}", n(&blocked), at.join(", ")));
    }
    Some(format!("contact modes: {}", parts.join("; ")))
}

/// The `sim` column: the case's status and, where poses were simulated, how
/// many passed, disagreed with the model and failed (`passed 91/0/0`).
fn sim_text(report: &SimulationReport) -> String {
    match &report.details {
        SimulationDetails::Checked(d) if d.counts.validated > 0 => {
            let c = d.counts;
            format!("{} {}/{}/{}", report.status, c.pass, c.model_disagrees, c.fail)
        }
        _ => report.status.to_string(),
    }
}

/// One row per case; `where` is the pose index and motion coordinate of the
/// minimum, or of the pose that makes the motion not optimal; `eta = 0 at`
/// lists every zero crossing, down and up; `sim` is the case's simulation
/// status. A case whose simulation is not `passed` gets a line naming the
/// check that decides it and why; with contact modes from the motion a line
/// counts the poses with sliding, separating and blocked contacts.
pub fn print_summary(evaluation: &ScenarioEvaluation<'_>, s_in_degrees: bool) -> anyhow::Result<()> {
    let unit = |s: f64| if s_in_degrees { format!("{:.1} deg", s.to_degrees()) } else { format!("{s:.4} m") };
    outln!("{}", evaluation.scenario.name)?;
    outln!(
        "  {:<28} {:>12} {:>20} {:<14} {:<12} sim (pass/model_disagrees/fail)",
        "case",
        "global eta",
        "where",
        "status",
        "eta = 0 at"
    )?;
    for (r, sim) in evaluation.results.iter().zip(&evaluation.simulations) {
        let at = |k: usize| r.poses.get(k).map_or("-".to_string(), |p| format!("pose {k} ({})", unit(p.s)));
        let (eta, place) = match (r.global.eta, r.global.argmin, r.global.first_not_optimal) {
            (Some(e), Some(k), _) => (format!("{e:.4}"), at(k)),
            (_, _, Some(k)) => ("-".to_string(), at(k)),
            _ => ("-".to_string(), "-".to_string()),
        };
        let cross = crossings_text(&r.poses, &unit);
        outln!(
            "  {:<28} {:>12} {:>20} {:<14} {:<12} {}",
            r.id,
            eta,
            place,
            r.global.status,
            cross,
            sim_text(&sim.report)
        )?;
        if let Some(why) = sim.report.deciding_non_pass() {
            outln!("    simulation: {why}")?;
        }
        if let Some(modes) = modes_text(&r.poses, &unit) {
            outln!("    {modes}")?;
        }
        if let Some(timing) = timing_text(&r.global) {
            outln!("    {timing}")?;
        }
    }
    Ok(())
}

/// For a timed case (docs/timed-motions.md): whether the timing or the geometry
/// decides `eta*`, against the quasi-static `eta*` of the same poses.
fn timing_text(global: &grasp_scene::GlobalResult) -> Option<String> {
    let (timed, quasi) = (global.eta?, global.quasi_static_eta?);
    Some(if global.timing_decides() {
        format!("timing decides eta*: {timed:.4} timed vs {quasi:.4} quasi-static")
    } else {
        format!("geometry decides eta*: {timed:.4} timed, {quasi:.4} quasi-static")
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_metric::{parse_problem, NoOptimum, ProblemFormat, Solution};

    /// Poses at s = 0, 1, 2, ... with these etas (`None`: infeasible).
    fn curve(etas: &[Option<f64>]) -> Vec<PoseResult> {
        let problem =
            parse_problem("[task]\ndirection = [0.0, 0.0, 1.0]\npitch = \"inf\"\n", "t.toml", ProblemFormat::Toml)
                .unwrap();
        etas.iter()
            .enumerate()
            .map(|(index, e)| PoseResult {
                index,
                s: index as f64,
                problem: problem.clone(),
                solution: match e {
                    Some(e) => Solution::optimal(*e, vec![], vec![], vec![], 0, 0.0),
                    None => Solution::not_optimal(NoOptimum::Infeasible, 0, 0.0),
                },
                contact_motion: Vec::new(),
                chains: Vec::new(),
                timing: None,
                gradients: None,
            })
            .collect()
    }

    fn text(etas: &[Option<f64>]) -> String {
        crossings_text(&curve(etas), &|s| format!("{s:.2}"))
    }

    #[test]
    fn a_curve_rising_through_zero_lists_its_crossing() {
        // the column used to show one value: the first pose with eta <= 0 or the first fall, never a rise
        assert_eq!(text(&[Some(-1.0), Some(-0.5), Some(1.5)]), "down 0.00, up 1.25");
        assert_eq!(text(&[Some(0.0), Some(3.0)]), "down 0.00, up 0.00");
    }

    #[test]
    fn every_crossing_is_listed_in_both_directions() {
        assert_eq!(
            text(&[Some(1.0), Some(-1.0), Some(-2.0), Some(2.0), Some(1.0), Some(-3.0)]),
            "down 0.50, up 2.50, down 4.25"
        );
        assert_eq!(text(&[Some(2.0), Some(1.0), Some(0.5)]), "-");
        assert_eq!(text(&[Some(-2.0), Some(-1.0)]), "down 0.00");
        // the first crossing is global.zero_crossing_s
        let poses = curve(&[Some(1.0), Some(-1.0), Some(2.0)]);
        let first = grasp_scene::global_result(&poses).zero_crossing_s.unwrap();
        assert_eq!(zero_crossings(&poses)[0], grasp_scene::ZeroCrossing { s: first, direction: Crossing::Down });
        // an infeasible pose breaks the curve: no crossing over it
        assert_eq!(text(&[Some(1.0), None, Some(-1.0), Some(1.0)]), "up 2.50");
    }
}
