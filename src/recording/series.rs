//! The time series, recorded at the steps their [`SeriesRates`] take, buffered in columns and
//! sent in blocks with [`RecordingStream::send_columns`] (one chunk per series and block), each
//! row carrying the three timelines `step`, `sim_time` and `position`.
//!
//! The content is the same as logging one `Scalars` per series and kept step with the time set,
//! but costs one call per series and block instead of one per series and step.

use rerun::{RecordingStream, Scalars, SeriesLines, TimeColumn};

use super::chunks::send_static;
use super::paths::{self, BaseQuantity, PantographMass, WheelRailQuantity};
use super::RecordingError;
use crate::simulation::{Frame, SceneCatenary};

/// Palette of the series of one plot (pantograph p or axle a takes colour p or a).
const PALETTE: [[u8; 3]; 8] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [23, 190, 207],
];

/// Simulated time in integer nanoseconds, as stored on the `sim_time` timeline.
pub fn sim_time_nanos(t: f64) -> i64 {
    clamp_to_time_int((t * 1e9).round())
}

/// Position along the section in integer millimetres, as stored on the `position` timeline.
pub fn position_mm(x: f64) -> i64 {
    clamp_to_time_int((x * 1e3).round())
}

/// Rerun reserves `i64::MIN` for static data; NaN maps to 0.
fn clamp_to_time_int(v: f64) -> i64 {
    if v.is_nan() {
        0
    } else {
        (v as i64).max(i64::MIN + 1)
    }
}

/// What the frames of a run contain: the series follow from the first frame.
#[derive(Debug, Clone, PartialEq)]
struct FrameLayout {
    pantographs: usize,
    wheel_rail: Vec<(usize, usize)>,
    contacts: usize,
    /// The number of masses of each pantograph's chain.
    masses: Vec<usize>,
    uplifts: usize,
    wire_accelerations: usize,
    pantograph_accelerations: usize,
}

impl FrameLayout {
    fn of(frame: &Frame) -> Self {
        Self {
            pantographs: frame.pantographs.len(),
            wheel_rail: frame.wheel_rail.iter().map(|w| (w.unit, w.axle)).collect(),
            contacts: frame.contact.len(),
            masses: frame.contact.iter().map(|c| c.n_masses).collect(),
            uplifts: frame.uplift.len(),
            wire_accelerations: frame.wire_acceleration.len(),
            pantograph_accelerations: frame.pantograph_acceleration.len(),
        }
    }

    /// Whether `frame` has this layout (`FrameLayout::of(frame) == *self` without allocating:
    /// it is asked at every step).
    fn matches(&self, frame: &Frame) -> bool {
        frame.pantographs.len() == self.pantographs
            && frame.contact.len() == self.contacts
            && frame
                .contact
                .iter()
                .zip(&self.masses)
                .all(|(c, &n)| c.n_masses == n)
            && frame.uplift.len() == self.uplifts
            && frame.wire_acceleration.len() == self.wire_accelerations
            && frame.pantograph_acceleration.len() == self.pantograph_accelerations
            && frame.wheel_rail.len() == self.wheel_rail.len()
            && frame
                .wheel_rail
                .iter()
                .zip(&self.wheel_rail)
                .all(|(w, &(u, a))| (w.unit, w.axle) == (u, a))
    }
}

/// Every how many steps each time series is recorded (1 = every step). The statistics of a run
/// do not depend on these: they are computed by the simulation from every step.
///
/// The defaults keep at least ten samples per period of the highest significant frequency of
/// each series (measured on the built-ins, see docs/recording.md, "Rates of the time series") and the
/// contact force at every step, where an engineer zooms into the contact losses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SeriesRates {
    /// `plots/contact_force/pantograph_<p>`; [`SeriesRates::DEFAULT`]: every step.
    pub contact_force: u64,
    /// `plots/uplift/steady_arm_<x>m`.
    pub uplift: u64,
    /// `plots/pantograph_base/pantograph_<p>/displacement`.
    pub base_displacement: u64,
    /// `plots/pantograph_base/pantograph_<p>/velocity`.
    pub base_velocity: u64,
    /// `plots/pantograph_base/pantograph_<p>/acceleration`.
    pub base_acceleration: u64,
    /// `plots/pantograph_masses/pantograph_<p>/mass_<i>`.
    pub mass_displacement: u64,
    /// `plots/wheel_rail/unit_<u>_axle_<a>/contact_force`.
    pub wheel_rail_force: u64,
    /// `plots/wheel_rail/unit_<u>_axle_<a>/rail_deflection`.
    pub rail_deflection: u64,
    /// `plots/acceleration/...`: the wires at the fixed points, the pantograph head and frame;
    /// 0: not recorded ([`SeriesRates::DEFAULT`]; `ctsim run --accelerations` records them at
    /// every [`ACCELERATION_EVERY`]-th step). They are raw model output with content far
    /// above the 20 Hz band that has converged (docs/accelerations.md): at 2 kHz
    /// they add 3 MB to the default recording (12.3 MB against its 10 MB budget), and drawn
    /// through every 5th step the messenger's depart from every step by up to 2.7 % of their
    /// range, so they are recorded only when asked for.
    pub acceleration: u64,
    /// The contact force (`plots/contact_force/pantograph_<p>` and a line's per-wire forces
    /// `…/overlap_<k>/section_<s>`) kept by its peaks: 1 ([`SeriesRates::DEFAULT`]) records
    /// every sample at its rate; m > 1, of every block of m consecutive samples at its rate
    /// (the steps `[k·m·rate, (k + 1)·m·rate)`), the two holding the block's minimum and its
    /// maximum, at their own steps and in time order (one if they are the same sample): every
    /// row is an exact sample, no extreme is lost (a contact loss, force ≤ 0, is a minimum),
    /// and the series takes at most 2 rows per block. `ctsim run`'s file-size budget sets it
    /// only when the series at the lowest rates tried do not fit
    /// ([`crate::scenario::file_size::within`]).
    pub contact_force_block: u64,
    /// `plots/wheel_rail/unit_<u>_axle_<a>/contact_force` kept by its peaks, as
    /// [`Self::contact_force_block`]: the wheels' loading and unloading (a Hertz contact's
    /// losses are its minima at 0).
    pub wheel_rail_force_block: u64,
    /// The steady arms' uplift (`plots/uplift/...`) kept by its peaks, as
    /// [`Self::contact_force_block`]: the largest uplift at a steady arm is a design limit of
    /// the catenary (a line's uplift keeps no row that repeats the last one, bit for bit).
    pub uplift_block: u64,
}

