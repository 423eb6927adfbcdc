//! The paper's study (docs/model.md §4): a set of scenarios run in parallel on a bounded number of
//! worker threads, each compared with its **reference run** (immovable pantograph base) of the
//! same speed, in one table written as CSV and JSON.
//!
//! The library part only: [`run_study`] runs the cases and returns their [`CaseResult`]s,
//! [`table`] turns them into [`StudyRow`]s, [`to_csv`], [`to_json`] and [`format_table`] render
//! them. Nothing here prints; `ctsim study` ([`crate::app::study_command`]) does.
//!
//! **Pairing** ([`pair_references`]) is data-driven: a *coupled* case runs both subsystems
//! (`track_dynamics` and a catenary); a *reference* runs the catenary with `track_dynamics`
//! false. The reference of a coupled case is a reference of the same speed, catenary and
//! pantographs, preferably on the same track (per-type references), else the first such one in
//! the set (one reference per speed: with an immovable base the track does not matter).
//!
//! **Differences against the reference** are `coupled − reference` in the quantity's unit
//! (columns `d_*`); the uplift and the contact-force σ are also given as ratios
//! `coupled / reference` (columns `*_ratio`). The base-motion peaks are absolute: those of a
//! reference are zero by definition.
//!
//! Beyond the run summary, each case measures from its frames ([`StudyConfig`]):
//! * the **initial transient**: the base-motion peaks during the first
//!   [`TRANSIENT_WINDOW_S`] of the run (the train entering the section, far from the step at
//!   150 m: 30 m at 60 m/s, 50 m at 100 m/s);
//! * the contact-force statistics in the **zone** [`LOSS_ZONE_M`] (240–270 m, where the paper
//!   sees its contact loss; the built-in paper scenarios evaluate 30–270 m, which holds it, so
//!   its loss events are also the window's: the printed table lists each once);
//! * the largest uplift at the steady arm nearest [`UPLIFT_ARM_M`] (from the summary);
//! * the **accelerations** (from the summary, docs/accelerations.md): in each band
//!   of [`ACCELERATION_BANDS_HZ`], the peak and the RMS of the contact wire's acceleration at
//!   that steady arm (`acc_arm_*`), over the evaluation window (`acc_window_*`: the largest
//!   peak and the quadratic mean of the RMS values of the contact wire's points of the window,
//!   its steady arms and mid-spans), of the pantograph head (`acc_head_*`) and of its frame
//!   (`acc_frame_*`), with their ratios coupled / reference (`acc_*_ratio`).

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use serde::{Deserialize, Serialize};

use crate::catenary::ModelCache;
use crate::recording::{RecorderConfig, Sink};
use crate::report::statistics::{ContactForceStatistics, LossEvent, ACCELERATION_BANDS_HZ};
use crate::report::{BaseSummary, StopReason, Summary};
use crate::runner::{self, RunError, RunOptions};
use crate::simulation::{PantographTraces, Simulation, SimulationParams};
use crate::train_track::params::Suspension;

/// Length of the initial-transient window from the start of the run [s].
pub const TRANSIENT_WINDOW_S: f64 = 0.5;
/// The steady arm whose uplift the table shows [m along the track].
pub const UPLIFT_ARM_M: f64 = 180.0;
/// The zone of the contact-force statistics beyond the evaluation window [m along the track].
pub const LOSS_ZONE_M: (f64, f64) = (240.0, 270.0);
/// Upper bound of the default number of worker threads.
pub const MAX_DEFAULT_JOBS: usize = 8;

/// What a case measures beyond its summary.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StudyConfig {
    /// Length of the initial-transient window [s].
    pub transient_window_s: f64,
    /// The steady arm whose uplift is shown [m].
    pub uplift_arm_m: f64,
    /// The zone of the extra contact-force statistics [m].
    pub zone_m: (f64, f64),
}

impl Default for StudyConfig {
    fn default() -> Self {
        Self {
            transient_window_s: TRANSIENT_WINDOW_S,
            uplift_arm_m: UPLIFT_ARM_M,
            zone_m: LOSS_ZONE_M,
        }
    }
}

/// One case of a study, as given.
#[derive(Debug, Clone)]
pub enum CaseInput {
    /// A valid scenario.
    Ready {
        /// Its parameters.
        params: Box<SimulationParams>,
        /// Its TOML text (logged into the recording).
        scenario_text: String,
    },
    /// A scenario that could not be loaded (it is reported, not run).
    Invalid {
        /// The name or path given.
        name: String,
        /// Why it could not be loaded.
        error: String,
    },
}

impl CaseInput {
    /// A valid case built in code (no scenario text).
    pub fn from_params(params: SimulationParams) -> Self {
        Self::Ready {
            params: Box::new(params),
            scenario_text: String::new(),
        }
    }

    /// The case's name.
    pub fn name(&self) -> &str {
        match self {
            Self::Ready { params, .. } => &params.name,
            Self::Invalid { name, .. } => name,
        }
    }

    fn params(&self) -> Option<&SimulationParams> {
        match self {
            Self::Ready { params, .. } => Some(params),
            Self::Invalid { .. } => None,
        }
    }
}

/// How [`run_study`] runs.
#[derive(Debug, Clone)]
pub struct StudyOptions {
    /// Worker threads (at least 1). Each worker runs its simulation itself and, when
    /// recording, one recorder thread beside it.
    pub jobs: usize,
    /// Folder of the recordings (`<name>.rrd`); `None`: no recording. Without a recording the
    /// display rate of each case is lowered to 1 Hz (the spatial snapshots only feed the
    /// recording; the physics does not depend on it).
    pub out_dir: Option<PathBuf>,
    /// Recorder options.
    pub recorder: RecorderConfig,
    /// What each case measures.
    pub config: StudyConfig,
    /// The spacing along the track of the traces each case keeps for the comparison
    /// recording [m] ([`crate::recording::study::trace_every`]); `None`: no traces.
    pub trace_spacing_m: Option<f64>,
}

impl Default for StudyOptions {
    fn default() -> Self {
        Self {
            jobs: default_jobs(usize::MAX),
            out_dir: None,
            recorder: RecorderConfig::default(),
            config: StudyConfig::default(),
            trace_spacing_m: None,
        }
    }
}

/// The default number of workers for `cases` cases: the available parallelism, at most
/// [`MAX_DEFAULT_JOBS`] and at most `cases`, at least 1.
pub fn default_jobs(cases: usize) -> usize {
    std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(MAX_DEFAULT_JOBS)
        .min(cases)
        .max(1)
}

/// How a case ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CaseStatus {
    /// It ran to its end condition.
    Completed,
    /// It was interrupted or never started (Ctrl-C).
    Interrupted,
    /// It stopped on a numerical error (the results up to there are kept).
    NumericalError,
    /// The scenario could not be loaded.
    Invalid,
    /// The model could not be built, or the recording failed.
    Failed,
}

impl CaseStatus {
    /// The name in the table.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Completed => "completed",
            Self::Interrupted => "interrupted",
            Self::NumericalError => "numerical_error",
            Self::Invalid => "invalid",
            Self::Failed => "failed",
        }
    }
}

/// What one pantograph measured from the frames.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PantographMeasures {
    /// Base-motion peaks during the initial-transient window.
    pub transient: BaseSummary,
    /// Contact-force statistics in the zone, when the pantograph ran through it.
    pub zone: Option<ContactForceStatistics>,
}

