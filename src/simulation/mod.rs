//! The lockstep loop and the plain data it emits.
//!
//! A [`Simulation`] owns the subsystems, steps them with one common time step and emits one
//! [`Frame`] per step (a spatial [`Snapshot`] every `snapshot_every` steps). [`run`] drives it to
//! its end condition, an interruption or a numerical error, and says which.

pub mod frame;

use std::sync::atomic::{AtomicBool, Ordering};

pub use frame::{BaseMotion, Frame, Scene, ScenePantograph, Snapshot, UnitPose, WheelRail};

use crate::report::{BaseSummary, PantographSummary, StopReason, Summary};
use crate::train_track::params::TrainTrackParams;
use crate::train_track::{TrainTrack, TrainTrackError};

/// When a run ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EndCondition {
    /// After this much simulated time [s].
    Duration(f64),
    /// When the leading pantograph base passes the end of the section.
    PantographLeavesSection,
}

/// Everything a run needs, valid by construction (built from a validated scenario).
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationParams {
    /// Scenario name (also the recording name).
    pub name: String,
    /// Subsystem (B).
    pub train_track: TrainTrackParams,
    /// When the run ends.
    pub end: EndCondition,
    /// Spatial snapshots per simulated second (the display rate); scalars go out every step.
    pub display_rate: f64,
}

/// Errors of a simulation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulationError {
    /// Subsystem (B) failed to build or to step.
    #[error(transparent)]
    TrainTrack(#[from] TrainTrackError),
}

/// The coupled simulation.
#[derive(Debug, Clone)]
pub struct Simulation {
    params: SimulationParams,
    train_track: TrainTrack,
    total_steps: u64,
    snapshot_every: u64,
    base_peaks: Vec<BaseSummary>,
}

impl Simulation {
    /// Builds the subsystems in their initial state.
    pub fn new(params: &SimulationParams) -> Result<Self, SimulationError> {
        let train_track = TrainTrack::new(&params.train_track)?;
        let dt = params.train_track.dt;
        let duration = match params.end {
            EndCondition::Duration(d) => d,
            EndCondition::PantographLeavesSection => {
                let m = train_track.model();
                let lead = (0..params.train_track.train.pantographs.len())
                    .map(|p| m.pantograph_x(p, 0.0))
                    .fold(f64::NEG_INFINITY, f64::max);
                // Without a pantograph, until the last axle leaves the section.
                let x0 = if lead.is_finite() {
                    lead
                } else {
                    let last = params.train_track.train.units - 1;
                    m.body_centre(last, 0.0) + m.unit().axle_offsets[3]
                };
                ((params.train_track.track.length - x0) / params.train_track.train.speed).max(0.0)
            }
        };
        let total_steps = (duration / dt - 1e-9).ceil().max(0.0) as u64;
        let snapshot_every = ((1.0 / (params.display_rate * dt)).round() as u64).max(1);
        let n_panto = params.train_track.train.pantographs.len();
        Ok(Self {
            params: params.clone(),
            train_track,
            total_steps,
            snapshot_every,
            base_peaks: vec![BaseSummary::default(); n_panto],
        })
    }

    /// The parameters.
    pub fn params(&self) -> &SimulationParams {
        &self.params
    }

    /// Subsystem (B).
    pub fn train_track(&self) -> &TrainTrack {
        &self.train_track
    }

    /// Number of steps to the end condition.
    pub fn total_steps(&self) -> u64 {
        self.total_steps
    }

    /// Steps taken so far.
    pub fn steps_taken(&self) -> u64 {
        self.train_track.state().step
    }

    /// Whether the end condition is reached.
    pub fn is_finished(&self) -> bool {
        self.steps_taken() >= self.total_steps
    }

    /// Steps between two snapshots.
    pub fn snapshot_every(&self) -> u64 {
        self.snapshot_every
    }

    /// The static description of the scene.
    pub fn scene(&self) -> Scene {
        let p = &self.params.train_track;
        let mesh = self.train_track.model().mesh();
        Scene {
            name: self.params.name.clone(),
            dt: p.dt,
            speed: p.train.speed,
            track_length: p.track.length,
            rail_x: (0..mesh.nodes()).map(|i| mesh.node_x(i)).collect(),
            segments: p.track.segments.clone(),
            units: p.train.units,
            car_length: p.train.vehicle.car_length,
            bogie_half_spacing: p.train.vehicle.bogie_half_spacing,
            half_wheelbase: p.train.vehicle.half_wheelbase,
            pantographs: p
                .train
                .pantographs
                .iter()
                .map(|m| ScenePantograph {
                    unit: m.unit,
                    offset_from_body_centre: m.offset_from_body_centre,
                })
                .collect(),
            snapshot_every: self.snapshot_every,
        }
    }