/// Every how many steps `ctsim run --accelerations` records the accelerations: every 5th
/// step (2 kHz at dt = 1e-4 s; Nyquist 1 kHz).
pub const ACCELERATION_EVERY: u64 = 5;

impl SeriesRates {
    /// The rates of a default recording.
    pub const DEFAULT: Self = Self {
        contact_force: 1,
        uplift: 20,
        base_displacement: 50,
        base_velocity: 20,
        base_acceleration: 5,
        mass_displacement: 10,
        wheel_rail_force: 1,
        rail_deflection: 5,
        acceleration: 0,
        contact_force_block: 1,
        wheel_rail_force_block: 1,
        uplift_block: 1,
    };

    /// Every series at every step.
    pub const EVERY_STEP: Self = Self::every(1);

    /// Every series at every `n`-th step.
    pub const fn every(n: u64) -> Self {
        Self {
            contact_force: n,
            uplift: n,
            base_displacement: n,
            base_velocity: n,
            base_acceleration: n,
            mass_displacement: n,
            wheel_rail_force: n,
            rail_deflection: n,
            acceleration: n,
            contact_force_block: 1,
            wheel_rail_force_block: 1,
            uplift_block: 1,
        }
    }
}

impl Default for SeriesRates {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl SeriesRates {
    /// The rate of the series at the contract path `path` (`plots/...`); `None` for a path
    /// that is not a time series of the contract.
    pub fn of(&self, path: &str) -> Option<u64> {
        let last = path.rsplit('/').next()?;
        if path.starts_with(paths::PLOTS_CONTACT_FORCE)
            && (last.starts_with("pantograph_") || path.contains("/overlap_"))
        {
            Some(self.contact_force)
        } else if path.starts_with(paths::PLOTS_UPLIFT) {
            Some(self.uplift)
        } else if path.starts_with(paths::PLOTS_PANTOGRAPH_BASE) {
            match last {
                "displacement" => Some(self.base_displacement),
                "velocity" => Some(self.base_velocity),
                "acceleration" => Some(self.base_acceleration),
                _ => None,
            }
        } else if path.starts_with(paths::PLOTS_PANTOGRAPH_MASSES) {
            last.starts_with("mass_").then_some(self.mass_displacement)
        } else if path.starts_with(paths::PLOTS_ACCELERATION) {
            Some(self.acceleration)
        } else if path.starts_with(paths::PLOTS_WHEEL_RAIL) {
            match last {
                "contact_force" => Some(self.wheel_rail_force),
                "rail_deflection" => Some(self.rail_deflection),
                _ => None,
            }
        } else {
            None
        }
    }

