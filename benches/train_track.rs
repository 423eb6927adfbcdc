//! Subsystem (B) alone: µs per step of the paper's 100 m/s case (8 units, 300 m, 0.25 m
//! elements, dt = 1e-4 s), and how it scales with the number of units and elements.
//! Real time needs ≤ 100 µs per step at dt = 1e-4 s; the target is 3× faster (≤ 33 µs).

use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use ctsim::train_track::params::{
    DiscontinuityType, Suspension, TrainTrackParams, PRIMARY_ONLY_STIFFNESS_FACTOR,
};
use ctsim::train_track::TrainTrack;

fn seed_case() -> TrainTrackParams {
    TrainTrackParams::paper(
        DiscontinuityType::Type1,
        100.0,
        Suspension::PrimaryOnly {
            stiffness_factor: PRIMARY_ONLY_STIFFNESS_FACTOR,
        },
    )
}

/// Steps measured from one warmed state before it is restored (0.2 s of travel at 100 m/s: the
/// whole train stays on the section).
const CHUNK: u64 = 2000;

/// Times `iters` steps, restarting from `warmed` every [`CHUNK`] steps (the restore is not
/// timed), so every timed step has the whole train on the section however long criterion runs.
fn time_steps(warmed: &TrainTrack, iters: u64) -> Duration {
    let mut total = Duration::ZERO;
    let mut left = iters;
    while left > 0 {
        let n = left.min(CHUNK);
        let mut tt = warmed.clone();
        let t0 = Instant::now();
        for _ in 0..n {
            tt.step().expect("stable");
        }
        total += t0.elapsed();
        left -= n;
    }
    total
}

/// A train-track system advanced until the whole train is on the section (the costliest
/// steps: every wheelset in the interface system).
fn warmed(params: &TrainTrackParams) -> TrainTrack {
    let mut tt = TrainTrack::new(params).expect("valid parameters");
    let train_length = params.train.units as f64 * params.train.vehicle.car_length;
    let steps = ((train_length + 1.0) / params.train.speed / params.dt) as usize;
    for _ in 0..steps {
        tt.step().expect("stable");
    }
    tt
}

fn step_seed_case(c: &mut Criterion) {
    let params = seed_case();
    let tt = warmed(&params);
    c.bench_function("train_track_step/seed_100ms_8units_0.25m", |b| {
        b.iter_custom(|iters| time_steps(&tt, iters))
    });
}

fn scaling(c: &mut Criterion) {
    let mut group = c.benchmark_group("train_track_step/units");
    for units in [1usize, 2, 4, 8] {
        let mut params = seed_case();
        params.train.units = units;
        let tt = warmed(&params);
        group.bench_with_input(BenchmarkId::from_parameter(units), &units, |b, _| {
            b.iter_custom(|iters| time_steps(&tt, iters))
        });
    }
    group.finish();
    let mut group = c.benchmark_group("train_track_step/element_length_m");
    for h in [0.5f64, 0.25, 0.125] {
        let mut params = seed_case();
        params.track.element_length = h;
        let tt = warmed(&params);
        group.bench_with_input(BenchmarkId::from_parameter(h), &h, |b, _| {
            b.iter_custom(|iters| time_steps(&tt, iters))
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(4));
    targets = step_seed_case, scaling
}
criterion_main!(benches);
