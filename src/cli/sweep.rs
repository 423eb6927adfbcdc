//! The sweep commands: `ctsim sweep check`, `ctsim sweep slurm`, `ctsim study --sweep` and
//! `ctsim study merge` (docs/sweeps.md). The expansion, the shards and the
//! merge are [`ctsim::sweep`]'s; this module prints, writes the files and gives the exit code.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::Context as _;

use super::args::{MergeArgs, StudyArgs, SweepCheckArgs, SweepSlurmArgs};
use super::commands::{check_memory, comparison_line, refuse, seconds, stop_on_ctrl_c, study_jobs};
use super::limits::{self, MemoryLimit};
use super::outputs;
use ctsim::recording::study as study_recording;
use ctsim::scenario;
use ctsim::study::{self, CaseInput, CaseStatus, StudyOptions};
use ctsim::sweep::{self, CaseRecord, Results, Shard, Sweep};

/// How many invalid cases `sweep check` lists without `--all`.
const LISTED_INVALID: usize = 20;

/// The refusal of a sweep with invalid cases: how many, the first ones, and where to look.
fn invalid_message(s: &Sweep, all: bool) -> Option<String> {
    let invalid: Vec<_> = s.invalid().collect();
    if invalid.is_empty() {
        return None;
    }
    let mut m = format!(
        "{}: {} of {} cases are invalid",
        s.file.display(),
        invalid.len(),
        s.cases.len()
    );
    let shown = if all { invalid.len() } else { LISTED_INVALID };
    for (c, e) in invalid.iter().take(shown) {
        let _ = write!(m, "\n  case {} ({}): {e}", c.index, c.name);
    }
    if invalid.len() > shown {
        let _ = write!(
            m,
            "\n  … and {} more (`ctsim sweep check --all` lists them)",
            invalid.len() - shown
        );
    }
    Some(m)
}

/// Up to `n` values of an axis, with an ellipsis in the middle.
fn some_values(values: &[toml::Value], n: usize) -> String {
    let text: Vec<String> = values.iter().map(|v| v.to_string()).collect();
    if text.len() <= n {
        text.join(", ")
    } else {
        let head = &text[..n - 1];
        format!("{}, …, {}", head.join(", "), text[text.len() - 1])
    }
}