    /// The block of the series at the contract path `path` kept by its peaks (in samples at
    /// its rate; 1: every sample): [`Self::contact_force_block`],
    /// [`Self::wheel_rail_force_block`], [`Self::uplift_block`]; 1 for the other series,
    /// `None` for a path that is not a time series of the contract.
    pub fn block_of(&self, path: &str) -> Option<u64> {
        self.of(path)?;
        let last = path.rsplit('/').next()?;
        Some(if path.starts_with(paths::PLOTS_CONTACT_FORCE) {
            self.contact_force_block
        } else if path.starts_with(paths::PLOTS_UPLIFT) {
            self.uplift_block
        } else if path.starts_with(paths::PLOTS_WHEEL_RAIL) && last == "contact_force" {
            self.wheel_rail_force_block
        } else {
            1
        })
    }
}

/// Calls `put` with every series value of `frame` in the plotted unit, in the recorder's order:
/// the contact forces, the uplifts, per pantograph W, W', W'', per axle force and deflection,
/// per pantograph its masses' displacements, the wire accelerations at their points, per
/// pantograph the head and frame accelerations.
fn values(frame: &Frame, uplift: bool, mut put: impl FnMut(f64)) {
    for c in &frame.contact {
        put(c.contact_force);
    }
    if uplift {
        for u in &frame.uplift {
            put(u * 1e3);
        }
    }
    for base in &frame.pantographs {
        put(base.displacement * 1e3);
        put(base.velocity);
        put(base.acceleration);
    }
    for wr in &frame.wheel_rail {
        put(wr.contact_force * 1e-3);
        put(wr.rail_deflection * 1e3);
    }
    for c in &frame.contact {
        for &y in &c.masses[..c.n_masses] {
            put(y * 1e3);
        }
    }
    for &a in &frame.wire_acceleration {
        put(a);
    }
    for a in &frame.pantograph_acceleration {
        put(a[0]);
        put(a[1]);
    }
}

/// The time series of `frame` as the recorder records them: (entity path, value in the plotted
/// unit), in the recorder's order; the steady arms of `frame.uplift` and the points of
/// `frame.wire_acceleration` are those of the scene's `catenary`
/// ([`crate::simulation::Scene::catenary`]). For measurements and tests (it allocates).
pub fn series_of(frame: &Frame, catenary: Option<&SceneCatenary>) -> Vec<(String, f64)> {
    let uplift_x = catenary.map_or(&[][..], |c| c.uplift_x.as_slice());
    let mut names = Vec::new();
    names.extend((0..frame.contact.len()).map(paths::contact_force));
    names.extend((0..uplift_x.len()).map(|i| uplift_path(catenary, i)));
    for p in 0..frame.pantographs.len() {
        names.extend(BaseQuantity::ALL.map(|q| paths::pantograph_base(p, q)));
    }
    for w in &frame.wheel_rail {
        names.extend(WheelRailQuantity::ALL.map(|q| paths::wheel_rail(w.unit, w.axle, q)));
    }
    for (p, c) in frame.contact.iter().enumerate() {
        names.extend((0..c.n_masses).map(|i| paths::pantograph_mass(p, i)));
    }
    if let Some(c) = catenary {
        names.extend(c.acceleration_points.iter().map(paths::wire_acceleration));
    }
    for p in 0..frame.pantograph_acceleration.len() {
        names.extend(PantographMass::ALL.map(|m| paths::pantograph_acceleration(p, m)));
    }
    let mut out = Vec::with_capacity(names.len());
    let mut names = names.into_iter();
    values(frame, true, |v| {
        if let Some(name) = names.next() {
            out.push((name, v));
        }
    });
    out
}

/// The entity of the i-th recorded steady arm of `catenary`: `plots/uplift/steady_arm_<x>m`,
/// on a line `plots/uplift/section_<s>/steady_arm_<x>m`.
fn uplift_path(catenary: Option<&SceneCatenary>, i: usize) -> String {
    let c = catenary.expect("steady arms belong to a catenary");
    match c.uplift_sections.get(i) {
        Some(&s) => paths::section_steady_arm_uplift(s, c.uplift_x[i]),
        None => paths::steady_arm_uplift(c.uplift_x[i]),
    }
}

/// The overlaps of a line's scene: `(k, sections k and k + 1)` for each pair of consecutive
/// sections whose wires overlap.
pub(crate) fn overlaps(catenary: Option<&SceneCatenary>) -> Vec<usize> {
    let sections = catenary.map_or(&[][..], |c| c.sections.as_slice());
    (0..sections.len().saturating_sub(1))
        .filter(|&k| {
            let (a, b) = (&sections[k].supports, &sections[k + 1].supports);
            a[a.len() - 1] > b[0]
        })
        .collect()
}

/// How far `values` (a series at every step) drawn through every `every`-th sample with
/// straight lines, as the viewer draws a series recorded at that rate, departs from the series
/// at some step, relative to the series' range (0 for a constant series). The measure behind
/// [`SeriesRates::DEFAULT`]: at most 1 % of the range (about one pixel of a 100-pixel-high
/// plot) is "no visible loss"; `examples/record_rates.rs` measures it, `tests/recording_files.rs`
/// checks it.
pub fn drawn_error(values: &[f64], every: usize) -> f64 {
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    let range = hi - lo;
    if values.is_empty() || range <= 0.0 {
        return 0.0;
    }
    let n = every.max(1);
    let last = (values.len() - 1) / n * n;
    let mut worst = 0.0_f64;
    for (i, &v) in values.iter().enumerate().take(last + 1) {
        let a = i / n * n;
        let b = (a + n).min(last);
        let drawn = if b == a {
            values[a]
        } else {
            values[a] + (i - a) as f64 / (b - a) as f64 * (values[b] - values[a])
        };
        worst = worst.max((drawn - v).abs());
    }
    worst / range
}

/// The series recorded at the same steps, with their shared time columns.
struct Group {
    every: u64,
    steps: Vec<i64>,
    nanos: Vec<i64>,
    positions: Vec<i64>,
    /// (entity, buffered values) of each series of the group.
    series: Vec<(String, Vec<f64>)>,
    rows_sent: u64,
    /// Whether the group records the step being pushed (set once per step: the division of
    /// `step % every` is not repeated for every value).
    active: bool,
}

impl Group {
    fn send(&mut self, rec: &RecordingStream) -> Result<(), RecordingError> {
        if self.steps.is_empty() {
            return Ok(());
        }
        for (entity, values) in &mut self.series {
            let times = [
                TimeColumn::new_sequence(paths::STEP, self.steps.iter().copied()),
                TimeColumn::new_duration_nanos(paths::SIM_TIME, self.nanos.iter().copied()),
                TimeColumn::new_sequence(paths::POSITION, self.positions.iter().copied()),
            ];
            let columns = Scalars::new(values.drain(..)).columns_of_unit_batches()?;
            rec.send_columns(entity.as_str(), times, columns)?;
        }
        self.rows_sent += self.steps.len() as u64;
        self.steps.clear();
        self.nanos.clear();
        self.positions.clear();
        Ok(())
    }
}

/// A pantograph's forces on the two contact wires of one overlap of a line: rows only at the
/// steps (of the contact force's rate) when its head is under both wires. Each wire's force is
/// an [`Extremes`]: every sample with a block of 1 ([`SeriesRates::DEFAULT`]), else kept by its
/// own peaks (so the two no longer share steps with each other or with the total).
struct OverlapGroup {
    pantograph: usize,
    /// The overlap: between sections `overlap` and `overlap + 1`.
    overlap: usize,
    /// The forces on the first and the second section's wire.
    wires: [Extremes; 2],
}

impl OverlapGroup {
    /// Takes the step of `frame` if it is one of the group's.
    fn push(&mut self, frame: &Frame) {
        if !self.wires[0].takes(frame.step) {
            return;
        }
        let Some(c) = frame.contact.get(self.pantograph) else {
            return;
        };
        match c.wires {
            [Some(a), Some(b)] if a.section == self.overlap && b.section == self.overlap + 1 => {
                self.wires[0].take(frame, a.force);
                self.wires[1].take(frame, b.force);
            }
            // The head is not under both wires: a block under way ends here.
            _ => self.wires.iter_mut().for_each(Extremes::close),
        }
    }
}

/// A line's steady-arm uplift: an [`Extremes`] (every sample with a block of 1) that leaves
/// out the rows repeating the last value, bit for bit, as the uplift does while its section is
/// not stepped (before any pantograph has reached it, after every one has left it).
struct UpliftSeries {
    /// The value's index in `Frame::uplift`.
    index: usize,
    rows: Extremes,
}

impl UpliftSeries {
    fn push(&mut self, frame: &Frame) {
        if self.rows.takes(frame.step) {
            self.rows.take(frame, frame.uplift[self.index] * 1e3);
        }
    }
}

/// One sample of a series: its step, time, position and value.
#[derive(Debug, Clone, Copy)]
struct Sample {
    step: u64,
    time: f64,
    position: f64,
    value: f64,
}

/// A series kept by its peaks ([`SeriesRates::contact_force_block`]): of every block of
/// `block` consecutive samples at its rate `every` (the steps `[k·n, (k + 1)·n)`, n = every ×
/// block), the samples holding the block's minimum and its maximum (the first of equal ones;
/// [`f64::total_cmp`], so a NaN is kept too), in time order, one row if they are the same
/// sample. A block is closed at its last sample, at a sample of a later block, or by
/// [`Self::close`] (the series pauses, as a force per wire when the head leaves the overlap,
/// or the run ends).
struct Extremes {
    path: String,
    every: u64,
    block: u64,
    /// Whether a row that repeats the last row's value (bit for bit) is left out (a line's
    /// uplift, [`UpliftSeries`]).
    skip_repeats: bool,
    /// The open block: its index and (minimum, maximum).
    open: Option<(u64, Sample, Sample)>,
    last: Option<u64>,
    steps: Vec<i64>,
    nanos: Vec<i64>,
    positions: Vec<i64>,
    values: Vec<f64>,
    rows_sent: u64,
    /// Whether the step being pushed is one of the series' rate.
    active: bool,
}

impl Extremes {
    fn new(path: String, every: u64, block: u64, skip_repeats: bool) -> Self {
        Self {
            path,
            every: every.max(1),
            block: block.max(1),
            skip_repeats,
            open: None,
            last: None,
            steps: Vec::new(),
            nanos: Vec::new(),
            positions: Vec::new(),
            values: Vec::new(),
            rows_sent: 0,
            active: false,
        }
    }

