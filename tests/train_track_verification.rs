//! Verification of subsystem (B) against analytic references (docs/model.md §5).
//!
//! Each test names its reference, what it checks, the tolerance and why.

use ctsim::constants::GRAVITY;
use ctsim::solver::SymBandMatrix;
use ctsim::train_track::beam::{assemble, TrackMesh};
use ctsim::train_track::irregularity::RailProfile;
use ctsim::train_track::params::*;
use ctsim::train_track::vehicle::UnitModel;
use ctsim::train_track::{TrainTrack, TrainTrackModel};

/// A uniform track of `length` on one foundation segment.
fn uniform_track(length: f64, h: f64, k: f64, c: f64, ends: BeamEnds) -> TrackParams {
    beam_track(RailBeam::default(), length, h, k, c, ends)
}

/// A uniform beam `rail` of `length` on one foundation segment.
fn beam_track(rail: RailBeam, length: f64, h: f64, k: f64, c: f64, ends: BeamEnds) -> TrackParams {
    TrackParams {
        length,
        element_length: h,
        rail,
        segments: vec![FoundationSegment {
            start: 0.0,
            stiffness: k,
            damping: c,
        }],
        ends,
        profile: RailProfile::default(),
    }
}

/// Hetényi's closed form for a point load on an infinite Winkler beam:
/// `w(x) = P·λ/(2k)·e^(−λ|x|)·(cos λ|x| + sin λ|x|)`, `λ = (k/4EI)^¼`.
fn hetenyi(p: f64, k: f64, ei: f64, x: f64) -> f64 {
    let lambda = (k / (4.0 * ei)).powf(0.25);
    let s = lambda * x.abs();
    p * lambda / (2.0 * k) * (-s).exp() * (s.cos() + s.sin())
}

/// Static FEM solve `K·q = Σ h(x_i)·P_i`; returns the deflection at the points `at`.
fn static_deflection(track: &TrackParams, loads: &[(f64, f64)], at: &[f64]) -> Vec<f64> {
    let mesh = TrackMesh::new(track.length, track.element_length, track.ends);
    let k: SymBandMatrix = assemble(track, &mesh).stiffness;
    let mut f = vec![0.0; mesh.dofs()];
    for &(x, p) in loads {
        let pt = mesh.point(x).unwrap();
        for (d, n) in pt.dofs.iter().zip(pt.shape.n) {
            if let Some(d) = d {
                f[*d] += n * p;
            }
        }
    }
    k.factor().unwrap().solve_in_place(&mut f);
    at.iter()
        .map(|&x| {
            let pt = mesh.point(x).unwrap();
            pt.dofs
                .iter()
                .zip(pt.shape.n)
                .map(|(d, n)| d.map_or(0.0, |d| f[d] * n))
                .sum()
        })
        .collect()
}

/// Reference: Hetényi (1946), docs/model.md §5: 0.749 mm on k_f, 14.08 mm on k_f/50 under
/// P = 136.1 kN. Checked: the FEM deflection under the load and at ±1, ±3 m on a 300 m
/// clamped beam with 0.25 m elements, within 0.5 % of the load point value (the ends are
/// 150 m ≫ the characteristic lengths 0.83 m and 2.2 m away, so the infinite-beam solution
/// applies).
#[test]
fn hetenyi_static_point_load_on_a_winkler_beam() {
    let p = VehicleParams::default().static_wheel_load();
    let ei = RailBeam::default().bending_stiffness;
    for (k, expected_mm) in [
        (BASIC_FOUNDATION_STIFFNESS, 0.749),
        (BASIC_FOUNDATION_STIFFNESS / STIFFNESS_STEP_RATIO, 14.08),
    ] {
        let track = uniform_track(300.0, 0.25, k, 0.0, BeamEnds::Clamped);
        let xs = [150.0, 151.0, 149.0, 153.0, 147.0];
        let w = static_deflection(&track, &[(150.0, p)], &xs);
        let w0 = hetenyi(p, k, ei, 0.0);
        assert!((w0 * 1e3 - expected_mm).abs() < 0.005, "closed form {w0}");
        for (x, wf) in xs.iter().zip(&w) {
            let wa = hetenyi(p, k, ei, x - 150.0);
            assert!(
                (wf - wa).abs() < 0.005 * w0,
                "k = {k:e}, x = {x}: FEM {wf:e} vs Hetényi {wa:e}"
            );
        }
    }
}