/// The result of one case.
#[derive(Debug, Clone)]
pub struct CaseResult {
    /// Scenario name (or the name/path given, for an invalid one).
    pub name: String,
    /// How it ended.
    pub status: CaseStatus,
    /// The error, if any (load, build, numerical or recording).
    pub error: Option<String>,
    /// Its parameters (for the pairing), when it was valid.
    pub params: Option<SimulationParams>,
    /// The summary, when it ran.
    pub summary: Option<Summary>,
    /// Per pantograph, what was measured from the frames.
    pub measures: Vec<PantographMeasures>,
    /// The recording written, if any.
    pub recording: Option<PathBuf>,
    /// Per pantograph, the traces kept for the comparison recording
    /// ([`StudyOptions::trace_spacing_m`]; empty without).
    pub traces: Vec<PantographTraces>,
}

impl CaseResult {
    fn not_run(input: &CaseInput, status: CaseStatus, error: String) -> Self {
        Self {
            name: input.name().to_string(),
            status,
            error: Some(error),
            params: input.params().cloned(),
            summary: None,
            measures: Vec::new(),
            recording: None,
            traces: Vec::new(),
        }
    }
}

/// Runs `cases` on `options.jobs` worker threads (each takes the next case not yet started)
/// and returns their results in the order of `cases`. `on_done` is called (from the worker)
/// as each case ends. A case that fails does not stop the others; raising `stop` interrupts
/// the running cases after their current step and starts no new one.
pub fn run_study(
    cases: &[CaseInput],
    options: &StudyOptions,
    stop: &Arc<AtomicBool>,
    on_done: &(dyn Fn(&CaseResult) + Sync),
) -> Vec<CaseResult> {
    let next = AtomicUsize::new(0);
    // Each distinct catenary (parameters and time step) is built once, by the first case that
    // needs it; the others share it.
    let models = ModelCache::new();
    let results: Mutex<Vec<Option<CaseResult>>> = Mutex::new(vec![None; cases.len()]);
    let jobs = options.jobs.max(1).min(cases.len().max(1));
    std::thread::scope(|s| {
        for _ in 0..jobs {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(case) = cases.get(i) else { break };
                let result = if stop.load(Ordering::Relaxed) {
                    CaseResult::not_run(case, CaseStatus::Interrupted, "not started".into())
                } else {
                    // A panicking case (a bug) is reported like a failed one.
                    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                        run_case(case, options, stop, &models)
                    }))
                    .unwrap_or_else(|_| {
                        CaseResult::not_run(case, CaseStatus::Failed, "the case panicked".into())
                    })
                };
                on_done(&result);
                results.lock().expect("no worker panicked")[i] = Some(result);
            });
        }
    });
    results
        .into_inner()
        .expect("no worker panicked")
        .into_iter()
        .zip(cases)
        .map(|(r, c)| {
            r.unwrap_or_else(|| {
                CaseResult::not_run(c, CaseStatus::Failed, "the worker thread panicked".into())
            })
        })
        .collect()
}

/// Runs one case (with its recorder thread when recording), through [`runner::execute`], its
/// catenary model taken from `models`.
pub fn run_case(
    case: &CaseInput,
    options: &StudyOptions,
    stop: &Arc<AtomicBool>,
    models: &ModelCache,
) -> CaseResult {
    let (params, scenario_text) = match case {
        CaseInput::Invalid { error, .. } => {
            return CaseResult::not_run(case, CaseStatus::Invalid, error.clone())
        }
        CaseInput::Ready {
            params,
            scenario_text,
        } => (params.as_ref(), scenario_text),
    };
    let mut params = params.clone();
    if options.out_dir.is_none() {
        params.display_rate = 1.0;
    }
    let mut result = CaseResult {
        name: params.name.clone(),
        status: CaseStatus::Failed,
        error: None,
        params: Some(params.clone()),
        summary: None,
        measures: Vec::new(),
        recording: None,
        traces: Vec::new(),
    };
    let every = options.trace_spacing_m.map_or(0, |spacing| {
        crate::recording::study::trace_every(&params, spacing)
    });
    let sim = match Simulation::with_models(&params, models) {
        Ok(sim) => sim
            .with_initial_window(options.config.transient_window_s)
            .with_statistics_window(options.config.zone_m.0, options.config.zone_m.1)
            .with_traces(every),
        Err(e) => {
            result.error = Some(format!("cannot build the model: {e}"));
            return result;
        }
    };
    let path = options
        .out_dir
        .as_ref()
        .map(|dir| dir.join(format!("{}.rrd", params.name)));
    let run_options = RunOptions {
        sink: path.clone().map(Sink::Save),
        recorder: options.recorder.clone(),
        ..RunOptions::default()
    };
    let report = match runner::execute(sim, scenario_text, stop.clone(), &run_options, |_| {}) {
        Ok(r) => r,
        Err(e) => {
            if !matches!(e, RunError::Open(_)) {
                result.recording = path;
            }
            result.error = Some(e.to_string());
            return result;
        }
    };
    result.recording = path;
    result.status = match report.outcome.stop_reason() {
        StopReason::Completed => CaseStatus::Completed,
        StopReason::Interrupted => CaseStatus::Interrupted,
        StopReason::RecorderGone => CaseStatus::Failed,
        StopReason::NumericalError => CaseStatus::NumericalError,
    };
    result.error = report.outcome.error().map(|e| e.to_string());
    let observer = report.simulation.observer();
    let zone = options.config.zone_m;
    result.measures = observer
        .initial_peaks()
        .iter()
        .enumerate()
        .map(|(p, transient)| PantographMeasures {
            transient: *transient,
            zone: observer.contact_force_statistics(p, zone.0, zone.1),
        })
        .collect();
    result.traces = observer.traces();
    result.summary = Some(report.summary);
    result
}

/// The role of a case in the study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// Both subsystems run.
    Coupled,
    /// The catenary runs with an immovable base.
    Reference,
    /// Anything else (no catenary).
    Other,
}

/// The role of a case.
pub fn role(p: &SimulationParams) -> Role {
    match (p.catenary.is_some(), p.track_dynamics) {
        (true, true) => Role::Coupled,
        (true, false) => Role::Reference,
        (false, _) => Role::Other,
    }
}

/// For each case, the index of its reference run among `cases` (`None` for the references
/// themselves, for invalid cases and when there is none): a reference of the same speed
/// (within 1e-9 relative), the same catenary setup and the same pantographs; of those, the one
/// on the same track if any, else the first.
pub fn pair_references(cases: &[Option<&SimulationParams>]) -> Vec<Option<usize>> {
    cases
        .iter()
        .map(|c| {
            let c = (*c)?;
            if role(c) != Role::Coupled {
                return None;
            }
            let speed = c.train_track.train.speed;
            let candidates: Vec<usize> = cases
                .iter()
                .enumerate()
                .filter_map(|(j, r)| {
                    let r = (*r)?;
                    let rs = r.train_track.train.speed;
                    (role(r) == Role::Reference
                        && (rs - speed).abs() <= 1e-9 * speed.abs().max(1.0)
                        && r.catenary == c.catenary
                        && r.train_track.train.pantographs == c.train_track.train.pantographs)
                        .then_some(j)
                })
                .collect();
            candidates
                .iter()
                .copied()
                .find(|&j| cases[j].is_some_and(|r| r.train_track.track == c.train_track.track))
                .or_else(|| candidates.first().copied())
        })
        .collect()
}

