//! The modal decomposition of the catenary (docs/model.md §3): `K φ = ω² B φ` with
//! `Φᵀ B Φ = I`. Reference: the definition itself. A backward-stable symmetric eigen-solver
//! leaves residuals `‖Kφ − λBφ‖` of the order of `ε·‖K‖·‖φ‖`; relative to `max(λ, 1)·‖φ‖` that
//! is ~1e-11 for the lowest modes of these matrices (eigenvalues from ~30 to ~6e5). The bound
//! 1e-8 leaves room for the Cholesky transformation and catches what was seen: a
//! divide-and-conquer solver with residuals of 1e-6 in the lowest modes at 1200 coordinates,
//! and an unblocked QR solver with one wrong vector (residual 5) at 400.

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
    let (lambda, phi) = dense::generalized_symmetric_eigen(k.clone(), &lin.mass).unwrap();
    assert!(lambda.windows(2).all(|w| w[0] <= w[1]), "ascending");
    assert!(
        lambda[0] > 0.0,
        "the catenary is fixed at its ends: K is positive definite"
    );
    // Residuals, mode by mode.
    let kphi = dense::mul(dense::view(&k), dense::view(&phi));
    let mphi = dense::mul(dense::view(&lin.mass), dense::view(&phi));
    let mut worst = (0.0f64, 0);
    for j in 0..n {
        let r = (kphi.column(j) - lambda[j] * mphi.column(j)).norm();
        let rel = r / (lambda[j].max(1.0) * phi.column(j).norm());
        if rel > worst.0 {
            worst = (rel, j);
        }
    }
    assert!(
        worst.0 <= 1e-8,
        "{n} coordinates: mode {} (λ = {:e}) has a relative residual {:e}",
        worst.1,
        lambda[worst.1],
        worst.0
    );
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
