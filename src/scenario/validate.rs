//! From the schema ([`super::schema`]) to [`SimulationParams`]: defaults, range checks,
//! cross-checks. This is the only place where scenario values are checked; what comes out is
//! valid by construction.

use std::ops::Range;

use toml::Spanned;

use super::schema::{
    CatenaryPantographSection, CatenarySection, DroppersSection, Field, FoundationEntry,
    MessengerSection, PantographEntry, RailSection, RunSection, ScenarioFile, SteadyArmSection,
    TrackSection, TrainSection, VehicleSection, WireSection,
};
use crate::catenary::en50318::evaluation_window;
use crate::catenary::{
    CatenaryError, CatenaryParams, CatenaryStatics, DropperCheck, Droppers, PantographParams,
    PantographPlacement, SteadyArm, Wire,
};
use crate::error::ScenarioError;
use crate::simulation::{CatenarySetup, EndCondition, SimulationParams};
use crate::train_track::params::{
    BeamEnds, FoundationSegment, PantographMount, RailBeam, Suspension, TrackParams, TrainParams,
    TrainTrackParams, VehicleParams, BASIC_FOUNDATION_DAMPING, BASIC_FOUNDATION_STIFFNESS,
    PRIMARY_ONLY_STIFFNESS_FACTOR, STIFFNESS_STEP_RATIO,
};

/// Default time step \[s\] (docs/model.md §2: "a time step of 1e-4 s is typical").
pub const DEFAULT_DT: f64 = 1e-4;
/// Largest accepted time step \[s\]: the bogie modes (≈ 5.7 Hz) and the wheel–rail contact
/// (tens of Hz) need at least a few hundred steps per second.
pub const MAX_DT: f64 = 1e-2;
/// Default display rate \[Hz\] (100 frames per simulated second: smooth playback at a size that fits a bug report).
pub const DEFAULT_DISPLAY_RATE: f64 = 100.0;
/// Spacing of the wire samples of a snapshot \[m\] (display resolution: a third of the
/// shortest dropper bay of the default catenary, so the sag between droppers shows).
pub const DEFAULT_WIRE_SAMPLE_SPACING: f64 = 2.0;
/// Default speed \[m/s\] (the paper's higher speed, the default scenario).
pub const DEFAULT_SPEED: f64 = 100.0;
/// Default number of units (the paper's trainset).
pub const DEFAULT_UNITS: usize = 8;
/// Largest number of units.
pub const MAX_UNITS: i64 = 64;
/// Largest simulated duration \[s\].
pub const MAX_DURATION: f64 = 3600.0;
/// Largest section length \[m\].
pub const MAX_LENGTH: f64 = 100_000.0;
/// Largest speed \[m/s\] (3600 km/h: far above any critical speed of a real track).
pub const MAX_SPEED: f64 = 1000.0;
/// Largest number of pantographs (docs/model.md §2; the catenary's limit).
pub use crate::catenary::MAX_PANTOGRAPHS;
/// Largest number of catenary spans (6 km of 60 m spans).
pub const MAX_SPANS: i64 = 100;
/// Largest span length \[m\] (real spans are 40–80 m).
pub const MAX_SPAN_LENGTH: f64 = 500.0;
/// Largest number of Ritz sine terms per span and wire.
pub const MAX_TERMS_PER_SPAN: i64 = 1000;
/// Largest number of Ritz coordinates of the whole catenary, `spans × (terms_per_span +
/// messenger_terms_per_span)`: the model is diagonalised once with a dense eigensolver, O(N³)
/// in time and O(N²) in memory (6000 coordinates: about 300 MB per matrix).
pub const MAX_RITZ_COORDINATES: i64 = 6000;
/// Largest system height \[m\].
pub const MAX_SYSTEM_HEIGHT: f64 = 10.0;
/// Largest contact wire pre-sag \[m\].
pub const MAX_PRESAG: f64 = 1.0;
/// Largest number of droppers per span.
pub const MAX_DROPPERS_PER_SPAN: usize = 100;

/// An interval of allowed real values; prints as `(0, 0.01]`, `> 0`, `≥ 0`.
#[derive(Debug, Clone, Copy)]
struct Interval {
    lo: f64,
    lo_open: bool,
    hi: f64,
    hi_open: bool,
}

impl Interval {
    const POSITIVE: Self = Self::new(0.0, true, f64::INFINITY, true);
    const NON_NEGATIVE: Self = Self::new(0.0, false, f64::INFINITY, true);
    /// \[0, 1): a damping ratio, the compressive factor κ.
    const UNIT_RATIO: Self = Self::new(0.0, false, 1.0, true);

    const fn new(lo: f64, lo_open: bool, hi: f64, hi_open: bool) -> Self {
        Self {
            lo,
            lo_open,
            hi,
            hi_open,
        }
    }
    /// (lo, hi]
    const fn open_closed(lo: f64, hi: f64) -> Self {
        Self::new(lo, true, hi, false)
    }
    /// \[lo, hi\]
    const fn closed(lo: f64, hi: f64) -> Self {
        Self::new(lo, false, hi, false)
    }
    /// (lo, hi)
    const fn open(lo: f64, hi: f64) -> Self {
        Self::new(lo, true, hi, true)
    }

    fn contains(&self, x: f64) -> bool {
        x.is_finite()
            && if self.lo_open {
                x > self.lo
            } else {
                x >= self.lo
            }
            && if self.hi_open {
                x < self.hi
            } else {
                x <= self.hi
            }
    }
}

impl std::fmt::Display for Interval {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.hi.is_infinite() {
            let op = if self.lo_open { ">" } else { "≥" };
            write!(f, "{op} {} (finite)", self.lo)
        } else {
            let l = if self.lo_open { '(' } else { '[' };
            let r = if self.hi_open { ')' } else { ']' };
            write!(f, "{l}{}, {}{r}", self.lo, self.hi)
        }
    }
}

