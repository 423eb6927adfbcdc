//! The recording of a line of tension sections (docs/recording.md, "A line of tension
//! sections"): every section drawn span by span from its own coordinates at its own stagger,
//! the overlaps' two wires side by side, a span drawn again only when it moves, the steady arms'
//! uplift per section and each pantograph's force on each wire of an overlap.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use common::decode::{chunks, decode};
use ctsim::catenary::{
    CatenaryMethod, CatenaryParams, FeParams, PantographParams, SectionEnds, SectionGeometry,
};
use ctsim::recording::scene3d::section_y;
use ctsim::recording::{paths, RecorderConfig, Sink};
use ctsim::simulation::{CatenarySetup, EndCondition, Simulation, SimulationParams};
use ctsim::train_track::params::{
    DiscontinuityType, PantographMount, Suspension, TrainTrackParams,
};
use rerun::external::arrow::array::{Array, AsArray};
use rerun::external::arrow::datatypes::Float32Type;

/// A section of `spans` spans of 60 m from `start`, the EN 50318 droppers, level supports
/// (as tests/line_catenary.rs builds them).
fn section(start: f64, spans: usize) -> SectionGeometry {
    let p = CatenaryParams {
        spans,
        ..CatenaryParams::default()
    };
    let mut s = SectionGeometry::from_params(&p);
    for x in &mut s.supports {
        *x += start;
    }
    s
}

/// `n` sections of `spans` spans, each overlapping the next over three spans, every
/// out-running wire rising by `rise` over its last span to its anchor and every in-running one
/// falling from `rise` over its first (tests/line_catenary.rs's `overlap_pair` for n = 2,
/// spans = 5).
fn line(n: usize, spans: usize, rise: f64) -> Vec<SectionGeometry> {
    (0..n)
        .map(|i| {
            let mut s = section(i as f64 * (spans - 3) as f64 * 60.0, spans);
            if i + 1 < n {
                *s.contact_height.last_mut().unwrap() += rise;
            }
            if i > 0 {
                s.contact_height[0] += rise;
            }
            s.ends = SectionEnds::BalanceWeight;
            s
        })
        .collect()
}

/// A catenary-only run (immovable bases) of two pantographs, over the leading bogies of units
/// 1 and 2, at 100 m/s through `sections`, for `duration` [s] (or until the leading one leaves
/// the line).
fn params(name: &str, sections: Vec<SectionGeometry>, duration: Option<f64>) -> SimulationParams {
    let length = sections.last().unwrap().end();
    let mut tt = TrainTrackParams::paper(DiscontinuityType::Type1, 100.0, Suspension::TwoStage);
    tt.track.length = length + 60.0;
    tt.track.segments[1].start = 0.5 * tt.track.length;
    tt.train.units = 2;
    let offset = tt.train.vehicle.bogie_half_spacing;
    tt.train.pantographs = vec![
        PantographMount {
            unit: 0,
            offset_from_body_centre: offset,
        },
        PantographMount {
            unit: 1,
            offset_from_body_centre: offset,
        },
    ];
    SimulationParams {
        name: name.into(),
        train_track: tt,
        track_dynamics: false,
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
        end: duration.map_or(
            EndCondition::PantographLeavesSection,
            EndCondition::Duration,
        ),
        display_rate: 100.0,
        wire_sample_spacing: 2.0,
        two_way_coupling: false,
    }
}

fn rrd_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("ctsim-line-{name}.rrd"))
}

/// Runs `p` and saves its full recording; returns the path and the number of snapshots.
fn record(p: &SimulationParams) -> (PathBuf, u64) {
    let path = rrd_path(&p.name);
    let sim = Simulation::new(p).expect("valid");
    let report = ctsim::runner::execute(
        sim,
        &format!("name = \"{}\"\n", p.name),
        Arc::new(AtomicBool::new(false)),
        &ctsim::runner::RunOptions {
            sink: Some(Sink::Save(path.clone())),
            recorder: RecorderConfig::default(),
            ..ctsim::runner::RunOptions::default()
        },
        |_| {},
    )
    .expect("run succeeds");
    (path, report.recorder.snapshots)
}

