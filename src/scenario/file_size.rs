//! The size of a run's saved recording, estimated from valid parameters before anything is built
//! (`ctsim check`, and `ctsim run`'s choice of the display rate within `--max-file-mb`): per
//! `--record` level, from the rows of every time series at its rate
//! ([`crate::recording::SeriesRates`]) and the snapshots of the 3D scene at the display rate,
//! each at a cost per row or per drawn point measured on the built-ins' recordings
//! (docs/recording.md, "Size, determinism, live viewers", has the measured sizes and these
//! estimates next to them).

use crate::catenary::points::window_points;
use crate::recording::{RecordContent, SeriesRates};
use crate::simulation::SimulationParams;
use crate::train_track::vehicle::WHEELSETS;

/// Bytes of one row of a time series in a saved file: its three timelines (`step`, `sim_time`,
/// `position`, 8 bytes each) and its value (8 bytes), LZ4-compressed by Rerun's file writer,
/// which gains little on them. Measured with `--record plots` (the series and the events
/// alone): 5.97 MB for the 188 900 rows of the default (31.6 B a row), 47.8 MB for the
/// 1.65 million of `default_20spans_fe` (29 B).
pub const SERIES_ROW_BYTES: f64 = 32.0;

/// Bytes of a `--record summary` file beside its scenario text: the blueprint, the scenario
/// and summary documents' markup, the `inputs`, `results` and `ctsim` properties (78 kB for the
/// default, 87.5 kB for `default_20spans_fe`, whose results list 19 steady arms to the
/// default's 4: about 0.63 kB a steady arm).
pub const SUMMARY_BYTES: f64 = 76_000.0;

/// Bytes per steady arm of the evaluation window in the summary and the `results` property.
pub const SUMMARY_BYTES_PER_ARM: f64 = 700.0;

/// Bytes of the static 3D scene (the meshes of `assets/`, about 0.1 MB, the foundation slabs,
/// the masts and their labels).
pub const STATIC_SCENE_BYTES: f64 = 150_000.0;

/// Bytes of one snapshot per unit of the train beside its rail and wires: the poses of its
/// body, bogies, wheelsets and pantographs (`paper_reference_v100`, catenary only, undeflected
/// rail: 6.6 kB a snapshot, of which 3.5 kB its wires and 3 kB the 8 units).
pub const SNAPSHOT_BYTES_PER_UNIT: f64 = 375.0;

/// Bytes per drawn rail node of a snapshot: `(7.2 kB − 8 × 375 B) / 1201` nodes measured on the
/// track-only `paper_b_type1_v60_two_stage` (3.6 MB of snapshots for 503).
pub const RAIL_NODE_BYTES: f64 = 3.5;

/// Bytes per drawn wire point of a snapshot (the sample points of both wires and the dropper
/// ends): `(10.7 kB − 7.2 kB) / 392` points, the default's snapshots against those of the same
/// track without the catenary.
pub const WIRE_POINT_BYTES: f64 = 8.9;

/// How far behind the train the rail is drawn node by node [m]: a run of nodes flat to 1 µm is
/// drawn through its ends, so the rail costs the nodes under the train and its wake, not the
/// track's length (`default_20spans_fe`: 19.7 kB a snapshot on 5201 nodes, the estimate with
/// the train's 200 m and this wake 21 kB).
pub const RAIL_WAKE_M: f64 = 100.0;

/// The factor on a snapshot's bytes when snapshots are [`SPARSE_SNAPSHOT_S`] or more apart:
/// a chunk's consecutive snapshots are compressed together, and far apart in time they differ
/// more (the costs above were measured at 100 Hz). Measured on `line_10km` at 2 Hz (`ctsim
/// run line_10km`, 142.9 s, 286 snapshots): 37.6 kB a snapshot (the catenary 18.7 kB, the rail
/// 11.3 kB, the train 7.6 kB, each found by dropping its entities with `rerun rrd filter`)
/// against 27.3 kB from the costs above; the rail and the train of its first 25 s at 100 Hz
/// took 8.6 and 5.0 kB a snapshot, at 5 Hz on `line_s25` 11.6 and 7.9 kB. `default_20spans_fe`
/// as budgeted (5 Hz): 24.4 MB estimated with it, 23.7 MB measured.
pub const SPARSE_SNAPSHOT_FACTOR: f64 = 1.38;

