//! Comparing two ctsim recordings read back ([`super::reader`]) for `ctsim compare`: the
//! scenario keys (the embedded TOML, key by key), the summary numbers (the `results`
//! property), every time series sample by sample (joined on the step), and the other entities
//! by their sample counts.
//!
//! Relative differences: of a summary number `|a − b| / max(|a|, |b|)`; of a time series the
//! absolute difference of a sample over the largest magnitude of the series in either
//! recording (a sample-by-sample ratio means nothing where a series crosses zero, as the base
//! velocity does all the time). So the largest absolute and the largest relative difference of a
//! series fall on the same sample. Two NaNs are equal; a NaN against a number differs by ∞.

use std::collections::{BTreeMap, BTreeSet};

use super::paths;
use super::reader::{EntityRows, RecordingFile, Series, Value};

/// A scenario key that differs: its dotted path (arrays of tables 1-based, as in the errors of
/// the scenario format) and its value in each recording (`None`: not written there).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct KeyDifference {
    /// Dotted key, e.g. `train.speed_m_s` or `pantograph[2].unit`.
    pub key: String,
    /// The value in A, as TOML.
    pub a: Option<String>,
    /// The value in B, as TOML.
    pub b: Option<String>,
}

/// A summary number (one element of a `results` key) in both recordings.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct NumberDifference {
    /// The key, with the 1-based index for arrays (`contact_force_mean_n[1]`).
    pub key: String,
    /// In A (`None`: missing).
    pub a: Option<f64>,
    /// In B.
    pub b: Option<f64>,
    /// `|a − b|` (∞ when one is missing or NaN).
    pub abs: f64,
    /// `|a − b| / max(|a|, |b|)`.
    pub rel: f64,
}

/// A text of the summary (`stop_reason`) that differs.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TextDifference {
    /// The key.
    pub key: String,
    /// In A.
    pub a: Option<String>,
    /// In B.
    pub b: Option<String>,
}

/// Where a sample of a series lies.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SamplePlace {
    /// Step.
    pub step: i64,
    /// Simulated time [s].
    pub time_s: f64,
    /// Position of the leading pantograph along the section [m].
    pub position_m: f64,
}

/// How one time series present in both recordings differs.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SeriesDifference {
    /// Entity path.
    pub entity: String,
    /// Samples at steps of both recordings.
    pub common: usize,
    /// Samples at steps of A only.
    pub only_a: usize,
    /// Samples at steps of B only.
    pub only_b: usize,
    /// The largest absolute difference of the common samples (0 when equal).
    pub max_abs: f64,
    /// It over the series' largest magnitude.
    pub max_rel: f64,
    /// Where it is (the first sample with it); `None` when equal.
    pub at: Option<SamplePlace>,
    /// The values there (A, B).
    pub values: Option<(f64, f64)>,
}

impl SeriesDifference {
    /// Whether the series differ beyond `tolerance` (relative), or in their steps.
    pub fn beyond(&self, tolerance: f64) -> bool {
        self.only_a > 0 || self.only_b > 0 || self.max_rel > tolerance
    }
}

/// An entity whose sample counts differ (or that is in one recording only).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct EntityDifference {
    /// Entity path.
    pub entity: String,
    /// Its rows in A (`None`: not there).
    pub a: Option<EntityRows>,
    /// Its rows in B.
    pub b: Option<EntityRows>,
}

/// What differs between two recordings.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Comparison {
    /// The relative tolerance the verdict used.
    pub tolerance: f64,
    /// Whether the scenario texts are the same (they can differ in comments only, with no key
    /// differing).
    pub same_scenario_text: bool,
    /// The scenario keys that differ, in key order. A TOML that does not parse is one entry
    /// with the key `(the TOML does not parse)`; a different end condition of the runs is the
    /// last entry, [`END_AS_RUN`].
    pub scenario_keys: Vec<KeyDifference>,
    /// Every summary number of either recording, in key order.
    pub summary_numbers: Vec<NumberDifference>,
    /// The summary texts that differ.
    pub summary_texts: Vec<TextDifference>,
    /// Every time series present in both, in entity order.
    pub series: Vec<SeriesDifference>,
    /// Time series in A only.
    pub series_only_a: Vec<String>,
    /// Time series in B only.
    pub series_only_b: Vec<String>,
    /// The other entities whose rows differ or that are in one recording only.
    pub entities: Vec<EntityDifference>,
}

