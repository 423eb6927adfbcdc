//! The track: a Galerkin-FEM Euler–Bernoulli beam with cubic Hermite elements on a viscoelastic
//! Winkler foundation, clamped at both ends (w = w' = 0).
//!
//! Element matrices (Przemieniecki, *Theory of Matrix Structural Analysis*, §11; Bathe §4.2):
//! for an element of length `l`, with local DOFs `(w₁, θ₁, w₂, θ₂)`, `θ = ∂w/∂x` and the cubic
//! Hermite shape functions `N(ξ)`, `ξ = (x − x₁)/l`,
//! - bending stiffness `K_b = EI/l³ · [12, 6l, −12, 6l; 6l, 4l², −6l, 2l²; …]`,
//! - consistent mass `M = m·l/420 · [156, 22l, 54, −13l; …]`,
//! - foundation stiffness `K_f = ∫ k_f(x)·N·Nᵀ dx` and damping `C_f = ∫ c_f(x)·N·Nᵀ dx`, integrated
//!   exactly (4-point Gauss–Legendre on each part of the element within one segment, exact for
//!   the degree-6 integrand), so a stiffness step may fall inside an element,
//! - Kelvin–Voigt rail damping `C_b = τ·K_b`.
//!
//! Global DOFs are node-interleaved `(w₀, θ₀, w₁, θ₁, …)`, leaving out the DOFs fixed by the end
//! supports (both at a clamped end, the deflection at a simply supported one), so every matrix is
//! symmetric banded with half-bandwidth 3.

use super::params::{BeamEnds, TrackParams};
use crate::solver::SymBandMatrix;

/// Half-bandwidth of the node-interleaved Hermite beam matrices.
pub const BEAM_HALF_BANDWIDTH: usize = 3;

/// Cubic Hermite shape functions of an element of length `l` and their x-derivatives at `ξ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HermiteShape {
    /// `N(ξ)`.
    pub n: [f64; 4],
    /// `∂N/∂x`.
    pub dx: [f64; 4],
    /// `∂²N/∂x²`.
    pub dxx: [f64; 4],
}

/// The cubic Hermite beam element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HermiteBeamElement {
    /// Element length [m].
    pub length: f64,
}

impl HermiteBeamElement {
    /// Shape functions and derivatives at the local coordinate `ξ ∈ [0, 1]`.
    pub fn shape(&self, xi: f64) -> HermiteShape {
        let l = self.length;
        let (x2, x3) = (xi * xi, xi * xi * xi);
        HermiteShape {
            n: [
                1.0 - 3.0 * x2 + 2.0 * x3,
                l * (xi - 2.0 * x2 + x3),
                3.0 * x2 - 2.0 * x3,
                l * (-x2 + x3),
            ],
            dx: [
                (-6.0 * xi + 6.0 * x2) / l,
                1.0 - 4.0 * xi + 3.0 * x2,
                (6.0 * xi - 6.0 * x2) / l,
                -2.0 * xi + 3.0 * x2,
            ],
            dxx: [
                (-6.0 + 12.0 * xi) / (l * l),
                (-4.0 + 6.0 * xi) / l,
                (6.0 - 12.0 * xi) / (l * l),
                (-2.0 + 6.0 * xi) / l,
            ],
        }
    }

    /// Bending stiffness matrix for bending stiffness `ei` [N·m²].
    pub fn bending_stiffness(&self, ei: f64) -> [[f64; 4]; 4] {
        let l = self.length;
        let c = ei / (l * l * l);
        let l2 = l * l;
        [
            [12.0 * c, 6.0 * l * c, -12.0 * c, 6.0 * l * c],
            [6.0 * l * c, 4.0 * l2 * c, -6.0 * l * c, 2.0 * l2 * c],
            [-12.0 * c, -6.0 * l * c, 12.0 * c, -6.0 * l * c],
            [6.0 * l * c, 2.0 * l2 * c, -6.0 * l * c, 4.0 * l2 * c],
        ]
    }

    /// Consistent matrix `∫₀ˡ ρ·N·Nᵀ dx` of a uniform density `rho` (mass per length for the
    /// mass matrix, k_f or c_f for the foundation).
    pub fn consistent(&self, rho: f64) -> [[f64; 4]; 4] {
        let l = self.length;
        let c = rho * l / 420.0;
        let l2 = l * l;
        [
            [156.0 * c, 22.0 * l * c, 54.0 * c, -13.0 * l * c],
            [22.0 * l * c, 4.0 * l2 * c, 13.0 * l * c, -3.0 * l2 * c],
            [54.0 * c, 13.0 * l * c, 156.0 * c, -22.0 * l * c],
            [-13.0 * l * c, -3.0 * l2 * c, -22.0 * l * c, 4.0 * l2 * c],
        ]
    }

