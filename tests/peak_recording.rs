//! Series kept by their peaks (docs/recording.md, "Within 25 MB by default"): when even the
//! lowest rates of `ctsim run`'s file-size budget do not fit, the contact force (and a line's
//! forces per wire), the wheel–rail forces and the steady arms' uplift are recorded as the
//! minimum and maximum of every block of m samples. Checked here: the rows are exactly the
//! block extremes of the same run recorded at every sample, the statistics do not change, the
//! budget turns to it only when the scaled series are not enough, and the estimate of a coupled
//! line of tension sections against its measured file.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use ctsim::catenary::{
    CatenaryMethod, CatenaryParams, FeParams, PantographParams, SectionEnds, SectionGeometry,
};
use ctsim::recording::reader::{self, Series};
use ctsim::recording::{paths, RecorderConfig, SeriesRates, Sink};
use ctsim::scenario::{self, file_size, BUILTINS};
use ctsim::simulation::{CatenarySetup, EndCondition, Simulation, SimulationParams};
use ctsim::train_track::params::{
    DiscontinuityType, PantographMount, Suspension, TrainTrackParams,
};

/// Two sections of 5 spans of 60 m overlapping over three spans (120–300 m), as
/// tests/line_recording.rs builds them: the out-running wire rising by 0.5 m to its anchor.
fn two_sections() -> Vec<SectionGeometry> {
    (0..2)
        .map(|i| {
            let p = CatenaryParams {
                spans: 5,
                ..CatenaryParams::default()
            };
            let mut s = SectionGeometry::from_params(&p);
            for x in &mut s.supports {
                *x += i as f64 * 120.0;
            }
            if i == 0 {
                *s.contact_height.last_mut().unwrap() += 0.5;
            } else {
                s.contact_height[0] += 0.5;
            }
            s.ends = SectionEnds::BalanceWeight;
            s
        })
        .collect()
}

/// A coupled run (subsystem B stepped, so the wheel–rail series are recorded) of two pantographs over the
/// leading bogies of units 1 and 2 at 100 m/s through the two sections, for `duration` [s].
fn coupled_line(name: &str, duration: f64) -> SimulationParams {
    let sections = two_sections();
    let length = sections.last().unwrap().end();
    let mut tt = TrainTrackParams::paper(DiscontinuityType::Type1, 100.0, Suspension::TwoStage);
    tt.track.length = length + 60.0;
    tt.track.segments[1].start = 0.5 * tt.track.length;
    tt.train.units = 2;
    let offset = tt.train.vehicle.bogie_half_spacing;
    tt.train.pantographs = (0..2)
        .map(|unit| PantographMount {
            unit,
            offset_from_body_centre: offset,
        })
        .collect();
    SimulationParams {
        name: name.into(),
        train_track: tt,
        track_dynamics: true,
        catenary: Some(CatenarySetup {
            params: CatenaryParams {
                method: CatenaryMethod::Fe(FeParams {
                    element_length: 0.5,
                    ..FeParams::default()
                }),
                line: sections,
                ..CatenaryParams::default()
            },
            pantograph: PantographParams::default(),
            per_pantograph: Vec::new(),
            start: 0.0,
            evaluation: (30.0, length - 30.0),
        }),
        end: EndCondition::Duration(duration),
        display_rate: 100.0,
        wire_sample_spacing: 2.0,
        two_way_coupling: false,
    }
}

/// Runs `p` with `rates`, saves its full recording; returns the file and the run's report.
fn record(
    p: &SimulationParams,
    rates: SeriesRates,
    tag: &str,
) -> (PathBuf, ctsim::runner::RunReport) {
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("ctsim-peaks-{tag}.rrd"));
    let report = ctsim::runner::execute(
        Simulation::new(p).expect("valid"),
        &format!("name = \"{}\"\n", p.name),
        Arc::new(AtomicBool::new(false)),
        &ctsim::runner::RunOptions {
            sink: Some(Sink::Save(path.clone())),
            recorder: RecorderConfig {
                series_rates: rates,
                ..RecorderConfig::default()
            },
            ..ctsim::runner::RunOptions::default()
        },
        |_| {},
    )
    .expect("run succeeds");
    (path, report)
}

/// A row of a series: (step, value).
type Row = (i64, f64);

