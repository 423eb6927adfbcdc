//! The recorder thread: receives [`Frame`]s over a bounded channel and turns them into the
//! recording. It alone touches the [`RecordingStream`]; the simulation only sends plain data.
//!
//! The recorder builds every chunk itself, with explicit time points (`step`, `sim_time`,
//! `position`) rather than the stream's per-thread time, so a file depends only on the frames
//! (see [`super::chunks`]): the time series in columns per rate ([`super::series`]), the
//! snapshot rows and events in blocks of [`RecorderConfig::snapshot_block`] snapshots (a live
//! sink gets everything at every snapshot).
//!
//! Whatever ends the run (a [`RecorderMsg::Finish`], the channel closing on Ctrl-C or a
//! numerical error, an error of the recorder itself, even a panic that unwinds), the stream is
//! owned by [`record`] and dropped when it returns, which writes the `.rrd` footer. (The one
//! exception: a live viewer that stops taking data, see [`RecordingError::Flush`].) A live
//! viewer whose connection closes during the run ends the recording early: the recorder stops
//! taking frames and says when in [`RecorderStats::sink_lost`].

use std::any::Any;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, Sender};
use rerun::components::{Scalar, Text, TextLogLevel};
use rerun::sink::{GrpcSink, GrpcSinkConnectionState};
use rerun::{AnyValues, RecordingStream, Scalars, SeriesPoints, TextDocument, TextLog};

use super::blueprint::{plot_range_messages, PlotKind, PlotLayout, PlotRanges};
use super::chunks::{send_property, send_static, FrameTime, RowBlock};
use super::paths::{BaseQuantity, WheelRailQuantity};
use super::series::SeriesBuffer;
use super::{paths, scene3d, text, RecorderConfig, RecordingError};
use crate::report::Summary;
use crate::simulation::{EndCondition, Frame, Scene};

/// Capacity of the frame channel: 1024 messages. A frame without a snapshot is a few hundred
/// bytes and a snapshot ~10 kB per 1000 rail nodes; with [`FRAME_BATCH`] frames per message a
/// full channel holds about 6.5 s of simulated time at dt = 1e-4 s, some 20 MB at most; when it
/// is full the simulation waits (back-pressure).
pub const CHANNEL_CAPACITY: usize = 1024;

/// A message to the recorder.
#[derive(Debug, Clone)]
pub enum RecorderMsg {
    /// The output of one time step.
    Frame(Frame),
    /// The outputs of consecutive time steps, in order (see [`FrameBatcher`]).
    Frames(Vec<Frame>),
    /// The run is over: log the summary and close the recording.
    Finish(Summary),
}

/// Frames per [`RecorderMsg::Frames`] message sent by a [`FrameBatcher`]: 64 steps (6.4 ms of
/// simulated time at dt = 1e-4 s). The recorder is faster than the simulation and waits on the
/// channel, so every message wakes its thread; batching makes that 64 times rarer.
pub const FRAME_BATCH: usize = 64;

/// Sends frames to the recorder in batches of [`FRAME_BATCH`]; the frames still buffered are
/// sent when it is dropped (at the end of a run, whatever ended it).
#[derive(Debug)]
pub struct FrameBatcher {
    tx: Sender<RecorderMsg>,
    buffer: Vec<Frame>,
    abandon: Option<Arc<AtomicBool>>,
}

/// How often a [`FrameBatcher`] waiting on a full channel looks at its abandon flag.
const ABANDON_POLL: Duration = Duration::from_millis(50);

impl FrameBatcher {
    /// A batcher sending on `tx`.
    pub fn new(tx: Sender<RecorderMsg>) -> Self {
        Self {
            tx,
            buffer: Vec::with_capacity(FRAME_BATCH),
            abandon: None,
        }
    }

    /// A batcher sending on `tx` that gives up on the recorder when `abandon` is raised, even
    /// while it waits on a full channel (a recorder stuck on a viewer that stopped reading):
    /// its sends then fail as if the recorder were gone.
    pub fn with_abandon(tx: Sender<RecorderMsg>, abandon: Arc<AtomicBool>) -> Self {
        Self {
            tx,
            buffer: Vec::with_capacity(FRAME_BATCH),
            abandon: Some(abandon),
        }
    }

    /// Buffers `frame`; returns false if the recorder is gone.
    pub fn push(&mut self, frame: Frame) -> bool {
        self.buffer.push(frame);
        if self.buffer.len() >= FRAME_BATCH {
            return self.flush();
        }
        true
    }

    /// Sends the buffered frames; returns false if the recorder is gone.
    pub fn flush(&mut self) -> bool {
        if self.buffer.is_empty() {
            return true;
        }
        let batch = std::mem::replace(&mut self.buffer, Vec::with_capacity(FRAME_BATCH));
        let Some(abandon) = &self.abandon else {
            return self.tx.send(RecorderMsg::Frames(batch)).is_ok();
        };
        let mut msg = RecorderMsg::Frames(batch);
        loop {
            if abandon.load(Ordering::Acquire) {
                return false;
            }
            match self.tx.send_timeout(msg, ABANDON_POLL) {
                Ok(()) => return true,
                Err(crossbeam_channel::SendTimeoutError::Timeout(m)) => msg = m,
                Err(crossbeam_channel::SendTimeoutError::Disconnected(_)) => return false,
            }
        }
    }
}

impl Drop for FrameBatcher {
    fn drop(&mut self) {
        self.flush();
    }
}

/// The bounded channel between the simulation and the recorder ([`CHANNEL_CAPACITY`]).
pub fn recorder_channel() -> (Sender<RecorderMsg>, Receiver<RecorderMsg>) {
    crossbeam_channel::bounded(CHANNEL_CAPACITY)
}

