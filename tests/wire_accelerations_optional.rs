//! The wire points' accelerations are an output only: leaving them out
//! (`Simulation::without_wire_accelerations`, what `ctsim validate` does, since its table reads
//! the contact force and the uplift alone) changes nothing else a run computes. Checked bit for
//! bit on every frame (base motion, contact, uplift, the pantographs' accelerations) and on the
//! summaries, on the catenary alone and on the coupled default (with (B) on its worker thread,
//! as `ctsim run` steps it).

use std::sync::atomic::AtomicBool;

use ctsim::catenary::ModelCache;
use ctsim::report::StopReason;
use ctsim::simulation::{self, EndCondition, Frame, Simulation, SimulationParams};

/// A run's frames (without their snapshots) and its summary.
fn run(
    params: &SimulationParams,
    models: &ModelCache,
    with_points: bool,
) -> (Vec<Frame>, ctsim::report::Summary) {
    let sim = Simulation::with_models(params, models).expect("valid scenario");
    let mut sim = if with_points {
        sim
    } else {
        sim.without_wire_accelerations()
    };
    let mut frames = Vec::new();
    let outcome = simulation::run(&mut sim, &AtomicBool::new(false), |frame| {
        let mut f = frame.clone();
        f.snapshot = None;
        frames.push(f);
        true
    });
    assert_eq!(outcome, simulation::RunOutcome::Completed);
    (frames, sim.summary(StopReason::Completed, 0.0))
}

#[test]
fn leaving_out_the_wire_accelerations_changes_nothing_else() {
    let models = ModelCache::new();
    for name in ["paper_reference_v100", "default"] {
        let mut params = ctsim::scenario::load(name).expect("built in").params;
        // Into the evaluation window (30–270 m): 0.6 s at 100 m/s.
        params.end = EndCondition::Duration(0.6);
        let (all_frames, all) = run(&params, &models, true);
        let (frames, mut without) = run(&params, &models, false);
        assert_eq!(all_frames.len(), frames.len(), "{name}");
        let points = all_frames[0].wire_acceleration.len();
        assert!(points > 0, "{name}: the full run has wire points");
        for (a, b) in all_frames.iter().zip(&frames) {
            assert!(b.wire_acceleration.is_empty(), "{name}, step {}", b.step);
            let mut a = a.clone();
            a.wire_acceleration.clear();
            // Frames compare with `==` on f64: equal values; the bits of the contact force,
            // the quantity the table reads, are compared too.
            assert_eq!(&a, b, "{name}, step {}", b.step);
            for (p, q) in a.contact.iter().zip(&b.contact) {
                assert_eq!(
                    p.contact_force.to_bits(),
                    q.contact_force.to_bits(),
                    "{name}"
                );
            }
        }
        // The summaries differ only by the points' list.
        let all_acc = all.accelerations.clone().expect("the window was reached");
        assert_eq!(all_acc.points.len(), points, "{name}");
        let acc = without
            .accelerations
            .as_mut()
            .expect("the window was reached");
        assert!(acc.points.is_empty(), "{name}");
        acc.points = all_acc.points.clone();
        assert_eq!(all, without, "{name}");
    }
}