/// One row of the comparison table: one pantograph of one case. `None` is an empty CSV cell
/// and a JSON `null`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyRow {
    /// Scenario name.
    pub scenario: String,
    /// How the case ended.
    pub status: CaseStatus,
    /// Its error, if any.
    pub error: Option<String>,
    /// Coupled, reference or other.
    pub role: Option<Role>,
    /// The reference it is compared with (coupled cases).
    pub reference: Option<String>,
    /// Train speed [m/s].
    pub speed_m_s: Option<f64>,
    /// `two_stage` or `primary_only`.
    pub suspension: Option<String>,
    /// `stiff_to_soft` (type 1), `soft_to_stiff` (type 2), `uniform` or `other`.
    pub foundation: Option<String>,
    /// Pantograph id (1-based).
    pub pantograph: Option<usize>,
    /// Peak |W| of the base [mm].
    pub max_abs_displacement_mm: Option<f64>,
    /// Peak |W'| [m/s].
    pub max_abs_velocity_m_s: Option<f64>,
    /// Peak |W''| [m/s²].
    pub max_abs_acceleration_m_s2: Option<f64>,
    /// Peak |W| in the initial-transient window [mm].
    pub transient_max_abs_displacement_mm: Option<f64>,
    /// Peak |W'| in the initial-transient window [m/s].
    pub transient_max_abs_velocity_m_s: Option<f64>,
    /// Peak |W''| in the initial-transient window [m/s²].
    pub transient_max_abs_acceleration_m_s2: Option<f64>,
    /// Contact force (evaluation window, 20 Hz filtered): mean [N].
    pub cf_mean_n: Option<f64>,
    /// σ [N].
    pub cf_std_n: Option<f64>,
    /// Fm + 3σ [N].
    pub cf_stat_max_n: Option<f64>,
    /// Fm − 3σ [N].
    pub cf_stat_min_n: Option<f64>,
    /// Actual maximum [N].
    pub cf_max_n: Option<f64>,
    /// Actual minimum [N].
    pub cf_min_n: Option<f64>,
    /// Share of contact loss in the window (unfiltered) [%].
    pub cf_contact_loss_percent: Option<f64>,
    /// Contact-loss events in the evaluation window, positions along the track [m].
    pub cf_loss_events: Vec<LossEvent>,
    /// Contact force in the zone: σ [N].
    pub zone_std_n: Option<f64>,
    /// Zone: actual minimum (filtered) [N].
    pub zone_min_n: Option<f64>,
    /// Zone: actual maximum (filtered) [N].
    pub zone_max_n: Option<f64>,
    /// Zone: share of contact loss [%].
    pub zone_contact_loss_percent: Option<f64>,
    /// Contact-loss events in the zone [m].
    pub zone_loss_events: Vec<LossEvent>,
    /// Position of the steady arm of the uplift column [m].
    pub uplift_arm_x_m: Option<f64>,
    /// Largest contact-wire uplift there [mm].
    pub uplift_mm: Option<f64>,
    /// Coupled − reference: mean contact force [N].
    pub d_cf_mean_n: Option<f64>,
    /// Coupled − reference: σ [N].
    pub d_cf_std_n: Option<f64>,
    /// Coupled / reference: σ.
    pub cf_std_ratio: Option<f64>,
    /// Coupled − reference: actual maximum [N].
    pub d_cf_max_n: Option<f64>,
    /// Coupled − reference: actual minimum [N].
    pub d_cf_min_n: Option<f64>,
    /// Coupled − reference: contact loss [percentage points].
    pub d_cf_contact_loss_percent: Option<f64>,
    /// Coupled − reference: zone σ [N].
    pub d_zone_std_n: Option<f64>,
    /// Coupled − reference: zone minimum [N].
    pub d_zone_min_n: Option<f64>,
    /// Coupled − reference: uplift [mm].
    pub d_uplift_mm: Option<f64>,
    /// Coupled / reference: uplift.
    pub uplift_ratio: Option<f64>,
    /// The acceleration columns ([`acceleration_columns`]) and their values [m/s²] or ratios
    /// (coupled / reference), keyed by column name; every column is present (`None` where
    /// there is no value).
    #[serde(flatten)]
    pub accelerations: std::collections::BTreeMap<String, Option<f64>>,
}

/// Where the study reads an acceleration: the contact wire at the steady arm of the uplift
/// column, over the evaluation window, the pantograph head, the pantograph frame (the mass the
/// base drives).
pub const ACCELERATION_PLACES: [&str; 4] = ["arm", "window", "head", "frame"];
/// What it reads: the peak and the RMS.
pub const ACCELERATION_MEASURES: [&str; 2] = ["peak", "rms"];

/// The name of the column of `place`, `measure` and the band `band_hz`: its value
/// (`acc_arm_peak_20hz_m_s2`) or, with `ratio`, its ratio coupled / reference
/// (`acc_arm_peak_20hz_ratio`).
pub fn acceleration_column(place: &str, measure: &str, band_hz: f64, ratio: bool) -> String {
    let unit = if ratio { "ratio" } else { "m_s2" };
    format!("acc_{place}_{measure}_{}hz_{unit}", band_hz.round() as i64)
}

/// Every acceleration column in the order of [`COLUMNS`]: per band, per place, per measure,
/// the value, then the same for the ratios.
pub fn acceleration_columns() -> Vec<String> {
    let mut out = Vec::new();
    for ratio in [false, true] {
        for &band in &ACCELERATION_BANDS_HZ {
            for place in ACCELERATION_PLACES {
                for measure in ACCELERATION_MEASURES {
                    out.push(acceleration_column(place, measure, band, ratio));
                }
            }
        }
    }
    out
}

/// The CSV columns, in order (also the JSON keys of a row).
pub const COLUMNS: &[&str] = &[
    "scenario",
    "status",
    "error",
    "role",
    "reference",
    "speed_m_s",
    "suspension",
    "foundation",
    "pantograph",
    "max_abs_displacement_mm",
    "max_abs_velocity_m_s",
    "max_abs_acceleration_m_s2",
    "transient_max_abs_displacement_mm",
    "transient_max_abs_velocity_m_s",
    "transient_max_abs_acceleration_m_s2",
    "cf_mean_n",
    "cf_std_n",
    "cf_stat_max_n",
    "cf_stat_min_n",
    "cf_max_n",
    "cf_min_n",
    "cf_contact_loss_percent",
    "cf_loss_events",
    "zone_std_n",
    "zone_min_n",
    "zone_max_n",
    "zone_contact_loss_percent",
    "zone_loss_events",
    "uplift_arm_x_m",
    "uplift_mm",
    "d_cf_mean_n",
    "d_cf_std_n",
    "cf_std_ratio",
    "d_cf_max_n",
    "d_cf_min_n",
    "d_cf_contact_loss_percent",
    "d_zone_std_n",
    "d_zone_min_n",
    "d_uplift_mm",
    "uplift_ratio",
    "acc_arm_peak_20hz_m_s2",
    "acc_arm_rms_20hz_m_s2",
    "acc_window_peak_20hz_m_s2",
    "acc_window_rms_20hz_m_s2",
    "acc_head_peak_20hz_m_s2",
    "acc_head_rms_20hz_m_s2",
    "acc_frame_peak_20hz_m_s2",
    "acc_frame_rms_20hz_m_s2",
    "acc_arm_peak_20hz_ratio",
    "acc_arm_rms_20hz_ratio",
    "acc_window_peak_20hz_ratio",
    "acc_window_rms_20hz_ratio",
    "acc_head_peak_20hz_ratio",
    "acc_head_rms_20hz_ratio",
    "acc_frame_peak_20hz_ratio",
    "acc_frame_rms_20hz_ratio",
];

fn suspension_name(s: Suspension) -> &'static str {
    match s {
        Suspension::TwoStage => "two_stage",
        Suspension::PrimaryOnly { .. } => "primary_only",
    }
}

fn foundation_name(p: &SimulationParams) -> &'static str {
    let seg = &p.train_track.track.segments;
    match (seg.first(), seg.last()) {
        (Some(a), Some(b)) if seg.len() == 1 || a.stiffness == b.stiffness => "uniform",
        (Some(a), Some(b)) if seg.len() == 2 && a.stiffness > b.stiffness => "stiff_to_soft",
        (Some(a), Some(b)) if seg.len() == 2 && a.stiffness < b.stiffness => "soft_to_stiff",
        _ => "other",
    }
}

