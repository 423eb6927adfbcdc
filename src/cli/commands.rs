//! What the commands do, and the text they print. `main` parses the command line and calls
//! these; the library functions they use print nothing.

use std::fmt::Write as _;
use std::process::ExitCode;

use std::io::IsTerminal as _;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use anyhow::Context as _;
use indicatif::{ProgressBar, ProgressStyle};

use super::args::{
    CheckArgs, ListArgs, ListWhat, OnViewerStallArg, RunArgs, Sink, StudyArgs, ValidateArgs,
    ValidateMethod, DEFAULT_MAX_FILE_MB,
};
use super::bug_report;
use super::limits::{self, MemoryLimit};
use super::outputs;
use ctsim::catenary::en50318::{self, ValidationRow};
use ctsim::catenary::{Uplift, NAMED_PANTOGRAPHS};
use ctsim::recording::study as study_recording;
use ctsim::recording::{RecorderConfig, SeriesRates};
use ctsim::report::statistics::FILTER_HZ;
use ctsim::runner::{self, OnViewerStall, RunEvent, RunOptions, ViewerWatch};
use ctsim::scenario::{self, file_size, Derived, ResourceEstimate, Scenario, BUILTINS};
use ctsim::simulation::{EndCondition, RunOutcome, SimulationParams};
use ctsim::study;
use ctsim::train_track::params::Suspension;
use ctsim::validation::{self, ValidationError};

/// `ctsim list`: prints the built-in scenarios, or the named pantograph models.
pub fn list_command(args: &ListArgs) -> anyhow::Result<ExitCode> {
    match args.what {
        ListWhat::Scenarios => print!("{}", format_list()?),
        ListWhat::Pantographs => print!("{}", format_pantographs()),
    }
    Ok(ExitCode::SUCCESS)
}

/// The text of `ctsim list pantographs`: per named model its name and description, its
/// chain (masses, springs, dampers, head first), its uplift and its source.
pub fn format_pantographs() -> String {
    let mut out = String::new();
    let list = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    for m in &NAMED_PANTOGRAPHS {
        let p = &m.params;
        let _ = writeln!(out, "{}  {}", m.name, m.description);
        let _ = writeln!(
            out,
            "  masses_kg = [{}]  stiffnesses_n_m = [{}]  dampings_ns_m = [{}]",
            list(p.masses()),
            list(p.stiffnesses()),
            list(p.dampings())
        );
        let _ = writeln!(out, "  uplift: {}", format_uplift(&p.uplift));
        let _ = writeln!(out, "  source: {}", m.source);
    }
    out
}

/// An uplift as the scenario keys give it.
fn format_uplift(u: &Uplift) -> String {
    match *u {
        Uplift::Constant(f) => format!("static_force_n = {f}"),
        Uplift::Aerodynamic { a, b } => {
            format!("F0(v) = a + b·v², uplift_a_n = {a}, uplift_b_ns2_m2 = {b}")
        }
    }
}

/// The text of `ctsim list`: one line per built-in, name and description.
pub fn format_list() -> anyhow::Result<String> {
    let width = BUILTINS.iter().map(|b| b.name.len()).max().unwrap_or(0);
    let mut out = String::new();
    for b in BUILTINS {
        let s = scenario::load_builtin(b)?;
        writeln!(out, "{:width$}  {}", b.name, s.description)?;
    }
    Ok(out)
}

/// `ctsim check SCENARIO`: validates the scenario and prints the derived quantities.
/// Also estimates what `ctsim run` would take (memory, steps, time) and compares the memory
/// with the limit: exit code 2, after the report, when `run` would refuse it.
pub fn check_command(args: &CheckArgs) -> anyhow::Result<ExitCode> {
    let s = scenario::load(&args.scenario)?;
    let d = scenario::derive(&s.params);
    // As `ctsim run` runs it: with a recording (the default sink saves a file).
    let e = scenario::estimate(&s.params, true, cores());
    let limit = MemoryLimit::resolve(args.limit.memory_limit_gb);
    print!("{}", format_check(&s, &d, &e, &limit));
    match limit.check(&run_of(&s), e.peak_bytes(), &limits::memory_parts(&e)) {
        Ok(()) => Ok(ExitCode::SUCCESS),
        Err(message) => refuse(message),
    }
}

/// Prints `error: {message}` and gives exit code 2 (bad input: a scenario too large for the
/// limit, an output path that cannot be written).
pub(crate) fn refuse(message: impl std::fmt::Display) -> anyhow::Result<ExitCode> {
    eprintln!("error: {message}");
    Ok(ExitCode::from(2))
}

/// The cores the threads of a run share.
fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Refuses (exit code 2) the run of `s` when its estimated peak memory exceeds the limit.
pub(crate) fn check_memory(
    s: &Scenario,
    recording: bool,
    limit: &MemoryLimit,
) -> Result<ResourceEstimate, String> {
    let e = scenario::estimate(&s.params, recording, cores());
    limit.check(&run_of(s), e.peak_bytes(), &limits::memory_parts(&e))?;
    Ok(e)
}

/// "scenario `name`", as a refusal names it.
fn run_of(s: &Scenario) -> String {
    format!("scenario `{}`", s.params.name)
}