/// Validation context: the origin and the text, to turn spans into lines and values.
pub(super) struct Ctx<'a> {
    pub file: &'a str,
    pub text: &'a str,
}

impl Ctx<'_> {
    /// 1-based line of a byte offset.
    pub fn line_of(&self, offset: usize) -> usize {
        let end = offset.min(self.text.len());
        self.text.as_bytes()[..end]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1
    }

    fn raw(&self, span: &Range<usize>) -> String {
        self.text
            .get(span.clone())
            .unwrap_or("?")
            .trim()
            .to_string()
    }

    fn out_of_range(
        &self,
        key: &str,
        span: &Range<usize>,
        allowed: impl ToString,
    ) -> ScenarioError {
        ScenarioError::OutOfRange {
            file: self.file.to_string(),
            line: self.line_of(span.start),
            key: key.to_string(),
            value: self.raw(span),
            allowed: allowed.to_string(),
        }
    }

    /// A defaulted value that a cross-check refuses: blame the line of the key that made it so.
    fn default_out_of_range(
        &self,
        key: &str,
        value: f64,
        blame: &Range<usize>,
        allowed: impl ToString,
    ) -> ScenarioError {
        ScenarioError::OutOfRange {
            file: self.file.to_string(),
            line: self.line_of(blame.start),
            key: key.to_string(),
            value: format!("{value} (the default)"),
            allowed: allowed.to_string(),
        }
    }

    fn conflict(&self, key: &str, span: &Range<usize>, reason: impl ToString) -> ScenarioError {
        ScenarioError::Conflict {
            file: self.file.to_string(),
            line: self.line_of(span.start),
            key: key.to_string(),
            reason: reason.to_string(),
        }
    }

    /// A real value or its default, checked against `allowed`.
    fn real(
        &self,
        field: &Field<f64>,
        key: &str,
        default: f64,
        allowed: Interval,
    ) -> Result<f64, ScenarioError> {
        match field {
            None => Ok(default),
            Some(s) if allowed.contains(*s.get_ref()) => Ok(*s.get_ref()),
            Some(s) => Err(self.out_of_range(key, &s.span(), allowed)),
        }
    }

    /// An integer or its default, checked against `lo..=hi`.
    fn integer(
        &self,
        field: &Field<i64>,
        key: &str,
        default: i64,
        lo: i64,
        hi: i64,
    ) -> Result<i64, ScenarioError> {
        match field {
            None => Ok(default),
            Some(s) if (lo..=hi).contains(s.get_ref()) => Ok(*s.get_ref()),
            Some(s) => Err(self.out_of_range(key, &s.span(), format!("an integer in {lo}..={hi}"))),
        }
    }

    /// One of the given words, or the default.
    fn word<'w>(
        &self,
        field: &Field<String>,
        key: &str,
        default: &'w str,
        words: &[&'w str],
    ) -> Result<&'w str, ScenarioError> {
        match field {
            None => Ok(default),
            Some(s) => words
                .iter()
                .copied()
                .find(|w| *w == s.get_ref())
                .ok_or_else(|| {
                    let list: Vec<String> = words.iter().map(|w| format!("\"{w}\"")).collect();
                    self.out_of_range(key, &s.span(), format!("one of {}", list.join(", ")))
                }),
        }
    }

    /// A value computed from defaults that a cross-check refuses, or a given one.
    fn cross_check(
        &self,
        field: &Field<f64>,
        key: &str,
        value: f64,
        blame: Option<&Range<usize>>,
        allowed: Interval,
    ) -> Result<(), ScenarioError> {
        if allowed.contains(value) {
            return Ok(());
        }
        Err(match (field, blame) {
            (Some(s), _) => self.out_of_range(key, &s.span(), allowed),
            (None, Some(b)) => self.default_out_of_range(key, value, b, allowed),
            (None, None) => self.default_out_of_range(key, value, &(0..0), allowed),
        })
    }
}

/// The span of the first header of table `name` or of one of its sub-tables (`[name]`,
/// `[name.sub]`), for errors that blame the table; `0..0` if there is none.
fn table_header_span(text: &str, name: &str) -> Range<usize> {
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let l = line.trim_start();
        if let Some(rest) = l.strip_prefix('[').and_then(|r| r.strip_prefix(name)) {
            if rest.starts_with(']') || rest.starts_with('.') {
                return offset..offset + line.trim_end().len();
            }
        }
        offset += line.len();
    }
    0..0
}

fn span_of<T>(f: &Field<T>) -> Option<Range<usize>> {
    f.as_ref().map(Spanned::span)
}

