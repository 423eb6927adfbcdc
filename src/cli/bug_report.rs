//! The bug-report loop (docs/bug-reports.md): `ctsim info FILE.rrd` (what a recording holds),
//! `ctsim run FILE.rrd` (the recorded scenario run again, [`recorded_scenario`]) and `ctsim
//! compare A.rrd B.rrd` (what differs). The recordings are read by
//! [`ctsim::recording::reader`] and compared by [`ctsim::recording::compare`].

use std::fmt::Write as _;
use std::path::Path;
use std::process::ExitCode;

use ctsim::build_info::BuildInfo;
use ctsim::recording::compare::{self, Comparison};
use ctsim::recording::paths;
use ctsim::recording::reader::{self, EntityRows, ReadError, RecordingFile, Value};
use ctsim::recording::study as study_recording;
use ctsim::recording::text::format_number;
use ctsim::scenario::{self, Scenario, Source};
use ctsim::simulation::EndCondition;

use super::args::{CompareArgs, InfoArgs};

/// Whether the SCENARIO argument of `run` is a recording: a name ending in `.rrd`, or an
/// existing file that starts like one.
pub fn is_recording(arg: &str) -> bool {
    let path = Path::new(arg);
    arg.ends_with(".rrd") || (path.is_file() && reader::looks_like_recording(path))
}

/// The scenario recorded in `path`, for `ctsim run FILE.rrd`: parsed as this ctsim parses
/// scenarios, named as the recorded run was (a file without `name` took its file's stem), with
/// the end condition the run was run with (a `--duration-s` of the original run included).
/// Says (unless `quiet`) which ctsim made the file and warns when it is not this one.
pub fn recorded_scenario(path: &Path, quiet: bool) -> anyhow::Result<Scenario> {
    let file = reader::read(path)?;
    let running = BuildInfo::running();
    let made_by = file.made_by.as_ref().map_or_else(
        || "a ctsim that did not record its build".to_owned(),
        ToString::to_string,
    );
    if !quiet {
        eprintln!(
            "recording    {}: scenario `{}`, made by {made_by}; running it again with {running}",
            path.display(),
            file.scenario_name
        );
    }
    match &file.made_by {
        Some(b) if b.same_build(&running) && b.is_exact() => {}
        Some(b) if b.same_build(&running) => eprintln!(
            "warning: {} and this binary name the same build {}, but it is not one commit \
             exactly, so their sources may differ: the new recording may differ from it",
            path.display(),
            b.build
        ),
        _ => eprintln!(
            "warning: {} was made by {made_by}, this is {running}: the new recording may \
             differ from it",
            path.display()
        ),
    }
    let mut s = scenario::parse(
        &file.scenario_toml,
        Source::Recording(path.to_path_buf()),
        &file.scenario_name,
    )?;
    if let Some(Some(d)) = file.recorded_duration() {
        if s.params.end != EndCondition::Duration(d) {
            s = s.with_duration(d, "duration_s of the recording's inputs (--duration-s)")?;
        }
    }
    Ok(s)
}

/// Whether `a` and `b` are the same existing file.
pub fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// Prints `error: {e}` and gives exit code 2 (an unreadable recording).
fn unreadable(e: &ReadError) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::from(2)
}

/// Writes `text` to standard output; a reader that has gone (`ctsim info FILE | head`) ends
/// the output quietly instead of the panic of `print!`.
fn print_out(text: &str) -> std::io::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r,
    }
}

/// `ctsim info FILE [--json]`: what the recording holds. Exit code 2 when it cannot be read.
pub fn info_command(args: &InfoArgs) -> anyhow::Result<ExitCode> {
    let file = match reader::read(&args.file) {
        Ok(f) => f,
        Err(ReadError::Study { .. }) => return study_info(args),
        Err(e) => return Ok(unreadable(&e)),
    };
    if args.json {
        print_out(&format!(
            "{}\n",
            serde_json::to_string_pretty(&info_json(&file))?
        ))?;
    } else {
        print_out(&format_info(&file))?;
    }
    Ok(ExitCode::SUCCESS)
}

/// The scenario's `description` (read from the TOML without validating it, so that a file of
/// another ctsim version still shows it).
fn description(file: &RecordingFile) -> String {
    file.scenario_toml
        .parse::<toml::Table>()
        .ok()
        .and_then(|t| t.get("description")?.as_str().map(str::to_owned))
        .unwrap_or_default()
}

