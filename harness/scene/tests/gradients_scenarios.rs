//! Gradients of `eta` on the shipped scenarios' problems (every scenario in
//! `scenarios/`, each case's first, middle, last and argmin pose compiled as
//! `harness run` compiles them) against two finite-difference estimates of
//! the solver: Ridders' extrapolation of plain solves at a tolerance of
//! 1e-12 from a step of 1e-3, and central differences of refined optima at
//! a step of 1e-5, Richardson-extrapolated (`grasp_metric::finite_differences`).
//! Acceptance: 1e-4 relative or 1e-6 absolute, against each estimate whose
//! own error is within that.

mod common;

use common::scenario_path;
use grasp_metric::{finite_differences, FdSolve, FiniteDifference, GraspProblem, MetricSettings, MetricSolver};
use grasp_scene::{evaluate_cases, Scenario};

const REL: f64 = 1e-4;
const ABS: f64 = 1e-6;

/// Compares every derivative with both estimates: each estimate whose own
/// error is within the tolerance must agree; returns 1 when neither
/// resolves it.
fn compare(label: &str, plain: &FiniteDifference, refined: &FiniteDifference, failures: &mut Vec<String>) -> usize {
    let mut resolved = false;
    for f in [plain, refined] {
        let Some(e) = f.estimate else {
            failures.push(format!("{label}: {}: a moved problem has no optimum", f.parameter));
            continue;
        };
        let tolerance = ABS.max(REL * e.abs());
        if f.uncertainty > tolerance {
            continue;
        }
        resolved = true;
        if (f.reported - e).abs() > tolerance {
            failures.push(format!(
                "{label}: {} reported {:e}, estimate {e:e} (step {:e})",
                f.parameter, f.reported, f.step
            ));
        }
    }
    usize::from(!resolved)
}

#[test]
fn every_shipped_scenario_agrees_with_finite_differences() {
    let mut names: Vec<_> = std::fs::read_dir(scenario_path(""))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    names.sort();
    let (mut failures, mut checked, mut derivatives, mut unresolved, mut degenerate) = (Vec::new(), 0, 0, 0, 0);
    let tight = MetricSettings::default().with_tolerance(1e-12);
    for path in &names {
        let scenario = Scenario::load(path).unwrap_or_else(|e| panic!("{e}"));
        let results = evaluate_cases(&scenario, &MetricSettings::default()).unwrap();
        for r in &results {
            let n = r.poses.len();
            let mut picks = vec![0, n / 2, n - 1];
            picks.extend(r.global.argmin);
            picks.sort_unstable();
            picks.dedup();
            for k in picks {
                let problem: &GraspProblem = &r.poses[k].problem;
                let mut solver = MetricSolver::new(MetricSettings::default()).unwrap();
                let (solution, g) = solver.solve_with_gradients(problem).unwrap();
                let Ok(g) = g else {
                    assert!(
                        !solution.is_optimal(),
                        "{}: {} pose {k}: an optimum without gradients",
                        path.display(),
                        r.id
                    );
                    continue;
                };
                let label = format!("{} {} pose {k}", path.file_name().unwrap().to_string_lossy(), r.id);
                degenerate += usize::from(g.degenerate.is_degenerate());
                let plain = finite_differences(problem, &g, &tight, 1e-3, FdSolve::Plain).unwrap();
                let refined =
                    finite_differences(problem, &g, &MetricSettings::default(), 1e-5, FdSolve::Refined).unwrap();
                for (p, r) in plain.iter().zip(&refined) {
                    unresolved += compare(&label, p, r, &mut failures);
                }
                derivatives += plain.len();
                checked += 1;
            }
        }
    }
    eprintln!("{} scenarios, {checked} poses ({degenerate} degenerate), {derivatives} derivatives, {unresolved} derivatives neither estimate resolves", names.len());
    assert!(failures.is_empty(), "{} disagreements:\n{}", failures.len(), failures.join("\n"));
    assert!(names.len() >= 15 && checked >= 40, "{checked} poses of {} scenarios", names.len());
    assert!(unresolved * 100 <= derivatives, "{unresolved} of {derivatives}");
}