/// Converts a parsed file into valid parameters. `default_name` is used when the file has no
/// `name` (the file stem or the built-in's name).
pub(super) fn to_params(
    ctx: &Ctx<'_>,
    file: &ScenarioFile,
    default_name: &str,
) -> Result<SimulationParams, ScenarioError> {
    let name = match &file.name {
        None => default_name.to_string(),
        Some(s) => {
            let n = s.get_ref();
            let ok = !n.is_empty()
                && n.len() <= 100
                && !n.starts_with('.')
                && n.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c));
            if !ok {
                return Err(ctx.out_of_range(
                    "name",
                    &s.span(),
                    "1 to 100 characters of A-Z a-z 0-9 _ - . (it names the .rrd file), not starting with '.'",
                ));
            }
            n.clone()
        }
    };
    if let Some(d) = &file.description {
        if d.get_ref().contains('\n') {
            return Err(ctx.out_of_range("description", &d.span(), "a single line"));
        }
    }

    let default_run = RunSection::default();
    let run = file.run.as_ref().unwrap_or(&default_run);
    let default_track = TrackSection::default();
    let track_s = file.track.as_ref().unwrap_or(&default_track);
    let default_train = TrainSection::default();
    let train_s = file.train.as_ref().unwrap_or(&default_train);

    let (dt, end, display_rate) = run_section(ctx, run)?;
    let track = track_section(ctx, track_s)?;
    let train = train_section(ctx, train_s, file.pantograph.as_ref())?;

    let has_table = file.catenary.is_some();
    let subsystems = ctx.word(
        &run.subsystems,
        "run.subsystems",
        if has_table {
            "coupled"
        } else {
            "train_track_only"
        },
        &["coupled", "catenary_only", "train_track_only"],
    )?;
    // A `[catenary]` table is checked even when `train_track_only` switches (A) off.
    let default_catenary = CatenarySection::default();
    let setup = match (&file.catenary, subsystems) {
        (Some(c), _) => Some(catenary_section(
            ctx,
            c,
            &table_header_span(ctx.text, "catenary"),
            &track,
            span_of(&track_s.length_m),
            &train,
            dt,
        )?),
        (None, "train_track_only") => None,
        (None, _) => {
            let blame = span_of(&run.subsystems).unwrap_or(0..0);
            Some(catenary_section(
                ctx,
                &default_catenary,
                &blame,
                &track,
                span_of(&track_s.length_m),
                &train,
                dt,
            )?)
        }
    };
    let (track_dynamics, catenary) = match subsystems {
        "coupled" => (true, setup),
        "catenary_only" => (false, setup),
        _ => (true, None),
    };

    Ok(SimulationParams {
        name,
        train_track: TrainTrackParams { track, train, dt },
        track_dynamics,
        catenary,
        end,
        display_rate,
        wire_sample_spacing: DEFAULT_WIRE_SAMPLE_SPACING,
    })
}

/// `[catenary]` and its sub-tables. `table` is the span of the table (blamed for errors of
/// defaulted values); `track_length_span` the span of `track.length_m`, if given.
fn catenary_section(
    ctx: &Ctx<'_>,
    c: &CatenarySection,
    table: &Range<usize>,
    track: &TrackParams,
    track_length_span: Option<Range<usize>>,
    train: &TrainParams,
    dt: f64,
) -> Result<CatenarySetup, ScenarioError> {
    let base = match ctx.word(&c.preset, "catenary.preset", "paper", &["paper", "en50318"])? {
        "en50318" => CatenaryParams::default(),
        _ => CatenaryParams::paper(),
    };
    let spans = ctx.integer(&c.spans, "catenary.spans", base.spans as i64, 1, MAX_SPANS)? as usize;
    let span_length = ctx.real(
        &c.span_length_m,
        "catenary.span_length_m",
        base.span_length,
        Interval::open_closed(0.0, MAX_SPAN_LENGTH),
    )?;
    let (messenger, messenger_axial_stiffness) =
        messenger_section(ctx, c.messenger.as_ref(), &base)?;
    let contact_wire = wire_section(
        ctx,
        c.contact_wire.as_ref(),
        "catenary.contact_wire",
        &base.contact_wire,
    )?;
    let droppers = droppers_section(
        ctx,
        c.droppers.as_ref(),
        &base.droppers,
        span_length,
        span_of(&c.span_length_m),
    )?;
    let steady_arm = steady_arm_section(ctx, c.steady_arm.as_ref(), &base.steady_arm)?;
    let system_height = ctx.real(
        &c.system_height_m,
        "catenary.system_height_m",
        base.system_height,
        Interval::open_closed(0.0, MAX_SYSTEM_HEIGHT),
    )?;
    let presag = ctx.real(
        &c.presag_m,
        "catenary.presag_m",
        base.presag,
        Interval::closed(0.0, MAX_PRESAG),
    )?;
    let terms = ctx.integer(
        &c.terms_per_span,
        "catenary.terms_per_span",
        base.terms_per_span as i64,
        1,
        MAX_TERMS_PER_SPAN,
    )?;
    let messenger_terms = ctx.integer(
        &c.messenger_terms_per_span,
        "catenary.messenger_terms_per_span",
        terms,
        1,
        MAX_TERMS_PER_SPAN,
    )?;
    let coordinates = spans as i64 * (terms + messenger_terms);
    if coordinates > MAX_RITZ_COORDINATES {
        let (key, span) = [
            ("catenary.terms_per_span", span_of(&c.terms_per_span)),
            (
                "catenary.messenger_terms_per_span",
                span_of(&c.messenger_terms_per_span),
            ),
            ("catenary.spans", span_of(&c.spans)),
        ]
        .into_iter()
        .find_map(|(k, s)| s.map(|s| (k, s)))
        .unwrap_or(("catenary.terms_per_span", table.clone()));
        return Err(ctx.conflict(
            key,
            &span,
            format!(
                "gives spans × (terms_per_span + messenger_terms_per_span) = {spans} × ({terms} + \
                 {messenger_terms}) = {coordinates} Ritz coordinates; at most \
                 {MAX_RITZ_COORDINATES} (the model is diagonalised with a dense solver)"
            ),
        ));
    }
    let residual_flexibility = c
        .residual_flexibility
        .as_ref()
        .map_or(base.residual_flexibility, |b| *b.get_ref());
    let dropper_check = dropper_check(ctx, c)?;

    let params = CatenaryParams {
        spans,
        span_length,
        messenger,
        messenger_axial_stiffness,
        contact_wire,
        droppers,
        steady_arm,
        system_height,
        presag,
        terms_per_span: terms as usize,
        messenger_terms_per_span: messenger_terms as usize,
        dropper_check,
        residual_flexibility,
    };

    // Every dropper has a positive length in the static state.
    let statics = CatenaryStatics::new(&params);
    let shortest = statics
        .dropper_lengths()
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    if shortest <= 0.0 {
        let (key, span) = match (&c.system_height_m, &c.presag_m) {
            (Some(h), _) => ("catenary.system_height_m", h.span()),
            (None, Some(p)) => ("catenary.presag_m", p.span()),
            (None, None) => ("catenary.system_height_m", table.clone()),
        };
        return Err(ctx.conflict(
            key,
            &span,
            format!(
                "is too small: with a messenger sag of {:.3} m the shortest dropper would be \
                 {shortest:.3} m long (it must be > 0)",
                statics.messenger_sag
            ),
        ));
    }

    // The section lies on the track.
    let length = params.length();
    if length > track.length + 1e-9 {
        let span = span_of(&c.spans)
            .or(span_of(&c.span_length_m))
            .or(track_length_span)
            .unwrap_or(table.clone());
        return Err(ctx.conflict(
            "catenary.spans",
            &span,
            format!(
                "× `catenary.span_length_m` = {spans} × {span_length} m = {length} m: the \
                 catenary section must fit on the track (`track.length_m` = {} m)",
                track.length
            ),
        ));
    }
    let start = ctx.real(&c.start_m, "catenary.start_m", 0.0, Interval::NON_NEGATIVE)?;
    ctx.cross_check(
        &c.start_m,
        "catenary.start_m",
        start,
        Some(table),
        Interval::closed(0.0, track.length - length),
    )?;

    // The evaluation window, catenary coordinates.
    let (from_default, to_default) = evaluation_window(&params);
    let from = ctx.real(
        &c.evaluation_from_m,
        "catenary.evaluation_from_m",
        from_default,
        Interval::closed(0.0, length),
    )?;
    let to = ctx.real(
        &c.evaluation_to_m,
        "catenary.evaluation_to_m",
        to_default,
        Interval::closed(0.0, length),
    )?;
    ctx.cross_check(
        &c.evaluation_to_m,
        "catenary.evaluation_to_m",
        to,
        span_of(&c.evaluation_from_m).as_ref().or(Some(table)),
        Interval::open_closed(from, length),
    )?;

    let pantograph = pantograph_model(ctx, c.pantograph.as_ref())?;

    // The model validates too: a valid scenario must build.
    let placements: Vec<PantographPlacement> = crate::train_track::TrainGeometry::ten_dof(train)
        .pantograph_starts()
        .into_iter()
        .map(|x| PantographPlacement {
            params: pantograph,
            start: x - start,
        })
        .collect();
    crate::catenary::model::check_parameters(&params, &placements, train.speed, dt).map_err(
        |e| match e {
            CatenaryError::OutOfRange {
                name,
                value,
                allowed,
            } => ScenarioError::OutOfRange {
                file: ctx.file.to_string(),
                line: ctx.line_of(table.start),
                key: format!("catenary ({name})"),
                value: value.to_string(),
                allowed: allowed.to_string(),
            },
            other => ScenarioError::Conflict {
                file: ctx.file.to_string(),
                line: ctx.line_of(table.start),
                key: "catenary".to_string(),
                reason: other.to_string(),
            },
        },
    )?;

    Ok(CatenarySetup {
        params,
        pantograph,
        start,
        evaluation: (from, to),
    })
}