/// Which subsystems the run ran, from the `inputs` property.
fn subsystems(file: &RecordingFile) -> &'static str {
    let track = file.property_number(paths::PROPERTY_INPUTS, "track_dynamics");
    let spans = file.property_number(paths::PROPERTY_INPUTS, "catenary_spans");
    match (track, spans) {
        (Some(t), Some(s)) if t > 0.0 && s > 0.0 => {
            "coupled: train–track (B) and catenary–pantographs (A)"
        }
        (Some(_), Some(s)) if s > 0.0 => {
            "catenary only (A): immovable pantograph base, the train only places the pantographs"
        }
        (Some(_), Some(_)) => "train–track only (B), no catenary",
        _ => "not recorded",
    }
}

/// The end condition the run was run with, in words.
fn end_text(file: &RecordingFile) -> String {
    match file.recorded_duration() {
        Some(Some(d)) => format!("fixed duration {} s", format_number(d)),
        Some(None) => "until the leading pantograph leaves the section".to_owned(),
        None => "not recorded".to_owned(),
    }
}

/// The stop reason of the `results` property.
fn stop_reason(file: &RecordingFile) -> String {
    file.property_text(paths::PROPERTY_RESULTS, "stop_reason")
        .map_or_else(
            || "none recorded: the run ended before its summary (interrupted or stopped on an error)".to_owned(),
            str::to_owned,
        )
}

/// The text of `ctsim info`.
pub fn format_info(file: &RecordingFile) -> String {
    let mut o = String::new();
    let _ = (|| -> std::fmt::Result {
        writeln!(
            o,
            "recording    {} (Rerun {} format)",
            file.path.display(),
            file.rerun_version
        )?;
        writeln!(o, "scenario     {}", file.scenario_name)?;
        let d = description(file);
        if !d.is_empty() {
            writeln!(o, "             {d}")?;
        }
        let running = BuildInfo::running();
        match &file.made_by {
            Some(b) => writeln!(
                o,
                "made by      {b}{}",
                if b.same_build(&running) {
                    " (this build)".to_owned()
                } else {
                    format!(" (this is {running})")
                }
            )?,
            None => writeln!(o, "made by      a ctsim that did not record its build")?,
        }
        writeln!(o, "subsystems   {}", subsystems(file))?;
        writeln!(o, "end          {}", end_text(file))?;
        writeln!(o, "stop reason  {}", stop_reason(file))?;
        writeln!(o)?;
        match &file.summary_document {
            Some(md) => {
                writeln!(o, "summary (the recording's `summary` document)")?;
                for line in md.lines() {
                    writeln!(o, "  {line}")?;
                }
            }
            None => writeln!(o, "summary      none recorded")?,
        }
        writeln!(o)?;
        let series = file.series.len();
        writeln!(
            o,
            "entities     {} ({series} time series; samples: rows on the timelines)",
            file.entities.len()
        )?;
        let width = file.entities.keys().map(String::len).max().unwrap_or(0);
        writeln!(
            o,
            "  {:width$}  {:>6}  {:>8}",
            "entity", "static", "samples"
        )?;
        for (entity, rows) in &file.entities {
            writeln!(
                o,
                "  {entity:width$}  {:>6}  {:>8}",
                rows.static_rows, rows.samples
            )?;
        }
        Ok(())
    })();
    o
}

/// `ctsim info --json`.
#[derive(Debug, serde::Serialize)]
struct InfoJson<'a> {
    file: String,
    rerun_version: &'a str,
    scenario: ScenarioJson<'a>,
    made_by: Option<&'a BuildInfo>,
    running: BuildInfo,
    subsystems: &'static str,
    end: String,
    stop_reason: Option<&'a str>,
    summary_markdown: Option<&'a str>,
    inputs: Option<&'a std::collections::BTreeMap<String, Value>>,
    results: Option<&'a std::collections::BTreeMap<String, Value>>,
    entities: &'a std::collections::BTreeMap<String, EntityRows>,
}

/// The scenario of [`InfoJson`].
#[derive(Debug, serde::Serialize)]
struct ScenarioJson<'a> {
    name: &'a str,
    description: String,
    toml: &'a str,
}

fn info_json(file: &RecordingFile) -> InfoJson<'_> {
    InfoJson {
        file: file.path.display().to_string(),
        rerun_version: &file.rerun_version,
        scenario: ScenarioJson {
            name: &file.scenario_name,
            description: description(file),
            toml: &file.scenario_toml,
        },
        made_by: file.made_by.as_ref(),
        running: BuildInfo::running(),
        subsystems: subsystems(file),
        end: end_text(file),
        stop_reason: file.property_text(paths::PROPERTY_RESULTS, "stop_reason"),
        summary_markdown: file.summary_document.as_deref(),
        inputs: file.properties.get(paths::PROPERTY_INPUTS),
        results: file.properties.get(paths::PROPERTY_RESULTS),
        entities: &file.entities,
    }
}