/// `ctsim validate [--speed-kmh S]`: runs the EN 50318 reference cases (both, on one thread
/// each, or the one asked for) and prints one table per speed and the count of passing rows.
/// A report: the exit code is 0 whether or not rows fail; 2 for a speed other than 250 or 300.
pub fn validate_command(args: &ValidateArgs) -> anyhow::Result<ExitCode> {
    let speeds: Vec<f64> = match args.speed_kmh {
        None => validation::SPEEDS_KMH.to_vec(),
        Some(v) if validation::reference_scenario(v).is_ok() => vec![v],
        Some(v) => {
            return Err(ctsim::error::ScenarioError::OutOfRange {
                file: "command line".to_string(),
                line: 1,
                key: "--speed-kmh".to_string(),
                value: v.to_string(),
                allowed: "250 or 300 (the EN 50318 reference cases)".to_string(),
            }
            .into())
        }
    };
    let methods: Vec<validation::Method> = match args.method {
        ValidateMethod::Ritz => vec![validation::Method::Ritz],
        ValidateMethod::Fe => vec![validation::Method::Fe],
        ValidateMethod::Both => vec![validation::Method::Ritz, validation::Method::Fe],
    };
    // Both cases of a method run side by side (one catenary model between them: counted
    // twice, an upper estimate); the methods one after the other.
    let limit = MemoryLimit::resolve(args.limit.memory_limit_gb);
    for &method in &methods {
        let mut estimates = Vec::new();
        for &v in &speeds {
            let mut s = validation::reference_scenario(v)?;
            s.params = validation::reference_params(v, method)?;
            match check_memory(&s, false, &limit) {
                Ok(e) => estimates.push(e),
                Err(message) => return refuse(message),
            }
        }
        let both = limits::side_by_side_peak(&estimates);
        let what = "running both EN 50318 cases side by side";
        if let Err(message) = limit.check(what, both, "the two runs' estimates together") {
            return refuse(message);
        }
    }
    print!("{}", format_validation_header(&methods));
    let mut tables: Vec<Vec<Vec<ValidationRow>>> = Vec::new();
    for &method in &methods {
        // One catenary model serves both speeds (built by the first thread, awaited by the
        // other).
        let models = ctsim::catenary::ModelCache::new();
        let results: Vec<Result<Vec<ValidationRow>, ValidationError>> =
            std::thread::scope(|scope| {
                let models = &models;
                let handles: Vec<_> = speeds
                    .iter()
                    .map(|&v| scope.spawn(move || validation::validate_with(v, method, models)))
                    .collect();
                handles
                    .into_iter()
                    .map(|h| h.join().expect("the validation thread panicked"))
                    .collect()
            });
        let mut per_speed = Vec::new();
        for (&v, rows) in speeds.iter().zip(results) {
            per_speed.push(rows.with_context(|| {
                format!("the EN 50318 case at {v} km/h ({}) failed", method.name())
            })?);
        }
        tables.push(per_speed);
    }
    for (i, &method) in methods.iter().enumerate() {
        let (mut pass, mut total) = (0, 0);
        if methods.len() == 1 {
            for (&v, rows) in speeds.iter().zip(&tables[i]) {
                pass += rows.iter().filter(|r| r.pass).count();
                total += rows.len();
                print!("{}", format_validation(v, rows));
            }
        } else {
            for rows in &tables[i] {
                pass += rows.iter().filter(|r| r.pass).count();
                total += rows.len();
            }
        }
        if methods.len() > 1 && i == 0 {
            for (k, &v) in speeds.iter().enumerate() {
                print!(
                    "{}",
                    format_validation_pair(v, &tables[0][k], &tables[1][k])
                );
            }
        }
        println!(
            "total {:<5}  {pass} of {total} rows pass, {} fail (a report: the exit code is 0 either way)",
            method.name(),
            total - pass
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// The tables of one reference case by both methods, side by side: each quantity's Ritz and FE
/// values, their relative difference (FE − Ritz over |Ritz|; over the mean force for the
/// statistical minimum, a difference of two large numbers) and both results.
pub fn format_validation_pair(
    speed_kmh: f64,
    ritz: &[ValidationRow],
    fe: &[ValidationRow],
) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "EN 50318, {speed_kmh} km/h: Ritz and FE");
    let _ = writeln!(
        o,
        "  {:<30} {:>9} {:>9} {:>8} {:<3} {:<16}  Ritz / FE",
        "quantity", "Ritz", "FE", "FE−Ritz", "", "range"
    );
    let mean = ritz.first().map_or(1.0, |r| r.value.abs().max(1e-12));
    for (r, f) in ritz.iter().zip(fe) {
        let scale = if r.quantity.contains("minimum") && r.quantity.contains("statistical") {
            mean
        } else {
            r.value.abs()
        };
        let diff = if scale > 0.0 {
            format!("{:+.2} %", 100.0 * (f.value - r.value) / scale)
        } else {
            "–".to_string()
        };
        let verdict = |p: bool| if p { "pass" } else { "FAIL" };
        let range = format!("[{}, {}]", r.range.0, r.range.1);
        let _ = writeln!(
            o,
            "  {:<30} {:>9.2} {:>9.2} {:>8} {:<3} {:<16}  {} / {}",
            r.quantity,
            r.value,
            f.value,
            diff,
            r.unit,
            range,
            verdict(r.pass),
            verdict(f.pass)
        );
    }
    let _ = writeln!(o);
    o
}

/// What `ctsim validate` compares, printed before the tables.
pub fn format_validation_header(methods: &[validation::Method]) -> String {
    // The reference scenarios' own catenary (both speeds share it).
    let p = validation::reference_scenario(validation::SPEEDS_KMH[0])
        .ok()
        .and_then(|s| s.params.catenary)
        .map(|c| c.params)
        .unwrap_or_default();
    let (from, to) = en50318::evaluation_window(&p);
    let discretisation: Vec<String> = methods
        .iter()
        .map(|m| match m {
            validation::Method::Ritz => format!("{} Ritz terms per span", p.terms_per_span),
            validation::Method::Fe => {
                let f = ctsim::catenary::FeParams::default();
                format!(
                    "finite elements of {} m ({})",
                    f.element_length,
                    f.damping.describe()
                )
            }
        })
        .collect();
    format!(
        "EN 50318:2002 reference model: {} spans of {} m, catenary and pantograph of Table 2, \
         immovable base, dt = {} s,\n{}; contact force low-pass filtered at \
         {} Hz and evaluated over {from}–{to} m;\nuplift: the largest at the steady arms of \
         that window.\ncontact kinematics: {}.\n\n",
        p.spans,
        p.span_length,
        en50318::DT,
        discretisation.join("; and "),
        FILTER_HZ,
        contact_kinematics(&p)
    )
}

pub fn contact_kinematics(p: &ctsim::catenary::CatenaryParams) -> &'static str {
    if p.static_profile {
        "the head meets the contact wire at its static profile under its own weight \
         (static_profile = true)"
    } else {
        "the head meets a level static contact wire (static_profile = false)"
    }
}

/// The table of one reference case: a header, one [`ValidationRow`] per line, the count of
/// passing rows and the names of the failing ones.
pub fn format_validation(speed_kmh: f64, rows: &[ValidationRow]) -> String {
    let mut o = String::new();
    let pass = rows.iter().filter(|r| r.pass).count();
    let _ = writeln!(o, "EN 50318, {speed_kmh} km/h");
    let _ = writeln!(
        o,
        "  {:<30} {:>8} {:<3} {:<16}  result",
        "quantity", "value", "", "range"
    );
    for r in rows {
        let _ = writeln!(o, "  {r}");
    }
    let failing: Vec<&str> = rows
        .iter()
        .filter(|r| !r.pass)
        .map(|r| r.quantity)
        .collect();
    if failing.is_empty() {
        let _ = writeln!(o, "  {pass} of {} rows pass", rows.len());
    } else {
        let _ = writeln!(
            o,
            "  {pass} of {} rows pass; FAIL: {}",
            rows.len(),
            failing.join(", ")
        );
    }
    let _ = writeln!(o);
    o
}