fn messenger_section(
    ctx: &Ctx<'_>,
    m: Option<&MessengerSection>,
    base: &CatenaryParams,
) -> Result<(Wire, f64), ScenarioError> {
    let d = base.messenger;
    let Some(m) = m else {
        return Ok((d, base.messenger_axial_stiffness));
    };
    let k = |s: &str| format!("catenary.messenger.{s}");
    Ok((
        Wire {
            mass_per_length: ctx.real(
                &m.mass_kg_m,
                &k("mass_kg_m"),
                d.mass_per_length,
                Interval::POSITIVE,
            )?,
            tension: ctx.real(&m.tension_n, &k("tension_n"), d.tension, Interval::POSITIVE)?,
            damping_ratio: ctx.real(
                &m.damping_ratio,
                &k("damping_ratio"),
                d.damping_ratio,
                Interval::UNIT_RATIO,
            )?,
        },
        ctx.real(
            &m.axial_stiffness_n,
            &k("axial_stiffness_n"),
            base.messenger_axial_stiffness,
            Interval::NON_NEGATIVE,
        )?,
    ))
}

fn wire_section(
    ctx: &Ctx<'_>,
    w: Option<&WireSection>,
    table: &str,
    d: &Wire,
) -> Result<Wire, ScenarioError> {
    let Some(w) = w else { return Ok(*d) };
    let k = |s: &str| format!("{table}.{s}");
    Ok(Wire {
        mass_per_length: ctx.real(
            &w.mass_kg_m,
            &k("mass_kg_m"),
            d.mass_per_length,
            Interval::POSITIVE,
        )?,
        tension: ctx.real(&w.tension_n, &k("tension_n"), d.tension, Interval::POSITIVE)?,
        damping_ratio: ctx.real(
            &w.damping_ratio,
            &k("damping_ratio"),
            d.damping_ratio,
            Interval::UNIT_RATIO,
        )?,
    })
}

