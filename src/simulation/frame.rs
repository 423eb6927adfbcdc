//! The plain data the simulation emits once per time step, and the static description of the
//! scene. Nothing here knows about Rerun: the recorder turns these into archetypes.
//!
//! Sign conventions of everything in a [`Frame`]: x along the track in the direction of travel
//! from the section entry; vertical displacements of bodies and of the pantograph base are
//! **positive upwards** (the 3D scene's z); rail deflection is **positive downwards** (as a
//! deflection under load); pitch angles are rotations about the +y axis (to the left of the
//! direction of travel, right-handed), so positive pitch lowers the front.

use crate::train_track::params::FoundationSegment;

/// Vertical motion of one pantograph base (the kinematic excitation of subsystem (A)).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BaseMotion {
    /// Displacement W, positive upwards [m], measured from static equilibrium.
    pub displacement: f64,
    /// Velocity W' [m/s].
    pub velocity: f64,
    /// Acceleration W'' [m/s²].
    pub acceleration: f64,
}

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
    pub wheelset_bounce: [f64; 4],
}

/// A spatial snapshot, emitted at the display rate only.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// Rail deflection at every beam node of [`Scene::rail_x`], positive downwards [m].
    pub rail_deflection: Vec<f64>,
    /// Every unit's pose, leading unit first.
    pub units: Vec<UnitPose>,
}

/// What one time step produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Step number, 0 = the initial state.
    pub step: u64,
    /// Simulated time [s].
    pub time: f64,
    /// Position of the leading pantograph base along the section [m].
    pub position: f64,
    /// Base motion of each pantograph, in the order of the scenario.
    pub pantographs: Vec<BaseMotion>,
    /// Wheel–rail contacts of the units that carry pantographs.
    pub wheel_rail: Vec<WheelRail>,
    /// The spatial snapshot, on display-rate steps.
    pub snapshot: Option<Snapshot>,
}

/// Geometry of one pantograph for the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenePantograph {
    /// Unit index.
    pub unit: usize,
    /// Offset of the base from the body centre, positive forwards [m].
    pub offset_from_body_centre: f64,
}

/// The static description of what is simulated, for the recorder and the reports.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Scenario name.
    pub name: String,
    /// Time step [s].
    pub dt: f64,
    /// Train speed [m/s].
    pub speed: f64,
    /// Track section length [m].
    pub track_length: f64,
    /// Beam node positions [m].
    pub rail_x: Vec<f64>,
    /// Foundation segments.
    pub segments: Vec<FoundationSegment>,
    /// Number of units.
    pub units: usize,
    /// Car length [m].
    pub car_length: f64,
    /// Body centre to bogie centre [m].
    pub bogie_half_spacing: f64,
    /// Bogie centre to wheelset [m].
    pub half_wheelbase: f64,
    /// Pantographs.
    pub pantographs: Vec<ScenePantograph>,
    /// Steps between two snapshots.
    pub snapshot_every: u64,
}