/// Reference: Hetényi superposed for the four axle loads of one unit (axles at ±8.75 ± 1.25 m
/// from the body centre). Checked: the deflection under each axle and mid-bogie, within 0.5 % of
/// the largest value, on both foundations.
#[test]
fn hetenyi_static_unit_axle_loads_on_a_winkler_beam() {
    let v = VehicleParams::default();
    let p = v.static_wheel_load();
    let ei = RailBeam::default().bending_stiffness;
    let unit = UnitModel::ten_dof(&v, Suspension::TwoStage);
    let axles: Vec<f64> = unit.axle_offsets.iter().map(|o| 150.0 + o).collect();
    let loads: Vec<(f64, f64)> = axles.iter().map(|&x| (x, p)).collect();
    for k in [
        BASIC_FOUNDATION_STIFFNESS,
        BASIC_FOUNDATION_STIFFNESS / STIFFNESS_STEP_RATIO,
    ] {
        let track = uniform_track(300.0, 0.25, k, 0.0, BeamEnds::Clamped);
        let mut at = axles.clone();
        at.extend([150.0 + 8.75, 150.0 - 8.75, 150.0]);
        let w = static_deflection(&track, &loads, &at);
        let analytic: Vec<f64> = at
            .iter()
            .map(|&x| axles.iter().map(|&xa| hetenyi(p, k, ei, x - xa)).sum())
            .collect();
        let scale = analytic.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for ((x, wf), wa) in at.iter().zip(&w).zip(&analytic) {
            assert!((wf - wa).abs() < 0.005 * scale, "x = {x}: {wf:e} vs {wa:e}");
        }
    }
}

/// A train-track model of `units` reference vehicles on `track` at `speed`.
fn model_with(track: TrackParams, unit: UnitModel, speed: f64, dt: f64, start: f64) -> TrainTrack {
    let mut train = TrainParams::paper(speed, Suspension::TwoStage);
    train.units = 1;
    train.pantographs.clear();
    train.leading_axle_start = start;
    let params = TrainTrackParams { track, train, dt };
    let model = TrainTrackModel::with_unit(&params, unit).unwrap();
    let state = model.initial_state();
    TrainTrack::from_parts(model, state)
}

/// Reference: Frýba, *Vibration of Solids and Structures under Moving Loads* (1999), §9: the
/// steady-state deflection under a constant force moving on an infinite beam on a Winkler
/// foundation is the static value / √(1 − α²), α = v/v_cr, v_cr = (4k·EI/m²)^¼ = 788 m/s.
/// Checked: the deflection under the force, averaged while it runs from 290 m to 310 m of a
/// 600 m beam, at α = 0.1, 0.3, 0.5, within 0.3 %. A light foundation damping (2 % of
/// critical) lets the entry transient decay (e^(−ζω₀t) < 1e-6 by the time the force is at
/// mid-beam); its effect on the deflection under the force is of second order, (ζα)² < 1e-4.
#[test]
fn fryba_constant_force_moving_on_a_winkler_beam() {
    let rail = RailBeam::default();
    let k = BASIC_FOUNDATION_STIFFNESS;
    let c = 0.02 * 2.0 * (k * rail.mass_per_length).sqrt();
    let v_cr = (4.0 * k * rail.bending_stiffness / rail.mass_per_length.powi(2)).powf(0.25);
    assert!((v_cr - 788.0).abs() < 1.0);
    let p = 100e3;
    let w_static = hetenyi(p, k, rail.bending_stiffness, 0.0);
    for alpha in [0.1, 0.3, 0.5] {
        let v = alpha * v_cr;
        let dt = 0.05 / v; // 5 cm of travel per step
        let track = uniform_track(600.0, 0.25, k, c, BeamEnds::Clamped);
        let mut tt = model_with(track, UnitModel::moving_force(p), v, dt, 0.0);
        let (mut sum, mut count) = (0.0, 0);
        while tt.state().time * v < 310.0 {
            tt.step().unwrap();
            let x = tt.state().time * v;
            if x >= 290.0 {
                sum += tt.deflection_at(x);
                count += 1;
            }
        }
        let measured = sum / count as f64;
        let expected = w_static / (1.0 - alpha * alpha).sqrt();
        assert!(
            (measured - expected).abs() < 0.003 * expected,
            "α = {alpha}: {measured:e} vs Frýba {expected:e}"
        );
    }
}

