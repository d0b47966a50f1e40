//! One pose's validation (50 ms at 1 kHz) for the door handle and the pivot,
//! and the door-handle rollout with the SOCP re-solved every step; medians
//! with criterion: `cargo bench -p grasp-sim`.

use criterion::{criterion_group, criterion_main, Criterion};
use grasp_metric::prelude::*;
use grasp_sim::*;

#[path = "../tests/common/mod.rs"]
mod common;

fn benches(c: &mut Criterion) {
    let settings = SimSettings::default();
    let (door, _) = common::door_check(0.05, 0.3);
    c.bench_function("validate_pose door handle", |b| b.iter(|| validate_pose(&door, &settings).unwrap()));
    let (pivot, _) = common::pivot_check(30_f64.to_radians(), 0.06);
    c.bench_function("validate_pose pivot", |b| b.iter(|| validate_pose(&pivot, &settings).unwrap()));
    let (slide, _) = common::slide_check(50_f64.to_radians(), 0.12, 1.0);
    c.bench_function("validate_pose slide", |b| b.iter(|| validate_pose(&slide, &settings).unwrap()));
    let spec = RolloutSpec {
        object: common::handle_object(0.0),
        supports: vec![common::hinge_support(0.0)],
        task: common::door_task(),
        s_start: 0.0,
        predicted_stop_s: Some(0.16 / common::K_T),
        expected: None,
    };
    let metric = MetricSettings::default();
    let mut group = c.benchmark_group("rollout");
    group.sample_size(10);
    group.bench_function("door handle x_c=0 (SOCP every step)", |b| {
        b.iter(|| {
            rollout(&spec, &RolloutSettings::default(), |_, theta| {
                let problem = common::door_problem(0.0, theta);
                let solution = solve(&problem, &metric).ok()?;
                Some(common::loads_of(&solution, &problem))
            })
            .unwrap()
        })
    });
    group.finish();
}

criterion_group!(sim, benches);
criterion_main!(sim);
