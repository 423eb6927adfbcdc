//! The comparison recording of a study: `study.rrd`, written by `ctsim study`, by
//! `ctsim study --sweep` and by `ctsim study merge` beside `study.csv` (docs/recording.md,
//! "The study's comparison recording").
//!
//! It is built from what the cases keep anyway, not from a second run: each case's observer
//! keeps, at every n-th step while a pantograph's contact point is in the evaluation window,
//! the contact force as the statistics read it (20 Hz low-pass, out of the streamed filter of
//! `crate::report::statistics`) and the base motion W, W′, W″ (the [`Trace`]s of
//! [`crate::simulation::Observer::with_traces`]). n is chosen per case from a spacing along
//! the track ([`trace_spacing`]: every sample of every series of the study within
//! [`SERIES_BUDGET_BYTES`], and no finer than [`MIN_SPACING_M`]), so the spacing is the same
//! for a coupled case and its reference (same speed and time step: the same steps).
//!
//! What it holds (entity paths; `<case>` is the case's scenario name):
//! * `study/contact_force/<case>/pantograph_<p>`: the filtered contact force [N] on the timeline
//!   `position_mm` (the contact point along the track, whole millimetres; Rerun's timelines are
//!   integers) and on `step`;
//! * `study/contact_force_difference/<case>/pantograph_<p>`: coupled − reference at the same
//!   positions [N];
//! * `study/pantograph_base/{displacement,velocity,acceleration}/<case>/pantograph_<p>`: W [mm],
//!   W′ [m/s], W″ [m/s²] of the coupled cases;
//! * `study/ratios/<column>/…`: the ratios coupled / reference (σ, uplift, accelerations) as
//!   bar charts (static);
//! * for a sweep, `sweep/<axis>/<column>`: every numeric result of the table against each
//!   numeric axis, on a timeline of that axis, one series per value of the other axes;
//! * `summary`: the study's tables (markdown), with the cases that are not recorded named;
//! * the property `study` (what kind of recording it is, [`paths::PROPERTY_STUDY`]) and `ctsim`.
//!
//! A shard of a sweep keeps its cases' traces in `traces-<label>.bin` ([`write_traces`]) beside
//! its results file, so that the merge writes the recording case by case
//! ([`StudyRecorder::add_case`]) without holding every series at once.

use std::collections::BTreeMap;
use std::io::{BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

use rerun::blueprint::components::ContainerKind;
use rerun::components::{Scalar, Text};
use rerun::{
    AnyValues, BarChart, ComponentIdentifier, EntityPath, EntityPathPart, RecordingStream, Scalars,
    SeriesLines, TextDocument, TimeColumn,
};

use super::blueprint::{layout_messages, LayoutNode};
use super::chunks::{send_property, send_static};
use super::paths::{self, BaseQuantity};
use super::reader::{self, ReadError, Value};
use super::{RecordingError, Sink};
use crate::report::statistics::FILTER_HZ;
use crate::simulation::{PantographTraces, SimulationParams, Trace};
use crate::study::{role, CaseResult, CaseStatus, Role, StudyRow};
use crate::sweep::{CaseRecord, Manifest, SweepRow};

/// The file name, beside `study.csv`.
pub const FILE_NAME: &str = "study.rrd";
/// Timeline of the per-case series: the pantograph's contact point along the track [mm].
pub const POSITION_MM: &str = "position_mm";
/// Root of the filtered contact forces.
pub const CONTACT_FORCE: &str = "study/contact_force";
/// Root of the differences coupled − reference of the filtered contact force.
pub const DIFFERENCE: &str = "study/contact_force_difference";
/// Root of the base motion of the coupled cases.
pub const BASE: &str = "study/pantograph_base";
/// Root of the bar charts of the ratios coupled / reference.
pub const RATIOS: &str = "study/ratios";
/// Root of a sweep's results against its axes.
pub const SWEEP: &str = "sweep";

/// What the per-case series of a study may take in the file, all together [bytes]: the
/// recording stays within the 25 MB of `--max-file-mb` with the rest (tables, sweep plots).
pub const SERIES_BUDGET_BYTES: f64 = 18.0e6;
/// Bytes a sample of a per-case series takes in the file (its value, its `position_mm` and
/// `step`, compressed, and the chunks' share), measured on the paper's study: 3.41 MB for its
/// 42 series of 2400 samples, 31 bytes a sample (docs/recording.md).
pub const BYTES_PER_SAMPLE: f64 = 32.0;
/// The same for a study of more than [`TABS_PER_CASE_UP_TO`] coupled cases, whose series are
/// grouped ([`StudyRecorder::add_group`]): the value only, the timelines shared by the group;
/// measured on the envelope: 0.66 MB for one speed's 401 series of 200 samples, 8.2 bytes.
pub const GROUPED_BYTES_PER_SAMPLE: f64 = 9.0;
/// The finest spacing of the traces along the track [m]: a 20 Hz-filtered force at 60 m/s has
/// its shortest wavelength at 3 m, drawn here by 30 samples.
pub const MIN_SPACING_M: f64 = 0.1;
/// Up to this many compared rows the bar charts have one entity per case (named in the
/// legend); beyond, one entity per measure with the cases in order.
pub const BARS_PER_CASE_UP_TO: usize = 40;
/// Up to this many coupled cases the blueprint has a tab per case; beyond, one plot of every
/// case's contact force and one of the differences.
pub const TABS_PER_CASE_UP_TO: usize = 24;

/// The series a case's traces give per pantograph: the force, and for a coupled case the
/// difference and W, W′, W″.
fn series_per_pantograph(p: &SimulationParams) -> usize {
    match role(p) {
        Role::Coupled => 5,
        Role::Reference => 1,
        Role::Other => 0,
    }
}

/// Length of the evaluation window [m] (0 without a catenary).
fn window_m(p: &SimulationParams) -> f64 {
    p.catenary
        .as_ref()
        .map_or(0.0, |c| (c.evaluation.1 - c.evaluation.0).max(0.0))
}

/// The spacing of the traces along the track for a study of `cases` [m]: every series of every
/// case sampled at it takes [`SERIES_BUDGET_BYTES`] at [`BYTES_PER_SAMPLE`], or
/// [`MIN_SPACING_M`] when that is finer.
pub fn trace_spacing<'a>(cases: impl IntoIterator<Item = &'a SimulationParams>) -> f64 {
    let mut coupled = 0;
    let metres: f64 = cases
        .into_iter()
        .inspect(|p| coupled += usize::from(role(p) == Role::Coupled))
        .map(|p| {
            (series_per_pantograph(p) * p.train_track.train.pantographs.len()) as f64 * window_m(p)
        })
        .sum();
    let per_sample = if grouped(coupled) {
        GROUPED_BYTES_PER_SAMPLE
    } else {
        BYTES_PER_SAMPLE
    };
    (metres * per_sample / SERIES_BUDGET_BYTES).max(MIN_SPACING_M)
}

/// Whether a study of `coupled` coupled cases records its series in groups
/// ([`StudyRecorder::add_group`]) rather than per case.
pub fn grouped(coupled: usize) -> bool {
    coupled > TABS_PER_CASE_UP_TO
}

