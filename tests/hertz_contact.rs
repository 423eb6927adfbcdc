//! Verification of the Hertz wheel–rail contact (docs/model.md §2a, §5).
//!
//! Each test names its reference, what it checks, the tolerance and why.

use ctsim::train_track::hertz::{unit_with_wheelsets, HertzContact, DEFAULT_WHEEL_RADIUS};
use ctsim::train_track::params::*;
use ctsim::train_track::{TrainTrack, TrainTrackModel};

/// One paper unit at `speed` on a uniform paper track of `length`, its leading axle at
/// `lead` at t = 0, with the contact `wheel_rail`.
fn one_unit(length: f64, speed: f64, lead: f64, wheel_rail: WheelRailContact) -> TrainTrackParams {
    let mut p = TrainTrackParams::paper(DiscontinuityType::Type1, speed, Suspension::TwoStage);
    p.track.length = length;
    p.track.segments.truncate(1);
    p.train.units = 1;
    p.train.leading_axle_start = lead;
    p.train.wheel_rail = wheel_rail;
    p
}

fn hertz() -> HertzContact {
    HertzContact::from_wheel_radius(DEFAULT_WHEEL_RADIUS)
}

/// Hetényi's closed form for a point load on an infinite Winkler beam:
/// `w(x) = P·λ/(2k)·e^(−λ|x|)·(cos λ|x| + sin λ|x|)`, `λ = (k/4EI)^¼`.
fn hetenyi(p: f64, k: f64, ei: f64, x: f64) -> f64 {
    let lambda = (k / (4.0 * ei)).powf(0.25);
    let s = lambda * x.abs();
    p * lambda / (2.0 * k) * (-s).exp() * (s.cos() + s.sin())
}

/// A unit standing on the middle of a 300 m track settles (foundation and suspension damping)
/// to the static state: every wheelset's compression is Hertz's closed form `(P/(2·C_H))^{2/3}`
/// and the rail under each wheelset is Hetényi's deflection of the four static loads
/// superposed. Tolerances: the compression to 1e-6 (what is left of the transient after 3 s);
/// the deflection to 0.05 % (the 0.25 m elements' error, docs/model.md §2; the clamped ends are
/// 150 m away).
/// The settling runs 20 s at dt = 1e-3 s (the static state does not depend on the step; the
/// body bounce, the slowest mode, decays as e^{−ζωt} with ζ ≈ 0.17 at 1 Hz).
#[test]
fn static_compression_and_deflection_match_the_closed_forms() {
    let c = hertz();
    let p = one_unit(300.0, 0.0, 150.0 + 10.0, WheelRailContact::Hertz(c));
    let model = TrainTrackModel::new(&p).unwrap();
    let load = model.unit().static_load;
    let axles: Vec<f64> = model
        .unit()
        .axle_offsets
        .iter()
        .map(|o| model.body_centre(0, 0.0) + o)
        .collect();
    let mut p_settle = p.clone();
    p_settle.dt = 1e-3;
    let mut tt = TrainTrack::new(&p_settle).unwrap();
    for _ in 0..20_000 {
        tt.step().unwrap();
    }
    let want = (load / (2.0 * c.coefficient)).powf(2.0 / 3.0);
    let hs = tt.state().hertz.as_ref().unwrap();
    let (k, ei) = (
        p.track.segments[0].stiffness,
        p.track.rail.bending_stiffness,
    );
    for (i, x) in axles.iter().enumerate() {
        let d = hs.compression[i];
        assert!(
            (d / want - 1.0).abs() < 1e-6,
            "wheelset {i}: δ {d:e} vs {want:e}"
        );
        let w: f64 = axles.iter().map(|xa| hetenyi(load, k, ei, x - xa)).sum();
        let got = tt.state().wheel_deflection[i];
        println!("wheelset {i}: δ {d:.6e} (closed form {want:.6e}); rail {got:.6e} vs {w:.6e}");
        assert!(
            (got / w - 1.0).abs() < 5e-4,
            "wheelset {i}: {got:e} vs {w:e}"
        );
    }
    assert_eq!(hs.losses, 0);
}

