//! What a run will take, estimated from valid parameters before anything is built: the peak
//! memory (so that `ctsim run` can refuse a scenario that would not fit before it allocates) and
//! the wall time (an estimate, and labelled so). Closed forms only, like [`super::derived`].
//!
//! **Memory** is what the run holds at its peak, each part from the sizes of what is built
//! (see [`ResourceEstimate`]):
//! * subsystem (B), the track: the mesh, the three banded matrices, the Newmark effective
//!   matrix and its two factorisations, the band product of the right-hand side, the state —
//!   each O(n·b) for n beam DOFs and the half-bandwidth b = 3 — and the band of the inverse
//!   of the effective matrix ([`crate::solver::inverse_band`]), O(n·k), whose columns the
//!   build holds once more before packing them. Its half-width k is estimated from the decay
//!   length of the beam's Green's function under the effective "foundation"
//!   ([`inverse_half_width`]);
//! * subsystem (A), the catenary: [`crate::catenary::model::memory_estimate`] (the modal matrix
//!   and the contact-point table, O(N²) in the N Ritz coordinates), and as much again while it
//!   is built (its work matrices);
//! * the per-step data kept for the statistics: the observer's contact-force streams and its
//!   band-limited acceleration streams (every point of the evaluation window and every
//!   pantograph's head and frame, in each band), bounded
//!   ([`ContactForceStream::memory_bytes`], [`BandStream::memory_bytes`]), whatever the
//!   duration;
//! * with a recording, the frames and spatial snapshots the recorder's channel holds when it
//!   is full, with a sink that stalls ([`CHANNEL_CAPACITY`] batches of [`FRAME_BATCH`] frames)
//!   and (B)'s steps ahead of them ([`TRACK_AHEAD`]);
//! * when (B) runs ahead of (A), the outputs of (B) it may queue while the catenary model is
//!   built ([`HEAD_START_BYTES`], `Simulation::for_run`);
//! * the process itself ([`PROCESS_BYTES`]).
//!
//! The peak ([`ResourceEstimate::peak_bytes`]) is the process and the models plus the largest of
//! what the builds need besides and what the run keeps and queues (the builds' work memory is
//! freed before the run). Each part is an upper bound: on the default scenario the estimate is
//! 163 MB against 130 MB measured (peak resident set), on 20 km of track 0.94 GB against
//! 0.37 GB (the recording queue's bound dominates: the recorder keeps up, the channel stays
//! nearly empty), on 2 km of 2 cm elements 5.96 GB against 5.50 GB.
//!
//! **Time** uses the per-step and per-DOF costs measured on the development machine
//! (docs/performance.md, the constants below): the catenary build O(N³), the track build O(n) times
//! the solve window of the inverse's columns ([`solve_window`]), the steps of (B), of (A) and
//! of the recorder, which run on their own threads and share the cores. It is as good as the
//! machine is like that one: there, 0.82 s for the default against 0.76–0.86 s measured, 3.3 s
//! for `en50318_300kmh` (2400 coordinates) against 2.39 s. A head start of (B) ([`HEAD_START_BYTES`]) overlaps
//! the catenary build with (B)'s steps on the other core.

use std::mem::size_of;

use crate::catenary::points::most_moving_points;
use crate::catenary::PantographState;
use crate::recording::{CHANNEL_CAPACITY, FRAME_BATCH};
use crate::report::statistics::{BandStream, ContactForceStream, ACCELERATION_BANDS_HZ, FILTER_HZ};
use crate::simulation::{
    Frame, SimulationParams, Snapshot, UnitPose, WheelRail, HEAD_START_BYTES, TRACK_AHEAD,
    TRACK_BATCH,
};

use crate::solver::inverse_band::{TRUNCATION, WINDOW_GUARD};
use crate::train_track::beam::TrackMesh;
use crate::train_track::vehicle::WHEELSETS;

/// Memory of the process before any model is built: the code, the Rerun SDK and its threads
/// [bytes] (the peak resident set of a run of a small train–track scenario, 0.1 s of one unit
/// on 60 m, is 16 MB on the development machine; rounded up).
pub const PROCESS_BYTES: u64 = 20_000_000;

