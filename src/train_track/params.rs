//! Parameters of subsystem (B), the train–track system, with sourced defaults.
//!
//! All values are SI. Sources: Bryja & Hylański 2019 (doi 10.2478/sgem-2019-0035, "the paper"),
//! its Table 1 for the vehicle, §3.1 for the track; the Shinkansen geometry is the standard one
//! (the paper's geometry table is lost in our copy, see `docs/model.md` §2).

use super::hertz::HertzContact;
use super::irregularity::RailProfile;
use crate::constants::GRAVITY;

/// The Euler–Bernoulli beam that stands for both rails together (the paper, §3.1).
#[derive(Debug, Clone, PartialEq)]
pub struct RailBeam {
    /// Bending stiffness EI of both rails [N·m²]; the paper: 1.2831e7.
    pub bending_stiffness: f64,
    /// Mass per unit length of both rails [kg/m]; the paper: 121 (two UIC60 rails).
    pub mass_per_length: f64,
    /// Kelvin–Voigt retardation time τ of the rail material [s]; damping matrix τ·K_bending.
    /// The paper: 2.1e-5.
    pub retardation_time: f64,
}

impl Default for RailBeam {
    fn default() -> Self {
        Self {
            bending_stiffness: 1.2831e7,
            mass_per_length: 121.0,
            retardation_time: 2.1e-5,
        }
    }
}

/// Basic Winkler foundation stiffness k_f of the paper [N/m²] (a track of very good quality,
/// after Esveld).
pub const BASIC_FOUNDATION_STIFFNESS: f64 = 1.1e8;
/// Foundation damping c_f of the paper [N·s/m²].
pub const BASIC_FOUNDATION_DAMPING: f64 = 2.8667e5;
/// The paper's stiffness ratio across the discontinuity.
pub const STIFFNESS_STEP_RATIO: f64 = 50.0;

/// One segment of the viscoelastic Winkler foundation, from `start` to the next segment's start
/// (or the end of the section).
#[derive(Debug, Clone, PartialEq)]
pub struct FoundationSegment {
    /// Start of the segment along the track [m], measured from the section entry x = 0.
    pub start: f64,
    /// Foundation stiffness per metre of track k_f [N/m²].
    pub stiffness: f64,
    /// Foundation damping per metre of track c_f [N·s/m²].
    pub damping: f64,
}

/// How the beam ends are supported.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BeamEnds {
    /// w = w' = 0 at both ends (the paper's GFEM model).
    Clamped,
    /// w = 0 at both ends, rotation free (the classical moving-load reference cases).
    SimplySupported,
}

/// The track section: a beam of length `length`, clamped at both ends, on piecewise constant
/// foundation segments, discretised by Hermite elements of (at most) `element_length`.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackParams {
    /// Section length L0 [m]; the paper: 300.
    pub length: f64,
    /// Target element length [m]; the section is divided into `ceil(length / element_length)`
    /// equal elements. 0.25 m keeps the moving-load deflection within 0.05 % (docs/model.md §2).
    pub element_length: f64,
    /// The rail beam.
    pub rail: RailBeam,
    /// Foundation segments, sorted by `start`, the first starting at 0.
    pub segments: Vec<FoundationSegment>,
    /// End supports; the paper: clamped.
    pub ends: BeamEnds,
    /// The vertical rail profile under the wheels (irregularities); the paper: none.
    pub profile: RailProfile,
}

/// The paper's two kinds of stiffness discontinuity at mid-section.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DiscontinuityType {
    /// Type 1: a sudden 50-fold decrease, k_f → k_f/50.
    Type1,
    /// Type 2: the reverse, k_f/50 → k_f.
    Type2,
}

impl TrackParams {
    /// The paper's track: 300 m, the step at 150 m, elements of 0.25 m.
    pub fn paper(kind: DiscontinuityType) -> Self {
        let (k1, k2) = match kind {
            DiscontinuityType::Type1 => (
                BASIC_FOUNDATION_STIFFNESS,
                BASIC_FOUNDATION_STIFFNESS / STIFFNESS_STEP_RATIO,
            ),
            DiscontinuityType::Type2 => (
                BASIC_FOUNDATION_STIFFNESS / STIFFNESS_STEP_RATIO,
                BASIC_FOUNDATION_STIFFNESS,
            ),
        };
        Self {
            length: 300.0,
            element_length: 0.25,
            rail: RailBeam::default(),
            segments: vec![
                FoundationSegment {
                    start: 0.0,
                    stiffness: k1,
                    damping: BASIC_FOUNDATION_DAMPING,
                },
                FoundationSegment {
                    start: 150.0,
                    stiffness: k2,
                    damping: BASIC_FOUNDATION_DAMPING,
                },
            ],
            ends: BeamEnds::Clamped,
            profile: RailProfile::default(),
        }
    }
}

