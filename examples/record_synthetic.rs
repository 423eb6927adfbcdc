//! Measures the recorder on a synthetic run the size of the seed scenario: 30 000 frames
//! (3 s at dt = 1e-4 s), a snapshot every 100 steps (300 snapshots), 8 units, a 300 m section
//! with 0.25 m elements (1201 rail nodes), two pantographs on unit 1.
//!
//! ```text
//! cargo run --release --example record_synthetic -- [OUT.rrd] [SCALAR_BLOCK] [SERIES_EVERY]
//! ```
//! Prints the wall time of sending the frames, of closing the stream, and the file size.
//! `SCALAR_BLOCK` = 1 sends every step as its own chunk; with the environment variable
//! `CTSIM_LOG_PER_STEP` set it instead measures one `log` call per series and step.

#[path = "../tests/common/mod.rs"]
mod common;

use std::time::Instant;

use ctsim::recording::{
    open_stream, recorder_channel, spawn_recorder, RecorderConfig, RecorderMsg, Sink,
};

/// The alternative the recorder avoids: one `log` call per series and step (through Rerun's
/// micro-batcher), for the same 14 series and 30 000 steps; returns the wall time.
fn log_per_step(path: &str, scene: &ctsim::simulation::Scene, steps: u64) -> anyhow::Result<f64> {
    let rec = open_stream(&Sink::Save(path.into()), scene)?;
    let start = Instant::now();
    for step in 0..steps {
        let frame = common::frame(scene, step);
        rec.set_time_sequence("step", step as i64);
        rec.set_duration_secs("sim_time", frame.time);
        rec.set_time_sequence("position", ctsim::recording::position_mm(frame.position));
        for (p, b) in frame.pantographs.iter().enumerate() {
            let base = format!("plots/pantograph_base/pantograph_{}", p + 1);
            rec.log(
                format!("{base}/displacement"),
                &rerun::Scalars::single(b.displacement * 1e3),
            )?;
            rec.log(
                format!("{base}/velocity"),
                &rerun::Scalars::single(b.velocity),
            )?;
            rec.log(
                format!("{base}/acceleration"),
                &rerun::Scalars::single(b.acceleration),
            )?;
        }
        for w in &frame.wheel_rail {
            let base = format!("plots/wheel_rail/unit_{}_axle_{}", w.unit + 1, w.axle + 1);
            rec.log(
                format!("{base}/contact_force"),
                &rerun::Scalars::single(w.contact_force * 1e-3),
            )?;
            rec.log(
                format!("{base}/rail_deflection"),
                &rerun::Scalars::single(w.rail_deflection * 1e3),
            )?;
        }
    }
    drop(rec);
    Ok(start.elapsed().as_secs_f64())
}

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    if std::env::var_os("CTSIM_LOG_PER_STEP").is_some() {
        let scene = common::scene(
            "log_per_step",
            common::Size {
                units: 8,
                track_length: 300.0,
                node_spacing: 0.25,
                snapshot_every: 100,
                pantographs: 2,
            },
        );
        let path = "/tmp/ctsim-log-per-step.rrd";
        let secs = log_per_step(path, &scene, 30_000)?;
        let mb = std::fs::metadata(path)?.len() as f64 / 1e6;
        println!("log() per series and step: 30000 steps x 14 series in {secs:.2} s, {path}: {mb:.2} MB (scalars only)");
        return Ok(());
    }
    let path = args
        .next()
        .unwrap_or_else(|| "/tmp/ctsim-synthetic.rrd".to_owned());
    let block: usize = match args.next() {
        Some(b) => b.parse()?,
        None => ctsim::recording::DEFAULT_SCALAR_BLOCK,
    };
    // With SERIES_EVERY every series at that rate; without, the default rates.
    let series_rates = match args.next() {
        Some(n) => ctsim::recording::SeriesRates::every(n.parse()?),
        None => ctsim::recording::SeriesRates::DEFAULT,
    };
    let size = common::Size {
        units: 8,
        track_length: 300.0,
        node_spacing: 0.25,
        snapshot_every: 100,
        pantographs: 2,
    };
    let steps = 30_000;
    let scene = common::scene("synthetic_seed_size", size);

    let start = Instant::now();
    let rec = open_stream(&Sink::Save(path.clone().into()), &scene)?;
    let (tx, rx) = recorder_channel();
    let config = RecorderConfig {
        scalar_block: block,
        series_rates,
        ..RecorderConfig::default()
    };
    let recorder = spawn_recorder(
        rec,
        scene.clone(),
        common::SCENARIO_TOML.to_owned(),
        config,
        rx,
    )?;
    let frames: Vec<_> = (0..steps).map(|s| common::frame(&scene, s)).collect();
    let generated = start.elapsed();
    let send_start = Instant::now();
    for frame in frames {
        tx.send(RecorderMsg::Frame(frame))?;
    }
    let sent = send_start.elapsed();
    tx.send(RecorderMsg::Finish(common::summary(&scene, steps)))?;
    drop(tx);
    let stats = recorder.join()?;
    let total = send_start.elapsed();
    let bytes = std::fs::metadata(&path)?.len();
    println!(
        "{} frames, {} snapshots, {} series, scalar block {block}",
        stats.frames, stats.snapshots, stats.series
    );
    println!(
        "frames generated in {:.2} s; sent in {:.2} s; recorder done (stream closed) after {:.2} s",
        generated.as_secs_f64(),
        sent.as_secs_f64(),
        total.as_secs_f64()
    );
    println!(
        "recorder wall time {:.2} s = {:.1} µs per frame",
        stats.wall_time.as_secs_f64(),
        stats.wall_time.as_secs_f64() * 1e6 / stats.frames as f64
    );
    println!("{path}: {:.2} MB", bytes as f64 / 1e6);
    if let Ok(tasks) = std::fs::read_dir("/proc/self/task") {
        println!("threads alive after the recorder ended: {}", tasks.count());
    }
    Ok(())
}