/// The key of the group of a case's traces: the cases whose traces have the same steps and
/// positions (the same speed, time step and pantographs) share one entity per series, one
/// series per case.
pub fn group_key(traces: &[PantographTraces]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |v: u64| {
        for b in v.to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    eat(traces.len() as u64);
    for t in traces {
        eat(t.contact_force.len() as u64);
        for (&s, &x) in t.contact_force.step.iter().zip(&t.contact_force.position_m) {
            eat(s);
            eat(x.to_bits());
        }
    }
    h
}

/// One case of a group ([`StudyRecorder::add_group`]).
#[derive(Debug, Clone, Copy)]
pub struct GroupMember<'a> {
    /// Its scenario name (the series name).
    pub name: &'a str,
    /// Whether it is a coupled case (with a difference and base motion).
    pub coupled: bool,
    /// Its traces, one per pantograph.
    pub traces: &'a [PantographTraces],
    /// Its reference's traces.
    pub reference: Option<&'a [PantographTraces]>,
}

/// Every how many steps a case keeps a trace sample for `spacing` [m]: the whole number of
/// steps nearest to it at the train's speed, at least 1.
pub fn trace_every(p: &SimulationParams, spacing: f64) -> u64 {
    let per_step = p.train_track.train.speed.abs() * p.train_track.dt;
    if per_step > 0.0 && spacing.is_finite() {
        (spacing / per_step).round().max(1.0) as u64
    } else {
        1
    }
}

/// One case as the recording describes it.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyCase {
    /// Its scenario name.
    pub name: String,
    /// Coupled, reference or other; `None` when unknown (invalid, missing).
    pub role: Option<Role>,
    /// Its reference's name (coupled cases).
    pub reference: Option<String>,
    /// How it ended (`completed`, `failed`, …; `missing` for a case of a sweep that no results
    /// file holds).
    pub status: String,
    /// Its error, if any.
    pub error: Option<String>,
    /// Whether its traces are recorded (it completed and has a catenary).
    pub recorded: bool,
}

/// A numeric axis of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepAxis {
    /// The dotted scenario key.
    pub key: String,
    /// Whether its values are a geometric series.
    pub log: bool,
}

/// A row of the study's table with its axis values (a sweep's; empty for a study).
#[derive(Debug, Clone, PartialEq)]
pub struct TableRow {
    /// The axis values, in the order of the axes (empty for a reference).
    pub values: Vec<toml::Value>,
    /// The row, compared with its reference.
    pub row: StudyRow,
    /// Its numeric columns by name.
    numbers: BTreeMap<String, f64>,
}

impl TableRow {
    /// The row `row` with the axis values `values`.
    pub fn new(values: Vec<toml::Value>, row: StudyRow) -> Self {
        let numbers = match serde_json::to_value(&row) {
            Ok(serde_json::Value::Object(m)) => m
                .into_iter()
                .filter_map(|(k, v)| Some((k, v.as_f64()?)))
                .collect(),
            _ => BTreeMap::new(),
        };
        Self {
            values,
            row,
            numbers,
        }
    }

    /// The value of a numeric column.
    pub fn number(&self, column: &str) -> Option<f64> {
        self.numbers.get(column).copied()
    }
}

/// Everything of the recording but the traces.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyContent {
    /// The study's name (the recording's name): `study`, or the sweep's name.
    pub name: String,
    /// For a sweep, its axes (every axis, in order); `None` for a study.
    pub sweep_axes: Option<Vec<SweepAxis>>,
    /// The cases, in order.
    pub cases: Vec<StudyCase>,
    /// The table.
    pub rows: Vec<TableRow>,
    /// The spacing of the traces along the track [m] ([`trace_spacing`]).
    pub spacing_m: f64,
    /// The tables as `ctsim study` prints them.
    pub tables: String,
}

impl StudyContent {
    /// Whether the series are recorded in groups ([`grouped`]).
    pub fn grouped(&self) -> bool {
        grouped(
            self.cases
                .iter()
                .filter(|c| c.recorded && c.role == Some(Role::Coupled))
                .count(),
        )
    }
}

/// A sweep axis' timeline: its name and the integer of each value on it. A linear axis is the
/// value times the smallest power of ten (up to 10⁶) that makes every value of the axis a whole
/// number (else 1000), named `<key>` or `<key> ×<power>`; a logarithmic one is
/// `log10(<key>) ×1000`, so its geometric series is evenly spaced as on a logarithmic axis
/// (Rerun 0.36 plots have no logarithmic axis).
pub fn axis_timeline(axis: &SweepAxis, values: &[f64]) -> (String, Vec<i64>) {
    if axis.log {
        let name = format!("log10({}) ×1000", axis.key);
        return (
            name,
            values
                .iter()
                .map(|v| (v.log10() * 1000.0).round() as i64)
                .collect(),
        );
    }
    let exact = |d: i32| {
        let f = 10f64.powi(d);
        values
            .iter()
            .all(|v| ((v * f) - (v * f).round()).abs() <= 1e-9 * (v * f).abs().max(1.0))
    };
    let d = (0..=6).find(|&d| exact(d)).unwrap_or(3);
    let f = 10f64.powi(d);
    let name = if d == 0 {
        axis.key.clone()
    } else {
        format!("{} ×{}", axis.key, f as i64)
    };
    (
        name,
        values.iter().map(|v| (v * f).round() as i64).collect(),
    )
}

fn as_number(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

/// The columns of the table that are numbers and results (not the case's identity, its speed or
/// the position of the uplift's arm), in the order of the table.
pub fn result_columns() -> Vec<&'static str> {
    const NOT_RESULTS: [&str; 12] = [
        "scenario",
        "status",
        "error",
        "role",
        "reference",
        "speed_m_s",
        "suspension",
        "foundation",
        "pantograph",
        "cf_loss_events",
        "zone_loss_events",
        "uplift_arm_x_m",
    ];
    crate::study::COLUMNS
        .iter()
        .copied()
        .filter(|c| !NOT_RESULTS.contains(c))
        .collect()
}

/// The ratio columns of the bar charts.
fn ratio_columns() -> Vec<&'static str> {
    result_columns()
        .into_iter()
        .filter(|c| c.ends_with("_ratio"))
        .collect()
}

/// Up to this many series a sweep's plot shows its legend.
pub const LEGEND_UP_TO: usize = 4;

/// The columns plotted first against each axis of a sweep.
const MAIN_COLUMNS: [&str; 9] = [
    "cf_std_n",
    "cf_std_ratio",
    "cf_min_n",
    "cf_max_n",
    "cf_contact_loss_percent",
    "uplift_mm",
    "max_abs_displacement_mm",
    "max_abs_acceleration_m_s2",
    "acc_window_rms_20hz_m_s2",
];

/// The entity path `root/<part>/<part>…` with each part escaped as Rerun needs.
fn entity(root: &str, parts: &[&str]) -> EntityPath {
    let mut all: Vec<EntityPathPart> = EntityPath::from(root).iter().cloned().collect();
    all.extend(parts.iter().map(|p| EntityPathPart::new(*p)));
    EntityPath::new(all)
}

fn pantograph_part(p: usize) -> String {
    format!("pantograph_{}", p + 1)
}

/// The entity of case `case`'s filtered contact force (pantograph `p`, 0-based).
pub fn contact_force_entity(case: &str, p: usize) -> EntityPath {
    entity(CONTACT_FORCE, &[case, &pantograph_part(p)])
}

/// The entity of the difference coupled − reference of case `case` (pantograph `p`).
pub fn difference_entity(case: &str, p: usize) -> EntityPath {
    entity(DIFFERENCE, &[case, &pantograph_part(p)])
}

/// The entity of a base-motion quantity of case `case` (pantograph `p`).
pub fn base_entity(q: BaseQuantity, case: &str, p: usize) -> EntityPath {
    entity(BASE, &[q.name(), case, &pantograph_part(p)])
}

/// The entity of a sweep's `column` against the axis `key`.
pub fn sweep_entity(key: &str, column: &str) -> EntityPath {
    entity(SWEEP, &[key, column])
}

