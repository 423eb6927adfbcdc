//! The modal decomposition of the catenary (docs/model.md §3): `K φ = ω² B φ` with
//! `Φᵀ B Φ = I`, as the model computes it (B diagonal plus the steady arms' rank-one masses).
//! References: the definition itself, and the static response `K⁻¹f` by a direct Cholesky
//! solve. A backward-stable solver leaves a normwise residual
//! `‖Kφ − λBφ‖ / ((‖K‖ + λ‖B‖)·‖φ‖)` of a few ε·n; the bound 1e-10 allows the divide and
//! conquer's ~1e-11 (solver::dense) and catches a wrong vector (seen with nalgebra's
//! unblocked QR solver at 400 coordinates: 3e-4).

use ctsim::catenary::ritz::{assemble, RitzBasis};
use ctsim::catenary::{CatenaryParams, CatenaryStatics};
use ctsim::solver::dense;
use nalgebra::DMatrix;

fn check(spans: usize, terms: usize) {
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
    let (lambda, phi) = dense::generalized_symmetric_eigen_diagonal_mass(
        k.clone(),
        &wire_mass,
        &lin.steady_arm_vectors,
        &arms,
    )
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
}

#[test]
fn modes_of_a_400_coordinate_catenary_are_accurate() {
    check(5, 40);
}

#[test]
fn modes_of_the_default_1200_coordinate_catenary_are_accurate() {
    check(5, 120);
}