/// `ctsim sweep check FILE`: expands the sweep, validates every case and prints the counts
/// and the estimated cost. Exit code 2 when a case is invalid or over the memory limit.
pub fn check_command(args: &SweepCheckArgs) -> anyhow::Result<ExitCode> {
    let s = sweep::load(&args.file)?;
    let limit = MemoryLimit::resolve(args.limit.memory_limit_gb);
    let recording = !args.no_recording;
    let mut o = String::new();
    let _ = writeln!(o, "sweep        {} ({})", s.name, s.file.display());
    if !s.description.is_empty() {
        let _ = writeln!(o, "             {}", s.description);
    }
    let _ = writeln!(o, "base         {}", s.base);
    let _ = writeln!(
        o,
        "axes         {} ({}), reference runs: {}",
        s.axes.len(),
        match s.combine {
            sweep::Combine::Grid => "every combination",
            sweep::Combine::Zip => "zipped: the i-th values together",
        },
        if s.reference {
            "yes, one per distinct catenary-only run of the coupled cases"
        } else {
            "no"
        }
    );
    let w = s.axes.iter().map(|a| a.key.len()).max().unwrap_or(0);
    for a in &s.axes {
        let _ = writeln!(
            o,
            "  {:w$}  {:>6} value(s): {}",
            a.key,
            a.values.len(),
            some_values(&a.values, 6)
        );
    }
    let cases = s.case_count();
    let _ = writeln!(
        o,
        "cases        {cases} + {} reference run(s) = {} runs, named {}-<index>",
        s.cases.len() - cases,
        s.cases.len(),
        s.name
    );
    let invalid = s.invalid().count();
    let _ = writeln!(
        o,
        "status       {}",
        if invalid == 0 {
            "every case valid".to_string()
        } else {
            format!("{invalid} case(s) INVALID (listed below)")
        }
    );
    let warned: Vec<(&sweep::SweepCase, &scenario::Scenario)> = s
        .cases
        .iter()
        .filter_map(|c| c.scenario.as_ref().ok().map(|sc| (c, sc)))
        .filter(|(_, sc)| !sc.warnings.is_empty())
        .collect();
    if warned.is_empty() {
        let _ = writeln!(o, "warnings     none");
    } else {
        let _ = writeln!(
            o,
            "warnings     {} case(s) carry warnings (they run; `ctsim check` explains them), e.g.",
            warned.len()
        );
        // One example of each kind of warning.
        let mut kinds = Vec::new();
        for (c, sc) in &warned {
            for w in &sc.warnings {
                let kind = std::mem::discriminant(w);
                if !kinds.contains(&kind) {
                    kinds.push(kind);
                    let n = warned
                        .iter()
                        .filter(|(_, s)| {
                            s.warnings.iter().any(|v| std::mem::discriminant(v) == kind)
                        })
                        .count();
                    let _ = writeln!(o, "  {n} like case {}: {w}", c.index);
                }
            }
        }
    }
    // The cost, from the estimates `ctsim check` prints.
    let estimates: Vec<(usize, scenario::ResourceEstimate)> = s
        .cases
        .iter()
        .filter_map(|c| {
            let sc = c.scenario.as_ref().ok()?;
            Some((c.index, scenario::estimate(&sc.params, recording, 1)))
        })
        .collect();
    let mut over = None;
    if let Some((big_i, big)) = estimates.iter().max_by_key(|(_, e)| e.peak_bytes()) {
        let total: f64 = estimates.iter().map(|(_, e)| e.wall_s()).sum();
        let mut walls: Vec<f64> = estimates.iter().map(|(_, e)| e.wall_s()).collect();
        walls.sort_by(f64::total_cmp);
        let _ = writeln!(
            o,
            "cost         estimated before anything is built, {} recordings (as `ctsim check`; \
             the costs measured on the 2-core development machine, docs/performance.md)",
            if recording { "with" } else { "without" }
        );
        let _ = writeln!(
            o,
            "  time       ≈ {:.2} core-hours in all ({} on one core); per run ≈ {} median, ≈ {} \
             the largest",
            total / 3600.0,
            seconds(total),
            seconds(walls[walls.len() / 2]),
            seconds(walls[walls.len() - 1])
        );
        let _ = writeln!(
            o,
            "  memory     the largest run (case {big_i}) peaks at ≈ {} ({})",
            limits::bytes(big.peak_bytes()),
            limits::memory_parts(big)
        );
        let fits = big.peak_bytes() <= limit.bytes;
        let _ = writeln!(
            o,
            "  limit      {}: {}",
            limit.describe(),
            if fits {
                "every run fits"
            } else {
                "EXCEEDED: `ctsim study --sweep` refuses this sweep"
            }
        );
        if !fits {
            over = Some(format!(
                "case {big_i} of {} is estimated at {}, over the memory limit of {}",
                s.file.display(),
                limits::bytes(big.peak_bytes()),
                limit.describe()
            ));
        }
        let _ = writeln!(
            o,
            "  shards     e.g. `ctsim sweep slurm {} --shards N`: the cases are balanced by \
             these estimates",
            s.file.display()
        );
    }
    print!("{o}");
    if let Some(message) = invalid_message(&s, args.all) {
        return refuse(message);
    }
    if let Some(message) = over {
        return refuse(message);
    }
    Ok(ExitCode::SUCCESS)
}