/// The uplift at the steady arm nearest `x` (within 1 m).
fn uplift_at(s: &Summary, x: f64) -> Option<(f64, f64)> {
    s.steady_arms
        .iter()
        .filter(|a| (a.x_m - x).abs() <= 1.0)
        .min_by(|a, b| (a.x_m - x).abs().total_cmp(&(b.x_m - x).abs()))
        .map(|a| (a.x_m, a.max_uplift_mm))
}

fn diff(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    Some(a? - b?)
}

fn ratio(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    let b = b?;
    (b != 0.0).then(|| a.map(|a| a / b)).flatten()
}

/// The comparison table of a study: one row per pantograph of each case (one row for a case
/// without results), in the order of `results`, with the differences against the paired
/// reference ([`pair_references`]).
pub fn table(results: &[CaseResult], config: &StudyConfig) -> Vec<StudyRow> {
    let params: Vec<Option<&SimulationParams>> =
        results.iter().map(|r| r.params.as_ref()).collect();
    let pairs = pair_references(&params);
    let base_rows: Vec<Vec<StudyRow>> = results.iter().map(|r| case_rows(r, config)).collect();
    let mut rows = Vec::new();
    for (i, case_rows) in base_rows.iter().enumerate() {
        for row in case_rows {
            let mut row = row.clone();
            if let Some(j) = pairs[i] {
                compare_with_reference(&mut row, &results[j].name, &base_rows[j]);
            }
            rows.push(row);
        }
    }
    rows
}

/// Fills the comparison columns of `row` (one pantograph of a coupled case) against its
/// reference `reference` whose rows (without comparison) are `reference_rows`: the `d_*`
/// differences coupled − reference and the `*_ratio` ratios coupled / reference of the
/// reference's row of the same pantograph. [`table`] and the sweeps' tables
/// ([`crate::sweep`], whose cases and references may run on different machines) both use it.
pub fn compare_with_reference(row: &mut StudyRow, reference: &str, reference_rows: &[StudyRow]) {
    row.reference = Some(reference.to_string());
    let Some(r) = reference_rows
        .iter()
        .find(|r| r.pantograph == row.pantograph && r.pantograph.is_some())
    else {
        return;
    };
    row.d_cf_mean_n = diff(row.cf_mean_n, r.cf_mean_n);
    row.d_cf_std_n = diff(row.cf_std_n, r.cf_std_n);
    row.cf_std_ratio = ratio(row.cf_std_n, r.cf_std_n);
    row.d_cf_max_n = diff(row.cf_max_n, r.cf_max_n);
    row.d_cf_min_n = diff(row.cf_min_n, r.cf_min_n);
    row.d_cf_contact_loss_percent = diff(row.cf_contact_loss_percent, r.cf_contact_loss_percent);
    row.d_zone_std_n = diff(row.zone_std_n, r.zone_std_n);
    row.d_zone_min_n = diff(row.zone_min_n, r.zone_min_n);
    row.d_uplift_mm = diff(row.uplift_mm, r.uplift_mm);
    row.uplift_ratio = ratio(row.uplift_mm, r.uplift_mm);
    for &band in &ACCELERATION_BANDS_HZ {
        for place in ACCELERATION_PLACES {
            for measure in ACCELERATION_MEASURES {
                let value = acceleration_column(place, measure, band, false);
                let get = |row: &StudyRow| row.accelerations.get(&value).copied().flatten();
                let q = ratio(get(row), get(r));
                row.accelerations
                    .insert(acceleration_column(place, measure, band, true), q);
            }
        }
    }
}

/// The rows of one case, without the comparison (one per pantograph; one row without
/// numbers for a case that did not run).
pub fn case_rows(r: &CaseResult, config: &StudyConfig) -> Vec<StudyRow> {
    let p = r.params.as_ref();
    let empty = StudyRow {
        scenario: r.name.clone(),
        status: r.status,
        error: r.error.clone(),
        role: p.map(role),
        reference: None,
        speed_m_s: p.map(|p| p.train_track.train.speed),
        suspension: p.map(|p| suspension_name(p.train_track.train.suspension).to_string()),
        foundation: p.map(|p| foundation_name(p).to_string()),
        pantograph: None,
        max_abs_displacement_mm: None,
        max_abs_velocity_m_s: None,
        max_abs_acceleration_m_s2: None,
        transient_max_abs_displacement_mm: None,
        transient_max_abs_velocity_m_s: None,
        transient_max_abs_acceleration_m_s2: None,
        cf_mean_n: None,
        cf_std_n: None,
        cf_stat_max_n: None,
        cf_stat_min_n: None,
        cf_max_n: None,
        cf_min_n: None,
        cf_contact_loss_percent: None,
        cf_loss_events: Vec::new(),
        zone_std_n: None,
        zone_min_n: None,
        zone_max_n: None,
        zone_contact_loss_percent: None,
        zone_loss_events: Vec::new(),
        uplift_arm_x_m: None,
        uplift_mm: None,
        d_cf_mean_n: None,
        d_cf_std_n: None,
        cf_std_ratio: None,
        d_cf_max_n: None,
        d_cf_min_n: None,
        d_cf_contact_loss_percent: None,
        d_zone_std_n: None,
        d_zone_min_n: None,
        d_uplift_mm: None,
        uplift_ratio: None,
        accelerations: acceleration_columns()
            .into_iter()
            .map(|c| (c, None))
            .collect(),
    };
    let Some(s) = &r.summary else {
        return vec![empty];
    };
    if s.pantographs.is_empty() {
        return vec![empty];
    }
    let uplift = uplift_at(s, config.uplift_arm_m);
    s.pantographs
        .iter()
        .enumerate()
        .map(|(i, ps)| {
            let cf = ps.contact_force.as_ref();
            let m = r.measures.get(i);
            let zone = m.and_then(|m| m.zone.as_ref());
            StudyRow {
                pantograph: Some(ps.id),
                max_abs_displacement_mm: Some(ps.base.max_abs_displacement_mm),
                max_abs_velocity_m_s: Some(ps.base.max_abs_velocity_m_s),
                max_abs_acceleration_m_s2: Some(ps.base.max_abs_acceleration_m_s2),
                transient_max_abs_displacement_mm: m.map(|m| m.transient.max_abs_displacement_mm),
                transient_max_abs_velocity_m_s: m.map(|m| m.transient.max_abs_velocity_m_s),
                transient_max_abs_acceleration_m_s2: m
                    .map(|m| m.transient.max_abs_acceleration_m_s2),
                cf_mean_n: cf.map(|c| c.mean_n),
                cf_std_n: cf.map(|c| c.std_n),
                cf_stat_max_n: cf.map(|c| c.stat_max_n),
                cf_stat_min_n: cf.map(|c| c.stat_min_n),
                cf_max_n: cf.map(|c| c.max_n),
                cf_min_n: cf.map(|c| c.min_n),
                cf_contact_loss_percent: cf.map(|c| c.contact_loss_percent),
                cf_loss_events: cf.map_or_else(Vec::new, |c| c.loss_events.clone()),
                zone_std_n: zone.map(|z| z.std_n),
                zone_min_n: zone.map(|z| z.min_n),
                zone_max_n: zone.map(|z| z.max_n),
                zone_contact_loss_percent: zone.map(|z| z.contact_loss_percent),
                zone_loss_events: zone.map_or_else(Vec::new, |z| z.loss_events.clone()),
                uplift_arm_x_m: uplift.map(|u| u.0),
                uplift_mm: uplift.map(|u| u.1),
                accelerations: acceleration_values(s, ps.id, config, &empty.accelerations),
                ..empty.clone()
            }
        })
        .collect()
}