    /// The current state as a frame (with a snapshot on display-rate steps and at step 0).
    pub fn frame(&self) -> Frame {
        let tt = &self.train_track;
        let state = tt.state();
        let n_panto = self.params.train_track.train.pantographs.len();
        let model = tt.model();
        let position = (0..n_panto)
            .map(|p| model.pantograph_x(p, state.time))
            .fold(f64::NEG_INFINITY, f64::max);
        let mut carriers: Vec<usize> = self
            .params
            .train_track
            .train
            .pantographs
            .iter()
            .map(|m| m.unit)
            .collect();
        carriers.sort_unstable();
        carriers.dedup();
        Frame {
            step: state.step,
            time: state.time,
            position: if position.is_finite() {
                position
            } else {
                model.leading_axle(state.time)
            },
            pantographs: (0..n_panto).map(|p| tt.base_motion(p)).collect(),
            wheel_rail: carriers.iter().flat_map(|&u| tt.wheel_rail(u)).collect(),
            snapshot: state
                .step
                .is_multiple_of(self.snapshot_every)
                .then(|| tt.snapshot()),
        }
    }

    /// Advances one step and returns its frame.
    pub fn step(&mut self) -> Result<Frame, SimulationError> {
        self.train_track.step()?;
        let frame = self.frame();
        for (peak, b) in self.base_peaks.iter_mut().zip(&frame.pantographs) {
            peak.max_abs_displacement_mm =
                peak.max_abs_displacement_mm.max(b.displacement.abs() * 1e3);
            peak.max_abs_velocity_m_s = peak.max_abs_velocity_m_s.max(b.velocity.abs());
            peak.max_abs_acceleration_m_s2 =
                peak.max_abs_acceleration_m_s2.max(b.acceleration.abs());
        }
        Ok(frame)
    }

    /// The summary of the run so far.
    pub fn summary(&self, stop_reason: StopReason, wall_time_s: f64) -> Summary {
        let t = self.train_track.state().time;
        Summary {
            scenario: self.params.name.clone(),
            stop_reason,
            simulated_time_s: t,
            steps: self.steps_taken(),
            dt_s: self.params.train_track.dt,
            wall_time_s,
            real_time_factor: if wall_time_s > 0.0 {
                t / wall_time_s
            } else {
                f64::INFINITY
            },
            pantographs: self
                .params
                .train_track
                .train
                .pantographs
                .iter()
                .zip(&self.base_peaks)
                .enumerate()
                .map(|(i, (m, base))| PantographSummary {
                    id: i + 1,
                    unit: m.unit + 1,
                    base: *base,
                })
                .collect(),
        }
    }
}

/// How a [`run`] ended.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutcome {
    /// Why it stopped.
    pub stop_reason: StopReason,
    /// The error, when it stopped on one.
    pub error: Option<SimulationError>,
}

/// Steps `sim` to its end condition, emitting the initial frame and one frame per step to
/// `emit`. Stops early when `stop` is raised (checked every step), when `emit` returns false
/// (the consumer is gone), or on a numerical error.
pub fn run(
    sim: &mut Simulation,
    stop: &AtomicBool,
    mut emit: impl FnMut(Frame) -> bool,
) -> RunOutcome {
    if sim.steps_taken() == 0 && !emit(sim.frame()) {
        return RunOutcome {
            stop_reason: StopReason::Interrupted,
            error: None,
        };
    }
    while !sim.is_finished() {
        if stop.load(Ordering::Relaxed) {
            return RunOutcome {
                stop_reason: StopReason::Interrupted,
                error: None,
            };
        }
        match sim.step() {
            Ok(frame) => {
                if !emit(frame) {
                    return RunOutcome {
                        stop_reason: StopReason::Interrupted,
                        error: None,
                    };
                }
            }
            Err(e) => {
                return RunOutcome {
                    stop_reason: StopReason::NumericalError,
                    error: Some(e),
                };
            }
        }
    }
    RunOutcome {
        stop_reason: StopReason::Completed,
        error: None,
    }
}

/// Progress of a run on another thread: the last step emitted (read by the main thread's
/// progress display).
pub type Progress = std::sync::Arc<std::sync::atomic::AtomicU64>;

/// What the simulation thread hands back: the simulation in its final state, how the run
/// ended, and the wall time of the loop.
pub type ThreadResult = (Simulation, RunOutcome, std::time::Duration);

/// Runs `sim` with [`run`] on a new thread named `ctsim-simulation`, storing the step of each
/// emitted frame in `progress`. The thread owns `emit` (e.g. the sending end of the recorder's
/// channel), so the consumer sees the channel close when the run ends.
pub fn spawn(
    mut sim: Simulation,
    stop: std::sync::Arc<AtomicBool>,
    progress: Progress,
    mut emit: impl FnMut(Frame) -> bool + Send + 'static,
) -> std::io::Result<std::thread::JoinHandle<ThreadResult>> {
    std::thread::Builder::new()
        .name("ctsim-simulation".into())
        .spawn(move || {
            let start = std::time::Instant::now();
            let outcome = run(&mut sim, &stop, |frame| {
                progress.store(frame.step, Ordering::Relaxed);
                emit(frame)
            });
            (sim, outcome, start.elapsed())
        })
}