/// The catenary build, `a·N² + b·N³` in the Ritz coordinates N, fitted to the builds of
/// symmetric sections measured on the development machine (docs/performance.md: 1200
/// coordinates 0.21 s, 2400 1.04 s, 4800 5.8 s): the O(N²) part (assembly, modal rows, the
/// FFT table) [s per N²] ...
pub const CATENARY_BUILD_S_PER_N2: f64 = 1.1e-7;
/// ... and the eigen-solver's O(N³) [s per N³], four times this for a section that is not
/// symmetric about its centre (solved whole, docs/model.md §3.5).
pub const CATENARY_BUILD_S_PER_N3: f64 = 2.9e-11;

/// The catenary step: 8.0 µs on the default catenary, O(N·(droppers + contacts)): 1200
/// coordinates, 45 droppers, one contact (docs/performance.md) [s per coordinate and per
/// dropper or contact]. At 2400 coordinates and 90 droppers it gives 32 µs against 25 µs
/// measured (only the droppers near the pantographs are judged in every step).
pub const CATENARY_STEP_S: f64 = 8.0e-6 / (1200.0 * 46.0);

/// The FE catenary's step per coordinate (both wires) [s]: 44.3 µs for 20 spans of the
/// EN 50318 catenary at 0.25 m (9579 coordinates, two pantographs, the band damping;
/// docs/performance.md, `cargo bench --bench scaling -- fe_step`), linear in the coordinates.
pub const FE_STEP_S_PER_COORDINATE: f64 = 44.3e-6 / 9579.0;

/// The FE catenary's build per coordinate [s]: 36.5 ms for the same section (`cargo bench
/// --bench scaling -- build/fe`), linear.
pub const FE_BUILD_S_PER_COORDINATE: f64 = 36.5e-3 / 9579.0;

/// The track build: 0.34 s for 10 km of 0.25 m elements (79 998 DOFs), linear in the length
/// (docs/performance.md) [s per DOF], at the solve window of the paper's track; the columns
/// of the inverse are solved in windows ([`solve_window`]) and cost in proportion to them.
pub const TRACK_BUILD_S_PER_DOF: f64 = 0.34 / 79_998.0;

/// The first half-width of the windows in which the track build solves the columns of the
/// inverse [DOFs] (`inverse_band`'s initial window, doubled until the column has decayed below
/// [`WINDOW_GUARD`] at both ends).
pub const TRACK_BUILD_WINDOW: usize = 128;

/// The track step: 26.7 µs with 8 units at 100 m/s on the paper's 300 m track (31 µs on 1, 3
/// and 10 km: only the active region around the train is solved), growing with the beam DOFs under
/// the train: 8 units of 25 m on 0.25 m elements are 1600 (docs/performance.md,
/// `cargo bench --bench scaling -- track_step`) [s per DOF under the train].
pub const TRACK_STEP_S_PER_DOF: f64 = 26.7e-6 / 1600.0;

/// The recorder's processor time per step on the default scenario, all its threads, the
/// snapshots' wire shapes included (docs/performance.md, `cargo bench --bench coupled --
/// recorder_run`) [s]: 6.1 µs measured with the snapshot rows sent row by row, times 0.63,
/// the processor time of the rows in columns over that of the rows, both benched in turn.
pub const RECORDER_STEP_S: f64 = 3.9e-6;

