//! The lockstep loop and the plain data it emits.
//!
//! A [`Simulation`] owns the subsystems, steps them with one common time step and emits one
//! [`Frame`] per step (a spatial [`Snapshot`] every `snapshot_every` steps); its [`Observer`]
//! accumulates the results from those frames. [`run`] drives it to its end condition, an
//! interruption, a consumer that went away or a numerical error, and says which
//! ([`RunOutcome`]). When both subsystems run, [`run`] steps (B) on a worker thread ahead of
//! (A); the frames are the same, bit for bit.

pub mod frame;
pub mod observer;
mod pipeline;

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

pub use frame::{
    BaseMotion, CatenaryAt, CatenarySnapshot, Frame, ModalSnapshot, PantographState, Scene,
    SceneCatenary, ScenePantograph, SceneSection, SectionShape, Snapshot, TrackSnapshot, UnitPose,
    WheelRail, WirePoint,
};
pub use observer::{ObservedCatenary, Observer, PantographTraces, Trace};
pub use pipeline::{HEAD_START_BYTES, HEAD_START_MAX_STEPS, TRACK_AHEAD, TRACK_BATCH};

use crate::catenary::{
    points, CatenaryError, CatenaryModel, CatenaryPantographs, CatenaryParams, ModelCache,
    PantographParams, PantographPlacement, PointRows, WireName, WirePoints,
};
use crate::report::{DropperIteration, PantographSummary, StopReason, Summary, WheelRailSummary};
use crate::train_track::beam::TrackMesh;
use crate::train_track::params::TrainTrackParams;
use crate::train_track::{TrainGeometry, TrainTrack, TrainTrackError};

/// Subsystem (A) of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct CatenarySetup {
    /// The catenary.
    pub params: CatenaryParams,
    /// The pantograph model (`[catenary.pantograph]`; Table 2 of the paper by default): every
    /// pantograph's unless [`Self::per_pantograph`] names its own.
    pub pantograph: PantographParams,
    /// Each pantograph's own model, in the order of the train's pantographs, when one
    /// `[[pantograph]]` entry names a model or an uplift; empty: all are [`Self::pantograph`].
    pub per_pantograph: Vec<PantographParams>,
    /// Where the catenary section starts along the track [m]; the paper: 0 (both sections
    /// over the same 300 m).
    pub start: f64,
    /// The evaluation window of the contact-force statistics, in catenary coordinates [m].
    pub evaluation: (f64, f64),
}

impl CatenarySetup {
    /// Pantograph `i`'s model (its own, or the common one).
    pub fn pantograph_params(&self, i: usize) -> PantographParams {
        self.per_pantograph
            .get(i)
            .copied()
            .unwrap_or(self.pantograph)
    }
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
    /// Spacing of the points where a snapshot samples the wire shapes [m] (an output
    /// resolution, like the display rate: the physics does not depend on it).
    pub wire_sample_spacing: f64,
    /// Two-way coupling (the paper's one-way assumption checked, tests/two_way_coupling.rs):
    /// the force of each pantograph's lower stage on the car roof is fed back into (B) at the
    /// base point. The paper (and the default, false) couple one way: (B) drives (A) and feels
    /// nothing of it.
    /// A two-way run steps (B) and (A) on one thread ([`run`] does not pipeline it).
    pub two_way_coupling: bool,
}

impl SimulationParams {
    /// Where the train is when it is the paper's train of 10-DOF units.
    pub fn geometry(&self) -> TrainGeometry {
        TrainGeometry::ten_dof(&self.train_track.train)
    }

    /// Simulated duration [s] of a train placed by `geometry`: the given one, or until the
    /// leading pantograph base passes the end of the section (the catenary's when (A) runs,
    /// else the track's); without a pantograph, until the last axle passes it.
    pub fn duration_with(&self, geometry: &TrainGeometry) -> f64 {
        match self.end {
            EndCondition::Duration(d) => d,
            EndCondition::PantographLeavesSection => {
                let lead = geometry
                    .pantograph_starts()
                    .into_iter()
                    .fold(f64::NEG_INFINITY, f64::max);
                let end = self
                    .catenary
                    .as_ref()
                    .map_or(self.train_track.track.length, |c| {
                        c.start + catenary_end(&c.params)
                    });
                let x0 = if lead.is_finite() {
                    lead
                } else {
                    geometry.last_axle(0.0)
                };
                ((end - x0) / self.train_track.train.speed).max(0.0)
            }
        }
    }

    /// [`Self::duration_with`] the paper's train.
    pub fn duration(&self) -> f64 {
        self.duration_with(&self.geometry())
    }

    /// Number of time steps of a run of `duration` [s]: `ceil(duration / dt)`, robust to
    /// rounding just above a whole number.
    pub fn steps_for(&self, duration: f64) -> u64 {
        (duration / self.train_track.dt - 1e-9).ceil().max(0.0) as u64
    }

    /// Steps between two spatial snapshots: the display rate rounded to a whole number of
    /// steps, at least one.
    pub fn snapshot_every(&self) -> u64 {
        ((1.0 / (self.display_rate * self.train_track.dt)).round() as u64).max(1)
    }

    /// Where each pantograph's contact point starts on the catenary (catenary coordinates)
    /// for a train placed by `geometry`; empty without (A).
    pub fn pantograph_placements(&self, geometry: &TrainGeometry) -> Vec<PantographPlacement> {
        let Some(setup) = &self.catenary else {
            return Vec::new();
        };
        geometry
            .pantograph_starts()
            .into_iter()
            .enumerate()
            .map(|(i, x)| PantographPlacement {
                params: setup.pantograph_params(i),
                start: x - setup.start,
            })
            .collect()
    }
}