/// `ctsim study --sweep FILE [--shard K/N | --cases LIST]`: runs the sweep's cases (or a
/// shard's, or the ones listed) like `ctsim study` runs scenarios, and writes the results
/// file the merge reads (`results-<label>.toml`) with the table of these cases; a whole sweep
/// also writes `study.csv` and `study.json`. Exit codes as `ctsim study`.
pub fn study_sweep_command(args: &StudyArgs) -> anyhow::Result<ExitCode> {
    let path = args
        .sweep
        .as_ref()
        .context("study_sweep_command needs --sweep")?;
    let s = sweep::load(path)?;
    if let Some(message) = invalid_message(&s, false) {
        return refuse(format!(
            "{message}\n(the sweep runs only when every case is valid: `ctsim sweep check {}`)",
            path.display()
        ));
    }
    let recording = !args.no_recording;
    let (label, indices) = match (&args.shard, &args.cases) {
        (Some(text), _) => {
            let shard = Shard::parse(text, "--shard")?;
            (shard.label(), sweep::shard_cases(&s, shard))
        }
        (None, Some(list)) => {
            let indices = sweep::parse_cases(list, s.cases.len(), "--cases")?;
            (sweep::cases_label(&indices), indices)
        }
        (None, None) => ("all".to_string(), (1..=s.cases.len()).collect()),
    };
    let whole = args.shard.is_none() && args.cases.is_none();
    // Refused like `ctsim study` refuses a scenario over the memory limit, but before any
    // case runs (a cluster job should not start with a case that cannot).
    let limit = MemoryLimit::resolve(args.limit.memory_limit_gb);
    let mut estimates = Vec::new();
    let mut inputs = Vec::new();
    let mut warned = 0;
    for &i in &indices {
        let c = &s.cases[i - 1];
        let sc = c.scenario.as_ref().expect("every case is valid");
        match check_memory(sc, recording, &limit) {
            Ok(e) => estimates.push(e),
            Err(message) => return refuse(format!("case {i} of {}: {message}", path.display())),
        }
        warned += usize::from(!sc.warnings.is_empty());
        inputs.push(CaseInput::Ready {
            params: Box::new(sc.params.clone()),
            scenario_text: c.text.clone(),
        });
    }
    // Before anything is built: the folder and every file written into it.
    let results_name = sweep::results_file_name(&label);
    let csv_name = if whole {
        "study.csv".to_string()
    } else {
        format!("results-{label}.csv")
    };
    let traces_name = study_recording::traces_file_name(&label);
    let mut files = vec![results_name.clone(), csv_name.clone(), traces_name.clone()];
    if whole {
        files.push("study.json".into());
        files.push(study_recording::FILE_NAME.into());
    }
    if recording {
        files.extend(
            indices
                .iter()
                .map(|&i| format!("{}.rrd", s.cases[i - 1].name)),
        );
    }
    if let Err(e) = outputs::check_folder("--out", &args.out, files.iter().map(String::as_str)) {
        return refuse(e);
    }
    // The spacing of the traces from every case of the sweep, so that every shard keeps the
    // same.
    let spacing = study_recording::trace_spacing(
        s.cases
            .iter()
            .filter_map(|c| c.scenario.as_ref().ok().map(|sc| &sc.params)),
    );
    let options = StudyOptions {
        jobs: study_jobs(args.jobs, inputs.len(), &mut estimates, &limit),
        out_dir: recording.then(|| args.out.clone()),
        trace_spacing_m: Some(spacing),
        ..StudyOptions::default()
    };
    let stop = stop_on_ctrl_c("the recordings");
    if !args.quiet {
        eprintln!(
            "sweep {}: {} of its {} runs ({label}) on {} worker thread(s)",
            s.name,
            inputs.len(),
            s.cases.len(),
            options.jobs
        );
        if warned > 0 {
            eprintln!(
                "warning: {warned} of these cases carry warnings (`ctsim sweep check {}`)",
                path.display()
            );
        }
    }
    let quiet = args.quiet;
    let done = AtomicUsize::new(0);
    let total = inputs.len();
    let results = study::run_study(&inputs, &options, &stop, &|r| {
        let n = done.fetch_add(1, Ordering::Relaxed) + 1;
        if !quiet {
            let wall = r
                .summary
                .as_ref()
                .map_or_else(String::new, |s| format!(" ({:.1} s)", s.wall_time_s));
            eprintln!("  [{n}/{total}] {:<30} {}{wall}", r.name, r.status.as_str());
        }
    });
    let records: BTreeMap<usize, CaseRecord> = indices
        .iter()
        .zip(&results)
        .map(|(&i, r)| (i, CaseRecord::new(i, r, &options.config)))
        .collect();
    let manifest = s.manifest();
    let file = Results {
        sweep: manifest.clone(),
        label: label.clone(),
        assigned: indices.clone(),
        recordings: recording,
        trace_spacing_m: Some(spacing),
        case: records.values().cloned().collect(),
    };
    let results_path = args.out.join(&results_name);
    std::fs::write(&results_path, file.to_toml())
        .with_context(|| format!("cannot write {}", results_path.display()))?;
    let traces_path = args.out.join(&traces_name);
    study_recording::write_traces(
        &traces_path,
        indices
            .iter()
            .zip(&results)
            .filter(|(_, r)| r.status == CaseStatus::Completed)
            .map(|(&i, r)| (i, r.name.as_str(), r.traces.as_slice())),
    )
    .with_context(|| format!("cannot write {}", traces_path.display()))?;
    let rows = sweep::table(&manifest, &records);
    let csv = args.out.join(&csv_name);
    std::fs::write(&csv, sweep::to_csv(&manifest, &rows))
        .with_context(|| format!("cannot write {}", csv.display()))?;
    let json = args.out.join("study.json");
    if whole {
        std::fs::write(&json, sweep::to_json(&manifest, &rows, &options.config))
            .with_context(|| format!("cannot write {}", json.display()))?;
    }
    let plain: Vec<study::StudyRow> = rows.iter().map(|r| r.row.clone()).collect();
    let tables = study::format_table(&plain, &options.config);
    let mut rrd_line = None;
    if whole {
        let rrd = args.out.join(study_recording::FILE_NAME);
        let started = std::time::Instant::now();
        study_recording::write_sweep(
            &rrd,
            &manifest,
            &records,
            &rows,
            tables.clone(),
            spacing,
            std::slice::from_ref(&traces_path),
        )
        .with_context(|| format!("cannot write {}", rrd.display()))?;
        rrd_line = Some(comparison_line(&rrd, started.elapsed().as_secs_f64()));
    }
    if !args.quiet {
        println!("{tables}");
        if whole {
            println!("table        {} and {}", csv.display(), json.display());
        } else {
            println!(
                "table        {} (these cases; the comparison with a reference run in another \
                 shard is made by the merge)",
                csv.display()
            );
        }
        println!(
            "results      {} (`ctsim study merge {}` combines the shards)",
            results_path.display(),
            args.out.display()
        );
        if let Some(line) = &rrd_line {
            println!("{line}");
        }
        if recording {
            println!("recordings   {}/{}-<index>.rrd", args.out.display(), s.name);
        }
    }
    if args.quiet {
        for r in &results {
            if let Some(e) = &r.error {
                eprintln!("error: {}: {e}", r.name);
            }
        }
    }
    let status = |st: CaseStatus| results.iter().any(|r| r.status == st);
    Ok(
        if status(CaseStatus::Failed)
            || status(CaseStatus::NumericalError)
            || status(CaseStatus::Interrupted)
            || status(CaseStatus::Invalid)
        {
            ExitCode::from(1)
        } else {
            ExitCode::SUCCESS
        },
    )
}