fn droppers_section(
    ctx: &Ctx<'_>,
    s: Option<&DroppersSection>,
    d: &Droppers,
    span_length: f64,
    span_length_span: Option<Range<usize>>,
) -> Result<Droppers, ScenarioError> {
    let default = DroppersSection::default();
    let s = s.unwrap_or(&default);
    let k = |s: &str| format!("catenary.droppers.{s}");
    let stiffness = ctx.real(
        &s.stiffness_n_m,
        &k("stiffness_n_m"),
        d.stiffness,
        Interval::POSITIVE,
    )?;
    let compressive_factor = ctx.real(
        &s.compressive_factor,
        &k("compressive_factor"),
        d.compressive_factor,
        Interval::UNIT_RATIO,
    )?;
    let positions = match &s.positions_m {
        None => {
            // The default positions must fit a changed span length.
            let last = d.positions.last().copied().unwrap_or(0.0);
            if last >= span_length {
                let span = span_length_span.unwrap_or(0..0);
                return Err(ctx.conflict(
                    "catenary.span_length_m",
                    &span,
                    format!(
                        "is too short for the default dropper positions (the last at {last} m); \
                         give `catenary.droppers.positions_m`"
                    ),
                ));
            }
            d.positions.clone()
        }
        Some(list) => {
            let n = list.get_ref().len();
            if n == 0 || n > MAX_DROPPERS_PER_SPAN {
                return Err(ctx.out_of_range(
                    &k("positions_m"),
                    &list.span(),
                    format!("1 to {MAX_DROPPERS_PER_SPAN} positions (found {n})"),
                ));
            }
            let mut out: Vec<f64> = Vec::with_capacity(n);
            for (i, x) in list.get_ref().iter().enumerate() {
                let prev = out.last().copied().unwrap_or(0.0);
                let allowed = Interval::open(prev, span_length);
                if !allowed.contains(*x.get_ref()) {
                    return Err(ctx.out_of_range(
                        &format!("catenary.droppers.positions_m[{}]", i + 1),
                        &x.span(),
                        format!(
                            "{allowed} (strictly increasing, inside the span of {span_length} m)"
                        ),
                    ));
                }
                out.push(*x.get_ref());
            }
            out
        }
    };
    Ok(Droppers {
        stiffness,
        compressive_factor,
        positions,
    })
}

fn steady_arm_section(
    ctx: &Ctx<'_>,
    s: Option<&SteadyArmSection>,
    d: &SteadyArm,
) -> Result<SteadyArm, ScenarioError> {
    let Some(s) = s else { return Ok(*d) };
    Ok(SteadyArm {
        mass: ctx.real(
            &s.mass_kg,
            "catenary.steady_arm.mass_kg",
            d.mass,
            Interval::NON_NEGATIVE,
        )?,
        stiffness: ctx.real(
            &s.stiffness_n_m,
            "catenary.steady_arm.stiffness_n_m",
            d.stiffness,
            Interval::NON_NEGATIVE,
        )?,
    })
}

fn dropper_check(ctx: &Ctx<'_>, c: &CatenarySection) -> Result<DropperCheck, ScenarioError> {
    let word = ctx.word(
        &c.dropper_check,
        "catenary.dropper_check",
        "window",
        &["window", "all"],
    )?;
    if word == "all" {
        for (key, span) in [
            (
                "catenary.dropper_check_behind_m",
                span_of(&c.dropper_check_behind_m),
            ),
            (
                "catenary.dropper_check_ahead_m",
                span_of(&c.dropper_check_ahead_m),
            ),
            (
                "catenary.dropper_check_sweep_every",
                span_of(&c.dropper_check_sweep_every),
            ),
        ] {
            if let Some(span) = span {
                return Err(ctx.conflict(
                    key,
                    &span,
                    "needs `catenary.dropper_check = \"window\"`",
                ));
            }
        }
        return Ok(DropperCheck::All);
    }
    let DropperCheck::Window {
        behind,
        ahead,
        sweep_every,
    } = DropperCheck::default()
    else {
        unreachable!("the default dropper check is a window")
    };
    Ok(DropperCheck::Window {
        behind: ctx.real(
            &c.dropper_check_behind_m,
            "catenary.dropper_check_behind_m",
            behind,
            Interval::NON_NEGATIVE,
        )?,
        ahead: ctx.real(
            &c.dropper_check_ahead_m,
            "catenary.dropper_check_ahead_m",
            ahead,
            Interval::NON_NEGATIVE,
        )?,
        sweep_every: ctx.integer(
            &c.dropper_check_sweep_every,
            "catenary.dropper_check_sweep_every",
            sweep_every as i64,
            1,
            1_000_000,
        )? as usize,
    })
}

fn pantograph_model(
    ctx: &Ctx<'_>,
    s: Option<&CatenaryPantographSection>,
) -> Result<PantographParams, ScenarioError> {
    let d = PantographParams::default();
    let Some(s) = s else { return Ok(d) };
    let p = Interval::POSITIVE;
    let nn = Interval::NON_NEGATIVE;
    let k = |s: &str| format!("catenary.pantograph.{s}");
    Ok(PantographParams {
        head_mass: ctx.real(&s.head_mass_kg, &k("head_mass_kg"), d.head_mass, p)?,
        frame_mass: ctx.real(&s.frame_mass_kg, &k("frame_mass_kg"), d.frame_mass, p)?,
        upper_stiffness: ctx.real(
            &s.upper_stiffness_n_m,
            &k("upper_stiffness_n_m"),
            d.upper_stiffness,
            nn,
        )?,
        upper_damping: ctx.real(
            &s.upper_damping_ns_m,
            &k("upper_damping_ns_m"),
            d.upper_damping,
            nn,
        )?,
        lower_stiffness: ctx.real(
            &s.lower_stiffness_n_m,
            &k("lower_stiffness_n_m"),
            d.lower_stiffness,
            nn,
        )?,
        lower_damping: ctx.real(
            &s.lower_damping_ns_m,
            &k("lower_damping_ns_m"),
            d.lower_damping,
            nn,
        )?,
        static_force: ctx.real(&s.static_force_n, &k("static_force_n"), d.static_force, p)?,
        contact_stiffness: ctx.real(
            &s.contact_stiffness_n_m,
            &k("contact_stiffness_n_m"),
            d.contact_stiffness,
            p,
        )?,
        unilateral: s.unilateral.as_ref().map_or(d.unilateral, |b| *b.get_ref()),
    })
}