/// Energy of the undamped system (no rail, foundation or suspension damping), a unit standing
/// on the beam and released at t = 0 (the beam at rest, undeflected, under the full static
/// loads: a sudden load, violent enough to lift the wheels off the rail). With the positions
/// fixed the system is conservative: `E = T + ½qᵀKq + ½uᵀK_u u + Σ (⅖·2C_H·δ₊^{5/2} − P·z)`.
/// The trapezoidal rule conserves a linear system's energy exactly; with the non-linear Hertz
/// springs, and the wheels lifting off and landing again dozens of times (non-smooth events), it
/// is not: the test shows the largest deviation over 1 s falling by more than half when dt
/// halves (observed 2.3 and 2.7: between first and second order), below 2 % of the largest
/// kinetic energy at the default dt = 1e-4 s, and not growing from the first half of the run
/// to the second (a drift would).
#[test]
fn energy_of_the_undamped_system_stays_bounded() {
    let mut dev = Vec::new();
    for dt in [2e-4, 1e-4, 5e-5] {
        let mut p = one_unit(100.0, 0.0, 50.0 + 10.0, WheelRailContact::Hertz(hertz()));
        p.dt = dt;
        p.track.rail.retardation_time = 0.0;
        p.track.segments[0].damping = 0.0;
        p.train.vehicle.primary_damping = 0.0;
        p.train.vehicle.secondary_damping = 0.0;
        let model = TrainTrackModel::new(&p).unwrap();
        let unit = model.unit().clone();
        let [mu, _, ku] = unit_with_wheelsets(&unit);
        let (mb, kb) = (
            model.matrices().mass.clone(),
            model.matrices().stiffness.clone(),
        );
        let c = hertz();
        let delta0 = c.static_compression(unit.static_load);
        let mut tt = TrainTrack::new(&p).unwrap();
        let energy = |tt: &TrainTrack| {
            let s = tt.state();
            let h = s.hertz.as_ref().unwrap();
            let n = s.q.len();
            let (mut mq, mut kq) = (vec![0.0; n], vec![0.0; n]);
            mb.mul_vec(&s.qd, &mut mq);
            kb.mul_vec(&s.q, &mut kq);
            let beam: f64 = 0.5
                * (0..n)
                    .map(|i| s.qd[i] * mq[i] + s.q[i] * kq[i])
                    .sum::<f64>();
            let u: Vec<f64> = s.y.iter().chain(&h.z).copied().collect();
            let ud: Vec<f64> = s.yd.iter().chain(&h.zd).copied().collect();
            let uv = nalgebra::DVector::from_vec(u);
            let udv = nalgebra::DVector::from_vec(ud);
            let vehicle = 0.5 * (udv.dot(&(&mu * &udv)) + uv.dot(&(&ku * &uv)));
            let contact: f64 = h
                .compression
                .iter()
                .zip(&h.z)
                .map(|(d, z)| {
                    0.4 * 2.0 * c.coefficient * d.max(0.0).powf(2.5) - unit.static_load * z
                })
                .sum();
            let kinetic =
                0.5 * (0..n).map(|i| s.qd[i] * mq[i]).sum::<f64>() + 0.5 * udv.dot(&(&mu * &udv));
            (beam + vehicle + contact, kinetic)
        };
        let e0 = energy(&tt).0;
        assert!((h0(&tt) - delta0).abs() < 1e-18);
        let steps = (1.0 / dt).round() as usize;
        let (mut first, mut second, mut swing) = (0.0f64, 0.0f64, 0.0f64);
        let mut lost = 0;
        for k in 0..steps {
            tt.step().unwrap();
            let (e, kin) = energy(&tt);
            let d = (e - e0).abs();
            swing = swing.max(kin);
            if k < steps / 2 {
                first = first.max(d);
            } else {
                second = second.max(d);
            }
            lost = tt.state().hertz.as_ref().unwrap().losses;
        }
        println!(
            "dt {dt:e}: E0 {e0:.4e} J, max |E − E0| {first:.3e} / {second:.3e} J (first / second \
             half), largest kinetic energy {swing:.3e} J, losses of contact {lost}"
        );
        assert!(lost > 0, "the sudden load lifts the wheels");
        assert!(second <= 1.1 * first, "no drift: {first:e} then {second:e}");
        if dt == 1e-4 {
            assert!(
                first.max(second) < 0.02 * swing,
                "{first:e} {second:e} vs {swing:e}"
            );
        }
        dev.push(first.max(second));
    }
    for w in dev.windows(2) {
        println!("halving dt divides the deviation by {:.2}", w[0] / w[1]);
        assert!(w[0] / w[1] > 2.0);
    }
}

fn h0(tt: &TrainTrack) -> f64 {
    tt.state().hertz.as_ref().unwrap().compression[0]
}