/// Where the catenary ends, in catenary coordinates [m]: the last anchor of a line's last
/// section, else the section's length.
fn catenary_end(params: &CatenaryParams) -> f64 {
    params
        .line
        .last()
        .map_or_else(|| params.length(), |s| s.end())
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

/// Subsystem (A) in a run.
#[derive(Debug, Clone)]
struct CatenaryRun {
    model: CatenaryPantographs,
    start: f64,
    /// Indices (into the model's steady arms) of the recorded ones (those in the evaluation
    /// window; their track positions: [`Self::arm_x`]).
    arms: Vec<usize>,
    /// Uplift at the recorded steady arms after the last step.
    last_uplift: Vec<f64>,
    /// The points of the evaluation window whose accelerations the frames carry (catenary
    /// coordinates), with their modal rows.
    points: WirePoints,
    /// Their accelerations after the last step [m/s²].
    last_acceleration: Vec<f64>,
    /// The sampling of the wire shapes at the snapshots.
    shapes: Arc<WireShapes>,
    /// On a line, whether each section was stepped since the last snapshot (its shape then
    /// goes into the next one); empty for one section.
    moved: Vec<bool>,
}

/// What turns the catenary's modal state into the wire shapes of a snapshot
/// ([`CatenaryAt::shape`]): the modal rows of the sample points and the static profiles.
///
/// The modal rows are computed when the first snapshot is evaluated, on the thread that
/// evaluates it (the recorder's): a product of the modal matrix with the sample points' shapes,
/// N² × 2(points + droppers), 0.13 s for the EN 50318 section's 2400 coordinates, that a run
/// without a recording never needs and that a recorded run's simulation thread need not wait
/// for.
#[derive(Debug)]
pub struct WireShapes {
    model: Arc<CatenaryModel>,
    /// Where the section starts along the track [m].
    start: f64,
    /// The sample points along the track [m] (empty on a line: each section has its own).
    sample_x: Vec<f64>,
    sampler: std::sync::OnceLock<WireSampler>,
    /// A line's sections, each sampled over its own extent from its own coordinates (empty
    /// for one section).
    line: Vec<SectionSampler>,
}

/// The sampling of one tension section of a line: its drawing and the rows of its sample
/// points and dropper ends in the run's coordinates (two nodal reads each, built with the
/// model: no modal product to defer).
#[derive(Debug)]
struct SectionSampler {
    scene: SceneSection,
    contact: PointRows,
    messenger: PointRows,
    dropper_top: PointRows,
    dropper_bottom: PointRows,
    /// The static heights of its droppers' ends (messenger, contact wire) [m].
    dropper_heights: Vec<(f64, f64)>,
    /// Its first dropper in the line's order.
    first_dropper: usize,
}

/// The contact wire's static height at x for the drawing: its profile between the anchors,
/// and at an anchor the anchor's height (where the contact reads the level extension, 0).
fn drawn_contact_height(st: &crate::catenary::CatenaryStatics, x: f64) -> f64 {
    let pts = &st.holding_points;
    match (pts.first(), pts.last()) {
        (Some(&(x0, z0)), _) if x <= x0 => z0,
        (_, Some(&(x1, z1))) if x >= x1 => z1,
        _ => st.contact_wire_height(x),
    }
}

impl SectionSampler {
    /// Section `sec` of a line whose catenary starts at `start` along the track, sampled at
    /// about `spacing` (every span divided evenly, its supports included).
    fn new(sec: &crate::catenary::model::LineSection, start: f64, spacing: f64) -> Self {
        let g = &sec.geometry;
        let st = &sec.statics;
        let mut local = vec![g.supports[0]];
        let mut support_samples = vec![0];
        for j in 0..g.spans() {
            let (a, l) = (g.supports[j], g.span_length(j));
            let n = ((l / spacing).ceil() as usize).max(1);
            local.extend((1..n).map(|i| a + l * i as f64 / n as f64));
            local.push(g.supports[j + 1]);
            support_samples.push(local.len() - 1);
        }
        let rows = |row: &dyn Fn(f64) -> crate::catenary::fe::NodalRow, xs: &[f64]| {
            PointRows::Nodal(xs.iter().map(|&x| sec.global(row(x))).collect())
        };
        let mesh = &sec.layout.mesh;
        let contact_row = |x: f64| mesh.contact_row(x);
        let messenger_row = |x: f64| mesh.messenger_row(x);
        Self {
            contact: rows(&contact_row, &local),
            messenger: rows(&messenger_row, &local),
            dropper_top: rows(&messenger_row, &st.dropper_x),
            dropper_bottom: rows(&contact_row, &st.dropper_x),
            dropper_heights: st
                .dropper_x
                .iter()
                .zip(&st.dropper_contact_height)
                .map(|(&x, &z)| (st.messenger_height(x), z))
                .collect(),
            first_dropper: sec.first_dropper,
            scene: SceneSection {
                supports: g.supports.iter().map(|x| x + start).collect(),
                contact_static: local.iter().map(|&x| drawn_contact_height(st, x)).collect(),
                messenger_static: local.iter().map(|&x| st.messenger_height(x)).collect(),
                sample_x: local.iter().map(|x| x + start).collect(),
                support_samples,
                dropper_x: st.dropper_x.iter().map(|x| x + start).collect(),
            },
        }
    }

    /// Its shape at the coordinates `eta` with the line's dropper states `slack`.
    fn evaluate(&self, section: usize, eta: &[f64], slack: &[bool]) -> SectionShape {
        let s = &self.scene;
        let uplift = self.contact.evaluate_each(eta);
        let messenger = self.messenger.evaluate_each(eta);
        let top = self.dropper_top.evaluate_each(eta);
        let bottom = self.dropper_bottom.evaluate_each(eta);
        let n = s.dropper_x.len();
        SectionShape {
            section,
            contact_wire: s
                .contact_static
                .iter()
                .zip(&uplift)
                .map(|(z, w)| z + w)
                .collect(),
            messenger: s
                .messenger_static
                .iter()
                .zip(&messenger)
                .map(|(z, w)| z + w)
                .collect(),
            contact_wire_uplift: uplift,
            droppers: s
                .dropper_x
                .iter()
                .zip(&self.dropper_heights)
                .zip(top.iter().zip(&bottom))
                .map(|((&x, &(m, z)), (t, b))| (x, m + t, z + b))
                .collect(),
            slack: slack[self.first_dropper..self.first_dropper + n].to_vec(),
        }
    }
}

impl WireShapes {
    fn new(model: Arc<CatenaryModel>, start: f64, sample_x: Vec<f64>) -> Self {
        Self {
            model,
            start,
            sample_x,
            sampler: std::sync::OnceLock::new(),
            line: Vec::new(),
        }
    }

    /// The sampling of a line (two or more sections) whose catenary starts at `start` along
    /// the track: each section at about `spacing`.
    fn of_line(model: Arc<CatenaryModel>, start: f64, spacing: f64) -> Self {
        let line = model.line().map_or_else(Vec::new, |l| {
            l.sections
                .iter()
                .map(|sec| SectionSampler::new(sec, start, spacing))
                .collect()
        });
        Self {
            model,
            start,
            sample_x: Vec::new(),
            sampler: std::sync::OnceLock::new(),
            line,
        }
    }

    /// A line's shapes at the coordinates `eta`: those of the sections `sections` (each from
    /// its own coordinates, on its own sample points), the other fields empty.
    pub fn evaluate_sections(
        &self,
        eta: &[f64],
        slack: &[bool],
        sections: impl IntoIterator<Item = usize>,
    ) -> CatenarySnapshot {
        CatenarySnapshot {
            contact_wire: Vec::new(),
            messenger: Vec::new(),
            contact_wire_uplift: Vec::new(),
            droppers: Vec::new(),
            slack: Vec::new(),
            sections: sections
                .into_iter()
                .map(|s| self.line[s].evaluate(s, eta, slack))
                .collect(),
        }
    }

    /// The modal rows of the sample points and droppers, computed on first use.
    fn sampler(&self) -> &WireSampler {
        self.sampler.get_or_init(|| {
            let local: Vec<f64> = self.sample_x.iter().map(|x| x - self.start).collect();
            WireSampler::new(&self.model, &local)
        })
    }

    /// The wire shapes at the modal coordinates `eta`, with the droppers' slack flags (a line:
    /// every section).
    pub fn evaluate(&self, eta: &[f64], slack: &[bool]) -> CatenarySnapshot {
        if !self.line.is_empty() {
            return self.evaluate_sections(eta, slack, 0..self.line.len());
        }
        let sp = self.sampler();
        let contact = sp.sample(&sp.contact, eta);
        let messenger = sp.sample(&sp.messenger, eta);
        let top = sp.sample(&sp.dropper_top, eta);
        let bottom = sp.sample(&sp.dropper_bottom, eta);
        CatenarySnapshot {
            contact_wire: self
                .sample_x
                .iter()
                .zip(&contact)
                .map(|(&x, &w)| self.model.contact_reference_height(x - self.start) + w)
                .collect(),
            messenger: self
                .sample_x
                .iter()
                .zip(&messenger)
                .map(|(&x, w)| self.model.messenger_static_height(x - self.start) + w)
                .collect(),
            contact_wire_uplift: contact,
            droppers: sp
                .dropper_x
                .iter()
                .zip(&sp.dropper_heights)
                .zip(top.iter().zip(&bottom))
                .map(|((&x, &(m, z)), (t, b))| (x + self.start, m + t, z + b))
                .collect(),
            slack: slack.to_vec(),
            sections: Vec::new(),
        }
    }
}

/// Rows of the points a snapshot samples, computed once: a snapshot then costs one dot product
/// of length N per point (Ritz: instead of a synthesis of the series, N sines per point) or two
/// reads (FE).
#[derive(Debug, Clone)]
struct WireSampler {
    contact: PointRows,
    messenger: PointRows,
    /// Messenger (top) and contact wire (bottom) at each dropper.
    dropper_top: PointRows,
    dropper_bottom: PointRows,
    /// The droppers' positions and the static heights of their ends (messenger, contact wire).
    dropper_x: Vec<f64>,
    dropper_heights: Vec<(f64, f64)>,
}

impl WireSampler {
    fn new(model: &CatenaryModel, xs: &[f64]) -> Self {
        // On this thread alone: it is the recorder's, at its first snapshot, while the
        // simulation steps.
        let rows = |wire: WireName, xs: &[f64]| -> PointRows {
            let at: Vec<(WireName, f64)> = xs.iter().map(|&x| (wire, x)).collect();
            model.point_rows(&at, true)
        };
        let (dropper_heights, dropper_top, dropper_bottom) = model.dropper_ends();
        Self {
            contact: rows(WireName::ContactWire, xs),
            messenger: rows(WireName::Messenger, xs),
            dropper_top,
            dropper_bottom,
            dropper_x: model.droppers().into_iter().map(|(x, _)| x).collect(),
            dropper_heights,
        }
    }

    fn sample(&self, rows: &PointRows, eta: &[f64]) -> Vec<f64> {
        rows.evaluate_each(eta)
    }
}

/// What a frame needs from subsystem (B) after a step: the base motion of every pantograph, the
/// wheel–rail contacts of the carrier units and, on snapshot steps, the track's snapshot.
///
/// [`Simulation`] keeps the latest one and [`Simulation::frame`] reads (B) only from it, so
/// the frames are the same whether (B) steps on the simulation thread ([`Simulation::step`])
/// or ahead of it on the worker of [`run`]: both build it with [`TrackStep::of`].
#[derive(Debug, Clone, PartialEq)]
struct TrackStep {
    base: Vec<BaseMotion>,
    wheel_rail: Vec<WheelRail>,
    snapshot: Option<TrackSnapshot>,
    /// The Hertz contact's counts so far (none in full contact).
    hertz: Option<WheelRailSummary>,
}

impl TrackStep {
    /// The output of subsystem (B) in its current state, for the units in `carriers`, with
    /// the track's snapshot if `snapshot`.
    fn of(tt: &TrainTrack, carriers: &[usize], snapshot: bool) -> Self {
        let pantographs = tt.model().params().train.pantographs.len();
        Self {
            base: (0..pantographs).map(|p| tt.base_motion(p)).collect(),
            wheel_rail: carriers.iter().flat_map(|&u| tt.wheel_rail(u)).collect(),
            snapshot: snapshot.then(|| tt.snapshot()),
            hertz: tt.state().hertz.as_ref().map(|h| WheelRailSummary {
                losses: h.losses,
                out_of_contact_at_end: h.out_of_contact(),
                max_newton_iterations: h.max_iterations,
                newton_limit: crate::train_track::hertz::NEWTON_MAX_ITERATIONS,
            }),
        }
    }

    /// Without subsystem (B): the pantograph bases do not move and no contact is reported (the
    /// snapshot of the undeformed track is drawn by [`Simulation::frame`]).
    fn still(pantographs: usize) -> Self {
        Self {
            base: vec![BaseMotion::default(); pantographs],
            wheel_rail: Vec::new(),
            snapshot: None,
            hertz: None,
        }
    }
}

/// Whether step `step` carries a spatial snapshot (step 0 always does).
fn snapshot_at(step: u64, snapshot_every: u64) -> bool {
    step.is_multiple_of(snapshot_every)
}

/// The coupled simulation.
#[derive(Debug, Clone)]
pub struct Simulation {
    params: SimulationParams,
    geometry: TrainGeometry,
    /// Subsystem (B), when it is simulated.
    train_track: Option<TrainTrack>,
    /// The beam nodes (drawn also when (B) is not simulated).
    rail_x: Vec<f64>,
    catenary: Option<CatenaryRun>,
    /// The output of (B) at the current step (the frames read (B) only from here).
    track: TrackStep,
    /// The units that carry pantographs, ascending (their wheel–rail contacts are reported).
    carriers: Vec<usize>,
    steps: u64,
    total_steps: u64,
    snapshot_every: u64,
    observer: Observer,
    /// Whether [`run`] steps (B) on a worker thread when both subsystems run.
    pipelined: bool,
    /// (B) already stepping on its worker thread ([`Self::for_run`]).
    head_start: pipeline::HeadStart,
}

impl Simulation {
    /// Builds the subsystems in their initial state. Subsystem (B) is built only when it is
    /// simulated (without it the train geometry alone places the pantographs). The build
    /// flushes subnormal numbers to zero on the calling thread, as the stepping does
    /// ([`crate::solver::fp`]).
    pub fn new(params: &SimulationParams) -> Result<Self, SimulationError> {
        crate::solver::fp::flush_subnormals();
        Self::build(params, None, None, false)
    }

    /// [`Self::new`] for a simulation that is run at once with [`run`]: when (B) will step on
    /// its worker thread ahead of (A) (both subsystems, one-way coupling), the worker starts
    /// as soon as (B) is built, before the catenary model, so (B) steps on the other core while
    /// the model is built (a head start of up to the outputs of
    /// [`pipeline::HEAD_START_BYTES`]). The run is the same bit for bit; stepping the
    /// simulation with [`Self::step`] instead, or turning pipelining off, stops the worker
    /// (its steps are discarded).
    pub fn for_run(params: &SimulationParams) -> Result<Self, SimulationError> {
        crate::solver::fp::flush_subnormals();
        Self::build(params, None, None, true)
    }

    /// [`Self::new`] with the catenary model taken from (or built into) `models`, so that runs
    /// with the same catenary and time step share one.
    pub fn with_models(
        params: &SimulationParams,
        models: &ModelCache,
    ) -> Result<Self, SimulationError> {
        crate::solver::fp::flush_subnormals();
        let catenary = match &params.catenary {
            Some(c) => Some(models.get(&c.params, params.train_track.dt)?),
            None => None,
        };
        Self::from_parts(params, None, catenary)
    }

    /// Builds the simulation around a given subsystem (B), e.g. one built from a chosen state
    /// ([`TrainTrack::from_parts`]); it must have been built from `params.train_track`.
    pub fn with_train_track(
        params: &SimulationParams,
        train_track: TrainTrack,
    ) -> Result<Self, SimulationError> {
        Self::from_parts(params, Some(train_track), None)
    }

    /// Builds the simulation from parts: subsystem (B) (required when `params.track_dynamics`,
    /// ignored otherwise) and, optionally, an already built catenary model (shared by runs with
    /// the same catenary and time step; it must have been built from
    /// `params.catenary`'s parameters and `params.train_track.dt`).
    pub fn from_parts(
        params: &SimulationParams,
        train_track: Option<TrainTrack>,
        catenary_model: Option<Arc<CatenaryModel>>,
    ) -> Result<Self, SimulationError> {
        Self::build(params, train_track, catenary_model, false)
    }

    /// [`Self::from_parts`], with a head start of (B) ([`Self::for_run`]) if `head_start` and
    /// the catenary model is built here.
    fn build(
        params: &SimulationParams,
        train_track: Option<TrainTrack>,
        catenary_model: Option<Arc<CatenaryModel>>,
        head_start: bool,
    ) -> Result<Self, SimulationError> {
        let train_track = if params.track_dynamics {
            match train_track {
                Some(tt) => Some(tt),
                None => Some(TrainTrack::new(&params.train_track)?),
            }
        } else {
            None
        };
        let geometry = train_track
            .as_ref()
            .map_or_else(|| params.geometry(), |tt| tt.model().geometry().clone());
        let track = &params.train_track.track;
        let rail_x = match &train_track {
            Some(tt) => {
                let mesh = tt.model().mesh();
                (0..mesh.nodes()).map(|i| mesh.node_x(i)).collect()
            }
            None => {
                let mesh = TrackMesh::new(track.length, track.element_length, track.ends);
                (0..mesh.nodes()).map(|i| mesh.node_x(i)).collect()
            }
        };
        let dt = params.train_track.dt;
        let speed = params.train_track.train.speed;
        let n_panto = params.train_track.train.pantographs.len();
        let total_steps = params.steps_for(params.duration_with(&geometry));
        let mut carriers: Vec<usize> = params
            .train_track
            .train
            .pantographs
            .iter()
            .map(|m| m.unit)
            .collect();
        carriers.sort_unstable();
        carriers.dedup();
        let track = match &train_track {
            Some(tt) => TrackStep::of(tt, &carriers, true),
            None => TrackStep::still(n_panto),
        };
        let snapshot_every = params.snapshot_every();
        // The head start: (B) steps on its worker while the catenary model is built below.
        let head_start = pipeline::HeadStart::new(match &train_track {
            Some(tt)
                if head_start
                    && params.catenary.is_some()
                    && catenary_model.is_none()
                    && !params.two_way_coupling
                    && total_steps > 0 =>
            {
                let depth = pipeline::head_start_depth(&track, snapshot_every);
                let plan =
                    pipeline::Plan::new(0, total_steps, snapshot_every, carriers.clone(), depth);
                pipeline::Worker::start(tt.clone(), plan)
            }
            _ => None,
        });
        let catenary = match &params.catenary {
            None => None,
            Some(setup) => {
                let placements = params.pantograph_placements(&geometry);
                let model = match catenary_model {
                    Some(m) => m,
                    None => Arc::new(CatenaryModel::new(&setup.params, dt)?),
                };
                let model = CatenaryPantographs::with_model(model, &placements, speed)?;
                let arms: Vec<usize> = model
                    .model()
                    .steady_arm_x()
                    .iter()
                    .enumerate()
                    .filter(|(_, &x)| {
                        x >= setup.evaluation.0 - 1e-9 && x <= setup.evaluation.1 + 1e-9
                    })
                    .map(|(i, _)| i)
                    .collect();
                let sections = model.model().line().map_or(0, |l| l.sections.len());
                let shapes = if sections > 0 {
                    Arc::new(WireShapes::of_line(
                        Arc::clone(model.model()),
                        setup.start,
                        params.wire_sample_spacing,
                    ))
                } else {
                    let length = setup.params.length();
                    let samples = (length / params.wire_sample_spacing).ceil() as usize;
                    let sample_x: Vec<f64> = (0..=samples)
                        .map(|i| setup.start + length * i as f64 / samples as f64)
                        .collect();
                    Arc::new(WireShapes::new(
                        Arc::clone(model.model()),
                        setup.start,
                        sample_x,
                    ))
                };
                let n_arms = arms.len();
                let points = WirePoints::new(
                    model.model(),
                    points::window_points(&setup.params, setup.evaluation.0, setup.evaluation.1),
                );
                let mut last_acceleration = Vec::with_capacity(points.len());
                points.evaluate(&model.state().etadd, &mut last_acceleration);
                Some(CatenaryRun {
                    model,
                    start: setup.start,
                    arms,
                    last_uplift: vec![0.0; n_arms],
                    points,
                    last_acceleration,
                    shapes,
                    moved: vec![false; sections],
                })
            }
        };
        let observer = Observer::new(
            n_panto,
            dt,
            params
                .catenary
                .as_ref()
                .zip(catenary.as_ref())
                .map(|(setup, c)| ObservedCatenary {
                    start: setup.start,
                    evaluation: setup.evaluation,
                    steady_arm_x: c.arm_x(),
                    acceleration_points: c.acceleration_points(),
                }),
        );
        Ok(Self {
            params: params.clone(),
            geometry,
            train_track,
            rail_x,
            catenary,
            track,
            carriers,
            steps: 0,
            total_steps,
            snapshot_every,
            observer,
            pipelined: true,
            head_start,
        })
    }

    /// Keeps the base-motion peaks of the first `seconds` too ([`Observer::initial_peaks`]).
    pub fn with_initial_window(mut self, seconds: f64) -> Self {
        self.observer = self.observer.with_initial_window(seconds);
        self
    }

    /// Takes the contact-force statistics over `from..=to` along the track too
    /// ([`Observer::with_window`]; before the first step).
    pub fn with_statistics_window(mut self, from: f64, to: f64) -> Self {
        self.observer = self.observer.with_window(from, to);
        self
    }

    /// Keeps the traces of `ctsim study`'s comparison recording, a sample every `every` steps
    /// ([`Observer::with_traces`]; before the first step).
    pub fn with_traces(mut self, every: u64) -> Self {
        self.observer = self.observer.with_traces(every);
        self
    }

    /// The parameters.
    pub fn params(&self) -> &SimulationParams {
        &self.params
    }

    /// Where the train is.
    pub fn geometry(&self) -> &TrainGeometry {
        &self.geometry
    }

    /// Chooses whether [`run`] steps subsystem (B) on a worker thread ahead of (A) when both
    /// run (the default) or steps both on the calling thread; the frames are the same either
    /// way. Sequential runs are the reference of the tests and benches of the pipeline.
    pub fn set_pipelined(&mut self, pipelined: bool) {
        self.pipelined = pipelined;
        if !pipelined {
            self.head_start.cancel();
        }
    }

    /// Whether [`run`] would step (B) on a worker thread now: pipelining is on, both
    /// subsystems run and steps are left. A train–track-only run has nothing to overlap (its
    /// frames need only (B)), so it stays on the calling thread.
    fn pipelines(&self) -> bool {
        self.pipelined
            && !self.params.two_way_coupling
            && self.train_track.is_some()
            && self.catenary.is_some()
            && !self.is_finished()
    }

    /// Subsystem (B), when it is simulated, in the state of the last step taken: after
    /// [`run`], whatever ended it, also when (B) ran ahead on the worker thread (it is brought
    /// back to that step). After a numerical error of (B) it is as the failed step left it, as
    /// after a failed [`Self::step`].
    pub fn train_track(&self) -> Option<&TrainTrack> {
        self.train_track.as_ref()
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

    /// What the run has accumulated for its results.
    pub fn observer(&self) -> &Observer {
        &self.observer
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
        Scene {
            name: self.params.name.clone(),
            dt: p.dt,
            speed: p.train.speed,
            track_length: p.track.length,
            rail_x: self.rail_x.clone(),
            segments: p.track.segments.clone(),
            rail_profile: if p.track.profile.is_empty() {
                Vec::new()
            } else {
                self.rail_x
                    .iter()
                    .map(|&x| p.track.profile.at(x).elevation)
                    .collect()
            },
            wheel_rail_hertz: matches!(
                p.train.wheel_rail,
                crate::train_track::params::WheelRailContact::Hertz(_)
            ),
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
                let model = c.model.model();
                let statics = model.statics();
                SceneCatenary {
                    start: c.start,
                    length: catenary_end(&setup.params),
                    supports: if setup.params.line.is_empty() {
                        (0..=setup.params.spans)
                            .map(|s| c.start + s as f64 * setup.params.span_length)
                            .collect()
                    } else {
                        model.supports().iter().map(|x| c.start + x).collect()
                    },
                    uplift_x: c.arm_x(),
                    evaluation: (c.start + setup.evaluation.0, c.start + setup.evaluation.1),
                    acceleration_points: c.acceleration_points(),
                    sample_x: c.shapes.sample_x.clone(),
                    messenger_support_height: statics.system_height,
                    messenger_static: c
                        .shapes
                        .sample_x
                        .iter()
                        .map(|x| model.messenger_static_height(x - c.start))
                        .collect(),
                    sections: c.shapes.line.iter().map(|s| s.scene.clone()).collect(),
                    uplift_sections: model
                        .line()
                        .map_or_else(Vec::new, |l| c.arms.iter().map(|&a| l.arm(a).0).collect()),
                }
            }),
            end: self.params.end,
        }
    }

    /// The current state as a frame (with a snapshot on display-rate steps and at step 0).
    /// Subsystem (B) is read only from the output of its last step, not from the
    /// [`TrainTrack`] (which may be on the worker thread of [`run`]).
    pub fn frame(&self) -> Frame {
        let time = self.time();
        let track = if self.params.track_dynamics {
            self.track.snapshot.clone()
        } else {
            snapshot_at(self.steps, self.snapshot_every).then(|| self.undeformed_track(time))
        };
        let snapshot = track.map(|track| Snapshot {
            rail_deflection: track.rail_deflection,
            units: track.units,
            catenary: self
                .catenary
                .as_ref()
                .map(|c| catenary_snapshot(c, self.steps)),
        });
        Frame {
            step: self.steps,
            time,
            position: self.geometry.leading_pantograph(time),
            pantographs: self.track.base.clone(),
            wheel_rail: self.track.wheel_rail.clone(),
            contact: self
                .catenary
                .as_ref()
                .map_or_else(Vec::new, |c| c.model.pantograph_state().to_vec()),
            uplift: self
                .catenary
                .as_ref()
                .map_or_else(Vec::new, |c| c.last_uplift.clone()),
            wire_acceleration: self
                .catenary
                .as_ref()
                .map_or_else(Vec::new, |c| c.last_acceleration.clone()),
            pantograph_acceleration: self
                .catenary
                .as_ref()
                .map_or_else(Vec::new, |c| c.model.head_and_frame_accelerations()),
            sections_stepped: self
                .catenary
                .as_ref()
                .and_then(|c| c.model.line_stepped())
                .map_or_else(Vec::new, <[bool]>::to_vec),
            snapshot,
        }
    }

    /// Without subsystem (B) the train moves rigidly over an undeformed track.
    fn undeformed_track(&self, time: f64) -> TrackSnapshot {
        TrackSnapshot {
            rail_deflection: vec![0.0; self.rail_x.len()],
            units: (0..self.params.train_track.train.units)
                .map(|u| UnitPose {
                    x: self.geometry.body_centre(u, time),
                    ..UnitPose::default()
                })
                .collect(),
        }
    }

    /// Advances one step, (B) then (A) with the base motion of the new time, and returns its
    /// frame (also taken by the observer). A non-finite state of either subsystem is an error
    /// before any frame of that step exists. Always on the calling thread (only [`run`]
    /// pipelines).
    pub fn step(&mut self) -> Result<Frame, SimulationError> {
        if self.head_start.is_active() {
            // (B) steps here: the worker's steps are not needed.
            self.head_start.cancel();
        }
        if self.params.two_way_coupling {
            if let (Some(tt), Some(c)) = (&mut self.train_track, &self.catenary) {
                tt.set_roof_forces(&roof_forces(&c.model, &self.track.base));
            }
        }
        if let Some(tt) = &mut self.train_track {
            tt.step()?;
            let snapshot = snapshot_at(self.steps + 1, self.snapshot_every);
            self.track = TrackStep::of(tt, &self.carriers, snapshot);
        }
        self.finish_step()
    }

    /// The rest of a step once the output of (B) at the new time is in `self.track`: (A) with
    /// that base motion, the frame, the observer. Shared by [`Self::step`] and the pipelined
    /// loop, so both do the same arithmetic.
    fn finish_step(&mut self) -> Result<Frame, SimulationError> {
        self.steps += 1;
        if let Some(c) = &mut self.catenary {
            let out = c.model.step(&self.track.base)?;
            self.observer
                .observe_dropper_iteration(out.iterations, out.converged);
            c.last_uplift.clear();
            c.model.steady_arm_uplifts(&c.arms, &mut c.last_uplift);
            c.points
                .evaluate(&c.model.state().etadd, &mut c.last_acceleration);
            if let Some(stepped) = c.model.line_stepped() {
                for (m, &s) in c.moved.iter_mut().zip(stepped) {
                    *m |= s;
                }
            }
        }
        let frame = self.frame();
        if frame.snapshot.is_some() {
            if let Some(c) = &mut self.catenary {
                c.moved.fill(false);
            }
        }
        self.observer.observe(&frame);
        Ok(frame)
    }

    /// Leaves out the accelerations of the catenary's wire points (the frames'
    /// `wire_acceleration`, the summary's `accelerations.points`): one dot product of length N
    /// per point and step, which a caller that reports only the contact force and the uplift
    /// (`ctsim validate`) does not need. Nothing in the dynamics reads them, so every other
    /// output is the same bit for bit (tests/wire_accelerations_optional.rs). Before the first
    /// step.
    ///
    /// # Panics
    /// If the simulation has already stepped.
    pub fn without_wire_accelerations(mut self) -> Self {
        assert_eq!(
            self.steps, 0,
            "the wire accelerations are left out before the first step"
        );
        if let Some(c) = &mut self.catenary {
            c.points = WirePoints::new(c.model.model(), Vec::new());
            c.last_acceleration.clear();
        }
        self.observer.leave_out_wire_accelerations();
        self
    }

    /// The summary of the run so far.
    pub fn summary(&self, stop_reason: StopReason, wall_time_s: f64) -> Summary {
        let t = self.time();
        let o = &self.observer;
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
                .zip(o.base_peaks())
                .enumerate()
                .map(|(i, (m, base))| PantographSummary {
                    id: i + 1,
                    unit: m.unit + 1,
                    base: *base,
                    contact_force: o.evaluation_statistics(i),
                })
                .collect(),
            steady_arms: o.steady_arms(),
            dropper_iteration: self.catenary.as_ref().map(|_| DropperIteration {
                unconverged_steps: o.unconverged_dropper_steps(),
                max_iterations: o.max_dropper_iterations(),
                limit: crate::catenary::model::MAX_ITERATIONS,
            }),
            accelerations: o.accelerations(),
            wheel_rail: self.track.hertz,
            viewer_stream: None,
        }
    }
}

