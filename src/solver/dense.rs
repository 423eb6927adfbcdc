//! Large dense linear algebra, by faer: the generalised symmetric eigenproblem of the catenary
//! and the products of its modal matrix.
//!
//! nalgebra stays the crate of the small fixed-size algebra (the 10-DOF units, 2×2 blocks);
//! its dense `SymmetricEigen`, triangular solves and `tr_mul` are unblocked and single-threaded,
//! which made the 1200-coordinate catenary take seconds (docs/architecture.md, "Performance").
//! faer's blocked, vectorised and parallel kernels do the same work in a fraction of that. The
//! matrices stay nalgebra's `DMatrix` (column-major, like faer's `Mat`), so the data is viewed
//! in place, not converted, and only the results are copied once.

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef};
use nalgebra::DMatrix;

/// Why a dense decomposition failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum DenseError {
    /// The mass matrix has no Cholesky factor.
    #[error("the mass matrix is not positive definite")]
    MassNotPositiveDefinite,
    /// The eigenvalue iteration did not converge.
    #[error("the symmetric eigenvalue iteration did not converge")]
    NoConvergence,
}

/// faer's view of a nalgebra matrix (both column-major with a unit row stride).
pub fn view(a: &DMatrix<f64>) -> MatRef<'_, f64> {
    MatRef::from_column_major_slice(a.as_slice(), a.nrows(), a.ncols())
}

/// faer's mutable view of a nalgebra matrix.
pub fn view_mut(a: &mut DMatrix<f64>) -> MatMut<'_, f64> {
    let (r, c) = a.shape();
    MatMut::from_column_major_slice_mut(a.as_mut_slice(), r, c)
}

/// The parallelism of the large products: faer's global setting (all cores through rayon).
fn par() -> faer::Par {
    faer::get_global_parallelism()
}

