//! The Ritz basis of both wires and the matrices of the linear catenary.
//!
//! Generalised coordinates, in this order:
//! * messenger: in each span s (support at `x_s = s·l`) the terms `a_{s,j}`, j = 1..=n, of
//!   `w_m(x) = Σ_j a_{s,j} sin(jπ(x − x_s)/l)`: zero displacement at every support;
//! * contact wire: the terms `b_k`, k = 1..=n·spans, of `w_c(x) = Σ_k b_k sin(kπx/L)`, fixed at
//!   the section ends.
//!
//! Displacements are upward positive and measured from the static equilibrium. The Lagrange
//! equations give (Irvine's linear cable theory for the messenger)
//!
//! * kinetic energy `½∫ρ_m ẇ_m² + ½∫ρ_c ẇ_c² + ½ Σ m_sa ẇ_c(x_s)²`;
//! * strain energy `½ H∫w_m'² + ½ (EA/L_e)(∫z₀'w_m')² + ½ T∫w_c'² + ½ Σ k_sa w_c(x_s)²
//!   + ½ Σ k (w_m(x_d) − w_c(x_d))²`,
//!
//! with the parabolic route `z₀` of sag f in each span, `∫z₀'w_m' = −(8f/l²)∫w_m` (the tension
//! increment h = (EA/L_e)∫z₀'w_m' is one for all spans: sliding supports) and Irvine's effective
//! length `L_e = L(1 + 8(f/l)²)`. The sine terms are orthogonal, so the wires alone give diagonal
//! matrices; the tension increment (rank 1), the steady arms and the droppers couple them.

pub(crate) mod table;
pub mod wires;

use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;

use super::params::CatenaryParams;
use crate::solver::dense::{self, SignedPermutation};

/// The sine bases of both wires.
#[derive(Debug, Clone, PartialEq)]
pub struct RitzBasis {
    /// Number of spans.
    pub spans: usize,
    /// Span length [m].
    pub span_length: f64,
    /// Messenger terms per span.
    pub messenger_terms: usize,
    /// Contact wire terms over the section.
    pub contact_terms: usize,
}

impl RitzBasis {
    /// The basis for `params`.
    pub fn new(params: &CatenaryParams) -> Self {
        Self {
            spans: params.spans,
            span_length: params.span_length,
            messenger_terms: params.messenger_terms_per_span,
            contact_terms: params.terms_per_span * params.spans,
        }
    }

    /// Section length [m].
    pub fn length(&self) -> f64 {
        self.spans as f64 * self.span_length
    }

    /// Total number of generalised coordinates.
    pub fn dofs(&self) -> usize {
        self.spans * self.messenger_terms + self.contact_terms
    }

    /// Index of the first contact wire coordinate.
    pub fn contact_offset(&self) -> usize {
        self.spans * self.messenger_terms
    }

    /// The mirror image of the section about its centre, `x → L − x`, as a signed permutation
    /// of the coordinates: the messenger's term j of span s becomes term j of span S−1−s with
    /// the sign `(−1)^(j+1)` (`sin(jπ(1−ξ)) = (−1)^(j+1) sin(jπξ)`), the contact wire's term k
    /// keeps its place with the sign `(−1)^(k+1)`. A catenary whose droppers sit mirror-wise in
    /// the span has matrices that commute with it (docs/model.md §3.5).
    pub fn mirror(&self) -> SignedPermutation {
        let n = self.dofs();
        let (mut perm, mut sign) = (vec![0; n], vec![1.0; n]);
        let parity = |j: usize| if j % 2 == 1 { 1.0 } else { -1.0 };
        for s in 0..self.spans {
            for j in 1..=self.messenger_terms {
                let i = s * self.messenger_terms + j - 1;
                perm[i] = (self.spans - 1 - s) * self.messenger_terms + j - 1;
                sign[i] = parity(j);
            }
        }
        let co = self.contact_offset();
        for k in 1..=self.contact_terms {
            perm[co + k - 1] = co + k - 1;
            sign[co + k - 1] = parity(k);
        }
        SignedPermutation::new(perm, sign)
    }

    /// The span containing x (interior supports belong to the span on their right; x = L to
    /// the last span), or `None` outside the section.
    pub fn span_of(&self, x: f64) -> Option<usize> {
        if !(0.0..=self.length()).contains(&x) {
            return None;
        }
        Some(((x / self.span_length).floor() as usize).min(self.spans - 1))
    }

    /// Messenger shape functions at x: writes `sin(jπ(x − x_s)/l)` into `out`
    /// (length `messenger_terms`) and returns the offset of span s's coordinates.
    pub fn messenger_values(&self, x: f64, out: &mut [f64]) -> Option<usize> {
        let s = self.span_of(x)?;
        let xi = (x - s as f64 * self.span_length) / self.span_length;
        sines(PI * xi, out);
        Some(s * self.messenger_terms)
    }

