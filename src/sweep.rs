//! Parameter sweeps: a TOML file naming a base scenario and the axes to vary, expanded into
//! the cases of a study, split into shards balanced by estimated cost, and their results
//! merged back into one table (docs/sweeps.md).
//!
//! ```text
//! sweep TOML --parse (unknown keys refused, lines kept)--> SweepFile
//!            --expand (axes by dotted scenario key, grid or zip, references)--> Sweep
//!                 each case: the base scenario's TOML with the axis values set, validated
//!                 by scenario::parse like any scenario file
//!            --assign (longest estimated case first to the least loaded shard)--> shards
//! a shard's run --Results (lossless TOML: manifest of every case, the rows it ran)--> file
//! Results files --merge (every case once: missing, failed, duplicate)--> table --> CSV, JSON
//! ```
//!
//! A case is the base scenario's text with each axis key set to its value (and the sweep's
//! fixed `[set]` keys), named `<sweep>-<index>`; with `reference = true` each coupled case gets
//! the catenary-only run of the same scenario as its reference (the study's reference run),
//! one per distinct reference (`<sweep>-ref<index>`), after the cases. A case's index is its
//! place in that order (1-based): it is what the shards, the merge and `--cases` name.
//!
//! The results files are TOML because TOML floats are written by Rust's shortest round-trip
//! formatting and read back by its correctly rounded parser: a merged table is bit for bit the
//! table of the same sweep run in one process (`tests/sweep.rs`). Nothing here prints.

// A `SweepError` carries the file, the line, the key, the value and what is allowed (like
// `ScenarioError`); it is made once, at the input boundary, so its size does not matter.
#![allow(clippy::result_large_err)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use toml::Spanned;

use crate::error::ScenarioError;
use crate::scenario::{self, schema::ScenarioFile, Scenario, Source};
use crate::simulation::SimulationParams;
use crate::study::{self, CaseResult, CaseStatus, StudyConfig, StudyRow};
use crate::train_track::params::Suspension;

/// The most values one axis may have.
pub const MAX_AXIS_VALUES: usize = 100_000;
/// The most cases a sweep may expand to (references included).
pub const MAX_CASES: usize = 1_000_000;
/// The most shards.
pub const MAX_SHARDS: usize = 100_000;
/// The longest sweep name (a case name adds `-ref` and the index; scenario names take 100).
pub const MAX_NAME_LEN: usize = 80;
/// Significant digits a range's values are rounded to (so `0.1` steps give `0.3`, not
/// `0.30000000000000004`).
pub const RANGE_DIGITS: usize = 12;

/// Why a sweep file, a shard or a results file cannot be used. Like [`ScenarioError`], every
/// variant names the file, the line, the key and what is allowed; `main` maps them to exit
/// code 2.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The path.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// Not valid TOML, or a value of the wrong type, or a key the sweep format does not know.
    #[error("{file}:{line}: {message}")]
    Parse {
        /// The file.
        file: String,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A value outside what is allowed.
    #[error("{file}:{line}: `{key}` = {value}: {reason}; allowed: {allowed}")]
    Invalid {
        /// The file (or `command line`).
        file: String,
        /// 1-based line.
        line: usize,
        /// The sweep key (`axis[2].count`) or flag.
        key: String,
        /// The value as given.
        value: String,
        /// What is wrong with it.
        reason: String,
        /// What is allowed.
        allowed: String,
    },
    /// An axis or `[set]` key that is not a key of the scenario format.
    #[error(
        "{file}:{line}: `{key}` = \"{path}\" is not a scenario key ({message}); \
         keys are dotted as in docs/scenario-format.md, e.g. train.speed_m_s, \
         track.ratio, train.suspension, catenary.droppers.stiffness_n_m{}",
        if allowed.is_empty() { String::new() } else { format!("; allowed here: {}", allowed.join(", ")) }
    )]
    UnknownKey {
        /// The sweep file.
        file: String,
        /// 1-based line.
        line: usize,
        /// The sweep key naming it (`axis[1].key`, `set`).
        key: String,
        /// The dotted scenario key as given.
        path: String,
        /// What the scenario format says.
        message: String,
        /// The keys allowed at that place of the scenario format.
        allowed: Vec<String>,
    },
    /// The base scenario cannot be loaded.
    #[error("{file}:{line}: `base`: {source}")]
    Base {
        /// The sweep file.
        file: String,
        /// 1-based line.
        line: usize,
        /// Why.
        source: ScenarioError,
    },
    /// Results files that do not belong together, or a folder without any.
    #[error("{0}")]
    Results(String),
}

// ---------------------------------------------------------------------------------------------
// The format

/// The sweep file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    name: Option<Spanned<String>>,
    #[serde(default)]
    description: Option<String>,
    base: Spanned<String>,
    combine: Option<Spanned<String>>,
    reference: Option<bool>,
    #[serde(default)]
    set: BTreeMap<String, Spanned<toml::Value>>,
    #[serde(default)]
    unset: Vec<Spanned<String>>,
    #[serde(default)]
    axis: Vec<Spanned<AxisEntry>>,
}

/// `[[axis]]` as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct AxisEntry {
    key: String,
    values: Option<Vec<toml::Value>>,
    from: Option<f64>,
    to: Option<f64>,
    step: Option<f64>,
    count: Option<i64>,
    scale: Option<String>,
}

/// How the axes combine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Combine {
    /// Every combination of the axes' values (the first axis varies slowest).
    Grid,
    /// The i-th values of all axes together (all axes have the same length).
    Zip,
}

/// One axis: a scenario key and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The dotted scenario key (`train.speed_m_s`, `pantograph[1].unit`).
    pub key: String,
    /// Its values, in order.
    pub values: Vec<toml::Value>,
    /// Whether its values are a geometric series (`scale = "log"`).
    pub log: bool,
}

/// Whether a case is one of the grid's or the reference run of some of them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CaseKind {
    /// A combination of the axes' values.
    Case,
    /// The catenary-only run of a coupled case (immovable pantograph base).
    Reference,
}

/// One case of an expanded sweep.
#[derive(Debug, Clone)]
pub struct SweepCase {
    /// 1-based index in the sweep.
    pub index: usize,
    /// Scenario name: `<sweep>-<index>` or `<sweep>-ref<index>`.
    pub name: String,
    /// A case or a reference.
    pub kind: CaseKind,
    /// The axis values of a case, in the order of the axes (empty for a reference).
    pub values: Vec<toml::Value>,
    /// The index of its reference run, with `reference = true` and a coupled case.
    pub reference: Option<usize>,
    /// The scenario text of the case.
    pub text: String,
    /// The validated scenario, or why the case is invalid (its axis values named).
    pub scenario: Result<Scenario, String>,
}

/// An expanded sweep.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The sweep's name (prefix of its case names).
    pub name: String,
    /// Its description.
    pub description: String,
    /// The file it was read from.
    pub file: PathBuf,
    /// The base scenario: a path or `builtin:<name>`.
    pub base: String,
    /// Grid or zip.
    pub combine: Combine,
    /// Whether coupled cases get their reference runs.
    pub reference: bool,
    /// The axes.
    pub axes: Vec<Axis>,
    /// The cases, then the references.
    pub cases: Vec<SweepCase>,
    /// A hash of the sweep's name and case texts: results files of another sweep (or of an
    /// edited one) are refused by the merge.
    pub fingerprint: String,
}