/// The Yang & Wu (2001) bridge: L = 25 m, E = 2.87e9 Pa, I = 2.9 m⁴, m = 2303 kg/m, undamped.
fn yang_wu_beam() -> RailBeam {
    RailBeam {
        bending_stiffness: 2.87e9 * 2.9,
        mass_per_length: 2303.0,
        retardation_time: 0.0,
    }
}

/// Midspan deflection of a simply supported beam under a force `p` entering at x = 0 at t = 0
/// and moving at `v`, by modal superposition (Frýba 1999, §1.2, the undamped closed form):
/// `q_j = 2P/(mLω_j²)·[sin(jΩt) − (jΩ/ω_j)·sin(ω_j t)]/(1 − (jΩ/ω_j)²)` while the force is on
/// the beam (Ω = πv/L), free vibration afterwards; 60 modes.
fn fryba_simply_supported_midspan(rail: &RailBeam, l: f64, p: f64, v: f64, t: f64) -> f64 {
    let (ei, m) = (rail.bending_stiffness, rail.mass_per_length);
    let big_t = l / v;
    let om = std::f64::consts::PI * v / l;
    (1..=60)
        .map(|j| {
            let jf = j as f64;
            let wj = (jf * std::f64::consts::PI / l).powi(2) * (ei / m).sqrt();
            let r = jf * om / wj;
            let a = 2.0 * p / (m * l * wj * wj) / (1.0 - r * r);
            let q = if t <= big_t {
                a * ((jf * om * t).sin() - r * (wj * t).sin())
            } else {
                let q_t = a * ((jf * om * big_t).sin() - r * (wj * big_t).sin());
                let v_t = a * (jf * om * (jf * om * big_t).cos() - r * wj * (wj * big_t).cos());
                q_t * (wj * (t - big_t)).cos() + v_t / wj * (wj * (t - big_t)).sin()
            };
            q * (jf * std::f64::consts::FRAC_PI_2).sin()
        })
        .sum()
}

/// Reference: Frýba (1999), the simply supported beam under a moving constant force; the
/// maximum midspan dynamic amplification is ≈ 1.73 at α = v/(2f₁L) ≈ 0.6 (docs/model.md §5).
/// Checked: the FEM midspan deflection history (25 m Yang & Wu beam, 0.25 m elements, the force
/// crossing in 2000 steps, then one period of free vibration) against the modal closed form,
/// within 1 % of the static midspan deflection PL³/48EI at every step, at α = 0.2, 0.6, 0.9;
/// and the amplification at α = 0.6 within 1.70–1.76.
#[test]
fn fryba_moving_force_on_a_simply_supported_beam() {
    let rail = yang_wu_beam();
    let (l, p) = (25.0, 1e4);
    let f1 = std::f64::consts::PI / (2.0 * l * l)
        * (rail.bending_stiffness / rail.mass_per_length).sqrt();
    let w0 = p * l.powi(3) / (48.0 * rail.bending_stiffness);
    for alpha in [0.2, 0.6, 0.9] {
        let v = alpha * 2.0 * f1 * l;
        let dt = l / v / 2000.0;
        let track = beam_track(rail.clone(), l, 0.25, 0.0, 0.0, BeamEnds::SimplySupported);
        let mut tt = model_with(track, UnitModel::moving_force(p), v, dt, 0.0);
        let mut peak: f64 = 0.0;
        let t_end = l / v + 1.0 / f1;
        while tt.state().time < t_end {
            tt.step().unwrap();
            let t = tt.state().time;
            let fem = tt.deflection_at(l / 2.0);
            let exact = fryba_simply_supported_midspan(&rail, l, p, v, t);
            assert!(
                (fem - exact).abs() < 0.01 * w0,
                "α = {alpha}, t = {t:.4}: FEM {fem:e} vs modal {exact:e}"
            );
            peak = peak.max(fem.abs());
        }
        if alpha == 0.6 {
            let daf = peak / w0;
            assert!((1.70..1.76).contains(&daf), "amplification {daf}");
        }
    }
}

