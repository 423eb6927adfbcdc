//! Fixed points of the wires whose motion is read at every step (the accelerations of
//! the catenary, docs/model.md §3.5).
//!
//! The vertical displacement of a wire at a fixed x is a linear functional of the Ritz
//! coordinates, `w(x) = ψ(x)ᵀ q = ψ(x)ᵀ Φ η`, so its acceleration is `ψ(x)ᵀ Φ η̈`, with η̈ the
//! modal accelerations of the Newmark update of the step. The modal row `Φᵀ ψ(x)` of each
//! point is computed once, when the points are chosen ([`WirePoints::new`], one matrix
//! product), like the steady arms' rows of the model; a step then costs one dot product of
//! length N per point (four points per pass over η̈, [`crate::solver::kernels::dot4`]).
//!
//! The FE model (docs/model.md §3.8) reads a point's value from the two nodes of its element.
//!
//! What the truncated series gives at a point: the residual-flexibility correction
//! (`CatenaryParams::residual_flexibility`) is a static correction at the moving contact and
//! at the droppers; a fixed point's motion is the Ritz series alone. Accelerations of a
//! truncated sine series converge more slowly than its displacements (each term's acceleration
//! is ω² times its displacement), so they are reported in frequency bands whose convergence is
//! shown (docs/accelerations.md; `tests/catenary_accelerations.rs`).

use super::model::{CatenaryModel, PointRows};
use super::params::CatenaryParams;

/// Which wire a point is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WireName {
    /// The contact wire.
    ContactWire,
    /// The messenger.
    Messenger,
}

impl WireName {
    /// The entity-path segment and summary name: `contact_wire`, `messenger`.
    pub fn name(self) -> &'static str {
        match self {
            Self::ContactWire => "contact_wire",
            Self::Messenger => "messenger",
        }
    }
}

/// Where along the span a point lies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointPlace {
    /// At a steady arm (an interior support: the contact wire's registration point; the
    /// messenger is held there, so only the contact wire has points at the steady arms).
    SteadyArm,
    /// At the middle of a span.
    MidSpan,
}

impl PointPlace {
    /// The entity-path prefix and summary name: `steady_arm`, `mid_span`.
    pub fn name(self) -> &'static str {
        match self {
            Self::SteadyArm => "steady_arm",
            Self::MidSpan => "mid_span",
        }
    }
}

/// One fixed point of a wire.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WirePoint {
    /// The wire.
    pub wire: WireName,
    /// Steady arm or mid-span.
    pub place: PointPlace,
    /// Position along the section (catenary coordinates) [m].
    pub x: f64,
    /// On a line of tension sections, the section whose wire it is (0-based; an overlap has
    /// a point of each of its two sections at the same x): the point moves only while its
    /// section is stepped (docs/model.md §3.10). `None` for the one section.
    pub section: Option<usize>,
}

/// The points of the evaluation window `from..=to` (catenary coordinates) [m] of the catenary
/// `params`: the contact wire at every steady arm (interior support) and every mid-span in
/// it, in order along the section, then the messenger at the same mid-spans (at a steady arm
/// the messenger is held by its support: its Ritz series is zero there by construction,
/// `ritz.rs`).
pub fn window_points(params: &CatenaryParams, from: f64, to: f64) -> Vec<WirePoint> {
    if !params.line.is_empty() {
        return params
            .line
            .iter()
            .enumerate()
            .flat_map(|(s, g)| section_points(s, &g.supports, from, to))
            .collect();
    }
    let mids: Vec<f64> = (0..params.spans)
        .map(|s| (s as f64 + 0.5) * params.span_length)
        .collect();
    ordered_points(None, &params.support_positions(), &mids, from, to)
}

/// The most points of [`window_points`] a run holds statistics streams for at one time: all
/// of them for one section; on a line, those of the sections it steps at once when its
/// pantographs span `spread` metres ([`super::section::most_stepped_at_once`]: a line point's
/// stream lives while its section is stepped).
pub fn most_moving_points(params: &CatenaryParams, from: f64, to: f64, spread: f64) -> usize {
    if params.line.is_empty() {
        return window_points(params, from, to).len();
    }
    let each: Vec<usize> = params
        .line
        .iter()
        .enumerate()
        .map(|(s, g)| section_points(s, &g.supports, from, to).len())
        .collect();
    super::section::most_stepped_at_once(&params.line, spread, &each)
}

/// The points of section `section` of a line whose supports are `supports` (catenary
/// coordinates) in the window `from..=to`: its interior supports (each has a steady arm) and
/// the middles of its spans, which may differ ([`ordered_points`]).
fn section_points(section: usize, supports: &[f64], from: f64, to: f64) -> Vec<WirePoint> {
    let n = supports.len();
    let mids: Vec<f64> = supports.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
    let arms = &supports[1..n.saturating_sub(1).max(1)];
    ordered_points(Some(section), arms, &mids, from, to)
}

/// The points of one section in the window `from..=to` as [`window_points`] orders them: the
/// contact wire at the steady arms `arms` and at the mid-spans `mids`, in order along the
/// section, then the messenger at the same mid-spans.
fn ordered_points(
    section: Option<usize>,
    arms: &[f64],
    mids: &[f64],
    from: f64,
    to: f64,
) -> Vec<WirePoint> {
    let inside = |x: &f64| *x >= from - 1e-9 && *x <= to + 1e-9;
    let point = |wire, place, x| WirePoint {
        wire,
        place,
        x,
        section,
    };
    let mids: Vec<f64> = mids.iter().copied().filter(inside).collect();
    let mut points: Vec<WirePoint> = arms
        .iter()
        .copied()
        .filter(inside)
        .map(|x| point(WireName::ContactWire, PointPlace::SteadyArm, x))
        .chain(
            mids.iter()
                .map(|&x| point(WireName::ContactWire, PointPlace::MidSpan, x)),
        )
        .collect();
    points.sort_by(|a, b| a.x.total_cmp(&b.x));
    points.extend(
        mids.iter()
            .map(|&x| point(WireName::Messenger, PointPlace::MidSpan, x)),
    );
    points
}

/// Fixed points of the wires with their rows (modal for the Ritz model, nodal for the FE one),
/// to read the wires' motion there at every step at the cost of one dot product (Ritz) or two
/// reads (FE) per point.
#[derive(Debug, Clone, PartialEq)]
pub struct WirePoints {
    points: Vec<WirePoint>,
    rows: PointRows,
}

impl WirePoints {
    /// The rows of `points` on `model` ([`CatenaryModel::point_rows`]).
    pub fn new(model: &CatenaryModel, points: Vec<WirePoint>) -> Self {
        let at: Vec<(WireName, f64)> = points.iter().map(|p| (p.wire, p.x)).collect();
        let sections: Vec<usize> = points.iter().filter_map(|p| p.section).collect();
        let rows = if sections.len() == points.len() && !points.is_empty() {
            model.section_point_rows(&sections, &at)
        } else {
            model.point_rows(&at, false)
        };
        Self { points, rows }
    }

    /// The points, in the order of [`Self::evaluate`].
    pub fn points(&self) -> &[WirePoint] {
        &self.points
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether there is no point.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The value at every point of the functional whose coordinates are `coords` (η, η̇, η̈ of
    /// the Ritz model for the displacements, velocities, accelerations; q, q̇, q̈ of the FE
    /// model), into `out` (cleared first), in the order of [`Self::points`].
    pub fn evaluate(&self, coords: &[f64], out: &mut Vec<f64>) {
        out.clear();
        self.rows.evaluate(coords, out);
    }
}
