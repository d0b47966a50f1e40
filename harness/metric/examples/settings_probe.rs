//! Times single solves of the paper's problem kinds under several clarabel
//! settings (a quick look; the criterion benchmarks are the reference):
//! `cargo run --release -p grasp-metric --example settings_probe`.

#[path = "../tests/common/mod.rs"]
mod common;

use std::time::Instant;

use common::*;
use grasp_metric::prelude::*;

fn main() {
    // `settings_probe KIND N`: only N reused solves of one kind (for perf stat).
    let args: Vec<String> = std::env::args().collect();
    if args.len() == 3 {
        let p = match args[1].as_str() {
            "door" => door(0.05, 0.3),
            "pivot" => cuboid(f64::to_radians(50.0), 0.12, CuboidTask::Lift),
            _ => cuboid(f64::to_radians(50.0), 0.12, CuboidTask::MinusX),
        };
        let n: usize = args[2].parse().unwrap();
        let mut solver = MetricSolver::new(MetricSettings::default()).unwrap();
        let t = Instant::now();
        for _ in 0..n {
            std::hint::black_box(solver.solve(&p).unwrap());
        }
        println!("{:.1} us per reused solve", t.elapsed().as_secs_f64() * 1e6 / n as f64);
        return;
    }
    let kinds = [
        ("door", door(0.05, 0.3)),
        ("pivot", cuboid(f64::to_radians(50.0), 0.12, CuboidTask::Lift)),
        ("slide", cuboid(f64::to_radians(50.0), 0.12, CuboidTask::MinusX)),
    ];
    let variants: Vec<(&str, MetricSettings)> = vec![
        ("default", MetricSettings::default()),
        ("clarabel", MetricSettings::default().with_dense_ipm(false)),
        ("refine 3", MetricSettings { refinement_steps: 3, ..Default::default() }),
        ("refine 1", MetricSettings { refinement_steps: 1, ..Default::default() }),
        ("no refine", MetricSettings { refinement_steps: 0, ..Default::default() }),
        ("no equil", MetricSettings { equilibrate: false, ..Default::default() }),
        ("tol 1e-7", MetricSettings { tolerance: 1e-7, ..Default::default() }),
        ("tol 1e-6", MetricSettings { tolerance: 1e-6, ..Default::default() }),
    ];
    for (name, p) in &kinds {
        let reference = solve(p, &MetricSettings::default()).unwrap().eta().unwrap();
        for (label, s) in &variants {
            let n = 3000;
            let mut solver = MetricSolver::new(s.clone()).unwrap();
            let mut eta = 0.0;
            let mut it = 0;
            let t = Instant::now();
            for _ in 0..n {
                let sol = solver.solve(p).unwrap();
                eta = sol.eta().unwrap();
                it = sol.iterations;
            }
            let reused = t.elapsed().as_secs_f64() * 1e6 / n as f64;
            let t = Instant::now();
            for _ in 0..n {
                let _ = solve(p, s).unwrap();
            }
            let fresh = t.elapsed().as_secs_f64() * 1e6 / n as f64;
            println!(
                "{name:6} {label:10} fresh {fresh:6.1} us  reused {reused:6.1} us  it {it:2}  |eta - ref| {:.1e}",
                (eta - reference).abs()
            );
        }
    }
}
