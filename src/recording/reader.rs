//! Reading a ctsim recording back (`ctsim info`, `ctsim compare`, `ctsim run FILE.rrd`): the
//! embedded scenario, the summary document, the recording properties, the entities with their
//! sample counts and every time series under `plots/`, decoded with the Rerun crates ctsim
//! records with (0.36.3, `rerun::external::re_log_encoding`).
//!
//! Before decoding, [`read`] checks the frame of the file itself, so that each kind of bad
//! input gets its own error ([`ReadError`]): the stream header (`RRF2` and the Rerun version
//! that wrote it: a newer minor version is a future format), then the stream footer that Rerun
//! writes when the recording is closed (a file without one was cut short: the run was killed,
//! or the file truncated), then the messages themselves, and at last that a ctsim scenario is in
//! it (a recording of another program has none).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rerun::external::arrow::array::{Array, Float64Array, StringArray};
use rerun::external::re_log_encoding::{
    CrateVersion, DecoderApp, StreamFooter, OLD_RRD_FOURCC, RRD_FOURCC,
};
use rerun::external::re_log_types::{LogMsg, StoreKind, TimelineName};
use rerun::log::Chunk;
use rerun::ComponentIdentifier;

use super::paths;
use crate::build_info::BuildInfo;

/// Why a file cannot be read as a ctsim recording. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The file cannot be read at all.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file does not start like a Rerun recording.
    #[error("{} is not a Rerun recording (.rrd): {what}", path.display())]
    NotARecording {
        /// The file.
        path: PathBuf,
        /// What it starts with instead.
        what: String,
    },
    /// The file was written by a newer Rerun than the one ctsim reads with.
    #[error(
        "{} is a recording from a future format: written by Rerun {file}, newer than the \
         Rerun {local} this ctsim reads with; read it with the ctsim that made it (or a newer one)",
        path.display()
    )]
    FutureFormat {
        /// The file.
        path: PathBuf,
        /// The Rerun version in its stream header.
        file: String,
        /// The Rerun version of this ctsim.
        local: String,
    },
    /// The file was written by a Rerun older than any this ctsim can read.
    #[error(
        "{} is a recording of an old Rerun format ({what}) that Rerun {local} cannot read",
        path.display()
    )]
    OldFormat {
        /// The file.
        path: PathBuf,
        /// What is old about it.
        what: String,
        /// The Rerun version of this ctsim.
        local: String,
    },
    /// The file has no stream footer: the recording was never closed.
    #[error(
        "{} is truncated: it has no footer ({bytes} bytes; Rerun writes the footer when the \
         recording is closed, so the run that wrote it was killed or the file was cut short)",
        path.display()
    )]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Its length.
        bytes: usize,
    },
    /// A message of the file cannot be decoded.
    #[error("{} is damaged: {what}", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What the decoder said.
        what: String,
    },
    /// A study's comparison recording where the recording of one run is needed.
    #[error(
        "{} is a study's comparison recording (`ctsim study` writes it beside study.csv), not \
         the recording of one run: it holds the cases' filtered contact forces and results, \
         no scenario to run or compare run by run (`ctsim info` describes it; compare the \
         cases' own recordings, or two study recordings with `ctsim compare`)",
        path.display()
    )]
    Study {
        /// The file.
        path: PathBuf,
    },
    /// A readable recording that holds no ctsim scenario.
    #[error(
        "{} holds no ctsim scenario: it was made by another program ({what})",
        path.display()
    )]
    NotCtsim {
        /// The file.
        path: PathBuf,
        /// What it holds instead.
        what: String,
    },
}

/// A value of a recording property: the numbers of a `Scalar` component or the strings of a
/// `Text` one.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(untagged)]
pub enum Value {
    /// Numbers (one per pantograph, per event, …; a single number for a scalar key).
    Numbers(Vec<f64>),
    /// Strings.
    Texts(Vec<String>),
}

/// How many rows an entity has.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct EntityRows {
    /// Rows of static data.
    #[serde(rename = "static")]
    pub static_rows: usize,
    /// Rows on the timelines (the samples).
    pub samples: usize,
}

