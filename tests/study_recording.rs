//! The comparison recording of a study, `study.rrd` (docs/recording.md, "The study's comparison
//! recording"), through the command line: `ctsim study` of two scenario files (a coupled case
//! and its reference, 3 s each so that the contact-force filter streams), a small sweep in one
//! process and in three shards merged, and a sweep of 25 speeds whose series are grouped.
//!
//! Checked: each case's filtered contact force in `study.rrd` equals, sample for sample, the
//! 20 Hz zero-phase low-pass of the raw force in the case's own recording (read back with
//! `ctsim::recording::reader`) to the streamed filter's documented precision
//! (`STREAM_LOOKAHEAD_PERIODS`: the state it starts from fades to 1e-26); the difference is
//! coupled − reference at the same steps; the sweep timelines hold one sample per case with the
//! case's value from `study.csv`; the merge of shards is the recording of one process
//! (`ctsim compare` finds them equal); `ctsim info` describes a study recording and
//! `ctsim compare` refuses a study's against a run's.

mod common;
use common::{ctsim, SMALL_SWEEP as SMALL};

use std::path::{Path, PathBuf};
use std::process::Output;

use ctsim::recording::paths;
use ctsim::recording::reader;
use ctsim::recording::study::{self as study_recording, StudyFile, TracesReader};
use ctsim::report::statistics::{lowpass_zero_phase, FILTER_HZ};

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ctsim-study-rrd-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn study_file(p: &Path) -> StudyFile {
    study_recording::read(p).unwrap_or_else(|e| panic!("{e}"))
}