impl CatenaryRun {
    /// The track positions of the recorded steady arms.
    fn arm_x(&self) -> Vec<f64> {
        let x = self.model.model().steady_arm_x();
        self.arms.iter().map(|&i| x[i] + self.start).collect()
    }

    /// The points of [`Self::points`] with their positions along the track.
    fn acceleration_points(&self) -> Vec<WirePoint> {
        self.points
            .points()
            .iter()
            .map(|p| WirePoint {
                x: p.x + self.start,
                ..*p
            })
            .collect()
    }
}

/// The downward force of each pantograph on the car roof at its base point [N], from the state
/// of (A) after the last step and the base motion it was driven with: the reaction of the
/// chain's last stage (the frame–base spring and damper of the two-mass pantograph),
/// `−(k_l(y_f − W) + c_l(ẏ_f − Ẇ))` with `y_f` the lowest mass. The static uplift force is
/// constant and part of the static equilibrium, so it does not appear.
pub fn roof_forces(catenary: &CatenaryPantographs, base: &[BaseMotion]) -> Vec<f64> {
    let s = catenary.state();
    base.iter()
        .enumerate()
        .map(|(p, b)| {
            let q = &catenary.placement(p).params;
            let f = catenary.pantograph_dofs(p).end - 1;
            -(q.base_stiffness() * (s.y[f] - b.displacement)
                + q.base_damping() * (s.yd[f] - b.velocity))
        })
        .collect()
}

