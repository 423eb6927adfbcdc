//! Subsystem (B) on a worker thread ahead of (A) (issue 8: both cores in the coupled loop).
//!
//! The coupling is one way: (B) never needs (A). [`run`] takes the [`TrainTrack`] out of the
//! [`Simulation`] and steps it on a scoped thread, `ctsim-train-track`, which sends each step's
//! [`TrackStep`] (or the step's error), in batches of [`TRACK_BATCH`] steps, through a bounded
//! channel of [`TRACK_AHEAD`] steps. The simulation thread keeps the lockstep: it takes the
//! outputs in order and finishes each step with one, (A), frame and observer
//! ([`Simulation::finish_step`], as [`Simulation::step`] does after stepping (B) in place), so
//! both paths do the same arithmetic in the same order and the frames are the same bit for bit.
//!
//! The worker steps at most the steps left and stops after an error or when the channel closes.
//! Whatever ends the run, the simulation thread closes the channel, joins the worker and puts
//! (B) back into the simulation at the step of the last frame: after an early stop the worker
//! may be up to [`TRACK_AHEAD`] + 2 × [`TRACK_BATCH`] steps further, so it keeps a copy of (B)
//! every [`CHECKPOINT_EVERY`] steps, and (B) is stepped again from the latest copy not past that
//! step (deterministic, so exactly to the state of the sequential run).

use std::sync::atomic::{AtomicBool, Ordering};

use crossbeam_channel::{Receiver, Sender};

use super::{snapshot_at, Frame, RunOutcome, Simulation, SimulationError, TrackStep};
use crate::train_track::{TrainTrack, TrainTrackError};

/// Depth of the channel from the worker to the simulation thread, in steps: how far (B) may run
/// ahead of the frames (besides the batch each side has in hand). Whichever side is slower sets
/// the speed (on the default scenario (B), about 48 µs per step against 19 for (A), the frame
/// and the observer); the depth only has to absorb the irregular steps of the faster one (a
/// snapshot every `snapshot_every` steps, the scheduler preempting a thread on a shared
/// machine) so that the slower one does not wait. 128 steps are over a millisecond of work of
/// either, several scheduler time slices, in outputs of a few hundred bytes (about 10 kB with a
/// snapshot): a few hundred kilobytes at most.
pub const TRACK_AHEAD: usize = 128;

/// Steps per message of the worker. The faster side waits on the channel, so a message (or a
/// freed slot) finds its thread asleep and has to wake it: a system call on the slower side,
/// which sets the speed, and a wake-up on the other core, microseconds against tens per step.
/// Batching makes that 16 times rarer, at the cost of the simulation thread waiting for the
/// first 16 steps of (B) at the start (as the recorder's channel does with frames).
pub const TRACK_BATCH: usize = 16;

/// Steps of the worker between two copies of (B) kept to re-synchronise it after an early stop.
/// A copy is a few state vectors (about 100 kB on the paper's 300 m track), so at 1024 steps
/// copying costs well under 0.1 % of the stepping, and going back costs at most 1024 steps of
/// (B) (about 10 ms), once, at the end of an interrupted run.
pub const CHECKPOINT_EVERY: u64 = 1024;

// The worker is at most `TRACK_AHEAD + 2 · TRACK_BATCH` steps past the last frame (the channel,
// the rest of the batch the simulation thread is on, the batch the worker is filling), so the
// older of the two newest copies is never past it (the copy at step 0 is kept anyway).
const _: () = assert!(CHECKPOINT_EVERY > (TRACK_AHEAD + 2 * TRACK_BATCH) as u64);

/// The output of one step of (B).
type TrackMsg = Result<TrackStep, TrainTrackError>;

/// What the worker needs to know of the simulation.
struct Plan {
    /// Steps the simulation had taken when the worker started.
    first: u64,
    /// Steps to take at most (those left to the end condition).
    steps: u64,
    snapshot_every: u64,
    carriers: Vec<usize>,
}

impl Plan {
    fn of(sim: &Simulation) -> Self {
        Self {
            first: sim.steps,
            steps: sim.total_steps.saturating_sub(sim.steps),
            snapshot_every: sim.snapshot_every,
            carriers: sim.carriers.clone(),
        }
    }
}