    /// Contact wire shape functions at x: `sin(kπx/L)`, 0 outside the section.
    pub fn contact_values(&self, x: f64, out: &mut [f64]) {
        if !(0.0..=self.length()).contains(&x) {
            out.iter_mut().for_each(|v| *v = 0.0);
            return;
        }
        sines(PI * x / self.length(), out);
    }

    /// Flexibility of the contact wire terms beyond the last one at x (bare string of tension
    /// `t`): `x(L−x)/(tL) − Σ_{k≤N} sin²(kπx/L)/K_k`, `K_k = t(kπ/L)²L/2` [m/N].
    pub fn contact_residual_flexibility(&self, t: f64, x: f64) -> f64 {
        let len = self.length();
        if !(0.0..=len).contains(&x) {
            return 0.0;
        }
        let mut s = vec![0.0; self.contact_terms];
        sines(PI * x / len, &mut s);
        residual(x, len, t, &s)
    }

    /// Flexibility of the messenger terms beyond the last one at x (bare string of tension `h`
    /// in the span of x) [m/N].
    pub fn messenger_residual_flexibility(&self, h: f64, x: f64) -> f64 {
        let mut s = vec![0.0; self.messenger_terms];
        match self.messenger_values(x, &mut s) {
            Some(off) => {
                let span = off / self.messenger_terms.max(1);
                residual(x - span as f64 * self.span_length, self.span_length, h, &s)
            }
            None => 0.0,
        }
    }

    /// The full coordinate vector of the contact wire displacement at x.
    pub fn contact_vector(&self, x: f64) -> DVector<f64> {
        let mut v = DVector::zeros(self.dofs());
        let off = self.contact_offset();
        self.contact_values(x, &mut v.as_mut_slice()[off..]);
        v
    }

    /// The full coordinate vector of the messenger displacement at x.
    pub fn messenger_vector(&self, x: f64) -> DVector<f64> {
        let mut v = DVector::zeros(self.dofs());
        let mut tmp = vec![0.0; self.messenger_terms];
        if let Some(off) = self.messenger_values(x, &mut tmp) {
            v.as_mut_slice()[off..off + self.messenger_terms].copy_from_slice(&tmp);
        }
        v
    }

    /// Messenger displacement at x from the coordinates q.
    pub fn messenger_displacement(&self, q: &[f64], x: f64) -> f64 {
        let mut tmp = vec![0.0; self.messenger_terms];
        match self.messenger_values(x, &mut tmp) {
            Some(off) => dot(&tmp, &q[off..off + self.messenger_terms]),
            None => 0.0,
        }
    }

    /// Contact wire displacement at x from the coordinates q.
    pub fn contact_displacement(&self, q: &[f64], x: f64) -> f64 {
        let mut tmp = vec![0.0; self.contact_terms];
        self.contact_values(x, &mut tmp);
        dot(&tmp, &q[self.contact_offset()..])
    }
}

/// Residual string flexibility at x on a string of length `len` and tension `t`, given the
/// retained sines `s[k-1] = sin(kπx/len)`.
fn residual(x: f64, len: f64, t: f64, s: &[f64]) -> f64 {
    let full = x * (len - x) / (t * len);
    let mut kept = 0.0;
    for (i, v) in s.iter().enumerate() {
        let k = (i + 1) as f64 * PI / len;
        kept += v * v / (t * k * k * len / 2.0);
    }
    (full - kept).max(0.0)
}

/// `out[j-1] = sin(j·θ)` for j = 1..=out.len(), by the Chebyshev recurrence
/// `sin((j+1)θ) = 2cosθ·sin(jθ) − sin((j−1)θ)` (re-anchored every 64 terms against drift).
pub fn sines(theta: f64, out: &mut [f64]) {
    let c2 = 2.0 * theta.cos();
    let (mut s_prev, mut s) = (0.0, 0.0);
    for (i, o) in out.iter_mut().enumerate() {
        let j = i + 1;
        if i % 64 == 0 {
            s = (j as f64 * theta).sin();
            s_prev = ((j - 1) as f64 * theta).sin();
        } else {
            let next = c2 * s - s_prev;
            s_prev = s;
            s = next;
        }
        *o = s;
    }
}

pub use crate::solver::kernels::{axpy, combine4, dot, dot4};

