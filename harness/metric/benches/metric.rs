//! Criterion benchmarks of the metric: one solve of each of the paper's three
//! problem kinds (fresh, with structure reuse, and with clarabel alone), and a
//! 1000-pose door handle sweep with and without structure reuse (and with
//! clarabel alone). Run with `cargo bench -p grasp-metric --bench metric`.

#[path = "../tests/common/mod.rs"]
mod common;

use std::hint::black_box;

use common::*;
use criterion::{criterion_group, criterion_main, Criterion};
use grasp_metric::prelude::*;

fn single_solves(c: &mut Criterion) {
    let kinds = [
        ("door_handle", door(0.05, 0.3)),
        ("cuboid_pivot", cuboid(f64::to_radians(50.0), 0.12, CuboidTask::Lift)),
        ("cuboid_slide", cuboid(f64::to_radians(50.0), 0.12, CuboidTask::MinusX)),
    ];
    let mut group = c.benchmark_group("single_solve");
    for (name, problem) in &kinds {
        group.bench_function(format!("{name}/fresh"), |b| {
            b.iter(|| solve(black_box(problem), &MetricSettings::default()).unwrap())
        });
        let mut solver = MetricSolver::new(MetricSettings::default()).unwrap();
        group.bench_function(format!("{name}/reused"), |b| b.iter(|| solver.solve(black_box(problem)).unwrap()));
        let clarabel = MetricSettings::default().with_dense_ipm(false);
        group.bench_function(format!("{name}/clarabel_fresh"), |b| {
            b.iter(|| solve(black_box(problem), &clarabel).unwrap())
        });
        let mut solver = MetricSolver::new(clarabel.clone()).unwrap();
        group.bench_function(format!("{name}/clarabel_reused"), |b| {
            b.iter(|| solver.solve(black_box(problem)).unwrap())
        });
    }
    group.finish();
}

fn door_sweep(c: &mut Criterion) {
    let poses: Vec<GraspProblem> = (0..1000).map(|k| door(0.05, f64::to_radians(60.0) * k as f64 / 999.0)).collect();
    let mut group = c.benchmark_group("door_sweep_1000");
    group.sample_size(20);
    group.bench_function("reused", |b| {
        b.iter(|| {
            let mut solver = MetricSolver::new(MetricSettings::default()).unwrap();
            poses.iter().map(|p| solver.solve(p).unwrap().eta().unwrap()).fold(f64::INFINITY, f64::min)
        })
    });
    group.bench_function("fresh", |b| {
        b.iter(|| {
            let mut solver = MetricSolver::without_reuse(MetricSettings::default()).unwrap();
            poses.iter().map(|p| solver.solve(p).unwrap().eta().unwrap()).fold(f64::INFINITY, f64::min)
        })
    });
    let clarabel = MetricSettings::default().with_dense_ipm(false);
    group.bench_function("clarabel_reused", |b| {
        b.iter(|| {
            let mut solver = MetricSolver::new(clarabel.clone()).unwrap();
            poses.iter().map(|p| solver.solve(p).unwrap().eta().unwrap()).fold(f64::INFINITY, f64::min)
        })
    });
    group.bench_function("clarabel_fresh", |b| {
        b.iter(|| {
            let mut solver = MetricSolver::without_reuse(clarabel.clone()).unwrap();
            poses.iter().map(|p| solver.solve(p).unwrap().eta().unwrap()).fold(f64::INFINITY, f64::min)
        })
    });
    group.finish();
}

criterion_group!(benches, single_solves, door_sweep);
criterion_main!(benches);
