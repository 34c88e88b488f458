//! georay's criterion benches: one binary sharing one GPU device, one module per area.
#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests and benches fail loudly on broken fixtures")]

mod backproject;
mod objects_associate;
mod plots_stats;
mod project_points;
mod register;
mod render;

use criterion::{criterion_group, criterion_main};

criterion_group! {
    name = benches;
    config = criterion::Criterion::default().sample_size(10).warm_up_time(std::time::Duration::from_secs(1)).measurement_time(std::time::Duration::from_secs(4));
    targets = project_points::bench, render::bench, backproject::bench, register::bench, plots_stats::bench, objects_associate::bench
}
criterion_main!(benches);
