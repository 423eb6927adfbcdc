//! Fixed points of the wires whose motion is read at every step (issue 11: the accelerations
//! of the catenary).
//!
//! The vertical displacement of a wire at a fixed x is a linear functional of the Ritz
//! coordinates, `w(x) = ψ(x)ᵀ q = ψ(x)ᵀ Φ η`, so its acceleration is `ψ(x)ᵀ Φ η̈`, with η̈ the
//! modal accelerations of the Newmark update of the step. The modal row `Φᵀ ψ(x)` of each
//! point is computed once, when the points are chosen ([`WirePoints::new`], one matrix
//! product), like the steady arms' rows of the model; a step then costs one dot product of
//! length N per point (four points per pass over η̈, [`crate::solver::kernels::dot4`]).
//!
//! What the truncated series gives at a point: the residual-flexibility correction
//! (`CatenaryParams::residual_flexibility`) is a static correction at the moving contact and
//! at the droppers; a fixed point's motion is the Ritz series alone. Accelerations of a
//! truncated sine series converge more slowly than its displacements (each term's acceleration
//! is ω² times its displacement), so they are reported in frequency bands whose convergence is
//! shown (README, "Catenary accelerations"; `tests/catenary_accelerations.rs`).

use nalgebra::DMatrix;

use super::model::CatenaryModel;
use super::params::CatenaryParams;
use crate::solver::kernels::{dot, dot4};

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
}

/// The points of the evaluation window `from..=to` (catenary coordinates) [m] of the catenary
/// `params`: the contact wire at every steady arm (interior support) and every mid-span in
/// it, in order along the section, then the messenger at the same mid-spans (at a steady arm
/// the messenger is held by its support: its Ritz series is zero there by construction,
/// `ritz.rs`).
pub fn window_points(params: &CatenaryParams, from: f64, to: f64) -> Vec<WirePoint> {
    let inside = |x: f64| x >= from - 1e-9 && x <= to + 1e-9;
    let point = |wire, place, x| WirePoint { wire, place, x };
    let mids: Vec<f64> = (0..params.spans)
        .map(|s| (s as f64 + 0.5) * params.span_length)
        .filter(|&x| inside(x))
        .collect();
    let mut points: Vec<WirePoint> = params
        .support_positions()
        .into_iter()
        .filter(|&x| inside(x))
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

/// Fixed points of the wires with their modal rows, to read the wires' motion there at every
/// step at the cost of one dot product per point.
#[derive(Debug, Clone, PartialEq)]
pub struct WirePoints {
    n: usize,
    points: Vec<WirePoint>,
    /// Point i's modal row `Φᵀψ(x_i)`, contiguous (row-major, points × N).
    rows: Vec<f64>,
}

impl WirePoints {
    /// The modal rows of `points` on `model`, by one matrix product.
    pub fn new(model: &CatenaryModel, points: Vec<WirePoint>) -> Self {
        let n = model.dofs();
        let basis = model.basis();
        let mut shapes = DMatrix::zeros(n, points.len());
        for (i, p) in points.iter().enumerate() {
            let v = match p.wire {
                WireName::ContactWire => basis.contact_vector(p.x),
                WireName::Messenger => basis.messenger_vector(p.x),
            };
            shapes.set_column(i, &v);
        }
        let rows = if points.is_empty() {
            Vec::new()
        } else {
            model.modal_rows(&shapes)
        };
        Self { n, points, rows }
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

    /// The value at every point of the functional whose modal coordinates are `modal` (η for
    /// the displacements, η̇ for the velocities, η̈ for the accelerations), into `out`
    /// (cleared first), in the order of [`Self::points`].
    pub fn evaluate(&self, modal: &[f64], out: &mut Vec<f64>) {
        out.clear();
        let n = self.n;
        let row = |i: usize| &self.rows[i * n..(i + 1) * n];
        let m = self.points.len();
        let mut i = 0;
        while i + 4 <= m {
            out.extend(dot4([row(i), row(i + 1), row(i + 2), row(i + 3)], modal));
            i += 4;
        }
        for j in i..m {
            out.push(dot(row(j), modal));
        }
    }
}
