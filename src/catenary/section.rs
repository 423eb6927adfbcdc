//! The geometry of one tension section of a line, resolved: every support, dropper, height and
//! steady arm spelled out, positions along the line's x (docs/model.md §3.10).
//!
//! A line is a chain of tension sections (about 1.2–1.5 km each) joined by overlaps; each section
//! is mechanically its own system (its wires are anchored at its ends), so a line is a list of
//! [`SectionGeometry`] and the sections meet only through the pantographs that touch two contact
//! wires in an overlap. The one-section catenary of the `[catenary]` keys is the section
//! [`SectionGeometry::from_params`] gives (spans of one length and one dropper layout, level
//! supports, one steady arm).

use super::params::{CatenaryParams, SteadyArm, Wire};

/// How a section's wire is held at its ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SectionEnds {
    /// Both ends fixed: a length change of the messenger changes its tension (its EA acts, the
    /// term of docs/model.md §3.1). The model of the one-section catenary (the default).
    #[default]
    Fixed,
    /// Tensioned by balance weights (at one end or both): the tension stays constant, the
    /// messenger's EA adds no stiffness.
    BalanceWeight,
}

/// A stitch wire at an interior support: a short tensioned wire hung from the messenger at
/// `±length/2` about the support, carrying the droppers that lie within it (docs/model.md §3.10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StitchWire {
    /// Its length along x [m] (from one attachment on the messenger to the other).
    pub length: f64,
    /// Its tension [N].
    pub tension: f64,
    /// Its mass per length [kg/m].
    pub mass_per_length: f64,
}

/// One tension section, resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct SectionGeometry {
    /// Its name in messages and outputs (`"section N"`, 1-based, unless the scenario names it).
    pub name: String,
    /// The supports along x [m], ascending, at least two: the first and the last are the
    /// section's ends (the anchors of both wires), the others carry a steady arm each.
    pub supports: Vec<f64>,
    /// The droppers of each span (`supports.len() − 1` lists): their distances from the span's
    /// left support [m], ascending, strictly inside the span.
    pub droppers: Vec<Vec<f64>>,
    /// The contact wire's height at each support above the line's nominal registration height
    /// [m] (0 where the wire is at its working height; the rise of an overlap's out-running
    /// wire and the height changes near structures).
    pub contact_height: Vec<f64>,
    /// The system height at each support: the messenger above the contact wire [m].
    pub system_height: Vec<f64>,
    /// The contact wire's pre-sag at mid-span, each span [m]: its design heights at the droppers
    /// lie `presag·4ξ(1 − ξ)` below the chord between the supports' heights.
    pub presag: Vec<f64>,
    /// The steady arm at each interior support (`supports.len() − 2`).
    pub arms: Vec<SteadyArm>,
    /// The messenger.
    pub messenger: Wire,
    /// The messenger's axial stiffness EA [N].
    pub messenger_axial_stiffness: f64,
    /// The contact wire.
    pub contact_wire: Wire,
    /// The droppers' tensile stiffness [N/m].
    pub dropper_stiffness: f64,
    /// The droppers' residual compressive stiffness factor κ.
    pub dropper_compressive_factor: f64,
    /// The stitch wire at every interior support, if the catenary is stitched.
    pub stitch: Option<StitchWire>,
    /// How the messenger is held at the ends.
    pub ends: SectionEnds,
}

impl SectionGeometry {
    /// The one-section catenary of `params`: `spans` spans of `span_length` from x = 0, the
    /// same droppers in each, level supports at the registration height, fixed ends.
    pub fn from_params(params: &CatenaryParams) -> Self {
        let n = params.spans;
        let l = params.span_length;
        Self {
            name: "section 1".to_string(),
            supports: (0..=n).map(|s| s as f64 * l).collect(),
            droppers: vec![params.droppers.positions.clone(); n],
            contact_height: vec![0.0; n + 1],
            system_height: vec![params.system_height; n + 1],
            presag: vec![params.presag; n],
            arms: vec![params.steady_arm; n.saturating_sub(1)],
            messenger: params.messenger,
            messenger_axial_stiffness: params.messenger_axial_stiffness,
            contact_wire: params.contact_wire,
            dropper_stiffness: params.droppers.stiffness,
            dropper_compressive_factor: params.droppers.compressive_factor,
            stitch: None,
            ends: SectionEnds::Fixed,
        }
    }