/// What the recorder wrote.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RecorderStats {
    /// Frames received.
    pub frames: u64,
    /// Frames with a snapshot (3D scene updates).
    pub snapshots: u64,
    /// Number of time series.
    pub series: usize,
    /// Rows written to the time series recorded at every step (equals `frames` then); the
    /// largest row count of any series.
    pub rows_per_series: u64,
    /// Rows written to each time series: (entity path, rows), in the recorder's order.
    pub series_rows: Vec<(String, u64)>,
    /// Whether a [`RecorderMsg::Finish`] with the summary arrived (false: the channel closed
    /// first, e.g. on Ctrl-C or a numerical error, or the viewer went away).
    pub finished: bool,
    /// Set when a live viewer (spawn, connect) went away during the run: what was sent after
    /// that is lost, and the recorder stopped taking frames (so the run stopped too).
    pub sink_lost: Option<SinkLost>,
    /// Wall time from the start of recording to the stream being closed.
    pub wall_time: Duration,
}

/// A live viewer that went away during the run.
#[derive(Debug, Clone, PartialEq)]
pub struct SinkLost {
    /// Simulated time of the last frame the recorder handled before it found the connection
    /// closed [s]. The viewer holds the recording up to about this time; data sent shortly
    /// before may be lost too.
    pub time_s: f64,
    /// Step of that frame.
    pub step: u64,
    /// What the gRPC client said.
    pub reason: String,
}

/// How far the recorder has got, shared with whoever watches it (the runner's stalled-viewer
/// watch, docs/recording.md): the frames it has handled and the last of them, and whether it
/// is waiting for frames (then nothing is stuck in the sink). The frame count stands still
/// while the recorder is blocked in the sink, i.e. while a live viewer takes no data.
#[derive(Debug, Default)]
pub struct RecorderProgress {
    frames: AtomicU64,
    step: AtomicU64,
    time_bits: AtomicU64,
    waiting: AtomicBool,
}

impl RecorderProgress {
    /// Frames handled so far.
    pub fn frames(&self) -> u64 {
        self.frames.load(Ordering::Acquire)
    }

    /// (step, simulated time [s]) of the last frame handled; (0, 0) before the first.
    pub fn last(&self) -> (u64, f64) {
        (
            self.step.load(Ordering::Acquire),
            f64::from_bits(self.time_bits.load(Ordering::Acquire)),
        )
    }

    /// Whether the recorder is waiting for the next message (it has sent everything it got).
    pub fn waiting(&self) -> bool {
        self.waiting.load(Ordering::Acquire)
    }

    fn handled(&self, step: u64, time: f64) {
        self.step.store(step, Ordering::Release);
        self.time_bits.store(time.to_bits(), Ordering::Release);
        self.frames.fetch_add(1, Ordering::AcqRel);
    }

    fn set_waiting(&self, waiting: bool) {
        self.waiting.store(waiting, Ordering::Release);
    }
}

/// The running recorder thread.
#[derive(Debug)]
pub struct RecorderHandle {
    handle: JoinHandle<Result<RecorderStats, RecordingError>>,
    progress: Arc<RecorderProgress>,
    /// Disconnected when the thread ends.
    done: Receiver<()>,
}

impl RecorderHandle {
    /// How far the recorder has got.
    pub fn progress(&self) -> &Arc<RecorderProgress> {
        &self.progress
    }

    /// Waits up to `timeout` for the recorder thread to end; returns whether it has.
    pub fn wait_timeout(&self, timeout: Duration) -> bool {
        matches!(
            self.done.recv_timeout(timeout),
            Err(crossbeam_channel::RecvTimeoutError::Disconnected)
        )
    }

    /// Leaves the recorder thread to itself, stuck in a sink that takes no data (a live viewer
    /// that stopped reading): it is neither joined nor its stream dropped, since both would
    /// wait for the viewer. What it had not sent is lost; a process that exits ends it.
    pub fn abandon(self) {
        drop(self.handle);
    }

    /// Waits for the recorder to finish (after a [`RecorderMsg::Finish`] or when every sender is
    /// dropped). When this returns, the stream is closed and a saved file is complete.
    pub fn join(self) -> Result<RecorderStats, RecordingError> {
        self.handle
            .join()
            .map_err(|_| RecordingError::RecorderPanicked)?
    }

    /// Whether the recorder thread has ended (normally, by an error or a panic).
    pub fn is_finished(&self) -> bool {
        self.handle.is_finished()
    }
}

/// Starts the recorder on its own thread, named `ctsim-recorder`.
pub fn spawn_recorder(
    rec: RecordingStream,
    scene: Scene,
    scenario_text: String,
    config: RecorderConfig,
    rx: Receiver<RecorderMsg>,
) -> Result<RecorderHandle, RecordingError> {
    let progress = Arc::new(RecorderProgress::default());
    let shared = progress.clone();
    let (done_tx, done) = crossbeam_channel::bounded::<()>(0);
    let handle = std::thread::Builder::new()
        .name("ctsim-recorder".into())
        .spawn(move || {
            let _done = done_tx;
            record_into(
                rec,
                &scene,
                &scenario_text,
                &config,
                &rx,
                RowBlock::default(),
                shared,
            )
        })
        .map_err(RecordingError::SpawnThread)?;
    Ok(RecorderHandle {
        handle,
        progress,
        done,
    })
}

/// The recorder's work, on the calling thread: logs the static content, then every message of
/// `rx` until a [`RecorderMsg::Finish`] or until the channel closes, then closes the stream.
///
/// On an error the buffered time series and snapshot rows are still sent (best effort) before
/// the stream is dropped, so the file holds everything up to the failing frame. A live viewer
/// that goes away ends the recording early with [`RecorderStats::sink_lost`] set (not an
/// error: the run's results are still good, the stream is incomplete).
pub fn record(
    rec: RecordingStream,
    scene: &Scene,
    scenario_text: &str,
    config: &RecorderConfig,
    rx: &Receiver<RecorderMsg>,
) -> Result<RecorderStats, RecordingError> {
    record_into(
        rec,
        scene,
        scenario_text,
        config,
        rx,
        RowBlock::default(),
        Arc::default(),
    )
}