/// A path for a shell command line: as it is when it is plain, else in single quotes.
fn shell_word(s: &str) -> String {
    if !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "/._-+=:,@%".contains(c))
    {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// `ctsim study merge DIR...`: combines the results files into one table, reports the cases
/// missing, failed or found twice and prints the command that runs them again. Exit code 0
/// when every case is there once and completed, 1 otherwise (the table is written either way).
pub fn merge_command(args: &MergeArgs) -> anyhow::Result<ExitCode> {
    let started = std::time::Instant::now();
    let files = sweep::results_files(&args.dirs)?;
    let mut results = Vec::with_capacity(files.len());
    for f in &files {
        results.push((f.clone(), Results::read(f)?));
    }
    let recordings = results.iter().all(|(_, r)| r.recordings);
    let spacing = results.iter().find_map(|(_, r)| r.trace_spacing_m);
    // Each results file's traces beside it (`results-<label>.toml`, `traces-<label>.bin`).
    let traces: Vec<PathBuf> = files
        .iter()
        .filter_map(|f| {
            let name = f.file_name()?.to_str()?;
            let label = name.strip_prefix("results-")?.strip_suffix(".toml")?;
            Some(f.with_file_name(study_recording::traces_file_name(label)))
        })
        .filter(|t| t.is_file())
        .collect();
    let m = sweep::merge(results)?;
    let out = match &args.out {
        Some(d) => d.clone(),
        None if args.dirs[0].is_dir() => args.dirs[0].clone(),
        None => args.dirs[0]
            .parent()
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf),
    };
    if let Err(e) = outputs::check_folder(
        "--out",
        &out,
        ["study.csv", "study.json", study_recording::FILE_NAME],
    ) {
        return refuse(e);
    }
    let config = study::StudyConfig::default();
    let rows = sweep::table(&m.manifest, &m.records);
    let csv = out.join("study.csv");
    let json = out.join("study.json");
    std::fs::write(&csv, sweep::to_csv(&m.manifest, &rows))
        .with_context(|| format!("cannot write {}", csv.display()))?;
    std::fs::write(&json, sweep::to_json(&m.manifest, &rows, &config))
        .with_context(|| format!("cannot write {}", json.display()))?;
    let plain: Vec<study::StudyRow> = rows.iter().map(|r| r.row.clone()).collect();
    let rrd = out.join(study_recording::FILE_NAME);
    let rrd_started = std::time::Instant::now();
    study_recording::write_sweep(
        &rrd,
        &m.manifest,
        &m.records,
        &rows,
        study::format_table(&plain, &config),
        spacing.unwrap_or(f64::NAN),
        &traces,
    )
    .with_context(|| format!("cannot write {}", rrd.display()))?;
    let rrd_line = comparison_line(&rrd, rrd_started.elapsed().as_secs_f64());
    let total = m.manifest.cases.len();
    let completed = total - m.missing.len() - m.failed.len();
    let mut o = String::new();
    let _ = writeln!(
        o,
        "merge        {} results file(s) of sweep `{}` ({}): {total} runs",
        m.files.len(),
        m.manifest.name,
        m.manifest.file
    );
    let _ = writeln!(o, "  completed  {completed} of {total}");
    if !m.missing.is_empty() {
        let _ = writeln!(
            o,
            "  missing    {} case(s): {} (in no results file: a shard that did not run or \
             did not finish)",
            m.missing.len(),
            sweep::format_cases(&m.missing)
        );
    }
    if !m.failed.is_empty() {
        let _ = writeln!(o, "  failed     {} case(s):", m.failed.len());
        for (i, status) in &m.failed {
            let error = m.records[i]
                .row
                .first()
                .and_then(|r| r.error.clone())
                .unwrap_or_default();
            let _ = writeln!(
                o,
                "    case {i} ({}): {} {error}",
                m.manifest.cases[i - 1].name,
                status.as_str()
            );
        }
    }
    if !m.duplicate.is_empty() {
        let _ = writeln!(
            o,
            "  duplicate  {} case(s) completed in more than one file (the first is kept):",
            m.duplicate.len()
        );
        for (i, in_files) in &m.duplicate {
            let names: Vec<String> = in_files.iter().map(|f| f.display().to_string()).collect();
            let _ = writeln!(o, "    case {i}: {}", names.join(", "));
        }
    }
    let _ = writeln!(
        o,
        "table        {} and {} ({} rows, merged in {:.2} s)",
        csv.display(),
        json.display(),
        rows.len(),
        started.elapsed().as_secs_f64()
    );
    let _ = writeln!(o, "{rrd_line}");
    let rerun = m.to_rerun();
    if !rerun.is_empty() {
        let _ = writeln!(
            o,
            "\nto run the missing and failed cases again, then merge:"
        );
        let _ = writeln!(
            o,
            "  ctsim study --sweep {} --cases {} --out {}{}",
            shell_word(&m.manifest.file),
            sweep::format_cases(&rerun),
            shell_word(&out.display().to_string()),
            if recordings { "" } else { " --no-recording" }
        );
        let dirs: Vec<String> = args
            .dirs
            .iter()
            .map(|d| shell_word(&d.display().to_string()))
            .collect();
        let mut dirs = dirs.join(" ");
        if !args.dirs.iter().any(|d| d == &out) {
            dirs.push(' ');
            dirs.push_str(&shell_word(&out.display().to_string()));
        }
        let _ = writeln!(o, "  ctsim study merge {dirs}");
    }
    if !m.duplicate.is_empty() {
        let _ = writeln!(
            o,
            "\nduplicates: remove the results files of runs made twice (e.g. shards of two \
             different --shards N) and merge again"
        );
    }
    if m.complete() {
        if !args.quiet {
            print!("{o}");
        }
        Ok(ExitCode::SUCCESS)
    } else {
        eprint!("{o}");
        Ok(ExitCode::from(1))
    }
}

