//! The default scenario fully coupled (issue 4): the paper's primary-only vehicle, type 1,
//! 100 m/s, 8 units on 300 m of track under the 5-span catenary with 120 Ritz terms per span,
//! dt = 1e-4 s. Measures, per step, subsystem (A) alone (driven by a prescribed base motion),
//! the whole lockstep step (B then A, frame included), the whole loop of `simulation::run` over
//! a fixed number of steps with (B) on a worker thread ahead of (A) and without (their ratio is
//! the pipeline's gain), and the recorder's work per frame on frames of that run. Real time
//! needs ≤ 100 µs per step; the target of the coupled run is ≥ 3× (≤ 33 µs for the simulation
//! thread, the recorder running on the other core).

use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use ctsim::catenary::{CatenaryPantographs, CatenaryParams, PantographParams, PantographPlacement};
use ctsim::recording::{self, RecorderConfig, RecorderMsg, Sink};
use ctsim::simulation::{
    self, BaseMotion, CatenarySetup, EndCondition, Frame, Simulation, SimulationParams,
};
use ctsim::train_track::params::{
    DiscontinuityType, Suspension, TrainTrackParams, PRIMARY_ONLY_STIFFNESS_FACTOR,
};

fn catenary() -> CatenaryParams {
    let mut c = CatenaryParams::paper();
    c.terms_per_span = 120;
    c.messenger_terms_per_span = 120;
    c
}

fn default_coupled() -> SimulationParams {
    SimulationParams {
        name: "bench".into(),
        train_track: TrainTrackParams::paper(
            DiscontinuityType::Type1,
            100.0,
            Suspension::PrimaryOnly {
                stiffness_factor: PRIMARY_ONLY_STIFFNESS_FACTOR,
            },
        ),
        track_dynamics: true,
        catenary: Some(CatenarySetup {
            params: catenary(),
            pantograph: PantographParams::default(),
            start: 0.0,
            evaluation: (60.0, 240.0),
        }),
        end: EndCondition::PantographLeavesSection,
        display_rate: 100.0,
        wire_sample_spacing: 2.0,
    }
}

/// Steps measured from one warmed state before it is restored (untimed).
const CHUNK: u64 = 2000;

fn catenary_step(c: &mut Criterion) {
    let placement = PantographPlacement {
        params: PantographParams::default(),
        start: -1.25,
    };
    let mut warmed = CatenaryPantographs::new(&catenary(), &[placement], 100.0, 1e-4).unwrap();
    let base = |t: f64| BaseMotion {
        displacement: 5e-3 * (2.0 * std::f64::consts::PI * 2.4 * t).sin(),
        velocity: 5e-3
            * 2.0
            * std::f64::consts::PI
            * 2.4
            * (2.0 * std::f64::consts::PI * 2.4 * t).cos(),
        acceleration: 0.0,
    };
    for _ in 0..15_000 {
        let t = warmed.time();
        warmed.step(&[base(t)]).unwrap();
    }
    c.bench_function("coupled/catenary_step_paper_100ms_120_terms", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            let mut left = iters;
            while left > 0 {
                let n = left.min(CHUNK);
                let mut m = warmed.clone();
                let t0 = Instant::now();
                for _ in 0..n {
                    let t = m.time();
                    m.step(&[base(t)]).unwrap();
                }
                total += t0.elapsed();
                left -= n;
            }
            total
        })
    });
}

fn lockstep_step(c: &mut Criterion) {
    let mut warmed = Simulation::new(&default_coupled()).unwrap();
    // Into the section with the whole train on the track (2.0 s at 100 m/s).
    for _ in 0..20_000 {
        warmed.step().unwrap();
    }
    c.bench_function("coupled/lockstep_step_default", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            let mut left = iters;
            while left > 0 {
                let n = left.min(CHUNK);
                let mut sim = warmed.clone();
                let t0 = Instant::now();
                for _ in 0..n {
                    criterion::black_box(sim.step().unwrap());
                }
                total += t0.elapsed();
                left -= n;
            }
            total
        })
    });
}

/// Steps of one measured run of the whole loop.
const RUN_STEPS: u64 = 2000;

/// One iteration is a whole `simulation::run` of [`RUN_STEPS`] steps with a no-op consumer, from
/// the state 2.0 s into the default run (the end condition set so the run completes there: no
/// early stop, no re-synchronisation of (B)); the time per step is the median over
/// [`RUN_STEPS`].
fn coupled_loop(c: &mut Criterion) {
    let warm: u64 = 20_000;
    let mut p = default_coupled();
    p.end = EndCondition::Duration((warm + RUN_STEPS) as f64 * p.train_track.dt);
    let mut warmed = Simulation::new(&p).unwrap();
    for _ in 0..warm {
        warmed.step().unwrap();
    }
    assert_eq!(warmed.total_steps() - warmed.steps_taken(), RUN_STEPS);
    let mut group = c.benchmark_group("coupled/run_2000_steps");
    group.sample_size(10);
    group.throughput(Throughput::Elements(RUN_STEPS));
    for (name, pipelined) in [("sequential", false), ("pipelined", true)] {
        group.bench_function(name, |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    let mut sim = warmed.clone();
                    sim.set_pipelined(pipelined);
                    let t0 = Instant::now();
                    let outcome = simulation::run(&mut sim, &AtomicBool::new(false), |f| {
                        criterion::black_box(f);
                        true
                    });
                    total += t0.elapsed();
                    assert_eq!(outcome, simulation::RunOutcome::Completed);
                }
                total
            })
        });
    }
    group.finish();
}

fn recorder_per_frame(c: &mut Criterion) {
    // 0.3 s of frames of the coupled run (three snapshots per 300 frames, like the default).
    let mut sim = Simulation::new(&default_coupled()).unwrap();
    let mut frames: Vec<Frame> = Vec::new();
    simulation::run(&mut sim, &AtomicBool::new(false), |f| {
        frames.push(f);
        frames.len() < 3000
    });
    let scene = sim.scene();
    let dir = std::env::temp_dir();
    c.bench_function("coupled/recorder_per_frame", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            let mut left = iters;
            while left > 0 {
                let n = left.min(frames.len() as u64) as usize;
                let path = dir.join("ctsim-bench-recorder.rrd");
                let rec = recording::open_stream(&Sink::Save(path), &scene).unwrap();
                let (tx, rx) = recording::recorder_channel();
                let t0 = Instant::now();
                let feeder = {
                    let frames = frames[..n].to_vec();
                    std::thread::spawn(move || {
                        for f in frames {
                            tx.send(RecorderMsg::Frame(f)).unwrap();
                        }
                    })
                };
                recording::record(rec, &scene, "", &RecorderConfig::default(), &rx).unwrap();
                total += t0.elapsed();
                feeder.join().unwrap();
                left -= n as u64;
            }
            total
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(Duration::from_secs(5));
    targets = catenary_step, lockstep_step, coupled_loop, recorder_per_frame
}
criterion_main!(benches);