/// The rest of [`super::run`] with (B) on the worker thread. Returns the outcome, or `None` when
/// the simulation should go on sequentially: the worker thread could not be started, or it
/// ended before sending every step (it cannot without panicking, and a panic is resumed here);
/// in both cases (B) is back in `sim` at the step of the last frame.
pub(super) fn run(
    sim: &mut Simulation,
    stop: &AtomicBool,
    emit: &mut impl FnMut(Frame) -> bool,
) -> Option<RunOutcome> {
    let mut tt = sim.train_track.take()?;
    let plan = Plan::of(sim);
    let ran = std::thread::scope(|scope| {
        let (tx, rx) = crossbeam_channel::bounded(TRACK_AHEAD / TRACK_BATCH);
        let (track, plan) = (&mut tt, &plan);
        let worker = std::thread::Builder::new()
            .name("ctsim-train-track".into())
            .spawn_scoped(scope, move || {
                // Every computing thread flushes subnormals (see `crate::solver::fp`).
                crate::solver::fp::flush_subnormals();
                step_ahead(track, plan, &tx)
            })
            .ok()?;
        let (outcome, taken) = consume(sim, stop, emit, Outputs::new(rx));
        // `consume` dropped the receiver: the worker stops at its next send.
        match worker.join() {
            Ok(ahead) => Some((outcome, taken, ahead)),
            Err(panic) => std::panic::resume_unwind(panic),
        }
    });
    match ran {
        Some((outcome, taken, ahead)) => {
            sim.train_track = Some(ahead.rewind(tt, taken));
            outcome
        }
        None => {
            sim.train_track = Some(tt);
            None
        }
    }
}

/// The simulation thread's side: finishes each step with the next output of (B), in order,
/// emits its frame, and stops as [`super::run_sequential`] does (the stop flag before each
/// step, the consumer gone, an error of either subsystem at its step). Returns the outcome
/// (`None` if the channel closed before the end: the worker panicked) and the number of outputs
/// taken, which is the number of steps (B) took in the sequential run.
fn consume(
    sim: &mut Simulation,
    stop: &AtomicBool,
    emit: &mut impl FnMut(Frame) -> bool,
    mut outputs: Outputs,
) -> (Option<RunOutcome>, u64) {
    let mut taken = 0;
    while !sim.is_finished() {
        if stop.load(Ordering::Relaxed) {
            return (Some(RunOutcome::Interrupted), taken);
        }
        let Some(track) = outputs.next() else {
            return (None, taken);
        };
        taken += 1;
        let step = track.map_err(SimulationError::from).and_then(|track| {
            sim.track = track;
            sim.finish_step()
        });
        match step {
            Ok(frame) => {
                if !emit(frame) {
                    return (Some(RunOutcome::RecorderGone), taken);
                }
            }
            Err(e) => return (Some(RunOutcome::NumericalError(e)), taken),
        }
    }
    (Some(RunOutcome::Completed), taken)
}

/// The outputs of (B) in order, received batch by batch.
struct Outputs {
    rx: Receiver<Vec<TrackMsg>>,
    batch: std::vec::IntoIter<TrackMsg>,
}

impl Outputs {
    fn new(rx: Receiver<Vec<TrackMsg>>) -> Self {
        Self {
            rx,
            batch: Vec::new().into_iter(),
        }
    }

    /// The next output, waiting for the worker if need be; `None` once it has gone.
    fn next(&mut self) -> Option<TrackMsg> {
        loop {
            if let Some(out) = self.batch.next() {
                return Some(out);
            }
            self.batch = self.rx.recv().ok()?.into_iter();
        }
    }
}