/// `ctsim run`: loads and validates the scenario, runs it with the recording going to the
/// chosen sink, prints the results table, writes the summary JSON if asked.
///
/// A recording as the scenario ([`bug_report::recorded_scenario`]) runs the scenario recorded in
/// it, as long as it ran; it is never overwritten by the new recording.
///
/// Exit codes: 0 when the run completed, 1 when it was interrupted (Ctrl-C) or stopped on a
/// numerical error (the recording then holds everything up to that point and is finalised);
/// 2 for bad input (a scenario error, an unreadable recording, an output path that cannot be
/// written).
pub fn run_command(args: &RunArgs) -> anyhow::Result<ExitCode> {
    let recording = bug_report::is_recording(&args.scenario).then(|| PathBuf::from(&args.scenario));
    let mut s = match &recording {
        Some(path) => bug_report::recorded_scenario(path, args.quiet)?,
        None => scenario::load(&args.scenario)?,
    };
    if let Some(d) = args.duration_s {
        s = s.with_duration(d, "--duration-s")?;
    }
    print_warnings(&s);
    let sink = args.sink.sink(&s.params.name);
    if let (Some(input), Sink::Save(output)) = (&recording, &sink) {
        if bug_report::same_file(input, output) {
            return refuse(format!(
                "the new recording would overwrite {}, the recording it runs: give another file \
                 with --save",
                input.display()
            ));
        }
    }
    let viewer = match viewer_watch(args, &sink) {
        Ok(v) => v,
        Err(message) => return refuse(message),
    };
    // Before anything is built: the output paths, then the memory.
    if let Err(e) = check_run_outputs(args, &sink) {
        return refuse(e);
    }
    let limit = MemoryLimit::resolve(args.limit.memory_limit_gb);
    if let Err(message) = check_memory(&s, true, &limit) {
        return refuse(message);
    }
    // Installed before the model is built, so a Ctrl-C at any time ends the run cleanly: the
    // handler only asks the simulation to stop after its current step.
    let stop = stop_on_ctrl_c("the recording");
    let show_progress = !args.quiet && !args.no_progress && std::io::stderr().is_terminal();
    let mut recorder = RecorderConfig::default();
    if args.accelerations {
        recorder.series_rates.acceleration = ctsim::recording::ACCELERATION_EVERY;
    }
    recorder.content = args.record.content();
    if recorder.content == ctsim::recording::RecordContent::Full
        && matches!(sink, Sink::Save(_) | Sink::Stdout)
    {
        let dt = s.params.train_track.dt;
        match file_budget(&s, &recorder.series_rates, args.max_file_mb) {
            None => {}
            Some(Some(b)) => {
                eprintln!(
                    "note: the recording would take ≈ {} at the scenario's rates, over \
                     --max-file-mb {}: it records {} (≈ {}; --max-file-mb 0 keeps the \
                     scenario's rates, --record plots leaves the 3D scene out)",
                    megabytes(
                        file_size::estimate(
                            &s.params,
                            &s.text,
                            &recorder.series_rates,
                            s.params.snapshot_every()
                        )
                        .full
                    ),
                    text_number(args.max_file_mb),
                    budget_words(&b, &s.params),
                    megabytes(b.size.full)
                );
                s.params.display_rate = 1.0 / (b.snapshot_every as f64 * dt);
                recorder.series_rates = b.rates;
            }
            Some(None) => {
                let b = file_size::least(&s.params, &s.text, &recorder.series_rates);
                eprintln!(
                    "note: the recording would exceed --max-file-mb {} even at the lowest \
                     rates tried: it records those, {} (≈ {}; --max-file-mb 0 keeps the \
                     scenario's rates, --record plots or summary for a smaller file)",
                    text_number(args.max_file_mb),
                    budget_words(&b, &s.params),
                    megabytes(b.size.full)
                );
                s.params.display_rate = 1.0 / (b.snapshot_every as f64 * dt);
                recorder.series_rates = b.rates;
            }
        }
    }
    let options = RunOptions {
        sink: Some(sink.clone()),
        recorder,
        viewer,
    };
    let total = s.params.steps_for(s.params.duration());
    let bar = show_progress.then(|| progress_bar(total));
    let dt = s.params.train_track.dt;
    let start = std::time::Instant::now();
    let report = runner::run(&s.params, &s.text, stop, &options, |event| match event {
        RunEvent::Progress(step) => {
            if let Some(bar) = &bar {
                let t = *step as f64 * dt;
                let speed = t / start.elapsed().as_secs_f64().max(1e-9);
                bar.set_position(*step);
                bar.set_message(format!(
                    "t = {t:.3} / {:.3} s, {speed:.2}× real time",
                    total as f64 * dt
                ));
            }
        }
        RunEvent::ViewerStalled(_) | RunEvent::ViewerMoving(_) => {
            let message = viewer_message(event, &options.viewer);
            match &bar {
                Some(bar) => bar.suspend(|| eprintln!("{message}")),
                None => eprintln!("{message}"),
            }
        }
    })?;
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    let summary = &report.summary;
    // The stall the run was stopped on (`--on-viewer-stall stop`).
    let stalled_stop = summary
        .viewer_stream
        .as_ref()
        .filter(|v| v.end == ctsim::report::StreamEnd::StoppedOnStall)
        .and_then(|v| v.stalls.last());
    if !args.quiet {
        print!("{}", summary.table());
        match &sink {
            Sink::Save(path) => println!(
                "\nrecording    {} (open it with a Rerun 0.36 viewer: rerun {})",
                path.display(),
                path.display()
            ),
            Sink::Spawn | Sink::Connect(_) => match (&report.recorder.sink_lost, stalled_stop) {
                (_, Some(stall)) => println!(
                    "\nrecording    INCOMPLETE: the viewer stopped taking data at t = {:.6} s; \
                     what was not sent by then is lost",
                    stall.time_s
                ),
                (None, None) => println!("\nrecording    streamed to the viewer"),
                (Some(lost), None) => println!(
                    "\nrecording    INCOMPLETE: the viewer went away at t = {:.6} s; \
                     what was sent after that is lost",
                    lost.time_s
                ),
            },
            Sink::Stdout => {}
        }
    }
    if let Some(path) = &args.summary_json {
        let json = serde_json::to_string_pretty(summary)?;
        std::fs::write(path, json + "\n")
            .with_context(|| format!("cannot write the summary JSON {}", path.display()))?;
    }
    if let Some(d) = summary
        .dropper_iteration
        .filter(|d| d.unconverged_steps > 0)
    {
        eprintln!(
            "warning: the dropper iteration did not converge within {} iterations in {} step(s); \
             those steps kept their last set of slack droppers",
            d.limit, d.unconverged_steps
        );
    }
    let t = summary.simulated_time_s;
    if let Some(stall) = stalled_stop {
        let run = match &report.outcome {
            RunOutcome::Completed => "the run itself completed".to_owned(),
            _ => format!("the run was stopped at t = {t:.6} s"),
        };
        eprintln!(
            "warning: the viewer stopped taking data at t = {:.6} s (step {}) and the run \
             did not wait for it (--on-viewer-stall stop); the stream is incomplete ({run})",
            stall.time_s, stall.step
        );
        return Ok(ExitCode::from(1));
    }
    if let Some(lost) = &report.recorder.sink_lost {
        // The recorder stops taking frames, so the run stops too (unless it was already done).
        let run = match &report.outcome {
            RunOutcome::Completed => "the run itself completed".to_owned(),
            _ => format!("the run was stopped at t = {t:.6} s"),
        };
        eprintln!(
            "warning: the viewer went away at t = {:.6} s (step {}): {}; the stream is \
             incomplete ({run})",
            lost.time_s, lost.step, lost.reason
        );
        return Ok(ExitCode::from(1));
    }
    match &report.outcome {
        RunOutcome::Completed => Ok(ExitCode::SUCCESS),
        RunOutcome::NumericalError(err) => {
            eprintln!("error: {err}; the recording holds the run up to t = {t:.6} s");
            Ok(ExitCode::from(1))
        }
        RunOutcome::Interrupted => {
            eprintln!("interrupted at t = {t:.6} s; the recording holds the run so far");
            Ok(ExitCode::from(1))
        }
        RunOutcome::RecorderGone => {
            eprintln!("error: the recorder stopped at t = {t:.6} s; the run was stopped there");
            Ok(ExitCode::from(1))
        }
    }
}