    /// Whether `step` is one of the series' rate (the caller takes a sample only then).
    fn takes(&self, step: u64) -> bool {
        step.is_multiple_of(self.every)
    }

    /// Takes the sample of `frame` with value `value` (at a step of the series' rate).
    fn take(&mut self, frame: &Frame, value: f64) {
        self.take_sample(Sample {
            step: frame.step,
            time: frame.time,
            position: frame.position,
            value,
        });
    }

    fn take_sample(&mut self, s: Sample) {
        let index = s.step / self.every / self.block;
        match &mut self.open {
            Some((k, lo, hi)) if *k == index => {
                if s.value.total_cmp(&lo.value).is_lt() {
                    *lo = s;
                }
                if s.value.total_cmp(&hi.value).is_gt() {
                    *hi = s;
                }
            }
            _ => {
                self.close();
                self.open = Some((index, s, s));
            }
        }
        if (s.step / self.every + 1).is_multiple_of(self.block) {
            self.close();
        }
    }

    /// Closes the open block: its minimum and maximum become rows.
    fn close(&mut self) {
        let Some((_, lo, hi)) = self.open.take() else {
            return;
        };
        let (a, b) = if lo.step <= hi.step {
            (lo, hi)
        } else {
            (hi, lo)
        };
        self.row(a);
        if b.step != a.step {
            self.row(b);
        }
    }