/// The worker's side: steps (B) at most `plan.steps` times and sends each step's output (with
/// the track's snapshot on snapshot steps) or its error, in batches of [`TRACK_BATCH`] (the
/// last one and one ending with an error are sent as they are). Stops after an error or when
/// the channel is closed; returns how far it got, with its copies of (B).
fn step_ahead(tt: &mut TrainTrack, plan: &Plan, tx: &Sender<Vec<TrackMsg>>) -> Ahead {
    let mut checkpoints = Checkpoints::new(tt);
    let mut batch = Vec::with_capacity(TRACK_BATCH);
    for done in 1..=plan.steps {
        let snapshot = snapshot_at(plan.first + done, plan.snapshot_every);
        let out = tt
            .step()
            .map(|()| TrackStep::of(tt, &plan.carriers, snapshot));
        let failed = out.is_err();
        batch.push(out);
        if failed || batch.len() == TRACK_BATCH || done == plan.steps {
            let full = std::mem::replace(&mut batch, Vec::with_capacity(TRACK_BATCH));
            if tx.send(full).is_err() || failed {
                return Ahead {
                    stepped: done,
                    checkpoints,
                };
            }
        }
        checkpoints.keep(done, tt);
    }
    Ahead {
        stepped: plan.steps,
        checkpoints,
    }
}

/// How far the worker stepped (B), with the copies it kept on the way.
struct Ahead {
    stepped: u64,
    checkpoints: Checkpoints,
}

impl Ahead {
    /// (B) after `to` steps of the run, given `tt` after `self.stepped ≥ to` steps: `tt` itself
    /// when the worker is not ahead (the run completed, or ended on an error of (B)); else the
    /// latest copy not past `to`, stepped again up to `to`. Those steps were all taken by the
    /// worker without error from the same state, so they succeed again and give the same state.
    fn rewind(self, tt: TrainTrack, to: u64) -> TrainTrack {
        if self.stepped <= to {
            return tt;
        }
        let (at, mut tt) = self.checkpoints.latest_at_or_before(to);
        for _ in at..to {
            let again = tt.step();
            debug_assert!(again.is_ok(), "a step the worker took succeeds again");
        }
        tt
    }
}

/// Copies of (B) taken by the worker: at step 0 and the newest two at multiples of
/// [`CHECKPOINT_EVERY`].
struct Checkpoints {
    initial: TrainTrack,
    recent: Vec<(u64, TrainTrack)>,
}

impl Checkpoints {
    fn new(tt: &TrainTrack) -> Self {
        Self {
            initial: tt.clone(),
            recent: Vec::with_capacity(3),
        }
    }

    /// Keeps a copy of `tt` after `done` steps if it is a checkpoint step.
    fn keep(&mut self, done: u64, tt: &TrainTrack) {
        if done.is_multiple_of(CHECKPOINT_EVERY) {
            self.recent.push((done, tt.clone()));
            if self.recent.len() > 2 {
                self.recent.remove(0);
            }
        }
    }