/// The display interval from which [`SPARSE_SNAPSHOT_FACTOR`] applies [s]: 5 Hz and below, the
/// lowest display rate of [`DISPLAY_RATES_HZ`] and those of [`PEAK_DISPLAY_RATES_HZ`].
pub const SPARSE_SNAPSHOT_S: f64 = 0.2;

/// The estimated size of a saved recording per level [bytes].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FileSize {
    /// `--record full`: the 3D scene, the series and the events.
    pub full: f64,
    /// `--record plots`: the series and the events.
    pub plots: f64,
    /// `--record summary`: the scenario, the summary and the properties.
    pub summary: f64,
    /// Snapshots of the 3D scene in a full recording.
    pub snapshots: u64,
    /// Rows of all time series.
    pub series_rows: u64,
}

impl FileSize {
    /// The size of `content` [bytes].
    pub fn of(&self, content: RecordContent) -> f64 {
        match content {
            RecordContent::Full => self.full,
            RecordContent::Plots => self.plots,
            RecordContent::Summary => self.summary,
        }
    }
}

/// The estimated size of the recording of `p` with `rates` and a snapshot every
/// `snapshot_every` steps.
pub fn estimate(
    p: &SimulationParams,
    scenario_text: &str,
    rates: &SeriesRates,
    snapshot_every: u64,
) -> FileSize {
    let tt = &p.train_track;
    let steps = p.steps_for(p.duration());
    // A rate of 0: the series is not recorded.
    let rows = |every: u64| steps.checked_div(every).map_or(0, |n| n + 1);
    // A series kept by its peaks: at most two rows per block.
    let peak_rows = |every: u64, block: u64| peak_rows(rows(every), block);
    let pantographs = tt.train.pantographs.len() as u64;
    let mut carriers: Vec<usize> = tt.train.pantographs.iter().map(|m| m.unit).collect();
    carriers.sort_unstable();
    carriers.dedup();

    let mut series_rows = pantographs
        * (rows(rates.base_displacement)
            + rows(rates.base_velocity)
            + rows(rates.base_acceleration));
    if p.track_dynamics {
        let axles = (carriers.len() * WHEELSETS) as u64;
        series_rows += axles
            * (peak_rows(rates.wheel_rail_force, rates.wheel_rail_force_block)
                + rows(rates.rail_deflection));
    }
    let mut arms = 0;
    let mut wire_points = 0.0;
    let mut one_time_points = 0.0;
    let line = p.catenary.as_ref().filter(|c| c.params.line.len() >= 2);
    if let Some(c) = line {
        let l = line_estimate(p, c, rates, snapshot_every, steps);
        arms = l.arms;
        series_rows += l.series_rows;
        wire_points = l.wire_points;
        one_time_points = l.one_time_points;
    } else if let Some(c) = &p.catenary {
        let cp = &c.params;
        let (from, to) = c.evaluation;
        arms = (1..cp.spans)
            .map(|i| i as f64 * cp.span_length)
            .filter(|&x| x >= from - 1e-9 && x <= to + 1e-9)
            .count();
        series_rows += pantographs * peak_rows(rates.contact_force, rates.contact_force_block)
            + arms as u64 * peak_rows(rates.uplift, rates.uplift_block);
        // Each pantograph's chain: one displacement series per mass.
        let masses: u64 = (0..tt.train.pantographs.len())
            .map(|i| c.pantograph_params(i).n_masses as u64)
            .sum();
        series_rows += masses * rows(rates.mass_displacement);
        if rates.acceleration > 0 {
            let points = window_points(cp, from, to).len() as u64 + 2 * pantographs;
            series_rows += points * rows(rates.acceleration);
        }
        let length = cp.spans as f64 * cp.span_length;
        let samples = (length / p.wire_sample_spacing).ceil() + 1.0;
        let droppers = (cp.spans * cp.droppers.positions.len()) as f64;
        wire_points = 2.0 * samples + 2.0 * droppers;
    }

    let summary = SUMMARY_BYTES + SUMMARY_BYTES_PER_ARM * arms as f64 + scenario_text.len() as f64;
    let plots = summary + SERIES_ROW_BYTES * series_rows as f64;
    let snapshots = steps / snapshot_every.max(1) + 1;
    let rail_nodes = if p.track_dynamics {
        let train = tt.train.units as f64 * tt.train.vehicle.car_length;
        let nodes = (tt.track.length / tt.track.element_length).round() + 1.0;
        nodes.min(((train + RAIL_WAKE_M) / tt.track.element_length).round() + 1.0)
    } else {
        0.0
    };
    let sparse = if snapshot_every as f64 * tt.dt >= SPARSE_SNAPSHOT_S - 1e-9 {
        SPARSE_SNAPSHOT_FACTOR
    } else {
        1.0
    };
    let snapshot = sparse
        * (SNAPSHOT_BYTES_PER_UNIT * tt.train.units as f64
            + RAIL_NODE_BYTES * rail_nodes
            + WIRE_POINT_BYTES * wire_points);
    FileSize {
        full: plots
            + STATIC_SCENE_BYTES
            + snapshot * snapshots as f64
            + WIRE_POINT_BYTES * one_time_points,
        plots,
        summary,
        snapshots,
        series_rows,
    }
}