/// The stalled-viewer watch of `ctsim run` (`--viewer-timeout-s`, `--on-viewer-stall`); the
/// flags are refused with a file sink, which has no viewer to wait for.
fn viewer_watch(args: &RunArgs, sink: &Sink) -> Result<ViewerWatch, String> {
    let live = matches!(sink, Sink::Spawn | Sink::Connect(_));
    let given = [
        ("--viewer-timeout-s", args.viewer_timeout_s.is_some()),
        ("--on-viewer-stall", args.on_viewer_stall.is_some()),
    ];
    if let Some((flag, _)) = given.iter().find(|(_, g)| *g).filter(|_| !live) {
        return Err(format!(
            "{flag} applies to a live viewer (--connect, --spawn); this run saves its recording \
             to a file"
        ));
    }
    let mut watch = ViewerWatch::default();
    if let Some(s) = args.viewer_timeout_s {
        watch.timeout = std::time::Duration::from_secs_f64(s);
    }
    if let Some(OnViewerStallArg::Stop) = args.on_viewer_stall {
        watch.on_stall = OnViewerStall::Stop;
    }
    Ok(watch)
}

/// The message of a stall of the stream to the viewer, or of its end.
fn viewer_message(event: &RunEvent, watch: &ViewerWatch) -> String {
    match event {
        RunEvent::ViewerStalled(stall) => {
            let then = match watch.on_stall {
                OnViewerStall::Wait => "waiting for it (--on-viewer-stall stop would stop the run)",
                OnViewerStall::Stop => "stopping the run (--on-viewer-stall stop)",
            };
            format!(
                "warning: the stream to the viewer has not drained for {:.1} s (the viewer \
                 takes no data): it stalled at t = {:.6} s (step {}), the simulation is at \
                 t = {:.6} s; {then}",
                stall.stalled_s, stall.time_s, stall.step, stall.simulation_time_s
            )
        }
        RunEvent::ViewerMoving(stall) => format!(
            "note: the stream to the viewer moves again after {:.1} s; it goes on from \
             t = {:.6} s",
            stall.stalled_s, stall.time_s
        ),
        RunEvent::Progress(_) => String::new(),
    }
}

/// The files `ctsim run` will write: the recording (a file sink: `--save` or the default
/// `<scenario>.rrd`) and `--summary-json`.
fn check_run_outputs(args: &RunArgs, sink: &Sink) -> Result<(), outputs::OutputPathError> {
    if let Sink::Save(path) = sink {
        let flag = if args.sink.save.is_some() {
            "--save"
        } else {
            "the recording (no sink flag: saved in the current folder)"
        };
        outputs::check_file(flag, path)?;
    }
    if let Some(path) = &args.summary_json {
        outputs::check_file("--summary-json", path)?;
    }
    Ok(())
}

/// The progress bar of a run of `total` steps.
fn progress_bar(total: u64) -> ProgressBar {
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {msg} [{elapsed_precise}, {eta} left]")
            .expect("valid template"),
    );
    bar
}

/// Prints the scenario's warnings to standard error.
pub fn print_warnings(s: &Scenario) {
    for w in &s.warnings {
        eprintln!("warning: {}: {w}", s.source.label());
    }
}