fn line_of(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// Reads and expands a sweep file.
pub fn load(path: &Path) -> Result<Sweep, SweepError> {
    let text = std::fs::read_to_string(path).map_err(|source| SweepError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(&text, path)
}

/// Expands the sweep `text` read from `path` (a relative base path is taken from `path`'s
/// folder).
pub fn parse(text: &str, path: &Path) -> Result<Sweep, SweepError> {
    let file_label = path.display().to_string();
    let f: SweepFile = toml::from_str(text).map_err(|e| SweepError::Parse {
        file: file_label.clone(),
        line: line_of(text, e.span().map_or(0, |s| s.start)),
        message: e.message().trim().to_string(),
    })?;
    let invalid =
        |span: std::ops::Range<usize>, key: &str, value: String, reason: &str, allowed: &str| {
            SweepError::Invalid {
                file: file_label.clone(),
                line: line_of(text, span.start),
                key: key.to_string(),
                value,
                reason: reason.to_string(),
                allowed: allowed.to_string(),
            }
        };
    // The name.
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("sweep");
    let name = match &f.name {
        Some(n) => {
            let v = n.get_ref();
            if !valid_name(v) {
                return Err(invalid(
                    n.span(),
                    "name",
                    format!("\"{v}\""),
                    "not a sweep name",
                    &format!(
                        "1–{MAX_NAME_LEN} characters of A-Z a-z 0-9 _ - ., not starting with ."
                    ),
                ));
            }
            v.clone()
        }
        None if valid_name(stem) => stem.to_string(),
        None => {
            return Err(invalid(
                0..0,
                "name",
                format!("(the file stem) \"{stem}\""),
                "the file stem is not a sweep name: give `name`",
                &format!("1–{MAX_NAME_LEN} characters of A-Z a-z 0-9 _ - ., not starting with ."),
            ))
        }
    };
    let combine = match &f.combine {
        None => Combine::Grid,
        Some(c) => match c.get_ref().as_str() {
            "grid" => Combine::Grid,
            "zip" => Combine::Zip,
            other => {
                return Err(invalid(
                    c.span(),
                    "combine",
                    format!("\"{other}\""),
                    "unknown way to combine the axes",
                    "\"grid\" (every combination), \"zip\" (the i-th values together)",
                ))
            }
        },
    };
    let reference = f.reference.unwrap_or(false);
    // The base scenario: a file (relative to the sweep's folder) or a built-in.
    let base_line = line_of(text, f.base.span().start);
    let base_arg = f.base.get_ref();
    let dir = path.parent().unwrap_or(Path::new(""));
    let base_path = dir.join(base_arg);
    let base = if base_path.is_file() {
        scenario::load_file(&base_path)
    } else {
        scenario::load(base_arg)
    }
    .map_err(|source| SweepError::Base {
        file: file_label.clone(),
        line: base_line,
        source,
    })?;
    let base_label = base.source.label();
    let base_table: toml::Table =
        base.text
            .parse()
            .map_err(|e: toml::de::Error| SweepError::Parse {
                file: base_label.clone(),
                line: 1,
                message: e.message().to_string(),
            })?;
    // The fixed keys.
    let mut fixed = base_table;
    fixed.remove("name");
    // Keys of the base removed (they take their defaults), e.g. the primary-only factor of a
    // base whose suspension becomes an axis.
    for key in &f.unset {
        let line = line_of(text, key.span().start);
        let path = key.get_ref();
        check_key(path, &toml::Value::Integer(0), &file_label, line, "unset")?;
        if !unset_key(&mut fixed, path) {
            return Err(invalid(
                key.span(),
                "unset",
                format!("\"{path}\""),
                "the base scenario does not write this key",
                "keys written in the base scenario",
            ));
        }
    }
    for (key, value) in &f.set {
        let line = line_of(text, value.span().start);
        check_key(key, value.get_ref(), &file_label, line, "set")?;
        set_key(&mut fixed, key, value.get_ref().clone(), true).map_err(|reason| {
            invalid(
                value.span(),
                &format!("set.\"{key}\""),
                value.get_ref().to_string(),
                &reason,
                "a key the base scenario can take",
            )
        })?;
    }
    // The axes.
    if f.axis.is_empty() {
        return Err(invalid(
            0..0,
            "axis",
            "(none)".into(),
            "a sweep needs at least one axis",
            "one or more [[axis]] tables with `key` and `values` or a range",
        ));
    }
    let mut axes = Vec::new();
    for (i, entry) in f.axis.iter().enumerate() {
        let at = format!("axis[{}]", i + 1);
        let span = entry.span();
        let line = line_of(text, span.start);
        let a = entry.get_ref();
        let values = axis_values(a).map_err(|(k, value, reason, allowed)| {
            invalid(span.clone(), &format!("{at}.{k}"), value, &reason, &allowed)
        })?;
        if a.key == "name" {
            return Err(invalid(
                span,
                &format!("{at}.key"),
                "\"name\"".into(),
                "the sweep names its cases",
                "any scenario key but `name`",
            ));
        }
        if axes.iter().any(|b: &Axis| b.key == a.key) {
            return Err(invalid(
                span,
                &format!("{at}.key"),
                format!("\"{}\"", a.key),
                "the key is already an axis",
                "each key on one axis",
            ));
        }
        if f.set.contains_key(&a.key) {
            return Err(invalid(
                span,
                &format!("{at}.key"),
                format!("\"{}\"", a.key),
                "the key is also in [set]",
                "a key either fixed or an axis",
            ));
        }
        check_key(&a.key, &values[0], &file_label, line, &format!("{at}.key"))?;
        axes.push(Axis {
            key: a.key.clone(),
            values,
            log: a.scale.as_deref() == Some("log"),
        });
    }
    let combos = combinations(&axes, combine).map_err(|(reason, allowed)| {
        invalid(
            0..0,
            "axis",
            format!("{} axes", axes.len()),
            &reason,
            &allowed,
        )
    })?;
    // The cases.
    let total_estimate = combos.len();
    let width = digits(total_estimate + if reference { total_estimate } else { 0 });
    let mut cases = Vec::with_capacity(combos.len());
    for (i, combo) in combos.into_iter().enumerate() {
        let index = i + 1;
        let case_name = format!("{name}-{index:0width$}");
        let values: Vec<toml::Value> = combo
            .iter()
            .zip(&axes)
            .map(|(&k, a)| a.values[k].clone())
            .collect();
        let mut t = fixed.clone();
        let mut problem = None;
        for (a, v) in axes.iter().zip(&values) {
            if let Err(reason) = set_key(&mut t, &a.key, v.clone(), false) {
                problem = Some(format!("`{}`: {reason}", a.key));
            }
        }
        let (case_text, scenario) = case_scenario(t, &case_name, problem);
        let scenario = scenario.map_err(|e| format!("{}: {e}", describe_values(&axes, &values)));
        cases.push(SweepCase {
            index,
            name: case_name,
            kind: CaseKind::Case,
            values,
            reference: None,
            text: case_text,
            scenario,
        });
    }
    // The references: one per distinct catenary-only run.
    if reference {
        let mut refs: Vec<SweepCase> = Vec::new();
        let mut keys: Vec<SimulationParams> = Vec::new();
        let first = cases.len();
        for case in &mut cases {
            let Ok(s) = &case.scenario else { continue };
            if study::role(&s.params) != study::Role::Coupled {
                continue;
            }
            let mut t: toml::Table = case.text.parse().expect("a case's text is TOML");
            let run = t
                .entry("run")
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            if let Some(run) = run.as_table_mut() {
                run.insert("subsystems".into(), "catenary_only".into());
                // Two-way coupling needs both subsystems; the reference has no base motion.
                run.remove("coupling");
            }
            let key = reference_key(&s.params);
            let j = match keys.iter().position(|k| *k == key) {
                Some(j) => j,
                None => {
                    let index = first + refs.len() + 1;
                    let ref_name = format!("{name}-ref{index:0width$}");
                    let (ref_text, scenario) = case_scenario(t, &ref_name, None);
                    let scenario =
                        scenario.map_err(|e| format!("the reference of case {}: {e}", case.index));
                    refs.push(SweepCase {
                        index,
                        name: ref_name,
                        kind: CaseKind::Reference,
                        values: Vec::new(),
                        reference: None,
                        text: ref_text,
                        scenario,
                    });
                    keys.push(key);
                    refs.len() - 1
                }
            };
            case.reference = Some(first + j + 1);
        }
        cases.extend(refs);
    }
    if cases.len() > MAX_CASES {
        return Err(invalid(
            0..0,
            "axis",
            format!("{} cases", cases.len()),
            "too many cases",
            &format!("at most {MAX_CASES}"),
        ));
    }
    let fingerprint = fingerprint(&name, &cases);
    Ok(Sweep {
        name,
        description: f.description.unwrap_or_default(),
        file: path.to_path_buf(),
        base: base_label,
        combine,
        reference,
        axes,
        cases,
        fingerprint,
    })
}

fn valid_name(s: &str) -> bool {
    !s.is_empty()
        && s.len() <= MAX_NAME_LEN
        && !s.starts_with('.')
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))
}

fn digits(n: usize) -> usize {
    n.max(1).to_string().len()
}

