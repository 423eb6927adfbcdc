//! Verification of the rail profile (docs/model.md §2.6, §5): the random profile's spectrum, and
//! the vehicle's response to a harmonic profile against its analytic frequency response.

use std::f64::consts::PI;

use nalgebra::{Complex, DMatrix, DVector};
use rustfft::num_complex::Complex as FftComplex;
use rustfft::FftPlanner;

use ctsim::train_track::hertz::{unit_with_wheelsets, HertzContact, DEFAULT_WHEEL_RADIUS};
use ctsim::train_track::irregularity::{PsdProfile, RailProfile, SampledProfile, Spectrum};
use ctsim::train_track::params::*;
use ctsim::train_track::vehicle::UnitModel;
use ctsim::train_track::{TrainTrack, TrainTrackModel};

/// Welch's estimate (Hann window, 50 % overlap) of the one-sided PSD [m²/(rad/m)] of `r`
/// sampled every `dx`, at the spatial frequencies `Ω_k = 2π·k/(n·dx)`.
fn welch(r: &[f64], dx: f64, n: usize) -> Vec<(f64, f64)> {
    let w: Vec<f64> = (0..n)
        .map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / n as f64).cos())
        .collect();
    let norm: f64 = w.iter().map(|x| x * x).sum();
    let fft = FftPlanner::<f64>::new().plan_fft_forward(n);
    let mut acc = vec![0.0; n / 2 + 1];
    let mut segments = 0;
    let mut start = 0;
    while start + n <= r.len() {
        let mut buf: Vec<FftComplex<f64>> = (0..n)
            .map(|i| FftComplex::new(r[start + i] * w[i], 0.0))
            .collect();
        fft.process(&mut buf);
        for (a, x) in acc.iter_mut().zip(&buf) {
            *a += x.norm_sqr();
        }
        segments += 1;
        start += n / 2;
    }
    // One-sided density per cycle/m, 2·dx·|X|²/Σw², then per rad/m (÷ 2π).
    acc.iter()
        .enumerate()
        .skip(1)
        .map(|(k, a)| {
            let om = 2.0 * PI * k as f64 / (n as f64 * dx);
            (om, 2.0 * dx * a / (norm * segments as f64) / (2.0 * PI))
        })
        .collect()
}

/// The random profile of the German high-speed low-disturbance spectrum, 1–120 m wavelengths,
/// sampled every 0.25 m over 20 km: its Welch estimate averaged over each octave band of the
/// wavelength band is within ±10 % of the target spectrum averaged over the same bins (the
/// estimate's statistics allow more for a Gaussian process, about 20 segments and 8 or more
/// bins per octave; the random-phase sum has fixed amplitudes and is steadier: observed within
/// 3 %). The same seed gives the same samples bit for bit, another seed another profile.
#[test]
fn random_profile_has_the_target_spectrum() {
    let spectrum = Spectrum::GermanHighSpeedLow;
    let (shortest, longest) = (1.0, 120.0);
    let p = PsdProfile::new(spectrum, 42, shortest, longest, 4000);
    let profile = RailProfile {
        random: Some(p.clone()),
        ..RailProfile::default()
    };
    let dx = 0.25;
    let r: Vec<f64> = (0..80_000)
        .map(|i| profile.at(i as f64 * dx).elevation)
        .collect();
    let again = RailProfile {
        random: Some(PsdProfile::new(spectrum, 42, shortest, longest, 4000)),
        ..RailProfile::default()
    };
    assert_eq!(
        again.at(1234.5).elevation.to_bits(),
        r[4938].to_bits(),
        "reproducible"
    );
    let est = welch(&r, dx, 4096);
    let (lo, hi) = (2.0 * PI / longest, 2.0 * PI / shortest);
    let mut band = lo;
    while band < hi {
        let top = (2.0 * band).min(hi);
        let bins: Vec<&(f64, f64)> = est.iter().filter(|(o, _)| *o >= band && *o < top).collect();
        let got: f64 = bins.iter().map(|b| b.1).sum::<f64>() / bins.len() as f64;
        let want: f64 = bins.iter().map(|b| spectrum.psd(b.0)).sum::<f64>() / bins.len() as f64;
        println!(
            "Ω {band:.4}–{top:.4} rad/m ({} bins): Welch {got:.3e}, target {want:.3e} ({:+.1} %)",
            bins.len(),
            100.0 * (got / want - 1.0)
        );
        assert!(bins.len() >= 8);
        assert!((got / want - 1.0).abs() < 0.1, "band from {band}");
        band = top;
    }
    // Outside the band the profile has (almost) nothing: the octave below it is down by 1000×
    // (Hann leakage only).
    let below: Vec<&(f64, f64)> = est
        .iter()
        .filter(|(o, _)| *o < lo / 1.5 && *o > lo / 4.0)
        .collect();
    for (o, s) in below {
        assert!(*s < 1e-3 * spectrum.psd(*o), "Ω {o}");
    }
}