/// The estimate of one run. Memory in bytes: what stays for the run, and what the builds need
/// besides (freed before the run's queues fill).
#[derive(Debug, Clone, PartialEq)]
pub struct ResourceEstimate {
    /// Beam DOFs of (B) (0 when (B) is not simulated).
    pub beam_dofs: usize,
    /// The half-width of the band of the inverse assumed for (B) [DOFs].
    pub inverse_half_width: usize,
    /// Subsystem (B) as built, or, without (B), the drawn track (mesh and node positions).
    pub track_bytes: u64,
    /// What the build of (B) needs besides.
    pub track_build_bytes: u64,
    /// Ritz coordinates of (A) (0 without it, or with the FE method).
    pub ritz_coordinates: usize,
    /// FE coordinates of (A) (0 without it, or with the Ritz method).
    pub fe_coordinates: usize,
    /// The model of (A) ([`crate::catenary::model::memory_estimate`], or
    /// [`crate::catenary::fe::memory_estimate`]).
    pub catenary_bytes: u64,
    /// What the build of (A) needs besides (the Ritz model: about as much again, its work
    /// matrices).
    pub catenary_build_bytes: u64,
    /// The per-step data kept for the statistics (bounded in the duration).
    pub kept_bytes: u64,
    /// Frames and snapshots the recorder's channel holds when full, with a sink that stalls
    /// (0 without a recording).
    pub recording_bytes: u64,
    /// The outputs of (B) a head start may queue while the catenary model is built
    /// ([`HEAD_START_BYTES`]; 0 when (B) does not run ahead of (A)).
    pub head_start_bytes: u64,
    /// The process before the models ([`PROCESS_BYTES`]).
    pub process_bytes: u64,
    /// Time steps.
    pub steps: u64,
    /// Estimated build time of the models [s].
    pub build_s: f64,
    /// Estimated wall time per step, the threads sharing the cores [s].
    pub step_s: f64,
    /// The part of the catenary build that (B) steps through on the other core (a head
    /// start, [`crate::simulation::Simulation::for_run`]) [s].
    pub overlapped_build_s: f64,
}

impl ResourceEstimate {
    /// The estimated peak memory of the run [bytes]: the process and the models, plus the
    /// larger of what their builds need besides and what the run keeps and queues.
    pub fn peak_bytes(&self) -> u64 {
        self.process_bytes
            + self.track_bytes
            + self.catenary_bytes
            + self.head_start_bytes
            + self
                .track_build_bytes
                .max(self.catenary_build_bytes)
                .max(self.kept_bytes + self.recording_bytes)
    }

    /// The estimated wall time of the run: the builds and the steps, less the part of the
    /// catenary build that (B)'s steps overlap [s].
    pub fn wall_s(&self) -> f64 {
        self.build_s + self.steps as f64 * self.step_s - self.overlapped_build_s
    }
}

/// The decay length of the inverse of the track's Newmark effective matrix
/// `A = a0·M + a1·C + K` (a0 = 4/dt², a1 = 2/dt) on the segment where it is longest: the
/// characteristic length `(4·EI'/k')^¼` of a beam of bending stiffness `EI' = EI·(1 + a1·τ)`
/// (the Kelvin–Voigt damping adds to the bending) on a foundation `k' = a0·m + a1·c + k`
/// (the mass dominates: 0.19 m on the paper's track at dt = 1e-4 s) [m].
pub fn inverse_decay_length(p: &SimulationParams) -> f64 {
    let tt = &p.train_track;
    let rail = &tt.track.rail;
    let (a0, a1) = (4.0 / (tt.dt * tt.dt), 2.0 / tt.dt);
    let ei = rail.bending_stiffness * (1.0 + a1 * rail.retardation_time);
    tt.track
        .segments
        .iter()
        .map(|s| {
            let k = a0 * rail.mass_per_length + a1 * s.damping + s.stiffness;
            (4.0 * ei / k).powf(0.25)
        })
        .fold(0.0, f64::max)
}