/// [`record`] with the snapshot rows and events collected in `block`.
fn record_into(
    rec: RecordingStream,
    scene: &Scene,
    scenario_text: &str,
    config: &RecorderConfig,
    rx: &Receiver<RecorderMsg>,
    block: RowBlock,
    progress: Arc<RecorderProgress>,
) -> Result<RecorderStats, RecordingError> {
    let start = Instant::now();
    let watch = SinkWatch::new(&rec);
    let mut recorder = Recorder {
        rec,
        scene,
        config,
        series: None,
        block,
        snapshot_paths: scene3d::SnapshotPaths::of(scene),
        block_snapshots: 0,
        live: watch.is_some(),
        watch,
        last: None,
        sink_lost: None,
        frames: 0,
        snapshots: 0,
        losses: Vec::new(),
        wheel_losses: Vec::new(),
        ranges: PlotRanges::default(),
        progress,
    };
    let outcome = recorder.run(scenario_text, rx);
    let result = match outcome {
        Ok(finished) => recorder.close().map(|()| finished),
        Err(err) => {
            // Keep what was buffered; the first error is the one reported.
            recorder.close_blocks();
            recorder.flush().ok();
            Err(err)
        }
    };
    let stats = RecorderStats {
        frames: recorder.frames,
        snapshots: recorder.snapshots,
        series: recorder.series.as_ref().map_or(0, SeriesBuffer::len),
        rows_per_series: recorder.series.as_ref().map_or(0, SeriesBuffer::rows_sent),
        series_rows: recorder
            .series
            .as_ref()
            .map_or_else(Vec::new, SeriesBuffer::rows_sent_per_series),
        finished: false,
        sink_lost: recorder.sink_lost.clone(),
        wall_time: Duration::ZERO,
    };
    let Recorder { rec, .. } = recorder;
    if matches!(result, Err(RecordingError::Flush(_))) {
        // Only a live sink fails to flush; dropping its stuck stream would block forever.
        std::mem::forget(rec);
    } else {
        // Closes the stream: the file sink writes its footer. (A gRPC client that is already
        // disconnected does not wait on its drop.)
        drop(rec);
    }
    let finished = result?;
    Ok(RecorderStats {
        finished,
        wall_time: start.elapsed(),
        ..stats
    })
}

/// The connection state of a gRPC sink (spawn, connect), asked from the stream's own thread
/// (where the sink lives) without waiting: each [`SinkWatch::poll`] returns the last answer
/// and asks again.
struct SinkWatch {
    state: Arc<Mutex<Option<GrpcSinkConnectionState>>>,
    asked: Arc<AtomicBool>,
}

impl SinkWatch {
    /// A watch if the sink of `rec` is a gRPC sink; `None` for the file sinks. Waits up to 1 s
    /// for the stream's thread to answer.
    fn new(rec: &RecordingStream) -> Option<Self> {
        let state = Self::ask(rec, Duration::from_secs(1))?;
        Some(Self {
            state: Arc::new(Mutex::new(Some(state))),
            asked: Arc::new(AtomicBool::new(false)),
        })
    }

    /// The reason, if the last known state is disconnected; asks for a fresh state.
    fn poll(&self, rec: &RecordingStream) -> Option<String> {
        let known = *self.state.lock().unwrap_or_else(PoisonError::into_inner);
        if !self.asked.swap(true, Ordering::AcqRel) {
            let state = self.state.clone();
            let asked = self.asked.clone();
            rec.inspect_sink(move |sink| {
                let any: &dyn Any = sink;
                if let Some(grpc) = any.downcast_ref::<GrpcSink>() {
                    *state.lock().unwrap_or_else(PoisonError::into_inner) = Some(grpc.status());
                }
                asked.store(false, Ordering::Release);
            });
        }
        match known {
            Some(GrpcSinkConnectionState::Disconnected(Ok(()))) => {
                Some("the viewer closed the connection".to_owned())
            }
            Some(GrpcSinkConnectionState::Disconnected(Err(err))) => Some(err.to_string()),
            _ => None,
        }
    }

    /// The state of the sink of `rec` if it is a gRPC sink, waiting up to `timeout` for the
    /// stream's thread to answer.
    fn ask(rec: &RecordingStream, timeout: Duration) -> Option<GrpcSinkConnectionState> {
        let (tx, answer) = crossbeam_channel::bounded(1);
        rec.inspect_sink(move |sink| {
            let any: &dyn Any = sink;
            tx.send(any.downcast_ref::<GrpcSink>().map(GrpcSink::status))
                .ok();
        });
        answer.recv_timeout(timeout).ok().flatten()
    }
}

struct Recorder<'a> {
    rec: RecordingStream,
    scene: &'a Scene,
    config: &'a RecorderConfig,
    series: Option<SeriesBuffer>,
    /// Snapshot rows and events not yet sent.
    block: RowBlock,
    /// The entity paths of the snapshot rows.
    snapshot_paths: scene3d::SnapshotPaths,
    /// Snapshots in `block`.
    block_snapshots: usize,
    /// A live sink: everything is sent at every snapshot, so the viewer keeps up.
    live: bool,
    watch: Option<SinkWatch>,
    /// (step, time) of the last frame handled.
    last: Option<(u64, f64)>,
    sink_lost: Option<SinkLost>,
    frames: u64,
    snapshots: u64,
    /// Per pantograph: where the current contact loss started (x [m]), if one is going on.
    losses: Vec<Option<f64>>,
    /// Per recorded wheelset (Hertz contact): where its current loss of contact started.
    wheel_losses: Vec<Option<f64>>,
    /// The range of each plot over the evaluation window, sent as the plots' value axes when
    /// the run ends.
    ranges: PlotRanges,
    /// Shared with the watchers of the recorder.
    progress: Arc<RecorderProgress>,
}