/// `train.speed_m_s = 50, track.ratio = 2`.
pub fn describe_values(axes: &[Axis], values: &[toml::Value]) -> String {
    axes.iter()
        .zip(values)
        .map(|(a, v)| format!("{} = {v}", a.key))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The text of a case (its table with its name) and the scenario it validates to.
fn case_scenario(
    mut t: toml::Table,
    name: &str,
    problem: Option<String>,
) -> (String, Result<Scenario, String>) {
    t.insert("name".into(), name.into());
    let text = toml::to_string(&t).expect("a TOML table serialises");
    if let Some(p) = problem {
        return (text, Err(p));
    }
    let scenario = scenario::parse(&text, Source::File(PathBuf::from(name)), name)
        .map_err(|e| scenario_error(&e));
    (text, scenario)
}

/// A scenario error without the generated case's file name and line (they mean nothing to
/// the reader of the sweep file): the key, the value and what is allowed.
fn scenario_error(e: &ScenarioError) -> String {
    match e {
        ScenarioError::OutOfRange {
            key,
            value,
            allowed,
            ..
        } => format!("`{key}` = {value} is out of range; allowed: {allowed}"),
        ScenarioError::Conflict { key, reason, .. } => format!("`{key}` {reason}"),
        ScenarioError::Parse { message, .. } => message.clone(),
        other => other.to_string(),
    }
}

/// What decides a reference run: its parameters but for the name and what a catenary-only
/// run does not simulate (the foundation, the rail and the suspension: the base does not move, the train only
/// places the pantographs). Two coupled cases with equal keys share one reference.
fn reference_key(p: &SimulationParams) -> SimulationParams {
    let mut k = p.clone();
    k.name = String::new();
    k.track_dynamics = false;
    k.two_way_coupling = false;
    // The foundation and the rail are not simulated (the track is only drawn).
    k.train_track.track.segments = Vec::new();
    k.train_track.track.rail = crate::train_track::params::RailBeam::default();
    k.train_track.train.suspension = Suspension::TwoStage;
    k
}

/// Checks that `path` is a key of the scenario format, by reading a file holding only it.
fn check_key(
    path: &str,
    value: &toml::Value,
    file: &str,
    line: usize,
    at: &str,
) -> Result<(), SweepError> {
    let mut t = toml::Table::new();
    let unknown = |message: String, allowed: Vec<String>| SweepError::UnknownKey {
        file: file.to_string(),
        line,
        key: at.to_string(),
        path: path.to_string(),
        message,
        allowed,
    };
    set_key(&mut t, path, value.clone(), true).map_err(|m| unknown(m, Vec::new()))?;
    let text = toml::to_string(&t).expect("a TOML table serialises");
    match ScenarioFile::from_toml(&text) {
        Err(ScenarioError::UnknownKey { key, allowed, .. }) => {
            Err(unknown(format!("unknown key `{key}`"), allowed))
        }
        // A wrong value is the cases' business (each is validated and names its values).
        _ => Ok(()),
    }
}

/// One segment of a dotted key: a table key, or an entry of an array of tables (1-based).
fn segments(path: &str) -> Result<Vec<(String, Option<usize>)>, String> {
    if path.is_empty() {
        return Err("an empty key".into());
    }
    path.split('.')
        .map(|seg| {
            let (name, index) = match seg.find('[') {
                None => (seg, None),
                Some(open) => {
                    let inner = seg[open + 1..]
                        .strip_suffix(']')
                        .ok_or_else(|| format!("`{seg}`: an index is written `name[n]`"))?;
                    let n: usize = inner
                        .parse()
                        .ok()
                        .filter(|&n| n >= 1)
                        .ok_or_else(|| format!("`{seg}`: the index is 1, 2, …"))?;
                    (&seg[..open], Some(n))
                }
            };
            if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(format!("`{seg}` is not a key name"));
            }
            Ok((name.to_string(), index))
        })
        .collect()
}

/// Sets `path` in `t` to `value`, creating the tables on the way; `name[n]` is the n-th entry
/// of an array of tables, which must exist unless `create` (the key check).
fn set_key(
    t: &mut toml::Table,
    path: &str,
    value: toml::Value,
    create: bool,
) -> Result<(), String> {
    let segs = segments(path)?;
    let mut table = t;
    let last = segs.len() - 1;
    for (i, (name, index)) in segs.iter().enumerate() {
        if i == last && index.is_none() {
            table.insert(name.clone(), value);
            return Ok(());
        }
        let entry = table.entry(name.clone()).or_insert_with(|| match index {
            None => toml::Value::Table(toml::Table::new()),
            Some(_) => toml::Value::Array(Vec::new()),
        });
        let next = match (index, entry) {
            (None, toml::Value::Table(inner)) => inner,
            (Some(n), toml::Value::Array(list)) => {
                if list.len() < *n {
                    if !create {
                        return Err(format!(
                            "the base scenario has {} `{name}` entries, not {n}",
                            list.len()
                        ));
                    }
                    list.resize_with(*n, || toml::Value::Table(toml::Table::new()));
                }
                match &mut list[n - 1] {
                    toml::Value::Table(inner) => inner,
                    _ => return Err(format!("`{name}[{n}]` is not a table")),
                }
            }
            (None, _) => return Err(format!("`{name}` is a value, not a table")),
            (Some(_), _) => return Err(format!("`{name}` is not an array of tables")),
        };
        if i == last {
            // `name[n]` itself: the value replaces the entry.
            match value {
                toml::Value::Table(v) => {
                    *next = v;
                    return Ok(());
                }
                _ => return Err(format!("`{path}` is a table: its value must be one")),
            }
        }
        table = next;
    }
    unreachable!("the loop returns at the last segment")
}

/// Removes `path` from `t`; whether it was there.
fn unset_key(t: &mut toml::Table, path: &str) -> bool {
    let Ok(segs) = segments(path) else {
        return false;
    };
    let mut table = t;
    for (i, (name, index)) in segs.iter().enumerate() {
        if i + 1 == segs.len() && index.is_none() {
            return table.remove(name).is_some();
        }
        let next = match (index, table.get_mut(name)) {
            (None, Some(toml::Value::Table(inner))) => inner,
            (Some(n), Some(toml::Value::Array(list))) => match list.get_mut(n - 1) {
                Some(toml::Value::Table(inner)) => inner,
                _ => return false,
            },
            _ => return false,
        };
        table = next;
    }
    false
}

/// An axis' values (list or range), or the key, the value, why and what is allowed.
fn axis_values(a: &AxisEntry) -> Result<Vec<toml::Value>, (String, String, String, String)> {
    let err = |k: &str, v: String, reason: &str, allowed: &str| {
        Err((k.to_string(), v, reason.to_string(), allowed.to_string()))
    };
    let range_keys = a.from.is_some() || a.to.is_some() || a.step.is_some() || a.count.is_some();
    if let Some(values) = &a.values {
        if range_keys || a.scale.is_some() {
            return err(
                "values",
                "[…]".into(),
                "a list and a range together",
                "either `values` or `from`, `to` and `step` or `count`",
            );
        }
        if values.is_empty() || values.len() > MAX_AXIS_VALUES {
            return err(
                "values",
                format!("{} values", values.len()),
                "not a list of values",
                &format!("1 to {MAX_AXIS_VALUES} values"),
            );
        }
        return Ok(values.clone());
    }
    let (Some(from), Some(to)) = (a.from, a.to) else {
        return err(
            "key",
            format!("\"{}\"", a.key),
            "no values",
            "`values = [...]`, or a range: `from`, `to` and `step` or `count` (and `scale`)",
        );
    };
    let log = match a.scale.as_deref() {
        None | Some("linear") => false,
        Some("log") => true,
        Some(other) => {
            return err(
                "scale",
                format!("\"{other}\""),
                "unknown scale",
                "\"linear\", \"log\"",
            )
        }
    };
    if !from.is_finite() {
        return err("from", from.to_string(), "not finite", "a finite number");
    }
    if !(to.is_finite() && to > from) {
        return err(
            "to",
            to.to_string(),
            "not above `from`",
            &format!("a finite number > from = {from}"),
        );
    }
    if log && from <= 0.0 {
        return err(
            "from",
            from.to_string(),
            "a logarithmic range starts above 0",
            "> 0 with scale = \"log\"",
        );
    }
    let raw: Vec<f64> = match (a.step, a.count) {
        (Some(_), Some(_)) => {
            return err(
                "step",
                "…".into(),
                "`step` and `count` together",
                "one of them",
            )
        }
        (None, None) => {
            return err(
                "to",
                to.to_string(),
                "a range needs `step` or `count`",
                "`step` > 0 (linear) or `count` ≥ 2",
            )
        }
        (Some(step), None) => {
            if log {
                return err(
                    "step",
                    step.to_string(),
                    "a logarithmic range is given by its `count`",
                    "`count` ≥ 2 with scale = \"log\"",
                );
            }
            if !(step.is_finite() && step > 0.0) {
                return err(
                    "step",
                    step.to_string(),
                    "not a step",
                    "a finite number > 0",
                );
            }
            // `to` is kept when it is a whole number of steps away, up to rounding.
            let n = ((to - from) / step * (1.0 + 1e-12) + 1e-9).floor();
            if n + 1.0 > MAX_AXIS_VALUES as f64 {
                return err(
                    "step",
                    step.to_string(),
                    &format!("{} values", n + 1.0),
                    &format!("at most {MAX_AXIS_VALUES} values"),
                );
            }
            (0..=n as usize).map(|k| from + k as f64 * step).collect()
        }
        (None, Some(count)) => {
            if !(2..=MAX_AXIS_VALUES as i64).contains(&count) {
                return err(
                    "count",
                    count.to_string(),
                    "not a count of values",
                    &format!("an integer 2..={MAX_AXIS_VALUES} (one value: `values = [x]`)"),
                );
            }
            let n = (count - 1) as f64;
            (0..count)
                .map(|k| {
                    let u = k as f64 / n;
                    if k == 0 {
                        from
                    } else if k == count - 1 {
                        to
                    } else if log {
                        from * (to / from).powf(u)
                    } else {
                        from + (to - from) * u
                    }
                })
                .collect()
        }
    };
    Ok(raw.into_iter().map(|v| number(round_digits(v))).collect())
}

