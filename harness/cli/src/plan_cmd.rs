//! `harness plan SCENARIO [--candidates FILE] [--variant PARAMS] [--top K] [--json] [--out DIR] [--no-sim] [--no-log] [--refine [--refine-method gradient|compass]]`
//! (docs/plan.md): candidate placements from a file or from the scenario's
//! `[plan]` table, each evaluated over the whole motion for every task by
//! grasp-plan, ranked by `eta*`; the outputs are grasp-output's
//! ([`grasp_output::plan`]), the table printed here.

use grasp_io::{errln, outln};
use grasp_metric::MetricSettings;
use grasp_output::plan::{variant_label, write_plan, PlanOutcome, PlanOutputOptions};
use grasp_plan::Planner;
use grasp_scene::Scenario;

use crate::args::{PlanArgs, RefineArg};
use crate::{bad, exit};

fn choose_variant(s: &Scenario, asked: Option<&str>) -> anyhow::Result<usize> {
    let labels: Vec<String> = (0..s.variants.len()).map(|v| variant_label(s, v)).collect();
    match asked {
        None if s.variants.len() == 1 => Ok(0),
        None => Err(bad(format!(
            "{}: the scenario sweeps parameters ({} variants); plan places the fingers of one: give --variant, one of {:?}",
            s.path.display(),
            labels.len(),
            labels
        ))),
        Some(a) => labels
            .iter()
            .position(|l| l == a)
            .ok_or_else(|| bad(format!("--variant {a:?}: the scenario's variants are {labels:?}"))),
    }
}

/// `harness plan`.
pub fn run(args: &PlanArgs) -> anyhow::Result<u8> {
    let scenario = Scenario::load(&args.scenario)?;
    if args.top == 0 {
        return Err(bad("--top: give at least 1"));
    }
    let variant = choose_variant(&scenario, args.variant.as_deref())?;
    let planner = Planner::new(&scenario, variant, MetricSettings::default());
    let model = planner.model();
    let candidates = match &args.candidates {
        Some(file) => grasp_plan::read_candidates(file, model)?,
        None => match grasp_plan::sample_candidates(&scenario, variant)? {
            Some(s) => {
                errln!(
                    "{} candidates sampled from [plan] (seed {}); {} pairs outside the aperture range dropped",
                    s.candidates.len(),
                    model.plan.as_ref().map_or(0, |p| p.seed),
                    s.outside_aperture
                )?;
                s.candidates
            }
            None => {
                return Err(bad(format!(
                    "{}: no [plan] table to sample candidates from: add one (docs/plan.md) or give --candidates FILE",
                    scenario.path.display()
                )))
            }
        },
    };
    let options = PlanOutputOptions {
        top: args.top,
        json: args.json,
        simulate: !args.skips.no_sim,
        log: !args.skips.no_log,
        refine: args.refine.then_some(match args.refine_method {
            RefineArg::Gradient => grasp_plan::RefineMethod::Gradient,
            RefineArg::Compass => grasp_plan::RefineMethod::Compass,
        }),
        sampled: args.candidates.is_none(),
    };
    if let Some(method) = options.refine {
        // before anything is written: a region the refinement cannot move in is bad input
        planner.check_refine(&grasp_plan::RefineSettings {
            method,
            in_plan_regions: options.sampled,
            ..Default::default()
        })?;
    }
    let mut stdout = std::io::BufWriter::new(grasp_io::stdio::stdout());
    let outcome = write_plan(&args.out.out, &scenario, variant, &planner, &candidates, &options, &mut stdout)?;
    // a BufWriter dropped unflushed would lose a full disk's error
    std::io::Write::flush(&mut stdout).map_err(|e| grasp_io::stdio::stream_error("standard output", &e))?;
    drop(stdout);
    errln!(
        "plan {}: {} candidates x {} poses x {} tasks = {} solves in {:.2} s ({:.0} solves/s)",
        scenario.name,
        candidates.len(),
        planner.pose_count(),
        outcome.tasks.len(),
        outcome.solves,
        outcome.wall_s,
        outcome.solves as f64 / outcome.wall_s.max(1e-9)
    )?;
    if let Some((placements, evaluations, wall_s)) = outcome.refined {
        errln!(
            "refine {}: {placements} placements, {evaluations} whole-motion evaluations in {wall_s:.2} s",
            scenario.name
        )?;
    }
    if !args.json {
        print_table(&outcome)?;
    }
    Ok(if outcome.check_failed { exit::CHECK_FAILED } else { exit::OK })
}

fn print_table(o: &PlanOutcome) -> anyhow::Result<()> {
    for (t, task) in o.tasks.iter().enumerate() {
        let counts: Vec<String> =
            o.ranking.counts[t].iter().filter(|(_, n)| **n > 0).map(|(k, n)| format!("{n} {k}")).collect();
        outln!("task {task}: {}; {} keep eta* > 0 over the whole motion", counts.join(", "), o.ranking.positive[t])?;
        outln!("  {:>4}  {:<12} {:>12}  {:>8}  fingers (contact in {{b}}, m)", "rank", "id", "eta*", "argmin")?;
        for (k, r) in o.ranking.best[t].iter().enumerate() {
            let fingers: Vec<String> = r
                .fingers
                .iter()
                .filter(|f| f.moved)
                .map(|f| format!("{} ({:.4}, {:.4}, {:.4})", f.name, f.contact_m.x, f.contact_m.y, f.contact_m.z))
                .collect();
            let argmin = r.argmin.map(|a| a.to_string()).unwrap_or_default();
            outln!("  {:>4}  {:<12} {:>12.6}  {:>8}  {}", k + 1, r.id, r.eta, argmin, fingers.join("  "))?;
        }
        let report = &o.reports[t];
        if let Some(refined) = report.get("refined").and_then(|v| v.as_array()) {
            for r in refined.iter().take(3) {
                let f = |k: &str| r[k].as_f64().unwrap_or(f64::NAN);
                outln!(
                    "  refined {:<12} eta* {:.6} -> {:.6} ({:+.6}) in {} evaluations, {} moves ({})",
                    r["from"].as_str().unwrap_or(""),
                    f("eta_sample"),
                    f("eta"),
                    f("gain"),
                    r["evaluations"],
                    r["moves"],
                    r["stopped"].as_str().unwrap_or("")
                )?;
            }
        }
        if let Some(file) = report.get("best_scenario").and_then(|v| v.as_str()) {
            let sim = report
                .get("simulation")
                .map_or("not run (--no-sim)".to_string(), |v| v.as_str().unwrap_or("unknown").to_string());
            outln!("  best placement: {file}, simulation check: {sim}")?;
        }
    }
    Ok(())
}