/// The rows that keeping `full` (a series at every sample of its rate `every`) by its peaks in
/// blocks of `block` samples gives: per block of steps `[k·n, (k + 1)·n)`, n = every × block,
/// the first sample of its minimum and of its maximum, in time order, once if the same;
/// with `skip_repeats` a row repeating the last row's value (bit for bit) left out.
fn block_extremes(
    full: &[(i64, f64)],
    every: u64,
    block: u64,
    skip_repeats: bool,
) -> Vec<(i64, f64)> {
    let n = (every * block) as i64;
    // Block index → (first sample of the minimum, first sample of the maximum).
    let mut blocks: BTreeMap<i64, (Row, Row)> = BTreeMap::new();
    for &(step, v) in full {
        blocks
            .entry(step.div_euclid(n))
            .and_modify(|(lo, hi)| {
                if v.total_cmp(&lo.1).is_lt() {
                    *lo = (step, v);
                }
                if v.total_cmp(&hi.1).is_gt() {
                    *hi = (step, v);
                }
            })
            .or_insert(((step, v), (step, v)));
    }
    let mut out: Vec<(i64, f64)> = Vec::new();
    let mut last: Option<u64> = None;
    for (lo, hi) in blocks.into_values() {
        let (a, b) = if lo.0 <= hi.0 { (lo, hi) } else { (hi, lo) };
        for s in [a, b] {
            if out.last().is_some_and(|l| l.0 == s.0) {
                continue;
            }
            if skip_repeats && last == Some(s.1.to_bits()) {
                continue;
            }
            last = Some(s.1.to_bits());
            out.push(s);
        }
    }
    out
}

fn pairs(s: &Series) -> Vec<(i64, f64)> {
    s.step
        .iter()
        .copied()
        .zip(s.values.iter().copied())
        .collect()
}

/// A line's uplift at every step of its rate `every` up to `last`, from its rows (a row only
/// where it changed): each value held until the next row.
fn held(rows: &[(i64, f64)], every: i64, last: i64) -> Vec<(i64, f64)> {
    let mut out = Vec::new();
    let mut i = 0;
    let mut value = None;
    for step in (0..=last).step_by(every as usize) {
        while i < rows.len() && rows[i].0 <= step {
            value = Some(rows[i].1);
            i += 1;
        }
        if let Some(v) = value {
            out.push((step, v));
        }
    }
    out
}