/// `ctsim check`'s lines of a line of tension sections: the line, then each section with its
/// extent, spans, overlap, ends and statics.
fn write_line_sections(o: &mut String, info: &ctsim::scenario::CatenaryInfo) -> std::fmt::Result {
    writeln!(
        o,
        "catenary     a line of {} tension sections, {} spans, x = {} to {} m along the track",
        info.sections.len(),
        info.spans,
        info.start,
        info.end
    )?;
    for s in &info.sections {
        let spans = if s.span_length.0 == s.span_length.1 {
            format!("{} spans of {} m", s.spans, s.span_length.0)
        } else {
            format!(
                "{} spans of {}–{} m",
                s.spans, s.span_length.0, s.span_length.1
            )
        };
        let overlap = match s.overlap_spans {
            0 => String::new(),
            k => format!(", overlapping the previous over {k} spans"),
        };
        let ends = match s.ends {
            ctsim::catenary::SectionEnds::BalanceWeight => "balance weights",
            ctsim::catenary::SectionEnds::Fixed => "fixed ends",
        };
        writeln!(
            o,
            "  {}: x = {} to {} m, {spans}{overlap}, {ends}{}; {} droppers {:.3}–{:.3} m long, \
             pre-tension {:.1}–{:.1} N; messenger sag up to {:.1} mm; contact wire wave speed \
             {:.1} m/s",
            s.name,
            s.extent.0,
            s.extent.1,
            if s.stitched { ", stitched" } else { "" },
            s.droppers,
            s.dropper_length.0,
            s.dropper_length.1,
            s.dropper_tension.0,
            s.dropper_tension.1,
            s.messenger_sag * 1e3,
            s.contact_wave_speed
        )?;
    }
    Ok(())
}

/// The subsystem switches and the derived quantities of (A) in `ctsim check`.
fn write_catenary(o: &mut String, p: &SimulationParams, d: &Derived) -> std::fmt::Result {
    let Some((c, info)) = p.catenary.as_ref().zip(d.catenary.as_ref()) else {
        writeln!(o, "subsystems   train–track only (no catenary)")?;
        return writeln!(o);
    };
    if info.track_dynamics {
        writeln!(
            o,
            "subsystems   coupled: train–track (B) and catenary–pantographs (A)"
        )?;
    } else {
        writeln!(
            o,
            "subsystems   catenary only (A): immovable pantograph base, the train only places the pantographs"
        )?;
    }
    let cp = &c.params;
    if info.sections.is_empty() {
        writeln!(
            o,
            "catenary     {} spans of {} m, x = {} to {} m along the track",
            cp.spans, cp.span_length, info.start, info.end
        )?;
    } else {
        write_line_sections(o, info)?;
    }
    if let Some(fe) = cp.fe() {
        writeln!(
            o,
            "  FE coordinates {} (both wires, elements of at most {} m with a node at every \
             dropper and support{}{}; {})",
            info.fe_coordinates,
            fe.element_length,
            if fe.contact_wire_bending_stiffness > 0.0 {
                format!(
                    ", contact wire EI {} N·m²",
                    fe.contact_wire_bending_stiffness
                )
            } else {
                String::new()
            },
            if cp.residual_flexibility {
                ", the elements' residual flexibility at the contact"
            } else {
                ""
            },
            fe.damping.describe()
        )?;
    } else {
        writeln!(
            o,
            "  Ritz coordinates {} ({} + {} sine terms per span, contact wire + messenger{})",
            info.ritz_coordinates,
            cp.terms_per_span,
            cp.messenger_terms_per_span,
            if cp.residual_flexibility {
                ", residual-flexibility correction"
            } else {
                ""
            }
        )?;
    }
    writeln!(
        o,
        "  modes      {}",
        if cp.fe().is_some() {
            "none: the FE model steps its banded matrices, factored once (docs/model.md §3.8)"
        } else if cp.mirror_symmetric() {
            "the section is symmetric about its centre (droppers mirror-wise in the span): \
             symmetric and antisymmetric modes computed apart (docs/model.md §3.5)"
        } else {
            "the section is not symmetric about its centre: the modes are computed in one \
             problem, about four times the work of a symmetric one (docs/model.md §3.5)"
        }
    )?;
    writeln!(
        o,
        "  wave speed √(T/ρ) {:.1} m/s contact wire, {:.1} m/s messenger; v/c = {:.3}",
        info.contact_wave_speed, info.messenger_wave_speed, info.wave_speed_ratio
    )?;
    if info.sections.is_empty() {
        writeln!(
            o,
            "  messenger sag {:.1} mm; system height {} m; pre-sag {} m",
            info.messenger_sag * 1e3,
            cp.system_height,
            cp.presag
        )?;
    } else {
        writeln!(
            o,
            "  messenger sag at most {:.1} mm (the sections' heights and pre-sags: docs/scenario-format.md, Lines)",
            info.messenger_sag * 1e3,
        )?;
    }
    writeln!(o, "  contact: {}", contact_kinematics(cp))?;
    writeln!(
        o,
        "  droppers   {}{}, {:.3}–{:.3} m long, pre-tension {:.1}–{:.1} N",
        info.droppers,
        if info.sections.is_empty() {
            format!(" ({} per span)", cp.droppers.positions.len())
        } else {
            " along the line".to_string()
        },
        info.dropper_length.0,
        info.dropper_length.1,
        info.dropper_tension.0,
        info.dropper_tension.1
    )?;
    let arms: Vec<String> = info
        .steady_arms_in_window
        .iter()
        .map(|x| format!("{x}"))
        .collect();
    writeln!(
        o,
        "  evaluation {} to {} m along the track; steady arms in it at {} m",
        info.evaluation.0,
        info.evaluation.1,
        if arms.is_empty() {
            "-".to_string()
        } else {
            arms.join(", ")
        }
    )?;
    let speed = p.train_track.train.speed;
    for (i, x) in info.pantograph_start.iter().enumerate() {
        let q = c.pantograph_params(i);
        let name = NAMED_PANTOGRAPHS
            .iter()
            .find(|m| {
                m.params.masses() == q.masses()
                    && m.params.stiffnesses() == q.stiffnesses()
                    && m.params.dampings() == q.dampings()
            })
            .map_or(String::new(), |m| format!(" ({})", m.name));
        let uplift = match q.uplift {
            Uplift::Constant(_) => "constant".to_string(),
            Uplift::Aerodynamic { a, b } => format!("a + b·v², a = {a} N, b = {b} N·s²/m²"),
        };
        writeln!(
            o,
            "  pantograph {}: contact point at {:.2} m of the catenary at t = 0; {} masses{}, \
             F0 = {:.2} N at {:.2} m/s ({uplift})",
            i + 1,
            x,
            q.n_masses,
            name,
            q.static_force(speed),
            speed
        )?;
    }
    writeln!(o)
}

