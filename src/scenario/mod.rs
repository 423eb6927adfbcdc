//! Scenarios: the TOML format, its validation into [`SimulationParams`], the built-ins and the
//! derived quantities.
//!
//! ```text
//! TOML text --toml + serde (deny_unknown_fields, spans), keys located--> schema::ScenarioFile
//!           --validate (defaults, ranges, cross-checks)--> SimulationParams (valid by construction)
//!           --derived::derive--> Derived (DOFs, steps, characteristic lengths, ...) + warnings
//!           --resources::estimate--> ResourceEstimate (peak memory, time; before any build)
//! ```
//!
//! Every error names the origin (a file path, `builtin:<name>`, or a command-line flag), the
//! line, the dotted key, the value as written and the allowed range ([`ScenarioError`]). The
//! format is documented key by key in the docs/scenario-format.md.

pub mod builtin;
pub mod derived;
pub mod file_size;
mod key;
pub mod resources;
pub mod schema;
mod validate;

use std::path::{Path, PathBuf};

pub use builtin::{Builtin, BUILTINS};
pub use derived::{
    derive, CatenaryInfo, Derived, SectionInfo, SegmentInfo, Warning, MAX_WAVE_SPEED_RATIO,
    MIN_DROPPER_LENGTH,
};
pub use resources::{estimate, ResourceEstimate};
pub use validate::{
    DEFAULT_DISPLAY_RATE, DEFAULT_DT, DEFAULT_OVERLAP_RISE, DEFAULT_SPEED, DEFAULT_UNITS,
    MAX_CONTACT_HEIGHT, MAX_DROPPERS_PER_SPAN, MAX_DT, MAX_DURATION, MAX_OVERLAP_RISE,
    MAX_PANTOGRAPHS, MAX_PRESAG, MAX_RITZ_COORDINATES, MAX_SPANS, MAX_SPAN_LENGTH,
    MAX_SYSTEM_HEIGHT, MAX_TERMS_PER_SPAN, MAX_UNITS, MIN_OVERLAP_SPANS,
};

use crate::error::ScenarioError;
use crate::simulation::{EndCondition, SimulationParams};

/// Where a scenario came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Source {
    /// A built-in scenario, by name.
    Builtin(&'static str),
    /// A file, by the path given.
    File(PathBuf),
    /// The scenario embedded in a recording (`ctsim run FILE.rrd`), by the recording's path.
    Recording(PathBuf),
}

impl Source {
    /// The label used in messages: the path, or `builtin:<name>`.
    pub fn label(&self) -> String {
        match self {
            Self::Builtin(name) => builtin::origin(name),
            Self::File(path) => path.display().to_string(),
            Self::Recording(path) => format!("{} (its recorded scenario)", path.display()),
        }
    }
}

/// A validated scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The parameters of the run, valid by construction.
    pub params: SimulationParams,
    /// The one-line description (empty when the file has none).
    pub description: String,
    /// Where it came from.
    pub source: Source,
    /// The TOML text as read (logged into the recording as the `scenario` document).
    pub text: String,
    /// Valid but doubtful values (print them before a run).
    pub warnings: Vec<Warning>,
}

/// Loads a scenario: `arg` is a path to an existing file, or else the name of a built-in.
pub fn load(arg: &str) -> Result<Scenario, ScenarioError> {
    let path = Path::new(arg);
    if path.is_file() {
        load_file(path)
    } else if let Some(b) = builtin::find(arg) {
        load_builtin(b)
    } else if arg.ends_with(".toml") || arg.contains(std::path::MAIN_SEPARATOR) || arg.contains('/')
    {
        Err(ScenarioError::Io {
            path: path.to_path_buf(),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
        })
    } else {
        Err(ScenarioError::UnknownScenario {
            name: arg.to_string(),
            available: BUILTINS.iter().map(|b| b.name.to_string()).collect(),
        })
    }
}

/// Loads a scenario file; the default name is the file stem.
pub fn load_file(path: &Path) -> Result<Scenario, ScenarioError> {
    let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let stem = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("scenario");
    parse(&text, Source::File(path.to_path_buf()), stem)
}

/// Loads a built-in scenario.
pub fn load_builtin(b: &'static Builtin) -> Result<Scenario, ScenarioError> {
    parse(b.text, Source::Builtin(b.name), b.name)
}