/// Rows of a series of `samples` samples kept by its peaks in blocks of `block` samples: two
/// per block at most ([`SeriesRates::contact_force_block`]); every sample for a block of 1.
fn peak_rows(samples: u64, block: u64) -> u64 {
    if block <= 1 {
        samples
    } else {
        2 * samples.div_ceil(block)
    }
}

/// The part of a line's recording (docs/recording.md, "A line of tension sections") that
/// differs from one section's.
struct LineEstimate {
    /// Steady arms of the evaluation window.
    arms: usize,
    /// Rows of the line's own series: the uplift while its section is stepped, the forces per
    /// wire in the overlaps, the series of the pantographs' masses and the contact force.
    series_rows: u64,
    /// Wire points drawn per snapshot on average.
    wire_points: f64,
    /// Wire points drawn once: every span at step 0.
    one_time_points: f64,
}

/// [`LineEstimate`] of the line `c` of `p`: a steady arm's uplift has rows while its section
/// is stepped (from the leading pantograph's arrival to the last one's leaving); each overlap
/// the pantographs run through adds two rows a step per pantograph while they are under it; a
/// snapshot draws the spans of the window around the pantographs
/// ([`crate::recording::scene3d::LINE_WINDOW_BEHIND`], `…_AHEAD`) of every section there, and
/// the other spans of the stepped sections once per
/// [`crate::recording::scene3d::LINE_FAR_EVERY_S`] (every span taken to move, as measured on a
/// 10 km line at 300 km/h).
fn line_estimate(
    p: &SimulationParams,
    c: &crate::simulation::CatenarySetup,
    rates: &SeriesRates,
    snapshot_every: u64,
    steps: u64,
) -> LineEstimate {
    use crate::recording::scene3d::{LINE_FAR_EVERY_S, LINE_WINDOW_AHEAD, LINE_WINDOW_BEHIND};
    let tt = &p.train_track;
    let (v, dt) = (tt.train.speed, tt.dt);
    let rows = |every: u64| steps.checked_div(every).map_or(0, |n| n + 1);
    let pantographs = tt.train.pantographs.len() as u64;
    let starts: Vec<f64> = p
        .geometry()
        .pantograph_starts()
        .into_iter()
        .map(|x| x - c.start)
        .collect();
    let last0 = starts.iter().copied().fold(f64::INFINITY, f64::min);
    let travel = v * dt * steps as f64;
    // How long [steps] the pantographs' stretch [last, lead] overlaps [a, b] during the run.
    let overlapping = |a: f64, b: f64, spread: f64| -> f64 {
        let from = (a - spread - last0).max(0.0);
        let to = (b - last0).min(travel).max(0.0);
        ((to - from).max(0.0) / (v * dt)).min(steps as f64)
    };
    // How long [steps] the pantograph starting at x is within [a, b] during the run.
    let within_one = |x: f64, a: f64, b: f64| -> f64 {
        let from = (a - x).max(0.0);
        let to = (b - x).min(travel).max(0.0);
        ((to - from).max(0.0) / (v * dt)).min(steps as f64)
    };
    let spread = p.geometry().pantograph_spread();
    let (from, to) = c.evaluation;
    let mut e = LineEstimate {
        arms: 0,
        series_rows: pantographs * peak_rows(rows(rates.contact_force), rates.contact_force_block),
        wire_points: 0.0,
        one_time_points: 0.0,
    };
    let masses: u64 = (0..tt.train.pantographs.len())
        .map(|i| c.pantograph_params(i).n_masses as u64)
        .sum();
    e.series_rows += masses * rows(rates.mass_displacement);
    let far_every = (LINE_FAR_EVERY_S / (snapshot_every as f64 * dt)).max(1.0);
    let window = LINE_WINDOW_BEHIND + spread + LINE_WINDOW_AHEAD;
    let sections = &c.params.line;
    for (k, s) in sections.iter().enumerate() {
        let stepped = overlapping(s.start(), s.end(), spread);
        let arms = s.supports[1..s.supports.len() - 1]
            .iter()
            .filter(|&&x| x >= from - 1e-9 && x <= to + 1e-9)
            .count();
        e.arms += arms;
        if let Some(n) = (stepped as u64).checked_div(rates.uplift) {
            e.series_rows += arms as u64 * peak_rows(n + 1, rates.uplift_block);
        }
        if let Some(next) = sections.get(k + 1) {
            if s.end() > next.start() && rates.contact_force > 0 {
                // Each pantograph's two wires while it is under both (the leading one may
                // pass an overlap that the last does not reach within the run).
                for &x in &starts {
                    let under = within_one(x, next.start(), s.end());
                    let samples = under as u64 / rates.contact_force;
                    e.series_rows += 2 * peak_rows(samples, rates.contact_force_block);
                }
            }
        }
        // Points of a span: both wires' samples and the droppers' ends.
        let points = 2.0 * (s.length() / p.wire_sample_spacing + s.spans() as f64)
            + 2.0 * s.dropper_count() as f64;
        let per_metre = points / s.length();
        e.one_time_points += points;
        if stepped > 0.0 {
            let share = stepped / steps.max(1) as f64;
            let near = window.min(s.length()) * per_metre;
            let far = (s.length() - window).max(0.0) * per_metre / far_every;
            e.wire_points += share * (near + far);
        }
    }
    e
}