impl Recorder<'_> {
    /// Returns whether a Finish arrived.
    fn run(
        &mut self,
        scenario_text: &str,
        rx: &Receiver<RecorderMsg>,
    ) -> Result<bool, RecordingError> {
        self.log_static(scenario_text)?;
        loop {
            self.progress.set_waiting(true);
            let Ok(msg) = rx.recv() else {
                // The channel closed: what follows sends the rest.
                self.progress.set_waiting(false);
                break;
            };
            self.progress.set_waiting(false);
            match msg {
                RecorderMsg::Frame(frame) => self.frame(&frame)?,
                RecorderMsg::Frames(frames) => {
                    for frame in &frames {
                        self.frame(frame)?;
                    }
                }
                RecorderMsg::Finish(summary) => {
                    self.close_blocks();
                    self.flush()?;
                    self.log_summary(&summary)?;
                    self.send_plot_ranges()?;
                    return Ok(true);
                }
            }
            if self.viewer_gone() {
                return Ok(false);
            }
        }
        self.close_blocks();
        self.flush()?;
        send_static(
            &self.rec,
            paths::SUMMARY,
            &TextDocument::from_markdown(format!(
                "# Results of `{}`\n\nThe run ended before it produced a summary \
                 (interrupted or stopped on an error) after {} frames.\n",
                self.scene.name, self.frames
            )),
        )?;
        Ok(false)
    }

    /// Whether a live viewer went away (then [`Self::sink_lost`] says when).
    fn viewer_gone(&mut self) -> bool {
        let Some(reason) = self.watch.as_ref().and_then(|w| w.poll(&self.rec)) else {
            return false;
        };
        self.lose_sink(reason);
        true
    }

    fn lose_sink(&mut self, reason: String) {
        let (step, time_s) = self.last.unwrap_or((0, 0.0));
        self.sink_lost.get_or_insert(SinkLost {
            time_s,
            step,
            reason,
        });
    }

    fn log_static(&self, scenario_text: &str) -> Result<(), RecordingError> {
        let scene = self.scene;
        send_static(
            &self.rec,
            paths::SCENARIO,
            &TextDocument::from_markdown(text::scenario_markdown(
                &scene.name,
                scenario_text,
                self.config.exaggeration,
                scene
                    .catenary
                    .as_ref()
                    .map(|_| self.config.catenary_exaggeration),
            )),
        )?;
        let inputs = AnyValues::default()
            .with_component::<Text>("scenario", [scene.name.as_str()])
            .with_component::<Scalar>("speed_m_s", [scene.speed])
            .with_component::<Scalar>("speed_kmh", [scene.speed * 3.6])
            .with_component::<Scalar>("dt_s", [scene.dt])
            .with_component::<Scalar>("units", [scene.units as f64])
            .with_component::<Scalar>("track_length_m", [scene.track_length])
            .with_component::<Scalar>("rail_nodes", [scene.rail_x.len() as f64])
            .with_component::<Scalar>("foundation_segments", [scene.segments.len() as f64])
            .with_component::<Scalar>("pantographs", [scene.pantographs.len() as f64])
            .with_component::<Scalar>("snapshot_every_steps", [scene.snapshot_every as f64])
            .with_component::<Scalar>("display_exaggeration", [self.config.exaggeration])
            .with_component::<Scalar>(
                "catenary_display_exaggeration",
                [self.config.catenary_exaggeration],
            )
            .with_component::<Scalar>(
                "track_dynamics",
                [if scene.track_dynamics { 1.0 } else { 0.0 }],
            )
            .with_component::<Scalar>(
                "catenary_length_m",
                [scene.catenary.as_ref().map_or(0.0, |c| c.length)],
            )
            .with_component::<Scalar>(
                "catenary_start_m",
                [scene.catenary.as_ref().map_or(0.0, |c| c.start)],
            )
            .with_component::<Scalar>(
                "catenary_spans",
                [scene
                    .catenary
                    .as_ref()
                    .map_or(0.0, |c| c.supports.len().saturating_sub(1) as f64)],
            )
            .with_component::<Text>("end", [end_name(scene.end)])
            .with_component::<Text>("record", [self.config.content.name()]);
        // The end condition as the run ran it (a `--duration-s` included): `ctsim run FILE.rrd`
        // reads it back.
        let mut inputs = match scene.end {
            EndCondition::Duration(d) => inputs.with_component::<Scalar>("duration_s", [d]),
            EndCondition::PantographLeavesSection => inputs,
        };
        // The series kept by their peaks (a budgeted recording, docs/recording.md): the steps
        // of each block; absent when every sample is kept.
        let rates = &self.config.series_rates;
        for (key, every, block) in [
            (
                "contact_force_block_steps",
                rates.contact_force,
                rates.contact_force_block,
            ),
            (
                "wheel_rail_force_block_steps",
                rates.wheel_rail_force,
                rates.wheel_rail_force_block,
            ),
            ("uplift_block_steps", rates.uplift, rates.uplift_block),
        ] {
            if block > 1 {
                inputs = inputs.with_component::<Scalar>(key, [(every.max(1) * block) as f64]);
            }
        }
        send_property(&self.rec, paths::PROPERTY_INPUTS, &inputs)?;
        send_property(
            &self.rec,
            paths::PROPERTY_CTSIM,
            &AnyValues::default()
                .with_component::<Text>("version", [crate::build_info::VERSION])
                .with_component::<Text>("build", [crate::build_info::BUILD]),
        )?;
        let marked = if scene.catenary.is_some() && self.config.content.plots() {
            scene.pantographs.len()
        } else {
            0
        };
        for p in 0..marked {
            send_static(
                &self.rec,
                paths::contact_loss_marks(p),
                &SeriesPoints::new()
                    .with_names([format!("pantograph {}: contact loss", p + 1)])
                    .with_colors([[214, 39, 40]])
                    .with_marker_sizes([6.0]),
            )?;
        }
        if self.config.content.scene() {
            scene3d::log_static_scene(&self.rec, scene, self.config)?;
        }
        Ok(())
    }

    fn frame(&mut self, frame: &Frame) -> Result<(), RecordingError> {
        if !self.config.content.plots() {
            // `--record summary`: the run's numbers arrive with the summary at the end.
            self.frames += 1;
            self.last = Some((frame.step, frame.time));
            self.progress.handled(frame.step, frame.time);
            return Ok(());
        }
        if self.series.is_none() {
            self.series = Some(SeriesBuffer::new(
                &self.rec,
                frame,
                self.scene.catenary.as_ref(),
                &self.config.series_rates,
                self.config.scalar_block,
            )?);
        }
        self.contact_losses(frame);
        if self.scene.wheel_rail_hertz {
            self.wheel_rail_losses(frame);
        }
        if let Some(series) = self.series.as_mut() {
            series.push(&self.rec, frame)?;
        }
        self.plot_ranges(frame);
        self.frames += 1;
        self.last = Some((frame.step, frame.time));
        self.progress.handled(frame.step, frame.time);
        if let Some(snapshot) = &frame.snapshot {
            if self.config.content.scene() {
                let time = FrameTime::of(frame.step, frame.time, frame.position);
                scene3d::log_snapshot(
                    &mut self.block,
                    time,
                    &mut self.snapshot_paths,
                    self.scene,
                    self.config,
                    frame,
                    snapshot,
                )?;
                self.snapshots += 1;
            }
            // Without the scene the snapshots still pace the blocks of the series and events.
            self.block_snapshots += 1;
            if self.live {
                // A viewer shows the run as it goes: the series and the scene at every snapshot.
                self.flush()?;
            } else if self.block_snapshots >= self.config.snapshot_block.max(1) {
                // The series too, so a viewer reading the file as it grows (or loading it)
                // gets every series up to the same time, not the decimated ones at the end.
                self.flush()?;
            }
        }
        Ok(())
    }

    /// Logs a contact-loss event when a pantograph's contact force crosses to ≤ 0 under the
    /// wire (WARN) and when it comes back (INFO), with a point on the contact-force plot.
    fn contact_losses(&mut self, frame: &Frame) {
        if self.losses.len() < frame.contact.len() {
            self.losses.resize(frame.contact.len(), None);
        }
        let start = self.scene.catenary.as_ref().map_or(0.0, |c| c.start);
        for (p, c) in frame.contact.iter().enumerate() {
            let lost = c.on_wire && c.contact_force <= 0.0;
            let x = start + c.position;
            let message = match (self.losses[p], lost) {
                (None, true) => {
                    self.losses[p] = Some(x);
                    (
                        TextLogLevel::WARN,
                        format!(
                            "pantograph {}: contact loss at x = {} m (t = {} s, F = {} N)",
                            p + 1,
                            text::format_number(x),
                            text::format_number(frame.time),
                            text::format_number(c.contact_force)
                        ),
                    )
                }
                (Some(from), false) => {
                    self.losses[p] = None;
                    let what = if c.on_wire {
                        "contact regained"
                    } else {
                        "left the wire"
                    };
                    (
                        TextLogLevel::INFO,
                        format!(
                            "pantograph {}: {what} at x = {} m (t = {} s); \
                             loss from {} m to {} m",
                            p + 1,
                            text::format_number(x),
                            text::format_number(frame.time),
                            text::format_number(from),
                            text::format_number(x)
                        ),
                    )
                }
                _ => continue,
            };
            let time = FrameTime::of(frame.step, frame.time, frame.position);
            self.block.push(
                paths::EVENTS_CONTACT_LOSS,
                time,
                &TextLog::new(message.1).with_level(message.0),
            );
            self.block.push(
                &paths::contact_loss_marks(p),
                time,
                &Scalars::single(c.contact_force.min(0.0)),
            );
        }
    }

    /// With Hertz contact, logs a wheel–rail loss of contact of a recorded wheelset (those of
    /// the units that carry pantographs) when its force drops to 0 (WARN) and when it comes
    /// back (INFO). The summary counts the losses of every wheelset.
    fn wheel_rail_losses(&mut self, frame: &Frame) {
        if self.wheel_losses.len() < frame.wheel_rail.len() {
            self.wheel_losses.resize(frame.wheel_rail.len(), None);
        }
        for (i, w) in frame.wheel_rail.iter().enumerate() {
            let lost = w.contact_force <= 0.0;
            // Named only for an event: this runs at every step.
            let name = || format!("unit {} axle {}", w.unit + 1, w.axle + 1);
            let message = match (self.wheel_losses[i], lost) {
                (None, true) => {
                    self.wheel_losses[i] = Some(w.x);
                    (
                        TextLogLevel::WARN,
                        format!(
                            "{}: wheel–rail contact lost at x = {} m (t = {} s)",
                            name(),
                            text::format_number(w.x),
                            text::format_number(frame.time)
                        ),
                    )
                }
                (Some(from), false) => {
                    self.wheel_losses[i] = None;
                    (
                        TextLogLevel::INFO,
                        format!(
                            "{}: wheel–rail contact regained at x = {} m (t = {} s); loss \
                             from {} m to {} m",
                            name(),
                            text::format_number(w.x),
                            text::format_number(frame.time),
                            text::format_number(from),
                            text::format_number(w.x)
                        ),
                    )
                }
                _ => continue,
            };
            let time = FrameTime::of(frame.step, frame.time, frame.position);
            self.block.push(
                paths::EVENTS_WHEEL_RAIL_LOSS,
                time,
                &TextLog::new(message.1).with_level(message.0),
            );
        }
    }

    /// Takes the plotted values of `frame` whose pantograph is in the evaluation window into
    /// the plots' ranges: the contact force and base motion of each pantograph there, the
    /// wheel–rail series of its unit, the uplifts while any pantograph is there.
    fn plot_ranges(&mut self, frame: &Frame) {
        let Some(c) = &self.scene.catenary else {
            return;
        };
        let (from, to) = c.evaluation;
        let inside: Vec<bool> = frame
            .contact
            .iter()
            .map(|p| (from - 1e-9..=to + 1e-9).contains(&(c.start + p.position)))
            .collect();
        let r = &mut self.ranges;
        for (p, contact) in frame.contact.iter().enumerate() {
            if inside[p] {
                r.push(PlotKind::ContactForce, contact.contact_force);
            }
        }
        if inside.contains(&true) {
            for u in &frame.uplift {
                r.push(PlotKind::Uplift, u * 1e3);
            }
        }
        for (p, base) in frame.pantographs.iter().enumerate() {
            if inside.get(p) == Some(&true) {
                r.push(
                    PlotKind::Base(BaseQuantity::Displacement),
                    base.displacement * 1e3,
                );
                r.push(PlotKind::Base(BaseQuantity::Velocity), base.velocity);
                r.push(
                    PlotKind::Base(BaseQuantity::Acceleration),
                    base.acceleration,
                );
            }
        }
        for w in &frame.wheel_rail {
            let carried = self.scene.pantographs.iter().position(|m| m.unit == w.unit);
            if carried.and_then(|p| inside.get(p)) == Some(&true) {
                r.push(
                    PlotKind::WheelRail(WheelRailQuantity::ContactForce),
                    w.contact_force * 1e-3,
                );
                r.push(
                    PlotKind::WheelRail(WheelRailQuantity::RailDeflection),
                    w.rail_deflection * 1e3,
                );
            }
        }
    }

    /// Sends the plots' value axes: each plot opens on its range over the evaluation window
    /// ([`super::blueprint::plot_range_messages`]).
    fn send_plot_ranges(&self) -> Result<(), RecordingError> {
        if !self.config.content.plots() || self.ranges == PlotRanges::default() {
            return Ok(());
        }
        let layout = PlotLayout::from_scene(self.scene).for_content(self.config.content);
        let follow = (self.config.content.scene() && self.scene.units > 0).then(|| paths::body(0));
        let (messages, activation) =
            plot_range_messages(&layout, follow.as_deref(), self.live, &self.ranges)?;
        self.rec.send_blueprint(messages, activation);
        Ok(())
    }

    /// Ends the open blocks of the series kept by their peaks (the last frame has come), so
    /// that the next [`Self::flush`] sends them.
    fn close_blocks(&mut self) {
        if let Some(series) = self.series.as_mut() {
            series.close_blocks();
        }
    }

    /// Sends every buffered series row, snapshot row and event.
    fn flush(&mut self) -> Result<(), RecordingError> {
        if let Some(series) = self.series.as_mut() {
            series.flush(&self.rec)?;
        }
        self.block.flush(&self.rec)?;
        self.block_snapshots = 0;
        Ok(())
    }

    fn log_summary(&self, summary: &Summary) -> Result<(), RecordingError> {
        send_static(
            &self.rec,
            paths::SUMMARY,
            &TextDocument::from_markdown(text::summary_markdown(summary)),
        )?;
        // Per-pantograph peaks are arrays in pantograph order (ids 1, 2, …).
        let peaks = |f: fn(&crate::report::BaseSummary) -> f64| -> Vec<f64> {
            summary.pantographs.iter().map(|p| f(&p.base)).collect()
        };
        let results = AnyValues::default()
            .with_component::<Text>("stop_reason", [summary.stop_reason.text()])
            .with_component::<Scalar>("simulated_time_s", [summary.simulated_time_s])
            .with_component::<Scalar>("steps", [summary.steps as f64])
            .with_component::<Scalar>(
                "pantograph_max_abs_displacement_mm",
                peaks(|b| b.max_abs_displacement_mm),
            )
            .with_component::<Scalar>(
                "pantograph_max_abs_velocity_m_s",
                peaks(|b| b.max_abs_velocity_m_s),
            )
            .with_component::<Scalar>(
                "pantograph_max_abs_acceleration_m_s2",
                peaks(|b| b.max_abs_acceleration_m_s2),
            );
        let mut results = with_catenary_results(results, summary);
        if let Some(d) = &summary.dropper_iteration {
            results = results
                .with_component::<Scalar>("dropper_unconverged_steps", [d.unconverged_steps as f64])
                .with_component::<Scalar>("dropper_max_iterations", [d.max_iterations as f64]);
        }
        send_property(&self.rec, paths::PROPERTY_RESULTS, &results)?;
        Ok(())
    }

    /// Pushes everything to the sink. A viewer that went away shows up here as an error of the
    /// flush: with the connection closed it is a lost sink, otherwise (a viewer that stopped
    /// taking data) [`RecordingError::Flush`].
    fn close(&mut self) -> Result<(), RecordingError> {
        if self.sink_lost.is_some() {
            return Ok(());
        }
        match self.rec.flush_blocking() {
            Ok(()) => Ok(()),
            Err(err) => {
                let gone = self
                    .watch
                    .as_ref()
                    .and_then(|_| SinkWatch::ask(&self.rec, Duration::from_secs(1)));
                if matches!(gone, Some(GrpcSinkConnectionState::Disconnected(_))) {
                    self.lose_sink(err.to_string());
                    Ok(())
                } else {
                    Err(RecordingError::Flush(err))
                }
            }
        }
    }
}

