//! The lockstep loop and the plain data it emits.
//!
//! A [`Simulation`] owns the subsystems, steps them with one common time step and emits one
//! [`Frame`] per step (a spatial [`Snapshot`] every `snapshot_every` steps). [`run`] drives it to
//! its end condition, an interruption or a numerical error, and says which.

pub mod frame;

use std::sync::atomic::{AtomicBool, Ordering};

pub use frame::{
    BaseMotion, CatenarySnapshot, ContactSample, Frame, Scene, SceneCatenary, ScenePantograph,
    Snapshot, UnitPose, WheelRail,
};

use crate::catenary::en50318::FILTER_HZ;
use crate::catenary::{
    CatenaryError, CatenaryPantographs, CatenaryParams, PantographParams, PantographPlacement,
};
use crate::report::statistics::{contact_force_statistics, UpliftTracker};
use crate::report::{BaseSummary, PantographSummary, StopReason, Summary};
use crate::train_track::params::TrainTrackParams;
use crate::train_track::{TrainTrack, TrainTrackError};

/// Drawn height of the contact wire above the rail top [m] (drawing only: the physics of (A)
/// works with displacements from the static equilibrium).
pub const CONTACT_WIRE_HEIGHT: f64 = 5.0;

/// Spacing of the points where the wire shapes are sampled for a snapshot [m].
pub const WIRE_SAMPLE_SPACING: f64 = 2.0;

/// Subsystem (A) of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct CatenarySetup {
    /// The catenary.
    pub params: CatenaryParams,
    /// The pantograph model (all pantographs alike; Table 2 of the paper).
    pub pantograph: PantographParams,
    /// Where the catenary section starts along the track [m]; the paper: 0 (both sections
    /// over the same 300 m).
    pub start: f64,
    /// The evaluation window of the contact-force statistics, in catenary coordinates [m].
    pub evaluation: (f64, f64),
}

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
    /// Subsystem (B): the track and the train. The train also places the pantographs when (B)
    /// is not simulated.
    pub train_track: TrainTrackParams,
    /// Whether subsystem (B) is simulated; false: the pantograph bases do not move (the
    /// paper's reference case).
    pub track_dynamics: bool,
    /// Subsystem (A), if it runs.
    pub catenary: Option<CatenarySetup>,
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
    /// Subsystem (A) failed to build or to step.
    #[error(transparent)]
    Catenary(#[from] CatenaryError),
}

/// Subsystem (A) in a run and what it accumulates for the statistics.
#[derive(Debug, Clone)]
struct CatenaryRun {
    model: CatenaryPantographs,
    start: f64,
    evaluation: (f64, f64),
    /// Indices (into the model's steady arms) and track positions of the recorded ones.
    arms: Vec<(usize, f64)>,
    uplift: UpliftTracker,
    /// Contact point (catenary coordinates) and contact force of each pantograph at every step.
    positions: Vec<Vec<f64>>,
    forces: Vec<Vec<f64>>,
    last: Vec<ContactSample>,
    /// Uplift at the recorded steady arms after the last step.
    last_uplift: Vec<f64>,
    sample_x: Vec<f64>,
    sampler: WireSampler,
}

/// Modal rows of the points a snapshot samples, computed once: a snapshot then costs one dot
/// product of length N per point instead of a synthesis of the Ritz series (N sines) per point.
#[derive(Debug, Clone)]
struct WireSampler {
    n: usize,
    /// Contact wire at each sample point, then messenger at each sample point.
    contact: Vec<f64>,
    messenger: Vec<f64>,
    /// Messenger (top) and contact wire (bottom) at each dropper.
    dropper_top: Vec<f64>,
    dropper_bottom: Vec<f64>,
}

