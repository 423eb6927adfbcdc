//! The plain data the simulation emits once per time step, and the static description of the
//! scene. Nothing here knows about Rerun: the recorder turns these into archetypes.
//!
//! Sign conventions of everything in a [`Frame`]: x along the track in the direction of travel
//! from the section entry; vertical displacements of bodies and of the pantograph base are
//! **positive upwards** (the 3D scene's z); rail deflection is **positive downwards** (as a
//! deflection under load); pitch angles are rotations about the +y axis (to the left of the
//! direction of travel, right-handed), so positive pitch lowers the front.

pub use crate::catenary::{PantographState, WirePoint};
pub use crate::coupling::BaseMotion;
use crate::train_track::params::FoundationSegment;
pub use crate::train_track::{TrackSnapshot, UnitPose, WheelRail};

/// A spatial snapshot, emitted at the display rate only.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// Rail deflection at every beam node of [`Scene::rail_x`], positive downwards [m].
    pub rail_deflection: Vec<f64>,
    /// Every unit's pose, leading unit first.
    pub units: Vec<UnitPose>,
    /// The catenary, when subsystem (A) runs.
    pub catenary: Option<CatenaryAt>,
}

/// The catenary at a snapshot: its wire shapes, or the modal state they are evaluated from.
///
/// The simulation emits the modal state ([`CatenaryAt::Modal`], a copy of the N modal
/// coordinates) and the recorder evaluates the shapes on its own thread ([`CatenaryAt::shape`]):
/// the sampling, one dot product of length N per sample point and dropper end, is then off the
/// simulation thread (on a catenary of 2 400 coordinates it was a fifth of that thread's work).
#[derive(Debug, Clone, PartialEq)]
pub enum CatenaryAt {
    /// The shapes, already evaluated (synthetic frames).
    Shape(CatenarySnapshot),
    /// The modal state, evaluated on demand.
    Modal(ModalSnapshot),
}

impl CatenaryAt {
    /// The wire shapes (evaluated here for [`CatenaryAt::Modal`]).
    pub fn shape(&self) -> std::borrow::Cow<'_, CatenarySnapshot> {
        match self {
            Self::Shape(s) => std::borrow::Cow::Borrowed(s),
            Self::Modal(m) => std::borrow::Cow::Owned(m.shapes.evaluate(&m.eta, &m.slack)),
        }
    }
}

/// The modal state of the catenary at a snapshot, with what turns it into wire shapes.
#[derive(Debug, Clone)]
pub struct ModalSnapshot {
    /// The modal coordinates.
    pub eta: Vec<f64>,
    /// Whether each dropper is slack.
    pub slack: Vec<bool>,
    /// The sample rows and the static profiles of the run's catenary.
    pub shapes: std::sync::Arc<super::WireShapes>,
}

/// Two modal snapshots are equal when their states are, bit for bit, and they give the same
/// wire shapes (not evaluated when both share one sampling).
impl PartialEq for ModalSnapshot {
    fn eq(&self, other: &Self) -> bool {
        let same_bits = |a: &[f64], b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
        };
        same_bits(&self.eta, &other.eta)
            && self.slack == other.slack
            && (std::sync::Arc::ptr_eq(&self.shapes, &other.shapes)
                || self.shapes.evaluate(&self.eta, &self.slack)
                    == other.shapes.evaluate(&other.eta, &other.slack))
    }
}

/// The catenary's shape at a snapshot. Heights are measured from the contact wire's
/// registration level at the supports (z up; the recorder places that level in the drawing):
/// static route plus dynamic displacement, not exaggerated.
#[derive(Debug, Clone, PartialEq)]
pub struct CatenarySnapshot {
    /// Contact wire height at every point of [`SceneCatenary::sample_x`] [m].
    pub contact_wire: Vec<f64>,
    /// Messenger height at every point of [`SceneCatenary::sample_x`] [m].
    pub messenger: Vec<f64>,
    /// Contact-wire uplift (dynamic, upward) at every point of [`SceneCatenary::sample_x`] [m].
    pub contact_wire_uplift: Vec<f64>,
    /// Every dropper: `(x along the track, z top, z bottom)` [m], heights as above.
    pub droppers: Vec<(f64, f64, f64)>,
    /// Whether each dropper is slack.
    pub slack: Vec<bool>,
    /// A line of tension sections ([`SceneCatenary::sections`]): the shapes of the sections
    /// that moved since the previous snapshot (every section at step 0), each on its own
    /// sample points; the fields above are then empty. Empty for one section.
    pub sections: Vec<SectionShape>,
}

