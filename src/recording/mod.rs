//! The recording: the only module that imports `rerun` (pinned 0.36.3).
//!
//! A run opens a [`rerun::RecordingStream`] for a [`Sink`] with [`open_stream`] (application id
//! `ctsim`, recording name = scenario name, the [default blueprint](blueprint::blueprint_messages)
//! embedded and active, no `log_time` timeline so that two runs give the same data), then hands
//! it to the recorder thread with [`spawn_recorder`]. The simulation sends
//! [`RecorderMsg::Frame`]s through the bounded channel of [`recorder_channel`] and a
//! [`RecorderMsg::Finish`] with the summary at the end; dropping the sender instead (Ctrl-C, a
//! numerical error) also ends the recording cleanly. [`RecorderHandle::join`] returns when the
//! stream is closed and a saved file is complete (footer written).
//!
//! ```no_run
//! # fn demo(scene: ctsim::simulation::Scene, toml: String,
//! #         frames: Vec<ctsim::simulation::Frame>, summary: ctsim::report::Summary)
//! #         -> Result<(), ctsim::recording::RecordingError> {
//! use ctsim::recording::*;
//! let rec = open_stream(&Sink::Save("run.rrd".into()), &scene)?;
//! let (tx, rx) = recorder_channel();
//! let recorder = spawn_recorder(rec, scene, toml, RecorderConfig::default(), rx)?;
//! for frame in frames {
//!     if tx.send(RecorderMsg::Frame(frame)).is_err() {
//!         break; // the recorder stopped on an error; join() says which
//!     }
//! }
//! tx.send(RecorderMsg::Finish(summary)).ok();
//! let stats = recorder.join()?;
//! # Ok(()) }
//! ```
//!
//! # What a recording holds (the contract of docs/recording.md)
//!
//! * Timelines `sim_time` (duration), `step` (sequence) and `position` (sequence, the leading
//!   pantograph's position along the section in mm) on every temporal row.
//! * Static: `world` (view coordinates, z up), `scenario` (the TOML text), `summary` (markdown
//!   results, at the end), the recording properties `inputs` (with the end condition the run
//!   ran with), `results` and `ctsim` (the version and build, [`crate::build_info`]).
//!
//! [`reader`] reads a recording back, [`compare`] compares two (`ctsim info`, `ctsim compare`,
//! `ctsim run FILE.rrd`).
//! * Time series at the steps of their [`SeriesRates`] (every step or every n-th):
//!   `plots/pantograph_base/pantograph_<p>/{displacement [mm], velocity [m/s],
//!   acceleration [m/s²]}`, `plots/wheel_rail/unit_<u>_axle_<a>/{contact_force [kN],
//!   rail_deflection [mm]}` and, with the catenary, `plots/pantograph_masses/pantograph_<p>/
//!   mass_<i>` [mm] (each mass of the pantograph's chain), each with a static `SeriesLines`
//!   naming it with its unit.
//! * Every snapshot: `world/track/rail` and the poses of `world/train/unit_<u>/{body,
//!   bogie_<b>, wheelset_<w>}` and `world/pantograph_<p>/frame`, whose meshes
//!   ([`assets`], the files of `assets/`) are static `Asset3D`s; static
//!   `world/track/foundation` in muted colours by stiffness and `world/track/foundation_steps`
//!   labelling each step. Dynamic motion is exaggerated by [`RecorderConfig::exaggeration`].
//! * With subsystem (A): the series `plots/contact_force/pantograph_<p>` [N] and
//!   `plots/uplift/steady_arm_<x>m` [mm] (x in whole metres along the track); every snapshot
//!   `world/catenary/{messenger, contact_wire, droppers}` (slack droppers red, thick, class id
//!   [`scene3d::DROPPER_SLACK`]), the head `world/pantograph_<p>/head` at the contact point
//!   and the frame reaching up to it; static `world/catenary/supports`. The catenary's dynamic
//!   motion is exaggerated by [`RecorderConfig::catenary_exaggeration`]. Each contact loss
//!   (force ≤ 0 under the wire) logs a WARN `TextLog` at `events/contact_loss` when it starts
//!   and an INFO one when contact is regained, with the positions, and a point on
//!   `plots/contact_force/pantograph_<p>/loss`. The summary document and the `results`
//!   property carry the contact-force statistics, the loss events and the steady-arm uplifts.

pub mod assets;
pub mod blueprint;
mod chunks;
pub mod compare;
pub mod glb;
pub mod paths;
pub mod reader;
pub mod recorder;
pub mod scene3d;
mod series;
pub mod study;
pub mod text;

use std::io::IsTerminal as _;
use std::path::PathBuf;
use std::time::Duration;

use rerun::log::ChunkBatcherConfig;
use rerun::{RecordingStream, RecordingStreamBuilder, RecordingStreamError};