/// How far from its diagonal a column of the inverse stays above `threshold` (scaled as
/// `inverse_band` scales it) [DOFs], at most n − 1. The column decays like the
/// beam-on-foundation Green's function, `G(x) = G(0)·e^(−x/ℓ)·(cos + sin)(x/ℓ)`,
/// |…| ≤ √2·G(0)·e^(−x/ℓ), with ℓ = [`inverse_decay_length`] and `G(0) = 1/(2k'ℓ)`; scaled by
/// the deflection diagonal `A_cc = 24EI'/h³ + a0·m·h·312/420` (bending and mass of the two
/// elements at a node), it is above `threshold` up to `x = ℓ·ln(√2·A_cc·G(0) / threshold)`.
/// Two DOFs per node, and three for the rotations at the ends.
fn band_reach(p: &SimulationParams, threshold: f64) -> usize {
    let tt = &p.train_track;
    let track = &tt.track;
    let elements = TrackMesh::element_count(track.length, track.element_length);
    let n = TrackMesh::dof_count(elements, track.ends);
    let h = track.length / elements as f64;
    let rail = &track.rail;
    let a0 = 4.0 / (tt.dt * tt.dt);
    let ei = rail.bending_stiffness * (1.0 + 2.0 / tt.dt * rail.retardation_time);
    let ell = inverse_decay_length(p);
    let k_eff = 4.0 * ei / ell.powi(4);
    let diagonal = 24.0 * ei / (h * h * h) + a0 * rail.mass_per_length * h * 312.0 / 420.0;
    let g0 = 1.0 / (2.0 * k_eff * ell);
    let reach = ell * (2f64.sqrt() * diagonal * g0 / threshold).max(1.0).ln();
    let k = 2.0 * (reach / h).ceil() + 3.0;
    (k.min(n.saturating_sub(1) as f64)) as usize
}

/// The half-width of the band of the inverse that `inverse_band` keeps (its entries above
/// [`TRUNCATION`]), estimated [DOFs]. The tests compare it with the models built: a few DOFs
/// wider (65 against 61 on the paper's track).
pub fn inverse_half_width(p: &SimulationParams) -> usize {
    band_reach(p, TRUNCATION)
}

/// The half-width of the windows the build solves the columns of the inverse in [DOFs]:
/// [`TRACK_BUILD_WINDOW`], doubled until the column is below [`WINDOW_GUARD`] at its ends.
pub fn solve_window(p: &SimulationParams) -> usize {
    let reach = band_reach(p, WINDOW_GUARD);
    let mut half = TRACK_BUILD_WINDOW;
    while half < reach {
        half *= 2;
    }
    half
}

/// Bytes per beam DOF of (B) as built, for the band half-width `k`: the mesh 16, the three
/// matrices 3 × 32, the effective matrix's plain and split factors 72 each, the band product
/// of the right-hand side 64, the state and work vectors 48, the node positions 4, and the
/// band of the inverse `8·(2k + 1)`.
fn track_bytes_per_dof(k: u64) -> u64 {
    16 + 3 * 32 + 2 * 72 + 64 + 48 + 4 + 8 * (2 * k + 1)
}

/// Bytes per beam DOF the build of (B) needs besides: the effective matrix and its
/// intermediate 64, the split factor's copies 32, the diagonal 8, and the columns of the
/// inverse before they are packed, `8·(2k + 1)` and 48 of bookkeeping.
fn track_build_bytes_per_dof(k: u64) -> u64 {
    64 + 32 + 8 + 8 * (2 * k + 1) + 48
}

/// Bytes of one spatial snapshot in flight: the rail deflection at every node, the unit poses
/// and, with (A), the catenary's modal state (its N coordinates and the droppers' slack flags;
/// the recorder evaluates the wire shapes from it, one snapshot at a time).
fn snapshot_bytes(p: &SimulationParams, nodes: usize) -> u64 {
    let units = p.train_track.train.units;
    let mut bytes = size_of::<Snapshot>() + 8 * nodes + units * size_of::<UnitPose>();
    if let Some(c) = &p.catenary {
        let cp = &c.params;
        let coordinates = cp.coordinates();
        let droppers = cp.spans * cp.droppers.positions.len();
        bytes += 8 * coordinates + droppers;
    }
    bytes as u64
}