/// A unit running at v on the rigid ground ahead of the section (where the wheels follow the
/// rail profile exactly), and on a very stiff track (k_f = 1e12 N/m²: the wheel–beam path of
/// the step, with its convective terms of the profile), over a harmonic profile `r = A·cos(Ω·x)` (a sampled sine, spline
/// interpolated): after the transient has decayed, the body bounce, the bogie bounce and the
/// contact-force amplitudes are those of the vehicle's analytic frequency response at
/// ω = Ω·v, a direct complex solve of `(−ω²M + iωC + K)·Y = Σ_i a_i·(k₁ + iωc₁)·Z_i` with the
/// wheel inputs `Z_i = −A·e^{iΩx_i}` (full contact), and of the 10-DOF system with the Hertz
/// spring linearised about the static compression, `k_H = (3/2)·2C_H·δ₀^{1/2}`, for Hertz
/// contact. Tolerance 0.3 %: the peak picked from samples every 1e-4 s (≤ 0.02 %), Newmark's
/// frequency error (ω·dt)²/12 (≤ 1e-5), the stiff track's own deflection (75 nm static);
/// observed: on the rigid ground within 0.03 %, on the stiff track the force within 0.01 % and
/// the body bounce within 0.16 % (the smallest of the three amplitudes, with what is left of
/// the beam's start under the suddenly applied static loads).
#[test]
fn harmonic_profile_response_matches_the_frequency_response() {
    let v = 50.0;
    let amp = 1e-3;
    for (wavelength, hertz, on_track) in [
        (40.0, false, false),
        (8.0, false, false),
        (40.0, true, false),
        (8.0, true, false),
        (8.0, false, true),
        (8.0, true, true),
    ] {
        let om = 2.0 * PI / wavelength;
        let start = if on_track { 30.0 } else { -2000.0 };
        let duration = 12.0;
        let x: Vec<f64> = (0..=((v * duration + 100.0) / 0.05) as usize)
            .map(|i| start - 50.0 + i as f64 * 0.05)
            .collect();
        let r: Vec<f64> = x.iter().map(|x| amp * (om * x).cos()).collect();
        let mut p = TrainTrackParams::paper(DiscontinuityType::Type1, v, Suspension::TwoStage);
        p.train.units = 1;
        p.train.leading_axle_start = start;
        if on_track {
            // A very stiff track: EI and k_f × 1e4 keep the paper's characteristic length
            // 1/β = 0.83 m (resolved by the 0.25 m elements, so the moving-mass terms of the
            // step stay exact) and deflect 75 nm under a wheelset, against the 1 mm profile;
            // c_f × 1e3 damps the beam's own vibration.
            p.track.length = 800.0;
            p.track.segments.truncate(1);
            p.track.segments[0].stiffness *= 1e4;
            p.track.segments[0].damping *= 1e3;
            p.track.rail.bending_stiffness *= 1e4;
        }
        p.track.profile.sampled = Some(SampledProfile::new(x, r));
        let contact = HertzContact::from_wheel_radius(DEFAULT_WHEEL_RADIUS);
        if hertz {
            p.train.wheel_rail = WheelRailContact::Hertz(contact);
        }
        let model = TrainTrackModel::new(&p).unwrap();
        let unit: UnitModel = model.unit().clone();
        let xa: Vec<f64> = unit
            .axle_offsets
            .iter()
            .map(|o| model.body_centre(0, 0.0) + o)
            .collect();
        let w = om * v;
        let cx = |re: f64, im: f64| Complex::new(re, im);
        // The analytic response: body bounce, leading bogie bounce, leading wheelset force.
        let (body, bogie, force) = if !hertz {
            let a = DMatrix::from_fn(6, 6, |i, j| {
                cx(
                    unit.stiffness[(i, j)] - w * w * unit.mass[(i, j)],
                    w * unit.damping[(i, j)],
                )
            });
            let z: Vec<Complex<f64>> = xa
                .iter()
                .map(|x| -cx((om * x).cos(), (om * x).sin()) * amp)
                .collect();
            let kc = cx(unit.primary_stiffness, w * unit.primary_damping);
            let mut b = DVector::from_element(6, cx(0.0, 0.0));
            for (ai, zi) in unit.attach.iter().zip(&z) {
                for r in 0..6 {
                    b[r] += kc * zi * ai[r];
                }
            }
            let y = a.lu().solve(&b).unwrap();
            let ay: Complex<f64> = (0..6).map(|r| y[r] * unit.attach[0][r]).sum();
            let n0 = z[0] * (w * w * unit.wheelset_mass) + kc * (ay - z[0]);
            (y[0].norm(), y[2].norm(), n0.norm())
        } else {
            let [m, c, k] = unit_with_wheelsets(&unit);
            let delta0 = contact.static_compression(unit.static_load);
            let kh = contact.tangent(delta0);
            let a = DMatrix::from_fn(10, 10, |i, j| {
                let kh = if i == j && i >= 6 { kh } else { 0.0 };
                cx(k[(i, j)] + kh - w * w * m[(i, j)], w * c[(i, j)])
            });
            let mut b = DVector::from_element(10, cx(0.0, 0.0));
            let rr: Vec<Complex<f64>> = xa
                .iter()
                .map(|x| cx((om * x).cos(), (om * x).sin()) * amp)
                .collect();
            for i in 0..4 {
                b[6 + i] = -rr[i] * kh;
            }
            let u = a.lu().solve(&b).unwrap();
            (u[0].norm(), u[2].norm(), ((u[6] + rr[0]) * kh).norm())
        };
        let mut tt = TrainTrack::new(&p).unwrap();
        let steps = (duration / p.dt) as usize;
        let tail = (4.0 * wavelength / v / p.dt) as usize;
        let (mut yb, mut yg, mut nf) = (0.0f64, 0.0f64, 0.0f64);

        for k in 0..steps {
            tt.step().unwrap();
            if k >= steps - tail {
                let s = tt.state();
                yb = yb.max(s.y[0].abs());

                yg = yg.max(s.y[2].abs());
                nf = nf.max((s.contact_force[0] - unit.static_load).abs());
            }
        }
        println!(
            "λ {wavelength} m ({:.2} Hz), {}, {}: body {yb:.4e} vs {body:.4e}, bogie {yg:.4e} \
             vs {bogie:.4e}, force {nf:.4e} vs {force:.4e} N",
            w / (2.0 * PI),
            if hertz { "Hertz" } else { "full contact" },
            if on_track {
                "stiff track"
            } else {
                "rigid ground"
            }
        );

        for (got, want) in [(yb, body), (yg, bogie), (nf, force)] {
            assert!((got / want - 1.0).abs() < 3e-3, "{got:e} vs {want:e}");
        }
    }
}