/// One tension section's wires at a snapshot, on the sample points of its
/// [`SceneSection::sample_x`]; heights as in [`CatenarySnapshot`].
#[derive(Debug, Clone, PartialEq)]
pub struct SectionShape {
    /// The section (0-based, the line's order).
    pub section: usize,
    /// Contact wire height at every sample point [m].
    pub contact_wire: Vec<f64>,
    /// Messenger height at every sample point [m].
    pub messenger: Vec<f64>,
    /// Contact-wire uplift (dynamic, upward) at every sample point [m].
    pub contact_wire_uplift: Vec<f64>,
    /// The section's droppers: `(x along the track, z top, z bottom)` [m].
    pub droppers: Vec<(f64, f64, f64)>,
    /// Whether each of its droppers is slack.
    pub slack: Vec<bool>,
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
    /// Wheel–rail contacts of the units that carry pantographs (empty when (B) is off).
    pub wheel_rail: Vec<WheelRail>,
    /// Each pantograph's contact with the wire (empty when (A) is off); positions in catenary
    /// coordinates (add [`SceneCatenary::start`] for the track).
    pub contact: Vec<PantographState>,
    /// Contact-wire uplift at each steady arm of [`SceneCatenary::uplift_x`], upward [m].
    pub uplift: Vec<f64>,
    /// Vertical acceleration of the wires at each point of
    /// [`SceneCatenary::acceleration_points`], upward [m/s²] (empty when (A) is off).
    pub wire_acceleration: Vec<f64>,
    /// Vertical acceleration of each pantograph's head and frame, upward [m/s²] (empty when
    /// (A) is off).
    pub pantograph_acceleration: Vec<[f64; 2]>,
    /// On a line of tension sections, whether each section was stepped in this step (a head
    /// had reached it and not every head had left it, docs/model.md §3.10): the others are at
    /// rest or left behind. Empty for one section.
    pub sections_stepped: Vec<bool>,
    /// The spatial snapshot, on display-rate steps.
    pub snapshot: Option<Snapshot>,
}

/// The static description of the catenary for the recorder.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneCatenary {
    /// Position of the catenary section's start along the track [m].
    pub start: f64,
    /// Section length [m].
    pub length: f64,
    /// Supports (masts, steady arms) along the track [m].
    pub supports: Vec<f64>,
    /// The steady arms whose uplift is recorded every step (those of the evaluation window),
    /// along the track [m].
    pub uplift_x: Vec<f64>,
    /// The fixed points of the wires whose accelerations every frame carries
    /// ([`Frame::wire_acceleration`]): the contact wire at the steady arms and mid-spans of the
    /// evaluation window, then the messenger at the same mid-spans; x along the track [m].
    pub acceleration_points: Vec<WirePoint>,
    /// Where the wire shapes are sampled, along the track [m].
    pub sample_x: Vec<f64>,
    /// Static messenger height above the contact wire's registration level at each support
    /// (the system height) [m].
    pub messenger_support_height: f64,
    /// Static messenger height above the contact wire's registration level at every point of
    /// `sample_x` [m] (the recorder exaggerates the dynamic part, the snapshot height minus
    /// this one).
    pub messenger_static: Vec<f64>,
    /// The evaluation window of the statistics, from and to along the track [m]: the default
    /// plots open on the range of the signal there (the boundary transients outside it).
    pub evaluation: (f64, f64),
    /// A line of two or more tension sections: each section's drawing (its snapshots come in
    /// [`CatenarySnapshot::sections`]; `sample_x`, `messenger_static` above are then empty).
    /// Empty for one section.
    pub sections: Vec<SceneSection>,
    /// On a line, the section of each steady arm of [`Self::uplift_x`] (an overlap has two
    /// arms at one support, one per contact wire); empty for one section.
    pub uplift_sections: Vec<usize>,
}

/// One tension section of a line, as drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneSection {
    /// Its supports along the track [m], its anchors first and last.
    pub supports: Vec<f64>,
    /// Where its wires are sampled along the track [m]: every span from support to support
    /// at about [`crate::simulation::SimulationParams::wire_sample_spacing`], the supports
    /// included.
    pub sample_x: Vec<f64>,
    /// The index in `sample_x` of each support.
    pub support_samples: Vec<usize>,
    /// The contact wire's static height at every sample point [m] (its design heights, the
    /// rise of an overlap's out-running wire to its anchor included).
    pub contact_static: Vec<f64>,
    /// The messenger's static height at every sample point [m].
    pub messenger_static: Vec<f64>,
    /// Its droppers' positions along the track [m].
    pub dropper_x: Vec<f64>,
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
    /// Elevation of the rail profile at every node of `rail_x`, positive upwards [m]; empty
    /// for a perfect rail (no `[track.irregularity]`).
    pub rail_profile: Vec<f64>,
    /// Whether the wheel–rail contact is Hertz's (loss of contact possible), not full contact.
    pub wheel_rail_hertz: bool,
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
    /// Whether subsystem (B) is simulated (false: immovable pantograph bases, the reference case).
    pub track_dynamics: bool,
    /// The catenary, when subsystem (A) runs.
    pub catenary: Option<SceneCatenary>,
    /// When the run ends (the recording states it, so that `ctsim run FILE.rrd` runs as long,
    /// a `--duration-s` of the original run included).
    pub end: super::EndCondition,
}