/// The catenary's shape for a snapshot, heights from the contact wire's registration level.
/// A line's is evaluated here, for the sections stepped since the last snapshot (all of them
/// at step 0): two nodal reads per point, and a copy of the few moved sections' shapes
/// instead of the whole line's coordinates.
fn catenary_snapshot(c: &CatenaryRun, step: u64) -> CatenaryAt {
    if !c.moved.is_empty() {
        let sections = (0..c.moved.len()).filter(|&s| step == 0 || c.moved[s]);
        return CatenaryAt::Shape(c.shapes.evaluate_sections(
            c.model.modal_coordinates(),
            c.model.slack_droppers(),
            sections,
        ));
    }
    CatenaryAt::Modal(ModalSnapshot {
        eta: c.model.modal_coordinates().to_vec(),
        slack: c.model.slack_droppers().to_vec(),
        shapes: Arc::clone(&c.shapes),
    })
}

/// How a [`run`] ended: one value that says why, with the error when there is one.
#[derive(Debug, Clone, PartialEq)]
pub enum RunOutcome {
    /// The end condition was reached.
    Completed,
    /// The stop flag was raised (Ctrl-C).
    Interrupted,
    /// The consumer of the frames went away (the recorder stopped).
    RecorderGone,
    /// A subsystem failed to step (a non-finite state, a singular system).
    NumericalError(SimulationError),
}