fn run_section(ctx: &Ctx<'_>, run: &RunSection) -> Result<(f64, EndCondition, f64), ScenarioError> {
    let dt = ctx.real(
        &run.dt_s,
        "run.dt_s",
        DEFAULT_DT,
        Interval::open_closed(0.0, MAX_DT),
    )?;
    let end_word = ctx.word(
        &run.end,
        "run.end",
        if run.duration_s.is_some() {
            "duration"
        } else {
            "pantograph_leaves_section"
        },
        &["pantograph_leaves_section", "duration"],
    )?;
    let end = match (end_word, &run.duration_s) {
        ("duration", Some(_)) => EndCondition::Duration(ctx.real(
            &run.duration_s,
            "run.duration_s",
            0.0,
            Interval::open_closed(0.0, MAX_DURATION),
        )?),
        ("duration", None) => {
            let span = span_of(&run.end).unwrap_or(0..0);
            return Err(ctx.conflict("run.end", &span, "= \"duration\" needs `run.duration_s`"));
        }
        (_, Some(d)) => {
            return Err(ctx.conflict(
                "run.duration_s",
                &d.span(),
                "cannot be given with `run.end = \"pantograph_leaves_section\"`",
            ))
        }
        (_, None) => EndCondition::PantographLeavesSection,
    };
    let display_rate = ctx.real(
        &run.display_rate_hz,
        "run.display_rate_hz",
        DEFAULT_DISPLAY_RATE,
        Interval::POSITIVE,
    )?;
    // At most one snapshot per step.
    ctx.cross_check(
        &run.display_rate_hz,
        "run.display_rate_hz",
        display_rate,
        span_of(&run.dt_s).as_ref(),
        Interval::open_closed(0.0, 1.0 / dt),
    )?;
    Ok((dt, end, display_rate))
}

fn track_section(ctx: &Ctx<'_>, t: &TrackSection) -> Result<TrackParams, ScenarioError> {
    let length = ctx.real(
        &t.length_m,
        "track.length_m",
        300.0,
        Interval::open_closed(0.0, MAX_LENGTH),
    )?;
    let element_length = ctx.real(
        &t.element_length_m,
        "track.element_length_m",
        0.25,
        Interval::POSITIVE,
    )?;
    ctx.cross_check(
        &t.element_length_m,
        "track.element_length_m",
        element_length,
        span_of(&t.length_m).as_ref(),
        Interval::open_closed(0.0, length),
    )?;
    let rail = rail_section(ctx, t.rail.as_ref())?;
    let segments = match &t.foundation {
        Some(list) => {
            let shorthand = [
                ("track.discontinuity", span_of(&t.discontinuity)),
                ("track.step_at_m", span_of(&t.step_at_m)),
                ("track.ratio", span_of(&t.ratio)),
                ("track.stiffness_n_m2", span_of(&t.stiffness_n_m2)),
                ("track.damping_ns_m2", span_of(&t.damping_ns_m2)),
            ];
            if let Some((key, Some(span))) = shorthand.iter().find(|(_, s)| s.is_some()) {
                return Err(ctx.conflict(
                    key,
                    span,
                    "is a foundation shorthand and cannot be given together with `[[track.foundation]]` segments",
                ));
            }
            explicit_segments(ctx, list, length)?
        }
        None => shorthand_segments(ctx, t, length)?,
    };
    Ok(TrackParams {
        length,
        element_length,
        rail,
        segments,
        // The paper's GFEM track is clamped at both ends; simply supported ends exist for the
        // verification cases only.
        ends: BeamEnds::Clamped,
    })
}

fn rail_section(ctx: &Ctx<'_>, r: Option<&RailSection>) -> Result<RailBeam, ScenarioError> {
    let d = RailBeam::default();
    let Some(r) = r else { return Ok(d) };
    Ok(RailBeam {
        bending_stiffness: ctx.real(
            &r.bending_stiffness_n_m2,
            "track.rail.bending_stiffness_n_m2",
            d.bending_stiffness,
            Interval::POSITIVE,
        )?,
        mass_per_length: ctx.real(
            &r.mass_kg_m,
            "track.rail.mass_kg_m",
            d.mass_per_length,
            Interval::POSITIVE,
        )?,
        retardation_time: ctx.real(
            &r.retardation_time_s,
            "track.rail.retardation_time_s",
            d.retardation_time,
            Interval::closed(0.0, 1e-2),
        )?,
    })
}

fn shorthand_segments(
    ctx: &Ctx<'_>,
    t: &TrackSection,
    length: f64,
) -> Result<Vec<FoundationSegment>, ScenarioError> {
    let kind = ctx.word(
        &t.discontinuity,
        "track.discontinuity",
        "type1",
        &["type1", "type2", "none"],
    )?;
    let stiffness = ctx.real(
        &t.stiffness_n_m2,
        "track.stiffness_n_m2",
        BASIC_FOUNDATION_STIFFNESS,
        Interval::POSITIVE,
    )?;
    let damping = ctx.real(
        &t.damping_ns_m2,
        "track.damping_ns_m2",
        BASIC_FOUNDATION_DAMPING,
        Interval::NON_NEGATIVE,
    )?;
    if kind == "none" {
        for (key, f) in [("track.step_at_m", &t.step_at_m), ("track.ratio", &t.ratio)] {
            if let Some(s) = f {
                return Err(ctx.conflict(
                    key,
                    &s.span(),
                    "needs `track.discontinuity = \"type1\"` or `\"type2\"`",
                ));
            }
        }
        return Ok(vec![FoundationSegment {
            start: 0.0,
            stiffness,
            damping,
        }]);
    }
    let step = ctx.real(
        &t.step_at_m,
        "track.step_at_m",
        length / 2.0,
        Interval::POSITIVE,
    )?;
    ctx.cross_check(
        &t.step_at_m,
        "track.step_at_m",
        step,
        span_of(&t.length_m).as_ref(),
        Interval::open(0.0, length),
    )?;
    let ratio = ctx.real(
        &t.ratio,
        "track.ratio",
        STIFFNESS_STEP_RATIO,
        Interval::closed(1.0, 1e6),
    )?;
    let soft = stiffness / ratio;
    let (k1, k2) = if kind == "type1" {
        (stiffness, soft)
    } else {
        (soft, stiffness)
    };
    Ok(vec![
        FoundationSegment {
            start: 0.0,
            stiffness: k1,
            damping,
        },
        FoundationSegment {
            start: step,
            stiffness: k2,
            damping,
        },
    ])
}

