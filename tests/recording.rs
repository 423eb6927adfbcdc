//! Recording tests: run the recorder on synthetic frames into a saved `.rrd`, decode the file
//! with Rerun's own decoder (`re_log_encoding`, as the viewer does) and check the recording
//! contract of design.md: stores, application id, entity paths, timelines, row counts, footer.

mod common;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use common::decode::decode;
use ctsim::recording::{
    open_stream, recorder_channel, spawn_recorder, RecorderConfig, RecorderMsg, RecordingError,
    Sink,
};
use rerun::StoreKind;

fn rrd_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("ctsim-recording-{name}.rrd"))
}

/// Runs the recorder on `steps` synthetic frames; with `finish`, ends with the summary,
/// otherwise just drops the sender (as on Ctrl-C or a numerical error).
fn run(name: &str, steps: u64, finish: bool) -> (PathBuf, ctsim::recording::RecorderStats) {
    run_with(name, steps, finish, RecorderConfig::default())
}

fn run_with(
    name: &str,
    steps: u64,
    finish: bool,
    config: RecorderConfig,
) -> (PathBuf, ctsim::recording::RecorderStats) {
    let path = rrd_path(name);
    let scene = common::scene(name, common::SMALL);
    let rec = open_stream(&Sink::Save(path.clone()), &scene).expect("stream opens");
    let (tx, rx) = recorder_channel();
    let recorder = spawn_recorder(
        rec,
        scene.clone(),
        common::SCENARIO_TOML.to_owned(),
        config,
        rx,
    )
    .expect("recorder starts");
    for step in 0..steps {
        tx.send(RecorderMsg::Frame(common::frame(&scene, step)))
            .expect("recorder alive");
    }
    if finish {
        tx.send(RecorderMsg::Finish(common::summary(&scene, steps)))
            .expect("recorder alive");
    }
    drop(tx);
    let stats = recorder.join().expect("recorder succeeds");
    (path, stats)
}

/// Every time series of the synthetic run (2 pantographs, 4 axles of unit 1), as the contract
/// names them.
fn all_series() -> Vec<String> {
    let mut series = Vec::new();
    for p in 1..=2 {
        for q in ["displacement", "velocity", "acceleration"] {
            series.push(format!("plots/pantograph_base/pantograph_{p}/{q}"));
        }
    }
    for a in 1..=4 {
        for q in ["contact_force", "rail_deflection"] {
            series.push(format!("plots/wheel_rail/unit_1_axle_{a}/{q}"));
        }
    }
    series
}

/// Every entity of the 3D scene of the synthetic run (2 units, 2 pantographs).
fn all_scene_entities() -> Vec<String> {
    let mut entities = vec![
        "world/track/rail".to_owned(),
        "world/pantograph_1/frame".to_owned(),
        "world/pantograph_2/frame".to_owned(),
    ];
    for u in 1..=2 {
        entities.push(format!("world/train/unit_{u}/body"));
        for b in 1..=2 {
            entities.push(format!("world/train/unit_{u}/bogie_{b}"));
        }
        for w in 1..=4 {
            entities.push(format!("world/train/unit_{u}/wheelset_{w}"));
        }
    }
    entities
}

const SERIES: [&str; 4] = [
    "plots/pantograph_base/pantograph_1/displacement",
    "plots/pantograph_base/pantograph_2/acceleration",
    "plots/wheel_rail/unit_1_axle_1/contact_force",
    "plots/wheel_rail/unit_1_axle_4/rail_deflection",
];

/// The full contract on a finished run of 400 steps with a snapshot every 20 steps: both
/// stores, app id `ctsim`, an active blueprint, the footer, every contract entity, the three
/// timelines (and no `log_time`), one row per frame and series, one per snapshot and body.
#[test]
fn saved_recording_holds_the_contract() {
    let steps = 400;
    let (path, stats) = run("contract", steps, true);
    assert!(stats.finished);
    assert_eq!(stats.frames, steps);
    assert_eq!(stats.snapshots, steps / 20);
    assert_eq!(stats.series, 2 * 3 + 4 * 2);
    assert_eq!(stats.rows_per_series, steps);

    let d = decode(&path);
    assert!(
        d.manifests >= 1,
        "the footer is written when the stream is dropped"
    );
    assert!(d
        .stores
        .contains(&(StoreKind::Recording, "ctsim".to_owned())));
    assert!(d
        .stores
        .contains(&(StoreKind::Blueprint, "ctsim".to_owned())));
    assert!(
        d.stores.iter().all(|(_, app)| app == "ctsim"),
        "{:?}",
        d.stores
    );
    assert_eq!(d.activations, vec![true], "the blueprint is made active");
    assert!(
        d.blueprint_entities.iter().any(|e| e.starts_with("view/")),
        "blueprint has views: {:?}",
        d.blueprint_entities
    );
    assert!(d.blueprint_entities.contains("time_panel"));
    assert!(
        d.blueprint_entities
            .iter()
            .any(|e| e.ends_with("/EyeControls3D")),
        "the 3D camera follows the train"
    );

    for entity in ["world", "scenario", "summary", "world/track/foundation"] {
        assert!(
            d.static_entities.contains(entity),
            "static {entity} missing"
        );
    }
    assert!(
        d.static_entities
            .iter()
            .any(|e| e.contains("__properties/inputs")),
        "inputs property missing: {:?}",
        d.static_entities
    );
    assert!(d
        .static_entities
        .iter()
        .any(|e| e.contains("__properties/results")));

    for timeline in ["sim_time", "step", "position"] {
        assert!(
            d.timelines.contains(timeline),
            "timeline {timeline} missing"
        );
    }
    assert!(!d.timelines.contains("log_time"), "{:?}", d.timelines);

    for series in all_series() {
        assert!(
            d.static_entities.contains(&series),
            "SeriesLines of {series}"
        );
        let key = (series.clone(), "Scalars:scalars".to_owned());
        assert_eq!(d.rows.get(&key), Some(&(steps as usize)), "{series}");
        let mut seen = d.steps[&key].clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..steps as i64).collect::<Vec<_>>(), "{series}");
    }
    for entity in all_scene_entities() {
        assert!(d.entities.contains(&entity), "{entity} missing");
    }
    // Every rigid body: a static shape and one pose per snapshot (the rail, first, has neither).
    for entity in all_scene_entities().iter().skip(1) {
        assert!(
            d.static_entities.contains(entity),
            "static shape of {entity}"
        );
        let key = (entity.clone(), "Transform3D:translation".to_owned());
        assert_eq!(d.rows.get(&key), Some(&((steps / 20) as usize)), "{entity}");
    }
    let rail = (
        "world/track/rail".to_owned(),
        "LineStrips3D:strips".to_owned(),
    );
    assert_eq!(d.rows[&rail], (steps / 20) as usize);
    let rail_steps: BTreeSet<i64> = d.steps[&rail].iter().copied().collect();
    assert_eq!(rail_steps, (0..steps as i64).step_by(20).collect());
}

