//! Determinism: the threaded run — the simulation on its own thread, frames through
//! a bounded crossbeam channel to a consumer thread, as `ctsim run` does — gives frames equal
//! bit for bit to a sequential run of the same scenario.

use std::sync::atomic::{AtomicBool, AtomicU64};
use std::sync::Arc;

use ctsim::simulation::{self, EndCondition, Frame, Simulation, SimulationParams};
use ctsim::train_track::params::{DiscontinuityType, Suspension, TrainTrackParams};

fn params() -> SimulationParams {
    let mut tt = TrainTrackParams::paper(
        DiscontinuityType::Type2,
        100.0,
        Suspension::PrimaryOnly {
            stiffness_factor: 1000.0,
        },
    );
    tt.track.length = 80.0;
    tt.track.segments[1].start = 40.0;
    tt.train.units = 2;
    SimulationParams {
        name: "determinism".into(),
        train_track: tt,
        track_dynamics: true,
        catenary: None,
        end: EndCondition::Duration(0.3),
        display_rate: 100.0,
        wire_sample_spacing: 2.0,
        two_way_coupling: false,
    }
}

fn bits(frames: &[Frame]) -> Vec<u64> {
    let mut out = Vec::new();
    for f in frames {
        out.extend([f.step, f.time.to_bits(), f.position.to_bits()]);
        for b in &f.pantographs {
            out.extend([b.displacement, b.velocity, b.acceleration].map(f64::to_bits));
        }
        for w in &f.wheel_rail {
            out.extend([w.x, w.contact_force, w.rail_deflection].map(f64::to_bits));
        }
        if let Some(s) = &f.snapshot {
            out.extend(s.rail_deflection.iter().map(|v| v.to_bits()));
            for u in &s.units {
                out.extend([u.x, u.body_bounce, u.body_pitch].map(f64::to_bits));
                out.extend(
                    u.bogie_bounce
                        .iter()
                        .chain(&u.bogie_pitch)
                        .map(|v| v.to_bits()),
                );
                out.extend(u.wheelset_bounce.iter().map(|v| v.to_bits()));
            }
        }
    }
    out
}

#[test]
fn threaded_run_equals_the_sequential_run_bit_for_bit() {
    let mut sequential = Vec::new();
    let mut sim = Simulation::new(&params()).unwrap();
    let outcome = simulation::run(&mut sim, &AtomicBool::new(false), |f| {
        sequential.push(f);
        true
    });
    assert_eq!(outcome, ctsim::simulation::RunOutcome::Completed);

    let (tx, rx) = crossbeam_channel::bounded::<Frame>(64);
    let consumer = std::thread::spawn(move || rx.iter().collect::<Vec<_>>());
    let sim = Simulation::new(&params()).unwrap();
    let handle = simulation::spawn(
        sim,
        Arc::new(AtomicBool::new(false)),
        Arc::new(AtomicU64::new(0)),
        move |f| tx.send(f).is_ok(),
    )
    .unwrap();
    let (_, outcome, _) = handle.join().unwrap();
    let threaded = consumer.join().unwrap();
    assert_eq!(outcome, ctsim::simulation::RunOutcome::Completed);
    assert_eq!(threaded.len(), sequential.len());
    assert_eq!(threaded.len() as u64, 3001); // the initial frame and 0.3 s / 1e-4 s steps
    assert!(threaded.iter().filter(|f| f.snapshot.is_some()).count() == 31);
    assert_eq!(bits(&threaded), bits(&sequential));
}