/// One time series (an entity under `plots/` with `Scalars`), sorted by step.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Series {
    /// Step of each sample.
    pub step: Vec<i64>,
    /// Simulated time of each sample [s].
    pub time_s: Vec<f64>,
    /// Position of the leading pantograph along the section at each sample [m] (the
    /// `position` timeline, whole millimetres).
    pub position_m: Vec<f64>,
    /// The values, in the series' unit.
    pub values: Vec<f64>,
}

/// A ctsim recording read back.
#[derive(Debug, Clone)]
pub struct RecordingFile {
    /// The file.
    pub path: PathBuf,
    /// The Rerun version that wrote it (its stream header).
    pub rerun_version: String,
    /// The scenario name (the `inputs` property; else the `# Scenario` title).
    pub scenario_name: String,
    /// The scenario document (`scenario`, markdown).
    pub scenario_document: String,
    /// The scenario TOML, from the fenced block of the scenario document.
    pub scenario_toml: String,
    /// The summary document (`summary`, markdown), if the run got that far.
    pub summary_document: Option<String>,
    /// The ctsim that made it (the `ctsim` property); `None` for a recording of a ctsim from
    /// before the property.
    pub made_by: Option<BuildInfo>,
    /// The recording properties by name (`inputs`, `results`, `ctsim`), each key to its value;
    /// Rerun's own `RecordingInfo` (name, wall-clock start time) is left out.
    pub properties: BTreeMap<String, BTreeMap<String, Value>>,
    /// Every entity of the recording but the properties, with its rows.
    pub entities: BTreeMap<String, EntityRows>,
    /// Every time series, by entity path.
    pub series: BTreeMap<String, Series>,
}

impl RecordingFile {
    /// A property's value.
    pub fn property(&self, property: &str, key: &str) -> Option<&Value> {
        self.properties.get(property)?.get(key)
    }

    /// A text property's first string.
    pub fn property_text(&self, property: &str, key: &str) -> Option<&str> {
        match self.property(property, key)? {
            Value::Texts(t) => t.first().map(String::as_str),
            Value::Numbers(_) => None,
        }
    }

    /// A numeric property's first number.
    pub fn property_number(&self, property: &str, key: &str) -> Option<f64> {
        match self.property(property, key)? {
            Value::Numbers(n) => n.first().copied(),
            Value::Texts(_) => None,
        }
    }

    /// The end condition the run ran with, from the `inputs` property: `Some(Some(d))` a fixed
    /// duration of `d` seconds, `Some(None)` until the pantograph leaves the section, `None` when
    /// the recording does not say (a ctsim from before the `end` key).
    pub fn recorded_duration(&self) -> Option<Option<f64>> {
        match self.property_text(paths::PROPERTY_INPUTS, "end")? {
            "duration" => Some(self.property_number(paths::PROPERTY_INPUTS, "duration_s")),
            _ => Some(None),
        }
    }
}

/// Whether the file at `path` starts like a Rerun recording (its first four bytes are `RRF0`,
/// `RRF1` or `RRF2`). `ctsim run` takes such a file as a recording to run again.
pub fn looks_like_recording(path: &Path) -> bool {
    use std::io::Read as _;
    let mut magic = [0u8; 4];
    std::fs::File::open(path)
        .and_then(|mut f| f.read_exact(&mut magic))
        .is_ok()
        && (magic == RRD_FOURCC || OLD_RRD_FOURCC.contains(&magic))
}

/// Length of the stream header: `RRF2`, the Rerun version (4 bytes), the encoding options.
const HEADER_BYTES: usize = 12;

