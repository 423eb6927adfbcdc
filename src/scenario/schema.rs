//! The TOML schema of a scenario: what the file may contain, exactly as written.
//!
//! Every table refuses unknown keys and every key is optional; a missing key takes the default
//! documented in the README and in [`crate::train_track::params`]. Values are wrapped in
//! [`Spanned`] so that validation (the private `scenario::validate` module) can name the line of a bad value.
//! Nothing here is checked yet: the types only say what shape the text has.
//!
//! Subsystem (A) is the `[catenary]` table (with `[catenary.messenger]`, `[catenary.contact_wire]`,
//! `[catenary.droppers]`, `[catenary.steady_arm]` and `[catenary.pantograph]`); defaults in
//! [`crate::catenary::params`]. `run.subsystems` switches either subsystem off.

use serde::Deserialize;
use toml::Spanned;

/// A spanned optional value.
pub type Field<T> = Option<Spanned<T>>;

/// The whole file.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Scenario name; also the recording name and the default `.rrd` file stem.
    pub name: Field<String>,
    /// One-line description shown by `ctsim list`.
    pub description: Field<String>,
    /// Time stepping and the end of the run.
    pub run: Option<RunSection>,
    /// The track section.
    pub track: Option<TrackSection>,
    /// The train.
    pub train: Option<TrainSection>,
    /// Pantograph bases (`[[pantograph]]`, at most two).
    pub pantograph: Option<Spanned<Vec<PantographEntry>>>,
    /// Subsystem (A): the catenary section and the pantograph model.
    /// (Not spanned: toml cannot span a table defined only through its sub-tables.)
    pub catenary: Option<CatenarySection>,
}

/// `[run]`
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSection {
    /// Time step \[s\].
    pub dt_s: Field<f64>,
    /// `"pantograph_leaves_section"` or `"duration"`.
    pub end: Field<String>,
    /// Simulated duration \[s\] (implies `end = "duration"`).
    pub duration_s: Field<f64>,
    /// Spatial snapshots per simulated second \[Hz\].
    pub display_rate_hz: Field<f64>,
    /// `"coupled"`, `"catenary_only"` (immovable pantograph base) or `"train_track_only"`;
    /// default `"coupled"` with a `[catenary]` table, `"train_track_only"` without.
    pub subsystems: Field<String>,
}

/// `[track]`
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackSection {
    /// Section length \[m\].
    pub length_m: Field<f64>,
    /// Target element length \[m\].
    pub element_length_m: Field<f64>,
    /// Shorthand foundation: `"type1"`, `"type2"` or `"none"`.
    pub discontinuity: Field<String>,
    /// Position of the stiffness step of the shorthand \[m\].
    pub step_at_m: Field<f64>,
    /// Stiffness ratio stiff/soft across the step of the shorthand.
    pub ratio: Field<f64>,
    /// Stiff (basic) foundation stiffness of the shorthand \[N/m²\].
    pub stiffness_n_m2: Field<f64>,
    /// Foundation damping of the shorthand, both sides \[N·s/m²\].
    pub damping_ns_m2: Field<f64>,
    /// Explicit foundation segments (`[[track.foundation]]`), instead of the shorthand.
    pub foundation: Option<Spanned<Vec<FoundationEntry>>>,
    /// The rail beam.
    pub rail: Option<RailSection>,
}

/// `[[track.foundation]]`
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FoundationEntry {
    /// Start of the segment \[m\].
    pub start_m: Field<f64>,
    /// Foundation stiffness \[N/m²\].
    pub stiffness_n_m2: Field<f64>,
    /// Foundation damping \[N·s/m²\].
    pub damping_ns_m2: Field<f64>,
}

/// `[track.rail]`
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RailSection {
    /// Bending stiffness EI of both rails \[N·m²\].
    pub bending_stiffness_n_m2: Field<f64>,
    /// Mass per length of both rails \[kg/m\].
    pub mass_kg_m: Field<f64>,
    /// Kelvin–Voigt retardation time \[s\].
    pub retardation_time_s: Field<f64>,
}

/// `[train]`
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainSection {
    /// Number of units.
    pub units: Field<i64>,
    /// Speed \[m/s\] (exclusive with `speed_kmh`).
    pub speed_m_s: Field<f64>,
    /// Speed \[km/h\] (exclusive with `speed_m_s`).
    pub speed_kmh: Field<f64>,
    /// `"two_stage"` or `"primary_only"`.
    pub suspension: Field<String>,
    /// Factor on the secondary spring of the primary-only vehicle.
    pub primary_only_stiffness_factor: Field<f64>,
    /// The unit.
    pub vehicle: Option<VehicleSection>,
}

