//! The modal decomposition of the catenary (docs/model.md §3): `K φ = ω² B φ` with
//! `Φᵀ B Φ = I`, as the model computes it (B diagonal plus the steady arms' rank-one masses).
//! References: the definition itself, and the static response `K⁻¹f` by a direct Cholesky
//! solve. A backward-stable solver leaves a normwise residual
//! `‖Kφ − λBφ‖ / ((‖K‖ + λ‖B‖)·‖φ‖)` of a few ε·n; the bound 1e-10 allows the divide and
//! conquer's ~1e-11 (solver::dense) and catches a wrong vector (seen with nalgebra's
//! unblocked QR solver at 400 coordinates: 3e-4).

use ctsim::catenary::ritz::{assemble, RitzBasis};
use ctsim::catenary::{CatenaryModel, CatenaryParams, CatenaryStatics};
use ctsim::solver::dense;
use nalgebra::DMatrix;

/// Which eigen-solver path is checked.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Path {
    /// The whole problem at once.
    Full,
    /// Split into the symmetric and antisymmetric modes of the mirror image (the model's path
    /// for a catenary symmetric about its centre).
    Split,
}

fn check(spans: usize, terms: usize, path: Path) -> Vec<f64> {
    let p = CatenaryParams {
        spans,
        terms_per_span: terms,
        messenger_terms_per_span: terms,
        ..CatenaryParams::paper()
    };
    let basis = RitzBasis::new(&p);
    let lin = assemble(&basis, &p, CatenaryStatics::new(&p).messenger_sag);
    let k = &lin.wire_stiffness + &lin.dropper_stiffness;
    let n = k.nrows();
    let wire_mass = lin.wire_mass_diag();
    let mass = lin.mass_matrix();
    let arms = vec![lin.steady_arm_mass; lin.steady_arm_vectors.ncols()];
    let (lambda, phi) = match path {
        Path::Full => dense::generalized_symmetric_eigen_diagonal_mass(
            k.clone(),
            &wire_mass,
            &lin.steady_arm_vectors,
            &arms,
        ),
        Path::Split => {
            let mirror = basis.mirror();
            assert!(
                dense::commutes_with(&mirror, &k, &wire_mass, &lin.steady_arm_vectors, &arms),
                "the paper's catenary is symmetric about its centre"
            );
            let (lambda, phi, parity) = dense::generalized_symmetric_eigen_split(
                k.clone(),
                &wire_mass,
                &lin.steady_arm_vectors,
                &arms,
                &mirror,
            )
            .unwrap();
            // Each mode is its own mirror image, up to its parity, exactly.
            for (j, &pj) in parity.iter().enumerate() {
                let col = phi.column(j);
                for i in 0..n {
                    assert_eq!(
                        mirror.sign[i] * col[i],
                        pj * col[mirror.perm[i]],
                        "mode {j}, coordinate {i}"
                    );
                }
            }
            Ok((lambda, phi))
        }
    }
    .unwrap();
    assert!(lambda.windows(2).all(|w| w[0] <= w[1]), "ascending");
    assert!(
        lambda[0] > 0.0,
        "the catenary is fixed at its ends: K is positive definite"
    );
    // Normwise residuals, mode by mode.
    let kphi = dense::mul(dense::view(&k), dense::view(&phi));
    let mphi = dense::mul(dense::view(&mass), dense::view(&phi));
    let (norm_k, norm_m) = (k.norm(), mass.norm());
    let mut worst = (0.0f64, 0);
    for (j, &l) in lambda.iter().enumerate() {
        let r = (kphi.column(j) - l * mphi.column(j)).norm();
        let eta = r / ((norm_k + l * norm_m) * phi.column(j).norm());
        if eta > worst.0 {
            worst = (eta, j);
        }
    }
    assert!(
        worst.0 <= 1e-10,
        "{n} coordinates: mode {} (λ = {:e}) has a normwise residual {:e}",
        worst.1,
        lambda[worst.1],
        worst.0
    );
    // The static response through the modes, Φ Λ⁻¹ Φᵀ f, against a direct solve.
    let kk = k.clone().cholesky().expect("K positive definite");
    for x in [0.37 * basis.length(), 0.5 * basis.length() + 1.0] {
        let f = basis.contact_vector(x);
        let direct = kk.solve(&f);
        let mut eta = phi.tr_mul(&f);
        for (e, l) in eta.iter_mut().zip(&lambda) {
            *e /= l;
        }
        let modal = &phi * eta;
        let err = (&modal - &direct).amax() / direct.amax();
        assert!(
            err <= 1e-10,
            "{n} coordinates: static response at {x} m off by {err:e}"
        );
    }
    // Mass-orthonormality.
    let gram = dense::tr_mul(dense::view(&phi), dense::view(&mphi));
    let off = (gram - DMatrix::identity(n, n)).amax();
    assert!(off <= 1e-12, "{n} coordinates: ΦᵀBΦ − I = {off:e}");
    println!(
        "{n} coordinates, {path:?}: worst normwise residual {:e} (mode {}), ΦᵀBΦ − I {off:e}",
        worst.0, worst.1
    );
    lambda
}

/// Both paths give the same frequencies (the split's modes are exactly symmetric or
/// antisymmetric; the eigenvalues agree to rounding).
fn paths_agree(spans: usize, terms: usize) {
    let full = check(spans, terms, Path::Full);
    let split = check(spans, terms, Path::Split);
    assert_eq!(full.len(), split.len());
    for (j, (a, b)) in full.iter().zip(&split).enumerate() {
        assert!(
            (a - b).abs() <= 1e-11 * b.abs(),
            "mode {j}: λ = {a:e} (full) vs {b:e} (split)"
        );
    }
}

#[test]
fn modes_of_a_400_coordinate_catenary_are_accurate() {
    paths_agree(5, 40);
}

#[test]
fn modes_of_an_even_number_of_spans_are_accurate() {
    // Four spans: no middle span, every messenger term has a mirror partner.
    paths_agree(4, 30);
}

#[test]
fn modes_of_the_default_1200_coordinate_catenary_are_accurate() {
    paths_agree(5, 120);
}

#[test]
fn an_asymmetric_catenary_is_not_split() {
    // The droppers of the default moved 0.5 m to the right: no longer mirror-wise in the span.
    let mut p = CatenaryParams {
        spans: 3,
        terms_per_span: 20,
        messenger_terms_per_span: 20,
        ..CatenaryParams::paper()
    };
    for x in p.droppers.positions.iter_mut() {
        *x += 0.5;
    }
    let basis = RitzBasis::new(&p);
    let lin = assemble(&basis, &p, CatenaryStatics::new(&p).messenger_sag);
    let k = &lin.wire_stiffness + &lin.dropper_stiffness;
    let arms = vec![lin.steady_arm_mass; lin.steady_arm_vectors.ncols()];
    let mirror = basis.mirror();
    assert!(!dense::commutes_with(
        &mirror,
        &k,
        &lin.wire_mass_diag(),
        &lin.steady_arm_vectors,
        &arms
    ));
    let model = CatenaryModel::new(&p, 1e-4).unwrap();
    assert!(!model.mirror_symmetric());
    let symmetric = CatenaryModel::new(
        &CatenaryParams {
            spans: 3,
            terms_per_span: 20,
            messenger_terms_per_span: 20,
            ..CatenaryParams::paper()
        },
        1e-4,
    )
    .unwrap();
    assert!(symmetric.mirror_symmetric());
}