/// Every temporal row of the component `component` of every entity whose path starts with
/// `prefix`: entity → (step, the row's f32 and f64 values flattened), in file order.
fn rows(path: &Path, prefix: &str, component: &str) -> BTreeMap<String, Vec<(i64, Vec<f64>)>> {
    let (recording, _) = chunks(path);
    let mut out: BTreeMap<String, Vec<(i64, Vec<f64>)>> = BTreeMap::new();
    for chunk in recording {
        let entity = chunk.entity_path().to_string();
        let entity = entity.trim_start_matches('/').to_owned();
        if chunk.is_static() || !entity.starts_with(prefix) {
            continue;
        }
        let steps = chunk.timelines()[&"step".into()].times_raw().to_vec();
        for (descriptor, column) in chunk.components().iter() {
            if descriptor.as_str() != component {
                continue;
            }
            let list = &column.list_array;
            for (row, &step) in steps.iter().enumerate() {
                if list.is_null(row) {
                    continue;
                }
                out.entry(entity.clone())
                    .or_default()
                    .push((step, flatten(list.value(row).as_ref())));
            }
        }
    }
    out
}

/// The numbers of an arrow array of (nested lists of) f32 or f64.
fn flatten(a: &dyn Array) -> Vec<f64> {
    if let Some(l) = a.as_list_opt::<i32>() {
        return flatten(l.values().as_ref());
    }
    if let Some(l) = a.as_fixed_size_list_opt() {
        return flatten(l.values().as_ref());
    }
    if let Some(f) = a.as_primitive_opt::<Float32Type>() {
        return f.values().iter().map(|&v| f64::from(v)).collect();
    }
    a.as_primitive::<rerun::external::arrow::datatypes::Float64Type>()
        .values()
        .to_vec()
}