    fn row(&mut self, s: Sample) {
        if self.skip_repeats && self.last == Some(s.value.to_bits()) {
            return;
        }
        self.last = Some(s.value.to_bits());
        self.steps.push(i64::try_from(s.step).unwrap_or(i64::MAX));
        self.nanos.push(sim_time_nanos(s.time));
        self.positions.push(position_mm(s.position));
        self.values.push(s.value);
    }

    /// Rows waiting to be sent.
    fn buffered(&self) -> usize {
        self.steps.len()
    }

    /// Sends the rows of the closed blocks (the open one stays open).
    fn send(&mut self, rec: &RecordingStream) -> Result<(), RecordingError> {
        if self.steps.is_empty() {
            return Ok(());
        }
        let times = [
            TimeColumn::new_sequence(paths::STEP, self.steps.drain(..)),
            TimeColumn::new_duration_nanos(paths::SIM_TIME, self.nanos.drain(..)),
            TimeColumn::new_sequence(paths::POSITION, self.positions.drain(..)),
        ];
        let n = self.values.len() as u64;
        let columns = Scalars::new(self.values.drain(..)).columns_of_unit_batches()?;
        rec.send_columns(self.path.as_str(), times, columns)?;
        self.rows_sent += n;
        Ok(())
    }
}

/// Column buffers of every series, grouped by rate and sent in blocks.
pub(crate) struct SeriesBuffer {
    /// A line's steady-arm uplifts, each with rows only where it moves.
    changed: Vec<UpliftSeries>,
    layout: FrameLayout,
    groups: Vec<Group>,
    /// A line's forces per wire in its overlaps.
    overlaps: Vec<OverlapGroup>,
    /// The series kept by their peaks ([`SeriesRates::contact_force_block`]).
    peaks: Vec<Extremes>,
    /// Where each value of a frame goes, in the order of [`Self::push`].
    slots: Vec<Slot>,
    block: usize,
}

/// Where a value of a frame goes: (group, index in the group), or a series kept by its peaks.
#[derive(Debug, Clone, Copy)]
enum Slot {
    Group(usize, usize),
    Peaks(usize),
}

/// The legend of a series kept by its peaks: its name and how it is sampled.
fn peaks_name(name: String, every: u64, block: u64) -> String {
    if block > 1 {
        format!(
            "{name} (minimum and maximum of every {} steps)",
            every.max(1) * block
        )
    } else {
        name
    }
}

impl SeriesBuffer {
    /// Creates the buffers for the series of `first` and logs their static styling; the
    /// steady arms of `first.uplift` are named after the scene's `catenary`
    /// ([`SceneCatenary::uplift_x`], their positions along the track), the accelerations of
    /// `first.wire_acceleration` after its [`SceneCatenary::acceleration_points`]. Each series
    /// is recorded at the steps that are multiples of its rate in `rates` and sent in chunks
    /// of `block` rows.
    pub(crate) fn new(
        rec: &RecordingStream,
        first: &Frame,
        catenary: Option<&SceneCatenary>,
        rates: &SeriesRates,
        block: usize,
    ) -> Result<Self, RecordingError> {
        let layout = FrameLayout::of(first);
        let uplift_x = catenary.map_or(&[][..], |c| c.uplift_x.as_slice());
        let points = catenary.map_or(&[][..], |c| c.acceleration_points.as_slice());
        if layout.uplifts != uplift_x.len() {
            return Err(RecordingError::FrameLayout {
                step: first.step,
                expected: format!("{} steady-arm uplifts (the scene's)", uplift_x.len()),
                found: format!("{}", layout.uplifts),
            });
        }
        if layout.wire_accelerations != points.len() {
            return Err(RecordingError::FrameLayout {
                step: first.step,
                expected: format!("{} wire accelerations (the scene's)", points.len()),
                found: format!("{}", layout.wire_accelerations),
            });
        }
        let mut buffer = Self {
            changed: Vec::new(),
            layout: layout.clone(),
            groups: Vec::new(),
            overlaps: Vec::new(),
            peaks: Vec::new(),
            slots: Vec::new(),
            block: block.max(1),
        };
        for p in 0..layout.contacts {
            buffer.add(
                rec,
                paths::contact_force(p),
                format!("pantograph {}: contact force [N]", p + 1),
                p,
                rates.contact_force,
                rates.contact_force_block,
            )?;
        }
        for p in 0..layout.contacts {
            for k in overlaps(catenary) {
                let paths = [k, k + 1].map(|s| paths::overlap_force(p, k, s));
                for (i, path) in paths.iter().enumerate() {
                    send_static(
                        rec,
                        path.as_str(),
                        &SeriesLines::new()
                            .with_names([peaks_name(
                                format!(
                                    "pantograph {}: on section {}'s wire in overlap {} [N]",
                                    p + 1,
                                    k + i + 1,
                                    k + 1
                                ),
                                rates.contact_force,
                                rates.contact_force_block,
                            )])
                            .with_colors([PALETTE[(2 + 2 * p + i) % PALETTE.len()]]),
                    )?;
                }
                buffer.overlaps.push(OverlapGroup {
                    pantograph: p,
                    overlap: k,
                    wires: paths.map(|path| {
                        Extremes::new(path, rates.contact_force, rates.contact_force_block, false)
                    }),
                });
            }
        }
        for (i, &x) in uplift_x.iter().enumerate() {
            let Some(&s) = catenary.and_then(|c| c.uplift_sections.get(i)) else {
                buffer.add(
                    rec,
                    uplift_path(catenary, i),
                    format!(
                        "steady arm at {} m: uplift [mm]",
                        super::text::format_number(x)
                    ),
                    i,
                    rates.uplift,
                    rates.uplift_block,
                )?;
                continue;
            };
            let path = uplift_path(catenary, i);
            send_static(
                rec,
                path.as_str(),
                &SeriesLines::new()
                    .with_names([peaks_name(
                        format!(
                            "section {}: steady arm at {} m: uplift [mm]",
                            s + 1,
                            super::text::format_number(x)
                        ),
                        rates.uplift,
                        rates.uplift_block,
                    )])
                    .with_colors([PALETTE[i % PALETTE.len()]]),
            )?;
            buffer.changed.push(UpliftSeries {
                index: i,
                rows: Extremes::new(path, rates.uplift, rates.uplift_block, true),
            });
        }
        for p in 0..layout.pantographs {
            for q in BaseQuantity::ALL {
                let (symbol, every) = match q {
                    BaseQuantity::Displacement => ("W", rates.base_displacement),
                    BaseQuantity::Velocity => ("W'", rates.base_velocity),
                    BaseQuantity::Acceleration => ("W''", rates.base_acceleration),
                };
                buffer.add(
                    rec,
                    paths::pantograph_base(p, q),
                    format!("pantograph {}: {symbol} [{}]", p + 1, q.unit()),
                    p,
                    every,
                    1,
                )?;
            }
        }
        for (i, &(u, a)) in layout.wheel_rail.iter().enumerate() {
            for q in WheelRailQuantity::ALL {
                let (what, every, block) = match q {
                    WheelRailQuantity::ContactForce => (
                        "contact force",
                        rates.wheel_rail_force,
                        rates.wheel_rail_force_block,
                    ),
                    WheelRailQuantity::RailDeflection => {
                        ("rail deflection (down)", rates.rail_deflection, 1)
                    }
                };
                buffer.add(
                    rec,
                    paths::wheel_rail(u, a, q),
                    format!("unit {} axle {}: {what} [{}]", u + 1, a + 1, q.unit()),
                    i,
                    every,
                    block,
                )?;
            }
        }
        for (p, &n) in layout.masses.iter().enumerate() {
            for i in 0..n {
                let what = if i == 0 {
                    "head".to_string()
                } else {
                    format!("mass {}", i + 1)
                };
                buffer.add(
                    rec,
                    paths::pantograph_mass(p, i),
                    format!("pantograph {}: {what} displacement [mm]", p + 1),
                    p * 3 + i,
                    rates.mass_displacement,
                    1,
                )?;
            }
        }
        // The accelerations are the last values of a frame ([`values`]): when they are not
        // recorded, their values find no slot and are dropped.
        let accelerations = if rates.acceleration == 0 {
            &[][..]
        } else {
            points
        };
        for (i, p) in accelerations.iter().enumerate() {
            buffer.add(
                rec,
                paths::wire_acceleration(p),
                format!(
                    "{} at the {} at {} m: acceleration [m/s²]",
                    p.wire.name().replace('_', " "),
                    p.place.name().replace('_', " "),
                    super::text::format_number(p.x)
                ),
                i,
                rates.acceleration,
                1,
            )?;
        }
        let pantographs = if rates.acceleration == 0 {
            0
        } else {
            layout.pantograph_accelerations
        };
        for p in 0..pantographs {
            for m in PantographMass::ALL {
                buffer.add(
                    rec,
                    paths::pantograph_acceleration(p, m),
                    format!("pantograph {}: {} acceleration [m/s²]", p + 1, m.name()),
                    p,
                    rates.acceleration,
                    1,
                )?;
            }
        }
        Ok(buffer)
    }