/// `[train.vehicle]`
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSection {
    /// \[kg\]
    pub body_mass_kg: Field<f64>,
    /// \[kg·m²\]
    pub body_pitch_inertia_kg_m2: Field<f64>,
    /// \[kg\]
    pub bogie_mass_kg: Field<f64>,
    /// \[kg·m²\]
    pub bogie_pitch_inertia_kg_m2: Field<f64>,
    /// \[kg\]
    pub wheelset_mass_kg: Field<f64>,
    /// \[N/m\]
    pub primary_stiffness_n_m: Field<f64>,
    /// \[N·s/m\]
    pub primary_damping_ns_m: Field<f64>,
    /// \[N/m\]
    pub secondary_stiffness_n_m: Field<f64>,
    /// \[N·s/m\]
    pub secondary_damping_ns_m: Field<f64>,
    /// 1 or 2.
    pub springs_per_point: Field<i64>,
    /// \[m\]
    pub car_length_m: Field<f64>,
    /// \[m\]
    pub bogie_half_spacing_m: Field<f64>,
    /// \[m\]
    pub half_wheelbase_m: Field<f64>,
}

/// `[[pantograph]]`
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PantographEntry {
    /// Unit carrying it, 1-based (1 = leading unit).
    pub unit: Field<i64>,
    /// Base position from the body centre, positive forwards \[m\].
    pub offset_from_body_centre_m: Field<f64>,
}

/// `[catenary]`
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CatenarySection {
    /// `"paper"` (5 spans, the default) or `"en50318"` (10 spans): the default of `spans`.
    pub preset: Field<String>,
    /// Number of spans.
    pub spans: Field<i64>,
    /// Span length \[m\].
    pub span_length_m: Field<f64>,
    /// Start of the section along the track \[m\].
    pub start_m: Field<f64>,
    /// System height at the supports \[m\].
    pub system_height_m: Field<f64>,
    /// Contact wire pre-sag at mid-span \[m\].
    pub presag_m: Field<f64>,
    /// Ritz sine terms per span (contact wire).
    pub terms_per_span: Field<i64>,
    /// Ritz sine terms per span of the messenger (default: `terms_per_span`).
    pub messenger_terms_per_span: Field<i64>,
    /// Residual-flexibility correction of the truncated sine series.
    pub residual_flexibility: Field<bool>,
    /// `"window"` or `"all"`: which droppers are re-judged in every step.
    pub dropper_check: Field<String>,
    /// Window behind each pantograph \[m\] (`dropper_check = "window"`).
    pub dropper_check_behind_m: Field<f64>,
    /// Window ahead of each pantograph \[m\] (`dropper_check = "window"`).
    pub dropper_check_ahead_m: Field<f64>,
    /// Round-robin period of the droppers outside the window \[steps\].
    pub dropper_check_sweep_every: Field<i64>,
    /// Start of the evaluation window, catenary coordinates \[m\].
    pub evaluation_from_m: Field<f64>,
    /// End of the evaluation window, catenary coordinates \[m\].
    pub evaluation_to_m: Field<f64>,
    /// `[catenary.messenger]`
    pub messenger: Option<MessengerSection>,
    /// `[catenary.contact_wire]`
    pub contact_wire: Option<WireSection>,
    /// `[catenary.droppers]`
    pub droppers: Option<DroppersSection>,
    /// `[catenary.steady_arm]`
    pub steady_arm: Option<SteadyArmSection>,
    /// `[catenary.pantograph]`
    pub pantograph: Option<CatenaryPantographSection>,
}

/// `[catenary.messenger]`
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MessengerSection {
    /// \[kg/m\]
    pub mass_kg_m: Field<f64>,
    /// \[N\]
    pub tension_n: Field<f64>,
    /// Modal damping ratio \[-\].
    pub damping_ratio: Field<f64>,
    /// EA \[N\]
    pub axial_stiffness_n: Field<f64>,
}

/// `[catenary.contact_wire]`
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WireSection {
    /// \[kg/m\]
    pub mass_kg_m: Field<f64>,
    /// \[N\]
    pub tension_n: Field<f64>,
    /// Modal damping ratio \[-\].
    pub damping_ratio: Field<f64>,
}

/// `[catenary.droppers]`
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DroppersSection {
    /// Tensile stiffness \[N/m\].
    pub stiffness_n_m: Field<f64>,
    /// Residual compressive stiffness factor κ \[-\].
    pub compressive_factor: Field<f64>,
    /// Positions from the left support of each span \[m\].
    pub positions_m: Option<Spanned<Vec<Spanned<f64>>>>,
}

/// `[catenary.steady_arm]`
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SteadyArmSection {
    /// Lumped mass \[kg\].
    pub mass_kg: Field<f64>,
    /// Vertical stiffness \[N/m\].
    pub stiffness_n_m: Field<f64>,
}

/// `[catenary.pantograph]`
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CatenaryPantographSection {
    /// \[kg\]
    pub head_mass_kg: Field<f64>,
    /// \[kg\]
    pub frame_mass_kg: Field<f64>,
    /// Head–frame spring \[N/m\].
    pub upper_stiffness_n_m: Field<f64>,
    /// Head–frame damper \[N·s/m\].
    pub upper_damping_ns_m: Field<f64>,
    /// Frame–base spring \[N/m\].
    pub lower_stiffness_n_m: Field<f64>,
    /// Frame–base damper \[N·s/m\].
    pub lower_damping_ns_m: Field<f64>,
    /// Static uplift force \[N\].
    pub static_force_n: Field<f64>,
    /// Contact spring \[N/m\].
    pub contact_stiffness_n_m: Field<f64>,
    /// Unilateral contact (the spring lets go when it would pull).
    pub unilateral: Field<bool>,
}
