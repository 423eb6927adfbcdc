//! Verification of the Hertz wheel–rail contact (docs/model.md §2.5, §5).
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

/// The leading wheelset's contact force and rail deflection over `steps` steps.
fn history(p: &TrainTrackParams, steps: usize) -> (Vec<f64>, Vec<f64>) {
    let mut tt = TrainTrack::new(p).unwrap();
    let (mut f, mut w) = (Vec::new(), Vec::new());
    for _ in 0..steps {
        tt.step().unwrap();
        f.push(tt.state().contact_force[0]);
        w.push(tt.state().wheel_deflection[0]);
    }
    (f, w)
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn max_abs(a: &[f64]) -> f64 {
    a.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// With C_H multiplied by 1, 10, 100, 1000, 10000 the Hertz results converge to full contact: one
/// unit at 100 m/s entering the paper's stiff track from the rigid ground (a step in support
/// stiffness that excites the contact). The largest difference of the leading wheelset's rail
/// deflection and of its contact force falls with every tenfold C_H (the contact's static
/// compliance falls as C_H^{−2/3}; observed: the deflection's difference 1.4 % → 0.03 %, the
/// force's 13 % → 0.6 %, the force's falling more slowly since a stiffer contact rings at a
/// higher frequency that the entry excites), and at the stiffest the deflection agrees to
/// 0.05 %.
#[test]
fn stiff_hertz_contact_converges_to_full_contact() {
    let steps = 6000;
    let full = history(
        &one_unit(100.0, 100.0, 0.0, WheelRailContact::FullContact),
        steps,
    );
    let (wmax, fmax) = (max_abs(&full.1), max_abs(&full.0));
    let mut last = (f64::INFINITY, f64::INFINITY);
    for factor in [1.0, 10.0, 100.0, 1000.0, 10000.0] {
        let c = HertzContact {
            coefficient: hertz().coefficient * factor,
        };
        let h = history(
            &one_unit(100.0, 100.0, 0.0, WheelRailContact::Hertz(c)),
            steps,
        );
        let dw = max_abs_diff(&h.1, &full.1) / wmax;
        let df = max_abs_diff(&h.0, &full.0) / fmax;
        println!("C_H × {factor}: deflection {dw:.3e}, force {df:.3e} (relative to full contact's largest)");
        assert!(dw < last.0 && df < last.1, "C_H × {factor}");
        last = (dw, df);
    }
    assert!(last.0 < 5e-4 && last.1 < 1e-2, "{last:?}");
}

/// Jenkins et al. (1974), "The effect of track and vehicle parameters on wheel/rail vertical
/// dynamic forces", *Railway Engineering Journal* 3(1): a wheelset running over a dipped joint
/// of total angle 2α meets the force
/// `P2 = P0 + 2α·v·√(M_u/(M_u+M_t))·[1 − C_t·π/(4·√(K_t·(M_u+M_t)))]·√(K_t·M_u)`,
/// with the track's equivalent stiffness, mass and damping under the wheel. For the beam on the
/// Winkler foundation these are the low-frequency expansion of the infinite beam's point
/// dynamic stiffness `8EIβ³` with `β⁴ = (k + iωc − mω²)/(4EI)`: `K_t = 8EIβ³`,
/// `M_t = 3m/(2β)`, `C_t = 3c/(2β)`. P2 is read as the peak of the leading wheelset's force
/// low-passed at 150 Hz (zero-phase Butterworth; the P2 mode is at 42 Hz, the P1 transient of
/// the Hertz spring against the rail's mass near 1 kHz).
///
/// Jenkins' bracket is the first-order correction for damping, `1 − π·ζ/2`, and the paper's
/// foundation damping gives ζ = 0.26, where it underestimates the damped peak: the exact
/// response of the same lumped model (mass M_u + M_t on K_t, C_t, given the velocity jump
/// `M_u·2αv/(M_u + M_t)` at the joint, force `−M_u·x''`; evaluated in closed form below) is
/// 1.29 × Jenkins' dynamic increment. So two checks, at 20, 40 and 60 m/s: the simulated
/// increment P2 − P0 within 10 % of the exact lumped response (the beam's stiffness and damping
/// depend on the frequency, the vehicle's primary suspension sits above the wheelset, the Hertz
/// spring is not rigid; observed +3 to +8 %), and, against Jenkins' formula, above it as the
/// lumped model is (the first-order bracket underestimates the damped peak) by the lumped
/// model's own ratio within the same 10 % (observed 1.34–1.39 against 1.29).
#[test]
fn dipped_joint_p2_force_matches_jenkins() {
    use ctsim::report::statistics::lowpass_zero_phase;
    use ctsim::train_track::irregularity::DippedJoint;
    let alpha = 5e-3;
    for v in [20.0, 40.0, 60.0] {
        let joint = 60.0;
        let mut p = one_unit(120.0, v, 30.0, WheelRailContact::Hertz(hertz()));
        p.dt = 5e-5;
        p.track.profile.joints.push(DippedJoint {
            position: joint,
            angle: alpha,
            ramp_length: 8.0,
        });
        let model = TrainTrackModel::new(&p).unwrap();
        let (mu, p0) = (model.unit().wheelset_mass, model.unit().static_load);
        let lead0 = model.body_centre(0, 0.0) + model.unit().axle_offsets[0];
        let t_joint = (joint - lead0) / v;
        let steps = ((t_joint + 0.05) / p.dt) as usize;
        let (f, _) = history(&p, steps);
        let filtered = lowpass_zero_phase(&f, 150.0, 1.0 / p.dt);
        let k0 = ((t_joint - 0.002) / p.dt) as usize;
        let k1 = ((t_joint + 0.03) / p.dt) as usize;
        let p2 = filtered[k0..k1].iter().fold(0.0f64, |m, x| m.max(*x));
        let (ei, m, k, c) = (
            p.track.rail.bending_stiffness,
            p.track.rail.mass_per_length,
            p.track.segments[0].stiffness,
            p.track.segments[0].damping,
        );
        let beta = (k / (4.0 * ei)).powf(0.25);
        let (kt, mt, ct) = (8.0 * ei * beta.powi(3), 1.5 * m / beta, 1.5 * c / beta);
        let mass = mu + mt;
        let jenkins = 2.0
            * alpha
            * v
            * (mu / mass).sqrt()
            * (1.0 - ct * std::f64::consts::PI / (4.0 * (kt * mass).sqrt()))
            * (kt * mu).sqrt();
        // The lumped model's damped free response x = x'₀/ω_d·e^{−ζωt}·sin ω_d t, its force
        // −M_u·x'' = M_u·(C_t·x' + K_t·x)/M, largest over the first period.
        let (w, zeta) = ((kt / mass).sqrt(), ct / (2.0 * (kt * mass).sqrt()));
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let xd0 = mu * 2.0 * alpha * v / mass;
        let lumped = (0..20_000)
            .map(|i| {
                let t = i as f64 * 2e-6;
                let e = (-zeta * w * t).exp();
                let x = xd0 / wd * e * (wd * t).sin();
                let xd = xd0 * e * ((wd * t).cos() - zeta * w / wd * (wd * t).sin());
                mu * (ct * xd + kt * x) / mass
            })
            .fold(0.0f64, f64::max);
        let got = p2 - p0;
        println!(
            "v {v} m/s: P2 − P0 {:.1} kN; exact lumped model {:.1} kN ({:+.1} %); Jenkins' \
             formula {:.1} kN (× {:.3}); ζ = {zeta:.3}, P2 mode {:.1} Hz",
            got / 1e3,
            lumped / 1e3,
            100.0 * (got / lumped - 1.0),
            jenkins / 1e3,
            got / jenkins,
            w / (2.0 * std::f64::consts::PI)
        );
        assert!((got / lumped - 1.0).abs() < 0.1, "v {v}");
        assert!(lumped > jenkins && got > jenkins, "v {v}");
        let expected = lumped / jenkins;
        assert!(((got / jenkins) / expected - 1.0).abs() < 0.1, "v {v}");
    }
}
