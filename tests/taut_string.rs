//! Reference: the taut string (e.g. H. M. Irvine, *Cable Structures*, MIT Press 1981, §1;
//! any vibration textbook). A string of tension T, mass ρ per length and length L, fixed at
//! both ends, has natural frequencies `f_n = n·c/(2L)`, `c = √(T/ρ)`, and under a static point
//! force F at a the deflection `F·x(L−a)/(T·L)` for x ≤ a (mirror for x ≥ a).
//!
//! What is checked: the contact wire of Table 2 alone (no droppers, no steady arms, 3 spans =
//! 180 m). Its wave speed is 121.7 m/s. The sine series diagonalises the string exactly, so the
//! model's natural frequencies must contain `n·c/(2L)` to rounding (tolerance 1e-9 relative).
//! The static deflection of a truncated sine series converges like 1/N at the force point (the
//! kink) — the test shows the error halving when N doubles and below 0.5 % with 240 terms; the
//! residual-flexibility correction is switched off here because it would add the missing tail
//! in closed form and hide the convergence of the series itself.

mod common;

use common::bare_wires;
use ctsim::catenary::{CatenaryPantographs, CatenaryParams};

#[test]
fn contact_wire_wave_speed_is_121_7_m_per_s() {
    let p = CatenaryParams::default();
    let c = (p.contact_wire.tension / p.contact_wire.mass_per_length).sqrt();
    assert!((c - 121.7).abs() < 0.05, "c = {c}");
}

#[test]
fn natural_frequencies_are_n_c_over_2l() {
    let p = bare_wires(20);
    let m = CatenaryPantographs::new(&p, &[], 0.0, 1e-4).unwrap();
    let f = m
        .model()
        .natural_frequencies()
        .expect("a Ritz model has modes");
    let c = (p.contact_wire.tension / p.contact_wire.mass_per_length).sqrt();
    let len = p.length();
    for n in 1..=60 {
        let exact = n as f64 * c / (2.0 * len);
        let nearest = f.iter().map(|v| (v - exact).abs()).fold(f64::MAX, f64::min);
        assert!(
            nearest < 1e-9 * exact,
            "n = {n}: {exact} Hz missing ({nearest})"
        );
    }
}

#[test]
fn static_deflection_under_a_point_force_converges_to_f_a_l_minus_a_over_t_l() {
    let force = 100.0;
    let a = 0.3 * 180.0;
    let mut errors = Vec::new();
    for terms in [40, 80] {
        let p = bare_wires(terms);
        let m = CatenaryPantographs::new(&p, &[], 0.0, 1e-4).unwrap();
        let q = m.model().static_response(a, force).unwrap();
        let t = p.contact_wire.tension;
        let len = p.length();
        let exact = |x: f64| {
            if x <= a {
                force * x * (len - a) / (t * len)
            } else {
                force * a * (len - x) / (t * len)
            }
        };
        let at_force = m.model().basis().unwrap().contact_displacement(&q, a);
        let err = (at_force - exact(a)).abs() / exact(a);
        // Away from the kink the series converges faster (1/N²).
        for x in [20.0, 100.0, 150.0] {
            let w = m.model().basis().unwrap().contact_displacement(&q, x);
            assert!(
                (w - exact(x)).abs() < 2e-3 * exact(a),
                "x = {x}: {w} vs {}",
                exact(x)
            );
        }
        println!(
            "terms {}: w(a) = {at_force:.6e}, exact {:.6e}, error {err:.3e}",
            3 * terms,
            exact(a)
        );
        errors.push(err);
    }
    let ratio = errors[1] / errors[0];
    assert!(
        (0.4..0.6).contains(&ratio),
        "error ratio on doubling N: {ratio}"
    );
    assert!(errors[1] < 5e-3);
}
