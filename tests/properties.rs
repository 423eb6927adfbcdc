//! Invariants checked as properties over random inputs (proptest).

use ctsim::solver::SymBandMatrix;
use ctsim::train_track::beam::HermiteBeamElement;
use ctsim::train_track::params::*;
use ctsim::train_track::{TrainTrack, TrainTrackModel};
use proptest::prelude::*;

fn symmetric(m: &[[f64; 4]; 4]) -> bool {
    let scale = m.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    (0..4).all(|i| (0..4).all(|j| (m[i][j] - m[j][i]).abs() <= 1e-13 * scale))
}

fn energy(m: &SymBandMatrix, k: &SymBandMatrix, q: &[f64], qd: &[f64]) -> f64 {
    let mut mv = vec![0.0; q.len()];
    let mut kq = vec![0.0; q.len()];
    m.mul_vec(qd, &mut mv);
    k.mul_vec(q, &mut kq);
    0.5 * qd.iter().zip(&mv).map(|(a, b)| a * b).sum::<f64>()
        + 0.5 * q.iter().zip(&kq).map(|(a, b)| a * b).sum::<f64>()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// Element stiffness, mass and (partial) foundation matrices are symmetric.
    #[test]
    fn element_matrices_are_symmetric(l in 0.01f64..5.0, ei in 1e3f64..1e10, rho in 1.0f64..1e9,
                                      a in 0.0f64..1.0, b in 0.0f64..1.0) {
        let el = HermiteBeamElement { length: l };
        let (a, b) = if a < b { (a, b) } else { (b, a) };
        prop_assert!(symmetric(&el.bending_stiffness(ei)));
        prop_assert!(symmetric(&el.consistent(rho)));
        prop_assert!(symmetric(&el.consistent_part(rho, a, b)));
    }

    /// Newmark's average-acceleration step conserves the energy ½q'ᵀMq' + ½qᵀKq of the undamped
    /// track in free vibration (Bathe §9.4: the trapezoidal rule is energy conserving for linear
    /// undamped systems), whatever the initial shape, to rounding (1e-9 relative over 200 steps).
    #[test]
    fn undamped_step_conserves_energy(amps in proptest::collection::vec(-1e-3f64..1e-3, 4),
                                      dt_exp in -4.5f64..-2.5) {
        let mut params = TrainTrackParams::paper(DiscontinuityType::Type1, 1.0, Suspension::TwoStage);
        params.track.length = 40.0;
        params.track.segments[1].start = 20.0;
        params.track.rail.retardation_time = 0.0;
        for s in &mut params.track.segments { s.damping = 0.0; }
        params.train.units = 1;
        params.train.leading_axle_start = -1e4;
        params.dt = 10f64.powf(dt_exp);
        let model = TrainTrackModel::new(&params).unwrap();
        let mesh = model.mesh().clone();
        let (m, k) = (model.matrices().mass.clone(), model.matrices().stiffness.clone());
        let mut state = model.initial_state();
        for node in 0..mesh.nodes() {
            let x = mesh.node_x(node) / mesh.length;
            if let Some(d) = mesh.deflection_dof(node) {
                state.q[d] = amps.iter().enumerate()
                    .map(|(j, a)| a * ((j + 1) as f64 * std::f64::consts::PI * x).sin().powi(2))
                    .sum();
            }
        }
        // Consistent initial acceleration: M·q'' = −K·q.
        let mut kq = vec![0.0; state.q.len()];
        k.mul_vec(&state.q, &mut kq);
        let mut qdd: Vec<f64> = kq.iter().map(|v| -v).collect();
        m.factor().unwrap().solve_in_place(&mut qdd);
        state.qdd = qdd;
        let e0 = energy(&m, &k, &state.q, &state.qd);
        let mut tt = TrainTrack::from_parts(model, state);
        for _ in 0..200 {
            tt.step().unwrap();
        }
        let e1 = energy(&m, &k, &tt.state().q, &tt.state().qd);
        prop_assert!(((e1 - e0) / e0).abs() < 1e-9, "E0 = {e0:e}, E200 = {e1:e}");
    }
}