/// `v` to [`RANGE_DIGITS`] significant digits.
pub fn round_digits(v: f64) -> f64 {
    format!("{:.*e}", RANGE_DIGITS - 1, v)
        .parse()
        .expect("a formatted float parses")
}

/// A whole number as a TOML integer (integer keys take it, real keys too), else a float.
fn number(v: f64) -> toml::Value {
    if v.fract() == 0.0 && v.abs() < 9.0e15 {
        toml::Value::Integer(v as i64)
    } else {
        toml::Value::Float(v)
    }
}

/// The value indices of each case.
fn combinations(axes: &[Axis], combine: Combine) -> Result<Vec<Vec<usize>>, (String, String)> {
    match combine {
        Combine::Zip => {
            let n = axes[0].values.len();
            if let Some(b) = axes.iter().find(|b| b.values.len() != n) {
                let lengths: Vec<String> = axes
                    .iter()
                    .map(|a| format!("{} has {}", a.key, a.values.len()))
                    .collect();
                return Err((
                    format!(
                        "zipped axes of different lengths (`{}`; {})",
                        b.key,
                        lengths.join(", ")
                    ),
                    "axes of the same length with combine = \"zip\", or combine = \"grid\"".into(),
                ));
            }
            Ok((0..n).map(|i| vec![i; axes.len()]).collect())
        }
        Combine::Grid => {
            let total = axes
                .iter()
                .try_fold(1usize, |acc, a| acc.checked_mul(a.values.len()))
                .filter(|&t| t <= MAX_CASES);
            let Some(total) = total else {
                return Err((
                    "the grid has too many cases".into(),
                    format!("at most {MAX_CASES} cases"),
                ));
            };
            let mut out = Vec::with_capacity(total);
            let mut idx = vec![0usize; axes.len()];
            for _ in 0..total {
                out.push(idx.clone());
                // The last axis varies fastest.
                for d in (0..axes.len()).rev() {
                    idx[d] += 1;
                    if idx[d] < axes[d].values.len() {
                        break;
                    }
                    idx[d] = 0;
                }
            }
            Ok(out)
        }
    }
}

/// FNV-1a (64 bits) of the name and the case texts, in hex.
fn fingerprint(name: &str, cases: &[SweepCase]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
        h ^= 0xff;
        h = h.wrapping_mul(0x0100_0000_01b3);
    };
    eat(name.as_bytes());
    for c in cases {
        eat(c.text.as_bytes());
    }
    format!("{h:016x}")
}

impl Sweep {
    /// The invalid cases.
    pub fn invalid(&self) -> impl Iterator<Item = (&SweepCase, &str)> {
        self.cases
            .iter()
            .filter_map(|c| c.scenario.as_ref().err().map(|e| (c, e.as_str())))
    }

    /// The number of grid (or zipped) cases, without the references.
    pub fn case_count(&self) -> usize {
        self.cases
            .iter()
            .filter(|c| c.kind == CaseKind::Case)
            .count()
    }

    /// The manifest of every case (what the merge expects).
    pub fn manifest(&self) -> Manifest {
        Manifest {
            name: self.name.clone(),
            file: self.file.display().to_string(),
            fingerprint: self.fingerprint.clone(),
            axes: self.axes.iter().map(|a| a.key.clone()).collect(),
            log_axes: self
                .axes
                .iter()
                .filter(|a| a.log)
                .map(|a| a.key.clone())
                .collect(),
            cases: self
                .cases
                .iter()
                .map(|c| CaseEntry {
                    index: c.index,
                    name: c.name.clone(),
                    kind: c.kind,
                    reference: c.reference,
                    values: c.values.clone(),
                })
                .collect(),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Sharding

/// Shard `k` of `n` (1-based: `--shard 1/4` … `--shard 4/4`, as Slurm numbers the tasks of
/// `--array=1-4`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, 1..=n.
    pub k: usize,
    /// The number of shards.
    pub n: usize,
}

impl Shard {
    /// Reads `K/N` (the value of `flag`).
    pub fn parse(s: &str, flag: &str) -> Result<Self, SweepError> {
        let bad = |reason: &str| {
            SweepError::Invalid {
            file: "command line".into(),
            line: 1,
            key: flag.to_string(),
            value: s.to_string(),
            reason: reason.to_string(),
            allowed: format!("K/N with 1 ≤ K ≤ N ≤ {MAX_SHARDS} (e.g. 2/8; in a Slurm array --array=1-N: $SLURM_ARRAY_TASK_ID/N)"),
        }
        };
        let (k, n) = s.split_once('/').ok_or_else(|| bad("not K/N"))?;
        let k: usize = k
            .trim()
            .parse()
            .map_err(|_| bad("K is not a whole number"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| bad("N is not a whole number"))?;
        if n == 0 || n > MAX_SHARDS {
            return Err(bad("N out of range"));
        }
        if k == 0 || k > n {
            return Err(bad("K out of range (the shards are numbered from 1)"));
        }
        Ok(Self { k, n })
    }

    /// `shard-K-of-N`.
    pub fn label(&self) -> String {
        format!("shard-{}-of-{}", self.k, self.n)
    }
}

/// The shard (0-based) of each case, balanced by `costs`: the costliest case first (ties: the
/// lower index) to the shard with the least cost so far (ties: the lower shard). Deterministic,
/// and within one largest case of the best balance (longest processing time first).
pub fn assign(costs: &[f64], shards: usize) -> Vec<usize> {
    let shards = shards.max(1);
    let mut order: Vec<usize> = (0..costs.len()).collect();
    order.sort_by(|&a, &b| costs[b].total_cmp(&costs[a]).then(a.cmp(&b)));
    let mut load = vec![0.0f64; shards];
    let mut out = vec![0; costs.len()];
    for i in order {
        let s = (0..shards)
            .min_by(|&a, &b| load[a].total_cmp(&load[b]).then(a.cmp(&b)))
            .expect("at least one shard");
        load[s] += costs[i].max(0.0);
        out[i] = s;
    }
    out
}

/// The estimated cost of each case [s] (`scenario::estimate` on one core, with or without a
/// recording); 0 for an invalid case.
pub fn costs(sweep: &Sweep, recording: bool) -> Vec<f64> {
    sweep
        .cases
        .iter()
        .map(|c| {
            c.scenario.as_ref().map_or(0.0, |s| {
                scenario::estimate(&s.params, recording, 1).wall_s()
            })
        })
        .collect()
}

/// The indices (1-based) of the cases of `shard`. The costs are those of runs with their
/// recordings whether or not the shard records, so every shard of a sweep computes the same
/// assignment.
pub fn shard_cases(sweep: &Sweep, shard: Shard) -> Vec<usize> {
    let a = assign(&costs(sweep, true), shard.n);
    sweep
        .cases
        .iter()
        .zip(a)
        .filter(|(_, s)| s + 1 == shard.k)
        .map(|(c, _)| c.index)
        .collect()
}

/// Reads a list of case indices, `3,7-9,12` (the value of `flag`), each in 1..=`total`.
pub fn parse_cases(s: &str, total: usize, flag: &str) -> Result<Vec<usize>, SweepError> {
    let bad = |reason: String| SweepError::Invalid {
        file: "command line".into(),
        line: 1,
        key: flag.to_string(),
        value: s.to_string(),
        reason,
        allowed: format!("case indices 1..={total} and ranges, e.g. 3,7-9,12"),
    };
    let mut out = Vec::new();
    for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let num = |t: &str| {
            t.trim()
                .parse::<usize>()
                .ok()
                .filter(|&i| (1..=total).contains(&i))
                .ok_or_else(|| bad(format!("`{t}` is not a case of the sweep")))
        };
        match part.split_once('-') {
            Some((a, b)) => {
                let (a, b) = (num(a)?, num(b)?);
                if b < a {
                    return Err(bad(format!("`{part}` is an empty range")));
                }
                out.extend(a..=b);
            }
            None => out.push(num(part)?),
        }
    }
    if out.is_empty() {
        return Err(bad("no case".into()));
    }
    out.sort_unstable();
    out.dedup();
    Ok(out)
}

/// `3,7-9,12` from sorted indices.
pub fn format_cases(indices: &[usize]) -> String {
    let mut parts = Vec::new();
    let mut i = 0;
    while i < indices.len() {
        let mut j = i;
        while j + 1 < indices.len() && indices[j + 1] == indices[j] + 1 {
            j += 1;
        }
        parts.push(if j > i {
            format!("{}-{}", indices[i], indices[j])
        } else {
            indices[i].to_string()
        });
        i = j + 1;
    }
    parts.join(",")
}

// ---------------------------------------------------------------------------------------------
// Results files and the merge

/// Every case of a sweep, as the results files carry it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The sweep's name.
    pub name: String,
    /// The sweep file as given.
    pub file: String,
    /// [`Sweep::fingerprint`].
    pub fingerprint: String,
    /// The axis keys.
    pub axes: Vec<String>,
    /// The keys of the axes with `scale = "log"` (the comparison recording plots against
    /// their logarithm); absent in the results files of a ctsim from before it.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub log_axes: Vec<String>,
    /// The cases.
    pub cases: Vec<CaseEntry>,
}

/// One case of the manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseEntry {
    /// 1-based index.
    pub index: usize,
    /// Scenario name.
    pub name: String,
    /// Case or reference.
    pub kind: CaseKind,
    /// The index of its reference.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<usize>,
    /// Its axis values.
    pub values: Vec<toml::Value>,
}