/// Reference: Yang & Wu (2001), Biggs (1964): a sprung mass (5750 kg on 1595 kN/m) crossing the
/// 25 m simply supported beam at 100 km/h. The reference solution is computed here by a second,
/// independent method: modal superposition of the beam (20 sine modes) coupled with the sprung
/// mass, integrated by classical Runge–Kutta at 1e-5 s. Checked: the FEM + Newmark coupled step
/// (0.25 m elements, dt = 1e-4 s) gives the same midspan deflection and sprung-mass
/// displacement histories within 1 % of their maxima.
#[test]
fn yang_wu_sprung_mass_crossing_a_simply_supported_beam() {
    let rail = yang_wu_beam();
    let (l, mv, kv) = (25.0, 5750.0, 1595e3);
    let v = 100.0 / 3.6;
    let g = GRAVITY;
    let (ei, m) = (rail.bending_stiffness, rail.mass_per_length);
    let modes = 20;
    let pi = std::f64::consts::PI;
    let wj: Vec<f64> = (1..=modes)
        .map(|j| (j as f64 * pi / l).powi(2) * (ei / m).sqrt())
        .collect();
    // Modal reference: state (q_j, q_j', Z, Z'), Z the sprung-mass displacement (down).
    let rhs = |t: f64, s: &[f64]| -> Vec<f64> {
        let x = v * t;
        let on = x < l;
        let phi: Vec<f64> = (1..=modes).map(|j| (j as f64 * pi * x / l).sin()).collect();
        let wc: f64 = if on {
            (0..modes).map(|j| s[2 * j] * phi[j]).sum()
        } else {
            0.0
        };
        let (z, zd) = (s[2 * modes], s[2 * modes + 1]);
        let n = mv * g + kv * (z - wc);
        let mut d = vec![0.0; 2 * modes + 2];
        for j in 0..modes {
            d[2 * j] = s[2 * j + 1];
            let force = if on { 2.0 / (m * l) * n * phi[j] } else { 0.0 };
            d[2 * j + 1] = -wj[j] * wj[j] * s[2 * j] + force;
        }
        d[2 * modes] = zd;
        d[2 * modes + 1] = -kv / mv * (z - wc);
        d
    };
    let h = 1e-5;
    let t_end = l / v;
    let mut s = vec![0.0; 2 * modes + 2];
    let mut reference = vec![(0.0, 0.0)];
    let steps = (t_end / h).round() as usize;
    for i in 0..steps {
        let t = i as f64 * h;
        let k1 = rhs(t, &s);
        let s2: Vec<f64> = s.iter().zip(&k1).map(|(a, b)| a + 0.5 * h * b).collect();
        let k2 = rhs(t + 0.5 * h, &s2);
        let s3: Vec<f64> = s.iter().zip(&k2).map(|(a, b)| a + 0.5 * h * b).collect();
        let k3 = rhs(t + 0.5 * h, &s3);
        let s4: Vec<f64> = s.iter().zip(&k3).map(|(a, b)| a + h * b).collect();
        let k4 = rhs(t + h, &s4);
        for k in 0..s.len() {
            s[k] += h / 6.0 * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k]);
        }
        if (i + 1) % 10 == 0 {
            let mid: f64 = (0..modes)
                .map(|j| s[2 * j] * (j as f64 * pi / 2.0 + pi / 2.0).sin())
                .sum();
            reference.push((mid, s[2 * modes]));
        }
    }
    let track = beam_track(rail, l, 0.25, 0.0, 0.0, BeamEnds::SimplySupported);
    let mut tt = model_with(track, UnitModel::sprung_mass(mv, kv, 0.0), v, 1e-4, 0.0);
    let max_mid = reference.iter().fold(0.0f64, |a, r| a.max(r.0.abs()));
    let max_z = reference.iter().fold(0.0f64, |a, r| a.max(r.1.abs()));
    for (i, (mid, z)) in reference.iter().enumerate().skip(1) {
        tt.step().unwrap();
        assert_eq!(tt.state().step as usize, i);
        let fem_mid = tt.deflection_at(l / 2.0);
        let fem_z = tt.state().y[0];
        assert!(
            (fem_mid - mid).abs() < 0.01 * max_mid,
            "step {i}: midspan {fem_mid:e} vs {mid:e}"
        );
        assert!(
            (fem_z - z).abs() < 0.01 * max_z,
            "step {i}: sprung mass {fem_z:e} vs {z:e}"
        );
    }
}