fn explicit_segments(
    ctx: &Ctx<'_>,
    list: &Spanned<Vec<FoundationEntry>>,
    length: f64,
) -> Result<Vec<FoundationSegment>, ScenarioError> {
    if list.get_ref().is_empty() {
        return Err(ctx.out_of_range("track.foundation", &list.span(), "at least one segment"));
    }
    let mut out: Vec<FoundationSegment> = Vec::new();
    for (i, e) in list.get_ref().iter().enumerate() {
        let key = |k: &str| format!("track.foundation[{}].{k}", i + 1);
        let start = if i == 0 {
            match &e.start_m {
                Some(s) if *s.get_ref() != 0.0 => {
                    return Err(ctx.out_of_range(
                        &key("start_m"),
                        &s.span(),
                        "0 (the first segment starts at the section entry)",
                    ))
                }
                _ => 0.0,
            }
        } else {
            let prev = out[i - 1].start;
            match &e.start_m {
                None => {
                    return Err(ctx.conflict(
                        &key("start_m"),
                        &list.span(),
                        "is missing: every segment after the first needs its start",
                    ))
                }
                Some(_) => ctx.real(
                    &e.start_m,
                    &key("start_m"),
                    0.0,
                    Interval::open(prev, length),
                )?,
            }
        };
        let stiffness = ctx.real(
            &e.stiffness_n_m2,
            &key("stiffness_n_m2"),
            BASIC_FOUNDATION_STIFFNESS,
            Interval::POSITIVE,
        )?;
        let damping = ctx.real(
            &e.damping_ns_m2,
            &key("damping_ns_m2"),
            BASIC_FOUNDATION_DAMPING,
            Interval::NON_NEGATIVE,
        )?;
        out.push(FoundationSegment {
            start,
            stiffness,
            damping,
        });
    }
    Ok(out)
}

fn train_section(
    ctx: &Ctx<'_>,
    t: &TrainSection,
    pantographs: Option<&Spanned<Vec<PantographEntry>>>,
) -> Result<TrainParams, ScenarioError> {
    let units = ctx.integer(&t.units, "train.units", DEFAULT_UNITS as i64, 1, MAX_UNITS)? as usize;
    let speed = match (&t.speed_m_s, &t.speed_kmh) {
        (Some(_), Some(k)) => {
            return Err(ctx.conflict(
                "train.speed_kmh",
                &k.span(),
                "cannot be given together with `train.speed_m_s`",
            ))
        }
        (_, Some(_)) => {
            ctx.real(
                &t.speed_kmh,
                "train.speed_kmh",
                0.0,
                Interval::open_closed(0.0, MAX_SPEED * 3.6),
            )? / 3.6
        }
        _ => ctx.real(
            &t.speed_m_s,
            "train.speed_m_s",
            DEFAULT_SPEED,
            Interval::open_closed(0.0, MAX_SPEED),
        )?,
    };
    let suspension = match ctx.word(
        &t.suspension,
        "train.suspension",
        "two_stage",
        &["two_stage", "primary_only"],
    )? {
        "two_stage" => {
            if let Some(f) = &t.primary_only_stiffness_factor {
                return Err(ctx.conflict(
                    "train.primary_only_stiffness_factor",
                    &f.span(),
                    "needs `train.suspension = \"primary_only\"`",
                ));
            }
            Suspension::TwoStage
        }
        _ => Suspension::PrimaryOnly {
            stiffness_factor: ctx.real(
                &t.primary_only_stiffness_factor,
                "train.primary_only_stiffness_factor",
                PRIMARY_ONLY_STIFFNESS_FACTOR,
                Interval::closed(1.0, 1e6),
            )?,
        },
    };
    let vehicle = vehicle_section(ctx, t.vehicle.as_ref())?;
    let pantographs = pantograph_list(ctx, pantographs, units, &vehicle)?;
    Ok(TrainParams {
        units,
        vehicle,
        suspension,
        speed,
        // The paper: the leading wheelset at the section entry at t = 0.
        leading_axle_start: 0.0,
        pantographs,
    })
}