pub use blueprint::{blueprint_messages, send_default_blueprint, PlotLayout};

pub use recorder::{
    record, recorder_channel, spawn_recorder, FrameBatcher, RecorderHandle, RecorderMsg,
    RecorderProgress, RecorderStats, SinkLost, CHANNEL_CAPACITY, FRAME_BATCH,
};
pub use scene3d::TrainDrawing;
pub use series::{
    drawn_error, position_mm, series_of, sim_time_nanos, SeriesRates, ACCELERATION_EVERY,
};

use crate::simulation::Scene;

/// Where the recording goes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Sink {
    /// Save to an `.rrd` file (created or truncated).
    Save(PathBuf),
    /// Spawn a Rerun viewer (the `rerun` 0.36.x binary on `PATH`) and stream to it.
    Spawn,
    /// Stream to a running viewer or server at this gRPC `/proxy` URL, e.g.
    /// `rerun+http://127.0.0.1:9876/proxy`.
    Connect(String),
    /// Write the `.rrd` stream to standard output (to pipe into `rerun -` or a file).
    Stdout,
}

/// Options of the recorder that are not part of the simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct RecorderConfig {
    /// Factor applied to every dynamic displacement in the 3D scene (rail deflection, bounce and
    /// pitch of bodies, bogies and wheelsets); [`DEFAULT_EXAGGERATION`]. The plots are not
    /// exaggerated.
    pub exaggeration: f64,
    /// Factor applied to the dynamic displacements of the catenary and the pantographs (wire
    /// uplift, dropper ends, frame and head motion) in the 3D scene;
    /// [`DEFAULT_CATENARY_EXAGGERATION`]. The static heights are drawn to scale.
    pub catenary_exaggeration: f64,
    /// Rows of a time series buffered before they are sent as one chunk of that series (file
    /// sinks, at the latest with each block of snapshots; a live sink gets everything at every
    /// snapshot); [`DEFAULT_SCALAR_BLOCK`].
    pub scalar_block: usize,
    /// Snapshots buffered before their rows are sent as one chunk per entity (file sinks);
    /// [`DEFAULT_SNAPSHOT_BLOCK`].
    pub snapshot_block: usize,
    /// Every how many steps each time series is recorded; [`SeriesRates::DEFAULT`].
    pub series_rates: SeriesRates,
    /// Dimensions of the drawn train.
    pub drawing: TrainDrawing,
    /// What the recording holds ([`RecordContent`], `ctsim run --record`).
    pub content: RecordContent,
}

/// What a recording holds, by use (`ctsim run --record full | plots | summary`). Every level
/// keeps the scenario document, the summary document and the recording properties (`inputs`,
/// `results`, `ctsim`): enough for `ctsim run FILE.rrd` to run the scenario again and
/// `ctsim info` to show its results.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub enum RecordContent {
    /// The 3D scene at every snapshot, the time series and the events.
    #[default]
    Full,
    /// The time series and the events; no 3D scene.
    Plots,
    /// The scenario, the summary and the properties only.
    Summary,
}

impl RecordContent {
    /// The level's name as `--record` takes it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Full => "full",
            Self::Plots => "plots",
            Self::Summary => "summary",
        }
    }

    /// Whether the 3D scene (static geometry and snapshots) is recorded.
    pub fn scene(self) -> bool {
        self == Self::Full
    }

    /// Whether the time series and the events are recorded.
    pub fn plots(self) -> bool {
        self != Self::Summary
    }
}

/// Default exaggeration of dynamic displacements in the 3D scene: ×100 turns a 1 mm rail
/// deflection into 10 cm, visible at the scale of a 25 m car.
pub const DEFAULT_EXAGGERATION: f64 = 100.0;

/// Default block of buffered time-series rows of a file sink: 4000 rows per chunk (0.4 s of a
/// series at every step at dt = 1e-4 s). Fewer, larger chunks make a smaller file (each chunk
/// carries its own schema of 1–2 kB) and a faster viewer.
pub const DEFAULT_SCALAR_BLOCK: usize = 4000;

/// Default block of buffered snapshots of a file sink: 128 (1.28 s of simulated time at the
/// default display rate), one chunk per entity and block.
pub const DEFAULT_SNAPSHOT_BLOCK: usize = 128;

/// Default exaggeration of the catenary's dynamic displacements in the 3D scene: ×10 turns a
/// 60 mm uplift into 0.6 m, half the 1.2 m system height.
pub const DEFAULT_CATENARY_EXAGGERATION: f64 = 10.0;