/// The acceleration columns of pantograph `id`'s row from the summary `s`: the columns of
/// `empty` with the values filled in where the summary has them.
fn acceleration_values(
    s: &Summary,
    id: usize,
    config: &StudyConfig,
    empty: &std::collections::BTreeMap<String, Option<f64>>,
) -> std::collections::BTreeMap<String, Option<f64>> {
    use crate::catenary::{PointPlace, WireName};
    use crate::report::BandStatistics;
    let mut out = empty.clone();
    let Some(a) = &s.accelerations else {
        return out;
    };
    let contact: Vec<_> = a
        .points
        .iter()
        .filter(|p| p.wire == WireName::ContactWire.name())
        .collect();
    let arm = contact
        .iter()
        .filter(|p| p.place == PointPlace::SteadyArm.name())
        .filter(|p| (p.x_m - config.uplift_arm_m).abs() <= 1.0)
        .min_by(|p, q| {
            (p.x_m - config.uplift_arm_m)
                .abs()
                .total_cmp(&(q.x_m - config.uplift_arm_m).abs())
        });
    let head = a.pantographs.iter().find(|p| p.id == id);
    for (b, &band) in a.bands_hz.iter().enumerate() {
        let mut put = |place: &str, v: Option<&BandStatistics>| {
            for (measure, value) in [
                ("peak", v.map(|v| v.peak_m_s2)),
                ("rms", v.map(|v| v.rms_m_s2)),
            ] {
                let column = acceleration_column(place, measure, band, false);
                if out.contains_key(&column) {
                    out.insert(column, value);
                }
            }
        };
        put("arm", arm.and_then(|p| p.bands.get(b)));
        put("head", head.and_then(|p| p.head.get(b)));
        put("frame", head.and_then(|p| p.frame.get(b)));
        // The window: the largest peak, the quadratic mean of the RMS values.
        let bands: Vec<&BandStatistics> = contact.iter().filter_map(|p| p.bands.get(b)).collect();
        let window = (!bands.is_empty()).then(|| BandStatistics {
            band_hz: band,
            peak_m_s2: bands.iter().map(|v| v.peak_m_s2).fold(0.0, f64::max),
            rms_m_s2: (bands.iter().map(|v| v.rms_m_s2 * v.rms_m_s2).sum::<f64>()
                / bands.len() as f64)
                .sqrt(),
        });
        put("window", window.as_ref());
    }
    out
}

/// The JSON document of a study: the conventions and the rows.
#[derive(Debug, Clone, Serialize)]
pub struct StudyDocument<'a> {
    /// How the `d_*` and `*_ratio` columns are formed.
    pub differences: &'static str,
    /// The initial-transient window [s].
    pub transient_window_s: f64,
    /// The zone of the `zone_*` columns [m].
    pub zone_m: (f64, f64),
    /// The steady arm of the uplift columns [m].
    pub uplift_arm_m: f64,
    /// The rows.
    pub rows: &'a [StudyRow],
}

/// The meaning of the comparison columns, as written into the JSON.
pub const DIFFERENCES: &str =
    "d_* = coupled - reference (in the column's unit); *_ratio = coupled / reference; \
     the reference is the immovable-base run of the same speed (base peaks are absolute)";