/// Bytes of the frames and snapshots in flight to the recorder when its channel is full:
/// [`CHANNEL_CAPACITY`] batches of [`FRAME_BATCH`] frames, the batch being filled and the one
/// being written, and (B)'s steps ahead ([`TRACK_AHEAD`], [`TRACK_BATCH`]); a snapshot every
/// `snapshot_every` steps, at least one per batch where a batch spans one.
fn recording_bytes(p: &SimulationParams, nodes: usize) -> u64 {
    let tt = &p.train_track;
    let pantographs = tt.train.pantographs.len();
    let batches = (CHANNEL_CAPACITY + 2) as u64;
    let frames = batches * FRAME_BATCH as u64 + (TRACK_AHEAD + TRACK_BATCH) as u64;
    let every = p.snapshot_every().max(1);
    let snapshots = (frames / every + batches).min(batches * (FRAME_BATCH as u64).div_ceil(every));
    let carriers = pantographs.min(tt.train.units);
    let arms = p
        .catenary
        .as_ref()
        .map_or(0, |c| c.params.spans.saturating_sub(1));
    // The accelerations: at most 3 points per span (steady arm, contact wire and messenger at
    // mid-span) and each pantograph's head and frame.
    let points = p.catenary.as_ref().map_or(0, |c| 3 * c.params.spans);
    let frame = size_of::<Frame>()
        + pantographs * (size_of::<crate::coupling::BaseMotion>() + size_of::<PantographState>())
        + carriers * WHEELSETS * size_of::<WheelRail>()
        + 8 * arms
        + 8 * points
        + p.catenary.as_ref().map_or(0, |_| 16 * pantographs);
    frames * frame as u64 + snapshots * snapshot_bytes(p, nodes)
}