/// `aᵀ · b` (a: k × m, b: k × n; the result m × n).
pub fn tr_mul(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> DMatrix<f64> {
    tr_mul_with(a, b, par())
}

/// [`tr_mul`] on the calling thread alone (no worker threads of the global pool): for a
/// thread that must not take the cores of the others, e.g. the recorder's.
pub fn tr_mul_here(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> DMatrix<f64> {
    tr_mul_with(a, b, faer::Par::Seq)
}

fn tr_mul_with(a: MatRef<'_, f64>, b: MatRef<'_, f64>, par: faer::Par) -> DMatrix<f64> {
    assert_eq!(a.nrows(), b.nrows(), "tr_mul: inner dimensions differ");
    let mut out = DMatrix::zeros(a.ncols(), b.ncols());
    matmul(
        view_mut(&mut out),
        Accum::Replace,
        a.transpose(),
        b,
        1.0,
        par,
    );
    out
}

/// `aᵀ · b` into `out`, column-major `a.ncols() × b.ncols()`.
pub fn tr_mul_into(a: MatRef<'_, f64>, b: MatRef<'_, f64>, out: &mut [f64]) {
    assert_eq!(a.nrows(), b.nrows(), "tr_mul_into: inner dimensions differ");
    let out = MatMut::from_column_major_slice_mut(out, a.ncols(), b.ncols());
    matmul(out, Accum::Replace, a.transpose(), b, 1.0, par());
}

/// `a · b` (a: m × k, b: k × n).
pub fn mul(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> DMatrix<f64> {
    assert_eq!(a.ncols(), b.nrows(), "mul: inner dimensions differ");
    let mut out = DMatrix::zeros(a.nrows(), b.ncols());
    matmul(view_mut(&mut out), Accum::Replace, a, b, 1.0, par());
    out
}

/// `a += V diag(w) Vᵀ` for the columns of `v` (n × m) and weights `w` (m): m rank-one updates
/// by one matrix product (m rank-one updates one by one cost m passes over `a`).
pub fn add_weighted_outer(a: &mut DMatrix<f64>, v: &DMatrix<f64>, w: &[f64]) {
    assert_eq!(
        v.ncols(),
        w.len(),
        "add_weighted_outer: one weight per column"
    );
    assert!(a.is_square() && a.nrows() == v.nrows());
    if w.is_empty() {
        return;
    }
    let mut vw = v.clone();
    for (mut col, &wj) in vw.column_iter_mut().zip(w) {
        col *= wj;
    }
    matmul(
        view_mut(a),
        Accum::Add,
        view(&vw),
        view(v).transpose(),
        1.0,
        par(),
    );
}

/// Makes `a` exactly symmetric by copying its lower triangle onto the upper one.
///
/// In tiles of [`MIRROR_TILE`]²: entry by entry, the copy reads the lower triangle along its
/// rows, a stride of n in the column-major storage, one cache line per value; a tile's rows
/// fit in the first-level cache, so each line is read once for the whole tile (at 2400
/// coordinates 8.5 ms against 18 ms entry by entry).
pub fn mirror_lower(a: &mut DMatrix<f64>) {
    assert!(a.is_square(), "mirror_lower: the matrix is not square");
    let n = a.nrows();
    let s = a.as_mut_slice();
    for jt in (0..n).step_by(MIRROR_TILE) {
        for it in (0..=jt).step_by(MIRROR_TILE) {
            for j in jt..(jt + MIRROR_TILE).min(n) {
                for i in it..(it + MIRROR_TILE).min(j) {
                    s[i + j * n] = s[j + i * n];
                }
            }
        }
    }
}

/// The tile of [`mirror_lower`]: 32 columns of 32 values are 8 kB.
const MIRROR_TILE: usize = 32;

/// The symmetric eigenproblem `A = U Λ Uᵀ` (lower triangle of `a` read): eigenvalues ascending,
/// eigenvectors orthonormal. faer's blocked tridiagonalisation and divide and conquer (parallel,
/// its work in matrix products).
///
/// Its vectors are less clean than the QR algorithm's: on the catenary's matrices (eigenvalues
/// over four decades) the lowest modes carry components of the highest of ~1e-10, a normwise
/// residual `‖Aφ − λφ‖/‖A‖` of ~7e-11 against ~1e-13, harmless for the dynamics (the contact
/// force of the default scenario agrees with the QR algorithm's to 2e-11). The QR algorithm
/// applies its rotations on one core: 22 s at 2400 coordinates. `tests/catenary_modes.rs`
/// bounds the residuals.
pub fn symmetric_eigen(a: &DMatrix<f64>) -> Result<(Vec<f64>, DMatrix<f64>), DenseError> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::evd::{self, ComputeEigenvectors, SelfAdjointEvdParams};
    let n = a.nrows();
    let params: faer::Spec<SelfAdjointEvdParams, f64> = Default::default();
    let mut s = faer::diag::Diag::<f64>::zeros(n);
    let mut u = DMatrix::zeros(n, n);
    let mut buffer = MemBuffer::new(evd::self_adjoint_evd_scratch::<f64>(
        n,
        ComputeEigenvectors::Yes,
        par(),
        params,
    ));
    evd::self_adjoint_evd(
        view(a),
        s.as_mut(),
        Some(view_mut(&mut u)),
        par(),
        MemStack::new(&mut buffer),
        params,
    )
    .map_err(|_| DenseError::NoConvergence)?;
    Ok((s.column_vector().iter().copied().collect(), u))
}

/// The generalised symmetric eigenproblem `K φ = λ M φ` for a mass matrix that is diagonal
/// plus low rank, `M = diag(d) + V diag(w) Vᵀ` (`d > 0`, `w ≥ 0`, V: n × r with r ≪ n), as
/// the catenary's is (the wires' sine bases are orthogonal; the steady arms' lumped masses add
/// one rank each): the eigenvalues ascending, the eigenvectors as columns normalised to
/// `Φᵀ M Φ = I` (so that `Φᵀ K Φ = diag(λ)`). Only the lower triangle of `K` is read; `K` is
/// taken by value as the workspace (at 4800 coordinates a square matrix is 184 MB).
///
/// The factor of `M` is then known in closed form: with `W = diag(d)^-½ V diag(w)^½ = Q Σ Rᵀ`
/// (from the r × r eigenproblem of `WᵀW`), `M = G Gᵀ`, `G = diag(d)^½ (I + Q Σ² Qᵀ)^½` and
/// `(I + Q Σ² Qᵀ)^-½ = I + Q C Qᵀ`, `C = (1 + Σ²)^-½ − 1`. So `A = G⁻¹ K G⁻ᵀ` and
/// `Φ = G⁻ᵀ U` cost O(n²·r) instead of three triangular solves with n right-hand sides
/// (O(n³) each); only the eigen-solver is O(n³).
pub fn generalized_symmetric_eigen_diagonal_mass(
    k: DMatrix<f64>,
    d: &[f64],
    v: &DMatrix<f64>,
    w: &[f64],
) -> Result<(Vec<f64>, DMatrix<f64>), DenseError> {
    let n = k.nrows();
    assert!(k.is_square() && d.len() == n && v.nrows() == n && v.ncols() == w.len());
    if !d.iter().all(|&x| x > 0.0 && x.is_finite()) || !w.iter().all(|&x| x >= 0.0) {
        return Err(DenseError::MassNotPositiveDefinite);
    }
    let s: Vec<f64> = d.iter().map(|x| 1.0 / x.sqrt()).collect();
    // K' = D^-½ K D^-½ (the full square, from the lower triangle).
    let mut a = k;
    mirror_lower(&mut a);
    for j in 0..n {
        for i in 0..n {
            a[(i, j)] *= s[i] * s[j];
        }
    }
    // W = D^-½ V diag(w)^½ and its orthonormal range Q with the factors C.
    let mut wm = v.clone();
    for (j, mut col) in wm.column_iter_mut().enumerate() {
        let sw = w[j].sqrt();
        for (i, x) in col.iter_mut().enumerate() {
            *x *= s[i] * sw;
        }
    }
    let (mut q, mut c) = (DMatrix::zeros(n, 0), Vec::new());
    if !w.is_empty() {
        let small = nalgebra::SymmetricEigen::new(wm.transpose() * &wm);
        let scale = small.eigenvalues.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let keep: Vec<usize> = (0..w.len())
            .filter(|&j| small.eigenvalues[j] > 1e-14 * scale.max(f64::MIN_POSITIVE))
            .collect();
        q = DMatrix::zeros(n, keep.len());
        for (jj, &j) in keep.iter().enumerate() {
            let sigma2 = small.eigenvalues[j];
            let col = &wm * small.eigenvectors.column(j) / sigma2.sqrt();
            q.set_column(jj, &col);
            c.push(1.0 / (1.0 + sigma2).sqrt() - 1.0);
        }
    }
    if !c.is_empty() {
        // A = (I + QCQᵀ) K' (I + QCQᵀ) = K' + Q C Pᵀ + P C Qᵀ + Q (C T C) Qᵀ, P = K'Q, T = QᵀP.
        let p = mul(view(&a), view(&q));
        let t = tr_mul(view(&q), view(&p));
        let mut qc = q.clone();
        for (j, mut col) in qc.column_iter_mut().enumerate() {
            col *= c[j];
        }
        let ctc = DMatrix::from_fn(c.len(), c.len(), |i, j| c[i] * t[(i, j)] * c[j]);
        let par = par();
        matmul(
            view_mut(&mut a),
            Accum::Add,
            view(&qc),
            view(&p).transpose(),
            1.0,
            par,
        );
        matmul(
            view_mut(&mut a),
            Accum::Add,
            view(&p),
            view(&qc).transpose(),
            1.0,
            par,
        );
        let qctc = mul(view(&q), view(&ctc));
        matmul(
            view_mut(&mut a),
            Accum::Add,
            view(&qctc),
            view(&q).transpose(),
            1.0,
            par,
        );
    }
    let (lambda, mut phi) = symmetric_eigen(&a)?;
    drop(a);
    // Φ = D^-½ (U + Q C (Qᵀ U)).
    if !c.is_empty() {
        let mut qtu = tr_mul(view(&q), view(&phi));
        for (i, mut row) in qtu.row_iter_mut().enumerate() {
            row *= c[i];
        }
        matmul(
            view_mut(&mut phi),
            Accum::Add,
            view(&q),
            view(&qtu),
            1.0,
            par(),
        );
    }
    for j in 0..n {
        for i in 0..n {
            phi[(i, j)] *= s[i];
        }
    }
    Ok((lambda, phi))
}

/// An orthogonal involution given as a signed permutation, `P e_i = sign[i]·e_{perm[i]}`
/// (`perm[perm[i]] = i`, `sign[perm[i]] = sign[i] = ±1`): a symmetry of the coordinates, such
/// as the catenary's mirror image about the section's centre (docs/model.md §3.5).
#[derive(Debug, Clone, PartialEq)]
pub struct SignedPermutation {
    /// Where each coordinate goes.
    pub perm: Vec<usize>,
    /// With which sign.
    pub sign: Vec<f64>,
}

impl SignedPermutation {
    /// Checks that `perm` and `sign` describe an involution of `n` coordinates.
    pub fn new(perm: Vec<usize>, sign: Vec<f64>) -> Self {
        let n = perm.len();
        assert_eq!(sign.len(), n, "SignedPermutation: one sign per coordinate");
        for i in 0..n {
            let j = perm[i];
            assert!(
                j < n && perm[j] == i,
                "SignedPermutation: not an involution at {i}"
            );
            assert!(
                sign[i].abs() == 1.0 && sign[j] == sign[i],
                "SignedPermutation: signs must be ±1 and equal on each pair ({i}, {j})"
            );
        }
        Self { perm, sign }
    }

    /// Number of coordinates.
    pub fn len(&self) -> usize {
        self.perm.len()
    }

    /// Whether it acts on no coordinates.
    pub fn is_empty(&self) -> bool {
        self.perm.is_empty()
    }

    /// Orthonormal bases of its two eigenspaces (P b = +b, the symmetric one, and P b = −b),
    /// each vector given by its one or two non-zero entries `(index, value)`.
    fn eigenspaces(&self) -> [Vec<Vec<(usize, f64)>>; 2] {
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let (mut even, mut odd) = (Vec::new(), Vec::new());
        for i in 0..self.len() {
            let (j, s) = (self.perm[i], self.sign[i]);
            if j == i {
                if s > 0.0 {
                    even.push(vec![(i, 1.0)]);
                } else {
                    odd.push(vec![(i, 1.0)]);
                }
            } else if i < j {
                even.push(vec![(i, h), (j, s * h)]);
                odd.push(vec![(i, h), (j, -s * h)]);
            }
        }
        [even, odd]
    }
}

/// Relative size, per coordinate, of the part of `K`, `M` that does not commute with a
/// symmetry below which the symmetry is taken as exact (the tolerance is this times n). The
/// rounding of a sine basis grows with its highest argument: `sin(kθ)` for k up to n is
/// off by ~ε·kθ, 1.1e-12 for 1200 contact wire terms; a physical asymmetry (a dropper 1 mm off
/// its mirror position) leaves ~1e-5 at any size.
pub const SYMMETRY_TOLERANCE: f64 = 1e-13;

/// Whether `PᵀKP = K` and `PᵀMP = M` for `M = diag(d) + V diag(w) Vᵀ` to
/// n·[`SYMMETRY_TOLERANCE`] of their largest entries (`K` full, both triangles read). O(n²).
pub fn commutes_with(
    p: &SignedPermutation,
    k: &DMatrix<f64>,
    d: &[f64],
    v: &DMatrix<f64>,
    w: &[f64],
) -> bool {
    let n = k.nrows();
    if p.len() != n || d.len() != n || v.nrows() != n {
        return false;
    }
    let tol = SYMMETRY_TOLERANCE * n as f64;
    let tol_k = tol * k.amax();
    for j in 0..n {
        let (pj, sj) = (p.perm[j], p.sign[j]);
        for i in 0..n {
            let mirrored = k[(p.perm[i], pj)] * p.sign[i] * sj;
            if (mirrored - k[(i, j)]).abs() > tol_k {
                return false;
            }
        }
    }
    let dmax = d.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if (0..n).any(|i| (d[p.perm[i]] - d[i]).abs() > tol * dmax) {
        return false;
    }
    // V diag(w) Vᵀ commutes with P when P maps every column of V onto a column of the same
    // weight (the steady arms: the mirror image of an arm is an arm). A V that is symmetric
    // only as a whole (mixed columns) is not recognised: the caller then solves the full
    // problem, which is right too.
    let r = w.len();
    let mut pv = vec![0.0; n];
    for c in 0..r {
        for i in 0..n {
            pv[p.perm[i]] = p.sign[i] * v[(i, c)];
        }
        let norm = v.column(c).amax();
        let found = (0..r)
            .any(|c2| w[c2] == w[c] && (0..n).all(|i| (pv[i] - v[(i, c2)]).abs() <= tol * norm));
        if !found {
            return false;
        }
    }
    true
}

/// [`generalized_symmetric_eigen_diagonal_mass`] for a problem with a symmetry `P`
/// (`PᵀKP = K`, `PᵀMP = M`, checked by the caller with [`commutes_with`]): `K` and `M` do not
/// couple the two eigenspaces of `P`, so the problem splits into two of about half the size,
/// solved separately (a quarter of the O(n³) work in all) and merged in ascending order of
/// the eigenvalues. Each mode is then exactly symmetric or antisymmetric. The parts of `K`
/// and `M` that couple the eigenspaces (rounding) are dropped; their effect on the
/// eigenvalues is of second order in them. Returns the eigenvalues, the modes and each mode's
/// parity: +1 for a symmetric mode (`Pφ = φ`), −1 for an antisymmetric one.
#[allow(clippy::type_complexity)]
pub fn generalized_symmetric_eigen_split(
    mut k: DMatrix<f64>,
    d: &[f64],
    v: &DMatrix<f64>,
    w: &[f64],
    p: &SignedPermutation,
) -> Result<(Vec<f64>, DMatrix<f64>, Vec<f64>), DenseError> {
    let n = k.nrows();
    assert!(k.is_square() && d.len() == n && v.nrows() == n && p.len() == n);
    mirror_lower(&mut k);
    let spaces = p.eigenspaces();
    // The two halves are independent: they are solved side by side on the worker pool, each
    // with the parallelism it has alone (`par()`), so each is computed exactly as it would be
    // after the other: the same modes bit for bit, sooner on two cores (the eigen-solver alone
    // keeps the second core only partly busy at these sizes: the EN 50318 model's two halves
    // took 0.43 s side by side against 0.52 s one after the other).
    let half = |basis: &Vec<Vec<(usize, f64)>>| {
        let m = basis.len();
        if m == 0 {
            return Ok((Vec::new(), DMatrix::zeros(0, 0)));
        }
        // The block Bᵀ K B, its diagonal mass Bᵀ diag(d) B and low-rank factor Bᵀ V.
        let kb = DMatrix::from_fn(m, m, |a, b| {
            let mut sum = 0.0;
            for &(i, ci) in &basis[a] {
                for &(j, cj) in &basis[b] {
                    sum += ci * cj * k[(i, j)];
                }
            }
            sum
        });
        let db: Vec<f64> = basis
            .iter()
            .map(|b| b.iter().map(|&(i, c)| c * c * d[i]).sum())
            .collect();
        let vb = DMatrix::from_fn(m, v.ncols(), |a, c| {
            basis[a].iter().map(|&(i, ci)| ci * v[(i, c)]).sum()
        });
        generalized_symmetric_eigen_diagonal_mass(kb, &db, &vb, w)
    };
    let (even, odd) = rayon::join(|| half(&spaces[0]), || half(&spaces[1]));
    let blocks = [even?, odd?];
    drop(k);
    // Merge ascending (ties: the symmetric space first), each mode back in full coordinates.
    let mut order: Vec<(f64, usize, usize)> = blocks
        .iter()
        .enumerate()
        .flat_map(|(s, (lambda, _))| lambda.iter().enumerate().map(move |(j, &l)| (l, s, j)))
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let mut phi = DMatrix::zeros(n, n);
    let mut lambda = Vec::with_capacity(n);
    let mut parity = Vec::with_capacity(n);
    for (col, &(l, s, j)) in order.iter().enumerate() {
        lambda.push(l);
        parity.push(if s == 0 { 1.0 } else { -1.0 });
        let src = blocks[s].1.column(j);
        let mut dst = phi.column_mut(col);
        for (a, b) in spaces[s].iter().enumerate() {
            for &(i, c) in b {
                dst[i] += c * src[a];
            }
        }
    }
    Ok((lambda, phi, parity))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mirror_lower_copies_the_lower_triangle_onto_the_upper_one() {
        for n in [0usize, 1, 31, 32, 33, 100] {
            let a = DMatrix::from_fn(n, n, |i, j| (i * 1000 + j) as f64);
            let mut m = a.clone();
            mirror_lower(&mut m);
            for j in 0..n {
                for i in 0..n {
                    let expected = if i <= j { a[(j, i)] } else { a[(i, j)] };
                    assert_eq!(m[(i, j)], expected, "n {n}, ({i}, {j})");
                }
            }
        }
    }

    /// The general problem `K φ = λ M φ` through the Cholesky factor `M = L Lᵀ` (`A = L⁻¹ K L⁻ᵀ`,
    /// `Φ = L⁻ᵀ U`): the reference the low-rank path is checked against.
    fn generalized_symmetric_eigen(
        k: DMatrix<f64>,
        m: &DMatrix<f64>,
    ) -> Result<(Vec<f64>, DMatrix<f64>), DenseError> {
        let n = k.nrows();
        assert!(
            k.is_square() && m.shape() == (n, n),
            "generalized_symmetric_eigen: K and M must be square of one size"
        );
        let llt = view(m)
            .llt(faer::Side::Lower)
            .map_err(|_| DenseError::MassNotPositiveDefinite)?;
        let l = llt.L();
        // X = L⁻¹ K (K symmetric: its full square from the lower triangle), then A = L⁻¹ Xᵀ.
        let mut x = k;
        mirror_lower(&mut x);
        l.solve_lower_triangular_in_place(view_mut(&mut x));
        x.transpose_mut();
        l.solve_lower_triangular_in_place(view_mut(&mut x));
        let a = x; // symmetric up to rounding; the eigen-solver reads its lower triangle
        let (lambda, mut phi) = symmetric_eigen(&a)?;
        drop(a);
        l.transpose()
            .solve_upper_triangular_in_place(view_mut(&mut phi));
        Ok((lambda, phi))
    }

    fn spd(n: usize, seed: u64, diag: f64) -> DMatrix<f64> {
        // A deterministic pseudo-random symmetric positive definite matrix.
        let mut s = seed;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let b = DMatrix::from_fn(n, n, |_, _| next());
        &b * b.transpose() + DMatrix::identity(n, n) * diag
    }

    /// The product on the calling thread is the parallel one, bit for bit (each entry is one
    /// thread's sum in the same order), at the size of the EN 50318 section's wire sampler
    /// (2400 coordinates, 301 sample points).
    #[test]
    fn the_product_here_is_the_parallel_one_bit_for_bit() {
        let mut s = 11u64;
        let mut next = move |_: usize, _: usize| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let a = DMatrix::from_fn(2400, 2400, &mut next);
        let b = DMatrix::from_fn(2400, 301, &mut next);
        let par = tr_mul(view(&a), view(&b));
        let here = tr_mul_here(view(&a), view(&b));
        assert_eq!(par.shape(), (2400, 301));
        assert!(par
            .iter()
            .zip(here.iter())
            .all(|(x, y)| x.to_bits() == y.to_bits()));
    }

    #[test]
    fn generalized_eigen_diagonalises_both_matrices() {
        let n = 97;
        let k = spd(n, 1, 0.5);
        let m = spd(n, 2, 3.0);
        let (lambda, phi) = generalized_symmetric_eigen(k.clone(), &m).unwrap();
        let mm = phi.transpose() * &m * &phi;
        let kk = phi.transpose() * &k * &phi;
        let scale = lambda.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
        for i in 0..n {
            for j in 0..n {
                let id = if i == j { 1.0 } else { 0.0 };
                assert!((mm[(i, j)] - id).abs() < 1e-12, "M-orthonormal at {i},{j}");
                let d = if i == j { lambda[i] } else { 0.0 };
                assert!(
                    (kk[(i, j)] - d).abs() < 1e-12 * scale,
                    "K-diagonal at {i},{j}"
                );
            }
        }
        assert!(lambda.windows(2).all(|w| w[0] <= w[1]), "ascending");
    }

    #[test]
    fn generalized_eigen_matches_nalgebra_on_the_eigenvalues() {
        let n = 40;
        let k = spd(n, 3, 1.0);
        let m = DMatrix::from_diagonal(&nalgebra::DVector::from_fn(n, |i, _| 1.0 + i as f64));
        let (lambda, _) = generalized_symmetric_eigen(k.clone(), &m).unwrap();
        // With a diagonal M the problem is D^-1/2 K D^-1/2.
        let d = DMatrix::from_diagonal(&nalgebra::DVector::from_fn(n, |i, _| {
            1.0 / (1.0 + i as f64).sqrt()
        }));
        let mut reference: Vec<f64> = nalgebra::SymmetricEigen::new(&d * &k * &d)
            .eigenvalues
            .iter()
            .copied()
            .collect();
        reference.sort_by(f64::total_cmp);
        for (a, b) in lambda.iter().zip(&reference) {
            assert!((a - b).abs() < 1e-12 * b.abs().max(1.0), "{a} vs {b}");
        }
    }

    #[test]
    fn products_match_nalgebra() {
        let a = spd(33, 4, 0.0).columns(0, 20).into_owned();
        let b = spd(33, 5, 0.0).columns(0, 7).into_owned();
        let p = tr_mul(view(&a), view(&b));
        assert!((p - a.transpose() * &b).amax() < 1e-13);
        let c = spd(20, 6, 0.0);
        let q = mul(view(&c), view(&a.transpose()));
        assert!((q - &c * a.transpose()).amax() < 1e-13);
    }

    #[test]
    fn weighted_outer_products_match_rank_one_updates() {
        let v = spd(25, 7, 0.0).columns(0, 6).into_owned();
        let w = [1.0, -2.0, 0.5, 3.0, 0.0, 1e3];
        let mut a = spd(25, 8, 1.0);
        let mut reference = a.clone();
        for (j, &wj) in w.iter().enumerate() {
            reference += wj * v.column(j) * v.column(j).transpose();
        }
        add_weighted_outer(&mut a, &v, &w);
        assert!((&a - &reference).amax() < 1e-12 * reference.amax());
        mirror_lower(&mut a);
        assert_eq!(a, a.transpose());
    }

    #[test]
    fn diagonal_plus_low_rank_mass_gives_the_general_solution() {
        let n = 80;
        let k = spd(n, 9, 1.0);
        let d: Vec<f64> = (0..n).map(|i| 1.0 + (i % 7) as f64).collect();
        let v = spd(n, 10, 0.0).columns(0, 3).into_owned();
        let w = [0.5, 2.0, 0.0];
        let mut m = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(d.clone()));
        add_weighted_outer(&mut m, &v, &w);
        mirror_lower(&mut m);
        let (l1, p1) = generalized_symmetric_eigen(k.clone(), &m).unwrap();
        let (l2, p2) = generalized_symmetric_eigen_diagonal_mass(k.clone(), &d, &v, &w).unwrap();
        for (a, b) in l1.iter().zip(&l2) {
            assert!((a - b).abs() < 1e-11 * b.abs(), "{a} vs {b}");
        }
        // Φᵀ M Φ = I and Φᵀ K Φ = Λ for the low-rank path too.
        let mm = p2.transpose() * &m * &p2;
        let kk = p2.transpose() * &k * &p2;
        let scale = l2[n - 1];
        for i in 0..n {
            for j in 0..n {
                let id = if i == j { 1.0 } else { 0.0 };
                assert!((mm[(i, j)] - id).abs() < 1e-12, "M at {i},{j}");
                let dg = if i == j { l2[i] } else { 0.0 };
                assert!((kk[(i, j)] - dg).abs() < 1e-12 * scale, "K at {i},{j}");
            }
        }
        // Same modes up to sign (distinct eigenvalues here).
        for j in 0..n {
            let sign = p1.column(j).dot(&(&m * p2.column(j))).signum();
            assert!(
                (p1.column(j) - sign * p2.column(j)).amax() < 1e-9,
                "mode {j}"
            );
        }
    }

    #[test]
    fn diagonal_mass_without_low_rank_part() {
        let n = 30;
        let k = spd(n, 11, 1.0);
        let d: Vec<f64> = (0..n).map(|i| 2.0 + i as f64).collect();
        let m = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(d.clone()));
        let (l1, _) = generalized_symmetric_eigen(k.clone(), &m).unwrap();
        let (l2, _) =
            generalized_symmetric_eigen_diagonal_mass(k, &d, &DMatrix::zeros(n, 0), &[]).unwrap();
        for (a, b) in l1.iter().zip(&l2) {
            assert!((a - b).abs() < 1e-12 * b.abs(), "{a} vs {b}");
        }
    }

    #[test]
    fn a_mass_matrix_that_is_not_positive_definite_is_an_error() {
        let k = DMatrix::identity(3, 3);
        let m = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, -1.0, 1.0]));
        assert_eq!(
            generalized_symmetric_eigen(k.clone(), &m).unwrap_err(),
            DenseError::MassNotPositiveDefinite
        );
    }
}