/// The series name of case `case`'s pantograph `p` of `n`: the case name (and the pantograph
/// when there are several).
fn series_name(case: &str, p: usize, n: usize) -> String {
    if n > 1 {
        format!("{case} p{}", p + 1)
    } else {
        case.to_owned()
    }
}

/// A distinct colour for series `i` of `n` (hues around the circle, alternately lighter).
fn colour(i: usize, n: usize) -> [u8; 3] {
    let h = i as f64 / n.max(1) as f64 * 6.0;
    let (s, v) = (0.75, if i.is_multiple_of(2) { 0.95 } else { 0.75 });
    let c = v * s;
    let x = c * (1.0 - (h % 2.0 - 1.0).abs());
    let (r, g, b) = match h as usize {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = v - c;
    let byte = |u: f64| ((u + m) * 255.0).round() as u8;
    [byte(r), byte(g), byte(b)]
}

/// The difference `coupled − reference` at the coupled trace's positions within the reference
/// trace: the reference's value at the same position (the same step of a run at the same speed
/// and time step), else linearly interpolated between its neighbours.
pub fn difference(coupled: &Trace, reference: &Trace) -> Trace {
    let mut out = Trace::default();
    let (rx, ry) = (&reference.position_m, &reference.values);
    if rx.is_empty() {
        return out;
    }
    let mut j = 0;
    for ((&step, &x), &y) in coupled
        .step
        .iter()
        .zip(&coupled.position_m)
        .zip(&coupled.values)
    {
        while j + 1 < rx.len() && rx[j + 1] <= x {
            j += 1;
        }
        let r = if rx[j] == x {
            ry[j]
        } else if rx[j] < x && j + 1 < rx.len() {
            let u = (x - rx[j]) / (rx[j + 1] - rx[j]);
            ry[j] + u * (ry[j + 1] - ry[j])
        } else {
            continue;
        };
        out.step.push(step);
        out.position_m.push(x);
        out.values.push(y - r);
    }
    out
}

/// Writes a study's comparison recording: [`Self::create`] with the content, then the traces
/// of each recorded case ([`Self::add_case`]), then [`Self::finish`].
pub struct StudyRecorder {
    rec: RecordingStream,
}

impl StudyRecorder {
    /// Creates `path` with the blueprint, the properties, the summary document, the bar charts
    /// of the ratios and a sweep's results against its axes.
    pub fn create(path: &Path, content: &StudyContent) -> Result<Self, RecordingError> {
        let rec = super::open_stream_with_blueprint(
            &Sink::Save(path.to_path_buf()),
            &content.name,
            None,
        )?;
        let (root, timeline) = layout(content);
        let (messages, activation) = layout_messages(
            &root,
            &timeline,
            &format!("study {} {timeline}", content.name),
        )?;
        rec.send_blueprint(messages, activation);
        let not_recorded: Vec<String> = content
            .cases
            .iter()
            .filter(|c| !c.recorded)
            .map(|c| format!("{} ({})", c.name, c.status))
            .collect();
        let recorded = content.cases.len() - not_recorded.len();
        send_property(
            &rec,
            paths::PROPERTY_STUDY,
            &AnyValues::default()
                .with_component::<Text>(
                    "kind",
                    [if content.sweep_axes.is_some() {
                        "sweep"
                    } else {
                        "study"
                    }],
                )
                .with_component::<Text>("name", [content.name.as_str()])
                .with_component::<Scalar>("cases", [content.cases.len() as f64])
                .with_component::<Scalar>("recorded_cases", [recorded as f64])
                .with_component::<Text>("not_recorded", not_recorded)
                .with_component::<Scalar>("spacing_m", [content.spacing_m])
                .with_component::<Scalar>("filter_hz", [FILTER_HZ])
                .with_component::<Text>("position_timeline", [POSITION_MM]),
        )?;
        send_property(
            &rec,
            paths::PROPERTY_CTSIM,
            &AnyValues::default()
                .with_component::<Text>("version", [crate::build_info::VERSION])
                .with_component::<Text>("build", [crate::build_info::BUILD]),
        )?;
        send_static(
            &rec,
            paths::SUMMARY,
            &TextDocument::from_markdown(summary_markdown(content)),
        )?;
        send_ratios(&rec, content)?;
        if let Some(axes) = &content.sweep_axes {
            send_sweep(&rec, axes, &content.rows)?;
        }
        Ok(Self { rec })
    }

    /// Adds the traces of case `case` (`traces`, one per pantograph) and, for a coupled case,
    /// its difference against its reference's traces `reference` and its base motion.
    pub fn add_case(
        &self,
        case: &str,
        coupled: bool,
        traces: &[PantographTraces],
        reference: Option<&[PantographTraces]>,
    ) -> Result<(), RecordingError> {
        let n = traces.len();
        for (p, t) in traces.iter().enumerate() {
            let name = series_name(case, p, n);
            self.series(contact_force_entity(case, p), &name, &t.contact_force)?;
            if !coupled {
                continue;
            }
            if let Some(r) = reference.and_then(|r| r.get(p)) {
                let d = difference(&t.contact_force, &r.contact_force);
                self.series(difference_entity(case, p), &name, &d)?;
            }
            for (q, trace) in BaseQuantity::ALL.into_iter().zip(&t.base) {
                self.series(base_entity(q, case, p), &name, trace)?;
            }
        }
        Ok(())
    }

    /// Adds the traces of the cases `members` of one group (the same [`group_key`]) labelled
    /// `label`: per series one entity under the group's label with one series per case (its
    /// name), their samples on the union of their steps (NaN where a case has none).
    pub fn add_group(&self, label: &str, members: &[GroupMember]) -> Result<(), RecordingError> {
        let pantographs = members.iter().map(|m| m.traces.len()).max().unwrap_or(0);
        for p in 0..pantographs {
            let mut force = Vec::new();
            let mut diff = Vec::new();
            let mut base: [Vec<(&str, Trace)>; 3] = Default::default();
            for m in members {
                let Some(t) = m.traces.get(p) else { continue };
                force.push((m.name, t.contact_force.clone()));
                if !m.coupled {
                    continue;
                }
                if let Some(r) = m.reference.and_then(|r| r.get(p)) {
                    diff.push((m.name, difference(&t.contact_force, &r.contact_force)));
                }
                for (b, trace) in base.iter_mut().zip(&t.base) {
                    b.push((m.name, trace.clone()));
                }
            }
            let part = pantograph_part(p);
            self.group_series(entity(CONTACT_FORCE, &[label, &part]), &force)?;
            self.group_series(entity(DIFFERENCE, &[label, &part]), &diff)?;
            for (q, b) in BaseQuantity::ALL.into_iter().zip(&base) {
                self.group_series(entity(BASE, &[q.name(), label, &part]), b)?;
            }
        }
        Ok(())
    }

    fn group_series(
        &self,
        path: EntityPath,
        series: &[(&str, Trace)],
    ) -> Result<(), RecordingError> {
        let mut steps = BTreeMap::<u64, f64>::new();
        for (_, t) in series {
            for (&s, &x) in t.step.iter().zip(&t.position_m) {
                steps.entry(s).or_insert(x);
            }
        }
        if steps.is_empty() {
            return Ok(());
        }
        let n = series.len();
        send_static(
            &self.rec,
            path.clone(),
            &SeriesLines::new()
                .with_names(series.iter().map(|s| s.0))
                .with_colors((0..n).map(|k| colour(k, n))),
        )?;
        let values: Vec<f64> = steps
            .keys()
            .flat_map(|step| {
                series
                    .iter()
                    .map(move |(_, t)| t.step.binary_search(step).map_or(f64::NAN, |i| t.values[i]))
            })
            .collect();
        let mm = TimeColumn::new_sequence(
            POSITION_MM,
            steps.values().map(|&x| super::series::position_mm(x)),
        );
        let step = TimeColumn::new_sequence(paths::STEP, steps.keys().map(|&s| s as i64));
        self.rec.send_columns(
            path,
            [mm, step],
            Scalars::new(values).columns(vec![n; steps.len()])?,
        )?;
        Ok(())
    }

    fn series(&self, path: EntityPath, name: &str, t: &Trace) -> Result<(), RecordingError> {
        if t.is_empty() {
            return Ok(());
        }
        send_static(
            &self.rec,
            path.clone(),
            &SeriesLines::new().with_names([name]),
        )?;
        let mm = TimeColumn::new_sequence(
            POSITION_MM,
            t.position_m.iter().map(|&x| super::series::position_mm(x)),
        );
        let step = TimeColumn::new_sequence(paths::STEP, t.step.iter().map(|&s| s as i64));
        self.rec.send_columns(
            path,
            [mm, step],
            Scalars::new(t.values.iter().copied()).columns_of_unit_batches()?,
        )?;
        Ok(())
    }

    /// Closes the recording (its footer is written).
    pub fn finish(self) -> Result<(), RecordingError> {
        self.rec.flush_blocking().map_err(RecordingError::Flush)?;
        drop(self.rec);
        Ok(())
    }
}

/// The bar charts of the ratios: per ratio column with a value, the compared rows in order.
fn send_ratios(rec: &RecordingStream, content: &StudyContent) -> Result<(), RecordingError> {
    let compared: Vec<(usize, &TableRow)> = content
        .rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.row.reference.is_some())
        .collect();
    let multi = content
        .rows
        .iter()
        .any(|r| r.row.pantograph.unwrap_or(1) > 1);
    for column in ratio_columns() {
        let bars: Vec<(f64, &StudyRow)> = compared
            .iter()
            .filter_map(|(_, r)| Some((r.number(column)?, &r.row)))
            .collect();
        if bars.is_empty() {
            continue;
        }
        if bars.len() <= BARS_PER_CASE_UP_TO {
            for (i, (v, r)) in bars.iter().enumerate() {
                let name = match (multi, r.pantograph) {
                    (true, Some(p)) => format!("{} p{p}", r.scenario),
                    _ => r.scenario.clone(),
                };
                send_static(
                    rec,
                    entity(RATIOS, &[column, &name]),
                    &BarChart::new(vec![*v])
                        .with_abscissa(vec![(i + 1) as f64])
                        .with_color(colour(i, bars.len())),
                )?;
            }
        } else {
            let values: Vec<f64> = bars.iter().map(|b| b.0).collect();
            let abscissa: Vec<f64> = (1..=values.len()).map(|i| i as f64).collect();
            send_static(
                rec,
                entity(RATIOS, &[column]),
                &BarChart::new(values).with_abscissa(abscissa),
            )?;
        }
    }
    Ok(())
}

