//! The names of the recording contract (docs/recording.md): application id,
//! timelines and entity paths. Users and their scripts depend on these strings; change them only
//! together with docs/recording.md.
//!
//! Helpers take **0-based** indices (as in [`crate::simulation::Frame`]) and produce the
//! **1-based** names of the contract (`pantograph_1`, `unit_1_axle_1`, …).

/// Application id of every ctsim recording (and of its blueprint).
pub const APPLICATION_ID: &str = "ctsim";

/// Timeline of simulated time (duration, seconds).
pub const SIM_TIME: &str = "sim_time";
/// Timeline of the step number (sequence).
pub const STEP: &str = "step";
/// Timeline of the leading pantograph's position along the section (sequence, millimetres).
pub const POSITION: &str = "position";

/// Root of the 3D scene (x along the track, z up, metres).
pub const WORLD: &str = "world";
/// The rail (both rails as one beam), deflection exaggerated.
pub const RAIL: &str = "world/track/rail";
/// The foundation segments, coloured by stiffness (static).
pub const FOUNDATION: &str = "world/track/foundation";
/// A marker and a label at each stiffness step of the foundation (static; an addition to the
/// contract's list, absent on a uniform foundation).
pub const FOUNDATION_STEPS: &str = "world/track/foundation_steps";
/// Rigid ground before and after the section (static; not part of the contract's list, an
/// addition so that units approaching from x < 0 do not float in the void).
pub const RIGID_GROUND: &str = "world/track/rigid_ground";
/// Root of the train.
pub const TRAIN: &str = "world/train";
/// The scenario TOML text (static).
pub const SCENARIO: &str = "scenario";
/// The markdown results table, logged when the run ends (static).
pub const SUMMARY: &str = "summary";

/// Root of all time series.
pub const PLOTS: &str = "plots";
/// Root of the pantograph-base time series.
pub const PLOTS_PANTOGRAPH_BASE: &str = "plots/pantograph_base";
/// Root of the time series of the pantographs' masses (their chains' displacements,
/// `plots/pantograph_masses/pantograph_<p>/mass_<i>`).
pub const PLOTS_PANTOGRAPH_MASSES: &str = "plots/pantograph_masses";
/// Root of the wheel–rail time series.
pub const PLOTS_WHEEL_RAIL: &str = "plots/wheel_rail";
/// Root of the contact-force time series of subsystem (A) (`plots/contact_force/pantograph_<p>`).
pub const PLOTS_CONTACT_FORCE: &str = "plots/contact_force";
/// Root of the steady-arm uplift time series of subsystem (A) (`plots/uplift/steady_arm_<x>m`).
pub const PLOTS_UPLIFT: &str = "plots/uplift";

/// Root of the acceleration time series of subsystem (A)
/// (`plots/acceleration/{contact_wire,messenger}/…`, `plots/acceleration/pantograph_<p>/…`).
pub const PLOTS_ACCELERATION: &str = "plots/acceleration";

/// Root of the catenary of subsystem (A) in the 3D scene.
pub const CATENARY: &str = "world/catenary";
/// The messenger wire (at snapshots; dynamic part exaggerated).
pub const MESSENGER: &str = "world/catenary/messenger";
/// The contact wire (at snapshots; dynamic part exaggerated).
pub const CONTACT_WIRE: &str = "world/catenary/contact_wire";
/// The droppers, one strip each, slack ones marked (at snapshots).
pub const DROPPERS: &str = "world/catenary/droppers";
/// The masts with their cantilevers and steady arms (static).
pub const SUPPORTS: &str = "world/catenary/supports";
/// Static: the evaluation window's ends, a post on the far side of the track at each, labelled.
pub const EVALUATION_WINDOW: &str = "world/catenary/evaluation_window";
/// The contact-loss events of every pantograph (`TextLog`, level WARN when a loss starts,
/// INFO when contact is regained).
pub const EVENTS_CONTACT_LOSS: &str = "events/contact_loss";
/// The wheel–rail loss-of-contact events of the wheelsets of the units that carry pantographs,
/// with Hertz contact (`TextLog`, WARN when a loss starts, INFO when contact is regained).
pub const EVENTS_WHEEL_RAIL_LOSS: &str = "events/wheel_rail_contact_loss";