/// (a) The same run recorded twice, at every sample and kept by its peaks, read back with the
/// project's reader: every decimated series holds exactly the block extremes of the full one
/// (the contact forces, a line's forces per wire in the overlap, the wheel–rail forces, the
/// uplift per section), the other series are unchanged, the statistics are the same, and each
/// block takes at most two rows. (c) The estimate of this coupled line of tension sections
/// against its measured file.
#[test]
fn peaks_are_the_block_extremes_of_the_full_run_and_the_estimate_holds() {
    let p = coupled_line("peaks_line", 2.5);
    let full_rates = SeriesRates::DEFAULT;
    let peak_rates = SeriesRates {
        contact_force_block: 20,
        wheel_rail_force_block: 50,
        uplift_block: 4,
        ..SeriesRates::DEFAULT
    };
    let (full_path, full_report) = record(&p, full_rates, "full");
    let (peak_path, peak_report) = record(&p, peak_rates, "peaks");
    let full = reader::read(&full_path).expect("reads");
    let peaks = reader::read(&peak_path).expect("reads");

    // Statistics from every step, whatever the recording keeps.
    assert_eq!(
        full_report.summary.pantographs,
        peak_report.summary.pantographs
    );
    assert_eq!(
        full_report.summary.steady_arms,
        peak_report.summary.steady_arms
    );
    assert_eq!(
        full_report.summary.wheel_rail,
        peak_report.summary.wheel_rail
    );

    let last_step = p.steps_for(p.duration()) as i64;
    let mut checked = BTreeMap::<&str, usize>::new();
    assert_eq!(
        full.series.keys().collect::<Vec<_>>(),
        peaks.series.keys().collect::<Vec<_>>()
    );
    for (path, f) in &full.series {
        let d = &peaks.series[path];
        let (Some(every), Some(block)) = (full_rates.of(path), peak_rates.block_of(path)) else {
            // Not a series of the rates (the contact-loss marks): as recorded at every sample.
            assert_eq!(pairs(f), pairs(d), "{path}");
            continue;
        };
        let kind = if path.contains("/overlap_") {
            "force per wire"
        } else if path.starts_with(paths::PLOTS_CONTACT_FORCE) {
            "contact force"
        } else if path.starts_with(paths::PLOTS_UPLIFT) {
            "uplift"
        } else if path.ends_with("/contact_force") {
            "wheel–rail force"
        } else {
            "other"
        };
        if block == 1 {
            assert_eq!(pairs(f), pairs(d), "{path}");
            *checked.entry(kind).or_default() += 1;
            continue;
        }
        let is_line_uplift = path.starts_with(paths::PLOTS_UPLIFT);
        let samples = if is_line_uplift {
            held(&pairs(f), every as i64, last_step)
        } else {
            pairs(f)
        };
        let expected = block_extremes(&samples, every, block, is_line_uplift);
        assert_eq!(pairs(d), expected, "{path}");
        // Exact samples of the full series at their own steps, at most two a block.
        let blocks = samples.len().div_ceil(block as usize) + 1;
        assert!(d.step.len() <= 2 * blocks, "{path}: {} rows", d.step.len());
        if kind == "contact force" {
            assert!(d.step.len() * 4 < f.step.len(), "{path} is decimated");
            // The extremes of the whole run are kept.
            let max = |s: &Series| s.values.iter().copied().fold(f64::MIN, f64::max);
            let min = |s: &Series| s.values.iter().copied().fold(f64::MAX, f64::min);
            assert_eq!(max(d), max(f), "{path}");
            assert_eq!(min(d), min(f), "{path}");
        }
        *checked.entry(kind).or_default() += 1;
    }
    println!("series checked: {checked:?}");
    for kind in [
        "contact force",
        "force per wire",
        "uplift",
        "wheel–rail force",
        "other",
    ] {
        assert!(
            checked.get(kind).copied().unwrap_or(0) > 0,
            "no {kind} series"
        );
    }
    // The blocks are said in the inputs.
    assert_eq!(
        peaks.property_number("inputs", "contact_force_block_steps"),
        Some(20.0)
    );
    assert_eq!(
        peaks.property_number("inputs", "wheel_rail_force_block_steps"),
        Some(50.0)
    );
    assert_eq!(
        peaks.property_number("inputs", "uplift_block_steps"),
        Some(80.0)
    );
    assert_eq!(
        full.property_number("inputs", "contact_force_block_steps"),
        None
    );

    // (c) The estimate against the files: within −10 % and +20 % (docs/recording.md gives
    // −3 % … +28 % for the built-ins; measured here +8.6 % at every sample, +7.4 % kept by the
    // peaks); the series' rows no more than 2 % above the estimate (two a block is an upper
    // bound) and at least half of it (measured 0.997 and 0.975 of it).
    for (path, rates, report) in [
        (&full_path, full_rates, &full_report),
        (&peak_path, peak_rates, &peak_report),
    ] {
        let bytes = std::fs::metadata(path).unwrap().len() as f64;
        let e = file_size::estimate(
            &p,
            &format!("name = \"{}\"\n", p.name),
            &rates,
            p.snapshot_every(),
        );
        let rows: u64 = report.recorder.series_rows.iter().map(|(_, n)| n).sum();
        println!(
            "{}: {:.3} MB measured, {:.3} MB estimated ({:+.1} %); {rows} series rows, {} estimated",
            path.display(),
            bytes / 1e6,
            e.full / 1e6,
            100.0 * (e.full / bytes - 1.0),
            e.series_rows
        );
        let error = e.full / bytes - 1.0;
        assert!((-0.10..=0.20).contains(&error), "{} vs {bytes}", e.full);
        let ratio = rows as f64 / e.series_rows as f64;
        assert!(
            (0.5..=1.02).contains(&ratio),
            "rows {rows} vs {}",
            e.series_rows
        );
    }
    std::fs::remove_file(&full_path).ok();
    std::fs::remove_file(&peak_path).ok();
}