/// One plot of a sweep: the rows that have a value of `axis`, their timeline and series.
struct SweepPlot {
    timeline: String,
    /// The distinct times, in order, and per time the row of each series.
    rows: BTreeMap<i64, Vec<Option<usize>>>,
    series: Vec<String>,
}

/// The plots against axis `a` of `axes` (`None` when the axis is not numeric).
fn sweep_plot(axes: &[SweepAxis], a: usize, rows: &[TableRow]) -> Option<SweepPlot> {
    let with: Vec<(usize, f64)> = rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.row.pantograph.is_some())
        .filter_map(|(i, r)| Some((i, as_number(r.values.get(a)?)?)))
        .collect();
    let numeric = rows
        .iter()
        .filter_map(|r| r.values.get(a))
        .all(|v| as_number(v).is_some());
    if with.is_empty() || !numeric || (axes[a].log && with.iter().any(|w| w.1 <= 0.0)) {
        return None;
    }
    let values: Vec<f64> = with.iter().map(|w| w.1).collect();
    let (timeline, times) = axis_timeline(&axes[a], &values);
    let multi = rows.iter().any(|r| r.row.pantograph.unwrap_or(1) > 1);
    let mut series: Vec<String> = Vec::new();
    let mut plot = BTreeMap::<i64, Vec<Option<usize>>>::new();
    for ((i, _), t) in with.iter().zip(times) {
        let r = &rows[*i];
        let mut parts: Vec<String> = axes
            .iter()
            .zip(&r.values)
            .enumerate()
            .filter(|(j, _)| *j != a)
            .map(|(_, (axis, v))| {
                let short = axis.key.rsplit('.').next().unwrap_or(&axis.key);
                let v = match v {
                    toml::Value::String(s) => s.clone(),
                    toml::Value::Float(x) => super::text::format_number(*x),
                    other => other.to_string(),
                };
                format!("{short}={v}")
            })
            .collect();
        if multi {
            parts.push(format!("p{}", r.row.pantograph.unwrap_or(1)));
        }
        let label = if parts.is_empty() {
            axes[a].key.clone()
        } else {
            parts.join(" · ")
        };
        let k = match series.iter().position(|s| *s == label) {
            Some(k) => k,
            None => {
                series.push(label);
                series.len() - 1
            }
        };
        let row = plot.entry(t).or_default();
        if row.len() <= k {
            row.resize(k + 1, None);
        }
        row[k] = Some(*i);
    }
    Some(SweepPlot {
        timeline,
        rows: plot,
        series,
    })
}

/// Every numeric result against each numeric axis.
fn send_sweep(
    rec: &RecordingStream,
    axes: &[SweepAxis],
    rows: &[TableRow],
) -> Result<(), RecordingError> {
    for a in 0..axes.len() {
        let Some(plot) = sweep_plot(axes, a, rows) else {
            continue;
        };
        let n = plot.series.len();
        for column in result_columns() {
            let values: Vec<Vec<f64>> = plot
                .rows
                .values()
                .map(|row| {
                    (0..n)
                        .map(|k| {
                            row.get(k)
                                .copied()
                                .flatten()
                                .and_then(|i| rows[i].number(column))
                                .unwrap_or(f64::NAN)
                        })
                        .collect()
                })
                .collect();
            if values.iter().flatten().all(|v| v.is_nan()) {
                continue;
            }
            let path = sweep_entity(&axes[a].key, column);
            send_static(
                rec,
                path.clone(),
                &SeriesLines::new()
                    .with_names(plot.series.iter().map(String::as_str))
                    .with_colors((0..n).map(|k| colour(k, n))),
            )?;
            let timeline = rerun::TimelineName::try_new(&plot.timeline)
                .map_err(|e| RecordingError::Timeline(format!("`{}`: {e}", plot.timeline)))?;
            let times = TimeColumn::new_sequence(timeline, plot.rows.keys().copied());
            let lengths: Vec<usize> = values.iter().map(Vec::len).collect();
            rec.send_columns(
                path,
                [times],
                Scalars::new(values.into_iter().flatten()).columns(lengths)?,
            )?;
        }
    }
    Ok(())
}