    /// Adds a series: its static `SeriesLines` (name with unit, colour of index `colour`) and
    /// its slot in the group of its rate, or with `block` > 1 kept by its peaks ([`Extremes`]).
    fn add(
        &mut self,
        rec: &RecordingStream,
        path: String,
        name: String,
        colour: usize,
        every: u64,
        block: u64,
    ) -> Result<(), RecordingError> {
        send_static(
            rec,
            path.as_str(),
            &SeriesLines::new()
                .with_names([peaks_name(name, every, block)])
                .with_colors([PALETTE[colour % PALETTE.len()]]),
        )?;
        if block > 1 {
            self.slots.push(Slot::Peaks(self.peaks.len()));
            self.peaks.push(Extremes::new(path, every, block, false));
            return Ok(());
        }
        let every = every.max(1);
        let g = match self.groups.iter().position(|g| g.every == every) {
            Some(g) => g,
            None => {
                self.groups.push(Group {
                    every,
                    steps: Vec::new(),
                    nanos: Vec::new(),
                    positions: Vec::new(),
                    series: Vec::new(),
                    rows_sent: 0,
                    active: false,
                });
                self.groups.len() - 1
            }
        };
        self.slots.push(Slot::Group(g, self.groups[g].series.len()));
        self.groups[g].series.push((path, Vec::new()));
        Ok(())
    }

