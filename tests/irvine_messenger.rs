//! Reference: H. M. Irvine, *Cable Structures*, MIT Press 1981, §3.3 (linear theory of the
//! in-plane vibrations of a suspended cable with small sag): the symmetric in-plane modes of a
//! cable of span l, horizontal tension H, mass ρ, sag f and axial stiffness EA satisfy
//! `tan(ϖ/2) = ϖ/2 − (4/λ²)(ϖ/2)³`, `ϖ = ωl/√(H/ρ)`, with Irvine's parameter
//! `λ² = (8f/l)²·l/(H·L_e/EA)`, `L_e ≈ l(1 + 8(f/l)²)`; the antisymmetric modes are those of the
//! taut string (no tension increment).
//!
//! What is checked: the messenger wire of Table 2 over one span, loaded by its own weight only
//! (no droppers, so its sag is ρ_m·g·l²/(8H) = 0.295 m and λ² = 1.16), inside the full model:
//! the model's spectrum contains Irvine's first symmetric frequency (1.066 Hz, 4.7 % above the
//! taut-string value 1.019 Hz, which must be absent) to 1e-5 relative, and the first
//! antisymmetric one (2·c/(2l)) exactly. This verifies the tension-increment term that couples
//! the spans in the multispan messenger. The Ritz error of the symmetric mode falls like 1/N³
//! (the rank-one term's coefficients decay like 1/j), so 60 terms are ample.

use ctsim::catenary::{CatenaryPantographs, CatenaryParams, Droppers, SteadyArm};
use ctsim::constants::GRAVITY;

fn irvine_first_symmetric(lambda2: f64) -> f64 {
    let f = |w: f64| (w / 2.0).tan() - w / 2.0 + 4.0 / lambda2 * (w / 2.0).powi(3);
    // The first root above π: scan for a sign change (skipping the pole of tan at 3π), bisect.
    let (mut a, mut b) = (std::f64::consts::PI + 1e-9, std::f64::consts::PI + 1e-9);
    let mut fa = f(a);
    for i in 1..200_000 {
        b = std::f64::consts::PI * (1.0 + 2.0 * i as f64 / 200_000.0);
        let fb = f(b);
        if fa * fb < 0.0 && fb.abs() < 1e3 {
            break;
        }
        a = b;
        fa = fb;
    }
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if f(a) * f(m) <= 0.0 {
            b = m;
        } else {
            a = m;
        }
    }
    0.5 * (a + b)
}

#[test]
fn messenger_symmetric_mode_follows_irvine() {
    let p = CatenaryParams {
        spans: 1,
        terms_per_span: 60,
        messenger_terms_per_span: 60,
        droppers: Droppers {
            positions: vec![],
            ..Droppers::default()
        },
        steady_arm: SteadyArm {
            mass: 0.0,
            stiffness: 0.0,
        },
        ..CatenaryParams::default()
    };
    let m = CatenaryPantographs::new(&p, &[], 0.0, 1e-4).unwrap();
    let (rho, h, l) = (
        p.messenger.mass_per_length,
        p.messenger.tension,
        p.span_length,
    );
    let sag = m.model().statics().messenger_sag;
    assert!((sag - rho * GRAVITY * l * l / (8.0 * h)).abs() < 1e-12);
    let le = l * (1.0 + 8.0 * (sag / l).powi(2));
    let lambda2 = (8.0 * sag / l).powi(2) * l * p.messenger_axial_stiffness / (h * le);
    let c = (h / rho).sqrt();
    let f_sym = irvine_first_symmetric(lambda2) * c / (2.0 * std::f64::consts::PI * l);
    let f_string = c / (2.0 * l);
    let f_anti = 2.0 * c / (2.0 * l);
    let freqs = m
        .model()
        .natural_frequencies()
        .expect("a Ritz model has modes");
    let nearest = |x: f64| {
        freqs
            .iter()
            .map(|v| (v - x).abs() / x)
            .fold(f64::MAX, f64::min)
    };
    println!(
        "λ² = {lambda2:.4}: Irvine {f_sym:.6} Hz (string {f_string:.6} Hz), nearest {:.2e}",
        nearest(f_sym)
    );
    assert!(nearest(f_sym) < 1e-5);
    assert!(nearest(f_string) > 1e-3);
    assert!(nearest(f_anti) < 1e-9);
}
