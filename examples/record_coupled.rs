//! Records a coupled run the size of the seed scenario through `ctsim::app::execute`, as
//! `ctsim run` does: the paper's catenary (5 spans of 60 m, 120 Ritz terms per span) over the
//! 300 m track, 8 units of the primary-only vehicle at 100 m/s, type 1 step, dt = 1e-4 s,
//! 3.01 s, display rate 100 Hz, one pantograph over the leading bogie.
//!
//! ```text
//! cargo run --release --example record_coupled -- [OUT.rrd] [DURATION_S] [reference]
//! ```
//! With `reference` the pantograph base is immovable (subsystem (B) off, the reference case).
//! Prints the wall time, the file size and the results table. Used to measure the size of a
//! coupled recording (at most 25 MB) and to look at it in the viewer.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

use ctsim::catenary::{CatenaryParams, PantographParams};
use ctsim::recording::Sink;
use ctsim::runner::{execute, RunOptions};
use ctsim::simulation::{CatenarySetup, EndCondition, Simulation, SimulationParams};
use ctsim::train_track::params::{DiscontinuityType, Suspension, TrainTrackParams};

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let out = args.next().unwrap_or_else(|| "coupled.rrd".to_owned());
    let duration: f64 = args.next().map_or(Ok(3.01), |s| s.parse())?;
    let reference = args.next().as_deref() == Some("reference");
    let train_track = TrainTrackParams::paper(
        DiscontinuityType::Type1,
        100.0,
        Suspension::PrimaryOnly {
            stiffness_factor: 1000.0,
        },
    );
    let catenary = CatenaryParams {
        terms_per_span: 120,
        ..CatenaryParams::paper()
    };
    let params = SimulationParams {
        name: "coupled_seed".into(),
        train_track,
        track_dynamics: !reference,
        catenary: Some(CatenarySetup {
            params: catenary,
            pantograph: PantographParams::default(),
            per_pantograph: Vec::new(),
            start: 0.0,
            evaluation: (60.0, 240.0),
        }),
        end: EndCondition::Duration(duration),
        display_rate: 100.0,
        wire_sample_spacing: 2.0,
        two_way_coupling: false,
    };
    let sim = Simulation::new(&params)?;
    let start = Instant::now();
    let report = execute(
        sim,
        "name = \"coupled_seed\"\n",
        Arc::new(AtomicBool::new(false)),
        &RunOptions {
            sink: Some(Sink::Save(out.clone().into())),
            ..RunOptions::default()
        },
        |_| {},
    )?;
    let wall = start.elapsed().as_secs_f64();
    let size = std::fs::metadata(&out)?.len();
    println!(
        "{out}: {:.2} MB ({size} B), {} frames, {} snapshots, {} series, wall {wall:.1} s",
        size as f64 / 1e6,
        report.recorder.frames,
        report.recorder.snapshots,
        report.recorder.series,
    );
    println!(
        "{}",
        ctsim::recording::text::summary_markdown(&report.summary)
    );
    Ok(())
}