impl RunOutcome {
    /// The stop reason of the summary.
    pub fn stop_reason(&self) -> StopReason {
        match self {
            Self::Completed => StopReason::Completed,
            Self::Interrupted => StopReason::Interrupted,
            Self::RecorderGone => StopReason::RecorderGone,
            Self::NumericalError(_) => StopReason::NumericalError,
        }
    }

    /// The error the run stopped on, if any.
    pub fn error(&self) -> Option<&SimulationError> {
        match self {
            Self::NumericalError(e) => Some(e),
            _ => None,
        }
    }
}

/// Steps `sim` to its end condition, emitting the initial frame and one frame per step to
/// `emit`. Stops early when `stop` is raised (checked every step), when `emit` returns false
/// (the consumer is gone), or on a numerical error. Subnormal numbers are flushed to zero on
/// the calling thread ([`crate::solver::fp`]).
///
/// When both subsystems run (and [`Simulation::set_pipelined`] did not turn it off), subsystem
/// (B) steps on a worker thread (`ctsim-train-track`, flushing subnormals too) up to
/// [`TRACK_AHEAD`] steps ahead of (A), handing over its outputs in batches of [`TRACK_BATCH`];
/// (A) steps, the frames are built and the observer fed on the calling thread. The frames, the observer, the outcome and the final state are those of
/// the sequential run, bit for bit: a numerical error of (B) ends the run at the same step with
/// the same error, and after any early stop (interruption, consumer gone, an error of (A))
/// subsystem (B) is brought back to the step of the last frame ([`Simulation::train_track`]).
/// A panic of the worker is resumed on the calling thread.
pub fn run(
    sim: &mut Simulation,
    stop: &AtomicBool,
    mut emit: impl FnMut(Frame) -> bool,
) -> RunOutcome {
    crate::solver::fp::flush_subnormals();
    if sim.steps_taken() == 0 && !emit(sim.frame()) {
        return RunOutcome::RecorderGone;
    }
    if sim.pipelines() {
        if let Some(outcome) = pipeline::run(sim, stop, &mut emit) {
            return outcome;
        }
        // The worker thread could not be started (or stopped sending early): (B) is back in
        // `sim` at the step of the last frame, so the run goes on here.
    }
    run_sequential(sim, stop, &mut emit)
}