/// The summary document: what the recording holds, the cases not recorded, the tables.
fn summary_markdown(content: &StudyContent) -> String {
    use std::fmt::Write as _;
    let mut o = String::new();
    let kind = if content.sweep_axes.is_some() {
        "Sweep"
    } else {
        "Study"
    };
    let recorded = content.cases.iter().filter(|c| c.recorded).count();
    let _ = writeln!(
        o,
        "# {kind} `{}`\n\n{} cases, {recorded} recorded. Per case the contact force low-pass \
         filtered at {} Hz (as the statistics read it) and the base motion W, W′, W″ over the \
         evaluation window, every {} m along the track (timeline `{POSITION_MM}`: the contact \
         point in mm); the ratios coupled / reference as bar charts (bars in the order of the \
         table).",
        content.name,
        content.cases.len(),
        FILTER_HZ,
        super::text::format_number(content.spacing_m)
    );
    if let Some(axes) = &content.sweep_axes {
        let names: Vec<String> = (0..axes.len())
            .filter_map(|a| sweep_plot(axes, a, &content.rows).map(|p| format!("`{}`", p.timeline)))
            .collect();
        if !names.is_empty() {
            let _ = writeln!(
                o,
                "\nThe results against each numeric axis are on the timelines {} (select one in \
                 the time panel; a logarithmic axis is plotted against its log10, Rerun's plots \
                 have no logarithmic axis).",
                names.join(", ")
            );
        }
    }
    let missing: Vec<&StudyCase> = content.cases.iter().filter(|c| !c.recorded).collect();
    if !missing.is_empty() {
        let _ = writeln!(o, "\n## Not recorded\n");
        for c in missing {
            let status = if c.status == "completed" {
                "completed, no contact force to trace (no catenary)"
            } else {
                c.status.as_str()
            };
            let _ = writeln!(
                o,
                "- `{}`: {}{}",
                c.name,
                status,
                c.error
                    .as_deref()
                    .map_or_else(String::new, |e| format!(" ({})", e.replace('\n', " ")))
            );
        }
    }
    let _ = writeln!(o, "\n## Tables\n");
    o.push_str(&super::text::fenced(&content.tables, "text"));
    o
}

/// The blueprint: for a sweep, tabs of its results against each axis first (the time panel on
/// the first axis' timeline); then the cases' comparison (a tab per coupled case: its force and
/// its reference's over their difference), the base motion of all cases, the ratios and the
/// summary.
fn layout(content: &StudyContent) -> (LayoutNode, String) {
    use ContainerKind::{Grid, Horizontal, Tabs, Vertical};
    let coupled: Vec<&StudyCase> = content
        .cases
        .iter()
        .filter(|c| c.recorded && c.role == Some(Role::Coupled))
        .collect();
    let pantographs = content
        .rows
        .iter()
        .filter_map(|r| r.row.pantograph)
        .max()
        .unwrap_or(1);
    let forces = |case: &str| -> Vec<String> {
        (0..pantographs)
            .map(|p| contact_force_entity(case, p).to_string())
            .collect()
    };
    let many = coupled.len() > 12;
    let mut case_tabs = Vec::new();
    if coupled.len() <= TABS_PER_CASE_UP_TO {
        for c in &coupled {
            let mut contents = forces(&c.name);
            if let Some(r) = &c.reference {
                contents.extend(forces(r));
            }
            let diff: Vec<String> = (0..pantographs)
                .map(|p| difference_entity(&c.name, p).to_string())
                .collect();
            case_tabs.push(
                LayoutNode::container(
                    format!("case: {}", c.name),
                    Vertical,
                    vec![
                        LayoutNode::view(
                            "TimeSeries",
                            format!(
                                "{}: filtered contact force [N], and its reference's",
                                c.name
                            ),
                            "/",
                            contents,
                        ),
                        LayoutNode::view(
                            "TimeSeries",
                            format!("{}: coupled − reference [N]", c.name),
                            "/",
                            diff,
                        ),
                    ],
                )
                .with_title(c.name.clone()),
            );
        }
    } else if !coupled.is_empty() {
        case_tabs.push(LayoutNode::container(
            "cases",
            Vertical,
            vec![
                LayoutNode::view(
                    "TimeSeries",
                    "filtered contact force of every case [N]",
                    CONTACT_FORCE,
                    [format!("{CONTACT_FORCE}/**")],
                )
                .without_legend(),
                LayoutNode::view(
                    "TimeSeries",
                    "coupled − reference of every coupled case [N]",
                    DIFFERENCE,
                    [format!("{DIFFERENCE}/**")],
                )
                .without_legend(),
            ],
        ));
    }
    let base: Vec<LayoutNode> = BaseQuantity::ALL
        .into_iter()
        .map(|q| {
            let title = match q {
                BaseQuantity::Displacement => "base W [mm]",
                BaseQuantity::Velocity => "base W′ [m/s]",
                BaseQuantity::Acceleration => "base W″ [m/s²]",
            };
            let origin = format!("{BASE}/{}", q.name());
            let v = LayoutNode::view("TimeSeries", title, &origin, [format!("{origin}/**")]);
            if many {
                v.without_legend()
            } else {
                v
            }
        })
        .collect();
    let ratio_views: Vec<LayoutNode> = ratio_columns()
        .into_iter()
        .filter(|c| {
            content
                .rows
                .iter()
                .any(|r| r.row.reference.is_some() && r.number(c).is_some())
        })
        .map(|c| {
            let origin = entity(RATIOS, &[c]).to_string();
            LayoutNode::view("BarChart", c.to_owned(), &origin, [format!("{origin}/**")])
        })
        .collect();
    let summary = LayoutNode::view(
        "TextDocument",
        "summary",
        "/",
        [format!("/{}", paths::SUMMARY)],
    );
    let mut right = base;
    if !ratio_views.is_empty() {
        right.push(LayoutNode::container(
            "ratios coupled / reference",
            Grid,
            ratio_views,
        ));
    }
    right.push(summary);
    let comparison = if case_tabs.is_empty() {
        LayoutNode::container("right", Tabs, right)
    } else {
        LayoutNode::container(
            "comparison",
            Horizontal,
            vec![
                LayoutNode::container("case tabs", Tabs, case_tabs),
                LayoutNode::container("right", Tabs, right),
            ],
        )
        .with_shares(vec![1.2, 1.0])
    };
    let Some(axes) = &content.sweep_axes else {
        return (comparison, POSITION_MM.to_owned());
    };
    let mut tabs = Vec::new();
    let mut first_timeline = None;
    for a in 0..axes.len() {
        let Some(plot) = sweep_plot(axes, a, &content.rows) else {
            continue;
        };
        first_timeline.get_or_insert_with(|| plot.timeline.clone());
        let present: Vec<&str> = result_columns()
            .into_iter()
            .filter(|c| {
                plot.rows
                    .values()
                    .flatten()
                    .flatten()
                    .any(|&i| content.rows[i].number(c).is_some())
            })
            .collect();
        let view = |c: &str| {
            let path = sweep_entity(&axes[a].key, c).to_string();
            let v = LayoutNode::view(
                "TimeSeries",
                format!("{c} against {}", plot.timeline),
                &path,
                [path.clone()],
            );
            // A legend of more than a few series covers the plot (the names show on hover).
            if plot.series.len() > LEGEND_UP_TO {
                v.without_legend()
            } else {
                v
            }
        };
        let main: Vec<LayoutNode> = MAIN_COLUMNS
            .iter()
            .filter(|c| present.contains(c))
            .map(|c| view(c))
            .collect();
        tabs.push(LayoutNode::container(
            format!("against {}", axes[a].key),
            Grid,
            main,
        ));
        tabs.push(LayoutNode::container(
            format!("every result against {}", axes[a].key),
            Grid,
            present.iter().map(|c| view(c)).collect(),
        ));
    }
    tabs.push(comparison);
    (
        LayoutNode::container("sweep", Tabs, tabs),
        first_timeline.unwrap_or_else(|| POSITION_MM.to_owned()),
    )
}

