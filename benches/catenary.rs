//! Time per step of subsystem (A) in the EN 50318 300 km/h case: 10 spans, default Ritz terms,
//! one pantograph, immovable base, dt = 1e-4 s. Real time needs ≤ 100 µs per step; the target
//! is ≥ 10× faster than real time (≤ 10 µs). The run restarts at the section entry whenever the
//! pantograph has covered 540 m (restarts are not timed).

use criterion::{criterion_group, criterion_main, Criterion};
use ctsim::catenary::{CatenaryPantographs, CatenaryParams, PantographPlacement};
use ctsim::simulation::BaseMotion;
use std::time::{Duration, Instant};

fn en50318_300(c: &mut Criterion) {
    let params = CatenaryParams::default();
    let mut model = CatenaryPantographs::new(
        &params,
        &[PantographPlacement::default()],
        300.0 / 3.6,
        1e-4,
    )
    .expect("model");
    let base = [BaseMotion::default()];
    // Warm up into the section.
    for _ in 0..20_000 {
        model.step(&base).expect("step");
    }
    let mut group = c.benchmark_group("catenary");
    group.sample_size(30);
    group.measurement_time(Duration::from_secs(10));
    group.bench_function("en50318_300kmh_step", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            let mut start = Instant::now();
            for _ in 0..iters {
                if model.pantograph_state()[0].position > 540.0 {
                    total += start.elapsed();
                    model.reset();
                    for _ in 0..2_000 {
                        model.step(&base).expect("step");
                    }
                    start = Instant::now();
                }
                model.step(&base).expect("step");
            }
            total + start.elapsed()
        })
    });
    group.finish();
}

criterion_group!(benches, en50318_300);
criterion_main!(benches);