/// A two-section line with an overlap over three spans (120–300 m), two pantographs running
/// through it: each section is drawn span by span at its own stagger, both wires of the
/// overlap side by side, the out-running one up at its raised anchor; a section is drawn
/// again only while it is stepped; the steady arms' uplift is grouped by section; and each
/// pantograph's forces on the two wires of the overlap sum to its total force at every step
/// where it is under both.
#[test]
fn a_two_section_line_is_recorded_section_by_section() {
    let rise = 0.5;
    let p = params("two_sections", line(2, 5, rise), None);
    let (path, snapshots) = record(&p);
    let d = decode(&path);
    let strips = rows(&path, "world/catenary", "LineStrips3D:strips");
    // No one-section wires; every span of both sections drawn.
    for e in ["contact_wire", "messenger", "droppers"] {
        assert!(!d.entities.contains(&format!("world/catenary/{e}")), "{e}");
    }
    for s in 0..2 {
        for j in 0..5 {
            for part in paths::SpanPart::ALL {
                let e = paths::section_span(s, j, part);
                let r = strips.get(&e).unwrap_or_else(|| panic!("{e} drawn"));
                assert_eq!(r[0].0, 0, "{e} is drawn at step 0");
                // x, y, z triples: every point at the section's stagger.
                for (_, xyz) in r {
                    assert!(
                        xyz.chunks(3).all(|q| q[1] == section_y(s) as f32 as f64),
                        "{e}"
                    );
                }
            }
        }
    }
    assert_ne!(section_y(0), section_y(1));
    // The overlap: section 1's last three spans and section 2's first three over 120–300 m,
    // both at the working height over the middle span, the out-running wire (section 1) up by
    // the rise at its anchor, the in-running one (section 2) up by it at its first anchor.
    let first = |e: String| strips[&e][0].1.clone();
    let a = first(paths::section_span(0, 4, paths::SpanPart::ContactWire));
    let b = first(paths::section_span(1, 0, paths::SpanPart::ContactWire));
    let height = ctsim::recording::scene3d::CONTACT_WIRE_HEIGHT;
    let (a_end, b_start) = (&a[a.len() - 3..], &b[..3]);
    assert!((a_end[0] - 300.0).abs() < 1e-4 && (a_end[2] - height - rise).abs() < 1e-4);
    assert!((b_start[0] - 120.0).abs() < 1e-4 && (b_start[2] - height - rise).abs() < 1e-4);
    let mid_a = first(paths::section_span(0, 3, paths::SpanPart::ContactWire));
    let mid_b = first(paths::section_span(1, 1, paths::SpanPart::ContactWire));
    assert_eq!(mid_a.len(), mid_b.len());
    for (qa, qb) in mid_a.chunks(3).zip(mid_b.chunks(3)) {
        assert_eq!(qa[0], qb[0]);
        assert!(qa[1] < qb[1]);
    }
    // Drawn only while stepped: section 2 not before the leading head reaches its first anchor
    // (120 m), section 1 not after the last head has left its last (300 m) — but for the
    // snapshot that draws the last steps.
    let sim = Simulation::new(&p).unwrap();
    let starts = sim.geometry().pantograph_starts();
    let (v, dt) = (p.train_track.train.speed, p.train_track.dt);
    let every = p.snapshot_every() as i64;
    let lead = starts.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let last = starts.iter().copied().fold(f64::INFINITY, f64::min);
    let reaches = ((120.0 - lead) / (v * dt)).floor() as i64;
    let leaves = ((300.0 - last) / (v * dt)).ceil() as i64;
    for (e, r) in &strips {
        let steps: Vec<i64> = r.iter().map(|(s, _)| *s).collect();
        if e.starts_with("world/catenary/section_2/") {
            assert!(
                steps.iter().all(|&s| s == 0 || s > reaches),
                "{e}: {steps:?}"
            );
            assert!(steps.len() > 1, "{e} moves");
        }
        if e.starts_with("world/catenary/section_1/") {
            assert!(steps.iter().all(|&s| s <= leaves + every), "{e}: {steps:?}");
        }
    }
    // Some spans stand still for a while: fewer drawings than snapshots in all.
    let drawn: usize = strips.values().map(Vec::len).sum();
    assert!(
        drawn < 30 * snapshots as usize,
        "{drawn} of {}",
        30 * snapshots
    );
    println!("{drawn} span drawings over {snapshots} snapshots of 30 span entities");

    // The uplift per section, both arms of the overlap's supports.
    for (s, x) in [(0, 60), (0, 180), (0, 240), (1, 180), (1, 240), (1, 360)] {
        let e = format!("plots/uplift/section_{}/steady_arm_{x}m", s + 1);
        assert!(d.entities.contains(&e), "{e}");
    }
    // The forces per wire: at every step where a head is under both wires, one row on each,
    // summing to the total.
    let scalars = rows(&path, "plots/contact_force", "Scalars:scalars");
    for pan in 0..2 {
        let total: BTreeMap<i64, f64> = scalars[&paths::contact_force(pan)]
            .iter()
            .map(|(s, v)| (*s, v[0]))
            .collect();
        let on = |s: usize| scalars[&paths::overlap_force(pan, 0, s)].clone();
        let (fa, fb) = (on(0), on(1));
        assert_eq!(fa.len(), fb.len());
        // The head is under both wires strictly between 120 and 300 m.
        let x0 = starts[pan];
        let expected =
            ((300.0 - x0) / (v * dt)).ceil() as i64 - ((120.0 - x0) / (v * dt)).floor() as i64 - 1;
        assert!(
            (fa.len() as i64 - expected).abs() <= 1,
            "{} vs {expected}",
            fa.len()
        );
        let (mut both, mut mid) = (0, 0);
        for ((sa, a), (sb, b)) in fa.iter().zip(&fb) {
            assert_eq!(sa, sb);
            let t = total[sa];
            assert!((a[0] + b[0] - t).abs() <= 1e-9 * t.abs(), "step {sa}");
            let x = x0 + v * dt * *sa as f64;
            if x > 195.0 && x < 225.0 {
                mid += 1;
                if a[0] > 0.0 && b[0] > 0.0 {
                    both += 1;
                }
            }
        }
        // Mid-overlap, both wires at one height: both carry there (the hand-over is shared,
        // tests/line_catenary.rs), at 100 m/s not at every step (the wires' contacts are
        // unilateral).
        println!(
            "pantograph {}: both wires carry at {both} of {mid} steps mid-overlap",
            pan + 1
        );
        assert!(mid > 0 && both > 0, "{both} of {mid}");
    }
    std::fs::remove_file(&path).ok();
}

