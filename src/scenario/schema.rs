//! The TOML schema of a scenario: what the file may contain, exactly as written.
//!
//! Every table refuses unknown keys and every key is optional; a missing key takes the default
//! documented in the README and in [`crate::train_track::params`]. Values are wrapped in
//! [`Spanned`] so that validation (the private `scenario::validate` module) can name the line of a bad value.
//! Nothing here is checked yet: the types only say what shape the text has.
//!
//! Room is left for the catenary: a `[catenary]` table will become one more optional field of
//! [`ScenarioFile`]; until then the key is refused like any other unknown one.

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
