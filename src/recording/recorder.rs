//! The recorder thread: receives [`Frame`]s over a bounded channel and turns them into the
//! recording. It alone touches the [`RecordingStream`]; the simulation only sends plain data.
//!
//! Rerun's time is per thread, so the recorder sets `step`, `sim_time` and `position` itself
//! before each snapshot; the time series carry their own time columns (see [`super::series`]).
//!
//! Whatever ends the run (a [`RecorderMsg::Finish`], the channel closing on Ctrl-C or a
//! numerical error, an error of the recorder itself, even a panic that unwinds), the stream is
//! owned by [`record`] and dropped when it returns, which writes the `.rrd` footer. (The one
//! exception: a live viewer that stops taking data, see [`RecordingError::Flush`].)

use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, Sender};
use rerun::components::{Scalar, Text};
use rerun::{AnyValues, RecordingStream, TextDocument, TimeCell};

use super::series::{position_mm, sim_time_nanos, SeriesBuffer};
use super::{paths, scene3d, text, RecorderConfig, RecordingError};
use crate::report::Summary;
use crate::simulation::{Frame, Scene};

/// Capacity of the frame channel: 1024 frames, about 0.1 s of simulated time at dt = 1e-4 s.
/// A frame without a snapshot is a few hundred bytes, a snapshot ~10 kB per 1000 rail nodes, so
/// a full channel holds at most a few MB; when it is full the simulation waits (back-pressure).
pub const CHANNEL_CAPACITY: usize = 1024;

/// A message to the recorder.
#[derive(Debug, Clone)]
pub enum RecorderMsg {
    /// The output of one time step.
    Frame(Frame),
    /// The run is over: log the summary and close the recording.
    Finish(Summary),
}

/// The bounded channel between the simulation and the recorder ([`CHANNEL_CAPACITY`]).
pub fn recorder_channel() -> (Sender<RecorderMsg>, Receiver<RecorderMsg>) {
    crossbeam_channel::bounded(CHANNEL_CAPACITY)
}

/// What the recorder wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct RecorderStats {
    /// Frames received.
    pub frames: u64,
    /// Frames with a snapshot (3D scene updates).
    pub snapshots: u64,
    /// Number of time series.
    pub series: usize,
    /// Rows written to each time series (equals `frames` when every step is recorded).
    pub rows_per_series: u64,
    /// Whether a [`RecorderMsg::Finish`] with the summary arrived (false: the channel closed
    /// first, e.g. on Ctrl-C or a numerical error).
    pub finished: bool,
    /// Wall time from the start of recording to the stream being closed.
    pub wall_time: Duration,
}

/// The running recorder thread.
#[derive(Debug)]
pub struct RecorderHandle {
    handle: JoinHandle<Result<RecorderStats, RecordingError>>,
}

impl RecorderHandle {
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
    let handle = std::thread::Builder::new()
        .name("ctsim-recorder".into())
        .spawn(move || record(rec, &scene, &scenario_text, &config, &rx))
        .map_err(RecordingError::SpawnThread)?;
    Ok(RecorderHandle { handle })
}

/// The recorder's work, on the calling thread: logs the static content, then every message of
/// `rx` until a [`RecorderMsg::Finish`] or until the channel closes, then closes the stream.
///
/// On an error the buffered time series are still sent (best effort) before the stream is
/// dropped, so the file holds everything up to the failing frame.
pub fn record(
    rec: RecordingStream,
    scene: &Scene,
    scenario_text: &str,
    config: &RecorderConfig,
    rx: &Receiver<RecorderMsg>,
) -> Result<RecorderStats, RecordingError> {
    let start = Instant::now();
    let mut recorder = Recorder {
        rec,
        scene,
        config,
        series: None,
        frames: 0,
        snapshots: 0,
    };
    let outcome = recorder.run(scenario_text, rx);
    let result = match outcome {
        Ok(finished) => recorder.close().map(|()| finished),
        Err(err) => {
            // Keep what was buffered; the first error is the one reported.
            if let Some(series) = recorder.series.as_mut() {
                series.flush(&recorder.rec).ok();
            }
            Err(err)
        }
    };
    let stats = RecorderStats {
        frames: recorder.frames,
        snapshots: recorder.snapshots,
        series: recorder.series.as_ref().map_or(0, SeriesBuffer::len),
        rows_per_series: recorder.series.as_ref().map_or(0, SeriesBuffer::rows_sent),
        finished: false,
        wall_time: Duration::ZERO,
    };
    let Recorder { rec, .. } = recorder;
    if matches!(result, Err(RecordingError::Flush(_))) {
        // Only a live sink fails to flush; dropping its stuck stream would block forever.
        std::mem::forget(rec);
    } else {
        drop(rec); // closes the stream: the file sink writes its footer.
    }
    let finished = result?;
    Ok(RecorderStats {
        finished,
        wall_time: start.elapsed(),
        ..stats
    })
}