/// Property (under `/__properties`) holding the key inputs.
pub const PROPERTY_INPUTS: &str = "inputs";
/// Property (under `/__properties`) holding the key results, sent when the run ends.
pub const PROPERTY_RESULTS: &str = "results";
/// Property (under `/__properties`) holding the build identity of the ctsim that made the
/// recording ([`crate::build_info`]): `version` and `build`.
pub const PROPERTY_CTSIM: &str = "ctsim";

/// Property (under `/__properties`) of a study's comparison recording (`study.rrd`): what the
/// study was (its kind, cases, the sampling of the traces); a recording with it is a study's.
pub const PROPERTY_STUDY: &str = "study";

/// One of the three pantograph-base quantities.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BaseQuantity {
    /// Displacement W, plotted in mm.
    Displacement,
    /// Velocity W', plotted in m/s.
    Velocity,
    /// Acceleration W'', plotted in m/s².
    Acceleration,
}

impl BaseQuantity {
    /// All three, in plotting order.
    pub const ALL: [Self; 3] = [Self::Displacement, Self::Velocity, Self::Acceleration];

    /// The last entity-path segment.
    pub fn name(self) -> &'static str {
        match self {
            Self::Displacement => "displacement",
            Self::Velocity => "velocity",
            Self::Acceleration => "acceleration",
        }
    }

    /// The plotted unit.
    pub fn unit(self) -> &'static str {
        match self {
            Self::Displacement => "mm",
            Self::Velocity => "m/s",
            Self::Acceleration => "m/s²",
        }
    }
}

/// One of the two wheel–rail quantities.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WheelRailQuantity {
    /// Total wheel–rail contact force, compression positive, plotted in kN.
    ContactForce,
    /// Rail deflection under the axle, positive downwards, plotted in mm.
    RailDeflection,
}

impl WheelRailQuantity {
    /// Both, in plotting order.
    pub const ALL: [Self; 2] = [Self::ContactForce, Self::RailDeflection];

    /// The last entity-path segment.
    pub fn name(self) -> &'static str {
        match self {
            Self::ContactForce => "contact_force",
            Self::RailDeflection => "rail_deflection",
        }
    }

    /// The plotted unit.
    pub fn unit(self) -> &'static str {
        match self {
            Self::ContactForce => "kN",
            Self::RailDeflection => "mm",
        }
    }
}

/// `plots/pantograph_base/pantograph_<p+1>/<quantity>`.
pub fn pantograph_base(pantograph: usize, quantity: BaseQuantity) -> String {
    format!(
        "{PLOTS_PANTOGRAPH_BASE}/pantograph_{}/{}",
        pantograph + 1,
        quantity.name()
    )
}

/// `plots/pantograph_masses/pantograph_<p+1>/mass_<i+1>` [mm]: the displacement of mass i of
/// the pantograph's chain (1 = the head) from its static equilibrium, upward.
pub fn pantograph_mass(pantograph: usize, mass: usize) -> String {
    format!(
        "{PLOTS_PANTOGRAPH_MASSES}/pantograph_{}/mass_{}",
        pantograph + 1,
        mass + 1
    )
}

/// `plots/wheel_rail/unit_<u+1>_axle_<a+1>/<quantity>`.
pub fn wheel_rail(unit: usize, axle: usize, quantity: WheelRailQuantity) -> String {
    format!(
        "{PLOTS_WHEEL_RAIL}/unit_{}_axle_{}/{}",
        unit + 1,
        axle + 1,
        quantity.name()
    )
}

