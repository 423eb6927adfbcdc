//! What subsystem (B) emits: plain data for the frames of a run.
//!
//! Sign conventions: x along the track in the direction of travel from the section entry;
//! vertical displacements of the bodies **positive upwards**; rail deflection **positive
//! downwards** (as a deflection under load); pitch angles are rotations about the +y axis (to
//! the left of the direction of travel, right-handed), so positive pitch lowers the front.

use super::vehicle::WHEELSETS;

/// One wheelset–rail contact of a unit that carries a pantograph.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelRail {
    /// Unit index, 0 = leading unit.
    pub unit: usize,
    /// Axle index within the unit, 0 = leading axle.
    pub axle: usize,
    /// Position of the axle along the track [m] (negative: not yet on the section).
    pub x: f64,
    /// Total wheel–rail contact force, static load included, compression positive [N].
    pub contact_force: f64,
    /// Rail deflection under the axle, positive downwards [m] (0 on rigid ground).
    pub rail_deflection: f64,
}

/// Pose of one unit's rigid bodies (dynamic displacements from static equilibrium).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UnitPose {
    /// Position of the car-body centre along the track [m].
    pub x: f64,
    /// Car-body bounce, positive upwards [m].
    pub body_bounce: f64,
    /// Car-body pitch [rad].
    pub body_pitch: f64,
    /// Bogie bounce (leading, trailing), positive upwards [m].
    pub bogie_bounce: [f64; 2],
    /// Bogie pitch (leading, trailing) [rad].
    pub bogie_pitch: [f64; 2],
    /// Wheelset bounce (leading first), positive upwards [m].
    pub wheelset_bounce: [f64; WHEELSETS],
}

/// The spatial state of subsystem (B) for a snapshot.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackSnapshot {
    /// Rail deflection at every beam node, positive downwards [m].
    pub rail_deflection: Vec<f64>,
    /// Every unit's pose, leading unit first.
    pub units: Vec<UnitPose>,
}
