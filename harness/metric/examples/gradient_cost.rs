//! What the gradients of `eta` cost on top of the solve, in one run: the
//! paper's problems (docs/paper-tasks.md) solved with a reused solver, plain
//! and with gradients interleaved (so that the machine's load drifts into
//! both alike), medians of N of each. Prints one Markdown row per problem
//! and the ratio `(with gradients - solve) / solve`; the goal is at most 30%.
//! `bash scripts/bench_gradients.sh` (or `cargo run --release -p
//! grasp-metric --example gradient_cost [N]`).

#[path = "../tests/common/mod.rs"]
mod common;

use std::time::Instant;

use common::*;
use grasp_metric::prelude::*;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let n: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(4000);
    let problems = [
        ("door handle, x_c = 0.05, 17 deg", door(0.05, 0.3)),
        ("door handle, x_c = 0, 17 deg", door(0.0, 0.3)),
        ("cuboid pivot, 30 deg", cuboid(f64::to_radians(30.0), 0.1, CuboidTask::Lift)),
        ("cuboid slide, 10 deg, modes", with_task_modes(&cuboid(f64::to_radians(10.0), 0.1, CuboidTask::PlusX))),
    ];
    println!("| problem | solve | solve with gradients | gradients part | added |");
    println!("| --- | ---: | ---: | ---: | ---: |");
    let (mut all_solve, mut all_with) = (0.0, 0.0);
    for (label, p) in &problems {
        let mut solver = MetricSolver::new(MetricSettings::default()).unwrap();
        let (mut plain, mut with, mut part) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..n {
            let t = Instant::now();
            std::hint::black_box(solver.solve(p).unwrap());
            plain.push(t.elapsed().as_secs_f64() * 1e6);
            let t = Instant::now();
            let (_, g) = solver.solve_with_gradients(p).unwrap();
            with.push(t.elapsed().as_secs_f64() * 1e6);
            part.push(g.expect("an optimum").gradients_us);
        }
        let (a, b, c) = (median(&mut plain), median(&mut with), median(&mut part));
        all_solve += a;
        all_with += b;
        println!("| {label} | {a:.1} us | {b:.1} us | {c:.1} us | {:.0}% |", 100.0 * (b - a) / a);
    }
    println!();
    println!(
        "added on top of the solve, all problems: {:.0}% (goal: at most 30%)",
        100.0 * (all_with - all_solve) / all_solve
    );
}