/// Writes the comparison recording of a study (`ctsim study`) to `path`: `results` in order,
/// their table `rows` (compared with their references) and its printed form `tables`, the traces
/// taken every `spacing_m`. The completed cases with traces are recorded; the others are named.
pub fn write_study(
    path: &Path,
    results: &[CaseResult],
    rows: &[StudyRow],
    tables: String,
    spacing_m: f64,
) -> Result<(), RecordingError> {
    let params: Vec<Option<&SimulationParams>> =
        results.iter().map(|r| r.params.as_ref()).collect();
    let pairs = crate::study::pair_references(&params);
    let recorded = |r: &CaseResult| r.status == CaseStatus::Completed && !r.traces.is_empty();
    let content = StudyContent {
        name: "study".to_owned(),
        sweep_axes: None,
        cases: results
            .iter()
            .zip(&pairs)
            .map(|(r, pair)| StudyCase {
                name: r.name.clone(),
                role: r.params.as_ref().map(role),
                reference: pair.map(|j| results[j].name.clone()),
                status: r.status.as_str().to_owned(),
                error: r.error.clone(),
                recorded: recorded(r),
            })
            .collect(),
        rows: rows
            .iter()
            .map(|r| TableRow::new(Vec::new(), r.clone()))
            .collect(),
        spacing_m,
        tables,
    };
    let w = StudyRecorder::create(path, &content)?;
    let members: Vec<(usize, GroupMember)> = results
        .iter()
        .zip(&pairs)
        .enumerate()
        .filter(|(_, (r, _))| recorded(r))
        .map(|(i, (r, pair))| {
            (
                i,
                GroupMember {
                    name: &r.name,
                    coupled: r.params.as_ref().map(role) == Some(Role::Coupled),
                    traces: &r.traces,
                    reference: pair
                        .map(|j| &results[j])
                        .filter(|r| recorded(r))
                        .map(|r| r.traces.as_slice()),
                },
            )
        })
        .collect();
    if content.grouped() {
        let mut groups: BTreeMap<u64, Vec<GroupMember>> = BTreeMap::new();
        for (_, m) in &members {
            groups.entry(group_key(m.traces)).or_default().push(*m);
        }
        let speeds: Vec<(u64, f64)> = groups
            .iter()
            .map(|(k, m)| (*k, speed_of(&content, m[0].name)))
            .collect();
        for (k, label) in group_labels(&speeds) {
            w.add_group(&label, &groups[&k])?;
        }
    } else {
        for (_, m) in &members {
            w.add_case(m.name, m.coupled, m.traces, m.reference)?;
        }
    }
    w.finish()
}

/// The speed of case `name` in the table [m/s] (NaN when it has none).
fn speed_of(content: &StudyContent, name: &str) -> f64 {
    content
        .rows
        .iter()
        .find(|r| r.row.scenario == name)
        .and_then(|r| r.row.speed_m_s)
        .unwrap_or(f64::NAN)
}

/// The label of each group `(key, speed)` in the order of the keys: `v<speed>_m_s`, with
/// `_<k>` after the second and later groups of the same speed.
fn group_labels(groups: &[(u64, f64)]) -> Vec<(u64, String)> {
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    let mut sorted = groups.to_vec();
    sorted.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    sorted
        .into_iter()
        .map(|(k, v)| {
            let base = format!("v{}_m_s", super::text::format_number(v));
            let n = seen.entry(base.clone()).or_insert(0);
            *n += 1;
            let label = if *n == 1 { base } else { format!("{base}_{n}") };
            (k, label)
        })
        .collect()
}

/// Why [`write_sweep`] failed.
#[derive(Debug, thiserror::Error)]
pub enum SweepRecordingError {
    /// A traces file cannot be read.
    #[error("cannot read the traces file {}: {source}", path.display())]
    Traces {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The recording cannot be written.
    #[error(transparent)]
    Recording(#[from] RecordingError),
}

/// Writes the comparison recording of a sweep to `path`: the table `rows` of the cases
/// `records` of `manifest`, printed as `tables`, and the traces of the files `traces` (each a
/// shard's [`write_traces`]; a case in several is taken from the first). The files are read
/// twice, case by case: once for the references' traces (the only ones held, for the
/// differences; a sweep has one per speed) and the list of the recorded cases, once to write
/// each case. A case that completed without traces in any file is named as not recorded.
pub fn write_sweep(
    path: &Path,
    manifest: &Manifest,
    records: &BTreeMap<usize, CaseRecord>,
    rows: &[SweepRow],
    tables: String,
    spacing_m: f64,
    traces: &[PathBuf],
) -> Result<(), SweepRecordingError> {
    let read_err = |path: &Path| {
        let path = path.to_path_buf();
        move |source| SweepRecordingError::Traces { path, source }
    };
    let references: std::collections::BTreeSet<usize> =
        manifest.cases.iter().filter_map(|c| c.reference).collect();
    let completed = |i: usize| {
        records
            .get(&i)
            .is_some_and(|r| r.status == CaseStatus::Completed)
    };
    let mut traced = std::collections::BTreeSet::new();
    let mut reference_traces: BTreeMap<usize, Vec<PantographTraces>> = BTreeMap::new();
    let mut group_of: BTreeMap<usize, u64> = BTreeMap::new();
    let mut group_first: BTreeMap<u64, usize> = BTreeMap::new();
    for f in traces {
        let mut r = TracesReader::open(f).map_err(read_err(f))?;
        while let Some((i, _, t)) = r.next_case().map_err(read_err(f))? {
            if t.is_empty() || !completed(i) {
                continue;
            }
            if !traced.insert(i) {
                continue;
            }
            let key = group_key(&t);
            group_of.insert(i, key);
            group_first.entry(key).or_insert(i);
            if references.contains(&i) {
                reference_traces.entry(i).or_insert(t);
            }
        }
    }
    let name_of = |i: usize| {
        manifest
            .cases
            .get(i.wrapping_sub(1))
            .map(|c| c.name.clone())
    };
    let content = StudyContent {
        name: manifest.name.clone(),
        sweep_axes: Some(
            manifest
                .axes
                .iter()
                .map(|k| SweepAxis {
                    key: k.clone(),
                    log: manifest.log_axes.contains(k),
                })
                .collect(),
        ),
        cases: manifest
            .cases
            .iter()
            .map(|c| {
                let record = records.get(&c.index);
                let row = record.and_then(|r| r.row.first());
                StudyCase {
                    name: c.name.clone(),
                    role: row.and_then(|r| r.role),
                    reference: c.reference.and_then(name_of),
                    status: record
                        .map_or_else(|| "missing".to_owned(), |r| r.status.as_str().to_owned()),
                    error: row.and_then(|r| r.error.clone()),
                    recorded: traced.contains(&c.index),
                }
            })
            .collect(),
        rows: rows
            .iter()
            .map(|r| TableRow::new(r.values.clone(), r.row.clone()))
            .collect(),
        spacing_m,
        tables,
    };
    let w = StudyRecorder::create(path, &content)?;
    let coupled = |i: usize| content.cases[i - 1].role == Some(Role::Coupled);
    let reference_of = |i: usize| {
        manifest.cases[i - 1]
            .reference
            .and_then(|j| reference_traces.get(&j))
            .map(Vec::as_slice)
    };
    if content.grouped() {
        // One pass over the files per group, holding that group's traces only.
        let mut labels = Vec::new();
        for (k, first) in &group_first {
            labels.push((*k, speed_of(&content, &manifest.cases[first - 1].name)));
        }
        for (key, label) in group_labels(&labels) {
            let mut members: BTreeMap<usize, (String, Vec<PantographTraces>)> = BTreeMap::new();
            for f in traces {
                let mut r = TracesReader::open(f).map_err(read_err(f))?;
                while let Some((i, name, t)) = r.next_case().map_err(read_err(f))? {
                    if traced.contains(&i) && group_of.get(&i) == Some(&key) {
                        members.entry(i).or_insert((name, t));
                    }
                }
            }
            let list: Vec<GroupMember> = members
                .iter()
                .map(|(&i, (name, t))| GroupMember {
                    name,
                    coupled: coupled(i),
                    traces: t,
                    reference: reference_of(i),
                })
                .collect();
            w.add_group(&label, &list)?;
        }
    } else {
        let mut written = std::collections::BTreeSet::new();
        for f in traces {
            let mut r = TracesReader::open(f).map_err(read_err(f))?;
            while let Some((i, name, t)) = r.next_case().map_err(read_err(f))? {
                if !traced.contains(&i) || !written.insert(i) {
                    continue;
                }
                w.add_case(&name, coupled(i), &t, reference_of(i))?;
            }
        }
    }
    w.finish()?;
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// The traces of a shard

/// The file name of a shard's traces: `traces-<label>.bin`.
pub fn traces_file_name(label: &str) -> String {
    format!("traces-{label}.bin")
}

const TRACES_MAGIC: &[u8; 16] = b"ctsim traces v1\n";

/// Writes the traces of `cases` (`(case index, name, traces)`) to `path`: a header, then per
/// case its index, name and per pantograph its four traces (force, W, W′, W″), every number in
/// its little-endian bytes (so the merge reads back the same bits).
pub fn write_traces<'a>(
    path: &Path,
    cases: impl IntoIterator<Item = (usize, &'a str, &'a [PantographTraces])>,
) -> std::io::Result<()> {
    let mut w = BufWriter::new(std::fs::File::create(path)?);
    w.write_all(TRACES_MAGIC)?;
    let u64s = |w: &mut BufWriter<std::fs::File>, v: u64| w.write_all(&v.to_le_bytes());
    for (index, name, traces) in cases {
        u64s(&mut w, index as u64)?;
        u64s(&mut w, name.len() as u64)?;
        w.write_all(name.as_bytes())?;
        u64s(&mut w, traces.len() as u64)?;
        for t in traces {
            for trace in std::iter::once(&t.contact_force).chain(&t.base) {
                u64s(&mut w, trace.len() as u64)?;
                for &s in &trace.step {
                    u64s(&mut w, s)?;
                }
                for &x in trace.position_m.iter().chain(&trace.values) {
                    w.write_all(&x.to_le_bytes())?;
                }
            }
        }
    }
    w.flush()
}

/// Reads a traces file case by case: `(case index, name, traces)`.
pub struct TracesReader {
    path: PathBuf,
    r: BufReader<std::fs::File>,
}

impl TracesReader {
    /// Opens `path` and checks its header.
    pub fn open(path: &Path) -> std::io::Result<Self> {
        let mut r = BufReader::new(std::fs::File::open(path)?);
        let mut magic = [0u8; 16];
        r.read_exact(&mut magic)?;
        if &magic != TRACES_MAGIC {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("{} is not a ctsim traces file", path.display()),
            ));
        }
        Ok(Self {
            path: path.to_path_buf(),
            r,
        })
    }

