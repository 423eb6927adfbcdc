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
use faer::{Accum, MatMut, MatRef, Side};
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
    assert_eq!(a.nrows(), b.nrows(), "tr_mul: inner dimensions differ");
    let mut out = DMatrix::zeros(a.ncols(), b.ncols());
    matmul(
        view_mut(&mut out),
        Accum::Replace,
        a.transpose(),
        b,
        1.0,
        par(),
    );
    out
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
pub fn mirror_lower(a: &mut DMatrix<f64>) {
    let n = a.nrows();
    for j in 0..n {
        for i in 0..j {
            a[(i, j)] = a[(j, i)];
        }
    }
}

/// The symmetric eigenproblem `A = U Λ Uᵀ` (lower triangle of `a` read): eigenvalues ascending,
/// eigenvectors orthonormal.
///
/// faer's blocked tridiagonalisation, then the implicit QR algorithm on the tridiagonal matrix.
/// Not faer's default divide and conquer: on the catenary's matrices (eigenvalues spread over
/// four decades, clusters of near-equal messenger modes of equal spans) its eigenvectors of the
/// lowest modes had residuals `‖Aφ − λφ‖` up to 1e-6 relative, 500 times those of the QR
/// algorithm, and the contact force of the default scenario moved by 1e-5 relative; the QR
/// algorithm costs some 30 % more here. `tests/catenary_modes.rs` checks the residuals.
pub fn symmetric_eigen(a: &DMatrix<f64>) -> Result<(Vec<f64>, DMatrix<f64>), DenseError> {
    // A recursion threshold above any size: the QR algorithm at every size.
    let recursion_threshold = usize::MAX;
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::evd::{self, ComputeEigenvectors, SelfAdjointEvdParams};
    let n = a.nrows();
    let mut params: faer::Spec<SelfAdjointEvdParams, f64> = Default::default();
    params.recursion_threshold = recursion_threshold;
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

/// The generalised symmetric eigenproblem `K φ = λ M φ` with `M` symmetric positive definite:
/// the eigenvalues in ascending order and the eigenvectors as columns, normalised to
/// `Φᵀ M Φ = I` (so that `Φᵀ K Φ = diag(λ)`).
///
/// By the Cholesky factor `M = L Lᵀ`: the standard problem `A = L⁻¹ K L⁻ᵀ`, `A = U Λ Uᵀ`,
/// `Φ = L⁻ᵀ U`. Only the lower triangles of `K` and `M` are read; `K` is taken by value as the
/// workspace (at 4800 coordinates each square matrix is 184 MB).
pub fn generalized_symmetric_eigen(
    k: DMatrix<f64>,
    m: &DMatrix<f64>,
) -> Result<(Vec<f64>, DMatrix<f64>), DenseError> {
    let n = k.nrows();
    assert!(
        k.is_square() && m.shape() == (n, n),
        "generalized_symmetric_eigen: K and M must be square of one size"
    );
    let llt = view(m)
        .llt(Side::Lower)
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

#[cfg(test)]
mod tests {
    use super::*;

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
    fn a_mass_matrix_that_is_not_positive_definite_is_an_error() {
        let k = DMatrix::identity(3, 3);
        let m = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, -1.0, 1.0]));
        assert_eq!(
            generalized_symmetric_eigen(k.clone(), &m).unwrap_err(),
            DenseError::MassNotPositiveDefinite
        );
    }
}