    /// Number of series.
    pub(crate) fn len(&self) -> usize {
        self.slots.len() + 2 * self.overlaps.len() + self.changed.len()
    }

    /// Rows sent so far, per series at every step (the largest count of any series).
    pub(crate) fn rows_sent(&self) -> u64 {
        self.groups
            .iter()
            .map(|g| g.rows_sent)
            .chain(self.peaks.iter().map(|e| e.rows_sent))
            .max()
            .unwrap_or(0)
    }

    /// (entity, rows sent) of every series.
    pub(crate) fn rows_sent_per_series(&self) -> Vec<(String, u64)> {
        self.slots
            .iter()
            .map(|&slot| match slot {
                Slot::Group(g, i) => (self.groups[g].series[i].0.clone(), self.groups[g].rows_sent),
                Slot::Peaks(k) => (self.peaks[k].path.clone(), self.peaks[k].rows_sent),
            })
            .chain(
                self.overlaps
                    .iter()
                    .flat_map(|o| &o.wires)
                    .chain(self.changed.iter().map(|c| &c.rows))
                    .map(|e| (e.path.clone(), e.rows_sent)),
            )
            .collect()
    }

    /// Appends the scalars of one frame (in the plotted units) to the series whose rate takes
    /// this step; a group that holds a full block is sent.
    pub(crate) fn push(
        &mut self,
        rec: &RecordingStream,
        frame: &Frame,
    ) -> Result<(), RecordingError> {
        if !self.layout.matches(frame) {
            return Err(RecordingError::FrameLayout {
                step: frame.step,
                expected: format!("{:?}", self.layout),
                found: format!("{:?}", FrameLayout::of(frame)),
            });
        }
        for o in &mut self.overlaps {
            o.push(frame);
            for e in &mut o.wires {
                if e.buffered() >= self.block {
                    e.send(rec)?;
                }
            }
        }
        for c in &mut self.changed {
            c.push(frame);
            if c.rows.buffered() >= self.block {
                c.rows.send(rec)?;
            }
        }
        let step = frame.step;
        let mut any = false;
        for g in &mut self.groups {
            g.active = step.is_multiple_of(g.every);
            if g.active {
                g.steps.push(i64::try_from(step).unwrap_or(i64::MAX));
                g.nanos.push(sim_time_nanos(frame.time));
                g.positions.push(position_mm(frame.position));
                any = true;
            }
        }
        for e in &mut self.peaks {
            e.active = e.takes(step);
            any |= e.active;
        }
        if !any {
            return Ok(());
        }
        let groups = &mut self.groups;
        let peaks = &mut self.peaks;
        let mut slots = self.slots.iter();
        values(frame, self.changed.is_empty(), |v| match slots.next() {
            Some(&Slot::Group(g, i)) => {
                let group = &mut groups[g];
                if group.active {
                    group.series[i].1.push(v);
                }
            }
            Some(&Slot::Peaks(k)) => {
                let e = &mut peaks[k];
                if e.active {
                    e.take(frame, v);
                }
            }
            None => {}
        });
        for g in &mut self.groups {
            if g.steps.len() >= self.block {
                g.send(rec)?;
            }
        }
        for e in &mut self.peaks {
            if e.buffered() >= self.block {
                e.send(rec)?;
            }
        }
        Ok(())
    }