fn vehicle_section(
    ctx: &Ctx<'_>,
    v: Option<&VehicleSection>,
) -> Result<VehicleParams, ScenarioError> {
    let d = VehicleParams::default();
    let Some(v) = v else { return Ok(d) };
    let p = Interval::POSITIVE;
    let nn = Interval::NON_NEGATIVE;
    let k = |s: &str| format!("train.vehicle.{s}");
    let car_length = ctx.real(
        &v.car_length_m,
        &k("car_length_m"),
        d.car_length,
        Interval::open_closed(0.0, 100.0),
    )?;
    let bogie_half_spacing = ctx.real(
        &v.bogie_half_spacing_m,
        &k("bogie_half_spacing_m"),
        d.bogie_half_spacing,
        p,
    )?;
    let half_wheelbase = ctx.real(
        &v.half_wheelbase_m,
        &k("half_wheelbase_m"),
        d.half_wheelbase,
        p,
    )?;
    let blame = span_of(&v.car_length_m).or(span_of(&v.bogie_half_spacing_m));
    // Both bogies inside the car...
    ctx.cross_check(
        &v.bogie_half_spacing_m,
        &k("bogie_half_spacing_m"),
        bogie_half_spacing,
        blame.as_ref(),
        Interval::open(0.0, car_length / 2.0),
    )?;
    // ...the two wheelsets of a bogie on either side of its centre and inside the car, so the
    // axles of one car stay in order.
    let max_hw = bogie_half_spacing.min(car_length / 2.0 - bogie_half_spacing);
    let blame = span_of(&v.bogie_half_spacing_m).or(span_of(&v.car_length_m));
    ctx.cross_check(
        &v.half_wheelbase_m,
        &k("half_wheelbase_m"),
        half_wheelbase,
        blame.as_ref(),
        Interval::open_closed(0.0, max_hw),
    )?;
    Ok(VehicleParams {
        body_mass: ctx.real(&v.body_mass_kg, &k("body_mass_kg"), d.body_mass, p)?,
        body_pitch_inertia: ctx.real(
            &v.body_pitch_inertia_kg_m2,
            &k("body_pitch_inertia_kg_m2"),
            d.body_pitch_inertia,
            p,
        )?,
        bogie_mass: ctx.real(&v.bogie_mass_kg, &k("bogie_mass_kg"), d.bogie_mass, p)?,
        bogie_pitch_inertia: ctx.real(
            &v.bogie_pitch_inertia_kg_m2,
            &k("bogie_pitch_inertia_kg_m2"),
            d.bogie_pitch_inertia,
            p,
        )?,
        wheelset_mass: ctx.real(
            &v.wheelset_mass_kg,
            &k("wheelset_mass_kg"),
            d.wheelset_mass,
            p,
        )?,
        primary_stiffness: ctx.real(
            &v.primary_stiffness_n_m,
            &k("primary_stiffness_n_m"),
            d.primary_stiffness,
            p,
        )?,
        primary_damping: ctx.real(
            &v.primary_damping_ns_m,
            &k("primary_damping_ns_m"),
            d.primary_damping,
            nn,
        )?,
        secondary_stiffness: ctx.real(
            &v.secondary_stiffness_n_m,
            &k("secondary_stiffness_n_m"),
            d.secondary_stiffness,
            p,
        )?,
        secondary_damping: ctx.real(
            &v.secondary_damping_ns_m,
            &k("secondary_damping_ns_m"),
            d.secondary_damping,
            nn,
        )?,
        springs_per_point: ctx.integer(
            &v.springs_per_point,
            &k("springs_per_point"),
            d.springs_per_point as i64,
            1,
            2,
        )? as u8,
        car_length,
        bogie_half_spacing,
        half_wheelbase,
    })
}

fn pantograph_list(
    ctx: &Ctx<'_>,
    list: Option<&Spanned<Vec<PantographEntry>>>,
    units: usize,
    vehicle: &VehicleParams,
) -> Result<Vec<PantographMount>, ScenarioError> {
    let default_mount = PantographMount {
        unit: 0,
        offset_from_body_centre: vehicle.bogie_half_spacing,
    };
    let Some(list) = list else {
        return Ok(vec![default_mount]);
    };
    let n = list.get_ref().len();
    if n == 0 || n > MAX_PANTOGRAPHS {
        return Err(ctx.out_of_range(
            "pantograph",
            &list.span(),
            format!("1 to {MAX_PANTOGRAPHS} [[pantograph]] entries (found {n})"),
        ));
    }
    let half = vehicle.car_length / 2.0;
    let mut out: Vec<PantographMount> = Vec::new();
    for (i, e) in list.get_ref().iter().enumerate() {
        let key = |k: &str| format!("pantograph[{}].{k}", i + 1);
        let unit = ctx.integer(&e.unit, &key("unit"), 1, 1, units as i64)? as usize - 1;
        let offset = ctx.real(
            &e.offset_from_body_centre_m,
            &key("offset_from_body_centre_m"),
            vehicle.bogie_half_spacing,
            Interval::closed(-half, half),
        )?;
        let mount = PantographMount {
            unit,
            offset_from_body_centre: offset,
        };
        if out.contains(&mount) {
            let span = span_of(&e.unit)
                .or(span_of(&e.offset_from_body_centre_m))
                .unwrap_or(list.span());
            return Err(ctx.conflict(
                &key("unit"),
                &span,
                "places a second pantograph on the same spot as another one",
            ));
        }
        out.push(mount);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interval_prints_in_interval_notation() {
        assert_eq!(Interval::open_closed(0.0, 0.01).to_string(), "(0, 0.01]");
        assert_eq!(Interval::closed(1.0, 2.0).to_string(), "[1, 2]");
        assert_eq!(Interval::open(0.0, 5.0).to_string(), "(0, 5)");
        assert_eq!(Interval::POSITIVE.to_string(), "> 0 (finite)");
        assert_eq!(Interval::NON_NEGATIVE.to_string(), "≥ 0 (finite)");
    }

    #[test]
    fn interval_refuses_non_finite_values() {
        assert!(!Interval::POSITIVE.contains(f64::INFINITY));
        assert!(!Interval::NON_NEGATIVE.contains(f64::NAN));
        assert!(Interval::NON_NEGATIVE.contains(0.0));
        assert!(!Interval::POSITIVE.contains(0.0));
    }

    #[test]
    fn table_header_span_finds_the_table_or_its_first_sub_table() {
        let text = "[run]\n[catenaryx]\n  [catenary.droppers]\nk = 1\n[catenary]\n";
        let span = table_header_span(text, "catenary");
        assert_eq!(&text[span], "  [catenary.droppers]");
        assert_eq!(table_header_span("[run]\n", "catenary"), 0..0);
    }

    #[test]
    fn line_of_counts_newlines_before_the_offset() {
        let ctx = Ctx {
            file: "f",
            text: "a\nb\nc",
        };
        assert_eq!(ctx.line_of(0), 1);
        assert_eq!(ctx.line_of(2), 2);
        assert_eq!(ctx.line_of(4), 3);
        assert_eq!(ctx.line_of(100), 3);
    }
}