impl Comparison {
    /// Whether the recordings are equal within the tolerance: the same scenario keys, every
    /// summary number and series sample within the relative tolerance, the same summary texts,
    /// the same series and steps, the same entities with the same sample counts.
    pub fn equal(&self) -> bool {
        self.scenario_keys.is_empty()
            && self.summary_texts.is_empty()
            && self.series_only_a.is_empty()
            && self.series_only_b.is_empty()
            && self.entities.is_empty()
            && self.summary_numbers.iter().all(|n| n.rel <= self.tolerance)
            && self.series.iter().all(|s| !s.beyond(self.tolerance))
    }

    /// The summary numbers that differ at all.
    pub fn differing_numbers(&self) -> impl Iterator<Item = &NumberDifference> {
        self.summary_numbers.iter().filter(|n| n.abs != 0.0)
    }

    /// The series that differ at all (in a sample or in their steps).
    pub fn differing_series(&self) -> impl Iterator<Item = &SeriesDifference> {
        self.series
            .iter()
            .filter(|s| s.max_abs != 0.0 || s.only_a > 0 || s.only_b > 0)
    }
}

/// The key under which [`Comparison::scenario_keys`] lists a different end condition of the
/// runs (the `inputs` property's `end` and `duration_s`: a `--duration-s` of one run shows here
/// though the TOML keys are the same).
pub const END_AS_RUN: &str = "(end as run, --duration-s included)";

/// Compares `a` with `b`; `tolerance` is the relative difference the verdict accepts.
pub fn compare(a: &RecordingFile, b: &RecordingFile, tolerance: f64) -> Comparison {
    let (summary_numbers, summary_texts) = compare_results(a, b);
    let mut series = Vec::new();
    let mut series_only_a = Vec::new();
    let mut series_only_b = Vec::new();
    for entity in a
        .series
        .keys()
        .chain(b.series.keys())
        .collect::<BTreeSet<_>>()
    {
        match (a.series.get(entity), b.series.get(entity)) {
            (Some(sa), Some(sb)) => series.push(compare_series(entity, sa, sb)),
            (Some(_), None) => series_only_a.push(entity.clone()),
            (None, Some(_)) => series_only_b.push(entity.clone()),
            (None, None) => {}
        }
    }
    let entities = a
        .entities
        .keys()
        .chain(b.entities.keys())
        .collect::<BTreeSet<_>>()
        .into_iter()
        .filter(|e| !a.series.contains_key(*e) && !b.series.contains_key(*e))
        .filter_map(|e| {
            let (ra, rb) = (a.entities.get(e).copied(), b.entities.get(e).copied());
            (ra != rb).then(|| EntityDifference {
                entity: e.clone(),
                a: ra,
                b: rb,
            })
        })
        .collect();
    let mut keys = scenario_keys(&a.scenario_toml, &b.scenario_toml);
    let (end_a, end_b) = (a.recorded_duration(), b.recorded_duration());
    if end_a != end_b {
        // The same TOML run for another time (`--duration-s`) is another run.
        let end = |e: Option<Option<f64>>| match e {
            Some(Some(d)) => format!("duration {d} s"),
            Some(None) => "pantograph_leaves_section".to_owned(),
            None => "not recorded".to_owned(),
        };
        keys.push(KeyDifference {
            key: END_AS_RUN.to_owned(),
            a: Some(end(end_a)),
            b: Some(end(end_b)),
        });
    }
    Comparison {
        tolerance,
        same_scenario_text: a.scenario_toml == b.scenario_toml,
        scenario_keys: keys,
        summary_numbers,
        summary_texts,
        series,
        series_only_a,
        series_only_b,
        entities,
    }
}

/// `|a − b|` and `|a − b| / max(|a|, |b|)`; two NaNs are equal, a NaN against a number is ∞
/// apart.
pub fn number_difference(a: f64, b: f64) -> (f64, f64) {
    if a == b || (a.is_nan() && b.is_nan()) {
        return (0.0, 0.0);
    }
    let abs = (a - b).abs();
    if abs.is_nan() {
        return (f64::INFINITY, f64::INFINITY);
    }
    (abs, abs / a.abs().max(b.abs()))
}