/// Parses and validates scenario text. `default_name` is used when the text has no `name`.
pub fn parse(text: &str, source: Source, default_name: &str) -> Result<Scenario, ScenarioError> {
    let label = source.label();
    let file = schema::ScenarioFile::from_toml(text).map_err(|e| in_file(e, &label))?;
    // A relative profile file is read from the scenario file's folder (a recording's: the
    // recording's folder; a built-in's: the working folder).
    let base = match &source {
        Source::File(p) | Source::Recording(p) => p.parent(),
        Source::Builtin(_) => None,
    };
    let params = validate::to_params(&file, default_name, base).map_err(|e| in_file(e, &label))?;
    let description = file.description.value().cloned().unwrap_or_default();
    let warnings = derive(&params).warnings;
    Ok(Scenario {
        params,
        description,
        source,
        text: text.to_string(),
        warnings,
    })
}

impl Scenario {
    /// Replaces the end condition by a fixed duration (the `--duration-s` flag), checked like
    /// `run.duration_s`; the warnings are recomputed.
    pub fn with_duration(mut self, duration_s: f64, flag: &str) -> Result<Self, ScenarioError> {
        if !(duration_s.is_finite() && duration_s > 0.0 && duration_s <= MAX_DURATION) {
            return Err(ScenarioError::OutOfRange {
                file: "command line".to_string(),
                line: 1,
                key: flag.to_string(),
                value: duration_s.to_string(),
                allowed: format!("(0, {MAX_DURATION}]"),
            });
        }
        self.params.end = EndCondition::Duration(duration_s);
        self.warnings = derive(&self.params).warnings;
        Ok(self)
    }
}

/// Names the origin in an error of [`schema`] or [`validate`], which know only lines.
fn in_file(mut e: ScenarioError, origin: &str) -> ScenarioError {
    if let ScenarioError::Parse { file, .. }
    | ScenarioError::UnknownKey { file, .. }
    | ScenarioError::OutOfRange { file, .. }
    | ScenarioError::Conflict { file, .. }
    | ScenarioError::ProfileFile { file, .. } = &mut e
    {
        *file = origin.to_string();
    }
    e
}

/// The parameters of a scenario text that must be valid (the unit tests of this module's
/// parts), as the file `t.toml`.
#[cfg(test)]
pub(crate) fn test_params(text: &str) -> SimulationParams {
    parse(text, Source::File("t.toml".into()), "t")
        .unwrap()
        .params
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_text(text: &str) -> Result<Scenario, ScenarioError> {
        parse(text, Source::File("t.toml".into()), "t")
    }

    #[test]
    fn empty_text_gives_model_defaults() {
        let s = parse_text("").unwrap();
        assert_eq!(s.params.name, "t");
        assert_eq!(s.params.train_track.dt, DEFAULT_DT);
        assert_eq!(s.params.end, EndCondition::PantographLeavesSection);
        assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    }

    #[test]
    fn unknown_key_in_nested_table_is_dotted() {
        let e = parse_text("[train]\nunits = 2\n\n[train.vehicle]\nbody_mas_kg = 1\n").unwrap_err();
        match e {
            ScenarioError::UnknownKey {
                line, key, allowed, ..
            } => {
                assert_eq!(line, 5);
                assert_eq!(key, "train.vehicle.body_mas_kg");
                assert!(allowed.contains(&"body_mass_kg".to_string()));
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn unknown_key_in_an_array_of_tables_names_the_entry() {
        let e = parse_text("[[pantograph]]\nunit = 1\n[[pantograph]]\nunitt = 2\n").unwrap_err();
        assert!(
            matches!(&e, ScenarioError::UnknownKey { key, line: 4, .. } if key == "pantograph[2].unitt"),
            "{e:?}"
        );
    }

    #[test]
    fn integer_is_accepted_for_a_real_key() {
        let s = parse_text("[track]\nlength_m = 200\n").unwrap();
        assert_eq!(s.params.train_track.track.length, 200.0);
    }

    #[test]
    fn wrong_type_is_a_parse_error_with_line() {
        let e = parse_text("\n[train]\nunits = \"eight\"\n").unwrap_err();
        assert!(
            matches!(&e, ScenarioError::Parse { line: 3, message, .. } if message.contains("`train.units`")),
            "{e:?}"
        );
    }

    #[test]
    fn duration_flag_overrides_end() {
        let s = parse_text("")
            .unwrap()
            .with_duration(0.5, "--duration-s")
            .unwrap();
        assert_eq!(s.params.end, EndCondition::Duration(0.5));
        assert!(parse_text("")
            .unwrap()
            .with_duration(-1.0, "--duration-s")
            .is_err());
    }
}