/// (b) `ctsim run`'s budget turns to the series kept by their peaks only when the scaled
/// series at the lowest display rate do not fit, takes the smallest block that fits, and its
/// estimate is within the budget; every built-in that fits with the scaled series keeps every
/// sample (their recordings do not change).
#[test]
fn the_budget_keeps_peaks_only_when_the_scaled_series_do_not_fit() {
    let budget = 25e6;
    let rates = SeriesRates::DEFAULT;
    let stage_one_least = |p: &SimulationParams, text: &str| {
        let factor = *file_size::SERIES_FACTORS.last().unwrap();
        let scaled = SeriesRates {
            uplift: factor * rates.uplift,
            base_displacement: factor * rates.base_displacement,
            base_velocity: factor * rates.base_velocity,
            base_acceleration: factor * rates.base_acceleration,
            mass_displacement: factor * rates.mass_displacement,
            wheel_rail_force: factor * rates.wheel_rail_force,
            rail_deflection: factor * rates.rail_deflection,
            ..rates
        };
        let lowest = file_size::DISPLAY_RATES_HZ.last().unwrap();
        let every = ((1.0 / (lowest * p.train_track.dt)).round() as u64).max(p.snapshot_every());
        file_size::estimate(p, text, &scaled, every).full
    };
    let mut decimated = Vec::new();
    for b in BUILTINS {
        let s = scenario::load_builtin(b).unwrap();
        let own = file_size::estimate(&s.params, &s.text, &rates, s.params.snapshot_every());
        if own.full <= budget {
            continue;
        }
        let chosen = file_size::within(&s.params, &s.text, &rates, budget)
            .unwrap_or_else(|| panic!("{}: nothing fits", b.name));
        assert!(chosen.size.full <= budget, "{}", b.name);
        let fits_scaled = stage_one_least(&s.params, &s.text) <= budget;
        assert_eq!(
            chosen.rates.contact_force_block > 1,
            !fits_scaled,
            "{}: {chosen:?}",
            b.name
        );
        if chosen.rates.contact_force_block == 1 {
            assert_eq!(chosen.rates.wheel_rail_force_block, 1, "{}", b.name);
            assert_eq!(chosen.rates.uplift_block, 1, "{}", b.name);
            continue;
        }
        // The smallest block: none smaller fits with any series factor or display rate.
        let m = chosen.rates.contact_force_block;
        for &smaller in file_size::PEAK_BLOCKS.iter().filter(|&&k| k < m) {
            for factor in file_size::PEAK_SERIES_FACTORS {
                for hz in file_size::PEAK_DISPLAY_RATES_HZ {
                    let every = (1.0 / (hz * s.params.train_track.dt)).round() as u64;
                    let r = SeriesRates {
                        contact_force_block: smaller,
                        wheel_rail_force_block: smaller,
                        uplift_block: file_size::UPLIFT_PEAK_BLOCK,
                        uplift: factor * rates.uplift,
                        base_displacement: factor * rates.base_displacement,
                        base_velocity: factor * rates.base_velocity,
                        base_acceleration: factor * rates.base_acceleration,
                        mass_displacement: factor * rates.mass_displacement,
                        wheel_rail_force: factor * rates.wheel_rail_force,
                        rail_deflection: factor * rates.rail_deflection,
                        ..rates
                    };
                    let e = file_size::estimate(&s.params, &s.text, &r, every);
                    assert!(e.full > budget, "{}: block {smaller} fits", b.name);
                }
            }
        }
        decimated.push((b.name, m, chosen.series_factor, chosen.snapshot_every));
    }
    println!("kept by their peaks within 25 MB: {decimated:?}");
    // The long line is one of them; default_20spans_fe fits with its scaled series.
    assert!(
        decimated.iter().any(|d| d.0 == "line_10km"),
        "{decimated:?}"
    );
    assert!(!decimated.iter().any(|d| d.0 == "default_20spans_fe"));
    // The default fits at its own rates: every sample kept.
    let d = scenario::load("default").unwrap();
    let own = file_size::estimate(&d.params, &d.text, &rates, d.params.snapshot_every());
    assert!(own.full <= budget);
}

/// (d) The default scenario's recording keeps every sample: each series has a row at every step
/// of its rate (the contact force and the wheel–rail forces at every step), and the inputs name
/// no block; its estimate fits the default budget, so `ctsim run` records it at its own rates.
#[test]
fn the_default_recording_keeps_every_sample() {
    let s = scenario::load("default")
        .unwrap()
        .with_duration(0.5, "the test")
        .unwrap();
    let (path, _) = record(&s.params, SeriesRates::DEFAULT, "default");
    let file = reader::read(&path).expect("reads");
    let steps = s.params.steps_for(s.params.duration());
    let mut series = 0;
    for (name, f) in &file.series {
        let Some(every) = SeriesRates::DEFAULT.of(name) else {
            continue;
        };
        assert_eq!(SeriesRates::DEFAULT.block_of(name), Some(1), "{name}");
        let expected: Vec<i64> = (0..=steps)
            .step_by(every as usize)
            .map(|k| k as i64)
            .collect();
        assert_eq!(f.step, expected, "{name}");
        series += 1;
    }
    assert!(series >= 10, "{series} series");
    for key in [
        "contact_force_block_steps",
        "wheel_rail_force_block_steps",
        "uplift_block_steps",
    ] {
        assert_eq!(file.property_number("inputs", key), None, "{key}");
    }
    let d = scenario::load("default").unwrap();
    let own = file_size::estimate(
        &d.params,
        &d.text,
        &SeriesRates::DEFAULT,
        d.params.snapshot_every(),
    );
    assert!(own.full <= 25e6);
    std::fs::remove_file(&path).ok();
}