/// `ctsim compare A B [--tolerance REL]`: what differs. Exit code 0 when equal within the
/// tolerance, 1 when not, 2 when either file cannot be read.
pub fn compare_command(args: &CompareArgs) -> anyhow::Result<ExitCode> {
    let study_a = matches!(reader::read(&args.a), Err(ReadError::Study { .. }));
    let study_b = matches!(reader::read(&args.b), Err(ReadError::Study { .. }));
    if study_a || study_b {
        return study_compare(args, study_a, study_b);
    }
    let a = match reader::read(&args.a) {
        Ok(f) => f,
        Err(e) => return Ok(unreadable(&e)),
    };
    let b = match reader::read(&args.b) {
        Ok(f) => f,
        Err(e) => return Ok(unreadable(&e)),
    };
    let c = compare::compare(&a, &b, args.tolerance);
    print_out(&format_comparison(&a, &b, &c))?;
    Ok(if c.equal() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// A number of the comparison: [`format_number`], `-` for none.
fn num(x: Option<f64>) -> String {
    x.map_or_else(|| "-".to_owned(), format_number)
}

/// The rows of an entity in words, `-` when absent.
fn rows(r: Option<EntityRows>) -> String {
    r.map_or_else(
        || "-".to_owned(),
        |r| format!("{} static, {} samples", r.static_rows, r.samples),
    )
}

/// The text of `ctsim compare`.
pub fn format_comparison(a: &RecordingFile, b: &RecordingFile, c: &Comparison) -> String {
    let mut o = String::new();
    let tol = c.tolerance;
    let _ = (|| -> std::fmt::Result {
        for (label, f) in [("A", a), ("B", b)] {
            let made_by = f.made_by.as_ref().map_or_else(
                || "ctsim (build not recorded)".to_owned(),
                ToString::to_string,
            );
            writeln!(
                o,
                "{label}            {}: scenario `{}`, {made_by}, Rerun {}",
                f.path.display(),
                f.scenario_name,
                f.rerun_version
            )?;
        }
        writeln!(
            o,
            "tolerance    {} relative (summary: |a − b| / max(|a|, |b|); series: |a − b| / the \
             series' largest |value|)",
            format_number(tol)
        )?;
        writeln!(o)?;
        if c.scenario_keys.is_empty() {
            let note = if c.same_scenario_text {
                ""
            } else {
                " (the texts differ in comments or layout only)"
            };
            writeln!(o, "scenario     the same keys{note}")?;
        } else {
            writeln!(o, "scenario     {} key(s) differ", c.scenario_keys.len())?;
            let width = c
                .scenario_keys
                .iter()
                .map(|k| k.key.len())
                .max()
                .unwrap_or(0);
            for k in &c.scenario_keys {
                let v = |v: &Option<String>| v.clone().unwrap_or_else(|| "(not written)".into());
                writeln!(o, "  {:width$}  A {}  B {}", k.key, v(&k.a), v(&k.b))?;
            }
        }
        writeln!(o)?;
        let differing: Vec<_> = c.differing_numbers().collect();
        let beyond = differing.iter().filter(|n| n.rel > tol).count();
        if differing.is_empty() && c.summary_texts.is_empty() {
            writeln!(
                o,
                "summary      all {} numbers equal",
                c.summary_numbers.len()
            )?;
        } else {
            writeln!(
                o,
                "summary      {} of {} numbers differ, {beyond} beyond the tolerance{}",
                differing.len(),
                c.summary_numbers.len(),
                if c.summary_texts.is_empty() {
                    String::new()
                } else {
                    format!("; {} text(s) differ", c.summary_texts.len())
                }
            )?;
            for t in &c.summary_texts {
                let v = |v: &Option<String>| v.clone().unwrap_or_else(|| "-".into());
                writeln!(o, "  {}  A {}  B {}", t.key, v(&t.a), v(&t.b))?;
            }
            if !differing.is_empty() {
                let width = differing.iter().map(|n| n.key.len()).max().unwrap_or(0);
                writeln!(
                    o,
                    "  {:width$}  {:>10}  {:>10}  {:>10}  {:>10}",
                    "key", "A", "B", "abs diff", "rel diff"
                )?;
                for n in differing {
                    writeln!(
                        o,
                        "  {:width$}  {:>10}  {:>10}  {:>10}  {:>10}{}",
                        n.key,
                        num(n.a),
                        num(n.b),
                        format_number(n.abs),
                        format_number(n.rel),
                        if n.rel <= tol { "" } else { "  *" }
                    )?;
                }
            }
        }
        writeln!(o)?;
        let differing: Vec<_> = c.differing_series().collect();
        let beyond = differing.iter().filter(|s| s.beyond(tol)).count();
        let total = c.series.len() + c.series_only_a.len() + c.series_only_b.len();
        if differing.is_empty() && c.series_only_a.is_empty() && c.series_only_b.is_empty() {
            writeln!(o, "series       all {total} equal, sample for sample")?;
        } else {
            writeln!(
                o,
                "series       {} of {total} differ, {beyond} beyond the tolerance; largest \
                 difference per series and where (step, t, x of the leading pantograph)",
                differing.len() + c.series_only_a.len() + c.series_only_b.len()
            )?;
            for (only, label) in [(&c.series_only_a, "A"), (&c.series_only_b, "B")] {
                for e in only {
                    writeln!(o, "  {e}  only in {label}")?;
                }
            }
            if !differing.is_empty() {
                let width = differing.iter().map(|s| s.entity.len()).max().unwrap_or(0);
                writeln!(
                    o,
                    "  {:width$}  {:>10}  {:>10}  {:>8}  {:>9}  {:>9}  {:>10}  {:>10}",
                    "series", "abs diff", "rel diff", "step", "t [s]", "x [m]", "A", "B"
                )?;
                for s in differing {
                    let (step, t, x) =
                        s.at.map_or(("-".to_owned(), "-".to_owned(), "-".to_owned()), |p| {
                            (
                                p.step.to_string(),
                                format!("{:.4}", p.time_s),
                                format!("{:.3}", p.position_m),
                            )
                        });
                    let (va, vb) = s.values.map_or(("-".to_owned(), "-".to_owned()), |(x, y)| {
                        (format_number(x), format_number(y))
                    });
                    writeln!(
                        o,
                        "  {:width$}  {:>10}  {:>10}  {step:>8}  {t:>9}  {x:>9}  {va:>10}  \
                         {vb:>10}{}",
                        s.entity,
                        format_number(s.max_abs),
                        format_number(s.max_rel),
                        if s.beyond(tol) { "  *" } else { "" }
                    )?;
                    if s.only_a > 0 || s.only_b > 0 {
                        writeln!(
                            o,
                            "  {:width$}  steps: {} in both, {} in A only, {} in B only",
                            "", s.common, s.only_a, s.only_b
                        )?;
                    }
                }
            }
        }
        writeln!(o)?;
        if c.entities.is_empty() {
            writeln!(
                o,
                "entities     the same entities with the same sample counts (the 3D scene is \
                 compared by its counts only)"
            )?;
        } else {
            writeln!(
                o,
                "entities     {} differ in their sample counts",
                c.entities.len()
            )?;
            for e in &c.entities {
                writeln!(o, "  {}  A {}  B {}", e.entity, rows(e.a), rows(e.b))?;
            }
        }
        writeln!(o)?;
        if c.equal() {
            writeln!(o, "result       EQUAL within the tolerance (exit code 0)")?;
        } else {
            writeln!(
                o,
                "result       DIFFERENT (exit code 1; * marks what is beyond the tolerance)"
            )?;
        }
        Ok(())
    })();
    o
}

/// `ctsim info` of a study's comparison recording: what kind, the cases, what it holds.
fn study_info(args: &InfoArgs) -> anyhow::Result<ExitCode> {
    let file = match study_recording::read(&args.file) {
        Ok(f) => f,
        Err(e) => return Ok(unreadable(&e)),
    };
    let text = |k: &str| match file.study_property(k) {
        Some(Value::Texts(t)) => t.clone(),
        _ => Vec::new(),
    };
    let number = |k: &str| match file.study_property(k) {
        Some(Value::Numbers(n)) => n.first().copied(),
        _ => None,
    };
    let kind = text("kind").first().cloned().unwrap_or_default();
    let name = text("name").first().cloned().unwrap_or_default();
    let not_recorded = text("not_recorded");
    let count = |root: &str| {
        let root = format!("{root}/");
        file.series.keys().filter(|e| e.starts_with(&root)).count()
    };
    let timelines: std::collections::BTreeSet<&String> = file
        .series
        .values()
        .flat_map(|s| s.timelines.keys())
        .collect();
    if args.json {
        let v = serde_json::json!({
            "file": file.path.display().to_string(),
            "kind": format!("{kind} comparison"),
            "name": name,
            "rerun_version": file.rerun_version,
            "cases": number("cases"),
            "recorded_cases": number("recorded_cases"),
            "not_recorded": not_recorded,
            "spacing_m": number("spacing_m"),
            "filter_hz": number("filter_hz"),
            "timelines": timelines,
            "series": file.series.iter().map(|(e, s)| (e.clone(), s.values.len())).collect::<std::collections::BTreeMap<_, _>>(),
            "entities": file.entities,
        });
        print_out(&format!("{}\n", serde_json::to_string_pretty(&v)?))?;
        return Ok(ExitCode::SUCCESS);
    }
    let mut o = String::new();
    let _ = writeln!(o, "file         {}", file.path.display());
    let _ = writeln!(
        o,
        "kind         the comparison recording of a {kind} (`ctsim study`), not of one run"
    );
    let _ = writeln!(o, "name         {name}");
    let _ = writeln!(
        o,
        "cases        {} ({} recorded)",
        number("cases").map_or_else(|| "-".into(), format_number),
        number("recorded_cases").map_or_else(|| "-".into(), format_number)
    );
    if !not_recorded.is_empty() {
        let _ = writeln!(o, "not recorded {}", not_recorded.join(", "));
    }
    let _ = writeln!(
        o,
        "traces       the contact force low-pass filtered at {} Hz and the base motion over \
         the evaluation window, every {} m",
        number("filter_hz").map_or_else(|| "-".into(), format_number),
        number("spacing_m").map_or_else(|| "-".into(), format_number)
    );
    let _ = writeln!(
        o,
        "series       {} contact force, {} differences, {} base motion, {} sweep results",
        count(study_recording::CONTACT_FORCE),
        count(study_recording::DIFFERENCE),
        count(study_recording::BASE),
        count(study_recording::SWEEP),
    );
    let bars = file
        .entities
        .keys()
        .filter(|e| e.starts_with(study_recording::RATIOS))
        .count();
    let _ = writeln!(o, "bar charts   {bars} (ratios coupled / reference)");
    let names: Vec<&str> = timelines.iter().map(|t| t.as_str()).collect();
    let _ = writeln!(o, "timelines    {}", names.join(", "));
    let _ = writeln!(o, "made with    Rerun {}", file.rerun_version);
    if let Some(doc) = &file.summary_document {
        let _ = writeln!(o, "\n{doc}");
    }
    print_out(&o)?;
    Ok(ExitCode::SUCCESS)
}

/// `ctsim compare` with a study's comparison recording: two of them are compared series by
/// series; a study's against a run's is refused.
fn study_compare(args: &CompareArgs, study_a: bool, study_b: bool) -> anyhow::Result<ExitCode> {
    if study_a != study_b {
        let (study, run) = if study_a {
            (&args.a, &args.b)
        } else {
            (&args.b, &args.a)
        };
        eprintln!(
            "error: {} is a study's comparison recording and {} is not: compare two study \
             recordings, or two runs' recordings (a study's cases are recorded as <case>.rrd \
             beside its study.rrd)",
            study.display(),
            run.display()
        );
        return Ok(ExitCode::from(2));
    }
    let a = match study_recording::read(&args.a) {
        Ok(f) => f,
        Err(e) => return Ok(unreadable(&e)),
    };
    let b = match study_recording::read(&args.b) {
        Ok(f) => f,
        Err(e) => return Ok(unreadable(&e)),
    };
    let c = study_recording::compare(&a, &b, args.tolerance);
    let mut o = String::new();
    let _ = writeln!(o, "A            {}", a.path.display());
    let _ = writeln!(o, "B            {}", b.path.display());
    let _ = writeln!(
        o,
        "series       {} in A, {} in B, {} differ",
        a.series.len(),
        b.series.len(),
        c.series.len()
    );
    for (e, in_a) in &c.only {
        let _ = writeln!(o, "  only in {}  {e}", if *in_a { "A" } else { "B" });
    }
    for (e, d) in &c.series {
        if d.is_finite() {
            let _ = writeln!(
                o,
                "  {e}: values differ by up to {} (relative)",
                format_number(*d)
            );
        } else {
            let _ = writeln!(o, "  {e}: rows differ");
        }
    }
    if c.summary {
        let _ = writeln!(o, "summary      differs");
    }
    if !c.properties.is_empty() {
        let _ = writeln!(o, "study        {} differ", c.properties.join(", "));
    }
    let _ = writeln!(
        o,
        "result       {}",
        if c.equal() { "equal" } else { "different" }
    );
    print_out(&o)?;
    Ok(if c.equal() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
