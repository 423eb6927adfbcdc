//! The lockstep loop and the plain data it emits.

pub mod frame;

pub use frame::{BaseMotion, Frame, Scene, ScenePantograph, Snapshot, UnitPose, WheelRail};

use crate::train_track::params::TrainTrackParams;

/// When a run ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EndCondition {
    /// After this much simulated time [s].
    Duration(f64),
    /// When the leading pantograph base passes the end of the section.
    PantographLeavesSection,
}

/// Everything a run needs, valid by construction (built from a validated scenario).
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationParams {
    /// Scenario name (also the recording name).
    pub name: String,
    /// Subsystem (B).
    pub train_track: TrainTrackParams,
    /// When the run ends.
    pub end: EndCondition,
    /// Spatial snapshots per simulated second (the display rate); scalars go out every step.
    pub display_rate: f64,
}
