//! Typed errors of each layer.
//!
//! Only the input boundary has errors today: [`ScenarioError`] is what reading, parsing and
//! validating a scenario can fail with. Every variant carries what a user needs to fix the input:
//! the file (or `builtin:<name>`, or the command-line flag), the 1-based line, the dotted key,
//! the value as written and the allowed range. `main` maps all of them to exit code 2.

use std::path::PathBuf;

/// Why a scenario could not be turned into valid simulation parameters.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The scenario file could not be read.
    #[error("cannot read scenario file {}: {source}", path.display())]
    Io {
        /// The path as given.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The argument is neither an existing file nor the name of a built-in scenario.
    #[error(
        "no scenario file or built-in scenario named `{name}`; built-ins: {}",
        available.join(", ")
    )]
    UnknownScenario {
        /// The argument as given.
        name: String,
        /// The names of the built-in scenarios.
        available: Vec<String>,
    },
    /// The text is not valid TOML, or a value has the wrong type.
    #[error("{file}:{line}: {message}")]
    Parse {
        /// File name, `builtin:<name>` or the flag.
        file: String,
        /// 1-based line of the offending text.
        line: usize,
        /// The parser's message.
        message: String,
    },
    /// A key the scenario format does not know.
    #[error("{file}:{line}: unknown key `{key}`{}", allowed_list(allowed))]
    UnknownKey {
        /// File name, `builtin:<name>` or the flag.
        file: String,
        /// 1-based line of the key.
        line: usize,
        /// The key, dotted with its table (`train.vehicle.body_mas_kg`).
        key: String,
        /// The keys allowed at that place.
        allowed: Vec<String>,
    },
    /// A value outside its allowed range (or not one of the allowed words).
    #[error("{file}:{line}: `{key}` = {value} is out of range; allowed: {allowed}")]
    OutOfRange {
        /// File name, `builtin:<name>` or the flag.
        file: String,
        /// 1-based line of the value.
        line: usize,
        /// The dotted key.
        key: String,
        /// The value as written in the file.
        value: String,
        /// The allowed range, e.g. `(0, 0.01]` or `one of "type1", "type2", "none"`.
        allowed: String,
    },
    /// Two keys that exclude each other, or a key that needs another one.
    #[error("{file}:{line}: `{key}` {reason}")]
    Conflict {
        /// File name, `builtin:<name>` or the flag.
        file: String,
        /// 1-based line of the key.
        line: usize,
        /// The dotted key.
        key: String,
        /// Why it cannot stand here, e.g. "cannot be given together with `train.speed_kmh`".
        reason: String,
    },
    /// The rail-profile file a key names cannot be read or is malformed.
    #[error("{file}:{line}: `{key}` {detail}")]
    ProfileFile {
        /// File name, `builtin:<name>` or the flag.
        file: String,
        /// 1-based line of the key.
        line: usize,
        /// The dotted key.
        key: String,
        /// `= <value as written>: <profile path>[:<line>[:<column>]]: <what is wrong>`.
        detail: String,
    },
}

fn allowed_list(allowed: &[String]) -> String {
    if allowed.is_empty() {
        String::new()
    } else {
        format!("; allowed keys here: {}", allowed.join(", "))
    }
}

impl ScenarioError {
    /// The 1-based line the error points at, when it points at one.
    pub fn line(&self) -> Option<usize> {
        match self {
            Self::Io { .. } | Self::UnknownScenario { .. } => None,
            Self::Parse { line, .. }
            | Self::UnknownKey { line, .. }
            | Self::OutOfRange { line, .. }
            | Self::Conflict { line, .. }
            | Self::ProfileFile { line, .. } => Some(*line),
        }
    }
}