/// What a run of some of the cases wrote: the manifest, which cases it was given and, per
/// case, its rows without the comparison (the comparison with a reference run elsewhere is
/// made by the merge).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Results {
    /// The sweep.
    pub sweep: Manifest,
    /// `shard-K-of-N`, or `cases-…` for a re-run of chosen cases.
    pub label: String,
    /// The indices of the cases it was given.
    pub assigned: Vec<usize>,
    /// Whether the cases were recorded (a re-run does the same).
    pub recordings: bool,
    /// The spacing of the traces its cases kept for the comparison recording
    /// (`traces-<label>.bin`) [m]; absent in the results of a ctsim from before it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trace_spacing_m: Option<f64>,
    /// The cases it ran.
    pub case: Vec<CaseRecord>,
}

/// One case's results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseRecord {
    /// 1-based index.
    pub index: usize,
    /// How it ended.
    pub status: CaseStatus,
    /// Its rows (`study::case_rows`).
    pub row: Vec<StudyRow>,
}

impl CaseRecord {
    /// The record of case `index` from its result.
    pub fn new(index: usize, result: &CaseResult, config: &StudyConfig) -> Self {
        Self {
            index,
            status: result.status,
            row: study::case_rows(result, config),
        }
    }
}

/// The file name of a results file: `results-<label>.toml`.
pub fn results_file_name(label: &str) -> String {
    format!("results-{label}.toml")
}

/// The label of a run of chosen cases: `cases-` and a hash of the list (two re-runs of
/// different cases do not collide).
pub fn cases_label(indices: &[usize]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in format_cases(indices).bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("cases-{:08x}", h as u32)
}

impl Results {
    /// As TOML (lossless).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("the results serialise")
    }

    /// Reads a results file.
    pub fn read(path: &Path) -> Result<Self, SweepError> {
        let text = std::fs::read_to_string(path).map_err(|source| SweepError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mut r: Self = toml::from_str(&text).map_err(|e| SweepError::Parse {
            file: path.display().to_string(),
            line: line_of(&text, e.span().map_or(0, |s| s.start)),
            message: format!("not a ctsim results file: {}", e.message().trim()),
        })?;
        // TOML has no null: the missing acceleration columns come back as such.
        let columns = study::acceleration_columns();
        for c in &mut r.case {
            for row in &mut c.row {
                for col in &columns {
                    row.accelerations.entry(col.clone()).or_insert(None);
                }
            }
        }
        Ok(r)
    }
}

/// One row of a sweep's table: the case, its axis values and the study row.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    /// 1-based case index.
    pub case: usize,
    /// Its axis values (empty for a reference).
    pub values: Vec<toml::Value>,
    /// The row.
    pub row: StudyRow,
}

/// The table of `records` (by case index) in the order of the manifest, each coupled case
/// compared with its reference when the reference's record is there.
pub fn table(manifest: &Manifest, records: &BTreeMap<usize, CaseRecord>) -> Vec<SweepRow> {
    let mut out = Vec::new();
    for c in &manifest.cases {
        let Some(rec) = records.get(&c.index) else {
            continue;
        };
        let reference = c
            .reference
            .and_then(|j| Some((manifest.cases.get(j.checked_sub(1)?)?, records.get(&j)?)));
        for row in &rec.row {
            let mut row = row.clone();
            if let Some((entry, r)) = reference {
                study::compare_with_reference(&mut row, &entry.name, &r.row);
            }
            out.push(SweepRow {
                case: c.index,
                values: c.values.clone(),
                row,
            });
        }
    }
    out
}

/// A value in a CSV cell: strings without quotes.
fn cell(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// The sweep's table as CSV: `case`, one column per axis key, then the study's columns.
pub fn to_csv(manifest: &Manifest, rows: &[SweepRow]) -> String {
    let mut header = vec!["case".to_string()];
    header.extend(manifest.axes.iter().cloned());
    let n = manifest.axes.len();
    study::to_csv_with(
        &header,
        rows.iter().map(|r| {
            let mut lead = vec![r.case.to_string()];
            lead.extend((0..n).map(|i| r.values.get(i).map_or_else(String::new, cell)));
            (lead, &r.row)
        }),
    )
}

#[derive(Serialize)]
struct JsonRow<'a> {
    case: usize,
    axes: BTreeMap<&'a str, &'a toml::Value>,
    #[serde(flatten)]
    row: &'a StudyRow,
}

#[derive(Serialize)]
struct JsonDocument<'a> {
    sweep: &'a str,
    fingerprint: &'a str,
    axes: &'a [String],
    cases: usize,
    differences: &'static str,
    transient_window_s: f64,
    zone_m: (f64, f64),
    uplift_arm_m: f64,
    rows: Vec<JsonRow<'a>>,
}

/// The sweep's table as pretty JSON: the sweep, the conventions of the study's JSON and the
/// rows, each with its case index and axis values.
pub fn to_json(manifest: &Manifest, rows: &[SweepRow], config: &StudyConfig) -> String {
    let doc = JsonDocument {
        sweep: &manifest.name,
        fingerprint: &manifest.fingerprint,
        axes: &manifest.axes,
        cases: manifest.cases.len(),
        differences: study::DIFFERENCES,
        transient_window_s: config.transient_window_s,
        zone_m: config.zone_m,
        uplift_arm_m: config.uplift_arm_m,
        rows: rows
            .iter()
            .map(|r| JsonRow {
                case: r.case,
                axes: manifest
                    .axes
                    .iter()
                    .map(String::as_str)
                    .zip(&r.values)
                    .collect(),
                row: &r.row,
            })
            .collect(),
    };
    serde_json::to_string_pretty(&doc).expect("the table serialises") + "\n"
}

/// What the merge found.
#[derive(Debug, Clone, PartialEq)]
pub struct Merge {
    /// The sweep.
    pub manifest: Manifest,
    /// The record used for each case found (completed if any was).
    pub records: BTreeMap<usize, CaseRecord>,
    /// Cases no results file holds.
    pub missing: Vec<usize>,
    /// Cases whose every record failed (or was interrupted or invalid), with their status.
    pub failed: Vec<(usize, CaseStatus)>,
    /// Cases completed in more than one file, with those files.
    pub duplicate: Vec<(usize, Vec<PathBuf>)>,
    /// The results files read.
    pub files: Vec<PathBuf>,
}

impl Merge {
    /// Whether every case is there exactly once and completed.
    pub fn complete(&self) -> bool {
        self.missing.is_empty() && self.failed.is_empty() && self.duplicate.is_empty()
    }

    /// The cases to run again: the missing and the failed ones.
    pub fn to_rerun(&self) -> Vec<usize> {
        let mut v: Vec<usize> = self
            .missing
            .iter()
            .copied()
            .chain(self.failed.iter().map(|f| f.0))
            .collect();
        v.sort_unstable();
        v
    }
}

/// The results files in `paths`: a folder's `results-*.toml` files (in name order), or a file.
pub fn results_files(paths: &[PathBuf]) -> Result<Vec<PathBuf>, SweepError> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let entries = std::fs::read_dir(p).map_err(|source| SweepError::Io {
                path: p.clone(),
                source,
            })?;
            let mut found: Vec<PathBuf> = entries
                .filter_map(Result::ok)
                .map(|e| e.path())
                .filter(|f| {
                    f.file_name()
                        .and_then(|n| n.to_str())
                        .is_some_and(|n| n.starts_with("results-") && n.ends_with(".toml"))
                })
                .collect();
            if found.is_empty() {
                return Err(SweepError::Results(format!(
                    "{} holds no results file (results-*.toml, written by `ctsim study --sweep`)",
                    p.display()
                )));
            }
            found.sort();
            out.extend(found);
        } else if p.is_file() {
            out.push(p.clone());
        } else {
            return Err(SweepError::Io {
                path: p.clone(),
                source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such file or folder"),
            });
        }
    }
    out.dedup();
    Ok(out)
}