    /// Number of spans.
    pub fn spans(&self) -> usize {
        self.supports.len() - 1
    }

    /// Span `j`'s length [m].
    pub fn span_length(&self, j: usize) -> f64 {
        self.supports[j + 1] - self.supports[j]
    }

    /// Where the section starts (its first anchor) [m].
    pub fn start(&self) -> f64 {
        self.supports[0]
    }

    /// Where the section ends (its last anchor) [m].
    pub fn end(&self) -> f64 {
        self.supports[self.supports.len() - 1]
    }

    /// Its length [m].
    pub fn length(&self) -> f64 {
        self.end() - self.start()
    }

    /// Number of droppers.
    pub fn dropper_count(&self) -> usize {
        self.droppers.iter().map(Vec::len).sum()
    }

    /// Whether every span has one length and one dropper layout (the section of the
    /// `[catenary]` keys): its spans then carry equal loads.
    pub fn uniform(&self) -> bool {
        let l = self.span_length(0);
        (0..self.spans()).all(|j| self.span_length(j) == l && self.droppers[j] == self.droppers[0])
    }
}

/// The most of `weight` (one value per section of `line`) carried by the sections a run steps
/// at one time, when its pantographs' contact points span `spread` metres (the leading one's
/// position minus the last one's). A section is stepped while the leading head is past its
/// start and the last has not passed its end (docs/model.md §3.10): with the leading head at
/// x, the sections with `start < x < end + spread`. The set grows only where x passes a
/// section's start, so the most is found just past one.
pub fn most_stepped_at_once(line: &[SectionGeometry], spread: f64, weight: &[usize]) -> usize {
    line.iter()
        .map(|g| g.start())
        .map(|x| {
            line.iter()
                .zip(weight)
                .filter(|(g, _)| g.start() <= x && x < g.end() + spread)
                .map(|(_, &w)| w)
                .sum()
        })
        .max()
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_section_of_the_catenary_keys_has_its_spans_and_droppers() {
        let p = CatenaryParams::default();
        let s = SectionGeometry::from_params(&p);
        assert_eq!(s.spans(), p.spans);
        assert_eq!(s.length(), p.length());
        assert_eq!(s.dropper_count(), p.dropper_positions().len());
        assert_eq!(s.arms.len(), p.spans - 1);
        assert!(s.uniform());
    }

    /// Three sections of 24 spans of 60 m overlapping over 3 spans (as `line_s25`): with the
    /// pantographs 200 m apart two sections are stepped at most (the first is left at 1640 m,
    /// before the leading head reaches the third at 2520 m); spread over 1300 m all three are.
    #[test]
    fn the_sections_stepped_at_once_are_those_between_the_heads() {
        let p = CatenaryParams {
            spans: 24,
            ..CatenaryParams::default()
        };
        let line: Vec<SectionGeometry> = [0.0, 1260.0, 2520.0]
            .iter()
            .map(|&start| {
                let mut s = SectionGeometry::from_params(&p);
                for x in &mut s.supports {
                    *x += start;
                }
                s
            })
            .collect();
        assert_eq!(most_stepped_at_once(&line, 200.0, &[1, 1, 1]), 2);
        assert_eq!(most_stepped_at_once(&line, 200.0, &[1, 10, 100]), 110);
        assert_eq!(most_stepped_at_once(&line, 1300.0, &[1, 1, 1]), 3);
        assert_eq!(most_stepped_at_once(&line, 0.0, &[5, 7, 9]), 16);
    }
}