/// `ctsim study` of a coupled case and its reference, 3 s each (longer than the 2.5 s the
/// streamed filter holds, so its blocks are given out as the run goes): the force in study.rrd
/// is the filtered force of each case's own recording, the difference is coupled − reference.
#[test]
fn the_contact_force_of_each_case_is_its_own_recordings_filtered_force() {
    let dir = tmp("study");
    // The scenario texts of two cases of a sweep: a coupled case and its reference.
    let sweep_text = r#"
name = "long"
base = "default"
reference = true

[set]
"run.end" = "duration"
"run.duration_s" = 3.0
"train.units" = 1
"catenary.terms_per_span" = 20
"catenary.evaluation_from_m" = 20
"catenary.evaluation_to_m" = 260

[[axis]]
key = "train.speed_m_s"
values = [80]
"#;
    let sweep_file = dir.join("long.toml");
    std::fs::write(&sweep_file, sweep_text).unwrap();
    let sweep = ctsim::sweep::load(&sweep_file).unwrap();
    assert_eq!(sweep.cases.len(), 2);
    let mut names = Vec::new();
    for c in &sweep.cases {
        let f = dir.join(format!("{}.toml", c.name));
        std::fs::write(&f, &c.text).unwrap();
        names.push(c.name.clone());
    }
    let files: Vec<String> = names.iter().map(|n| format!("{n}.toml")).collect();
    let mut args = vec!["study", "--out", "out", "--quiet"];
    args.extend(files.iter().map(String::as_str));
    let o = ctsim(&args, &dir);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let out = dir.join("out");
    let s = study_file(&out.join(study_recording::FILE_NAME));
    let spacing = match s.study_property("spacing_m") {
        Some(reader::Value::Numbers(n)) => n[0],
        other => panic!("{other:?}"),
    };
    assert_eq!(spacing, study_recording::MIN_SPACING_M);
    let mut forces = Vec::new();
    for name in &names {
        let own = reader::read(&out.join(format!("{name}.rrd"))).unwrap();
        let raw = &own.series["plots/contact_force/pantograph_1"];
        let dt = own.property_number(paths::PROPERTY_INPUTS, "dt_s").unwrap();
        // The observer takes the force from step 1 on.
        let first = raw.step.iter().position(|&k| k == 1).unwrap();
        assert!(raw.step[first..].windows(2).all(|w| w[1] == w[0] + 1));
        let filtered = lowpass_zero_phase(&raw.values[first..], FILTER_HZ, 1.0 / dt);
        let entity = study_recording::contact_force_entity(name, 0).to_string();
        let entity = entity.trim_start_matches('/');
        let series = &s.series[entity];
        let steps = &series.timelines[paths::STEP];
        assert!(steps.len() > 1000, "{name}: {} samples", steps.len());
        let scale = filtered.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut worst = 0.0f64;
        for (&k, v) in steps.iter().zip(&series.values) {
            assert_eq!(v.len(), 1);
            let d = (v[0] - filtered[k as usize - 1]).abs();
            worst = worst.max(d);
        }
        assert!(
            worst <= 1e-9 * scale,
            "{name}: differs from its own recording's filtered force by {worst} N"
        );
        // Every step kept is a multiple of the same n: the spacing along the track.
        let every = steps[1] - steps[0];
        assert!(steps.windows(2).all(|w| w[1] - w[0] == every));
        assert_eq!(steps[0] % every, 0);
        let x = &series.timelines[study_recording::POSITION_MM];
        let per_sample = (x[x.len() - 1] - x[0]) as f64 / (x.len() - 1) as f64 * 1e-3;
        // The whole number of steps nearest to the spacing: within half a step of it.
        let per_step = per_sample / every as f64;
        assert!(
            (per_sample - spacing).abs() <= 0.5 * per_step + 1e-6,
            "{per_sample} m every {every} steps"
        );
        forces.push(series.clone());
    }
    // The difference: coupled − reference at the same steps (the same speed and time step).
    let diff = &s.series[study_recording::difference_entity(&names[0], 0)
        .to_string()
        .trim_start_matches('/')];
    assert_eq!(
        diff.timelines[paths::STEP],
        forces[0].timelines[paths::STEP]
    );
    assert_eq!(
        forces[0].timelines[paths::STEP],
        forces[1].timelines[paths::STEP]
    );
    for ((d, c), r) in diff
        .values
        .iter()
        .zip(&forces[0].values)
        .zip(&forces[1].values)
    {
        assert_eq!(d[0], c[0] - r[0]);
    }
    // The base motion of the coupled case only, the ratios as bar charts, the tables.
    for q in ["displacement", "velocity", "acceleration"] {
        assert!(s.series.contains_key(&format!(
            "study/pantograph_base/{q}/{}/pantograph_1",
            names[0]
        )));
        assert!(!s.series.contains_key(&format!(
            "study/pantograph_base/{q}/{}/pantograph_1",
            names[1]
        )));
    }
    assert!(
        s.entities
            .contains_key(&format!("study/ratios/cf_std_ratio/{}", names[0])),
        "{:?}",
        s.entities.keys().collect::<Vec<_>>()
    );
    let summary = s.summary_document.as_deref().unwrap();
    assert!(summary.contains("against the reference"), "{summary}");
    // `ctsim info` recognises it; `ctsim compare` refuses it against a run's recording.
    let o = ctsim(&["info", "out/study.rrd"], &dir);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(
        text(&o).contains("the comparison recording of a study")
            && text(&o).contains("series       2 contact force, 1 differences, 3 base motion"),
        "{}",
        text(&o)
    );
    let own = format!("out/{}.rrd", names[0]);
    let o = ctsim(&["compare", "out/study.rrd", &own], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("is a study's comparison recording and"),
        "{}",
        text(&o)
    );
    let o = ctsim(&["run", "out/study.rrd"], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("not the recording of one run"),
        "{}",
        text(&o)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A case that fails is named in the recording; the others are recorded.
#[test]
fn a_study_with_a_failed_case_records_the_others_and_names_it() {
    let dir = tmp("failed");
    let f = dir.join("small.toml");
    std::fs::write(&f, SMALL).unwrap();
    let sweep = ctsim::sweep::load(&f).unwrap();
    let good = &sweep.cases[0];
    std::fs::write(dir.join("good.toml"), &good.text).unwrap();
    let o = ctsim(
        &[
            "study",
            "good.toml",
            "missing.toml",
            "--out",
            "out",
            "--no-recording",
            "--quiet",
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let s = study_file(&dir.join("out/study.rrd"));
    assert!(s
        .series
        .contains_key(&format!("study/contact_force/{}/pantograph_1", good.name)));
    let summary = s.summary_document.as_deref().unwrap();
    assert!(
        summary.contains("## Not recorded") && summary.contains("`missing.toml`: invalid"),
        "{summary}"
    );
    match s.study_property("not_recorded") {
        Some(reader::Value::Texts(t)) => assert_eq!(t, &["missing.toml (invalid)"]),
        other => panic!("{other:?}"),
    }
    // `ctsim info study.rrd | head`: a reader gone before the output ends it quietly, exit 0
    // (the reading end is closed before the child writes, so its write meets a closed pipe).
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_ctsim"))
        .args(["info", "out/study.rrd"])
        .current_dir(&dir)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(!text(&o).contains("panicked"), "{}", text(&o));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The small sweep in one process and in three shards merged: the same recording; the sweep
/// plot against the speed holds one sample per case, its value in study.csv.
#[test]
fn a_sweep_plots_every_result_against_its_axes_and_merges_into_the_same_recording() {
    let dir = tmp("sweep");
    let f = dir.join("small.toml");
    std::fs::write(&f, SMALL).unwrap();
    let o = ctsim(
        &[
            "study",
            "--sweep",
            "small.toml",
            "--out",
            "local",
            "--no-recording",
            "--quiet",
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    for k in 1..=3 {
        let shard = format!("{k}/3");
        let o = ctsim(
            &[
                "study",
                "--sweep",
                "small.toml",
                "--shard",
                &shard,
                "--out",
                "shards",
                "--no-recording",
                "--quiet",
            ],
            &dir,
        );
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
        assert!(dir
            .join(format!("shards/traces-shard-{k}-of-3.bin"))
            .is_file());
    }
    let o = ctsim(&["study", "merge", "shards"], &dir);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(
        text(&o).contains("comparison   shards/study.rrd"),
        "{}",
        text(&o)
    );
    let o = ctsim(&["compare", "local/study.rrd", "shards/study.rrd"], &dir);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(text(&o).contains("result       equal"), "{}", text(&o));

    // One sample per case on the `train.speed_m_s` timeline, one series per suspension.
    let s = study_file(&dir.join("local/study.rrd"));
    let csv = std::fs::read_to_string(dir.join("local/study.csv")).unwrap();
    let lines: Vec<Vec<&str>> = csv.lines().map(|l| l.split(',').collect()).collect();
    let col = |name: &str| lines[0].iter().position(|h| *h == name).unwrap();
    for column in ["cf_std_n", "max_abs_displacement_mm", "cf_std_ratio"] {
        let e = study_recording::sweep_entity("train.speed_m_s", column).to_string();
        let series = &s.series[e.trim_start_matches('/')];
        assert_eq!(series.timelines["train.speed_m_s"], [60, 100]);
        assert_eq!(series.values.iter().flatten().count(), 4);
        for line in &lines[1..] {
            if line[col("role")] != "coupled" {
                continue;
            }
            let speed: i64 = line[col("train.speed_m_s")].parse().unwrap();
            let row = series.timelines["train.speed_m_s"]
                .iter()
                .position(|&t| t == speed)
                .unwrap();
            let k = usize::from(line[col("train.suspension")] == "primary_only");
            let value: f64 = line[col(column)].parse().unwrap();
            assert_eq!(series.values[row][k], value, "{column} {line:?}");
        }
    }
    let o = ctsim(&["info", "local/study.rrd"], &dir);
    assert!(
        text(&o).contains("the comparison recording of a sweep"),
        "{}",
        text(&o)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A sweep of 25 speeds on a logarithmic axis: more coupled cases than the blueprint has tabs
/// for, so each series is one entity per speed with a series per case (the case and its
/// reference), equal to the traces the run kept; the results are plotted against log10 of the
/// speed.
#[test]
fn a_large_sweep_groups_its_series_and_plots_a_log_axis_against_its_logarithm() {
    let dir = tmp("grouped");
    let text_ = SMALL
        .replace(
            "values = [60, 100]",
            "from = 40\nto = 100\ncount = 25\nscale = \"log\"",
        )
        .replace(
            "values = [\"two_stage\", \"primary_only\"]",
            "values = [\"two_stage\"]",
        );
    std::fs::write(dir.join("big.toml"), text_).unwrap();
    let sweep = ctsim::sweep::load(&dir.join("big.toml")).unwrap();
    assert_eq!(sweep.cases.len(), 50);
    let o = ctsim(
        &[
            "study",
            "--sweep",
            "big.toml",
            "--out",
            "out",
            "--no-recording",
            "--quiet",
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let s = study_file(&dir.join("out/study.rrd"));
    let mut traces = TracesReader::open(&dir.join("out/traces-all.bin")).unwrap();
    let mut kept = std::collections::BTreeMap::new();
    while let Some((i, name, t)) = traces.next_case().unwrap() {
        kept.insert(i, (name, t));
    }
    assert_eq!(kept.len(), 50);
    let groups: Vec<&String> = s
        .series
        .keys()
        .filter(|e| e.starts_with("study/contact_force/") && e.ends_with("/pantograph_1"))
        .collect();
    assert_eq!(groups.len(), 25, "{groups:?}");
    for c in sweep.cases.iter().filter(|c| c.reference.is_some()) {
        let speed = c.values[0]
            .as_float()
            .or(c.values[0].as_integer().map(|i| i as f64))
            .unwrap();
        let label = format!("v{}_m_s", ctsim::recording::text::format_number(speed));
        let g = &s.series[&format!("study/contact_force/{label}/pantograph_1")];
        // Instance 0: the case, 1: its reference (case order).
        for (k, index) in [c.index, c.reference.unwrap()].into_iter().enumerate() {
            let t = &kept[&index].1[0].contact_force;
            let steps: Vec<i64> = t.step.iter().map(|&s| s as i64).collect();
            assert_eq!(g.timelines[paths::STEP], steps, "{label}");
            let values: Vec<f64> = g.values.iter().map(|v| v[k]).collect();
            assert_eq!(values, t.values, "{label} case {index}");
        }
    }
    let e = study_recording::sweep_entity("train.speed_m_s", "cf_std_n").to_string();
    let series = &s.series[e.trim_start_matches('/')];
    let timeline = &series.timelines["log10(train.speed_m_s) ×1000"];
    assert_eq!(timeline.len(), 25);
    assert_eq!(timeline[0], (40f64.log10() * 1000.0).round() as i64);
    assert_eq!(timeline[24], 2000);
    let _ = std::fs::remove_dir_all(&dir);
}