/// Decodes the ctsim recording store of the file at `path`: the Rerun version that wrote it
/// and the chunks of its recording (application id `ctsim`; the blueprint is left out).
pub(crate) fn decode(path: &Path) -> Result<(String, Vec<Chunk>), ReadError> {
    let bytes = std::fs::read(path).map_err(|source| ReadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let rerun_version = check_frame(path, &bytes)?;
    let corrupt = |what: String| ReadError::Corrupt {
        path: path.to_path_buf(),
        what,
    };
    let decoder = DecoderApp::decode_eager(&bytes[..]).map_err(|e| corrupt(e.to_string()))?;
    let mut recording_store = None;
    let mut applications = Vec::new();
    let mut chunks = Vec::new();
    for msg in decoder {
        let msg = msg.map_err(|e| corrupt(e.to_string()))?;
        match msg {
            LogMsg::SetStoreInfo(info) => {
                let id = &info.info.store_id;
                if id.kind() == StoreKind::Recording {
                    let app = id.application_id().to_string();
                    if recording_store.is_none() && app == paths::APPLICATION_ID {
                        recording_store = Some(id.clone());
                    }
                    applications.push(app);
                }
            }
            LogMsg::ArrowMsg(store, arrow) => {
                if recording_store.as_ref() == Some(&store) {
                    chunks.push(Chunk::from_arrow_msg(&arrow).map_err(|e| corrupt(e.to_string()))?);
                }
            }
            LogMsg::BlueprintActivationCommand(_) => {}
        }
    }
    if recording_store.is_none() {
        return Err(ReadError::NotCtsim {
            path: path.to_path_buf(),
            what: if applications.is_empty() {
                "no recording in it".to_owned()
            } else {
                format!(
                    "application id `{}`, not `ctsim`",
                    applications.join("`, `")
                )
            },
        });
    }
    Ok((rerun_version, chunks))
}

/// Whether `chunks` are those of a study's comparison recording (`ctsim study`'s
/// `study.rrd`, [`super::study`]): they carry the `study` property.
pub(crate) fn is_study(chunks: &[Chunk]) -> bool {
    let property = format!("__properties/{}", paths::PROPERTY_STUDY);
    chunks
        .iter()
        .any(|c| c.entity_path().to_string().trim_start_matches('/') == property)
}

/// Reads the ctsim recording at `path`.
pub fn read(path: &Path) -> Result<RecordingFile, ReadError> {
    let (rerun_version, chunks) = decode(path)?;
    if is_study(&chunks) {
        return Err(ReadError::Study {
            path: path.to_path_buf(),
        });
    }
    let not_ctsim = |what: String| ReadError::NotCtsim {
        path: path.to_path_buf(),
        what,
    };
    let mut file = RecordingFile {
        path: path.to_path_buf(),
        rerun_version,
        scenario_name: String::new(),
        scenario_document: String::new(),
        scenario_toml: String::new(),
        summary_document: None,
        made_by: None,
        properties: BTreeMap::new(),
        entities: BTreeMap::new(),
        series: BTreeMap::new(),
    };
    let scalars = ComponentIdentifier::from("Scalars:scalars");
    let text = ComponentIdentifier::from("TextDocument:text");
    let mut scenario_document = None;
    for chunk in &chunks {
        let entity = chunk.entity_path().to_string();
        let entity = entity.trim_start_matches('/').to_owned();
        if let Some(property) = entity.strip_prefix("__properties") {
            let property = property.trim_start_matches('/');
            if !property.is_empty() {
                let values = file.properties.entry(property.to_owned()).or_default();
                read_property(chunk, values);
            }
            continue;
        }
        let rows = file.entities.entry(entity.clone()).or_default();
        if chunk.is_static() {
            rows.static_rows += chunk.num_rows();
            if entity == paths::SCENARIO || entity == paths::SUMMARY {
                // Static data: the last row logged wins, as in a viewer.
                if let Some(t) = last_string(chunk, text) {
                    if entity == paths::SCENARIO {
                        scenario_document = Some(t);
                    } else {
                        file.summary_document = Some(t);
                    }
                }
            }
            continue;
        }
        rows.samples += chunk.num_rows();
        if entity.starts_with(paths::PLOTS) && chunk.components().0.contains_key(&scalars) {
            append_series(chunk, scalars, file.series.entry(entity).or_default());
        }
    }
    for series in file.series.values_mut() {
        sort_by_step(series);
    }
    let Some(document) = scenario_document else {
        return Err(not_ctsim("no `scenario` document in it".to_owned()));
    };
    let Some(toml) = fenced_toml(&document) else {
        return Err(not_ctsim(
            "its `scenario` document has no TOML block".to_owned(),
        ));
    };
    file.scenario_toml = toml;
    file.scenario_name = file
        .property_text(paths::PROPERTY_INPUTS, "scenario")
        .map(str::to_owned)
        .or_else(|| scenario_title(&document))
        .unwrap_or_default();
    file.scenario_document = document;
    file.made_by = match (
        file.property_text(paths::PROPERTY_CTSIM, "version"),
        file.property_text(paths::PROPERTY_CTSIM, "build"),
    ) {
        (Some(version), Some(build)) => Some(BuildInfo {
            version: version.to_owned(),
            build: build.to_owned(),
        }),
        _ => None,
    };
    Ok(file)
}

/// Checks the stream header and footer of the whole file; gives the Rerun version that wrote
/// it.
fn check_frame(path: &Path, bytes: &[u8]) -> Result<String, ReadError> {
    let path = path.to_path_buf();
    if bytes.len() < HEADER_BYTES {
        return Err(ReadError::NotARecording {
            path,
            what: format!("only {} bytes long", bytes.len()),
        });
    }
    let magic: [u8; 4] = bytes[..4].try_into().expect("four bytes");
    let local = CrateVersion::LOCAL;
    if OLD_RRD_FOURCC.contains(&magic) {
        return Err(ReadError::OldFormat {
            path,
            what: format!("stream header {}", String::from_utf8_lossy(&magic)),
            local: local.to_string(),
        });
    }
    if magic != RRD_FOURCC {
        return Err(ReadError::NotARecording {
            path,
            what: format!(
                "it starts with {:?} instead of {:?}",
                String::from_utf8_lossy(&magic),
                String::from_utf8_lossy(&RRD_FOURCC)
            ),
        });
    }
    let version = CrateVersion::from_bytes(bytes[4..8].try_into().expect("four bytes"));
    if (version.major, version.minor) > (local.major, local.minor) {
        return Err(ReadError::FutureFormat {
            path,
            file: version.to_string(),
            local: local.to_string(),
        });
    }
    if version.major == 0 && version.minor < 23 {
        return Err(ReadError::OldFormat {
            path,
            what: format!("written by Rerun {version}"),
            local: local.to_string(),
        });
    }
    // The fixed end of the stream footer: `RRF2`, `FOOT`, the number of footer entries.
    let footer = StreamFooter::ENCODED_SIZE_BYTES;
    let end = bytes.len().checked_sub(HEADER_BYTES);
    let has_footer = bytes.len() >= HEADER_BYTES + footer
        && end.is_some_and(|e| {
            bytes[e..e + 4] == RRD_FOURCC && bytes[e + 4..e + 8] == StreamFooter::RRD_IDENTIFIER
        });
    if !has_footer {
        return Err(ReadError::Truncated {
            path,
            bytes: bytes.len(),
        });
    }
    Ok(version.to_string())
}

/// The `Scalar` and `Text` components of a property chunk (its last row).
pub(crate) fn read_property(chunk: &Chunk, values: &mut BTreeMap<String, Value>) {
    for (id, column) in &chunk.components().0 {
        let key = id.to_string();
        if key.starts_with("RecordingInfo:") {
            continue;
        }
        let lists = &column.list_array;
        let Some(row) = (0..lists.len()).rev().find(|&r| lists.is_valid(r)) else {
            continue;
        };
        let array = lists.value(row);
        if let Some(numbers) = array.as_any().downcast_ref::<Float64Array>() {
            values.insert(
                key,
                Value::Numbers(numbers.iter().map(|v| v.unwrap_or(f64::NAN)).collect()),
            );
        } else if let Some(texts) = array.as_any().downcast_ref::<StringArray>() {
            values.insert(
                key,
                Value::Texts(texts.iter().map(|t| t.unwrap_or("").to_owned()).collect()),
            );
        }
    }
}

/// The last string of a static text component.
pub(crate) fn last_string(chunk: &Chunk, component: ComponentIdentifier) -> Option<String> {
    let lists = &chunk.components().0.get(&component)?.list_array;
    let row = (0..lists.len()).rev().find(|&r| lists.is_valid(r))?;
    let array = lists.value(row);
    let strings = array.as_any().downcast_ref::<StringArray>()?;
    (!strings.is_empty() && strings.is_valid(0)).then(|| strings.value(0).to_owned())
}

/// Appends the rows of a temporal `Scalars` chunk to `series`.
fn append_series(chunk: &Chunk, scalars: ComponentIdentifier, series: &mut Series) {
    let times = |name: &'static str| {
        chunk
            .timelines()
            .get(&TimelineName::from(name))
            .map(|c| c.times_raw().to_vec())
    };
    let n = chunk.num_rows();
    let step = times(paths::STEP).unwrap_or_else(|| vec![0; n]);
    let time = times(paths::SIM_TIME).unwrap_or_else(|| vec![0; n]);
    let position = times(paths::POSITION).unwrap_or_else(|| vec![0; n]);
    let values: Vec<f64> = chunk
        .iter_slices::<f64>(scalars)
        .map(|v| v.first().copied().unwrap_or(f64::NAN))
        .collect();
    if values.len() != n {
        return; // rows without the component: not a series row of ctsim's
    }
    series.step.extend(step);
    series
        .time_s
        .extend(time.into_iter().map(|t| t as f64 * 1e-9));
    series
        .position_m
        .extend(position.into_iter().map(|x| x as f64 * 1e-3));
    series.values.extend(values);
}