/// Merges results (`(file, results)` in the order read): every case of the manifest once. A
/// case completed in one file is taken from it even if another file has it failed (a re-run);
/// completed in several it is a duplicate (the first is taken); found only failed it is
/// failed (its first record is taken, so the table shows the error).
pub fn merge(results: Vec<(PathBuf, Results)>) -> Result<Merge, SweepError> {
    let Some((first_file, first)) = results.first() else {
        return Err(SweepError::Results("no results file to merge".into()));
    };
    let manifest = first.sweep.clone();
    for (f, r) in &results {
        if r.sweep.fingerprint != manifest.fingerprint
            || r.sweep.cases.len() != manifest.cases.len()
        {
            return Err(SweepError::Results(format!(
                "{} is of another sweep than {} (sweep `{}`, fingerprint {}, {} cases against \
                 `{}`, {}, {} cases): merge the results of one sweep file, unchanged since the \
                 shards ran",
                f.display(),
                first_file.display(),
                r.sweep.name,
                r.sweep.fingerprint,
                r.sweep.cases.len(),
                manifest.name,
                manifest.fingerprint,
                manifest.cases.len()
            )));
        }
    }
    let mut found: BTreeMap<usize, Vec<(usize, &CaseRecord)>> = BTreeMap::new();
    for (fi, (f, r)) in results.iter().enumerate() {
        for c in &r.case {
            if !(1..=manifest.cases.len()).contains(&c.index) {
                return Err(SweepError::Results(format!(
                    "{}: case {} is not a case of sweep `{}` (1..={})",
                    f.display(),
                    c.index,
                    manifest.name,
                    manifest.cases.len()
                )));
            }
            found.entry(c.index).or_default().push((fi, c));
        }
    }
    let mut m = Merge {
        manifest: manifest.clone(),
        records: BTreeMap::new(),
        missing: Vec::new(),
        failed: Vec::new(),
        duplicate: Vec::new(),
        files: results.iter().map(|(f, _)| f.clone()).collect(),
    };
    for c in &manifest.cases {
        let Some(list) = found.get(&c.index) else {
            m.missing.push(c.index);
            continue;
        };
        let done: Vec<&(usize, &CaseRecord)> = list
            .iter()
            .filter(|(_, r)| r.status == CaseStatus::Completed)
            .collect();
        match done.as_slice() {
            [] => {
                let (_, r) = list[0];
                m.failed.push((c.index, r.status));
                m.records.insert(c.index, r.clone());
            }
            [(_, r)] => {
                m.records.insert(c.index, (*r).clone());
            }
            [(_, r), ..] => {
                m.duplicate.push((
                    c.index,
                    done.iter().map(|(fi, _)| results[*fi].0.clone()).collect(),
                ));
                m.records.insert(c.index, (*r).clone());
            }
        }
    }
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TRACK_ONLY: &str =
        "[run]\nduration_s = 0.01\n[track]\nlength_m = 20\n[train]\nunits = 1\n";

    fn sweep_in(dir: &str, text: &str) -> Result<Sweep, SweepError> {
        let d = std::env::temp_dir().join(format!("ctsim-sweep-{}-{dir}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("base.toml"), TRACK_ONLY).unwrap();
        parse(text, &d.join("s.toml"))
    }

    fn values(s: &Sweep, axis: usize) -> Vec<toml::Value> {
        s.axes[axis].values.clone()
    }

    fn float(v: &toml::Value) -> f64 {
        v.as_float().or(v.as_integer().map(|i| i as f64)).unwrap()
    }

    #[test]
    fn a_grid_is_every_combination_with_the_last_axis_fastest() {
        let s = sweep_in(
            "grid",
            "base = \"base.toml\"\n[[axis]]\nkey = \"train.speed_m_s\"\nvalues = [50, 60, 70]\n\
             [[axis]]\nkey = \"train.suspension\"\nvalues = [\"two_stage\", \"primary_only\"]\n",
        )
        .unwrap();
        assert_eq!(s.cases.len(), 3 * 2);
        assert_eq!(s.name, "s");
        let speeds: Vec<f64> = s
            .cases
            .iter()
            .map(|c| c.scenario.as_ref().unwrap().params.train_track.train.speed)
            .collect();
        assert_eq!(speeds, [50.0, 50.0, 60.0, 60.0, 70.0, 70.0]);
        let p = &s.cases[1].scenario.as_ref().unwrap().params;
        assert!(matches!(
            p.train_track.train.suspension,
            Suspension::PrimaryOnly { .. }
        ));
        assert_eq!(s.cases[0].name, "s-1");
        assert_eq!(s.cases[5].index, 6);
        // Every case keeps the base's other keys.
        assert!(s.cases.iter().all(|c| c
            .scenario
            .as_ref()
            .unwrap()
            .params
            .train_track
            .track
            .length
            == 20.0));
    }

    #[test]
    fn zipped_axes_go_together_and_must_have_one_length() {
        let s = sweep_in(
            "zip",
            "base = \"base.toml\"\ncombine = \"zip\"\n[[axis]]\nkey = \"train.speed_m_s\"\nvalues = [50, 60]\n\
             [[axis]]\nkey = \"track.ratio\"\nvalues = [2, 4]\n",
        )
        .unwrap();
        assert_eq!(s.cases.len(), 2);
        assert_eq!(
            s.cases[1].values,
            [toml::Value::Integer(60), toml::Value::Integer(4)]
        );
        let e = sweep_in(
            "zip2",
            "base = \"base.toml\"\ncombine = \"zip\"\n[[axis]]\nkey = \"train.speed_m_s\"\nvalues = [50, 60]\n\
             [[axis]]\nkey = \"track.ratio\"\nvalues = [2, 4, 8]\n",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("s.toml")
                && e.contains("track.ratio has 3")
                && e.contains("train.speed_m_s has 2"),
            "{e}"
        );
    }

    #[test]
    fn a_stepped_range_keeps_its_end_and_rounds_the_steps() {
        let s = sweep_in(
            "step",
            "base = \"base.toml\"\n[[axis]]\nkey = \"track.ratio\"\nfrom = 1.1\nto = 1.5\nstep = 0.1\n",
        )
        .unwrap();
        let v: Vec<f64> = values(&s, 0).iter().map(float).collect();
        // 1.1 + 2·0.1 is 1.3000000000000003 in floating point; the sweep writes 1.3.
        assert_eq!(v, [1.1, 1.2, 1.3, 1.4, 1.5]);
        let s = sweep_in(
            "step2",
            "base = \"base.toml\"\n[[axis]]\nkey = \"train.speed_m_s\"\nfrom = 50\nto = 120\nstep = 20\n",
        )
        .unwrap();
        // Whole numbers are TOML integers (integer keys take them); 120 is not a step away.
        assert_eq!(values(&s, 0), [50, 70, 90, 110].map(toml::Value::Integer));
    }

    #[test]
    fn a_counted_range_is_linear_or_logarithmic() {
        let s = sweep_in(
            "count",
            "base = \"base.toml\"\n[[axis]]\nkey = \"train.speed_m_s\"\nfrom = 50\nto = 120\ncount = 8\n\
             [[axis]]\nkey = \"track.ratio\"\nfrom = 2\nto = 200\ncount = 3\nscale = \"log\"\n",
        )
        .unwrap();
        let v: Vec<f64> = values(&s, 0).iter().map(float).collect();
        let expected: Vec<f64> = (0..8)
            .map(|k| round_digits(50.0 + 70.0 * k as f64 / 7.0))
            .collect();
        assert_eq!(v, expected);
        assert_eq!(v[1], 60.0);
        // 2 · 100^(1/2) = 20: a geometric series from the ends.
        let r: Vec<f64> = values(&s, 1).iter().map(float).collect();
        assert_eq!(r, [2.0, 20.0, 200.0]);
        assert_eq!(s.cases.len(), 24);
    }

    #[test]
    fn bad_ranges_name_the_file_the_key_and_what_is_allowed() {
        let cases = [
            ("from = 2\nto = 1\nstep = 1", "axis[1].to", "> from = 2"),
            ("from = 1\nto = 2\nstep = -1", "axis[1].step", "> 0"),
            ("from = 1\nto = 2", "axis[1].to", "`count`"),
            (
                "from = 1\nto = 2\nstep = 1\ncount = 3",
                "axis[1].step",
                "one of them",
            ),
            (
                "from = 0\nto = 2\ncount = 3\nscale = \"log\"",
                "axis[1].from",
                "> 0",
            ),
            (
                "from = 1\nto = 2\nstep = 0.5\nscale = \"log\"",
                "axis[1].step",
                "`count`",
            ),
            ("from = 1\nto = 2\ncount = 1", "axis[1].count", "2..="),
            (
                "from = 1\nto = 2\ncount = 3\nscale = \"cubic\"",
                "axis[1].scale",
                "\"log\"",
            ),
            ("values = []", "axis[1].values", "1 to"),
            ("values = [1]\nfrom = 1", "axis[1].values", "either"),
            ("", "axis[1].key", "`values"),
        ];
        for (i, (axis, key, allowed)) in cases.iter().enumerate() {
            let text = format!("base = \"base.toml\"\n\n[[axis]]\nkey = \"track.ratio\"\n{axis}\n");
            let e = sweep_in(&format!("bad{i}"), &text).unwrap_err();
            let m = e.to_string();
            assert!(
                matches!(e, SweepError::Invalid { line: 3, .. }),
                "{axis}: {m}"
            );
            assert!(
                m.contains("s.toml:3") && m.contains(&format!("`{key}`")) && m.contains(allowed),
                "{axis}: {m}"
            );
        }
    }

    #[test]
    fn an_unknown_scenario_key_is_refused_with_the_keys_allowed_there() {
        let e = sweep_in(
            "unknown",
            "base = \"base.toml\"\n[[axis]]\nkey = \"train.sped_m_s\"\nvalues = [1]\n",
        )
        .unwrap_err();
        let m = e.to_string();
        assert!(
            matches!(&e, SweepError::UnknownKey { line: 2, allowed, .. } if allowed.iter().any(|k| k == "speed_m_s")),
            "{m}"
        );
        assert!(
            m.contains("s.toml:2") && m.contains("axis[1].key") && m.contains("train.sped_m_s"),
            "{m}"
        );
        let e = sweep_in("unknown2", "base = \"base.toml\"\n[set]\n\"run.dt\" = 1\n[[axis]]\nkey = \"track.ratio\"\nvalues = [2]\n")
            .unwrap_err();
        assert!(
            matches!(&e, SweepError::UnknownKey { key, allowed, .. } if key == "set" && allowed.iter().any(|k| k == "dt_s")),
            "{e}"
        );
        for bad in ["train..speed", "train.speed[0]", "a b"] {
            let e = sweep_in(
                "unknown3",
                &format!("base = \"base.toml\"\n[[axis]]\nkey = \"{bad}\"\nvalues = [1]\n"),
            )
            .unwrap_err();
            assert!(matches!(e, SweepError::UnknownKey { .. }), "{bad}: {e}");
        }
        let e = sweep_in(
            "unknown4",
            "base = \"base.toml\"\n[[axis]]\nkey = \"track.ratio\"\nvalues = [1]\nstride = 2\n",
        )
        .unwrap_err();
        assert!(
            matches!(&e, SweepError::Parse { line: 5, message, .. } if message.contains("stride")),
            "{e}"
        );
    }

    #[test]
    fn an_invalid_case_names_its_axis_values() {
        let s = sweep_in(
            "invalid",
            "base = \"base.toml\"\n[[axis]]\nkey = \"train.speed_m_s\"\nvalues = [50, -1]\n\
             [[axis]]\nkey = \"train.units\"\nvalues = [1, 2.5]\n",
        )
        .unwrap();
        let bad: Vec<(usize, &str)> = s.invalid().map(|(c, e)| (c.index, e)).collect();
        assert_eq!(bad.len(), 3, "{bad:?}");
        assert_eq!(bad[0].0, 2);
        assert!(
            bad[0]
                .1
                .starts_with("train.speed_m_s = 50, train.units = 2.5: "),
            "{}",
            bad[0].1
        );
        assert!(
            bad[1].1.contains("train.speed_m_s = -1, train.units = 1")
                && bad[1].1.contains("(0, 1000]"),
            "{}",
            bad[1].1
        );
    }

    #[test]
    fn a_missing_base_names_the_line_and_the_built_ins() {
        let e = sweep_in(
            "base",
            "\nbase = \"nope\"\n[[axis]]\nkey = \"track.ratio\"\nvalues = [2]\n",
        )
        .unwrap_err();
        let m = e.to_string();
        assert!(
            matches!(e, SweepError::Base { line: 2, .. }) && m.contains("default"),
            "{m}"
        );
        let s = sweep_in("builtin", "base = \"paper_b_type1_v60_two_stage\"\n[[axis]]\nkey = \"track.ratio\"\nvalues = [2]\n").unwrap();
        assert_eq!(s.base, "builtin:paper_b_type1_v60_two_stage");
    }

    #[test]
    fn each_coupled_case_gets_one_shared_reference_per_speed() {
        let s = sweep_in(
            "refs",
            "base = \"default\"\nreference = true\nunset = [\"train.primary_only_stiffness_factor\"]\n\
             [set]\n\"run.end\" = \"duration\"\n\"run.duration_s\" = 0.01\n\
             [[axis]]\nkey = \"train.speed_m_s\"\nvalues = [60, 100]\n\
             [[axis]]\nkey = \"track.ratio\"\nvalues = [2, 50]\n\
             [[axis]]\nkey = \"train.suspension\"\nvalues = [\"two_stage\", \"primary_only\"]\n",
        )
        .unwrap();
        assert_eq!(
            s.invalid().count(),
            0,
            "{:?}",
            s.invalid().collect::<Vec<_>>()
        );
        assert_eq!(s.case_count(), 8);
        assert_eq!(s.cases.len(), 8 + 2, "one reference per speed");
        let r60 = &s.cases[8];
        assert_eq!(
            (r60.kind, r60.index, r60.name.as_str()),
            (CaseKind::Reference, 9, "s-ref09")
        );
        let p = &r60.scenario.as_ref().unwrap().params;
        assert_eq!((p.track_dynamics, p.train_track.train.speed), (false, 60.0));
        let refs: Vec<Option<usize>> = s.cases.iter().map(|c| c.reference).collect();
        assert_eq!(
            refs[..8],
            [
                Some(9),
                Some(9),
                Some(9),
                Some(9),
                Some(10),
                Some(10),
                Some(10),
                Some(10)
            ]
        );
        assert!(s.cases[8..].iter().all(|c| c.reference.is_none()));
        // The fingerprint follows the texts.
        let t = sweep_in("refs2", "base = \"default\"\nreference = true\n[set]\n\"run.duration_s\" = 0.02\n[[axis]]\nkey = \"train.speed_m_s\"\nvalues = [60]\n").unwrap();
        assert_ne!(s.fingerprint, t.fingerprint);
        // Without the `unset`, a two-stage case of the primary-only base says what conflicts.
        let u = sweep_in(
            "refs3",
            "base = \"default\"\n[[axis]]\nkey = \"train.suspension\"\nvalues = [\"two_stage\"]\n",
        )
        .unwrap();
        let (_, e) = u.invalid().next().unwrap();
        assert!(
            e.starts_with(
                "train.suspension = \"two_stage\": `train.primary_only_stiffness_factor`"
            ),
            "{e}"
        );
        let e = sweep_in("refs4", "base = \"base.toml\"\nunset = [\"train.suspension\"]\n[[axis]]\nkey = \"track.ratio\"\nvalues = [2]\n").unwrap_err();
        assert!(e.to_string().contains("does not write this key"), "{e}");
    }

    #[test]
    fn an_indexed_key_sets_an_entry_of_an_array_of_tables() {
        let s = sweep_in(
            "indexed",
            "base = \"default\"\n[[axis]]\nkey = \"pantograph[1].offset_from_body_centre_m\"\nvalues = [-8.75, 8.75]\n",
        )
        .unwrap();
        let offsets: Vec<f64> = s
            .cases
            .iter()
            .map(|c| {
                c.scenario
                    .as_ref()
                    .unwrap()
                    .params
                    .train_track
                    .train
                    .pantographs[0]
                    .offset_from_body_centre
            })
            .collect();
        assert_eq!(offsets, [-8.75, 8.75]);
        // The base has one [[pantograph]]: a second entry is not invented.
        let s = sweep_in(
            "indexed2",
            "base = \"default\"\n[[axis]]\nkey = \"pantograph[2].unit\"\nvalues = [2]\n",
        )
        .unwrap();
        let (_, e) = s.invalid().next().unwrap();
        assert!(e.contains("has 1 `pantograph` entries, not 2"), "{e}");
    }

    #[test]
    fn sharding_runs_every_case_exactly_once_and_balances_the_cost() {
        // Costs of a sweep's shape: a few expensive cases among many cheap ones.
        let costs: Vec<f64> = (0..53)
            .map(|i| 1.0 + ((i * 37) % 11) as f64 * if i % 7 == 0 { 10.0 } else { 1.0 })
            .collect();
        let max = costs.iter().copied().fold(0.0, f64::max);
        for n in 1..=7 {
            let a = assign(&costs, n);
            assert_eq!(a.len(), costs.len());
            let mut load = vec![0.0; n];
            let mut count = vec![0; n];
            for (i, &s) in a.iter().enumerate() {
                assert!(s < n);
                load[s] += costs[i];
                count[s] += 1;
            }
            assert_eq!(count.iter().sum::<usize>(), costs.len());
            let hi = load.iter().copied().fold(0.0, f64::max);
            let lo = load.iter().copied().fold(f64::INFINITY, f64::min);
            // Greedy on the sorted costs: no shard is more than one case above another.
            assert!(hi - lo <= max, "n = {n}: {load:?}");
            assert_eq!(assign(&costs, n), a, "deterministic");
        }
    }

    #[test]
    fn the_shards_of_a_sweep_partition_its_cases() {
        let s = sweep_in(
            "shards",
            "base = \"base.toml\"\n[[axis]]\nkey = \"train.speed_m_s\"\nfrom = 40\nto = 100\nstep = 10\n\
             [[axis]]\nkey = \"track.length_m\"\nvalues = [20, 40]\n",
        )
        .unwrap();
        for n in 1..=7 {
            let mut all: Vec<usize> = (1..=n)
                .flat_map(|k| shard_cases(&s, Shard { k, n }))
                .collect();
            all.sort_unstable();
            assert_eq!(all, (1..=s.cases.len()).collect::<Vec<_>>(), "n = {n}");
        }
    }

    #[test]
    fn shard_and_case_lists_are_checked() {
        assert_eq!(
            Shard::parse("2/8", "--shard").unwrap(),
            Shard { k: 2, n: 8 }
        );
        for bad in ["0/3", "4/3", "1/0", "3", "a/b", "-1/3"] {
            let e = Shard::parse(bad, "--shard").unwrap_err().to_string();
            assert!(
                e.contains("--shard") && e.contains("1 ≤ K ≤ N"),
                "{bad}: {e}"
            );
        }
        assert_eq!(
            parse_cases("3, 7-9,12,8", 12, "--cases").unwrap(),
            [3, 7, 8, 9, 12]
        );
        assert!(parse_cases("13", 12, "--cases")
            .unwrap_err()
            .to_string()
            .contains("1..=12"));
        assert!(parse_cases("5-3", 12, "--cases").is_err());
        assert!(parse_cases("", 12, "--cases").is_err());
        assert_eq!(format_cases(&[3, 7, 8, 9, 12]), "3,7-9,12");
    }

    fn manifest(n: usize) -> Manifest {
        Manifest {
            name: "m".into(),
            file: "m.toml".into(),
            fingerprint: "f".into(),
            axes: vec!["train.speed_m_s".into()],
            log_axes: Vec::new(),
            cases: (1..=n)
                .map(|i| CaseEntry {
                    index: i,
                    name: format!("m-{i}"),
                    kind: CaseKind::Case,
                    reference: None,
                    values: vec![toml::Value::Integer(i as i64)],
                })
                .collect(),
        }
    }

    fn record(index: usize, status: CaseStatus) -> CaseRecord {
        let result = CaseResult {
            name: format!("m-{index}"),
            status,
            error: (status != CaseStatus::Completed).then(|| "boom".to_string()),
            params: None,
            summary: None,
            measures: Vec::new(),
            recording: None,
            traces: Vec::new(),
        };
        CaseRecord::new(index, &result, &StudyConfig::default())
    }

    fn results(label: &str, m: &Manifest, recs: Vec<CaseRecord>) -> (PathBuf, Results) {
        (
            PathBuf::from(results_file_name(label)),
            Results {
                sweep: m.clone(),
                label: label.into(),
                assigned: recs.iter().map(|r| r.index).collect(),
                recordings: false,
                trace_spacing_m: None,
                case: recs,
            },
        )
    }

    #[test]
    fn the_merge_reports_missing_failed_and_duplicate_cases() {
        use CaseStatus::{Completed, Failed, NumericalError};
        let m = manifest(6);
        let merged = merge(vec![
            results(
                "shard-1-of-3",
                &m,
                vec![record(1, Completed), record(4, Failed)],
            ),
            results(
                "shard-2-of-3",
                &m,
                vec![record(2, Completed), record(5, NumericalError)],
            ),
            // Shard 3 (cases 3 and 6) never wrote; a re-run completed case 4 and ran 2 again.
            results(
                "cases-1",
                &m,
                vec![record(4, Completed), record(2, Completed)],
            ),
        ])
        .unwrap();
        assert_eq!(merged.missing, [3, 6]);
        assert_eq!(merged.failed, [(5, NumericalError)]);
        assert_eq!(merged.duplicate.len(), 1);
        assert_eq!(merged.duplicate[0].0, 2);
        assert_eq!(merged.duplicate[0].1.len(), 2);
        assert_eq!(
            merged.records[&4].status, Completed,
            "the re-run supersedes the failure"
        );
        assert_eq!(merged.to_rerun(), [3, 5, 6]);
        assert!(!merged.complete());
        let t = table(&merged.manifest, &merged.records);
        assert_eq!(t.iter().map(|r| r.case).collect::<Vec<_>>(), [1, 2, 4, 5]);
        let ok = merge(vec![results(
            "shard-1-of-1",
            &m,
            (1..=6).map(|i| record(i, Completed)).collect(),
        )])
        .unwrap();
        assert!(ok.complete() && ok.to_rerun().is_empty());
    }

    #[test]
    fn results_of_another_sweep_are_refused() {
        let m = manifest(2);
        let mut other = manifest(2);
        other.fingerprint = "g".into();
        let e = merge(vec![
            results("shard-1-of-2", &m, vec![record(1, CaseStatus::Completed)]),
            results(
                "shard-2-of-2",
                &other,
                vec![record(2, CaseStatus::Completed)],
            ),
        ])
        .unwrap_err();
        assert!(e.to_string().contains("another sweep"), "{e}");
        let e = merge(vec![results(
            "x",
            &m,
            vec![record(3, CaseStatus::Completed)],
        )])
        .unwrap_err();
        assert!(e.to_string().contains("case 3 is not a case"), "{e}");
    }

    #[test]
    fn a_reference_elsewhere_is_compared_by_the_merge() {
        let mut m = manifest(2);
        m.cases[0].reference = Some(2);
        m.cases[1].kind = CaseKind::Reference;
        let mut coupled = record(1, CaseStatus::Completed);
        let mut reference = record(2, CaseStatus::Completed);
        coupled.row[0].pantograph = Some(1);
        coupled.row[0].cf_std_n = Some(30.0);
        reference.row[0].pantograph = Some(1);
        reference.row[0].cf_std_n = Some(20.0);
        let merged = merge(vec![
            results("shard-1-of-2", &m, vec![coupled]),
            results("shard-2-of-2", &m, vec![reference]),
        ])
        .unwrap();
        let t = table(&merged.manifest, &merged.records);
        assert_eq!(t[0].row.reference.as_deref(), Some("m-2"));
        assert_eq!(t[0].row.d_cf_std_n, Some(10.0));
        assert_eq!(t[0].row.cf_std_ratio, Some(1.5));
        let csv = to_csv(&merged.manifest, &t);
        assert!(
            csv.starts_with("case,train.speed_m_s,scenario,status,"),
            "{csv}"
        );
        assert!(
            csv.lines()
                .nth(1)
                .unwrap()
                .starts_with("1,1,m-1,completed,"),
            "{csv}"
        );
    }

    proptest::proptest! {
        #[test]
        fn results_files_keep_every_number_exactly(
            x in proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL | proptest::num::f64::ZERO,
            y in -1e6f64..1e6,
        ) {
            let m = manifest(1);
            let mut r = record(1, CaseStatus::Completed);
            r.row[0].cf_std_n = Some(x);
            r.row[0].cf_loss_events = vec![crate::report::statistics::LossEvent { from_m: y, to_m: x }];
            r.row[0].accelerations.insert(study::acceleration_column("arm", "peak", 20.0, false), Some(y / 3.0));
            let (_, res) = results("shard-1-of-1", &m, vec![r]);
            let text = res.to_toml();
            let dir = std::env::temp_dir().join(format!("ctsim-sweep-{}-roundtrip", std::process::id()));
            std::fs::create_dir_all(&dir).unwrap();
            let path = dir.join("results-x.toml");
            std::fs::write(&path, &text).unwrap();
            let back = Results::read(&path).unwrap();
            proptest::prop_assert_eq!(back, res);
        }
    }
}