    /// The latest copy taken after at most `steps` steps, and after how many.
    fn latest_at_or_before(self, steps: u64) -> (u64, TrainTrack) {
        self.recent
            .into_iter()
            .rev()
            .find(|(at, _)| *at <= steps)
            .unwrap_or((0, self.initial))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catenary::{CatenaryParams, PantographParams};
    use crate::report::StopReason;
    use crate::simulation::{CatenarySetup, EndCondition, SimulationParams};
    use crate::train_track::params::{
        DiscontinuityType, PantographMount, Suspension, TrainTrackParams,
    };
    use crate::train_track::TrainTrackModel;

    /// A small coupled case: 2 units with a pantograph each on 60 m of track under 2 spans of
    /// catenary with 10 Ritz terms per span, 1500 steps (more than a checkpoint interval) with
    /// a snapshot every 20 steps.
    fn coupled() -> SimulationParams {
        let mut tt = TrainTrackParams::paper(DiscontinuityType::Type2, 100.0, Suspension::TwoStage);
        tt.track.length = 60.0;
        tt.track.segments[1].start = 30.0;
        tt.train.units = 2;
        tt.train.pantographs.push(PantographMount {
            unit: 1,
            offset_from_body_centre: -tt.train.vehicle.bogie_half_spacing,
        });
        let mut cat = CatenaryParams::paper();
        cat.spans = 2;
        cat.terms_per_span = 10;
        cat.messenger_terms_per_span = 10;
        SimulationParams {
            name: "pipeline".into(),
            train_track: tt,
            track_dynamics: true,
            catenary: Some(CatenarySetup {
                params: cat,
                pantograph: PantographParams::default(),
                start: 0.0,
                evaluation: (0.0, 120.0),
            }),
            end: EndCondition::Duration(0.15),
            display_rate: 500.0,
            wire_sample_spacing: 2.0,
            two_way_coupling: false,
        }
    }

    /// The train starts `behind` metres before the section entry (the catenary with it), on
    /// rigid ground: (B) then moves nothing but its own state until the first wheel enters.
    fn coupled_behind(behind: f64) -> SimulationParams {
        let mut p = coupled();
        p.train_track.train.leading_axle_start = -behind;
        if let Some(c) = &mut p.catenary {
            c.start = -behind;
        }
        p
    }

    fn sim(params: &SimulationParams, track: Option<TrainTrack>, pipelined: bool) -> Simulation {
        let mut sim = Simulation::from_parts(params, track, None).unwrap();
        sim.set_pipelined(pipelined);
        sim
    }

    /// Runs `sim`, collecting its frames; `stop_after` raises the stop flag from `emit` after
    /// that many frames, `gone_after` makes `emit` refuse the frame after that many.
    fn run_collecting(
        sim: &mut Simulation,
        stop_after: Option<usize>,
        gone_after: Option<usize>,
    ) -> (RunOutcome, Vec<Frame>) {
        let stop = AtomicBool::new(false);
        let mut frames = Vec::new();
        let outcome = crate::simulation::run(sim, &stop, |frame| {
            if gone_after == Some(frames.len()) {
                return false;
            }
            frames.push(frame);
            if stop_after == Some(frames.len()) {
                stop.store(true, Ordering::Relaxed);
            }
            true
        });
        (outcome, frames)
    }

    #[test]
    fn pipelined_frames_summary_and_final_state_equal_the_sequential_ones() {
        let p = coupled();
        let mut seq = sim(&p, None, false);
        let mut pip = sim(&p, None, true);
        let (seq_outcome, seq_frames) = run_collecting(&mut seq, None, None);
        let (pip_outcome, pip_frames) = run_collecting(&mut pip, None, None);
        assert_eq!(seq_outcome, RunOutcome::Completed);
        assert_eq!(pip_outcome, RunOutcome::Completed);
        assert_eq!(seq_frames.len(), 1501);
        let snapshots = pip_frames.iter().filter(|f| f.snapshot.is_some()).count();
        assert_eq!(snapshots, 76);
        assert_eq!(
            pip_frames[0].wheel_rail.len(),
            8,
            "both units carry a pantograph"
        );
        assert!(pip_frames == seq_frames, "the frames differ");
        assert_eq!(
            pip.summary(StopReason::Completed, 1.0),
            seq.summary(StopReason::Completed, 1.0)
        );
        assert_eq!(
            pip.train_track().unwrap().state(),
            seq.train_track().unwrap().state()
        );
        assert_eq!(pip.frame(), seq.frame());
    }

    /// An absurd wheelset mass overflows the interface system when the first wheel enters the
    /// section (on rigid ground the wheelset mass plays no part): an error of (B) mid-run.
    #[test]
    fn an_error_of_b_mid_run_ends_both_runs_at_the_same_step() {
        let mut p = coupled_behind(1.0);
        p.train_track.train.vehicle.wheelset_mass = 1e306;
        let mut seq = sim(&p, None, false);
        let mut pip = sim(&p, None, true);
        let (seq_outcome, seq_frames) = run_collecting(&mut seq, None, None);
        let (pip_outcome, pip_frames) = run_collecting(&mut pip, None, None);
        assert!(
            matches!(
                seq_outcome,
                RunOutcome::NumericalError(SimulationError::TrainTrack(_))
            ),
            "{seq_outcome:?}"
        );
        assert_eq!(pip_outcome, seq_outcome);
        // The leading axle enters after 1 m at 100 m/s: 100 steps.
        assert!(
            (95..=105).contains(&seq_frames.len()),
            "{}",
            seq_frames.len()
        );
        assert!(pip_frames == seq_frames, "the frames differ");
        assert_eq!(pip.steps_taken(), seq.steps_taken());
        // (B) is as the failed step left it in both runs (non-finite values print alike).
        let state = |s: &Simulation| format!("{:?}", s.train_track().unwrap().state());
        assert_eq!(state(&pip), state(&seq));
    }

    /// Interrupted (after a checkpoint interval) or with the consumer gone, the pipelined run
    /// stops at the frame of the sequential run, with (B) back at that step, and runs on from
    /// there to the frames of the uninterrupted run.
    #[test]
    fn an_early_stop_leaves_b_at_the_last_frame_and_the_run_resumes_exactly() {
        let p = coupled();
        let (_, all) = run_collecting(&mut sim(&p, None, false), None, None);
        for (stop_after, gone_after, outcome) in [
            (Some(1100), None, RunOutcome::Interrupted),
            (Some(1), None, RunOutcome::Interrupted),
            (None, Some(300), RunOutcome::RecorderGone),
        ] {
            let mut seq = sim(&p, None, false);
            let mut pip = sim(&p, None, true);
            let (seq_outcome, seq_frames) = run_collecting(&mut seq, stop_after, gone_after);
            let (pip_outcome, pip_frames) = run_collecting(&mut pip, stop_after, gone_after);
            assert_eq!(seq_outcome, outcome);
            assert_eq!(pip_outcome, outcome);
            let frames = stop_after.or(gone_after).unwrap_or_default();
            assert_eq!(pip_frames.len(), frames);
            assert!(pip_frames == seq_frames, "the frames differ");
            // The refused frame was built: one step more than the frames emitted.
            let steps = frames as u64 - 1 + u64::from(gone_after.is_some());
            assert_eq!(pip.steps_taken(), steps);
            let state = |s: &Simulation| s.train_track().unwrap().state().clone();
            assert_eq!(state(&pip).step, steps);
            assert_eq!(state(&pip), state(&seq));
            let (resumed, rest) = run_collecting(&mut pip, None, None);
            assert_eq!(resumed, RunOutcome::Completed);
            assert!(
                rest[..] == all[all.len() - rest.len()..],
                "the resumed frames differ"
            );
        }
    }

    /// A state whose vehicle velocities are too short for the model: the output of step 0 reads
    /// only the first unit's body (one pantograph), the first step panics on the worker.
    #[test]
    fn a_panic_of_the_worker_is_resumed_on_the_simulation_thread() {
        let mut p = coupled();
        p.train_track.train.pantographs.truncate(1);
        let model = TrainTrackModel::new(&p.train_track).unwrap();
        let mut state = model.initial_state();
        state.yd.truncate(2);
        let mut pip = sim(&p, Some(TrainTrack::from_parts(model, state)), true);
        let ran = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            run_collecting(&mut pip, None, None)
        }));
        let payload = ran.expect_err("the worker's panic reaches the caller");
        let message = payload
            .downcast_ref::<String>()
            .cloned()
            .unwrap_or_default();
        assert!(message.contains("index out of bounds"), "{message}");
    }

    /// A subnormal body bounce with the train on rigid ground: a thread that flushes subnormals
    /// reads it as zero and (B) stays exactly at rest; one that does not moves the base by a
    /// subnormal amount. The pipelined run's first step (on the worker) is the flushed one. (On
    /// Linux a new thread also inherits the mode of the thread that starts it, here the flushed
    /// simulation thread, so this checks the worker's arithmetic, not which of the two set the
    /// mode; the worker's own call covers the platforms where it is not inherited.)
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn the_worker_steps_with_subnormals_flushed() {
        let p = coupled_behind(5.0);
        let model = std::sync::Arc::new(TrainTrackModel::new(&p.train_track).unwrap());
        let mut state = model.initial_state();
        state.y[0] = f64::MIN_POSITIVE / 4.0;
        let track = TrainTrack::from_parts(model, state);
        let unflushed = {
            let mut tt = track.clone();
            std::thread::spawn(move || {
                assert!(!crate::solver::fp::subnormals_flushed());
                tt.step().unwrap();
                tt.base_motion(0).displacement
            })
            .join()
            .unwrap()
        };
        assert_ne!(unflushed, 0.0, "the case tells flushed from unflushed");
        for pipelined in [true, false] {
            let mut s = sim(&p, Some(track.clone()), pipelined);
            let (_, frames) = run_collecting(&mut s, Some(3), None);
            assert_eq!(frames[1].pantographs[0].displacement, 0.0, "{pipelined}");
        }
    }
}
