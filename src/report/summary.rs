//! The results of a run in the shape of the summary JSON (design.md, "Summary JSON"): the keys
//! other tools read. Units are in the key names.

use serde::Serialize;

/// Peak values of one pantograph base's motion.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct BaseSummary {
    /// max |W| [mm].
    pub max_abs_displacement_mm: f64,
    /// max |W'| [m/s].
    pub max_abs_velocity_m_s: f64,
    /// max |W''| [m/s²].
    pub max_abs_acceleration_m_s2: f64,
}

/// Results for one pantograph.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PantographSummary {
    /// Pantograph id (1-based, in scenario order).
    pub id: usize,
    /// Unit carrying it (1-based, 1 = leading unit).
    pub unit: usize,
    /// Base motion peaks.
    pub base: BaseSummary,
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The end condition of the scenario was reached.
    Completed,
    /// The user interrupted the run (Ctrl-C).
    Interrupted,
    /// The state became non-finite.
    NumericalError,
}

/// The summary of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Why the run ended.
    pub stop_reason: StopReason,
    /// Simulated time [s].
    pub simulated_time_s: f64,
    /// Number of time steps taken.
    pub steps: u64,
    /// Time step [s].
    pub dt_s: f64,
    /// Wall-clock time of the simulation [s].
    pub wall_time_s: f64,
    /// Simulated time divided by wall time.
    pub real_time_factor: f64,
    /// Per-pantograph results.
    pub pantographs: Vec<PantographSummary>,
}