/// An early end (the sender dropped without a Finish, as on Ctrl-C or a numerical error)
/// still gives a complete file: decodable, with its footer, every frame sent, and a summary
/// document saying that the run ended early.
#[test]
fn early_end_still_gives_a_complete_file() {
    let steps = 137;
    let (path, stats) = run("early_end", steps, false);
    assert!(!stats.finished);
    assert_eq!(stats.rows_per_series, steps);

    let d = decode(&path);
    assert!(d.manifests >= 1);
    assert!(d.static_entities.contains("summary"));
    let key = (SERIES[0].to_owned(), "Scalars:scalars".to_owned());
    assert_eq!(d.rows[&key], steps as usize);
}

/// With `series_every = 3` (and small blocks, so that a block boundary falls between kept
/// steps) the time series hold exactly the steps 0, 3, 6, …; snapshots are unaffected.
#[test]
fn decimated_series_keep_every_nth_step() {
    let steps = 100;
    let config = RecorderConfig {
        series_every: 3,
        scalar_block: 7,
        ..RecorderConfig::default()
    };
    let (path, stats) = run_with("decimated", steps, true, config);
    assert_eq!(stats.rows_per_series, 34);
    let d = decode(&path);
    let key = (SERIES[2].to_owned(), "Scalars:scalars".to_owned());
    let mut seen = d.steps[&key].clone();
    seen.sort_unstable();
    assert_eq!(seen, (0..steps as i64).step_by(3).collect::<Vec<_>>());
    let rail = (
        "world/track/rail".to_owned(),
        "LineStrips3D:strips".to_owned(),
    );
    assert_eq!(d.rows[&rail], 5);
}

/// A frame whose layout differs from the first one stops the recorder with a typed error,
/// and what was recorded before it is still a complete file.
#[test]
fn inconsistent_frame_is_an_error_and_keeps_the_file() {
    let path = rrd_path("bad_frame");
    let scene = common::scene("bad_frame", common::SMALL);
    let rec = open_stream(&Sink::Save(path.clone()), &scene).expect("stream opens");
    let (tx, rx) = recorder_channel();
    let recorder = spawn_recorder(
        rec,
        scene.clone(),
        String::new(),
        RecorderConfig::default(),
        rx,
    )
    .expect("recorder starts");
    for step in 0..50 {
        tx.send(RecorderMsg::Frame(common::frame(&scene, step)))
            .expect("recorder alive");
    }
    let mut bad = common::frame(&scene, 50);
    bad.pantographs.pop();
    tx.send(RecorderMsg::Frame(bad)).expect("recorder alive");
    drop(tx);
    let err = recorder.join().expect_err("layout change is refused");
    assert!(
        matches!(err, RecordingError::FrameLayout { step: 50, .. }),
        "{err}"
    );
    let d = decode(&path);
    assert!(d.manifests >= 1);
    let key = (SERIES[0].to_owned(), "Scalars:scalars".to_owned());
    assert_eq!(d.rows[&key], 50);
}

/// A file that cannot be created gives an error that names the path.
#[test]
fn unwritable_path_is_reported_with_the_path() {
    let scene = common::scene("nowhere", common::SMALL);
    let path = PathBuf::from("/nonexistent-ctsim-dir/sub/run.rrd");
    let err = open_stream(&Sink::Save(path), &scene).expect_err("cannot create");
    assert!(matches!(err, RecordingError::Save { .. }));
    assert!(
        err.to_string()
            .contains("/nonexistent-ctsim-dir/sub/run.rrd"),
        "{err}"
    );
}