/// The matrices of the linear catenary in Ritz coordinates (all droppers taut).
///
/// The mass matrix is diagonal (the sine bases of both wires are orthogonal) plus one rank per
/// steady arm, so it is kept in that form ([`Self::wire_mass_diag`], `steady_arm_vectors`,
/// `steady_arm_mass`; the eigen-solver uses it so) and made dense only on request
/// ([`Self::mass_matrix`]).
#[derive(Debug, Clone)]
pub struct LinearCatenary {
    /// Stiffness of the wires and steady arms, `K_const`.
    pub wire_stiffness: DMatrix<f64>,
    /// Stiffness of all droppers as if taut, `K^_const`.
    pub dropper_stiffness: DMatrix<f64>,
    /// The contact wire's shape functions at the steady arms (interior supports), a column
    /// each.
    pub steady_arm_vectors: DMatrix<f64>,
    /// The lumped mass of each steady arm [kg].
    pub steady_arm_mass: f64,
    /// Diagonal of the messenger's mass (kinetic energy share of the messenger).
    pub messenger_mass_diag: Vec<f64>,
    /// Diagonal of the contact wire's mass.
    pub contact_mass_diag: Vec<f64>,
    /// Dropper coordinate vectors `e_d = ∂(w_m(x_d) − w_c(x_d))/∂q` (dropper elongation), a
    /// column each.
    pub dropper_vectors: DMatrix<f64>,
    /// Effective dropper stiffness (k in series with the residual flexibility when enabled).
    pub dropper_stiffness_eff: Vec<f64>,
}

impl LinearCatenary {
    /// The diagonal of the mass matrix without the steady arms: both wires' terms.
    pub fn wire_mass_diag(&self) -> Vec<f64> {
        self.messenger_mass_diag
            .iter()
            .zip(&self.contact_mass_diag)
            .map(|(m, c)| m + c)
            .collect()
    }

    /// The mass matrix B, dense: the wires' diagonal plus `m_s·v vᵀ` for every steady arm.
    pub fn mass_matrix(&self) -> DMatrix<f64> {
        let mut mass = DMatrix::from_diagonal(&DVector::from_vec(self.wire_mass_diag()));
        let arms = self.steady_arm_vectors.ncols();
        dense::add_weighted_outer(
            &mut mass,
            &self.steady_arm_vectors,
            &vec![self.steady_arm_mass; arms],
        );
        dense::mirror_lower(&mut mass);
        mass
    }
}