/// Estimates the run of `p`, with or without a recording, its threads sharing `cores` cores.
pub fn estimate(p: &SimulationParams, recording: bool, cores: usize) -> ResourceEstimate {
    let tt = &p.train_track;
    let track = &tt.track;
    let elements = TrackMesh::element_count(track.length, track.element_length);
    let nodes = elements + 1;
    let n = TrackMesh::dof_count(elements, track.ends);
    let h = track.length / elements as f64;
    let pantographs = tt.train.pantographs.len();
    // How far the contact points spread along the line [m].
    let spread = p.geometry().pantograph_spread();
    let (beam_dofs, k, track_bytes, track_build_bytes) = if p.track_dynamics {
        let k = inverse_half_width(p);
        let n64 = n as u64;
        (
            n,
            k,
            n64 * track_bytes_per_dof(k as u64),
            n64 * track_build_bytes_per_dof(k as u64),
        )
    } else {
        // Only drawn: the mesh and the node positions.
        (0, 0, 40 * nodes as u64, 0)
    };
    let mut fe_coordinates = 0;
    let mut catenary_build_bytes = 0;
    let (coordinates, catenary_bytes, catenary_step_s, catenary_build_s) = match &p.catenary {
        None => (0, 0, 0.0, 0.0),
        Some(c) if c.params.fe().is_some() => {
            let cp = &c.params;
            let fe = cp.fe().expect("checked");
            // A line holds the matrices of the sections near the train only.
            let n = crate::catenary::fe::stepped_coordinates(cp, fe.element_length, spread);
            let band = if fe.contact_wire_bending_stiffness > 0.0 {
                4
            } else {
                2
            };
            let k = crate::catenary::fe::inverse_half_width(cp, fe.element_length, tt.dt);
            let band_damping = matches!(fe.damping, crate::catenary::FeDamping::Band(_))
                && cp
                    .contact_wire
                    .damping_ratio
                    .max(cp.messenger.damping_ratio)
                    > 0.0;
            let (bytes, build) = crate::catenary::fe::memory_estimate(n, band, k, band_damping);
            fe_coordinates = n;
            catenary_build_bytes = build;
            (
                0,
                bytes,
                FE_STEP_S_PER_COORDINATE * n as f64,
                FE_BUILD_S_PER_COORDINATE * n as f64,
            )
        }
        Some(c) => {
            let cp = &c.params;
            let contact_terms = cp.spans * cp.terms_per_span;
            let messenger_terms = cp.spans * cp.messenger_terms_per_span;
            let coordinates = contact_terms + messenger_terms;
            let droppers = cp.spans * cp.droppers.positions.len();
            let n = coordinates as f64;
            catenary_build_bytes = crate::catenary::model::memory_estimate(
                contact_terms,
                messenger_terms,
                cp.mirror_symmetric(),
            );
            (
                coordinates,
                crate::catenary::model::memory_estimate(
                    contact_terms,
                    messenger_terms,
                    cp.mirror_symmetric(),
                ),
                CATENARY_STEP_S * n * (droppers + pantographs) as f64,
                CATENARY_BUILD_S_PER_N2 * n * n
                    + CATENARY_BUILD_S_PER_N3
                        * n
                        * n
                        * n
                        * if cp.mirror_symmetric() { 1.0 } else { 4.0 },
            )
        }
    };
    let kept_bytes = match &p.catenary {
        Some(c) => {
            // The contact force of each pantograph; the band-limited accelerations of each
            // point of the window and of each pantograph's head and frame.
            let points = most_moving_points(&c.params, c.evaluation.0, c.evaluation.1, spread);
            pantographs as u64 * ContactForceStream::new(tt.dt, FILTER_HZ).memory_bytes()
                + (points + 2 * pantographs) as u64
                    * BandStream::memory_bytes(tt.dt, &ACCELERATION_BANDS_HZ)
        }
        None => 0,
    };
    // Seconds per step of each thread: (B), the simulation thread ((A), the frame, the
    // observer), the recorder; they share the cores.
    let track_step_s = if p.track_dynamics {
        let under = (tt.train.units as f64 * tt.train.vehicle.car_length).min(track.length);
        TRACK_STEP_S_PER_DOF * 2.0 * under / h
    } else {
        0.0
    };
    let threads = [
        track_step_s,
        catenary_step_s,
        if recording { RECORDER_STEP_S } else { 0.0 },
    ];
    let busiest = threads.iter().copied().fold(0.0, f64::max);
    let step_s = busiest.max(threads.iter().sum::<f64>() / cores.max(1) as f64);
    // A head start: (B) steps on the other core while the catenary model is built (mostly on
    // one core), up to the time the rest of the run could wait for it: the steps cost the
    // slower of (B) and the others, so (B) can run ahead by the difference of the two.
    let head_start = p.track_dynamics && p.catenary.is_some() && !p.two_way_coupling;
    let steps = p.steps_for(p.duration());
    let overlapped_build_s = if head_start && cores >= 2 {
        let others = threads[1..].iter().copied().fold(0.0, f64::max);
        catenary_build_s.min(steps as f64 * (step_s - others).max(0.0))
    } else {
        0.0
    };
    let head_start_bytes = if head_start {
        let every = p.snapshot_every().max(1);
        // An output's fixed part is smaller than a frame's.
        let per_step = size_of::<Frame>() as u64
            + (pantographs.min(tt.train.units) * WHEELSETS * size_of::<WheelRail>()) as u64
            + snapshot_bytes(p, nodes) / every;
        HEAD_START_BYTES.min(steps * per_step)
    } else {
        0
    };
    let track_build_s = if p.track_dynamics {
        let window = |p: &SimulationParams| (2 * solve_window(p) + 1) as f64;
        TRACK_BUILD_S_PER_DOF * n as f64 * window(p) / window(&reference_track(p))
    } else {
        0.0
    };
    ResourceEstimate {
        beam_dofs,
        inverse_half_width: k,
        track_bytes,
        track_build_bytes,
        ritz_coordinates: coordinates,
        fe_coordinates,
        catenary_build_bytes,
        catenary_bytes,
        kept_bytes,
        recording_bytes: if recording {
            recording_bytes(p, nodes)
        } else {
            0
        },
        head_start_bytes,
        process_bytes: PROCESS_BYTES,
        steps,
        build_s: catenary_build_s + track_build_s,
        step_s,
        overlapped_build_s,
    }
}

