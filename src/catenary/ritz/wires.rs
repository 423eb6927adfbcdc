//! The Ritz model's wire dynamics (docs/model.md §3.1, §3.5): the sine basis, the modal
//! decomposition of the linear catenary and the modal rows and tables of the step, which
//! [`crate::catenary::CatenaryModel`] holds beside the FE model's ([`crate::catenary::fe`]).

use nalgebra::DMatrix;
use rayon::prelude::*;

use super::{assemble, LinearCatenary, RitzBasis};
use crate::catenary::params::CatenaryParams;
use crate::catenary::statics::CatenaryStatics;
use crate::catenary::CatenaryError;
use crate::solver::dense;
use crate::solver::kernels::{combine4, dot};
use crate::solver::Newmark;

/// Grid refinement of the contact-point table: grid points per contact wire half-wavelength of
/// the highest term (cubic interpolation error ≈ 5e-4 for the highest term, far less below).
pub const TABLE_REFINEMENT: usize = 8;

/// Bytes a built model holds for `contact_terms` contact wire and `messenger_terms` messenger
/// Ritz terms in all (N = their sum): the modal matrix Φ (N²) and the contact-point table
/// (N × (8·contact_terms + 1), half of it for a section symmetric about its centre,
/// [`CatenaryParams::mirror_symmetric`]), the two that grow as N²; the build needs about as
/// much again for a few N² work matrices.
pub fn memory_estimate(
    contact_terms: usize,
    messenger_terms: usize,
    mirror_symmetric: bool,
) -> u64 {
    let n = (contact_terms + messenger_terms) as u64;
    let rows = stored_table_rows(contact_terms, mirror_symmetric) as u64;
    8 * (n * n + n * rows)
}

/// The modal rows `Φᵀv` of the functionals in the columns of `vs` (N × m), row-major (m × N:
/// the row of functional j contiguous), by one matrix product.
pub(crate) fn modal_rows_of(phi: &DMatrix<f64>, vs: &DMatrix<f64>) -> Vec<f64> {
    // Column j of Φᵀ V is row j of the result: contiguous in column-major storage.
    dense::tr_mul(dense::view(phi), dense::view(vs)).data.into()
}

impl From<dense::DenseError> for CatenaryError {
    fn from(e: dense::DenseError) -> Self {
        Self::Singular(match e {
            dense::DenseError::MassNotPositiveDefinite => "mass matrix is not positive definite",
            dense::DenseError::NoConvergence => "the eigenvalue iteration did not converge",
        })
    }
}

/// Rows of the contact-point table's grid for `contact_terms` contact wire terms.
fn table_rows(contact_terms: usize) -> usize {
    TABLE_REFINEMENT * contact_terms + 1
}

/// Rows of the grid the table stores: all, or for a section symmetric about its centre the
/// first half and the three beyond the centre that the 4-point stencil of a point left of it
/// reaches.
fn stored_table_rows(contact_terms: usize, mirror_symmetric: bool) -> usize {
    let rows = table_rows(contact_terms);
    if mirror_symmetric {
        (rows - 1) / 2 + 3
    } else {
        rows
    }
}

/// The Ritz model's wire dynamics: the sine basis, the modal decomposition of the linear
/// catenary and the modal rows and tables of the step (docs/model.md §3.5).
#[derive(Debug, Clone)]
pub(crate) struct RitzWires {
    pub(crate) basis: RitzBasis,
    pub(crate) omega: Vec<f64>,
    pub(crate) zeta: Vec<f64>,
    pub(crate) cmodal: Vec<f64>,
    pub(crate) dinv: Vec<f64>,
    pub(crate) phi: DMatrix<f64>,
    /// Dropper modal rows h_d = Φᵀe_d, row-major n_d × N.
    pub(crate) h: Vec<f64>,
    /// D⁻¹h_d rows.
    pub(crate) hd: Vec<f64>,
    /// h_dᵀD⁻¹h_e.
    pub(crate) gdd: Vec<f64>,
    /// Steady arm modal rows.
    pub(crate) sa: Vec<f64>,
    /// Contact-point table: row i = Φ_cᵀψ(i·dx).
    pub(crate) table: Vec<f64>,
    pub(crate) table_dx: f64,
    pub(crate) table_rows: usize,
    /// Residual contact wire flexibility on the table grid [m/N].
    pub(crate) residual_table: Vec<f64>,
    /// Each mode's parity under the mirror (+1 symmetric, −1 antisymmetric) when the section
    /// is symmetric; empty otherwise.
    pub(crate) parity: Vec<f64>,
}