    fn u64(&mut self) -> std::io::Result<u64> {
        let mut b = [0u8; 8];
        self.r.read_exact(&mut b)?;
        Ok(u64::from_le_bytes(b))
    }

    fn f64s(&mut self, n: usize) -> std::io::Result<Vec<f64>> {
        (0..n).map(|_| self.u64().map(f64::from_bits)).collect()
    }

    /// The next case, `None` at the end of the file.
    pub fn next_case(&mut self) -> std::io::Result<Option<(usize, String, Vec<PantographTraces>)>> {
        let mut b = [0u8; 8];
        match self.r.read_exact(&mut b) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => return Ok(None),
            Err(e) => return Err(e),
        }
        let index = u64::from_le_bytes(b) as usize;
        let file = self.path.display().to_string();
        let bad = |what: &str| {
            std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("{file}: {what} (the file is damaged)"),
            )
        };
        let len = self.u64()? as usize;
        if len > 4096 {
            return Err(bad("a case name longer than 4096 bytes"));
        }
        let mut name = vec![0u8; len];
        self.r.read_exact(&mut name)?;
        let name = String::from_utf8(name).map_err(|_| bad("a case name not in UTF-8"))?;
        let pantographs = self.u64()? as usize;
        if pantographs > 64 {
            return Err(bad("more than 64 pantographs"));
        }
        let mut out = Vec::with_capacity(pantographs);
        for _ in 0..pantographs {
            let mut four: Vec<Trace> = Vec::with_capacity(4);
            for _ in 0..4 {
                let n = self.u64()? as usize;
                if n > 1 << 32 {
                    return Err(bad("a trace of more than 2³² samples"));
                }
                let step = (0..n).map(|_| self.u64()).collect::<std::io::Result<_>>()?;
                let position_m = self.f64s(n)?;
                let values = self.f64s(n)?;
                four.push(Trace {
                    step,
                    position_m,
                    values,
                });
            }
            let mut it = four.into_iter();
            let force = it.next().unwrap_or_default();
            let base = [
                it.next().unwrap_or_default(),
                it.next().unwrap_or_default(),
                it.next().unwrap_or_default(),
            ];
            out.push(PantographTraces {
                contact_force: force,
                base,
            });
        }
        Ok(Some((index, name, out)))
    }
}

// ---------------------------------------------------------------------------------------------
// Reading back

/// A series of a study recording: per row its time on each of its timelines and its values.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StudySeries {
    /// Each timeline of the series and the time of each row on it.
    pub timelines: BTreeMap<String, Vec<i64>>,
    /// The values of each row (one per series of the entity).
    pub values: Vec<Vec<f64>>,
}

/// A study's comparison recording read back.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyFile {
    /// The file.
    pub path: PathBuf,
    /// The Rerun version that wrote it.
    pub rerun_version: String,
    /// The properties (`study`, `ctsim`), each key to its value.
    pub properties: BTreeMap<String, BTreeMap<String, Value>>,
    /// The summary document.
    pub summary_document: Option<String>,
    /// Every entity but the properties, with its rows (static and temporal).
    pub entities: BTreeMap<String, super::reader::EntityRows>,
    /// Every series (`Scalars`), by entity path.
    pub series: BTreeMap<String, StudySeries>,
}

impl StudyFile {
    /// A property of `study`.
    pub fn study_property(&self, key: &str) -> Option<&Value> {
        self.properties.get(paths::PROPERTY_STUDY)?.get(key)
    }
}

/// Reads the study recording at `path` (an error for a recording that is not a study's).
pub fn read(path: &Path) -> Result<StudyFile, ReadError> {
    let (rerun_version, chunks) = reader::decode(path)?;
    if !reader::is_study(&chunks) {
        return Err(ReadError::NotCtsim {
            path: path.to_path_buf(),
            what: "no `study` property: not a study's comparison recording".to_owned(),
        });
    }
    let mut file = StudyFile {
        path: path.to_path_buf(),
        rerun_version,
        properties: BTreeMap::new(),
        summary_document: None,
        entities: BTreeMap::new(),
        series: BTreeMap::new(),
    };
    let scalars = ComponentIdentifier::from("Scalars:scalars");
    let text = ComponentIdentifier::from("TextDocument:text");
    for chunk in &chunks {
        let name = chunk.entity_path().to_string();
        let name = name.trim_start_matches('/').to_owned();
        if let Some(property) = name.strip_prefix("__properties/") {
            let values = file.properties.entry(property.to_owned()).or_default();
            reader::read_property(chunk, values);
            continue;
        }
        if name.starts_with("__") {
            continue;
        }
        let rows = file.entities.entry(name.clone()).or_default();
        if chunk.is_static() {
            rows.static_rows += chunk.num_rows();
            if name == paths::SUMMARY {
                file.summary_document = reader::last_string(chunk, text);
            }
            continue;
        }
        rows.samples += chunk.num_rows();
        if !chunk.components().0.contains_key(&scalars) {
            continue;
        }
        let s = file.series.entry(name).or_default();
        for (timeline, column) in chunk.timelines() {
            s.timelines
                .entry(timeline.to_string())
                .or_default()
                .extend_from_slice(column.times_raw());
        }
        s.values
            .extend(chunk.iter_slices::<f64>(scalars).map(|v| v.to_vec()));
    }
    Ok(file)
}

