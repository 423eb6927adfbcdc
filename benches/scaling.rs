//! How the cost grows with the size of the model (issue 8): the catenary model build at 600,
//! 1200, 2400 and 4800 Ritz coordinates, and the track at 300 m, 1, 3 and 10 km, its model build and
//! its step (train–track only, the paper's 8 units at 100 m/s, dt = 1e-4 s, whole train on the
//! track). Targets: the 1200-coordinate build ≤ 0.5 s, 4800 ≤ 10 s; the 10 km track build ≤ 2 s;
//! at 3 and 10 km ≥ 2× real time over the loop (≤ 50 µs per step).
//!
//! `cargo bench --bench scaling -- build` or `-- track_step` runs a part.

use std::time::Duration;

mod common;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use ctsim::catenary::{CatenaryModel, CatenaryParams};
use ctsim::train_track::params::{
    DiscontinuityType, Suspension, TrainTrackParams, PRIMARY_ONLY_STIFFNESS_FACTOR,
};
use ctsim::train_track::TrainTrackModel;

/// A catenary of `spans` spans with `terms` Ritz terms per span on both wires:
/// `2 · spans · terms` coordinates.
fn catenary(spans: usize, terms: usize) -> CatenaryParams {
    CatenaryParams {
        spans,
        terms_per_span: terms,
        messenger_terms_per_span: terms,
        ..CatenaryParams::default()
    }
}

fn catenary_build(c: &mut Criterion) {
    let mut group = c.benchmark_group("build/catenary_coordinates");
    group.sample_size(10);
    // 600, 1200 (10 spans × 60), the default's 1200 (5 × 120), the EN 50318 built-ins' 2400
    // (10 × 120) and 4800 (20 × 120) coordinates.
    for (spans, terms) in [(5usize, 60usize), (10, 60), (5, 120), (10, 120), (20, 120)] {
        let p = catenary(spans, terms);
        let n = 2 * spans * terms;
        if n > 3000 {
            group.measurement_time(Duration::from_secs(60));
        } else {
            group.measurement_time(Duration::from_secs(12));
        }
        let id = format!("{n}_{spans}x{terms}");
        group.bench_with_input(BenchmarkId::from_parameter(id), &p, |b, p| {
            b.iter(|| CatenaryModel::new(p, 1e-4).expect("model"))
        });
    }
    group.finish();
}

/// The paper's 100 m/s case (8 units, primary suspension only) on a track of `length` [m],
/// the stiffness step at 150 m.
fn track(length: f64) -> TrainTrackParams {
    let mut p = TrainTrackParams::paper(
        DiscontinuityType::Type1,
        100.0,
        Suspension::PrimaryOnly {
            stiffness_factor: PRIMARY_ONLY_STIFFNESS_FACTOR,
        },
    );
    p.track.length = length;
    p.track.segments[1].start = 150.0;
    p
}

const LENGTHS: [f64; 4] = [300.0, 1000.0, 3000.0, 10_000.0];

fn track_build(c: &mut Criterion) {
    let mut group = c.benchmark_group("build/track_length_m");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(8));
    for length in LENGTHS {
        let p = track(length);
        group.bench_with_input(BenchmarkId::from_parameter(length), &p, |b, p| {
            b.iter(|| TrainTrackModel::new(p).expect("model"))
        });
    }
    group.finish();
}

fn track_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("track_step/track_length_m");
    group.sample_size(20);
    group.measurement_time(Duration::from_secs(5));
    for length in LENGTHS {
        let p = track(length);
        let warmed = common::warmed(&p);
        group.bench_with_input(BenchmarkId::from_parameter(length), &warmed, |b, warmed| {
            b.iter_custom(|iters| common::time_steps(warmed, iters))
        });
    }
    group.finish();
}

criterion_group!(benches, catenary_build, track_build, track_step);
criterion_main!(benches);