/// Reference: the eigen-analysis of the unit's 6×6 sprung matrices on a rigid track
/// (`K·φ = ω²·M·φ`), and docs/model.md §2 (body bounce ≈ 1.03 Hz, pitch ≈ 1.24 Hz, bogies
/// 5.5–5.7 Hz). Checked: released from each undamped mode shape with the train on rigid ground,
/// the coupled step oscillates at that mode's frequency (zero crossings of the modal coordinate
/// over four periods) within 0.1 %; Newmark's period elongation at dt = 1e-3 s is
/// (ωdt)²/12 < 1.1e-4.
#[test]
fn vehicle_frequencies_on_a_rigid_track_match_the_eigen_analysis() {
    let mut params = TrainTrackParams::paper(DiscontinuityType::Type1, 1.0, Suspension::TwoStage);
    params.dt = 1e-3;
    params.train.units = 1;
    params.train.vehicle.primary_damping = 0.0;
    params.train.vehicle.secondary_damping = 0.0;
    params.train.leading_axle_start = -1000.0;
    let model = TrainTrackModel::new(&params).unwrap();
    let (freqs, shapes) = model.unit().rigid_track_modes();
    assert!((freqs[0] - 1.03).abs() < 0.01 && (freqs[1] - 1.24).abs() < 0.01);
    assert!(
        freqs[2..].iter().all(|f| (5.4..5.8).contains(f)),
        "{freqs:?}"
    );
    let mass = model.unit().mass.clone();
    for (mode, f) in freqs.iter().enumerate() {
        let phi = shapes.column(mode).into_owned();
        let mut state = model.initial_state();
        for k in 0..6 {
            state.y[k] = 1e-3 * phi[k] / phi.amax();
        }
        let mut tt = TrainTrack::from_parts(model.clone(), state);
        let modal = |tt: &TrainTrack| -> f64 {
            let y = nalgebra::DVector::from_column_slice(&tt.state().y[..6]);
            (phi.transpose() * &mass * y)[0]
        };
        let mut crossings = Vec::new();
        let mut prev = modal(&tt);
        while crossings.len() < 9 {
            tt.step().unwrap();
            let now = modal(&tt);
            if prev.signum() != now.signum() {
                let t = tt.state().time - params.dt * now / (now - prev);
                crossings.push(t);
            }
            prev = now;
        }
        let period = (crossings[8] - crossings[0]) / 4.0;
        assert!(
            (1.0 / period - f).abs() < 1e-3 * f,
            "mode {mode}: simulated {} Hz vs eigen {f} Hz",
            1.0 / period
        );
    }
}

