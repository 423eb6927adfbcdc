//! What the benches of subsystem (B) share: a warmed state and timed steps from it.

use std::time::{Duration, Instant};

use ctsim::train_track::params::TrainTrackParams;
use ctsim::train_track::TrainTrack;

/// Steps measured from one warmed state before it is restored (0.2 s of travel at 100 m/s: the
/// whole train stays on the section).
pub const CHUNK: u64 = 2000;

/// Times `iters` steps, restarting from `warmed` every [`CHUNK`] steps (the restore is not
/// timed), so every timed step has the whole train on the section however long criterion runs.
pub fn time_steps(warmed: &TrainTrack, iters: u64) -> Duration {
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
pub fn warmed(params: &TrainTrackParams) -> TrainTrack {
    let mut tt = TrainTrack::new(params).expect("valid parameters");
    let train_length = params.train.units as f64 * params.train.vehicle.car_length;
    let steps = ((train_length + 1.0) / params.train.speed / params.dt) as usize;
    for _ in 0..steps {
        tt.step().expect("stable");
    }
    tt
}
