//! Subsystem (B) alone: µs per step of the paper's 100 m/s case (8 units, 300 m, 0.25 m
//! elements, dt = 1e-4 s), and how it scales with the number of units and elements.
//! Real time needs ≤ 100 µs per step at dt = 1e-4 s; the target is 3× faster (≤ 33 µs).
//! `train_track_step/contact/*`: the same case with each wheel–rail contact model, and with the
//! random rail profile of `default_irregular` (target: Hertz ≤ 1.5× full contact).

mod common;

use common::{time_steps, warmed};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use ctsim::train_track::hertz::{HertzContact, DEFAULT_WHEEL_RADIUS};
use ctsim::train_track::irregularity::{PsdProfile, Spectrum};
use ctsim::train_track::params::{
    DiscontinuityType, Suspension, TrainTrackParams, WheelRailContact,
    PRIMARY_ONLY_STIFFNESS_FACTOR,
};

fn seed_case() -> TrainTrackParams {
    TrainTrackParams::paper(
        DiscontinuityType::Type1,
        100.0,
        Suspension::PrimaryOnly {
            stiffness_factor: PRIMARY_ONLY_STIFFNESS_FACTOR,
        },
    )
}

fn step_seed_case(c: &mut Criterion) {
    let params = seed_case();
    let tt = warmed(&params);
    c.bench_function("train_track_step/seed_100ms_8units_0.25m", |b| {
        b.iter_custom(|iters| time_steps(&tt, iters))
    });
}

fn contact_models(c: &mut Criterion) {
    let mut group = c.benchmark_group("train_track_step/contact");
    let hertz = WheelRailContact::Hertz(HertzContact::from_wheel_radius(DEFAULT_WHEEL_RADIUS));
    for (name, contact, profile) in [
        ("full_contact", WheelRailContact::FullContact, false),
        ("hertz", hertz, false),
        (
            "full_contact_irregular",
            WheelRailContact::FullContact,
            true,
        ),
        ("hertz_irregular", hertz, true),
    ] {
        let mut params = seed_case();
        params.train.wheel_rail = contact;
        if profile {
            params.track.profile.random = Some(PsdProfile::new(
                Spectrum::GermanHighSpeedLow,
                1,
                1.0,
                120.0,
                2000,
            ));
        }
        let tt = warmed(&params);
        group.bench_function(name, |b| b.iter_custom(|iters| time_steps(&tt, iters)));
    }
    group.finish();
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
    targets = step_seed_case, contact_models, scaling
}
criterion_main!(benches);