/// Mass, inertia and suspension of one 10-DOF unit (the paper's Table 1, after Bryja et al.),
/// and its geometry (standard Shinkansen figures).
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleParams {
    /// Car-body mass [kg]; Table 1: 3.60e4.
    pub body_mass: f64,
    /// Car-body pitch moment of inertia [kg·m²]; Table 1: 1.894e6.
    pub body_pitch_inertia: f64,
    /// Bogie-frame mass [kg]; Table 1: 4.95e3.
    pub bogie_mass: f64,
    /// Bogie pitch moment of inertia [kg·m²]; Table 1: 6.150e3.
    pub bogie_pitch_inertia: f64,
    /// Wheelset mass [kg]; Table 1: 2.40e3.
    pub wheelset_mass: f64,
    /// Primary ("single") spring stiffness, bogie–wheelset [N/m]; Table 1: 2.540e6.
    pub primary_stiffness: f64,
    /// Primary ("single") damper, bogie–wheelset [N·s/m]; Table 1: 1.963e4.
    pub primary_damping: f64,
    /// Secondary ("single") spring stiffness, body–bogie [N/m]; Table 1: 8.870e5.
    pub secondary_stiffness: f64,
    /// Secondary ("single") damper, body–bogie [N·s/m]; Table 1: 4.335e4.
    pub secondary_damping: f64,
    /// How many of the "single" springs/dampers act in parallel at each suspension point:
    /// 1 (default reading: one per wheelset and one per bogie) or 2 (one per side).
    pub springs_per_point: u8,
    /// Car length over the ends [m]; Shinkansen: 25.0.
    pub car_length: f64,
    /// Distance from the body centre to each bogie centre [m]; Shinkansen: 8.75.
    pub bogie_half_spacing: f64,
    /// Distance from the bogie centre to each wheelset [m]; half the 2.5 m wheelbase: 1.25.
    pub half_wheelbase: f64,
}

impl Default for VehicleParams {
    fn default() -> Self {
        Self {
            body_mass: 3.60e4,
            body_pitch_inertia: 1.894e6,
            bogie_mass: 4.95e3,
            bogie_pitch_inertia: 6.150e3,
            wheelset_mass: 2.40e3,
            primary_stiffness: 2.540e6,
            primary_damping: 1.963e4,
            secondary_stiffness: 8.870e5,
            secondary_damping: 4.335e4,
            springs_per_point: 1,
            car_length: 25.0,
            bogie_half_spacing: 8.75,
            half_wheelbase: 1.25,
        }
    }
}

impl VehicleParams {
    /// Static load of one wheelset on the rail, `(M_body/4 + M_bogie/2 + M_wheelset)·g` [N]
    /// (136.1 kN for Table 1).
    pub fn static_wheel_load(&self) -> f64 {
        (self.body_mass / 4.0 + self.bogie_mass / 2.0 + self.wheelset_mass) * GRAVITY
    }
}

/// Which suspension the vehicles have.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Suspension {
    /// The real two-stage suspension of Table 1.
    TwoStage,
    /// The paper's hypothetical vehicle with the primary suspension alone: the secondary spring
    /// multiplied by `stiffness_factor` (the paper: "very high"; default 1000) and no secondary
    /// damper.
    PrimaryOnly {
        /// Factor on the secondary spring stiffness.
        stiffness_factor: f64,
    },
}

/// Default stiffening factor of the secondary spring for the primary-only vehicle.
pub const PRIMARY_ONLY_STIFFNESS_FACTOR: f64 = 1000.0;

/// A pantograph base on a car roof.
#[derive(Debug, Clone, PartialEq)]
pub struct PantographMount {
    /// Index of the unit that carries it, 0 = the leading unit.
    pub unit: usize,
    /// Position of the base along the car body, from the body centre, positive towards the
    /// front (direction of travel) [m]. Default: over the leading bogie, `+bogie_half_spacing`.
    pub offset_from_body_centre: f64,
}

/// The trainset.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainParams {
    /// Number of identical units; the paper: 8.
    pub units: usize,
    /// The unit.
    pub vehicle: VehicleParams,
    /// Suspension variant.
    pub suspension: Suspension,
    /// Constant speed [m/s].
    pub speed: f64,
    /// Position of the leading axle at t = 0 [m]; the paper: 0 (the section entry), the rest of
    /// the train on rigid ground behind it. Negative values start the train further back.
    pub leading_axle_start: f64,
    /// Pantographs (at most two).
    pub pantographs: Vec<PantographMount>,
    /// The wheel–rail contact model; the paper: full contact.
    pub wheel_rail: WheelRailContact,
}

/// How the wheelsets meet the rail.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum WheelRailContact {
    /// The paper: the wheelsets follow the rail (and its profile), never leaving it.
    #[default]
    FullContact,
    /// Hertz springs, the wheelsets free DOFs, contact may be lost ([`super::hertz`]).
    Hertz(HertzContact),
}

/// Everything subsystem (B) needs.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainTrackParams {
    /// The track.
    pub track: TrackParams,
    /// The train.
    pub train: TrainParams,
    /// Time step [s].
    pub dt: f64,
}

impl TrainParams {
    /// The paper's trainset: 8 Table-1 units at `speed`, one pantograph over the leading bogie
    /// of the first unit, the leading wheelset at the section entry at t = 0.
    pub fn paper(speed: f64, suspension: Suspension) -> Self {
        let vehicle = VehicleParams::default();
        let offset = vehicle.bogie_half_spacing;
        Self {
            units: 8,
            vehicle,
            suspension,
            speed,
            leading_axle_start: 0.0,
            pantographs: vec![PantographMount {
                unit: 0,
                offset_from_body_centre: offset,
            }],
            wheel_rail: WheelRailContact::FullContact,
        }
    }
}

impl TrainTrackParams {
    /// One of the paper's step-1 cases at the typical time step 1e-4 s.
    pub fn paper(kind: DiscontinuityType, speed: f64, suspension: Suspension) -> Self {
        Self {
            track: TrackParams::paper(kind),
            train: TrainParams::paper(speed, suspension),
            dt: 1e-4,
        }
    }
}