/// The `end` of the `inputs` property: the scenario format's name of the end condition
/// (`run.end`).
fn end_name(end: EndCondition) -> &'static str {
    match end {
        EndCondition::Duration(_) => "duration",
        EndCondition::PantographLeavesSection => "pantograph_leaves_section",
    }
}

/// Adds the results of subsystem (A) to the `results` property: per pantograph (arrays in
/// pantograph order; NaN where a pantograph has no statistics) the contact-force statistics
/// and the number of loss events, all loss events as parallel arrays of pantograph id, start
/// and end, and the steady-arm uplifts as parallel arrays of position and maximum.
fn with_catenary_results(results: AnyValues, summary: &Summary) -> AnyValues {
    use crate::report::ContactForceStatistics as Cf;
    if summary
        .pantographs
        .iter()
        .all(|p| p.contact_force.is_none())
        && summary.steady_arms.is_empty()
    {
        return results;
    }
    let stat = |f: fn(&Cf) -> f64| -> Vec<f64> {
        summary
            .pantographs
            .iter()
            .map(|p| p.contact_force.as_ref().map_or(f64::NAN, f))
            .collect()
    };
    let mut event_id = Vec::new();
    let mut event_from = Vec::new();
    let mut event_to = Vec::new();
    for p in &summary.pantographs {
        for e in p.contact_force.iter().flat_map(|c| &c.loss_events) {
            event_id.push(p.id as f64);
            event_from.push(e.from_m);
            event_to.push(e.to_m);
        }
    }
    let keys: [(&str, Vec<f64>); 16] = [
        ("contact_force_mean_n", stat(|c| c.mean_n)),
        ("contact_force_std_n", stat(|c| c.std_n)),
        ("contact_force_stat_max_n", stat(|c| c.stat_max_n)),
        ("contact_force_stat_min_n", stat(|c| c.stat_min_n)),
        ("contact_force_max_n", stat(|c| c.max_n)),
        ("contact_force_min_n", stat(|c| c.min_n)),
        ("contact_loss_percent", stat(|c| c.contact_loss_percent)),
        ("contact_loss_events", stat(|c| c.loss_events.len() as f64)),
        ("evaluation_from_m", stat(|c| c.evaluation.from_m)),
        ("evaluation_to_m", stat(|c| c.evaluation.to_m)),
        ("filter_hz", stat(|c| c.evaluation.filter_hz)),
        ("loss_event_pantograph", event_id),
        ("loss_event_from_m", event_from),
        ("loss_event_to_m", event_to),
        (
            "steady_arm_x_m",
            summary.steady_arms.iter().map(|a| a.x_m).collect(),
        ),
        (
            "steady_arm_max_uplift_mm",
            summary
                .steady_arms
                .iter()
                .map(|a| a.max_uplift_mm)
                .collect(),
        ),
    ];
    // A key whose every value is NaN (e.g. the statistics of a run that ended before the
    // evaluation window) is left out: NaN is unequal to itself, so it would make two
    // recordings of the same run compare different.
    keys.into_iter()
        .chain(acceleration_results(summary))
        .filter(|(_, values)| values.is_empty() || !values.iter().all(|v| v.is_nan()))
        .fold(results, |results, (key, values)| {
            results.with_component::<Scalar>(key, values)
        })
}