impl RitzWires {
    /// The Ritz wires of `params` for the time step `dt`: the model, its number of modes and
    /// the droppers' effective stiffnesses (in series with the residual flexibility).
    pub(crate) fn new(
        params: &CatenaryParams,
        statics: &CatenaryStatics,
        dt: f64,
    ) -> Result<(Self, usize, Vec<f64>), CatenaryError> {
        let basis = RitzBasis::new(params);
        let n = basis.dofs();
        let lin = assemble(&basis, params, statics.messenger_sag);
        let wire_mass = lin.wire_mass_diag();
        let LinearCatenary {
            wire_stiffness: mut k,
            dropper_stiffness,
            steady_arm_vectors,
            steady_arm_mass,
            messenger_mass_diag,
            contact_mass_diag,
            dropper_vectors,
            dropper_stiffness_eff,
        } = lin;
        k += &dropper_stiffness;
        drop(dropper_stiffness);
        // Generalised eigenproblem K φ = ω² B φ, Φᵀ B Φ = I (faer: blocked and parallel), with
        // B = diag(wires) + the steady arms' rank-one masses.
        let arm_masses = vec![steady_arm_mass; steady_arm_vectors.ncols()];
        // A catenary symmetric about its centre (droppers mirror-wise in the span) splits
        // into its symmetric and antisymmetric modes: two problems of half the size, a
        // quarter of the work (docs/model.md §3.5).
        let mirror = basis.mirror();
        let mirror_symmetric =
            dense::commutes_with(&mirror, &k, &wire_mass, &steady_arm_vectors, &arm_masses);
        let (lambda, phi, parity) = if mirror_symmetric {
            dense::generalized_symmetric_eigen_split(
                k,
                &wire_mass,
                &steady_arm_vectors,
                &arm_masses,
                &mirror,
            )?
        } else {
            let (lambda, phi) = dense::generalized_symmetric_eigen_diagonal_mass(
                k,
                &wire_mass,
                &steady_arm_vectors,
                &arm_masses,
            )?;
            (lambda, phi, Vec::new())
        };
        let omega: Vec<f64> = lambda.iter().map(|&w2| w2.max(0.0).sqrt()).collect();
        // Modal damping: kinetic-energy-weighted mean of the wires' ratios.
        let mut zeta = vec![0.0; n];
        for (kmode, z) in zeta.iter_mut().enumerate() {
            let col = phi.column(kmode);
            let (mut em, mut ec) = (0.0, 0.0);
            for i in 0..n {
                em += messenger_mass_diag[i] * col[i] * col[i];
                ec += contact_mass_diag[i] * col[i] * col[i];
            }
            *z = (params.messenger.damping_ratio * em + params.contact_wire.damping_ratio * ec)
                / (em + ec);
        }
        let cmodal: Vec<f64> = omega.iter().zip(&zeta).map(|(w, z)| 2.0 * z * w).collect();
        let Newmark { a0, a1, .. } = Newmark::average_acceleration(dt);
        let dinv: Vec<f64> = omega
            .iter()
            .zip(&cmodal)
            .map(|(w, c)| 1.0 / (w * w + a1 * c + a0))
            .collect();
        // Dropper and steady-arm modal rows.
        let nd = dropper_vectors.ncols();
        let h = modal_rows_of(&phi, &dropper_vectors);
        let mut hd = h.clone();
        for d in 0..nd {
            for (v, di) in hd[d * n..(d + 1) * n].iter_mut().zip(&dinv) {
                *v *= di;
            }
        }
        let mut gdd = vec![0.0; nd * nd];
        for d in 0..nd {
            for e in 0..nd {
                gdd[d * nd + e] = dot(&h[d * n..(d + 1) * n], &hd[e * n..(e + 1) * n]);
            }
        }
        // The steady arms' rows: their shape functions are the columns of the low-rank mass.
        let sa = modal_rows_of(&phi, &steady_arm_vectors);
        drop(steady_arm_vectors);
        // Contact-point table.
        let nc = basis.contact_terms;
        let co = basis.contact_offset();
        let len = basis.length();
        let table_rows = table_rows(nc);
        let table_dx = len / (table_rows - 1) as f64;
        // A symmetric section keeps the table's first half (and the stencil's reach past the
        // centre): the modal row at L − x is the one at x with the antisymmetric modes' signs
        // flipped ([`Self::interpolate`]).
        let stored_rows = stored_table_rows(nc, mirror_symmetric);
        let table = super::table::contact_table(&phi, co, nc, table_rows, stored_rows);
        // Each node's sum is independent of the others: computed on the worker pool, in order.
        let residual_table: Vec<f64> = (0..table_rows)
            .into_par_iter()
            .map(|i| {
                basis.contact_residual_flexibility(params.contact_wire.tension, i as f64 * table_dx)
            })
            .collect();
        Ok((
            Self {
                basis,
                omega,
                zeta,
                cmodal,
                dinv,
                phi,
                h,
                hd,
                gdd,
                sa,
                table,
                table_dx,
                table_rows,
                residual_table,
                parity,
            },
            n,
            dropper_stiffness_eff,
        ))
    }