/// The rest of [`run`] on the calling thread alone.
fn run_sequential(
    sim: &mut Simulation,
    stop: &AtomicBool,
    emit: &mut impl FnMut(Frame) -> bool,
) -> RunOutcome {
    while !sim.is_finished() {
        if stop.load(Ordering::Relaxed) {
            return RunOutcome::Interrupted;
        }
        match sim.step() {
            Ok(frame) => {
                if !emit(frame) {
                    return RunOutcome::RecorderGone;
                }
            }
            Err(e) => return RunOutcome::NumericalError(e),
        }
    }
    RunOutcome::Completed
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::train_track::params::{DiscontinuityType, Suspension};

    fn small() -> SimulationParams {
        let mut tt = TrainTrackParams::paper(DiscontinuityType::Type1, 100.0, Suspension::TwoStage);
        tt.track.length = 30.0;
        tt.track.segments[1].start = 15.0;
        tt.train.units = 1;
        SimulationParams {
            name: "small".into(),
            train_track: tt,
            track_dynamics: true,
            catenary: None,
            end: EndCondition::Duration(0.01),
            display_rate: 100.0,
            wire_sample_spacing: 2.0,
            two_way_coupling: false,
        }
    }

    #[test]
    fn a_consumer_that_goes_away_stops_the_run_as_recorder_gone() {
        let mut sim = Simulation::new(&small()).unwrap();
        let mut frames = 0;
        let outcome = run(&mut sim, &AtomicBool::new(false), |_| {
            frames += 1;
            frames < 5
        });
        assert_eq!(outcome, RunOutcome::RecorderGone);
        assert_eq!(outcome.stop_reason(), StopReason::RecorderGone);
        assert!(outcome.error().is_none());
        // The initial frame and four steps were emitted; the fifth frame was refused.
        assert_eq!(sim.steps_taken(), 4);
    }

    #[test]
    fn the_simulation_thread_steps_with_subnormals_flushed() {
        let sim = Simulation::new(&small()).unwrap();
        let flushed = std::sync::Arc::new(AtomicBool::new(true));
        let seen = flushed.clone();
        let handle = spawn(
            sim,
            std::sync::Arc::new(AtomicBool::new(false)),
            std::sync::Arc::new(std::sync::atomic::AtomicU64::new(0)),
            move |_| {
                if !crate::solver::fp::subnormals_flushed() {
                    seen.store(false, Ordering::Relaxed);
                }
                true
            },
        )
        .unwrap();
        let (_, outcome, _) = handle.join().unwrap();
        assert_eq!(outcome, RunOutcome::Completed);
        #[cfg(target_arch = "x86_64")]
        assert!(flushed.load(Ordering::Relaxed));
    }

    #[test]
    fn a_raised_stop_flag_interrupts_before_the_next_step() {
        let mut sim = Simulation::new(&small()).unwrap();
        let outcome = run(&mut sim, &AtomicBool::new(true), |_| true);
        assert_eq!(outcome, RunOutcome::Interrupted);
        assert_eq!(sim.steps_taken(), 0);
    }

    #[test]
    fn without_track_dynamics_no_track_model_is_built() {
        let mut p = small();
        p.track_dynamics = false;
        let sim = Simulation::new(&p).unwrap();
        assert!(sim.train_track().is_none());
        // The pantograph still starts over the leading bogie, and the track is still drawn.
        assert_eq!(sim.frame().position, -1.25);
        assert_eq!(sim.scene().rail_x.len(), 121);
    }
}