/// The accelerations of the summary for the `results` property, in the first (reported) band:
/// per wire the points' positions, peaks and RMS values as parallel arrays, per pantograph
/// (in order) the head's and the frame's; none without them.
fn acceleration_results(summary: &Summary) -> Vec<(&'static str, Vec<f64>)> {
    use crate::catenary::WireName;
    let Some(a) = &summary.accelerations else {
        return Vec::new();
    };
    let Some(&band) = a.bands_hz.first() else {
        return Vec::new();
    };
    let mut out = vec![("acceleration_band_hz", vec![band])];
    for (wire, keys) in [
        (
            WireName::ContactWire,
            [
                "acceleration_contact_wire_x_m",
                "acceleration_contact_wire_peak_m_s2",
                "acceleration_contact_wire_rms_m_s2",
            ],
        ),
        (
            WireName::Messenger,
            [
                "acceleration_messenger_x_m",
                "acceleration_messenger_peak_m_s2",
                "acceleration_messenger_rms_m_s2",
            ],
        ),
    ] {
        let points: Vec<_> = a.points.iter().filter(|p| p.wire == wire.name()).collect();
        out.push((keys[0], points.iter().map(|p| p.x_m).collect()));
        out.push((
            keys[1],
            points.iter().map(|p| p.bands[0].peak_m_s2).collect(),
        ));
        out.push((
            keys[2],
            points.iter().map(|p| p.bands[0].rms_m_s2).collect(),
        ));
    }
    let mass = |f: fn(&crate::report::PantographAcceleration) -> f64| -> Vec<f64> {
        a.pantographs.iter().map(f).collect()
    };
    out.push(("acceleration_head_peak_m_s2", mass(|p| p.head[0].peak_m_s2)));
    out.push(("acceleration_head_rms_m_s2", mass(|p| p.head[0].rms_m_s2)));
    out.push((
        "acceleration_frame_peak_m_s2",
        mass(|p| p.frame[0].peak_m_s2),
    ));
    out.push(("acceleration_frame_rms_m_s2", mass(|p| p.frame[0].rms_m_s2)));
    out
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;
    use std::path::Path;
    use std::sync::atomic::AtomicBool;

    use rerun::external::arrow::array::Array;
    use rerun::external::re_log_encoding::DecoderApp;
    use rerun::external::re_log_types::LogMsg;
    use rerun::log::Chunk;

    use super::*;
    use crate::catenary::{CatenaryParams, Droppers, PantographParams};
    use crate::recording::{open_stream, Sink};
    use crate::simulation::{self, CatenarySetup, Simulation, SimulationParams};
    use crate::train_track::params::{DiscontinuityType, Suspension, TrainTrackParams};

    /// Every temporal value of the recording at `path`: (entity, component descriptor, the
    /// row's time on each of its timelines) → the values of the rows there (`Debug` of their
    /// arrow arrays, which prints floats exactly), sorted; rows without the component are
    /// left out, as a viewer sees no value there.
    fn temporal_values(path: &Path) -> BTreeMap<(String, String, String), Vec<String>> {
        let bytes = std::fs::read(path).expect("recording written");
        let mut out: BTreeMap<_, Vec<String>> = BTreeMap::new();
        for msg in DecoderApp::decode_eager(&bytes[..]).expect("decodes") {
            let LogMsg::ArrowMsg(_, arrow) = msg.expect("message decodes") else {
                continue;
            };
            let chunk = Chunk::from_arrow_msg(&arrow).expect("chunk decodes");
            if chunk.is_static() {
                continue;
            }
            let mut timelines: Vec<_> = chunk
                .timelines()
                .iter()
                .map(|(name, column)| (name.to_string(), column.times_raw().to_vec()))
                .collect();
            timelines.sort();
            for column in chunk.components().values() {
                let list = &column.list_array;
                for row in 0..chunk.num_rows() {
                    if list.is_null(row) {
                        continue;
                    }
                    let time = timelines
                        .iter()
                        .map(|(name, times)| format!("{name}={}", times[row]))
                        .collect::<Vec<_>>()
                        .join(",");
                    out.entry((
                        chunk.entity_path().to_string(),
                        format!("{:?}", column.descriptor),
                        time,
                    ))
                    .or_default()
                    .push(format!("{:?}", list.value(row)));
                }
            }
        }
        for values in out.values_mut() {
            values.sort();
        }
        out
    }

    /// The columns of the snapshot rows give the recording the same content as the rows they
    /// replaced (each through its archetype's constructor, `Transform3D::from_translation`
    /// and so on): a small coupled run (track, one unit, catenary with droppers, a contact
    /// loss made up in its frames) recorded both ways has, entity for entity, the same
    /// components with the same values at the same times on all three timelines.
    #[test]
    fn snapshot_columns_record_what_the_rows_did() {
        let mut tt = TrainTrackParams::paper(DiscontinuityType::Type1, 100.0, Suspension::TwoStage);
        tt.track.length = 60.0;
        tt.track.segments[1].start = 30.0;
        tt.train.units = 1;
        let params = SimulationParams {
            name: "columns_vs_rows".into(),
            train_track: tt,
            track_dynamics: true,
            catenary: Some(CatenarySetup {
                params: CatenaryParams {
                    spans: 2,
                    span_length: 30.0,
                    droppers: Droppers {
                        positions: vec![5.0, 10.0, 15.0, 20.0, 25.0],
                        ..Droppers::default()
                    },
                    ..CatenaryParams::paper()
                },
                pantograph: PantographParams::default(),
                per_pantograph: Vec::new(),
                start: 0.0,
                evaluation: (0.0, 60.0),
            }),
            end: EndCondition::Duration(0.1),
            display_rate: 100.0,
            wire_sample_spacing: 2.0,
            two_way_coupling: false,
        };
        let mut sim = Simulation::new(&params).expect("valid");
        let mut frames = Vec::new();
        let outcome = simulation::run(&mut sim, &AtomicBool::new(false), |f| {
            frames.push(f);
            true
        });
        assert_eq!(outcome, simulation::RunOutcome::Completed);
        // A contact loss (events and marks, rows among the columns) from step 250 to 349.
        for frame in &mut frames[250..350] {
            frame.contact[0].contact_force = -1.0;
            frame.contact[0].on_wire = true;
        }
        let summary = sim.summary(outcome.stop_reason(), 0.0);
        let scene = sim.scene();
        let snapshots = frames.iter().filter(|f| f.snapshot.is_some()).count();
        assert!(snapshots >= 10, "{snapshots} snapshots");
        let dir = std::env::temp_dir();
        let mut values = Vec::new();
        for (name, block) in [("columns", RowBlock::default()), ("rows", RowBlock::rows())] {
            let path = dir.join(format!("ctsim-snapshot-{name}-{}.rrd", std::process::id()));
            let rec = open_stream(&Sink::Save(path.clone()), &scene).expect("stream opens");
            let (tx, rx) = recorder_channel();
            for batch in frames.chunks(FRAME_BATCH) {
                tx.send(RecorderMsg::Frames(batch.to_vec())).expect("open");
            }
            tx.send(RecorderMsg::Finish(summary.clone())).expect("open");
            drop(tx);
            // Blocks of 3 snapshots: the runs of rows cross blocks.
            let config = RecorderConfig {
                snapshot_block: 3,
                ..RecorderConfig::default()
            };
            let stats =
                record_into(rec, &scene, "", &config, &rx, block, Arc::default()).expect("records");
            assert_eq!(stats.snapshots, snapshots as u64);
            values.push(temporal_values(&path));
            std::fs::remove_file(&path).ok();
        }
        let (columns, rows) = (&values[0], &values[1]);
        // Both hold every snapshot entity at every snapshot, and the events.
        let at_snapshots = |entity: &str| {
            rows.keys()
                .filter(|(e, c, _)| e == entity && c.contains("translation"))
                .count()
        };
        for entity in ["/world/train/unit_1/body", "/world/pantograph_1/frame"] {
            assert_eq!(at_snapshots(entity), snapshots, "{entity}");
        }
        for entity in [
            "/world/track/rail",
            "/world/catenary/droppers",
            "/events/contact_loss",
        ] {
            assert!(rows.keys().any(|(e, _, _)| e == entity), "{entity}");
        }
        let only = |a: &BTreeMap<_, _>, b: &BTreeMap<_, _>| {
            a.keys()
                .filter(|k| !b.contains_key(*k))
                .take(5)
                .cloned()
                .collect::<Vec<(String, String, String)>>()
        };
        assert_eq!(only(columns, rows), Vec::<(String, String, String)>::new());
        assert_eq!(only(rows, columns), Vec::<(String, String, String)>::new());
        for (key, value) in rows {
            assert_eq!(&columns[key], value, "{key:?}");
        }
    }
}