/// The size of a line's recording grows with the sections in use, not with the line's
/// length: two lines of 3 and 6 sections (1.7 and 3.0 km), the same 3 s run in the first
/// section, differ by the longer line's one-time drawing of its other sections (the difference
/// of the two recordings of the initial state alone), not by anything per snapshot.
#[test]
fn a_long_line_records_the_sections_in_use() {
    let size = |n: usize, duration: f64| {
        let p = params(
            &format!("sections_{n}_{duration}"),
            line(n, 10, 0.5),
            Some(duration),
        );
        let (path, _) = record(&p);
        let bytes = std::fs::metadata(&path).unwrap().len() as f64;
        std::fs::remove_file(&path).ok();
        bytes
    };
    let (short, long) = (size(3, 3.0), size(6, 3.0));
    let (short0, long0) = (size(3, 0.0), size(6, 0.0));
    println!(
        "3 s: {:.3} MB (3 sections) vs {:.3} MB (6 sections), ratio {:.3}; initial state \
         alone: {:.3} vs {:.3} MB",
        short / 1e6,
        long / 1e6,
        long / short,
        short0 / 1e6,
        long0 / 1e6
    );
    let growth = long - short;
    let one_time = long0 - short0;
    assert!(
        (growth - one_time).abs() < 0.02 * short,
        "{growth} vs {one_time}"
    );
    assert!(long / short < 1.5, "{}", long / short);
}

/// The measurement behind docs/recording.md's size of a 10 km line (run by hand:
/// `cargo test --release --test line_recording -- --ignored --nocapture`): 8 sections of 24
/// spans of 60 m overlapping over 3 (10.26 km), the FE defaults, two pantographs at
/// 300 km/h, catenary only, 120 s at the default display rate (100 Hz).
#[test]
#[ignore]
fn ten_km_line_recording_size() {
    let mut p = params("line_10km", line(8, 24, 0.5), Some(120.0));
    p.train_track.train.speed = 300.0 / 3.6;
    if let Some(c) = &mut p.catenary {
        c.params.method = CatenaryMethod::Fe(FeParams::default());
    }
    let estimate = ctsim::scenario::file_size::estimate(
        &p,
        "",
        &ctsim::recording::SeriesRates::DEFAULT,
        p.snapshot_every(),
    );
    println!(
        "estimated: {:.1} MB full, {:.1} MB plots, {} series rows",
        estimate.full / 1e6,
        estimate.plots / 1e6,
        estimate.series_rows
    );
    // The least ctsim run's --max-file-mb tries: 5 Hz, the series but the contact force at
    // 1/10 of their rates.
    let d = ctsim::recording::SeriesRates::DEFAULT;
    let least = ctsim::recording::SeriesRates {
        contact_force: d.contact_force,
        uplift: 10 * d.uplift,
        base_displacement: 10 * d.base_displacement,
        base_velocity: 10 * d.base_velocity,
        base_acceleration: 10 * d.base_acceleration,
        mass_displacement: 10 * d.mass_displacement,
        wheel_rail_force: 10 * d.wheel_rail_force,
        rail_deflection: 10 * d.rail_deflection,
        acceleration: 0,
        ..d
    };
    let e = ctsim::scenario::file_size::estimate(&p, "", &least, 2000);
    println!(
        "estimated at 5 Hz and 1/10 of the series' rates: {:.1} MB full, {:.1} MB plots",
        e.full / 1e6,
        e.plots / 1e6
    );
    if std::env::var_os("CTSIM_ESTIMATE_ONLY").is_some() {
        return;
    }
    let start = std::time::Instant::now();
    let (path, snapshots) = record(&p);
    let bytes = std::fs::metadata(&path).unwrap().len() as f64;
    let d = decode(&path);
    let mut by_root: BTreeMap<String, usize> = BTreeMap::new();
    for ((e, _), n) in &d.rows {
        let root = e.split('/').take(3).collect::<Vec<_>>().join("/");
        *by_root.entry(root).or_default() += n;
    }
    println!(
        "10 km line, 120 s: {:.1} MB, {snapshots} snapshots, {:.0} s wall; rows by entity root: {by_root:?}",
        bytes / 1e6,
        start.elapsed().as_secs_f64()
    );
}
