//! The harness's own solver timed on problem files, for the peer benchmark
//! (`scripts/bench_peer.sh`, docs/performance.md#a-code-generated-peer).
//! `problem_timing LIST REPEATS`: LIST holds one problem file path a line;
//! each problem is solved REPEATS times with one reused `MetricSolver` (the
//! default settings, as `harness run` solves a case's poses), and one line is
//! printed per problem: `path<TAB>status<TAB>eta<TAB>iterations<TAB>solver<TAB>median_us`.

use std::time::Instant;

use grasp_metric::prelude::*;
use grasp_metric::read_problem;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let mut args = std::env::args().skip(1);
    let (Some(list), Some(repeats)) = (args.next(), args.next().and_then(|r| r.parse::<usize>().ok())) else {
        eprintln!("usage: problem_timing LIST REPEATS (LIST: one problem file a line; REPEATS >= 1)");
        std::process::exit(2);
    };
    let text = std::fs::read_to_string(&list).unwrap_or_else(|e| {
        eprintln!("{list}: {e}");
        std::process::exit(2)
    });
    let mut solver = MetricSolver::new(MetricSettings::default()).expect("default settings are valid");
    for path in text.lines().filter(|l| !l.trim().is_empty()) {
        let problem = read_problem(std::path::Path::new(path)).unwrap_or_else(|e| {
            eprintln!("{e}");
            std::process::exit(2)
        });
        let mut times_us = Vec::with_capacity(repeats.max(1));
        let mut last = None;
        for _ in 0..repeats.max(1) {
            let t = Instant::now();
            let solution = solver.solve(std::hint::black_box(&problem)).expect("a valid problem solves");
            times_us.push(t.elapsed().as_secs_f64() * 1e6);
            last = Some(solution);
        }
        let s = last.expect("at least one solve");
        let eta = s.eta().map_or("null".to_string(), |e| format!("{e:.17e}"));
        println!(
            "{path}\t{}\t{eta}\t{}\t{}\t{:.3}",
            s.status().as_str(),
            s.iterations,
            s.solver.name(),
            median(&mut times_us)
        );
    }
}