/// `p` on the track whose build was measured ([`TRACK_BUILD_S_PER_DOF`]): the paper's, with
/// 0.25 m elements, at dt = 1e-4 s.
fn reference_track(p: &SimulationParams) -> SimulationParams {
    use crate::train_track::params::{DiscontinuityType, TrackParams};
    let mut r = p.clone();
    r.train_track.track = TrackParams::paper(DiscontinuityType::Type1);
    r.train_track.dt = 1e-4;
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{load_builtin, BUILTINS};
    use crate::train_track::TrainTrackModel;

    use crate::scenario::test_params as params;

    fn builtin(name: &str) -> SimulationParams {
        load_builtin(BUILTINS.iter().find(|b| b.name == name).unwrap())
            .unwrap()
            .params
    }

    /// The band of the inverse estimated before the build against the one the build finds:
    /// never narrower (the memory is not under-estimated), and not much wider.
    #[test]
    fn the_inverse_band_estimate_bounds_the_built_one_closely() {
        for (h, dt) in [
            (0.25, 1e-4),
            (0.1, 1e-4),
            (0.05, 1e-4),
            (0.5, 1e-4),
            (0.25, 1e-3),
            (0.02, 5e-5),
        ] {
            let p = params(&format!(
                "[run]\nsubsystems = \"train_track_only\"\nend = \"duration\"\nduration_s = 0.01\n\
                 dt_s = {dt}\n[track]\nlength_m = 40\nelement_length_m = {h}\nstep_at_m = 20\n\
                 [train]\nunits = 1\n"
            ));
            let built = TrainTrackModel::new(&p.train_track)
                .unwrap()
                .inverse_half_width();
            let estimated = inverse_half_width(&p);
            assert!(
                estimated >= built && estimated as f64 <= 1.25 * built as f64 + 8.0,
                "h = {h} m, dt = {dt} s: estimated {estimated}, built {built}"
            );
        }
    }

    #[test]
    fn mesh_sizes_without_the_mesh_are_the_mesh_s() {
        use crate::train_track::params::BeamEnds;
        for (l, h) in [(300.0, 0.25), (10.0, 0.3), (1.0, 0.6)] {
            for ends in [BeamEnds::Clamped, BeamEnds::SimplySupported] {
                let m = TrackMesh::new(l, h, ends);
                let e = TrackMesh::element_count(l, h);
                assert_eq!((e, TrackMesh::dof_count(e, ends)), (m.elements(), m.dofs()));
            }
        }
    }

    /// 100 km of 1 mm elements (2e8 DOFs) once passed `check` and aborted `run` on a failed
    /// allocation (docs/limits.md). Its estimate is far beyond any machine, and it is
    /// computed without building.
    #[test]
    fn a_track_of_two_hundred_million_dofs_is_estimated_beyond_any_machine() {
        let p = params("[track]\nlength_m = 100000\nelement_length_m = 0.001\n");
        let e = estimate(&p, true, 2);
        assert_eq!(e.beam_dofs, 199_999_998);
        assert!(e.peak_bytes() > 100_000_000_000_000, "{e:?}");
        assert!(e.inverse_half_width > 10_000, "{e:?}");
    }

    /// The default: the parts and the time against the measurements (131 MB peak resident set;
    /// 0.76 s wall on the 2-core machine, docs/performance.md): an upper estimate of the
    /// memory, not above 1.5 times it; the time within a factor of 1.5.
    #[test]
    fn the_default_estimate_is_near_what_was_measured() {
        let e = estimate(&builtin("default"), true, 2);
        assert_eq!(
            (e.beam_dofs, e.ritz_coordinates, e.steps),
            (2398, 1200, 30125)
        );
        let peak = e.peak_bytes() as f64;
        assert!((131e6..1.5 * 131e6).contains(&peak), "{peak:e} {e:?}");
        assert!((0.76 / 1.5..0.76 * 1.5).contains(&e.wall_s()), "{e:?}");
        // Without (B) the track is only drawn; without a recording nothing is queued.
        let r = estimate(&builtin("paper_reference_v100"), false, 2);
        assert_eq!((r.beam_dofs, r.recording_bytes), (0, 0));
        assert!(r.track_bytes < 1_000_000);
    }

    #[test]
    fn the_kept_data_does_not_grow_with_the_duration() {
        let minute = estimate(
            &params("[run]\nend = \"duration\"\nduration_s = 60\n"),
            true,
            2,
        );
        let hour = estimate(
            &params("[run]\nend = \"duration\"\nduration_s = 3600\n"),
            true,
            2,
        );
        assert_eq!(minute.peak_bytes(), hour.peak_bytes());
        assert_eq!(hour.steps, 60 * minute.steps);
    }
}