/// Sorts a series by step (chunks arrive in order; this makes sure).
fn sort_by_step(s: &mut Series) {
    if s.step.windows(2).all(|w| w[0] <= w[1]) {
        return;
    }
    let mut order: Vec<usize> = (0..s.step.len()).collect();
    order.sort_by_key(|&i| s.step[i]);
    let pick = |v: &[f64]| order.iter().map(|&i| v[i]).collect::<Vec<f64>>();
    s.time_s = pick(&s.time_s);
    s.position_m = pick(&s.position_m);
    s.values = pick(&s.values);
    s.step = order.iter().map(|&i| s.step[i]).collect();
}

/// The TOML of the scenario document: the content of its first fenced block with the info
/// string `toml` (the inverse of [`super::text::fenced`]).
pub fn fenced_toml(document: &str) -> Option<String> {
    let mut lines = document.split_inclusive('\n');
    let fence = loop {
        let line = lines.next()?;
        let trimmed = line.trim_end();
        let ticks = trimmed.len() - trimmed.trim_start_matches('`').len();
        if ticks >= 3 && trimmed[ticks..].trim() == "toml" {
            break &trimmed[..ticks];
        }
    };
    let mut toml = String::new();
    for line in lines {
        if line.trim_end() == fence {
            return Some(toml);
        }
        toml.push_str(line);
    }
    None
}

/// The name in the document's title `# Scenario `name``.
fn scenario_title(document: &str) -> Option<String> {
    let title = document.lines().next()?.strip_prefix("# Scenario `")?;
    Some(title.strip_suffix('`')?.to_owned())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recording::text::{fenced, scenario_markdown};

    #[test]
    fn the_toml_comes_back_out_of_the_scenario_document() {
        for toml in ["a = 1\n", "s = \"````\"\n[t]\nb = 2\n", "no_newline = 3"] {
            let md = scenario_markdown("x", toml, 100.0, Some(10.0));
            let back = fenced_toml(&md).unwrap();
            assert_eq!(back.trim_end(), toml.trim_end(), "{md}");
            assert_eq!(scenario_title(&md).as_deref(), Some("x"));
        }
        assert_eq!(fenced_toml(&fenced("", "toml")).as_deref(), Some("\n"));
        assert_eq!(fenced_toml("# nothing\n"), None);
    }
}