impl Default for RecorderConfig {
    fn default() -> Self {
        Self {
            exaggeration: DEFAULT_EXAGGERATION,
            catenary_exaggeration: DEFAULT_CATENARY_EXAGGERATION,
            scalar_block: DEFAULT_SCALAR_BLOCK,
            snapshot_block: DEFAULT_SNAPSHOT_BLOCK,
            series_rates: SeriesRates::DEFAULT,
            drawing: TrainDrawing::default(),
            content: RecordContent::Full,
        }
    }
}

/// Errors of the recording layer.
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// The `.rrd` file cannot be created.
    #[error("cannot create the recording file {}: {source}", path.display())]
    Save {
        /// The file.
        path: PathBuf,
        /// Why.
        source: RecordingStreamError,
    },
    /// No viewer could be spawned.
    #[error(
        "cannot spawn a Rerun viewer (a `rerun` 0.36.x binary must be on PATH; \
         or save the recording with --save): {0}"
    )]
    Spawn(#[source] RecordingStreamError),
    /// The connect URL is not usable.
    #[error("cannot connect to the Rerun viewer at {url}: {source}")]
    Connect {
        /// The URL given.
        url: String,
        /// Why.
        source: RecordingStreamError,
    },
    /// `Sink::Stdout` while stdout is a terminal (Rerun would silently buffer everything in RAM).
    #[error("stdout is a terminal: pipe the recording into a file or `rerun -`")]
    StdoutIsTerminal,
    /// The viewer does not accept data.
    #[error("no Rerun viewer accepts data at {target} (is a 0.36.x viewer running?): {source}")]
    Unreachable {
        /// The URL, or "the spawned viewer".
        target: String,
        /// What the gRPC client said.
        source: rerun::sink::SinkFlushError,
    },
    /// Standard output cannot carry the recording.
    #[error("cannot write the recording to stdout: {0}")]
    Stdout(#[source] RecordingStreamError),
    /// Logging to the stream failed.
    #[error("logging to the recording failed: {0}")]
    Stream(#[from] RecordingStreamError),
    /// A chunk could not be built from the recorder's rows.
    #[error("cannot build a recording chunk: {0}")]
    Chunk(#[from] rerun::log::ChunkError),
    /// An archetype could not be serialised.
    #[error("cannot serialise recording data: {0}")]
    Serialization(#[from] rerun::SerializationError),
    /// The sink did not take all data (e.g. a viewer that went away). The stream is then leaked
    /// rather than dropped, since dropping a stuck gRPC stream blocks forever.
    #[error("the recording sink did not take all data: {0}")]
    Flush(#[source] rerun::sink::SinkFlushError),
    /// A frame does not have the pantographs and wheel–rail contacts of the first frame.
    #[error("frame of step {step} has a different layout: expected {expected}, found {found}")]
    FrameLayout {
        /// Step of the frame.
        step: u64,
        /// Layout of the first frame.
        expected: String,
        /// Layout of this frame.
        found: String,
    },
    /// A snapshot does not fit the scene.
    #[error("snapshot of step {step} does not fit the scene: {what}")]
    SnapshotLayout {
        /// Step of the frame.
        step: u64,
        /// What does not fit.
        what: String,
    },
    /// The recorder thread could not be started.
    #[error("cannot start the recorder thread: {0}")]
    SpawnThread(#[source] std::io::Error),
    /// The blueprint builder produced no activation command (a change in Rerun's blueprint API).
    #[error("the Rerun blueprint builder produced no activation command")]
    Blueprint,
    /// A timeline name Rerun does not take.
    #[error("not a timeline name: {0}")]
    Timeline(String),
    /// The recorder thread panicked (the stream was dropped while unwinding).
    #[error("the recorder thread panicked")]
    RecorderPanicked,
}

/// Opens the stream of a train–track run: the default blueprint for the scene's plots
/// ([`PlotLayout::from_scene`]). See [`open_stream_with_layout`].
pub fn open_stream(sink: &Sink, scene: &Scene) -> Result<RecordingStream, RecordingError> {
    open_stream_for(sink, scene, RecordContent::Full)
}

/// [`open_stream`] for a recording of `content`: the blueprint shows only what it holds.
pub fn open_stream_for(
    sink: &Sink,
    scene: &Scene,
    content: RecordContent,
) -> Result<RecordingStream, RecordingError> {
    open_stream_with_layout(
        sink,
        &scene.name,
        &PlotLayout::from_scene(scene).for_content(content),
        content.scene() && scene.units > 0,
    )
}

/// Opens a stream as [`open_stream_with_blueprint`] and sends the default blueprint for
/// `layout` (e.g. with the contact-force and uplift groups of subsystem (A) switched on), its
/// 3D camera following the leading car body `world/train/unit_1/body` if `follow_train`; a
/// live sink's time cursor follows the newest data, a file's plays from the start.
pub fn open_stream_with_layout(
    sink: &Sink,
    recording_name: &str,
    layout: &PlotLayout,
    follow_train: bool,
) -> Result<RecordingStream, RecordingError> {
    let rec = open_stream_with_blueprint(sink, recording_name, None)?;
    let follow = follow_train.then(|| paths::body(0));
    let live = matches!(sink, Sink::Spawn | Sink::Connect(_));
    send_default_blueprint(&rec, layout, follow.as_deref(), live)?;
    Ok(rec)
}

/// How long a live sink (spawn, connect) may take to accept the first data before
/// [`open_stream_with_blueprint`] gives up with [`RecordingError::Unreachable`]; Rerun's gRPC
/// client itself reports a failed connection after 5 s.
pub const CONNECT_TIMEOUT: Duration = Duration::from_secs(10);

/// Micro-batching of the file sinks (save, stdout). The recorder builds every chunk itself (see
/// [`chunks`]), so Rerun's batcher only passes them on; this config makes sure that rows logged
/// outside the recorder (by code using the stream directly) are also cut by their count only,
/// never by Rerun's 200 ms wall-clock tick or its byte estimate. Setting a config explicitly
/// also makes the `RERUN_FLUSH_*` environment variables ineffective.
pub const FILE_BATCHER: ChunkBatcherConfig = ChunkBatcherConfig {
    flush_tick: Duration::from_secs(86_400),
    flush_num_bytes: u64::MAX,
    flush_num_rows: 128,
    ..ChunkBatcherConfig::DEFAULT
};

/// Micro-batching of the live sinks (spawn, connect): Rerun's own choice for them
/// (`ChunkBatcherConfig::LOW_LATENCY`, an 8 ms tick) with at most 16 MiB in flight instead of
/// 100 MiB. The stream to a viewer is the slower side of a live run, so the SDK's buffer is
/// full most of the time; a smaller one keeps the stream close to what the viewer has taken,
/// so the end of a run waits less for the viewer to catch up and a viewer that stops taking
/// data is noticed by the stalled-stream watch (`crate::runner::ViewerWatch`) sooner, not
/// behind 100 MiB it could still buffer.
pub const LIVE_BATCHER: ChunkBatcherConfig = ChunkBatcherConfig {
    max_bytes_in_flight: 16 * 1024 * 1024,
    ..ChunkBatcherConfig::LOW_LATENCY
};

/// Opens a stream for `sink`: application id `ctsim`, recording name `recording_name`, the
/// blueprint (if any) embedded and made active (so it replaces a layout the viewer remembers
/// for `ctsim`), the `log_time` timeline disabled, [`FILE_BATCHER`] for the file sinks and
/// [`LIVE_BATCHER`] for the live ones.
///
/// The stream is always enabled: the `RERUN` environment variable that can switch the SDK off
/// is ignored, since a ctsim run exists to produce the recording.
pub fn open_stream_with_blueprint(
    sink: &Sink,
    recording_name: &str,
    blueprint: Option<rerun::blueprint::Blueprint>,
) -> Result<RecordingStream, RecordingError> {
    let mut builder = RecordingStreamBuilder::new(paths::APPLICATION_ID)
        .recording_name(recording_name)
        .enabled(true);
    if let Some(blueprint) = blueprint {
        builder = builder.with_blueprint(blueprint);
    }
    builder = builder.batcher_config(match sink {
        Sink::Save(_) | Sink::Stdout => FILE_BATCHER,
        Sink::Spawn | Sink::Connect(_) => LIVE_BATCHER,
    });
    let rec =
        match sink {
            Sink::Save(path) => builder.save(path).map_err(|source| RecordingError::Save {
                path: path.clone(),
                source,
            })?,
            Sink::Spawn => builder.spawn().map_err(RecordingError::Spawn)?,
            Sink::Connect(url) => builder.connect_grpc_opts(url.as_str()).map_err(|source| {
                RecordingError::Connect {
                    url: url.clone(),
                    source,
                }
            })?,
            Sink::Stdout => {
                if std::io::stdout().is_terminal() {
                    return Err(RecordingError::StdoutIsTerminal);
                }
                builder.stdout().map_err(RecordingError::Stdout)?
            }
        };
    rec.set_log_time_enabled(false);
    if let Sink::Spawn | Sink::Connect(_) = sink {
        // A gRPC sink that never connects fills up and then blocks the stream for good, even
        // its drop; find out now, while nothing depends on it.
        if let Err(source) = rec.flush_with_timeout(CONNECT_TIMEOUT) {
            std::mem::forget(rec); // dropping it would wait forever for the viewer
            return Err(RecordingError::Unreachable {
                target: match sink {
                    Sink::Connect(url) => url.clone(),
                    _ => "the spawned viewer".to_owned(),
                },
                source,
            });
        }
    }
    Ok(rec)
}