    /// `∫ ρ·N·Nᵀ dx` over the part `ξ ∈ [a, b]` of the element (exact: 4-point Gauss–Legendre).
    pub fn consistent_part(&self, rho: f64, a: f64, b: f64) -> [[f64; 4]; 4] {
        const GAUSS: [(f64, f64); 4] = [
            (-0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
            (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
            (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
            (0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
        ];
        let mut out = [[0.0; 4]; 4];
        let half = 0.5 * (b - a);
        for (g, w) in GAUSS {
            let xi = a + half * (g + 1.0);
            let n = self.shape(xi).n;
            let f = rho * w * half * self.length;
            for i in 0..4 {
                for j in 0..4 {
                    out[i][j] += f * n[i] * n[j];
                }
            }
        }
        out
    }
}

/// The finite-element mesh of the track section and its DOF numbering.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackMesh {
    /// Section length [m].
    pub length: f64,
    /// Number of elements.
    pub elements: usize,
    /// Element length [m].
    pub element_length: f64,
    /// Global DOF of (node, local 0 = w / 1 = θ), `None` where fixed.
    dof_of: Vec<[Option<usize>; 2]>,
}

/// Where a point load acts on the beam: its element, the global DOFs of the element's four
/// local DOFs (`None` for a clamped DOF), and the shape functions there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamPoint {
    /// Element index.
    pub element: usize,
    /// Global DOF of each local DOF.
    pub dofs: [Option<usize>; 4],
    /// Shape functions and derivatives.
    pub shape: HermiteShape,
}

impl TrackMesh {
    /// Equal elements no longer than `element_length`, ends supported as `ends`.
    pub fn new(length: f64, element_length: f64, ends: BeamEnds) -> Self {
        let elements = Self::element_count(length, element_length);
        let mut next = 0;
        let mut number = |free: bool| {
            free.then(|| {
                next += 1;
                next - 1
            })
        };
        let dof_of = (0..=elements)
            .map(|i| {
                let end = i == 0 || i == elements;
                let w = number(!end);
                let theta = number(!end || ends == BeamEnds::SimplySupported);
                [w, theta]
            })
            .collect();
        Self {
            length,
            elements,
            element_length: length / elements as f64,
            dof_of,
        }
    }

    /// The number of elements of [`Self::new`], without building the mesh.
    pub fn element_count(length: f64, element_length: f64) -> usize {
        ((length / element_length) - 1e-9).ceil().max(2.0) as usize
    }

    /// The number of free DOFs of a mesh of `elements` elements ([`Self::dofs`]), without
    /// building it: two per node, less the four (clamped) or two (simply supported) fixed at
    /// the ends.
    pub fn dof_count(elements: usize, ends: BeamEnds) -> usize {
        let fixed = match ends {
            BeamEnds::Clamped => 4,
            BeamEnds::SimplySupported => 2,
        };
        2 * (elements + 1) - fixed
    }

    /// Section length [m].
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Number of elements.
    pub fn elements(&self) -> usize {
        self.elements
    }

    /// Length of each element [m].
    pub fn element_length(&self) -> f64 {
        self.element_length
    }

    /// Number of nodes.
    pub fn nodes(&self) -> usize {
        self.elements + 1
    }

    /// Number of free DOFs.
    pub fn dofs(&self) -> usize {
        self.dof_of.iter().flatten().flatten().count()
    }

    /// Position of node `i` [m].
    pub fn node_x(&self, i: usize) -> f64 {
        i as f64 * self.element_length
    }

    /// The global DOF of the deflection at node `i` (`None` at the supported ends).
    pub fn deflection_dof(&self, node: usize) -> Option<usize> {
        self.dof_of[node][0]
    }

    /// Global DOFs of element `e`.
    pub fn element_dofs(&self, e: usize) -> [Option<usize>; 4] {
        let (a, b) = (self.dof_of[e], self.dof_of[e + 1]);
        [a[0], a[1], b[0], b[1]]
    }

    /// The element.
    pub fn element(&self) -> HermiteBeamElement {
        HermiteBeamElement {
            length: self.element_length,
        }
    }

    /// Whether `x` is strictly inside the section (where a wheel loads the beam).
    pub fn on_section(&self, x: f64) -> bool {
        x > 0.0 && x < self.length
    }

    /// The element that holds `x` (the first or last one for `x` off the section).
    pub fn element_at(&self, x: f64) -> usize {
        ((x / self.element_length).floor().max(0.0) as usize).min(self.elements - 1)
    }

    /// The beam point at `x`, or `None` when `x` is not strictly inside the section (a wheel
    /// there stands on rigid ground).
    pub fn point(&self, x: f64) -> Option<BeamPoint> {
        if !self.on_section(x) {
            return None;
        }
        let e = self.element_at(x);
        let xi = (x / self.element_length - e as f64).clamp(0.0, 1.0);
        Some(BeamPoint {
            element: e,
            dofs: self.element_dofs(e),
            shape: self.element().shape(xi),
        })
    }
}

/// The assembled constant matrices of the track.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackMatrices {
    /// Consistent mass matrix.
    pub mass: SymBandMatrix,
    /// Damping matrix `τ·K_b + C_f`.
    pub damping: SymBandMatrix,
    /// Stiffness matrix `K_b + K_f`.
    pub stiffness: SymBandMatrix,
}

/// Assembles the track matrices on `mesh`.
pub fn assemble(params: &TrackParams, mesh: &TrackMesh) -> TrackMatrices {
    let n = mesh.dofs();
    let mut mass = SymBandMatrix::zeros(n, BEAM_HALF_BANDWIDTH);
    let mut damping = SymBandMatrix::zeros(n, BEAM_HALF_BANDWIDTH);
    let mut stiffness = SymBandMatrix::zeros(n, BEAM_HALF_BANDWIDTH);
    let el = mesh.element();
    let kb = el.bending_stiffness(params.rail.bending_stiffness);
    let me = el.consistent(params.rail.mass_per_length);
    let tau = params.rail.retardation_time;
    for e in 0..mesh.elements {
        let x0 = mesh.node_x(e);
        let x1 = mesh.node_x(e + 1);
        let mut kf = [[0.0; 4]; 4];
        let mut cf = [[0.0; 4]; 4];
        for (s, seg) in params.segments.iter().enumerate() {
            let s0 = seg.start;
            let s1 = params
                .segments
                .get(s + 1)
                .map_or(params.length, |next| next.start);
            let (a, b) = (s0.max(x0), s1.min(x1));
            if b <= a {
                continue;
            }
            let (xa, xb) = ((a - x0) / el.length, (b - x0) / el.length);
            let (k, c) = if xa <= 1e-12 && xb >= 1.0 - 1e-12 {
                (el.consistent(seg.stiffness), el.consistent(seg.damping))
            } else {
                (
                    el.consistent_part(seg.stiffness, xa, xb),
                    el.consistent_part(seg.damping, xa, xb),
                )
            };
            for i in 0..4 {
                for j in 0..4 {
                    kf[i][j] += k[i][j];
                    cf[i][j] += c[i][j];
                }
            }
        }
        let dofs = mesh.element_dofs(e);
        for i in 0..4 {
            let Some(gi) = dofs[i] else { continue };
            for j in 0..=i {
                let Some(gj) = dofs[j] else { continue };
                mass.add(gi, gj, me[i][j]);
                stiffness.add(gi, gj, kb[i][j] + kf[i][j]);
                damping.add(gi, gj, tau * kb[i][j] + cf[i][j]);
            }
        }
    }
    TrackMatrices {
        mass,
        damping,
        stiffness,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn element_matrices_are_symmetric() {
        let el = HermiteBeamElement { length: 0.3 };
        for m in [
            el.bending_stiffness(2.0),
            el.consistent(3.0),
            el.consistent_part(3.0, 0.2, 0.7),
        ] {
            for i in 0..4 {
                for j in 0..4 {
                    assert!((m[i][j] - m[j][i]).abs() <= 1e-12 * m[i][i].abs().max(1.0));
                }
            }
        }
    }

    #[test]
    fn split_foundation_integral_sums_to_the_whole() {
        let el = HermiteBeamElement { length: 0.25 };
        let whole = el.consistent(7.0);
        let a = el.consistent_part(7.0, 0.0, 0.37);
        let b = el.consistent_part(7.0, 0.37, 1.0);
        for i in 0..4 {
            for j in 0..4 {
                assert!((whole[i][j] - a[i][j] - b[i][j]).abs() < 1e-12 * whole[0][0]);
            }
        }
    }

    #[test]
    fn mass_matrix_sums_to_total_mass_in_translation() {
        // A rigid translation w = 1 (θ = 0) has kinetic-energy mass = total beam mass; with
        // clamped ends the interior nodes carry all but the end half-elements' share, so check
        // the element itself: 1ᵀ·M_w·1 over the w DOFs = m·l.
        let el = HermiteBeamElement { length: 0.5 };
        let m = el.consistent(121.0);
        let s = m[0][0] + m[0][2] + m[2][0] + m[2][2];
        assert!((s - 121.0 * 0.5).abs() < 1e-10);
    }

    #[test]
    fn shape_functions_interpolate_nodal_values() {
        let el = HermiteBeamElement { length: 0.25 };
        let s0 = el.shape(0.0);
        let s1 = el.shape(1.0);
        assert_eq!(s0.n, [1.0, 0.0, 0.0, 0.0]);
        assert!((s1.n[2] - 1.0).abs() < 1e-15 && s1.n[0].abs() < 1e-15);
        assert!((s0.dx[1] - 1.0).abs() < 1e-15 && (s1.dx[3] - 1.0).abs() < 1e-15);
    }
}