/// The `results` properties, element by element.
fn compare_results(
    a: &RecordingFile,
    b: &RecordingFile,
) -> (Vec<NumberDifference>, Vec<TextDifference>) {
    let empty = BTreeMap::new();
    let ra = a.properties.get(paths::PROPERTY_RESULTS).unwrap_or(&empty);
    let rb = b.properties.get(paths::PROPERTY_RESULTS).unwrap_or(&empty);
    let mut numbers = Vec::new();
    let mut texts = Vec::new();
    for key in ra.keys().chain(rb.keys()).collect::<BTreeSet<_>>() {
        let (va, vb) = (ra.get(key), rb.get(key));
        let as_numbers = |v: Option<&Value>| match v {
            Some(Value::Numbers(n)) => Some(n.clone()),
            _ => None,
        };
        let as_texts = |v: Option<&Value>| match v {
            Some(Value::Texts(t)) => Some(t.join(", ")),
            _ => None,
        };
        if matches!(va, Some(Value::Texts(_))) || matches!(vb, Some(Value::Texts(_))) {
            let (ta, tb) = (as_texts(va), as_texts(vb));
            if ta != tb {
                texts.push(TextDifference {
                    key: key.clone(),
                    a: ta,
                    b: tb,
                });
            }
            continue;
        }
        let (na, nb) = (
            as_numbers(va).unwrap_or_default(),
            as_numbers(vb).unwrap_or_default(),
        );
        let n = na.len().max(nb.len());
        for i in 0..n {
            let name = if n == 1 {
                key.clone()
            } else {
                format!("{key}[{}]", i + 1)
            };
            let (x, y) = (na.get(i).copied(), nb.get(i).copied());
            let (abs, rel) = match (x, y) {
                (Some(x), Some(y)) => number_difference(x, y),
                _ => (f64::INFINITY, f64::INFINITY),
            };
            numbers.push(NumberDifference {
                key: name,
                a: x,
                b: y,
                abs,
                rel,
            });
        }
    }
    (numbers, texts)
}

/// One series of both recordings, joined on the step.
fn compare_series(entity: &str, a: &Series, b: &Series) -> SeriesDifference {
    let peak = a
        .values
        .iter()
        .chain(&b.values)
        .filter(|v| v.is_finite())
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    let mut d = SeriesDifference {
        entity: entity.to_owned(),
        common: 0,
        only_a: 0,
        only_b: 0,
        max_abs: 0.0,
        max_rel: 0.0,
        at: None,
        values: None,
    };
    let (mut i, mut j) = (0, 0);
    while i < a.step.len() || j < b.step.len() {
        match (a.step.get(i), b.step.get(j)) {
            (Some(sa), Some(sb)) if sa == sb => {
                d.common += 1;
                let (x, y) = (a.values[i], b.values[j]);
                let (abs, _) = number_difference(x, y);
                if abs > d.max_abs {
                    d.max_abs = abs;
                    d.at = Some(SamplePlace {
                        step: *sa,
                        time_s: a.time_s[i],
                        position_m: a.position_m[i],
                    });
                    d.values = Some((x, y));
                }
                i += 1;
                j += 1;
            }
            (Some(sa), Some(sb)) if sa < sb => {
                d.only_a += 1;
                i += 1;
            }
            (Some(_), None) => {
                d.only_a += 1;
                i += 1;
            }
            _ => {
                d.only_b += 1;
                j += 1;
            }
        }
    }
    d.max_rel = if d.max_abs == 0.0 {
        0.0
    } else if peak > 0.0 {
        d.max_abs / peak
    } else {
        f64::INFINITY
    };
    d
}

/// The scenario keys that differ between two TOML texts.
pub fn scenario_keys(a: &str, b: &str) -> Vec<KeyDifference> {
    let parse = |t: &str| t.parse::<toml::Table>();
    let (ta, tb) = match (parse(a), parse(b)) {
        (Ok(ta), Ok(tb)) => (ta, tb),
        (ra, rb) => {
            if a == b {
                return Vec::new();
            }
            let what = |r: Result<toml::Table, toml::de::Error>| match r {
                Ok(_) => "parses".to_owned(),
                Err(e) => e.message().to_owned(),
            };
            return vec![KeyDifference {
                key: "(the TOML does not parse)".to_owned(),
                a: Some(what(ra)),
                b: Some(what(rb)),
            }];
        }
    };
    let (mut fa, mut fb) = (BTreeMap::new(), BTreeMap::new());
    flatten("", &toml::Value::Table(ta), &mut fa);
    flatten("", &toml::Value::Table(tb), &mut fb);
    fa.keys()
        .chain(fb.keys())
        .collect::<BTreeSet<_>>()
        .into_iter()
        .filter_map(|k| {
            let (va, vb) = (fa.get(k), fb.get(k));
            (va != vb).then(|| KeyDifference {
                key: k.clone(),
                a: va.map(ToString::to_string),
                b: vb.map(ToString::to_string),
            })
        })
        .collect()
}