/// The estimates of `ctsim check`: the peak memory and its parts against the limit, the time.
fn write_resources(o: &mut String, e: &ResourceEstimate, limit: &MemoryLimit) -> std::fmt::Result {
    writeln!(
        o,
        "resources    estimated before anything is built, as `ctsim run` would run it"
    )?;
    writeln!(
        o,
        "  memory     peak ≈ {} ({})",
        limits::bytes(e.peak_bytes()),
        limits::memory_parts(e)
    )?;
    let verdict = if e.peak_bytes() <= limit.bytes {
        "fits".to_string()
    } else {
        "EXCEEDED: `ctsim run` refuses this scenario".to_string()
    };
    writeln!(o, "  limit      {}: {verdict}", limit.describe())?;
    let overlapped = if e.overlapped_build_s > 0.0 {
        format!(
            ", of which (B) steps through ≈ {} on the other core",
            seconds(e.overlapped_build_s)
        )
    } else {
        String::new()
    };
    writeln!(
        o,
        "  time       ≈ {} wall (an estimate: the build ≈ {}{overlapped}, then {} steps of ≈ {} \
         on {} core(s), from the costs measured on the 2-core development machine, \
         docs/performance.md)",
        seconds(e.wall_s()),
        seconds(e.build_s),
        e.steps,
        seconds(e.step_s),
        cores()
    )?;
    writeln!(o)
}

/// A duration for people: µs, ms, s, min, h.
pub(crate) fn seconds(t: f64) -> String {
    if t < 1e-3 {
        format!("{:.1} µs", t * 1e6)
    } else if t < 1.0 {
        format!("{:.0} ms", t * 1e3)
    } else if t < 120.0 {
        format!("{t:.1} s")
    } else if t < 7200.0 {
        format!("{:.0} min", t / 60.0)
    } else {
        format!("{:.1} h", t / 3600.0)
    }
}

/// A size in MB (10⁶ bytes), to two significant digits at least.
fn megabytes(bytes: f64) -> String {
    let mb = bytes / 1e6;
    if mb >= 10.0 {
        format!("{mb:.0} MB")
    } else if mb >= 0.1 {
        format!("{mb:.1} MB")
    } else {
        format!("{mb:.2} MB")
    }
}

/// How `ctsim run` with `--max-file-mb max_mb` records a full recording of `s`: `None` when
/// the scenario's own rates fit (or there is no limit), else the budgeted rates, or
/// `Some(None)` when nothing tried fits.
fn file_budget(
    s: &Scenario,
    rates: &SeriesRates,
    max_mb: f64,
) -> Option<Option<file_size::Budgeted>> {
    if max_mb <= 0.0 {
        return None;
    }
    let own = file_size::estimate(&s.params, &s.text, rates, s.params.snapshot_every());
    if own.full <= max_mb * 1e6 {
        return None;
    }
    Some(file_size::within(&s.params, &s.text, rates, max_mb * 1e6))
}

/// What a budgeted full recording of `p` records, in words: the display rate, the factor on
/// the series other than the contact force and the series kept by their peaks (those `p`
/// records), e.g. "the 3D scene at 2 Hz and the series but the contact force at 1/20 of their
/// rates, the contact force as the minimum and maximum of every 50 steps, the wheel–rail
/// forces of every 1000 steps and the steady-arm uplift of every 800 steps".
fn budget_words(b: &file_size::Budgeted, p: &SimulationParams) -> String {
    let hz = 1.0 / (b.snapshot_every as f64 * p.train_track.dt);
    let mut words = format!("the 3D scene at {} Hz", text_number(hz));
    if b.series_factor > 1 {
        words += &format!(
            " and the series but the contact force at 1/{} of their rates",
            b.series_factor
        );
    }
    let r = &b.rates;
    let catenary = p.catenary.is_some();
    let peaks: Vec<String> = [
        (
            catenary,
            "the contact force",
            r.contact_force,
            r.contact_force_block,
        ),
        (
            p.track_dynamics,
            "the wheel–rail forces",
            r.wheel_rail_force,
            r.wheel_rail_force_block,
        ),
        (catenary, "the steady-arm uplift", r.uplift, r.uplift_block),
    ]
    .into_iter()
    .filter(|&(recorded, _, _, block)| recorded && block > 1)
    .map(|(_, what, every, block)| (what, every.max(1) * block))
    .enumerate()
    .map(|(i, (what, steps))| {
        if i == 0 {
            format!("{what} as the minimum and maximum of every {steps} steps")
        } else {
            format!("{what} of every {steps} steps")
        }
    })
    .collect();
    match peaks.as_slice() {
        [] => {}
        [one] => words += &format!(", {one}"),
        [init @ .., last] => words += &format!(", {} and {last}", init.join(", ")),
    }
    words
}