struct Recorder<'a> {
    rec: RecordingStream,
    scene: &'a Scene,
    config: &'a RecorderConfig,
    series: Option<SeriesBuffer>,
    frames: u64,
    snapshots: u64,
}

impl Recorder<'_> {
    /// Returns whether a Finish arrived.
    fn run(
        &mut self,
        scenario_text: &str,
        rx: &Receiver<RecorderMsg>,
    ) -> Result<bool, RecordingError> {
        self.log_static(scenario_text)?;
        for msg in rx {
            match msg {
                RecorderMsg::Frame(frame) => self.frame(&frame)?,
                RecorderMsg::Finish(summary) => {
                    self.flush_series()?;
                    self.log_summary(&summary)?;
                    return Ok(true);
                }
            }
        }
        self.flush_series()?;
        self.rec.log_static(
            paths::SUMMARY,
            &TextDocument::from_markdown(format!(
                "# Results of `{}`\n\nThe run ended before it produced a summary \
                 (interrupted or stopped on an error) after {} frames.\n",
                self.scene.name, self.frames
            )),
        )?;
        Ok(false)
    }

    fn log_static(&self, scenario_text: &str) -> Result<(), RecordingError> {
        let scene = self.scene;
        self.rec.log_static(
            paths::SCENARIO,
            &TextDocument::from_markdown(text::scenario_markdown(
                &scene.name,
                scenario_text,
                self.config.exaggeration,
            )),
        )?;
        self.rec.send_property(
            paths::PROPERTY_INPUTS,
            &AnyValues::default()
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
                .with_component::<Scalar>("display_exaggeration", [self.config.exaggeration]),
        )?;
        scene3d::log_static_scene(&self.rec, scene, self.config)
    }

    fn frame(&mut self, frame: &Frame) -> Result<(), RecordingError> {
        if self.series.is_none() {
            self.series = Some(SeriesBuffer::new(&self.rec, frame)?);
        }
        if let Some(series) = self.series.as_mut() {
            if frame.step.is_multiple_of(self.config.series_every.max(1)) {
                series.push(frame)?;
            }
        }
        self.frames += 1;
        if let Some(snapshot) = &frame.snapshot {
            self.rec
                .set_time_sequence(paths::STEP, i64::try_from(frame.step).unwrap_or(i64::MAX));
            self.rec.set_time(
                paths::SIM_TIME,
                TimeCell::from_duration_nanos(sim_time_nanos(frame.time)),
            );
            self.rec
                .set_time_sequence(paths::POSITION, position_mm(frame.position));
            scene3d::log_snapshot(&self.rec, self.scene, self.config, frame.step, snapshot)?;
            self.snapshots += 1;
        }
        if self
            .series
            .as_ref()
            .is_some_and(|s| s.pending() >= self.config.scalar_block.max(1))
        {
            self.flush_series()?;
        }
        Ok(())
    }

    fn flush_series(&mut self) -> Result<(), RecordingError> {
        match self.series.as_mut() {
            Some(series) => series.flush(&self.rec),
            None => Ok(()),
        }
    }

    fn log_summary(&self, summary: &Summary) -> Result<(), RecordingError> {
        self.rec.log_static(
            paths::SUMMARY,
            &TextDocument::from_markdown(text::summary_markdown(summary)),
        )?;
        // Per-pantograph peaks are arrays in pantograph order (ids 1, 2, …).
        let peaks = |f: fn(&crate::report::BaseSummary) -> f64| -> Vec<f64> {
            summary.pantographs.iter().map(|p| f(&p.base)).collect()
        };
        let results = AnyValues::default()
            .with_component::<Text>("stop_reason", [text::stop_reason_text(summary.stop_reason)])
            .with_component::<Scalar>("simulated_time_s", [summary.simulated_time_s])
            .with_component::<Scalar>("steps", [summary.steps as f64])
            .with_component::<Scalar>("wall_time_s", [summary.wall_time_s])
            .with_component::<Scalar>("real_time_factor", [summary.real_time_factor])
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
        self.rec.send_property(paths::PROPERTY_RESULTS, &results)?;
        Ok(())
    }

    /// Pushes everything to the sink; an unreachable viewer shows up here as an error.
    fn close(&self) -> Result<(), RecordingError> {
        self.rec.flush_blocking().map_err(RecordingError::Flush)
    }
}
