//! Invariants of the catenary model (property tests, cheap cases).
//!
//! * Reference: Lagrange equations of a conservative system give symmetric mass and stiffness
//!   matrices, the mass matrix positive definite (checked for random spans, terms, dropper and
//!   steady-arm values; exact symmetry up to rounding, 1e-12 relative).
//! * Reference: Newmark's average-acceleration method conserves the energy of an undamped linear
//!   system exactly (e.g. Hughes, *The Finite Element Method*, §9.3): random free vibrations of
//!   the undamped catenary (amplitudes far below the dropper slack threshold) keep their energy to
//!   1e-9 relative over 500 steps.
//! * The contact-point table: the wire displacement under the head the step used (4-point
//!   interpolation of the modal table) equals the exact Ritz sum to 1e-4 relative (the
//!   interpolation error estimate of `model::TABLE_REFINEMENT`).
//! * Two pantographs: a trailing pantograph still off the wire (x < 0) does not change the
//!   leading one's results (its contact has no wire part), to 1e-9 relative.

use ctsim::catenary::ritz::{assemble, RitzBasis};
use ctsim::catenary::{CatenaryPantographs, CatenaryParams, CatenaryStatics, PantographPlacement};
use ctsim::simulation::BaseMotion;
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn matrices_are_symmetric_and_mass_positive_definite(
        spans in 1usize..4,
        terms in 2usize..12,
        kd in 1e3f64..1e6,
        ms in 0.0f64..3.0,
        ks in 0.0f64..1e4,
    ) {
        let mut p = CatenaryParams { spans, terms_per_span: terms, messenger_terms_per_span: terms, ..CatenaryParams::default() };
        p.droppers.stiffness = kd;
        p.steady_arm.mass = ms;
        p.steady_arm.stiffness = ks;
        let b = RitzBasis::new(&p);
        let lin = assemble(&b, &p, CatenaryStatics::new(&p).messenger_sag);
        let mass = lin.mass_matrix();
        for m in [&mass, &lin.wire_stiffness, &lin.dropper_stiffness] {
            let asym = (m - m.transpose()).amax();
            prop_assert!(asym <= 1e-12 * m.amax());
        }
        prop_assert!(mass.cholesky().is_some());
    }

    #[test]
    fn undamped_free_vibration_conserves_energy(
        seed in proptest::collection::vec(-1.0f64..1.0, 80),
        vseed in proptest::collection::vec(-1.0f64..1.0, 80),
    ) {
        let mut p = CatenaryParams { spans: 2, terms_per_span: 20, messenger_terms_per_span: 20, ..CatenaryParams::default() };
        p.messenger.damping_ratio = 0.0;
        p.contact_wire.damping_ratio = 0.0;
        let mut m = CatenaryPantographs::new(&p, &[], 0.0, 1e-4).unwrap();
        prop_assert_eq!(m.model().dofs(), 80);
        let eta: Vec<f64> = seed.iter().map(|v| 1e-6 * v).collect();
        let etad: Vec<f64> = vseed.iter().map(|v| 1e-4 * v).collect();
        m.set_modal_state(&eta, &etad);
        let e0 = m.energy();
        for _ in 0..500 {
            let s = m.step(&[]).unwrap();
            prop_assert_eq!(s.slack_droppers, 0);
        }
        let e1 = m.energy();
        prop_assert!((e1 - e0).abs() <= 1e-9 * e0, "{} -> {}", e0, e1);
    }
}

#[test]
fn interpolated_contact_point_matches_the_exact_ritz_sum() {
    let p = CatenaryParams {
        spans: 4,
        ..CatenaryParams::default()
    };
    let mut m =
        CatenaryPantographs::new(&p, &[PantographPlacement::default()], 80.0, 1e-4).unwrap();
    let mut worst: f64 = 0.0;
    for i in 0..20_000 {
        let s = m.step(&[BaseMotion::default()]).unwrap();
        if i % 500 == 0 {
            let st = s.pantographs[0];
            let exact = m.contact_wire_shape(&[st.position])[0];
            worst = worst.max((st.wire - exact).abs() / exact.abs().max(1e-3));
        }
    }
    println!("largest relative interpolation error {worst:.2e}");
    assert!(worst < 1e-4);
}

#[test]
fn trailing_pantograph_off_the_wire_does_not_disturb_the_leading_one() {
    let p = CatenaryParams {
        spans: 2,
        terms_per_span: 30,
        messenger_terms_per_span: 30,
        ..CatenaryParams::default()
    };
    let lead = PantographPlacement::default();
    let trail = PantographPlacement {
        start: -100.0,
        ..PantographPlacement::default()
    };
    let mut one = CatenaryPantographs::new(&p, &[lead], 80.0, 1e-4).unwrap();
    let mut two = CatenaryPantographs::new(&p, &[lead, trail], 80.0, 1e-4).unwrap();
    let z = BaseMotion::default();
    for _ in 0..12_000 {
        let a = one.step(&[z]).unwrap();
        let b = two.step(&[z, z]).unwrap();
        if b.pantographs[1].on_wire {
            break;
        }
        let (fa, fb) = (
            a.pantographs[0].contact_force,
            b.pantographs[0].contact_force,
        );
        assert!((fa - fb).abs() <= 1e-9 * fa.abs().max(1.0));
        assert!((b.pantographs[1].contact_force - 120.0).abs() < 1e-9);
    }
}