/// The paper's track and train, shortened for a convergence study: one two-stage unit at
/// 100 m/s over 60 m with the type-1 step at 30 m, run until it has left the section.
fn convergence_case(h: f64, dt: f64) -> Vec<(f64, f64)> {
    let mut params = TrainTrackParams::paper(DiscontinuityType::Type1, 100.0, Suspension::TwoStage);
    params.track.length = 60.0;
    params.track.segments[1].start = 30.0;
    params.track.element_length = h;
    params.dt = dt;
    params.train.units = 1;
    let mut tt = TrainTrack::new(&params).unwrap();
    let every = (4e-4 / dt).round() as u64;
    let mut out = Vec::new();
    for _ in 0..(0.8 / dt).round() as u64 {
        tt.step().unwrap();
        if tt.state().step.is_multiple_of(every) {
            // Base displacement and the rail deflection under the leading axle.
            out.push((
                tt.base_motion(0).displacement,
                tt.state().wheel_deflection[0],
            ));
        }
    }
    out
}

fn max_error(a: &[(f64, f64)], reference: &[(f64, f64)]) -> (f64, f64) {
    assert_eq!(a.len(), reference.len());
    a.iter()
        .zip(reference)
        .fold((0.0f64, 0.0f64), |(m0, m1), (x, y)| {
            (m0.max((x.0 - y.0).abs()), m1.max((x.1 - y.1).abs()))
        })
}

fn max_abs(a: &[(f64, f64)]) -> (f64, f64) {
    a.iter().fold((0.0f64, 0.0f64), |(m0, m1), x| {
        (m0.max(x.0.abs()), m1.max(x.1.abs()))
    })
}

/// Reference: the convergence orders of the method, Newmark's average acceleration (second
/// order in dt) and cubic Hermite elements. Checked on the shortened paper case against runs
/// 8× finer (dt = 1.25e-5 s, h = 0.0625 m), with the maximum error over the histories sampled
/// every 0.4 ms:
/// - time step, h = 0.25 m: the rail deflection under the leading axle converges at second
///   order (the error falls by more than 3 per halving from 4e-4 to 1e-4 s); the pantograph-base
///   displacement is within 0.05 % of its peak for dt ≤ 2e-4 s. Its error stops falling at about
///   0.003 % of the peak: the wheel forces are not smooth in time (the curvature term v²·w_xx is
///   piecewise linear in the Hermite elements and jumps as an axle passes a node), which bounds
///   what any step size can reproduce of the reference's sampling of those jumps;
/// - element length, dt = 1e-4 s: both errors fall by more than 2.5 per halving from 1 m to
///   0.125 m; at the paper's h = 0.25 m the base displacement is within 0.05 % of its peak and
///   the rail deflection (whose peak transients at the stiffness step and the section ends are
///   the most mesh-sensitive) within 1 %.
#[test]
fn convergence_in_time_step_and_element_length() {
    let reference = convergence_case(0.25, 1.25e-5);
    let peak = max_abs(&reference);
    let dts = [4e-4, 2e-4, 1e-4];
    let errors: Vec<_> = dts
        .iter()
        .map(|&dt| max_error(&convergence_case(0.25, dt), &reference))
        .collect();
    eprintln!("dt {dts:?}: errors (base, rail) {errors:?}, peaks {peak:?}");
    for w in errors.windows(2) {
        assert!(w[0].1 / w[1].1 > 3.0, "rail deflection, dt: {errors:?}");
    }
    assert!(
        errors[1].0 < 5e-4 * peak.0 && errors[2].0 < 5e-4 * peak.0,
        "{errors:?}"
    );

    let reference = convergence_case(0.0625, 1e-4);
    let peak = max_abs(&reference);
    let hs = [1.0, 0.5, 0.25, 0.125];
    let errors: Vec<_> = hs
        .iter()
        .map(|&h| max_error(&convergence_case(h, 1e-4), &reference))
        .collect();
    eprintln!("h {hs:?}: errors (base, rail) {errors:?}, peaks {peak:?}");
    for w in errors.windows(2) {
        assert!(
            w[0].0 / w[1].0 > 2.5 && w[0].1 / w[1].1 > 2.5,
            "h: {errors:?}"
        );
    }
    assert!(
        errors[2].0 < 5e-4 * peak.0 && errors[2].1 < 1e-2 * peak.1,
        "{errors:?} {peak:?}"
    );
}
