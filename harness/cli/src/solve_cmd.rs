//! `harness solve FILE [--json]`.

use std::path::Path;

use grasp_metric::{read_problem, GraspProblem, MetricSettings, MetricStatus, ModeKind, Solution};

use grasp_io::outln;

use crate::exit;

/// Solves one problem file and prints the solution. Exit 0 whatever the
/// status; a bad file is bad input (exit 2).
pub fn run(file: &Path, as_json: bool) -> anyhow::Result<u8> {
    let problem = read_problem(file)?;
    let solution = grasp_metric::solve(&problem, &MetricSettings::default())?;
    if as_json {
        // The JSON object of docs/problem-format.md: the solution's own serialisation
        // (status with `supports`, `solver_status` or `contacts` where they
        // apply, eta, wrenches, joint torques, every environment contact's
        // mode, solver, iterations, solve_us).
        outln!("{}", serde_json::to_string_pretty(&solution)?)?;
    } else {
        print_human(&problem, &solution)?;
    }
    Ok(exit::OK)
}

fn print_human(problem: &GraspProblem, s: &Solution) -> anyhow::Result<()> {
    match (&s.status(), s.eta()) {
        (MetricStatus::Optimal, Some(eta)) => {
            let unit = if problem.task.pitch.finite().is_some() { "N" } else { "N·m" };
            outln!("status: optimal   eta = {eta:.6} {unit}")?;
        }
        (MetricStatus::Infeasible, _) => {
            outln!("status: infeasible (no admissible contact forces balance the external wrench)")?
        }
        (MetricStatus::Unbounded { supports }, _) => outln!(
            "status: unbounded: {} can produce an unlimited wrench along the task screw (check their free components)",
            supports.join(", ")
        )?,
        (MetricStatus::SolverFailure { solver_status }, _) => {
            outln!("status: solver_failure (clarabel: {solver_status})")?
        }
        (MetricStatus::Blocked { contacts }, _) => outln!(
            "status: blocked: the task motion drives the object into {} (the motion cannot happen, whatever the forces)",
            contacts.join(", ")
        )?,
        (MetricStatus::Unreachable { finger, residual_m }, _) => {
            outln!("status: unreachable (the manipulator of {finger} stays {residual_m:.3e} m from its contact)")?
        }
        (MetricStatus::Optimal, None) => outln!("status: optimal")?,
    }
    outln!("solver: {}   iterations: {}   solve time: {:.1} us", s.solver.name(), s.iterations, s.solve_us)?;
    if s.modes.iter().any(|m| m.mode != ModeKind::Sticking) {
        let modes: Vec<String> = s.modes.iter().map(|m| format!("{} {}", m.name, m.mode)).collect();
        outln!("environment modes: {}", modes.join(", "))?;
    }
    if !s.is_optimal() {
        return Ok(());
    }
    outln!()?;
    outln!("{:<14} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}", "contact", "f_t", "f_o", "f_n", "m_t", "m_o", "m_n")?;
    outln!("{:<14} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}", "(own frame)", "N", "N", "N", "N·m", "N·m", "N·m")?;
    for (section, list) in [("finger", &s.fingers), ("env", &s.environment)] {
        for c in list {
            let w = c.wrench_contact;
            outln!(
                "{:<14} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>10.4}",
                format!("{section}:{}", c.name),
                w[0],
                w[1],
                w[2],
                w[3],
                w[4],
                w[5]
            )?;
        }
    }
    for jt in &s.joint_torques {
        let t: Vec<String> = jt.torque_nm.iter().map(|v| format!("{v:.4}")).collect();
        outln!("joint torques of the manipulator on {}: [{}] N·m", jt.finger, t.join(", "))?;
    }
    Ok(())
}
