//! `harness solve FILE [--json] [--gradients]`.

use std::path::Path;

use grasp_metric::{
    read_problem, ContactGradient, Gradients, GraspProblem, MetricSettings, MetricSolver, MetricStatus, ModeKind,
    NoGradients, Solution,
};

use grasp_io::outln;

use crate::{bad, exit};

/// Solves one problem file and prints the solution. Exit 0 whatever the
/// status; a bad file is bad input (exit 2). With `gradients`, the
/// derivatives of `eta` too; a problem with no optimum then has nothing to
/// differentiate: bad input for the option (exit 2, nothing on stdout).
pub fn run(file: &Path, as_json: bool, gradients: bool) -> anyhow::Result<u8> {
    let problem = read_problem(file)?;
    let (solution, grads) = if gradients {
        let mut solver = MetricSolver::new(MetricSettings::default())?;
        let (solution, grads) = solver.solve_with_gradients(&problem)?;
        if let Err(why @ NoGradients::NotOptimal(_)) = &grads {
            return Err(bad(format!(
                "{}: --gradients: {why} (solve it without --gradients to see why)",
                file.display()
            )));
        }
        (solution, Some(grads))
    } else {
        (grasp_metric::solve(&problem, &MetricSettings::default())?, None)
    };
    if as_json {
        // The JSON object of docs/problem-format.md: the solution's own serialisation
        // (status with `supports`, `solver_status` or `contacts` where they
        // apply, eta, wrenches, joint torques, every environment contact's
        // mode, solver, iterations, solve_us); with --gradients, `gradients`
        // right after `eta` (docs/gradients.md; null at reduced accuracy).
        let mut value = serde_json::to_value(&solution)?;
        if let (Some(g), serde_json::Value::Object(map)) = (&grads, &mut value) {
            let g = g.as_ref().ok().map(serde_json::to_value).transpose()?.unwrap_or(serde_json::Value::Null);
            let at = map.keys().position(|k| k == "eta").map_or(map.len(), |i| i + 1);
            map.shift_insert(at, "gradients".to_string(), g);
        }
        outln!("{}", serde_json::to_string_pretty(&value)?)?;
    } else {
        print_human(&problem, &solution)?;
        match &grads {
            Some(Ok(g)) => print_gradients(g)?,
            Some(Err(why)) => outln!("\ngradients: none ({why})")?,
            None => {}
        }
    }
    Ok(exit::OK)
}

/// The gradients as a person reads them: one block per contact, the task's
/// and the external wrench's (docs/gradients.md); `-` where a degenerate
/// optimum leaves the derivative undetermined.
fn print_gradients(g: &Gradients) -> anyhow::Result<()> {
    // what prints as 0.000000 prints without a sign
    let fmt = |v: f64| format!("{:.6}", if v.abs() < 5e-7 { 0.0 } else { v });
    let list = |v: &[f64]| format!("[{}]", v.iter().map(|x| fmt(*x)).collect::<Vec<_>>().join(", "));
    let vec = |v: Option<[f64; 3]>| v.map_or("-".to_string(), |v| list(&v));
    let num = |v: Option<f64>| v.map_or("-".to_string(), fmt);
    outln!()?;
    match g.degenerate.is_degenerate() {
        false => outln!("gradients of eta (not degenerate; vectors in {{b}}):")?,
        true => outln!("gradients of eta (degenerate: {}; '-' is undetermined):", g.degenerate.reasons.join("; "))?,
    }
    let contact = |section: &str, c: &ContactGradient| -> anyhow::Result<()> {
        outln!("  {section}:{}", c.name)?;
        outln!("    d/d position {}   d/d normal {}   d/d tangent {}", vec(c.position), vec(c.normal), vec(c.tangent))?;
        let mut scalars = Vec::new();
        if let Some(mu) = c.mu {
            scalars.push(format!("d/d mu {}", num(mu)));
        }
        if let Some(e) = &c.e {
            let e = e.as_ref().map_or("-".to_string(), |e| list(e));
            scalars.push(format!("d/d e {e}"));
        }
        for (name, v) in [("sigma", c.sigma), ("fn_max", c.fn_max), ("fn_min", c.fn_min)] {
            if let Some(v) = v {
                scalars.push(format!("d/d {name} {}", num(v)));
            }
        }
        for (name, v) in &c.held {
            scalars.push(format!("d/d {name} {}", num(*v)));
        }
        if !scalars.is_empty() {
            outln!("    {}", scalars.join("   "))?;
        }
        Ok(())
    };
    for c in &g.fingers {
        contact("finger", c)?;
    }
    for c in &g.environment {
        contact("env", c)?;
    }
    let pitch = g.task.pitch.map(|p| format!("   d/d pitch {}", num(p))).unwrap_or_default();
    outln!("  task: d/d direction {}   d/d point {}{pitch}", vec(g.task.direction), vec(g.task.point))?;
    let ext = g.external_wrench.map_or("-".to_string(), |w| list(&w));
    outln!("  external wrench [f; tau]: {ext}")?;
    Ok(())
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