impl WireSampler {
    fn new(model: &CatenaryPantographs, xs: &[f64]) -> Self {
        let basis = model.basis();
        let n = model.modal_coordinates().len();
        let rows = |f: &dyn Fn(f64) -> nalgebra::DVector<f64>, xs: &[f64]| -> Vec<f64> {
            let mut shapes = nalgebra::DMatrix::zeros(n, xs.len());
            for (i, &x) in xs.iter().enumerate() {
                shapes.set_column(i, &f(x));
            }
            // Column i of the product is point i's modal row: contiguous, as `sample` reads it.
            model.modal_rows(&shapes).as_slice().to_vec()
        };
        let dx: Vec<f64> = model.statics().dropper_x.clone();
        Self {
            n,
            contact: rows(&|x| basis.contact_vector(x), xs),
            messenger: rows(&|x| basis.messenger_vector(x), xs),
            dropper_top: rows(&|x| basis.messenger_vector(x), &dx),
            dropper_bottom: rows(&|x| basis.contact_vector(x), &dx),
        }
    }

    fn sample(&self, rows: &[f64], eta: &[f64]) -> Vec<f64> {
        rows.chunks_exact(self.n)
            .map(|r| crate::solver::banded::dot(r, eta))
            .collect()
    }
}

/// The coupled simulation.
#[derive(Debug, Clone)]
pub struct Simulation {
    params: SimulationParams,
    train_track: TrainTrack,
    catenary: Option<CatenaryRun>,
    base: Vec<BaseMotion>,
    /// The units that carry pantographs, ascending (their wheel–rail contacts are reported).
    carriers: Vec<usize>,
    steps: u64,
    total_steps: u64,
    snapshot_every: u64,
    base_peaks: Vec<BaseSummary>,
}

impl Simulation {
    /// Builds the subsystems in their initial state.
    pub fn new(params: &SimulationParams) -> Result<Self, SimulationError> {
        Self::with_train_track(params, TrainTrack::new(&params.train_track)?)
    }