    /// Closes the open block of every series kept by its peaks (the run has ended), so that
    /// the next [`Self::flush`] sends its extremes; nothing for the other series.
    pub(crate) fn close_blocks(&mut self) {
        let overlaps = self.overlaps.iter_mut().flat_map(|o| &mut o.wires);
        let uplifts = self.changed.iter_mut().map(|c| &mut c.rows);
        for e in self.peaks.iter_mut().chain(overlaps).chain(uplifts) {
            e.close();
        }
    }

    /// Sends the buffered rows of every series, one chunk each, and empties the buffers.
    pub(crate) fn flush(&mut self, rec: &RecordingStream) -> Result<(), RecordingError> {
        for g in &mut self.groups {
            g.send(rec)?;
        }
        let overlaps = self.overlaps.iter_mut().flat_map(|o| &mut o.wires);
        let uplifts = self.changed.iter_mut().map(|c| &mut c.rows);
        for e in self.peaks.iter_mut().chain(overlaps).chain(uplifts) {
            e.send(rec)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// x = i² drawn through every 2nd sample: the chords put x(1) at 2 and x(3) at 10, one off
    /// each, over a range of 16; every sample kept draws it exactly.
    #[test]
    fn drawn_error_is_the_largest_chord_departure_over_the_range() {
        let x: Vec<f64> = (0..=4).map(|i| f64::from(i * i)).collect();
        assert_eq!(drawn_error(&x, 2), 1.0 / 16.0);
        assert_eq!(drawn_error(&x, 1), 0.0);
        assert_eq!(drawn_error(&[3.0; 5], 2), 0.0);
    }

    /// Blocks of 4 samples at every 2nd step (steps [0, 8), [8, 16), …): each keeps the first
    /// sample of its minimum and of its maximum in time order, one row where they coincide (a
    /// constant block), a NaN as a maximum; the last, partial block when closed; a series
    /// leaving out repeats drops a row equal to the last one.
    #[test]
    fn extremes_keep_each_blocks_first_minimum_and_maximum_in_time_order() {
        // Block 0: the maximum at step 4 after the minimum at step 2; block 1: the maximum at 8,
        // the minimum at 14; block 2: constant, one row; block 3 (partial): the minimum at 24,
        // a NaN at 26.
        let values = [
            3.0,
            -1.0,
            5.0,
            -1.0,
            9.0,
            2.0,
            2.0,
            0.0,
            7.0,
            7.0,
            7.0,
            7.0,
            1.0,
            f64::NAN,
        ];
        let rows = |skip: bool| {
            let mut e = Extremes::new("x".into(), 2, 4, skip);
            for (i, &v) in values.iter().enumerate() {
                let step = 2 * i as u64;
                assert!(e.takes(step) && !e.takes(step + 1));
                e.take_sample(Sample {
                    step,
                    time: step as f64 * 1e-4,
                    position: 0.0,
                    value: v,
                });
            }
            e.close();
            e.steps
                .iter()
                .copied()
                .zip(e.values.iter().copied())
                .collect::<Vec<_>>()
        };
        let got = rows(false);
        let expected = [
            (2, -1.0),
            (4, 5.0),
            (8, 9.0),
            (14, 0.0),
            (16, 7.0),
            (24, 1.0),
        ];
        assert_eq!(got[..6], expected);
        assert_eq!(got[6].0, 26);
        assert!(got[6].1.is_nan());
        assert_eq!(got.len(), 7);
        // Repeats left out: 7.0 follows 0.0, so it stays; nothing here repeats.
        assert_eq!(rows(true).len(), 7);
        let mut e = Extremes::new("y".into(), 1, 2, true);
        for (step, v) in [(0, 1.0), (1, 1.0), (2, 1.0), (3, 2.0)] {
            e.take_sample(Sample {
                step,
                time: 0.0,
                position: 0.0,
                value: v,
            });
        }
        e.close();
        // Block 0 holds 1.0 (one row); block 1 holds 1.0 then 2.0: the repeated 1.0 left out.
        assert_eq!(e.steps, [0, 3]);
        assert_eq!(e.values, [1.0, 2.0]);
    }

    #[test]
    fn time_indices_round_to_nearest_and_avoid_the_static_sentinel() {
        assert_eq!(sim_time_nanos(1e-4), 100_000);
        assert_eq!(sim_time_nanos(2.9999999999), 3_000_000_000);
        assert_eq!(position_mm(-12.3456), -12_346);
        assert_eq!(position_mm(f64::NEG_INFINITY), i64::MIN + 1);
        assert_eq!(position_mm(f64::NAN), 0);
    }
}