/// A number without trailing zeros (`100`, `12.5`).
fn text_number(v: f64) -> String {
    let s = format!("{v:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_owned()
}

/// The `recording` lines of `ctsim check`: the estimated file size of each `--record` level,
/// and what `ctsim run` does to keep a full recording within the default `--max-file-mb`.
fn write_file_sizes(o: &mut String, s: &Scenario) -> std::fmt::Result {
    let p = &s.params;
    let size = file_size::estimate(p, &s.text, &SeriesRates::DEFAULT, p.snapshot_every());
    writeln!(
        o,
        "recording    estimated file size per --record level (docs/recording.md)"
    )?;
    writeln!(
        o,
        "  full       ≈ {} ({} snapshots of the 3D scene, {} series rows)",
        megabytes(size.full),
        size.snapshots,
        size.series_rows
    )?;
    writeln!(o, "  plots      ≈ {}", megabytes(size.plots))?;
    writeln!(o, "  summary    ≈ {}", megabytes(size.summary))?;
    match file_budget(s, &SeriesRates::DEFAULT, DEFAULT_MAX_FILE_MB) {
        None => {}
        Some(Some(b)) => writeln!(
            o,
            "  run        over {}: `ctsim run` records {} (≈ {}; --max-file-mb 0 keeps the \
             scenario's rates)",
            megabytes(DEFAULT_MAX_FILE_MB * 1e6),
            budget_words(&b, p),
            megabytes(b.size.full)
        )?,
        Some(None) => {
            let b = file_size::least(p, &s.text, &SeriesRates::DEFAULT);
            writeln!(
                o,
                "  run        over {} even at the lowest rates: `ctsim run` records {} (≈ {}; \
                 --max-file-mb 0 keeps the scenario's rates, --record plots or summary for a \
                 smaller file)",
                megabytes(DEFAULT_MAX_FILE_MB * 1e6),
                budget_words(&b, p),
                megabytes(b.size.full)
            )?
        }
    }
    writeln!(o)
}

/// The text of `ctsim check`.
pub fn format_check(
    s: &Scenario,
    d: &Derived,
    e: &ResourceEstimate,
    limit: &MemoryLimit,
) -> String {
    let p = &s.params;
    let tt = &p.train_track;
    let tr = &tt.train;
    let mut o = String::new();
    let _ = (|| -> std::fmt::Result {
        writeln!(o, "scenario     {} ({})", p.name, s.source.label())?;
        if !s.description.is_empty() {
            writeln!(o, "             {}", s.description)?;
        }
        writeln!(o, "status       valid")?;
        writeln!(o)?;
        writeln!(
            o,
            "track        {} m, {} foundation segment(s)",
            tt.track.length,
            tt.track.segments.len()
        )?;
        writeln!(
            o,
            "  elements   {} of {:.4} m (requested {} m)",
            d.elements, d.element_length, tt.track.element_length
        )?;
        writeln!(o, "  nodes      {}", d.beam_nodes)?;
        writeln!(
            o,
            "  beam DOFs  {} (2 per node, 4 clamped at the ends removed)",
            d.beam_dofs
        )?;
        let susp = match tr.suspension {
            Suspension::TwoStage => "two-stage suspension".to_string(),
            Suspension::PrimaryOnly { stiffness_factor } => {
                format!("primary suspension only (secondary spring ×{stiffness_factor}, no secondary damper)")
            }
        };
        writeln!(
            o,
            "train        {} unit(s), {:.2} m/s ({:.1} km/h), {susp}",
            tr.units,
            tr.speed,
            tr.speed * 3.6
        )?;
        writeln!(
            o,
            "  vehicle DOFs {} (10 per unit), {} independent (wheelsets follow the rail)",
            d.vehicle_dofs, d.independent_vehicle_dofs
        )?;
        writeln!(o, "  static wheel load {:.1} kN", d.static_wheel_load / 1e3)?;
        let f: Vec<String> = d
            .rigid_track_frequencies
            .iter()
            .map(|f| format!("{f:.2}"))
            .collect();
        writeln!(o, "  rigid-track frequencies {} Hz", f.join(", "))?;
        for (i, (m, x0)) in tr.pantographs.iter().zip(&d.pantograph_start).enumerate() {
            writeln!(
                o,
                "  pantograph {}: unit {}, {:+.2} m from the body centre, at x = {:.2} m at t = 0",
                i + 1,
                m.unit + 1,
                m.offset_from_body_centre,
                x0
            )?;
        }
        writeln!(
            o,
            "total DOFs   {} (beam + independent vehicle DOFs)",
            d.total_dofs
        )?;
        writeln!(o)?;
        write_catenary(&mut o, p, d)?;
        let end = match p.end {
            EndCondition::Duration(_) => "fixed duration",
            EndCondition::PantographLeavesSection => {
                "until the leading pantograph leaves the section"
            }
        };
        writeln!(
            o,
            "time         dt = {} s, {:.4} s simulated ({end})",
            tt.dt, d.duration
        )?;
        writeln!(o, "  steps      {}", d.steps)?;
        writeln!(
            o,
            "  display    {} frames, one every {} steps ({} Hz)",
            d.display_frames, d.display_every_steps, d.display_rate
        )?;
        writeln!(o)?;
        write_resources(&mut o, e, limit)?;
        write_file_sizes(&mut o, s)?;
        writeln!(o, "foundation segments (λ⁻¹ = (4EI/k)^¼, v_cr = (4kEI/m²)^¼, w₀ = Pλ/2k, w_v = w₀/√(1−α²))")?;
        writeln!(
            o,
            "  {:>3} {:>8} {:>8} {:>10} {:>10} {:>8} {:>6} {:>9} {:>7} {:>8} {:>8}",
            "#",
            "from m",
            "to m",
            "k N/m²",
            "c N·s/m²",
            "λ⁻¹ m",
            "h/λ⁻¹",
            "v_cr m/s",
            "α",
            "w₀ mm",
            "w_v mm"
        )?;
        for (i, g) in d.segments.iter().enumerate() {
            let wv = g
                .moving_deflection
                .map_or("-".to_string(), |w| format!("{:.3}", w * 1e3));
            writeln!(
                o,
                "  {:>3} {:>8.2} {:>8.2} {:>10.4e} {:>10.4e} {:>8.3} {:>6.3} {:>9.1} {:>7.3} {:>8.3} {:>8}",
                i + 1,
                g.start,
                g.end,
                g.stiffness,
                g.damping,
                g.characteristic_length,
                g.element_ratio,
                g.critical_speed,
                g.alpha,
                g.static_deflection * 1e3,
                wv
            )?;
        }
        writeln!(o)?;
        if s.warnings.is_empty() {
            writeln!(o, "warnings     none")?;
        } else {
            writeln!(o, "warnings     {}", s.warnings.len())?;
            for w in &s.warnings {
                writeln!(o, "  warning: {w}")?;
            }
        }
        Ok(())
    })();
    o
}

/// `ctsim study [SCENARIO...]`: loads the scenarios (none: the paper's study,
/// [`paper_study_scenarios`]), runs them on the worker threads with one recording each, prints
/// the comparison table and writes `study.csv` and `study.json` into the output folder.
///
/// A scenario that cannot be loaded or fails does not lose the others' results: it is a row of
/// the table with its error. Exit codes: 2 when a scenario could not be loaded, else 1 when a
/// case failed, stopped on a numerical error or was interrupted, else 0.
pub fn study_command(args: &StudyArgs) -> anyhow::Result<ExitCode> {
    use ctsim::study::{CaseInput, CaseStatus, StudyOptions};
    let names = if args.scenarios.is_empty() {
        paper_study_scenarios()
    } else {
        args.scenarios.clone()
    };
    if names.is_empty() {
        anyhow::bail!("no built-in paper_* scenario with a catenary: give the scenarios to run");
    }
    // A case whose estimated memory exceeds the limit is refused like an invalid one (a row
    // with its error, exit code 2); the others run.
    let limit = MemoryLimit::resolve(args.limit.memory_limit_gb);
    let mut estimates = Vec::new();
    let cases: Vec<CaseInput> = names
        .iter()
        .map(|n| {
            let s = match scenario::load(n) {
                Ok(s) => s,
                Err(e) => {
                    return CaseInput::Invalid {
                        name: n.clone(),
                        error: format!("{e:#}"),
                    }
                }
            };
            if !args.quiet {
                print_warnings(&s);
            }
            match check_memory(&s, !args.no_recording, &limit) {
                Ok(e) => estimates.push(e),
                Err(error) => {
                    return CaseInput::Invalid {
                        name: s.params.name,
                        error,
                    }
                }
            }
            CaseInput::Ready {
                params: Box::new(s.params),
                scenario_text: s.text,
            }
        })
        .collect();
    // Before anything is built: the folder and every file the study writes into it.
    let mut files = vec![
        "study.csv".to_string(),
        "study.json".to_string(),
        study_recording::FILE_NAME.to_string(),
    ];
    if !args.no_recording {
        files.extend(cases.iter().filter_map(|c| match c {
            CaseInput::Ready { params, .. } => Some(format!("{}.rrd", params.name)),
            CaseInput::Invalid { .. } => None,
        }));
    }
    if let Err(e) = outputs::check_folder("--out", &args.out, files.iter().map(String::as_str)) {
        return refuse(e);
    }
    let spacing = study_recording::trace_spacing(cases.iter().filter_map(|c| match c {
        CaseInput::Ready { params, .. } => Some(params.as_ref()),
        CaseInput::Invalid { .. } => None,
    }));
    let options = StudyOptions {
        jobs: study_jobs(args.jobs, cases.len(), &mut estimates, &limit),
        out_dir: (!args.no_recording).then(|| args.out.clone()),
        trace_spacing_m: Some(spacing),
        ..StudyOptions::default()
    };
    let stop = stop_on_ctrl_c("the recordings");
    if !args.quiet {
        eprintln!(
            "study: {} scenario(s) on {} worker thread(s)",
            cases.len(),
            options.jobs
        );
    }
    let quiet = args.quiet;
    let results = study::run_study(&cases, &options, &stop, &|r| {
        if !quiet {
            match &r.summary {
                Some(s) => eprintln!(
                    "  {:<40} {} ({:.1} s)",
                    r.name,
                    r.status.as_str(),
                    s.wall_time_s
                ),
                None => eprintln!("  {:<40} {}", r.name, r.status.as_str()),
            }
        }
    });
    let rows = study::table(&results, &options.config);
    let csv = args.out.join("study.csv");
    let json = args.out.join("study.json");
    std::fs::write(&csv, study::to_csv(&rows))
        .with_context(|| format!("cannot write {}", csv.display()))?;
    std::fs::write(&json, study::to_json(&rows, &options.config))
        .with_context(|| format!("cannot write {}", json.display()))?;
    let tables = study::format_table(&rows, &options.config);
    let rrd = args.out.join(study_recording::FILE_NAME);
    let started = std::time::Instant::now();
    study_recording::write_study(&rrd, &results, &rows, tables.clone(), spacing)
        .with_context(|| format!("cannot write {}", rrd.display()))?;
    let rrd_line = comparison_line(&rrd, started.elapsed().as_secs_f64());
    if !args.quiet {
        println!("{tables}");
        println!("table        {} and {}", csv.display(), json.display());
        println!("{rrd_line}");
        if options.out_dir.is_some() {
            println!("recordings   {}/<scenario>.rrd", args.out.display());
        }
    }
    if args.quiet {
        // Otherwise the table lists them.
        for r in &results {
            if let Some(e) = &r.error {
                eprintln!("error: {}: {e}", r.name);
            }
        }
    }
    let status = |s: CaseStatus| results.iter().any(|r| r.status == s);
    Ok(if status(CaseStatus::Invalid) {
        ExitCode::from(2)
    } else if status(CaseStatus::Failed)
        || status(CaseStatus::NumericalError)
        || status(CaseStatus::Interrupted)
    {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

/// The line that names the comparison recording: its path, size and the time it took.
pub(crate) fn comparison_line(path: &std::path::Path, seconds: f64) -> String {
    let mb = std::fs::metadata(path).map_or(0.0, |m| m.len() as f64 / 1e6);
    format!(
        "comparison   {} ({mb:.2} MB, written in {seconds:.2} s; `ctsim info` describes it)",
        path.display()
    )
}

/// The stop flag that Ctrl-C raises: installed before anything is built, so a Ctrl-C at any
/// time ends the runs cleanly (the handler only asks them to stop after their current step and
/// finalise `what`).
pub(crate) fn stop_on_ctrl_c(what: &str) -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    if let Err(e) = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed)) {
        eprintln!("warning: Ctrl-C will not finalise {what}: {e}");
    }
    stop
}

/// The worker threads of a study of `cases` cases: `--jobs` or the default, lowered (with a
/// warning) to what the memory limit allows for the largest cases side by side.
pub(crate) fn study_jobs(
    requested: Option<u64>,
    cases: usize,
    estimates: &mut [ResourceEstimate],
    limit: &MemoryLimit,
) -> usize {
    let asked = requested.map_or_else(|| study::default_jobs(cases), |j| j as usize);
    let jobs = jobs_within(asked, estimates, limit);
    if jobs < asked {
        eprintln!(
            "warning: {jobs} worker thread(s) instead of {asked}: the largest {asked} cases side \
             by side would exceed the memory limit of {}",
            limit.describe()
        );
    }
    jobs
}

/// The most workers, up to `asked`, whose largest cases side by side fit the limit (at least
/// one: each case alone was checked).
pub(crate) fn jobs_within(
    asked: usize,
    estimates: &mut [ResourceEstimate],
    limit: &MemoryLimit,
) -> usize {
    estimates.sort_by_key(|e| std::cmp::Reverse(e.peak_bytes()));
    (1..=asked.max(1))
        .rev()
        .find(|&j| limits::side_by_side_peak(estimates.iter().take(j)) <= limit.bytes)
        .unwrap_or(1)
}

/// The scenarios of the paper's study: every built-in whose name starts with `paper_` and that
/// runs a catenary (the coupled cases and their references; the train–track-only `paper_b_*`
/// cases are left out). A built-in that fails to load is kept, to be reported.
pub fn paper_study_scenarios() -> Vec<String> {
    BUILTINS
        .iter()
        .filter(|b| b.name.starts_with("paper_"))
        .filter(|b| scenario::load_builtin(b).map_or(true, |s| s.params.catenary.is_some()))
        .map(|b| b.name.to_string())
        .collect()
}