/// The study as pretty JSON.
pub fn to_json(rows: &[StudyRow], config: &StudyConfig) -> String {
    let doc = StudyDocument {
        differences: DIFFERENCES,
        transient_window_s: config.transient_window_s,
        zone_m: config.zone_m,
        uplift_arm_m: config.uplift_arm_m,
        rows,
    };
    serde_json::to_string_pretty(&doc).expect("the study serialises") + "\n"
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn events_text(e: &[LossEvent]) -> String {
    e.iter()
        .map(|e| format!("{:.2}-{:.2}", e.from_m, e.to_m))
        .collect::<Vec<_>>()
        .join(";")
}

/// The loss events of a row as `ctsim study` prints them: those of the evaluation window, then
/// those of the zone that are not within one of them, in order along the track. The two
/// windows may overlap — the paper's scenarios evaluate 30–270 m and the zone is 240–270 m —
/// and an event in both is the same event, listed once (once the last event of each
/// 100 m/s case was printed twice, "245.89-246.46, 245.89-246.46"). The CSV and the JSON keep
/// the two lists apart, each complete for its window.
fn printed_loss_events(row: &StudyRow) -> Vec<LossEvent> {
    let within = |e: &LossEvent, c: &LossEvent| c.from_m <= e.from_m && e.to_m <= c.to_m;
    let mut all = row.cf_loss_events.clone();
    all.extend(
        row.zone_loss_events
            .iter()
            .filter(|e| !row.cf_loss_events.iter().any(|c| within(e, c))),
    );
    all.sort_by(|a, b| a.from_m.total_cmp(&b.from_m));
    all
}

/// The study as CSV: the header [`COLUMNS`], then one line per row; numbers in full
/// precision, empty cells for missing values, loss events as `from-to;from-to` [m].
pub fn to_csv(rows: &[StudyRow]) -> String {
    to_csv_with(&[], rows.iter().map(|r| (Vec::new(), r)))
}

/// [`to_csv`] with leading columns: `header` names them, each row brings its cells for them
/// (the sweeps' case index and axis values, [`crate::sweep`]).
pub fn to_csv_with<'a>(
    header: &[String],
    rows: impl IntoIterator<Item = (Vec<String>, &'a StudyRow)>,
) -> String {
    let mut head: Vec<String> = header.iter().map(|h| csv_field(h)).collect();
    head.extend(COLUMNS.iter().map(|c| c.to_string()));
    let mut out = head.join(",");
    out.push('\n');
    for (lead, row) in rows {
        let v = serde_json::to_value(row).expect("a row serialises");
        let mut cells: Vec<String> = lead.iter().map(|c| csv_field(c)).collect();
        cells.extend(COLUMNS.iter().map(|&c| match c {
            "cf_loss_events" => events_text(&row.cf_loss_events),
            "zone_loss_events" => events_text(&row.zone_loss_events),
            _ => match &v[c] {
                serde_json::Value::Null => String::new(),
                serde_json::Value::String(s) => csv_field(s),
                other => csv_field(&other.to_string()),
            },
        }));
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

fn cell(v: Option<f64>, decimals: usize) -> String {
    v.map_or_else(|| "-".to_string(), |v| format!("{v:.decimals$}"))
}

/// The table printed by `ctsim study`: base motion and contact force per row, then the
/// comparison with the reference, then the loss events and the errors.
pub fn format_table(rows: &[StudyRow], config: &StudyConfig) -> String {
    use std::fmt::Write as _;
    let w = rows
        .iter()
        .map(|r| r.scenario.len())
        .max()
        .unwrap_or(8)
        .max(8);
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{:w$}  {:>15} {:>8} {:>9} {:>9} {:>9} {:>7} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>7}",
        "scenario",
        "status",
        "|W| mm",
        "|W'| m/s",
        "|W''|m/s²",
        "W''0 m/s²",
        "Fm N",
        "σ N",
        "min N",
        "max N",
        "loss %",
        "σz N",
        "minz N",
        "up mm"
    );
    for r in rows {
        let _ = writeln!(
            o,
            "{:w$}  {:>15} {:>8} {:>9} {:>9} {:>9} {:>7} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>7}",
            r.scenario,
            r.status.as_str(),
            cell(r.max_abs_displacement_mm, 3),
            cell(r.max_abs_velocity_m_s, 4),
            cell(r.max_abs_acceleration_m_s2, 3),
            cell(r.transient_max_abs_acceleration_m_s2, 3),
            cell(r.cf_mean_n, 1),
            cell(r.cf_std_n, 1),
            cell(r.cf_min_n, 1),
            cell(r.cf_max_n, 1),
            cell(r.cf_contact_loss_percent, 2),
            cell(r.zone_std_n, 1),
            cell(r.zone_min_n, 1),
            cell(r.uplift_mm, 2),
        );
    }
    let _ = writeln!(
        o,
        "\n(W''0: peak base acceleration in the first {} s; σz, minz: contact force in {}–{} m; \
         up: uplift at the steady arm at {} m)",
        config.transient_window_s, config.zone_m.0, config.zone_m.1, config.uplift_arm_m
    );
    let compared: Vec<&StudyRow> = rows.iter().filter(|r| r.reference.is_some()).collect();
    if !compared.is_empty() {
        let rw = compared
            .iter()
            .filter_map(|r| r.reference.as_ref().map(|s| s.len()))
            .max()
            .unwrap_or(9)
            .max(9);
        let _ = writeln!(
            o,
            "\nagainst the reference (Δ = coupled − reference, ratio = coupled / reference)"
        );
        let _ = writeln!(
            o,
            "{:w$}  {:rw$} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7}",
            "scenario",
            "reference",
            "ΔFm N",
            "Δσ N",
            "σ ratio",
            "Δmax N",
            "Δmin N",
            "Δloss %",
            "Δσz N",
            "Δup mm",
            "up ratio"
        );
        for r in compared {
            let _ = writeln!(
                o,
                "{:w$}  {:rw$} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7}",
                r.scenario,
                r.reference.as_deref().unwrap_or("-"),
                cell(r.d_cf_mean_n, 1),
                cell(r.d_cf_std_n, 1),
                cell(r.cf_std_ratio, 3),
                cell(r.d_cf_max_n, 1),
                cell(r.d_cf_min_n, 1),
                cell(r.d_cf_contact_loss_percent, 2),
                cell(r.d_zone_std_n, 1),
                cell(r.d_uplift_mm, 2),
                cell(r.uplift_ratio, 4),
            );
        }
    }
    write_accelerations(&mut o, rows, config, w);
    let with_events: Vec<&StudyRow> = rows
        .iter()
        .filter(|r| !r.cf_loss_events.is_empty() || !r.zone_loss_events.is_empty())
        .collect();
    if !with_events.is_empty() {
        let _ = writeln!(o, "\ncontact-loss events [m]");
        for r in with_events {
            let _ = writeln!(
                o,
                "{:w$}  {}",
                r.scenario,
                events_text(&printed_loss_events(r)).replace(';', ", ")
            );
        }
    }
    let errors: Vec<&StudyRow> = rows.iter().filter(|r| r.error.is_some()).collect();
    if !errors.is_empty() {
        let _ = writeln!(o, "\nerrors");
        for r in errors {
            let _ = writeln!(o, "{:w$}  {}", r.scenario, r.error.as_deref().unwrap_or(""));
        }
    }
    o
}

/// The acceleration part of [`format_table`]: per band, the peaks and RMS values of every row
/// with accelerations, then their ratios against the reference next to the ratios of the
/// contact-force σ and of the uplift.
fn write_accelerations(o: &mut String, rows: &[StudyRow], config: &StudyConfig, w: usize) {
    use std::fmt::Write as _;
    let get = |r: &StudyRow, place: &str, measure: &str, band: f64, ratio: bool| {
        r.accelerations
            .get(&acceleration_column(place, measure, band, ratio))
            .copied()
            .flatten()
    };
    for &band in &ACCELERATION_BANDS_HZ {
        let with: Vec<&StudyRow> = rows
            .iter()
            .filter(|r| get(r, "window", "rms", band, false).is_some())
            .collect();
        if with.is_empty() {
            continue;
        }
        let _ = writeln!(
            o,
            "\naccelerations ≤ {band} Hz [m/s²] (arm: contact wire at the steady arm at {} m; \
             window: contact wire over the window, largest peak and quadratic mean of RMS; head)",
            config.uplift_arm_m
        );
        let header = [
            "arm peak",
            "arm rms",
            "win peak",
            "win rms",
            "head peak",
            "head rms",
            "frm peak",
            "frm rms",
        ];
        let _ = write!(o, "{:w$}", "scenario");
        for h in header {
            let _ = write!(o, " {h:>9}");
        }
        let _ = writeln!(o);
        for r in &with {
            let _ = write!(o, "{:w$}", r.scenario);
            for place in ACCELERATION_PLACES {
                for measure in ACCELERATION_MEASURES {
                    let _ = write!(o, " {:>9}", cell(get(r, place, measure, band, false), 3));
                }
            }
            let _ = writeln!(o);
        }
        let compared: Vec<&&StudyRow> = with.iter().filter(|r| r.reference.is_some()).collect();
        if compared.is_empty() {
            continue;
        }
        let _ = writeln!(
            o,
            "ratios coupled / reference ≤ {band} Hz (σ: contact force, up: uplift at the arm)"
        );
        let _ = write!(o, "{:w$}", "scenario");
        for h in header.iter().chain(&["σ", "up"]) {
            let _ = write!(o, " {h:>9}");
        }
        let _ = writeln!(o);
        for r in compared {
            let _ = write!(o, "{:w$}", r.scenario);
            for place in ACCELERATION_PLACES {
                for measure in ACCELERATION_MEASURES {
                    let _ = write!(o, " {:>9}", cell(get(r, place, measure, band, true), 4));
                }
            }
            let _ = writeln!(
                o,
                " {:>9} {:>9}",
                cell(r.cf_std_ratio, 4),
                cell(r.uplift_ratio, 4)
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catenary::{CatenaryParams, PantographParams};
    use crate::report::statistics::{Evaluation, SteadyArmUplift};
    use crate::report::PantographSummary;
    use crate::simulation::{CatenarySetup, EndCondition};
    use crate::train_track::params::{
        DiscontinuityType, TrainTrackParams, PRIMARY_ONLY_STIFFNESS_FACTOR,
    };

    fn params(name: &str, kind: DiscontinuityType, v: f64, coupled: bool) -> SimulationParams {
        SimulationParams {
            name: name.into(),
            train_track: TrainTrackParams::paper(
                kind,
                v,
                Suspension::PrimaryOnly {
                    stiffness_factor: PRIMARY_ONLY_STIFFNESS_FACTOR,
                },
            ),
            track_dynamics: coupled,
            catenary: Some(CatenarySetup {
                params: CatenaryParams::paper(),
                pantograph: PantographParams::default(),
                per_pantograph: Vec::new(),
                start: 0.0,
                evaluation: (60.0, 240.0),
            }),
            end: EndCondition::PantographLeavesSection,
            display_rate: 100.0,
            wire_sample_spacing: 2.0,
            two_way_coupling: false,
        }
    }

    use DiscontinuityType::{Type1, Type2};

    #[test]
    fn one_reference_per_speed_serves_both_types() {
        let c = [
            params("c1_60", Type1, 60.0, true),
            params("c2_100", Type2, 100.0, true),
            params("r60", Type1, 60.0, false),
            params("r100", Type1, 100.0, false),
            params("c1_100", Type1, 100.0, true),
        ];
        let refs: Vec<_> = c.iter().map(Some).collect();
        assert_eq!(
            pair_references(&refs),
            [Some(2), Some(3), None, None, Some(3)]
        );
    }

    #[test]
    fn a_per_type_reference_is_preferred() {
        let c = [
            params("r1_100", Type1, 100.0, false),
            params("r2_100", Type2, 100.0, false),
            params("c2_100", Type2, 100.0, true),
            params("c1_100", Type1, 100.0, true),
        ];
        let refs: Vec<_> = c.iter().map(Some).collect();
        assert_eq!(pair_references(&refs), [None, None, Some(1), Some(0)]);
    }

    #[test]
    fn no_reference_without_the_same_speed_and_catenary() {
        let mut other_catenary = params("r_other", Type1, 100.0, false);
        other_catenary
            .catenary
            .as_mut()
            .unwrap()
            .params
            .terms_per_span += 1;
        let mut no_catenary = params("b_only", Type1, 100.0, false);
        no_catenary.catenary = None;
        let c = [
            params("c", Type1, 100.0, true),
            params("r60", Type1, 60.0, false),
            other_catenary,
            no_catenary,
        ];
        let mut refs: Vec<_> = c.iter().map(Some).collect();
        refs.push(None); // an invalid case
        assert_eq!(pair_references(&refs), [None, None, None, None, None]);
        assert_eq!(role(&c[3]), Role::Other);
    }

    fn result(p: SimulationParams, std_n: f64, uplift_mm: f64) -> CaseResult {
        let coupled = p.track_dynamics;
        CaseResult {
            name: p.name.clone(),
            status: CaseStatus::Completed,
            error: None,
            summary: Some(Summary {
                scenario: p.name.clone(),
                stop_reason: StopReason::Completed,
                simulated_time_s: 3.0,
                steps: 30000,
                dt_s: 1e-4,
                wall_time_s: 1.0,
                real_time_factor: 3.0,
                pantographs: vec![PantographSummary {
                    id: 1,
                    unit: 1,
                    base: BaseSummary {
                        max_abs_displacement_mm: if coupled { 8.0 } else { 0.0 },
                        max_abs_velocity_m_s: 0.05,
                        max_abs_acceleration_m_s2: 1.0,
                    },
                    contact_force: Some(ContactForceStatistics {
                        mean_n: 118.0,
                        std_n,
                        stat_max_n: 118.0 + 3.0 * std_n,
                        stat_min_n: 118.0 - 3.0 * std_n,
                        max_n: 230.0,
                        min_n: 18.0,
                        contact_loss_percent: 2.0,
                        loss_events: vec![
                            LossEvent {
                                from_m: 138.1,
                                to_m: 138.4,
                            },
                            LossEvent {
                                from_m: 175.8,
                                to_m: 176.5,
                            },
                        ],
                        evaluation: Evaluation {
                            from_m: 60.0,
                            to_m: 240.0,
                            filter_hz: 20.0,
                        },
                    }),
                }],
                steady_arms: vec![
                    SteadyArmUplift {
                        x_m: 120.0,
                        max_uplift_mm: 1.0,
                    },
                    SteadyArmUplift {
                        x_m: 180.0,
                        max_uplift_mm: uplift_mm,
                    },
                ],
                dropper_iteration: None,
                accelerations: Some(accelerations(std_n / 40.0)),
                wheel_rail: None,
                viewer_stream: None,
            }),
            measures: vec![PantographMeasures {
                transient: BaseSummary::default(),
                zone: None,
            }],
            params: Some(p),
            recording: None,
            traces: Vec::new(),
        }
    }

    /// Accelerations: the contact wire at 120 m (2 and 1 m/s² in the 20 Hz band) and at the
    /// steady arm at 180 m (4 and 2 m/s²), the head (10 and 5 m/s²); the 200 Hz band ten
    /// times that; all times `scale`.
    fn accelerations(scale: f64) -> crate::report::AccelerationSummary {
        use crate::report::{BandStatistics, PantographAcceleration, PointAcceleration};
        let bands = |peak: f64, rms: f64| {
            vec![
                BandStatistics {
                    band_hz: 20.0,
                    peak_m_s2: scale * peak,
                    rms_m_s2: scale * rms,
                },
                BandStatistics {
                    band_hz: 200.0,
                    peak_m_s2: 10.0 * scale * peak,
                    rms_m_s2: 10.0 * scale * rms,
                },
            ]
        };
        crate::report::AccelerationSummary {
            bands_hz: vec![20.0, 200.0],
            from_m: 60.0,
            to_m: 240.0,
            points: vec![
                PointAcceleration {
                    wire: "contact_wire",
                    place: "mid_span",
                    x_m: 120.0,
                    section: None,
                    bands: bands(2.0, 1.0),
                },
                PointAcceleration {
                    wire: "contact_wire",
                    place: "steady_arm",
                    x_m: 180.0,
                    section: None,
                    bands: bands(4.0, 2.0),
                },
                PointAcceleration {
                    wire: "messenger",
                    place: "mid_span",
                    x_m: 120.0,
                    section: None,
                    bands: bands(100.0, 100.0),
                },
            ],
            pantographs: vec![PantographAcceleration {
                id: 1,
                head: bands(10.0, 5.0),
                frame: bands(1.0, 0.5),
            }],
        }
    }

    fn study_rows() -> Vec<StudyRow> {
        let results = vec![
            result(params("coupled", Type1, 100.0, true), 50.0, 80.0),
            result(params("reference", Type1, 100.0, false), 40.0, 75.0),
            CaseResult::not_run(
                &CaseInput::Invalid {
                    name: "bad, \"file\".toml".into(),
                    error: "bad.toml:4: no".into(),
                },
                CaseStatus::Invalid,
                "bad.toml:4: no".into(),
            ),
        ];
        table(&results, &StudyConfig::default())
    }

    #[test]
    fn table_compares_with_the_reference() {
        let rows = study_rows();
        assert_eq!(rows.len(), 3);
        let c = &rows[0];
        assert_eq!(c.reference.as_deref(), Some("reference"));
        assert_eq!(c.role, Some(Role::Coupled));
        assert_eq!(c.foundation.as_deref(), Some("stiff_to_soft"));
        assert_eq!(c.suspension.as_deref(), Some("primary_only"));
        assert_eq!(c.uplift_arm_x_m, Some(180.0));
        assert_eq!(c.uplift_mm, Some(80.0));
        assert_eq!(c.d_cf_std_n, Some(10.0));
        assert_eq!(c.cf_std_ratio, Some(1.25));
        assert_eq!(c.d_uplift_mm, Some(5.0));
        assert_eq!(c.uplift_ratio, Some(80.0 / 75.0));
        assert_eq!(c.d_cf_mean_n, Some(0.0));
        // Accelerations: the reference's (scale 1), and the coupled case's × 1.25.
        let r = &rows[1];
        let acc = |row: &StudyRow, name: &str| row.accelerations[name].unwrap();
        assert_eq!(acc(r, "acc_arm_peak_20hz_m_s2"), 4.0);
        assert_eq!(acc(r, "acc_arm_rms_20hz_m_s2"), 2.0);
        // The summary's 200 Hz band is not a column (not a reported band).
        assert!(!r.accelerations.contains_key("acc_arm_rms_200hz_m_s2"));
        assert_eq!(acc(r, "acc_head_peak_20hz_m_s2"), 10.0);
        assert_eq!(acc(r, "acc_frame_rms_20hz_m_s2"), 0.5);
        // The window: the contact wire only (not the messenger), the largest peak and the
        // quadratic mean of the RMS values.
        assert_eq!(acc(r, "acc_window_peak_20hz_m_s2"), 4.0);
        assert!((acc(r, "acc_window_rms_20hz_m_s2") - 2.5f64.sqrt()).abs() < 1e-12);
        for name in acceleration_columns()
            .iter()
            .filter(|c| c.ends_with("_ratio"))
        {
            assert!((acc(c, name) - 1.25).abs() < 1e-12, "{name}");
            assert_eq!(r.accelerations[name], None, "{name}");
        }
        assert_eq!(rows[1].reference, None);
        assert_eq!(rows[1].d_cf_std_n, None);
        assert_eq!(rows[2].status, CaseStatus::Invalid);
        assert_eq!(rows[2].max_abs_displacement_mm, None);
    }

    #[test]
    fn the_acceleration_columns_are_the_last_columns() {
        let acc = acceleration_columns();
        assert_eq!(acc.len(), ACCELERATION_BANDS_HZ.len() * 4 * 2 * 2);
        assert_eq!(&COLUMNS[COLUMNS.len() - acc.len()..], acc.as_slice());
        assert_eq!(acc[0], "acc_arm_peak_20hz_m_s2");
        assert_eq!(acc[acc.len() - 1], "acc_frame_rms_20hz_ratio");
    }

    #[test]
    fn csv_has_the_header_and_one_line_per_row() {
        let csv = to_csv(&study_rows());
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 4);
        assert_eq!(lines[0], COLUMNS.join(","));
        assert!(lines[0].starts_with(
            "scenario,status,error,role,reference,speed_m_s,suspension,foundation,pantograph,\
             max_abs_displacement_mm,max_abs_velocity_m_s,max_abs_acceleration_m_s2,"
        ));
        let cells: Vec<&str> = lines[1].split(',').collect();
        assert_eq!(cells.len(), COLUMNS.len(), "{}", lines[1]);
        let at = |name: &str| cells[COLUMNS.iter().position(|c| *c == name).unwrap()];
        assert_eq!(at("scenario"), "coupled");
        assert_eq!(at("status"), "completed");
        assert_eq!(at("error"), "");
        assert_eq!(at("role"), "coupled");
        assert_eq!(at("reference"), "reference");
        assert_eq!(at("speed_m_s"), "100.0");
        assert_eq!(at("max_abs_displacement_mm"), "8.0");
        assert_eq!(at("cf_loss_events"), "138.10-138.40;175.80-176.50");
        assert_eq!(at("zone_std_n"), "");
        assert_eq!(at("d_cf_std_n"), "10.0");
        assert_eq!(at("uplift_mm"), "80.0");
        // A field with a comma or a quote is quoted.
        assert!(
            lines[3].starts_with("\"bad, \"\"file\"\".toml\",invalid,"),
            "{}",
            lines[3]
        );
    }

    #[test]
    fn json_has_the_conventions_and_every_column_per_row() {
        let rows = study_rows();
        let v: serde_json::Value =
            serde_json::from_str(&to_json(&rows, &StudyConfig::default())).unwrap();
        assert!(v["differences"]
            .as_str()
            .unwrap()
            .contains("coupled - reference"));
        assert_eq!(v["transient_window_s"], 0.5);
        assert_eq!(v["uplift_arm_m"], 180.0);
        assert_eq!(v["zone_m"], serde_json::json!([240.0, 270.0]));
        let row = v["rows"][0].as_object().unwrap();
        assert_eq!(row.len(), COLUMNS.len());
        for c in COLUMNS {
            assert!(row.contains_key(*c), "{c}");
        }
        assert_eq!(v["rows"][0]["cf_loss_events"][1]["from_m"], 175.8);
        assert!(v["rows"][2]["max_abs_displacement_mm"].is_null());
    }

    #[test]
    fn printed_table_shows_rows_comparison_events_and_errors() {
        let t = format_table(&study_rows(), &StudyConfig::default());
        assert!(t.contains("coupled") && t.contains("invalid"), "{t}");
        assert!(
            t.contains("against the reference") && t.contains("1.250"),
            "{t}"
        );
        assert!(t.contains("138.10-138.40, 175.80-176.50"), "{t}");
        assert!(t.contains("bad.toml:4: no"), "{t}");
        assert!(
            t.contains("accelerations ≤ 20 Hz") && !t.contains("≤ 200 Hz"),
            "{t}"
        );
        assert!(
            t.contains("ratios coupled / reference ≤ 20 Hz") && t.contains("1.2500"),
            "{t}"
        );
    }

    /// With the evaluation window (30–270 m) holding the zone (240–270 m), the event
    /// at 245.89 m is in both lists; `ctsim study` printed it twice.
    #[test]
    fn an_event_in_both_the_window_and_the_zone_is_printed_once() {
        let event = |from_m, to_m| LossEvent { from_m, to_m };
        let mut coupled = result(params("coupled", Type1, 100.0, true), 50.0, 80.0);
        let cf = coupled.summary.as_mut().unwrap().pantographs[0]
            .contact_force
            .as_mut()
            .unwrap();
        cf.evaluation = Evaluation {
            from_m: 30.0,
            to_m: 270.0,
            filter_hz: 20.0,
        };
        cf.loss_events = vec![event(138.1, 138.4), event(245.89, 246.46)];
        let mut zone = cf.clone();
        zone.evaluation.from_m = 240.0;
        // The zone's own list: the shared event and one the window does not hold (were the
        // window to end at 245 m, it would hold only its first part).
        zone.loss_events = vec![event(245.89, 246.46), event(271.0, 271.5)];
        coupled.measures[0].zone = Some(zone);
        let rows = table(&[coupled], &StudyConfig::default());
        let t = format_table(&rows, &StudyConfig::default());
        let line = t
            .lines()
            .skip_while(|l| !l.starts_with("contact-loss events"))
            .nth(1)
            .unwrap();
        assert!(
            line.ends_with("138.10-138.40, 245.89-246.46, 271.00-271.50"),
            "{t}"
        );
        // The CSV keeps both lists, each complete.
        let csv = to_csv(&rows);
        assert!(csv.contains(",138.10-138.40;245.89-246.46,"), "{csv}");
        assert!(csv.contains(",245.89-246.46;271.00-271.50,"), "{csv}");
    }

    #[test]
    fn invalid_and_unbuildable_cases_do_not_stop_the_others() {
        let mut broken = params("broken", Type1, 100.0, true);
        broken.train_track.track.length = -1.0;
        let mut short = params("short", Type1, 100.0, false);
        short.end = EndCondition::Duration(2e-3);
        let cases = [
            CaseInput::Invalid {
                name: "x.toml".into(),
                error: "no".into(),
            },
            CaseInput::from_params(broken),
            CaseInput::from_params(short),
        ];
        let done = AtomicUsize::new(0);
        let options = StudyOptions {
            jobs: 2,
            ..StudyOptions::default()
        };
        let r = run_study(
            &cases,
            &options,
            &std::sync::Arc::new(AtomicBool::new(false)),
            &|_| {
                done.fetch_add(1, Ordering::Relaxed);
            },
        );
        assert_eq!(done.load(Ordering::Relaxed), 3);
        assert_eq!(r[0].status, CaseStatus::Invalid);
        assert_eq!(r[2].status, CaseStatus::Completed, "{:?}", r[2].error);
        assert_eq!(r[2].summary.as_ref().unwrap().steps, 20);
        assert_eq!(r[2].measures.len(), 1);
        // The broken one either fails to build or is caught by the model; it never panics.
        assert_ne!(r[1].status, CaseStatus::Completed);
    }

    #[test]
    fn a_coupled_case_records_into_the_out_dir() {
        let dir = std::env::temp_dir().join(format!("ctsim-study-unit-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut p = params("rec_case", Type2, 100.0, true);
        p.end = EndCondition::Duration(0.01);
        p.train_track.dt = 5e-4;
        let options = StudyOptions {
            jobs: 1,
            out_dir: Some(dir.clone()),
            ..StudyOptions::default()
        };
        let r = run_study(
            &[CaseInput::from_params(p)],
            &options,
            &std::sync::Arc::new(AtomicBool::new(false)),
            &|_| {},
        );
        assert_eq!(r[0].status, CaseStatus::Completed, "{:?}", r[0].error);
        let path = dir.join("rec_case.rrd");
        assert_eq!(r[0].recording.as_deref(), Some(path.as_path()));
        assert!(std::fs::metadata(&path).unwrap().len() > 0);
        // The transient window covers the whole 0.01 s run: its peaks are the run's.
        let s = r[0].summary.as_ref().unwrap();
        assert_eq!(r[0].measures[0].transient, s.pantographs[0].base);
        assert!(s.pantographs[0].base.max_abs_acceleration_m_s2 > 0.0);
        std::fs::remove_dir_all(&dir).ok();
    }
}