/// What `ctsim run` records within a file-size budget: the display rate (snapshot every how
/// many steps) and the series rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Budgeted {
    /// A snapshot every this many steps.
    pub snapshot_every: u64,
    /// The series rates; with [`SeriesRates::contact_force_block`] > 1 the series kept by their
    /// peaks ([`PEAK_BLOCKS`]).
    pub rates: SeriesRates,
    /// The series other than the contact force at every how many times their rate (1: as
    /// given).
    pub series_factor: u64,
    /// The estimate with these.
    pub size: FileSize,
}

/// The display rates tried, highest first, when a full recording would exceed its budget
/// [Hz]: the 3D view stays fluid down to 10 Hz of simulated time.
pub const DISPLAY_RATES_HZ: [f64; 6] = [50.0, 40.0, 25.0, 20.0, 10.0, 5.0];

/// The factors tried on the rates of the series other than the contact force once the display
/// rate is at its lowest (the contact force stays at its rate, every step by default).
pub const SERIES_FACTORS: [u64; 7] = [1, 2, 3, 4, 5, 8, 10];

/// The blocks tried, smallest first, when even the lowest display rate and the largest series
/// factor above do not fit: the contact force (and a line's forces per wire) as the minimum
/// and maximum of every m of its samples (m steps at the default rate: two rows per block at
/// most, so 5 already halves it), and the wheel–rail forces as those of every m of their
/// scaled samples ([`SeriesRates::contact_force_block`]). 500 steps are 50 ms at
/// dt = 1e-4 s, 3.5 m at 250 km/h: the envelope of a whole line at one point per pixel.
pub const PEAK_BLOCKS: [u64; 7] = [5, 10, 20, 50, 100, 200, 500];

/// The factors tried with each of [`PEAK_BLOCKS`] on the series other than the contact force:
/// [`SERIES_FACTORS`]'s largest, then twice that (the slowest series then still have about 2
/// samples per period of their highest significant frequency, docs/recording.md, "Rates of the
/// time series").
pub const PEAK_SERIES_FACTORS: [u64; 2] = [10, 20];