/// Assemble the matrices; `sag` is the messenger sag f of each span [m].
pub fn assemble(basis: &RitzBasis, params: &CatenaryParams, sag: f64) -> LinearCatenary {
    let n = basis.dofs();
    let nm = basis.messenger_terms;
    let co = basis.contact_offset();
    let l = basis.span_length;
    let len = basis.length();
    let mut k = DMatrix::zeros(n, n);
    let mut mm = vec![0.0; n];
    let mut mc = vec![0.0; n];
    // Messenger: ∫ρ sin² = ρl/2, H∫(sin')² = H(jπ/l)²·l/2.
    let (rho_m, h_m) = (params.messenger.mass_per_length, params.messenger.tension);
    for s in 0..basis.spans {
        for j in 1..=nm {
            let i = s * nm + j - 1;
            mm[i] = rho_m * l / 2.0;
            let kj = j as f64 * PI / l;
            k[(i, i)] = h_m * kj * kj * l / 2.0;
        }
    }
    // Tension increment coupling all spans: (EA/L_e)(8f/l²)² g gᵀ, g_i = ∫ sin(jπξ) dx.
    let le = len * (1.0 + 8.0 * (sag / l).powi(2));
    let coef = params.messenger_axial_stiffness / le * (8.0 * sag / (l * l)).powi(2);
    let mut g = DVector::zeros(n);
    for s in 0..basis.spans {
        for j in 1..=nm {
            g[s * nm + j - 1] = l * (1.0 - (j as f64 * PI).cos()) / (j as f64 * PI);
        }
    }
    let mut messenger_coupling = DMatrix::zeros(n, 1);
    messenger_coupling.set_column(0, &g);
    dense::add_weighted_outer(&mut k, &messenger_coupling, &[coef]);
    // Contact wire: ρL/2 and T(kπ/L)²L/2.
    let (rho_c, t_c) = (
        params.contact_wire.mass_per_length,
        params.contact_wire.tension,
    );
    for kk in 1..=basis.contact_terms {
        let i = co + kk - 1;
        mc[i] = rho_c * len / 2.0;
        let w = kk as f64 * PI / len;
        k[(i, i)] = t_c * w * w * len / 2.0;
    }
    // Steady arms: lumped mass and spring on the contact wire at each interior support.
    let supports = params.support_positions();
    let mut arms = DMatrix::zeros(n, supports.len());
    for (j, &xs) in supports.iter().enumerate() {
        arms.set_column(j, &basis.contact_vector(xs));
    }
    dense::add_weighted_outer(
        &mut k,
        &arms,
        &vec![params.steady_arm.stiffness; supports.len()],
    );
    dense::mirror_lower(&mut k);
    // Droppers.
    let positions = params.dropper_positions();
    let mut keff = Vec::with_capacity(positions.len());
    let mut dropper_vectors = DMatrix::zeros(n, positions.len());
    for (j, &xd) in positions.iter().enumerate() {
        let e = basis.messenger_vector(xd) - basis.contact_vector(xd);
        let mut r = 1.0 / params.droppers.stiffness;
        if params.residual_flexibility {
            r += basis.messenger_residual_flexibility(h_m, xd)
                + basis.contact_residual_flexibility(t_c, xd);
        }
        dropper_vectors.set_column(j, &e);
        keff.push(1.0 / r);
    }
    let mut kd = DMatrix::zeros(n, n);
    dense::add_weighted_outer(&mut kd, &dropper_vectors, &keff);
    dense::mirror_lower(&mut kd);
    LinearCatenary {
        steady_arm_vectors: arms,
        steady_arm_mass: params.steady_arm.mass,
        wire_stiffness: k,
        dropper_stiffness: kd,
        messenger_mass_diag: mm,
        contact_mass_diag: mc,
        dropper_vectors,
        dropper_stiffness_eff: keff,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn residual_flexibility_is_what_the_retained_terms_miss() {
        let p = CatenaryParams {
            spans: 1,
            terms_per_span: 10,
            messenger_terms_per_span: 10,
            ..CatenaryParams::default()
        };
        let b = RitzBasis::new(&p);
        let x = 21.0;
        let r10 = b.contact_residual_flexibility(20e3, x);
        // Terms 11..=20000 summed directly.
        let mut tail = 0.0;
        for k in 11..=20000 {
            let w = k as f64 * PI / 60.0;
            tail += (w * x).sin().powi(2) / (20e3 * w * w * 30.0);
        }
        assert!((r10 - tail).abs() < 1e-3 * tail, "{r10} {tail}");
    }

    #[test]
    fn sines_match_direct_evaluation() {
        let mut out = vec![0.0; 500];
        sines(0.123_456, &mut out);
        for (i, v) in out.iter().enumerate() {
            assert!((v - ((i + 1) as f64 * 0.123_456).sin()).abs() < 1e-12);
        }
    }

    #[test]
    fn kernels_match_naive_loops() {
        for n in [0, 3, 16, 37, 101] {
            let a: Vec<f64> = (0..n).map(|i| i as f64 * 0.5).collect();
            let b: Vec<f64> = (0..n).map(|i| 1.0 - i as f64).collect();
            let naive: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
            assert!((dot(&a, &b) - naive).abs() < 1e-9 * (1.0 + naive.abs()));
            if n > 1 {
                let tail: f64 = a[1..].iter().zip(&b[1..]).map(|(x, y)| x * y).sum();
                assert!((dot(&a[1..], &b[1..]) - tail).abs() < 1e-9 * (1.0 + tail.abs()));
            }
            let mut y = b.clone();
            axpy(2.0, &a, &mut y);
            assert!(y
                .iter()
                .zip(&a)
                .zip(&b)
                .all(|((y, a), b)| (y - (b + 2.0 * a)).abs() < 1e-12));
            let d4 = dot4([&a, &b, &a, &b], &b);
            let nb: f64 = b.iter().map(|v| v * v).sum();
            assert!((d4[0] - naive).abs() < 1e-9 * (1.0 + naive.abs()));
            assert!((d4[3] - nb).abs() < 1e-9 * (1.0 + nb));
            let mut out = vec![0.0; n];
            combine4([1.0, 2.0, 3.0, 4.0], [&a, &b, &a, &b], &mut out);
            for i in 0..n {
                assert!((out[i] - (4.0 * a[i] + 6.0 * b[i])).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn mass_matrix_sums_to_total_wire_mass_in_the_first_term() {
        // The mass of a uniform unit displacement is not representable in a sine basis, but
        // the diagonal entries are ρ·l/2 exactly.
        let p = CatenaryParams {
            spans: 2,
            terms_per_span: 4,
            ..CatenaryParams::default()
        };
        let b = RitzBasis::new(&p);
        let lin = assemble(&b, &p, 0.5);
        let mass = lin.mass_matrix();
        assert!((mass[(0, 0)] - 1.07 * 30.0).abs() < 1e-12);
        assert!(mass.is_square());
        assert!((&mass - mass.transpose()).amax() < 1e-12);
        assert!((&lin.wire_stiffness - lin.wire_stiffness.transpose()).amax() < 1e-9);
    }
}