/// `world/train/unit_<u+1>`.
pub fn unit(unit: usize) -> String {
    format!("{TRAIN}/unit_{}", unit + 1)
}

/// `world/train/unit_<u+1>/body`.
pub fn body(unit_index: usize) -> String {
    format!("{}/body", unit(unit_index))
}

/// `world/train/unit_<u+1>/bogie_<b+1>` (b = 0 leading).
pub fn bogie(unit_index: usize, bogie: usize) -> String {
    format!("{}/bogie_{}", unit(unit_index), bogie + 1)
}

/// `world/train/unit_<u+1>/wheelset_<w+1>` (w = 0 leading).
pub fn wheelset(unit_index: usize, wheelset: usize) -> String {
    format!("{}/wheelset_{}", unit(unit_index), wheelset + 1)
}

/// `world/pantograph_<p+1>/frame`.
pub fn pantograph_frame(pantograph: usize) -> String {
    format!("{WORLD}/pantograph_{}/frame", pantograph + 1)
}

/// `world/pantograph_<p+1>/head`.
pub fn pantograph_head(pantograph: usize) -> String {
    format!("{WORLD}/pantograph_{}/head", pantograph + 1)
}

/// `plots/contact_force/pantograph_<p+1>` [N].
pub fn contact_force(pantograph: usize) -> String {
    format!("{PLOTS_CONTACT_FORCE}/pantograph_{}", pantograph + 1)
}

/// `plots/contact_force/pantograph_<p+1>/loss`: a point (0 N) where each contact loss starts
/// and ends, drawn over the contact-force trace.
pub fn contact_loss_marks(pantograph: usize) -> String {
    format!("{}/loss", contact_force(pantograph))
}

/// `plots/uplift/steady_arm_<x>m` [mm], x the steady arm's position along the track [m]
/// rounded to whole metres.
pub fn steady_arm_uplift(x: f64) -> String {
    format!("{PLOTS_UPLIFT}/steady_arm_{}m", x.round() as i64)
}

/// `world/catenary/section_<s+1>`: the root of a line's tension section `s` in the 3D scene.
pub fn section(section: usize) -> String {
    format!("{CATENARY}/section_{}", section + 1)
}

/// One of the three drawn parts of a span of a line's section.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpanPart {
    /// The contact wire.
    ContactWire,
    /// The messenger.
    Messenger,
    /// The droppers.
    Droppers,
}

impl SpanPart {
    /// All three, in drawing order.
    pub const ALL: [Self; 3] = [Self::ContactWire, Self::Messenger, Self::Droppers];

    /// The last entity-path segment.
    pub fn name(self) -> &'static str {
        match self {
            Self::ContactWire => "contact_wire",
            Self::Messenger => "messenger",
            Self::Droppers => "droppers",
        }
    }
}

/// `world/catenary/section_<s+1>/span_<j+1>/<part>`: span j (from the section's support j to
/// j + 1) of a line's section s, drawn when it moves.
pub fn section_span(section_index: usize, span: usize, part: SpanPart) -> String {
    format!(
        "{}/span_{}/{}",
        section(section_index),
        span + 1,
        part.name()
    )
}

/// `plots/uplift/section_<s+1>/steady_arm_<x>m` [mm]: a line's steady arm of section s at x
/// (whole metres along the track; an overlap has one arm per contact wire at a support).
pub fn section_steady_arm_uplift(section: usize, x: f64) -> String {
    format!(
        "{PLOTS_UPLIFT}/section_{}/steady_arm_{}m",
        section + 1,
        x.round() as i64
    )
}

/// `plots/contact_force/pantograph_<p+1>/overlap_<k+1>/section_<s+1>` [N]: in the overlap k of
/// a line (between its sections k and k + 1), the force of pantograph p on section s's contact
/// wire, at the steps when the head is under both wires.
pub fn overlap_force(pantograph: usize, overlap: usize, section: usize) -> String {
    format!(
        "{}/overlap_{}/section_{}",
        contact_force(pantograph),
        overlap + 1,
        section + 1
    )
}