/// The display rates tried with each of [`PEAK_BLOCKS`] and [`PEAK_SERIES_FACTORS`], highest
/// first [Hz]: [`DISPLAY_RATES_HZ`]'s lowest, then a 3D view that shows where the train is
/// along a long line rather than its motion.
pub const PEAK_DISPLAY_RATES_HZ: [f64; 3] = [5.0, 2.0, 1.0];

/// The block of the steady arms' uplift once the series are kept by their peaks: its minimum
/// and maximum of every two samples at its scaled rate, as many rows as one in two would
/// take at most, none of its peaks lost (its f99.9 of 20 Hz is sampled at 50 Hz or less
/// there).
pub const UPLIFT_PEAK_BLOCK: u64 = 2;

/// The highest display rate, then the smallest factor on the series other than the contact
/// force, with which a full recording of `p` is estimated within `max_bytes`; when none fits,
/// the smallest of [`PEAK_BLOCKS`] on the series kept by their peaks, then the smallest of
/// [`PEAK_SERIES_FACTORS`], then the highest of [`PEAK_DISPLAY_RATES_HZ`]. The scenario's own
/// rates if they fit; `None` if nothing tried fits ([`least`] is the last tried).
pub fn within(
    p: &SimulationParams,
    scenario_text: &str,
    rates: &SeriesRates,
    max_bytes: f64,
) -> Option<Budgeted> {
    candidates(p, rates)
        .into_iter()
        .map(|(every, rates, factor)| Budgeted {
            snapshot_every: every,
            rates,
            series_factor: factor,
            size: estimate(p, scenario_text, &rates, every),
        })
        .find(|b| b.size.full <= max_bytes)
}

/// The smallest recording [`within`] tries: the largest block, series factor and the lowest
/// display rate.
pub fn least(p: &SimulationParams, scenario_text: &str, rates: &SeriesRates) -> Budgeted {
    let (every, rates, factor) = candidates(p, rates)
        .pop()
        .expect("the budget tries at least the scenario's rates");
    Budgeted {
        snapshot_every: every,
        rates,
        series_factor: factor,
        size: estimate(p, scenario_text, &rates, every),
    }
}

/// The (snapshot every, rates, series factor) that [`within`] tries, in its order.
fn candidates(p: &SimulationParams, rates: &SeriesRates) -> Vec<(u64, SeriesRates, u64)> {
    let dt = p.train_track.dt;
    let own = p.snapshot_every().max(1);
    let everies = |rates_hz: &[f64], from: u64| {
        let mut everies = vec![from];
        for &hz in rates_hz {
            let every = ((1.0 / (hz * dt)).round() as u64).max(1);
            if every > *everies.last().unwrap_or(&from) {
                everies.push(every);
            }
        }
        everies
    };
    let first = everies(&DISPLAY_RATES_HZ, own);
    let mut out = Vec::new();
    for factor in SERIES_FACTORS {
        let scaled = scale(rates, factor);
        out.extend(first.iter().map(|&every| (every, scaled, factor)));
    }
    let lowest = *first.last().unwrap_or(&own);
    let second = everies(&PEAK_DISPLAY_RATES_HZ, lowest);
    for block in PEAK_BLOCKS {
        for factor in PEAK_SERIES_FACTORS {
            let peaks = SeriesRates {
                contact_force_block: block,
                wheel_rail_force_block: block,
                uplift_block: UPLIFT_PEAK_BLOCK,
                ..scale(rates, factor)
            };
            out.extend(second.iter().map(|&every| (every, peaks, factor)));
        }
    }
    out
}

/// `rates` with every series but the contact force recorded `factor` times less often.
fn scale(rates: &SeriesRates, factor: u64) -> SeriesRates {
    let s = |every: u64| every * factor;
    SeriesRates {
        contact_force: rates.contact_force,
        uplift: s(rates.uplift),
        base_displacement: s(rates.base_displacement),
        base_velocity: s(rates.base_velocity),
        base_acceleration: s(rates.base_acceleration),
        wheel_rail_force: s(rates.wheel_rail_force),
        rail_deflection: s(rates.rail_deflection),
        acceleration: s(rates.acceleration),
        mass_displacement: s(rates.mass_displacement),
        ..*rates
    }
}