    /// Builds the simulation around a given subsystem (B), e.g. one built from a chosen state
    /// ([`TrainTrack::from_parts`]); it must have been built from `params.train_track`.
    pub fn with_train_track(
        params: &SimulationParams,
        train_track: TrainTrack,
    ) -> Result<Self, SimulationError> {
        let dt = params.train_track.dt;
        let speed = params.train_track.train.speed;
        let n_panto = params.train_track.train.pantographs.len();
        let catenary = match &params.catenary {
            None => None,
            Some(setup) => {
                let m = train_track.model();
                let placements: Vec<PantographPlacement> = (0..n_panto)
                    .map(|p| PantographPlacement {
                        params: setup.pantograph,
                        start: m.pantograph_x(p, 0.0) - setup.start,
                    })
                    .collect();
                let model = CatenaryPantographs::new(&setup.params, &placements, speed, dt)?;
                let arms: Vec<(usize, f64)> = model
                    .statics()
                    .steady_arm_x
                    .iter()
                    .enumerate()
                    .filter(|(_, &x)| {
                        x >= setup.evaluation.0 - 1e-9 && x <= setup.evaluation.1 + 1e-9
                    })
                    .map(|(i, &x)| (i, x + setup.start))
                    .collect();
                let length = setup.params.length();
                let samples = (length / WIRE_SAMPLE_SPACING).ceil() as usize;
                let sample_x: Vec<f64> = (0..=samples)
                    .map(|i| setup.start + length * i as f64 / samples as f64)
                    .collect();
                let local: Vec<f64> = sample_x.iter().map(|x| x - setup.start).collect();
                let sampler = WireSampler::new(&model, &local);
                let last = placements
                    .iter()
                    .map(|pl| ContactSample {
                        x: pl.start + setup.start,
                        contact_force: setup.pantograph.static_force,
                        head: 0.0,
                        frame: 0.0,
                        wire: 0.0,
                        on_wire: (0.0..=length).contains(&pl.start),
                    })
                    .collect();
                let n_arms = arms.len();
                Some(CatenaryRun {
                    uplift: UpliftTracker::new(arms.iter().map(|a| a.1).collect()),
                    model,
                    start: setup.start,
                    evaluation: setup.evaluation,
                    arms,
                    positions: vec![Vec::new(); n_panto],
                    forces: vec![Vec::new(); n_panto],
                    last,
                    last_uplift: vec![0.0; n_arms],
                    sample_x,
                    sampler,
                })
            }
        };
        let duration = match params.end {
            EndCondition::Duration(d) => d,
            EndCondition::PantographLeavesSection => {
                let m = train_track.model();
                let lead = (0..n_panto)
                    .map(|p| m.pantograph_x(p, 0.0))
                    .fold(f64::NEG_INFINITY, f64::max);
                // The section the pantograph leaves: the catenary's when (A) runs.
                let end = params
                    .catenary
                    .as_ref()
                    .map_or(params.train_track.track.length, |c| {
                        c.start + c.params.length()
                    });
                // Without a pantograph, until the last axle leaves the section.
                let x0 = if lead.is_finite() {
                    lead
                } else {
                    let last = params.train_track.train.units - 1;
                    m.body_centre(last, 0.0) + m.unit().axle_offsets[3]
                };
                ((end - x0) / speed).max(0.0)
            }
        };
        let total_steps = (duration / dt - 1e-9).ceil().max(0.0) as u64;
        let snapshot_every = ((1.0 / (params.display_rate * dt)).round() as u64).max(1);
        let n_panto = params.train_track.train.pantographs.len();
        Ok(Self {
            params: params.clone(),
            train_track,
            catenary,
            base: vec![BaseMotion::default(); n_panto],
            carriers: {
                let mut c: Vec<usize> = params
                    .train_track
                    .train
                    .pantographs
                    .iter()
                    .map(|m| m.unit)
                    .collect();
                c.sort_unstable();
                c.dedup();
                c
            },
            steps: 0,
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
        self.steps
    }

    /// Simulated time [s].
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.params.train_track.dt
    }

    /// Subsystem (A), if it runs.
    pub fn catenary(&self) -> Option<&CatenaryPantographs> {
        self.catenary.as_ref().map(|c| &c.model)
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
            track_dynamics: self.params.track_dynamics,
            catenary: self.catenary.as_ref().map(|c| {
                let setup = self.params.catenary.as_ref().expect("catenary set up");
                SceneCatenary {
                    start: c.start,
                    length: setup.params.length(),
                    supports: (0..=setup.params.spans)
                        .map(|s| c.start + s as f64 * setup.params.span_length)
                        .collect(),
                    uplift_x: c.arms.iter().map(|a| a.1).collect(),
                    sample_x: c.sample_x.clone(),
                    contact_wire_height: CONTACT_WIRE_HEIGHT,
                    messenger_support_height: CONTACT_WIRE_HEIGHT + c.model.statics().system_height,
                    messenger_static: c
                        .sample_x
                        .iter()
                        .map(|x| {
                            CONTACT_WIRE_HEIGHT + c.model.statics().messenger_height(x - c.start)
                        })
                        .collect(),
                }
            }),
        }
    }

    /// The current state as a frame (with a snapshot on display-rate steps and at step 0).
    pub fn frame(&self) -> Frame {
        let tt = &self.train_track;
        let time = self.time();
        let n_panto = self.params.train_track.train.pantographs.len();
        let model = tt.model();
        let position = (0..n_panto)
            .map(|p| model.pantograph_x(p, time))
            .fold(f64::NEG_INFINITY, f64::max);
        let b_on = self.params.track_dynamics;
        let snapshot = self.steps.is_multiple_of(self.snapshot_every).then(|| {
            let mut snap = tt.snapshot();
            if !b_on {
                // The train moves rigidly over an undeformed track.
                for (u, pose) in snap.units.iter_mut().enumerate() {
                    *pose = UnitPose {
                        x: model.body_centre(u, time),
                        ..UnitPose::default()
                    };
                }
            }
            snap.catenary = self.catenary.as_ref().map(catenary_snapshot);
            snap
        });
        Frame {
            step: self.steps,
            time,
            position: if position.is_finite() {
                position
            } else {
                model.leading_axle(time)
            },
            pantographs: self.base.clone(),
            wheel_rail: if b_on {
                self.carriers
                    .iter()
                    .flat_map(|&u| tt.wheel_rail(u))
                    .collect()
            } else {
                Vec::new()
            },
            contact: self
                .catenary
                .as_ref()
                .map_or_else(Vec::new, |c| c.last.clone()),
            uplift: self
                .catenary
                .as_ref()
                .map_or_else(Vec::new, |c| c.last_uplift.clone()),
            snapshot,
        }
    }