/// A Slurm time limit, `D-HH:MM:SS`, of `seconds` rounded up to the minute.
pub fn slurm_time(seconds: f64) -> String {
    let minutes = (seconds / 60.0).ceil().max(1.0) as u64;
    let (d, h, m) = (minutes / 1440, (minutes / 60) % 24, minutes % 60);
    format!("{d}-{h:02}:{m:02}:00")
}

/// `ctsim sweep slurm FILE --shards N ...`: writes `<name>.sbatch` (the job array, task K
/// runs `ctsim study --sweep FILE --shard K/N`), `<name>-merge.sbatch` (`ctsim study merge`)
/// and `submit.sh` (submits the array, then the merge with `--dependency=afterok` on it) into
/// the output folder, and prints how to submit.
pub fn slurm_command(args: &SweepSlurmArgs) -> anyhow::Result<ExitCode> {
    let s = sweep::load(&args.file)?;
    if let Some(message) = invalid_message(&s, false) {
        return refuse(format!(
            "{message}\n(`ctsim sweep check {}`)",
            args.file.display()
        ));
    }
    let shards = args.shards as usize;
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from(&s.name));
    let script = format!("{}.sbatch", s.name);
    let merge_script = format!("{}-merge.sbatch", s.name);
    if let Err(e) = outputs::check_folder(
        "--out",
        &out,
        [script.as_str(), merge_script.as_str(), "submit.sh"],
    ) {
        return refuse(e);
    }
    let abs = |p: &Path| -> anyhow::Result<PathBuf> {
        std::path::absolute(p).with_context(|| format!("cannot make {} absolute", p.display()))
    };
    let out = abs(&out)?;
    let file = abs(&args.file)?;
    let ctsim = match &args.ctsim {
        Some(p) => abs(p)?,
        None => std::env::current_exe().context("cannot find this ctsim's path")?,
    };
    // The shards' estimated loads (the same assignment the tasks compute).
    let costs = sweep::costs(&s, true);
    let assignment = sweep::assign(&costs, shards);
    let mut load = vec![0.0f64; shards];
    let mut count = vec![0usize; shards];
    for (c, &k) in costs.iter().zip(&assignment) {
        load[k] += c;
        count[k] += 1;
    }
    let largest = load.iter().copied().fold(0.0, f64::max);
    let cpus = args.cpus_per_task as usize;
    // The cases run side by side on the task's CPUs. The estimate is the stepping on an idle
    // core; measured on a loaded machine a case took up to 1.8 times it (docs/sweeps.md,
    // "A cluster run"), so three times it, and at least 10 minutes.
    let time = args
        .time
        .clone()
        .unwrap_or_else(|| slurm_time((3.0 * largest / cpus as f64).max(600.0)));
    let q = |p: &Path| shell_word(&p.display().to_string());
    let mut common = String::new();
    if let Some(p) = &args.partition {
        let _ = writeln!(common, "#SBATCH --partition={p}");
    }
    if let Some(a) = &args.account {
        let _ = writeln!(common, "#SBATCH --account={a}");
    }
    for extra in &args.sbatch {
        let _ = writeln!(common, "#SBATCH {extra}");
    }
    let mut array = String::new();
    let _ = writeln!(array, "#!/bin/bash");
    let _ = writeln!(
        array,
        "# Written by `ctsim sweep slurm` (ctsim {}) for the sweep {}: {} runs in {shards} \
         shards,\n# the largest estimated at {} on one core. Submit with submit.sh (the \
         merge job waits for this array).",
        env!("CARGO_PKG_VERSION"),
        file.display(),
        s.cases.len(),
        seconds(largest)
    );
    let _ = writeln!(array, "#SBATCH --job-name={}", s.name);
    let _ = writeln!(array, "#SBATCH --array=1-{shards}");
    let _ = writeln!(array, "#SBATCH --cpus-per-task={cpus}");
    let _ = writeln!(array, "#SBATCH --time={time}");
    if let Some(m) = &args.mem {
        let _ = writeln!(array, "#SBATCH --mem={m}");
    }
    let _ = writeln!(array, "#SBATCH --output={}/slurm-%A_%a.out", out.display());
    array.push_str(&common);
    let _ = writeln!(array, "set -euo pipefail");
    let _ = writeln!(
        array,
        "# Task K of the array (1..{shards}) runs shard K of {shards}. N is written here rather \
         than\n# read from $SLURM_ARRAY_TASK_COUNT, so that re-submitting some of the tasks\n# \
         (sbatch --array=3,7 {script}) still runs shards 3 and 7 of {shards}."
    );
    let _ = writeln!(array, "shards={shards}");
    let _ = writeln!(
        array,
        "if [ \"${{SLURM_ARRAY_TASK_ID:-0}}\" -lt 1 ] || [ \"$SLURM_ARRAY_TASK_ID\" -gt \"$shards\" ]; then\n    \
         echo \"array task ${{SLURM_ARRAY_TASK_ID:-?}} is not a shard 1..$shards\" >&2\n    exit 2\nfi"
    );
    let _ = writeln!(
        array,
        "exec {} study --sweep {} --shard \"$SLURM_ARRAY_TASK_ID/$shards\" --out {} --jobs \
         \"${{SLURM_CPUS_PER_TASK:-{cpus}}}\" --quiet{}",
        q(&ctsim),
        q(&file),
        q(&out),
        if args.no_recording {
            " --no-recording"
        } else {
            ""
        }
    );
    let mut merge = String::new();
    let _ = writeln!(merge, "#!/bin/bash");
    let _ = writeln!(
        merge,
        "# Written by `ctsim sweep slurm`: merges the shards of {} once the array is done \
         (afterok).",
        file.display()
    );
    let _ = writeln!(merge, "#SBATCH --job-name={}-merge", s.name);
    let _ = writeln!(merge, "#SBATCH --cpus-per-task=1");
    let _ = writeln!(merge, "#SBATCH --time=0-00:30:00");
    let _ = writeln!(
        merge,
        "#SBATCH --output={}/slurm-merge-%j.out",
        out.display()
    );
    merge.push_str(&common);
    let _ = writeln!(merge, "set -euo pipefail");
    let _ = writeln!(merge, "exec {} study merge {}", q(&ctsim), q(&out));
    let submit = format!(
        "#!/bin/sh\n# Written by `ctsim sweep slurm`: submits the array of {shards} shards, then \
         the merge after it.\nset -eu\narray=$(sbatch --parsable {array})\narray=${{array%%;*}}\n\
         merge=$(sbatch --parsable --dependency=afterok:\"$array\" {merge})\nmerge=${{merge%%;*}}\n\
         echo \"array $array merge $merge\"\n",
        array = q(&out.join(&script)),
        merge = q(&out.join(&merge_script)),
    );
    let write = |name: &str, text: &str| -> anyhow::Result<()> {
        let p = out.join(name);
        std::fs::write(&p, text).with_context(|| format!("cannot write {}", p.display()))?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt as _;
            std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o755))
                .with_context(|| format!("cannot make {} executable", p.display()))?;
        }
        Ok(())
    };
    write(&script, &array)?;
    write(&merge_script, &merge)?;
    write("submit.sh", &submit)?;
    let empty = count.iter().filter(|&&n| n == 0).count();
    println!(
        "sweep        {} ({}): {} runs in {shards} shard(s) of {}–{} runs",
        s.name,
        file.display(),
        s.cases.len(),
        count.iter().min().unwrap_or(&0),
        count.iter().max().unwrap_or(&0)
    );
    println!(
        "estimate     ≈ {:.2} core-hours in all; the largest shard ≈ {} on one core; \
         --time={time} per task",
        costs.iter().sum::<f64>() / 3600.0,
        seconds(largest)
    );
    if empty > 0 {
        eprintln!("warning: {empty} shard(s) have no case (more shards than runs)");
    }
    println!("scripts      {}", out.join(&script).display());
    println!("             {}", out.join(&merge_script).display());
    println!("             {}", out.join("submit.sh").display());
    println!(
        "\nsubmit (from a login node; {} must be on a file system the nodes share):",
        out.display()
    );
    println!("  sh {}", q(&out.join("submit.sh")));
    println!(
        "or by hand:\n  array=$(sbatch --parsable {})\n  sbatch --dependency=afterok:$array {}",
        q(&out.join(&script)),
        q(&out.join(&merge_script))
    );
    println!(
        "then follow the jobs with squeue; the table is {}/study.csv. If a task fails, the merge \
         is cancelled:\nrun `ctsim study merge {}` to see which cases to run again.",
        out.display(),
        q(&out)
    );
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slurm_times_round_up_to_the_minute() {
        assert_eq!(slurm_time(1.0), "0-00:01:00");
        assert_eq!(slurm_time(600.0), "0-00:10:00");
        assert_eq!(slurm_time(3601.0), "0-01:01:00");
        assert_eq!(slurm_time(90_000.0), "1-01:00:00");
    }

    #[test]
    fn shell_words_are_quoted_only_when_needed() {
        assert_eq!(shell_word("/a/b-c_d.toml"), "/a/b-c_d.toml");
        assert_eq!(shell_word("/a b/c"), "'/a b/c'");
        assert_eq!(shell_word("it's"), "'it'\\''s'");
    }
}