/// What differs between two study recordings.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StudyComparison {
    /// Entities in one file only: (entity, in A).
    pub only: Vec<(String, bool)>,
    /// Series that differ: (entity, largest difference relative to the series' largest
    /// magnitude, or infinity when their rows differ).
    pub series: Vec<(String, f64)>,
    /// Whether the summary documents differ.
    pub summary: bool,
    /// The `study` property keys that differ.
    pub properties: Vec<String>,
}

impl StudyComparison {
    /// Whether nothing differs.
    pub fn equal(&self) -> bool {
        self.only.is_empty()
            && self.series.is_empty()
            && !self.summary
            && self.properties.is_empty()
    }
}

/// Compares two study recordings: the entities, every series (its rows in the order of its
/// `step` or first timeline, values within `tolerance` relative to the series' largest
/// magnitude), the summary and the `study` property.
pub fn compare(a: &StudyFile, b: &StudyFile, tolerance: f64) -> StudyComparison {
    let mut c = StudyComparison::default();
    for e in a.entities.keys() {
        if !b.entities.contains_key(e) {
            c.only.push((e.clone(), true));
        }
    }
    for e in b.entities.keys() {
        if !a.entities.contains_key(e) {
            c.only.push((e.clone(), false));
        }
    }
    let sorted = |s: &StudySeries| -> (BTreeMap<String, Vec<i64>>, Vec<Vec<f64>>) {
        let key = s
            .timelines
            .get(paths::STEP)
            .or_else(|| s.timelines.values().next());
        let Some(key) = key else {
            return (s.timelines.clone(), s.values.clone());
        };
        let mut order: Vec<usize> = (0..key.len()).collect();
        order.sort_by_key(|&i| key[i]);
        (
            s.timelines
                .iter()
                .map(|(k, v)| (k.clone(), order.iter().map(|&i| v[i]).collect()))
                .collect(),
            order.iter().map(|&i| s.values[i].clone()).collect(),
        )
    };
    for (e, sa) in &a.series {
        let Some(sb) = b.series.get(e) else { continue };
        let ((ta, va), (tb, vb)) = (sorted(sa), sorted(sb));
        if ta != tb || va.len() != vb.len() || va.iter().zip(&vb).any(|(x, y)| x.len() != y.len()) {
            c.series.push((e.clone(), f64::INFINITY));
            continue;
        }
        let scale = va
            .iter()
            .flatten()
            .chain(vb.iter().flatten())
            .filter(|v| v.is_finite())
            .fold(0.0f64, |m, v| m.max(v.abs()))
            .max(f64::MIN_POSITIVE);
        let mut worst = 0.0f64;
        for (x, y) in va.iter().flatten().zip(vb.iter().flatten()) {
            if x.is_nan() && y.is_nan() {
                continue;
            }
            let d = if x.is_nan() != y.is_nan() {
                f64::INFINITY
            } else {
                (x - y).abs() / scale
            };
            worst = worst.max(d);
        }
        if worst > tolerance {
            c.series.push((e.clone(), worst));
        }
    }
    c.summary = a.summary_document != b.summary_document;
    let empty = BTreeMap::new();
    let pa = a.properties.get(paths::PROPERTY_STUDY).unwrap_or(&empty);
    let pb = b.properties.get(paths::PROPERTY_STUDY).unwrap_or(&empty);
    let keys: std::collections::BTreeSet<&String> = pa.keys().chain(pb.keys()).collect();
    c.properties = keys
        .into_iter()
        .filter(|k| pa.get(*k) != pb.get(*k))
        .cloned()
        .collect();
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace(steps: &[u64], dx: f64, f: impl Fn(f64) -> f64) -> Trace {
        let position_m: Vec<f64> = steps.iter().map(|&s| s as f64 * dx).collect();
        Trace {
            step: steps.to_vec(),
            values: position_m.iter().map(|&x| f(x)).collect(),
            position_m,
        }
    }

    #[test]
    fn the_difference_takes_the_reference_at_the_same_positions() {
        let c = trace(&[10, 20, 30], 0.01, |x| 100.0 + x);
        let r = trace(&[10, 20, 30], 0.01, |x| 90.0 + 2.0 * x);
        let d = difference(&c, &r);
        assert_eq!(d.step, c.step);
        for ((x, y), (&cv, &rv)) in d
            .position_m
            .iter()
            .zip(&d.values)
            .zip(c.values.iter().zip(&r.values))
        {
            assert_eq!(*y, cv - rv, "at {x}");
        }
        // Between the reference's samples: linear interpolation; outside them: no sample.
        let c = trace(&[5, 15, 35], 0.01, |_| 0.0);
        let d = difference(&c, &r);
        assert_eq!(d.step, [15]);
        assert!((d.values[0] + (90.0 + 2.0 * 0.15)).abs() < 1e-12);
    }

    #[test]
    fn axis_timelines_are_exact_decimals_or_the_logarithm() {
        let lin = SweepAxis {
            key: "train.speed_m_s".into(),
            log: false,
        };
        assert_eq!(
            axis_timeline(&lin, &[50.0, 60.0]),
            ("train.speed_m_s".to_owned(), vec![50, 60])
        );
        assert_eq!(
            axis_timeline(&lin, &[50.5, 60.25]),
            ("train.speed_m_s ×100".to_owned(), vec![5050, 6025])
        );
        let log = SweepAxis {
            key: "track.ratio".into(),
            log: true,
        };
        // Rounded to 12 digits, not a short decimal: thousandths.
        assert_eq!(
            axis_timeline(&lin, &[50.0, 52.9166666667]),
            ("train.speed_m_s ×1000".to_owned(), vec![50000, 52917])
        );
        assert_eq!(
            axis_timeline(&log, &[1.0, 10.0, 100.0]),
            ("log10(track.ratio) ×1000".to_owned(), vec![0, 1000, 2000])
        );
    }

    #[test]
    fn traces_files_give_back_the_same_bits() {
        let dir = std::env::temp_dir().join(format!("ctsim-traces-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("traces-x.bin");
        let t = PantographTraces {
            contact_force: trace(&[1, 2], 0.1, |x| x.sin() * 1e3),
            base: [
                trace(&[1], 0.3, |x| x / 3.0),
                Trace::default(),
                trace(&[4, 5, 6], 0.7, f64::exp),
            ],
        };
        let cases = [t.clone(), t.clone()];
        write_traces(&path, [(3, "c-3", &cases[..]), (9, "c-9", &cases[..1])]).unwrap();
        let mut r = TracesReader::open(&path).unwrap();
        assert_eq!(
            r.next_case().unwrap(),
            Some((3, "c-3".to_owned(), cases.to_vec()))
        );
        assert_eq!(r.next_case().unwrap(), Some((9, "c-9".to_owned(), vec![t])));
        assert_eq!(r.next_case().unwrap(), None);
        std::fs::write(&path, b"not a traces file at all").unwrap();
        assert!(TracesReader::open(&path).is_err());
        std::fs::remove_dir_all(&dir).ok();
    }
}
