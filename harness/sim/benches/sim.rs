//! One pose's validation (door handle, pivot), median time with criterion.
use criterion::{criterion_group, criterion_main, Criterion};
fn main_placeholder(_c: &mut Criterion) {}
criterion_group!(benches, main_placeholder);
criterion_main!(benches);