/// Every leaf of a TOML value by its dotted key; arrays of tables by their 1-based index
/// (`pantograph[2].unit`), other arrays as one value.
fn flatten(prefix: &str, value: &toml::Value, out: &mut BTreeMap<String, toml::Value>) {
    let join = |key: &str| {
        if prefix.is_empty() {
            key.to_owned()
        } else {
            format!("{prefix}.{key}")
        }
    };
    match value {
        toml::Value::Table(t) => {
            for (k, v) in t {
                flatten(&join(k), v, out);
            }
        }
        toml::Value::Array(items) if !items.is_empty() && items.iter().all(|v| v.is_table()) => {
            for (i, v) in items.iter().enumerate() {
                flatten(&format!("{prefix}[{}]", i + 1), v, out);
            }
        }
        v => {
            out.insert(prefix.to_owned(), v.clone());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scenario_keys_name_what_changed() {
        let a = "name = \"x\"\n[train]\nspeed_m_s = 100.0\n[[pantograph]]\nunit = 1\n";
        let b = "name = \"x\" # same\n[train]\nspeed_m_s = 90.0\n[[pantograph]]\nunit = 1\n\
                 [[pantograph]]\nunit = 2\n";
        let d = scenario_keys(a, b);
        assert_eq!(d.len(), 2, "{d:?}");
        assert_eq!(d[0].key, "pantograph[2].unit");
        assert_eq!((d[0].a.as_deref(), d[0].b.as_deref()), (None, Some("2")));
        assert_eq!(d[1].key, "train.speed_m_s");
        assert_eq!(
            (d[1].a.as_deref(), d[1].b.as_deref()),
            (Some("100.0"), Some("90.0"))
        );
        assert!(scenario_keys(a, "# a comment\n".to_owned().as_str()).len() > 1);
        assert!(scenario_keys(a, &format!("# a comment\n{a}")).is_empty());
        assert_eq!(scenario_keys(a, "[x")[0].key, "(the TOML does not parse)");
    }

    #[test]
    fn relative_differences() {
        assert_eq!(number_difference(1.0, 1.0), (0.0, 0.0));
        assert_eq!(number_difference(f64::NAN, f64::NAN), (0.0, 0.0));
        assert_eq!(number_difference(2.0, 1.0), (1.0, 0.5));
        assert_eq!(number_difference(f64::NAN, 1.0).0, f64::INFINITY);
    }

    #[test]
    fn series_are_joined_on_the_step_and_relative_to_their_peak() {
        let s = |steps: &[i64], values: &[f64]| Series {
            step: steps.to_vec(),
            time_s: steps.iter().map(|&k| k as f64 * 1e-4).collect(),
            position_m: steps.iter().map(|&k| k as f64 * 0.01).collect(),
            values: values.to_vec(),
        };
        let d = compare_series(
            "p",
            &s(&[0, 1, 2], &[0.0, 10.0, -4.0]),
            &s(&[0, 1, 2], &[0.0, 10.0, -3.0]),
        );
        assert_eq!((d.common, d.only_a, d.only_b), (3, 0, 0));
        assert_eq!(d.max_abs, 1.0);
        assert_eq!(d.max_rel, 0.1);
        assert_eq!(d.at.unwrap().step, 2);
        assert_eq!(d.values, Some((-4.0, -3.0)));
        assert!(d.beyond(0.05) && !d.beyond(0.1));
        let d = compare_series("p", &s(&[0, 1], &[1.0, 1.0]), &s(&[0, 2], &[1.0, 1.0]));
        assert_eq!((d.common, d.only_a, d.only_b), (1, 1, 1));
        assert!(d.beyond(1.0));
    }
}