/// `plots/acceleration/<wire>/<place>_<x>m` [m/s²]: the acceleration of a wire at a fixed
/// point, `<wire>` `contact_wire` or `messenger`, `<place>` `steady_arm` or `mid_span`, x the
/// point's position along the track [m] rounded to whole metres. On a line of tension
/// sections, `plots/acceleration/section_<s>/<wire>/<place>_<x>m` (an overlap has a point of
/// each section at one x).
pub fn wire_acceleration(point: &crate::catenary::WirePoint) -> String {
    let section = point
        .section
        .map_or_else(String::new, |s| format!("section_{}/", s + 1));
    format!(
        "{PLOTS_ACCELERATION}/{section}{}/{}_{}m",
        point.wire.name(),
        point.place.name(),
        point.x.round() as i64
    )
}

/// One of the two masses of a pantograph.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PantographMass {
    /// The head (collector).
    Head,
    /// The frame.
    Frame,
}

impl PantographMass {
    /// Both, in plotting order.
    pub const ALL: [Self; 2] = [Self::Head, Self::Frame];

    /// The last entity-path segment.
    pub fn name(self) -> &'static str {
        match self {
            Self::Head => "head",
            Self::Frame => "frame",
        }
    }
}

/// `plots/acceleration/pantograph_<p+1>/<head|frame>` [m/s²].
pub fn pantograph_acceleration(pantograph: usize, mass: PantographMass) -> String {
    format!(
        "{PLOTS_ACCELERATION}/pantograph_{}/{}",
        pantograph + 1,
        mass.name()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_one_based() {
        assert_eq!(
            pantograph_base(0, BaseQuantity::Acceleration),
            "plots/pantograph_base/pantograph_1/acceleration"
        );
        assert_eq!(
            wheel_rail(0, 3, WheelRailQuantity::RailDeflection),
            "plots/wheel_rail/unit_1_axle_4/rail_deflection"
        );
        assert_eq!(wheelset(7, 3), "world/train/unit_8/wheelset_4");
        assert_eq!(bogie(0, 1), "world/train/unit_1/bogie_2");
        assert_eq!(pantograph_frame(1), "world/pantograph_2/frame");
        assert_eq!(pantograph_head(0), "world/pantograph_1/head");
        assert_eq!(contact_force(0), "plots/contact_force/pantograph_1");
        assert_eq!(
            contact_loss_marks(1),
            "plots/contact_force/pantograph_2/loss"
        );
        assert_eq!(
            steady_arm_uplift(180.0000001),
            "plots/uplift/steady_arm_180m"
        );
        use crate::catenary::{PointPlace, WireName, WirePoint};
        let point = |wire, place, x| {
            wire_acceleration(&WirePoint {
                wire,
                place,
                x,
                section: None,
            })
        };
        assert_eq!(
            point(WireName::ContactWire, PointPlace::SteadyArm, 179.9999),
            "plots/acceleration/contact_wire/steady_arm_180m"
        );
        assert_eq!(
            point(WireName::Messenger, PointPlace::MidSpan, 150.0),
            "plots/acceleration/messenger/mid_span_150m"
        );
        assert_eq!(
            pantograph_acceleration(0, PantographMass::Frame),
            "plots/acceleration/pantograph_1/frame"
        );
        assert_eq!(
            section_span(1, 0, SpanPart::Droppers),
            "world/catenary/section_2/span_1/droppers"
        );
        assert_eq!(
            section_steady_arm_uplift(0, 1260.2),
            "plots/uplift/section_1/steady_arm_1260m"
        );
        assert_eq!(
            overlap_force(1, 0, 1),
            "plots/contact_force/pantograph_2/overlap_1/section_2"
        );
    }
}