    /// Advances one step, (B) then (A) with the base motion of the new time, and returns its
    /// frame.
    pub fn step(&mut self) -> Result<Frame, SimulationError> {
        if self.params.track_dynamics {
            self.train_track.step()?;
            for (p, b) in self.base.iter_mut().enumerate() {
                *b = self.train_track.base_motion(p);
            }
        }
        self.steps += 1;
        if let Some(c) = &mut self.catenary {
            let out = c.model.step(&self.base)?;
            for (p, st) in out.pantographs.iter().enumerate() {
                c.positions[p].push(st.position);
                c.forces[p].push(st.contact_force);
                c.last[p] = ContactSample {
                    x: st.position + c.start,
                    contact_force: st.contact_force,
                    head: st.head,
                    frame: st.frame,
                    wire: st.wire,
                    on_wire: st.on_wire,
                };
            }
            c.last_uplift.clear();
            c.last_uplift
                .extend(c.arms.iter().map(|&(i, _)| c.model.steady_arm_uplift_at(i)));
            c.uplift.update(&c.last_uplift);
        }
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
        let t = self.time();
        let dt = self.params.train_track.dt;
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
                    contact_force: self.catenary.as_ref().and_then(|c| {
                        contact_force_statistics(
                            &c.positions[i],
                            &c.forces[i],
                            dt,
                            c.evaluation.0,
                            c.evaluation.1,
                            FILTER_HZ,
                        )
                        .map(|mut s| {
                            // Positions along the track, as everywhere in the outputs.
                            s.evaluation.from_m += c.start;
                            s.evaluation.to_m += c.start;
                            for e in &mut s.loss_events {
                                e.from_m += c.start;
                                e.to_m += c.start;
                            }
                            s
                        })
                    }),
                })
                .collect(),
            steady_arms: self
                .catenary
                .as_ref()
                .map_or_else(Vec::new, |c| c.uplift.results()),
        }
    }
}

/// The catenary's shape for a snapshot.
fn catenary_snapshot(c: &CatenaryRun) -> CatenarySnapshot {
    let eta = c.model.modal_coordinates();
    let st = c.model.statics();
    let sp = &c.sampler;
    let contact = sp.sample(&sp.contact, eta);
    let messenger = sp.sample(&sp.messenger, eta);
    let top = sp.sample(&sp.dropper_top, eta);
    let bottom = sp.sample(&sp.dropper_bottom, eta);
    CatenarySnapshot {
        contact_wire: contact.iter().map(|w| CONTACT_WIRE_HEIGHT + w).collect(),
        messenger: c
            .sample_x
            .iter()
            .zip(&messenger)
            .map(|(&x, w)| CONTACT_WIRE_HEIGHT + st.messenger_height(x - c.start) + w)
            .collect(),
        contact_wire_uplift: contact,
        droppers: st
            .dropper_x
            .iter()
            .zip(&st.dropper_contact_height)
            .zip(top.iter().zip(&bottom))
            .map(|((&x, &z), (t, b))| {
                (
                    x + c.start,
                    CONTACT_WIRE_HEIGHT + st.messenger_height(x) + t,
                    CONTACT_WIRE_HEIGHT + z + b,
                )
            })
            .collect(),
        slack: c.model.slack_droppers().to_vec(),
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