    /// Grid node i and the 4-point Lagrange weights of nodes i−1..=i+2 at x.
    pub(crate) fn table_weights(&self, x: f64) -> (usize, [f64; 4]) {
        let s = x / self.table_dx;
        let i = (s.floor() as isize).clamp(1, self.table_rows as isize - 3) as usize;
        let t = s - i as f64; // node i at t=0; nodes at -1,0,1,2
        (
            i,
            [
                -t * (t - 1.0) * (t - 2.0) / 6.0,
                (t + 1.0) * (t - 1.0) * (t - 2.0) / 2.0,
                -(t + 1.0) * t * (t - 2.0) / 2.0,
                (t + 1.0) * t * (t - 1.0) / 6.0,
            ],
        )
    }

    /// Modal vector of the contact wire displacement at x (4-point Lagrange interpolation).
    /// On a symmetric section the table holds the first half: `ψ(L − x) = Pψ(x)`, and each
    /// mode is its own mirror image up to its parity, so the row at `x > L/2` is the row at
    /// `L − x` times the parities.
    pub(crate) fn interpolate(&self, x: f64, out: &mut [f64]) {
        let n = self.dinv.len();
        let len = self.basis.length();
        let mirrored = !self.parity.is_empty() && x > 0.5 * len;
        let (i, w) = self.table_weights(if mirrored { len - x } else { x });
        let rows = [
            &self.table[(i - 1) * n..i * n],
            &self.table[i * n..(i + 1) * n],
            &self.table[(i + 1) * n..(i + 2) * n],
            &self.table[(i + 2) * n..(i + 3) * n],
        ];
        combine4(w, rows, &mut out[..n]);
        if mirrored {
            for (o, p) in out[..n].iter_mut().zip(&self.parity) {
                *o *= p;
            }
        }
    }

    /// The residual contact wire flexibility at x from its table [m/N].
    pub(crate) fn residual_at(&self, x: f64) -> f64 {
        let (i, w) = self.table_weights(x);
        (0..4).map(|k| w[k] * self.residual_table[i - 1 + k]).sum()
    }
}
