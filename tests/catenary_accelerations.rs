//! The accelerations of the catenary (docs/accelerations.md): a check
//! against a closed form, and the convergence study that decides in which frequency bands they
//! are reported.
//!
//! **Closed form.** A taut string (the contact wire of Table 2 alone: no droppers, no steady
//! arms, 3 spans = 180 m, undamped) under a point force `P(Ωt − sin Ωt)` at x = a, from rest
//! (a harmonic load on a ramp: force, its rate and its second rate all start at zero, so no
//! wave front carries a jump of the acceleration). In the modes `sin(nπx/L)` (mass ρL/2,
//! stiffness T(nπ/L)²L/2) it gives `q̈ₙ + ωₙ²qₙ = fₙ(Ωt − sin Ωt)`, `fₙ = 2P sin(nπa/L)/(ρL)`,
//! `ωₙ = nπc/L`, whose solution from rest has the acceleration
//! `q̈ₙ = fₙ Ω²/(ωₙ² − Ω²)·(sin Ωt − (Ω/ωₙ) sin ωₙt)`; the acceleration at x is
//! `Σ sin(nπx/L) q̈ₙ`, whose terms fall as 1/n². It is summed here to 20 000 terms. The force
//! is put on the wire by a pantograph made a rigid link to its base (upper and lower springs of
//! 1e10 N/m, no dampers, no static force) with a soft contact spring k_s = 0.01 N/m, its base
//! moved by `W = A(Ωt − sin Ωt)`, A = 1000 m: the wire then feels `k_s(y_h − w) ≈ k_s W` with
//! P = k_s·A = 10 N, to `w/W` ≈ 2e-5 (the wire's displacement under the force) and `m Ẅ/(K W)`
//! (the links' stretch), far below the 1 % asked. The model's acceleration at the points, `ψ(x)ᵀΦη̈`
//! ([`ctsim::catenary::WirePoints`]), with 120 terms per span (360 on the string), must match
//! the series within 1 % of its largest value over 2 s; and the head's acceleration (the
//! model's `ÿ`) the base's `AΩ² sin Ωt`.
//!
//! **Convergence.** Accelerations of a truncated series at a point converge more slowly than
//! displacements (each term's acceleration is ωₙ² times its displacement), and the moving
//! contact excites every mode. The paper's coupled case (type 1, primary only) and its
//! reference (immovable base) at 100 and at 60 m/s are run with 60, 120 and 240 Ritz terms per
//! span at dt = 1e-4 s, and with the built-in's terms at dt = 5e-5 s. In each band (20, 50,
//! 100, 200, 500 Hz and unfiltered) the peak and RMS of the contact wire at the steady arm at
//! 180 m, over the window (largest peak, quadratic mean of the RMS), of the pantograph head and
//! of its frame are compared: the change between 120 and 240 terms, and between dt and dt/2 at the
//! built-in's terms. The reported bands (`ACCELERATION_BANDS_HZ`) must be within the bounds
//! asserted below, where the numbers this study gave are stated; the ratios coupled /
//! reference (what the study reports) too. The streamed statistics of the runs' summaries are
//! also checked against those computed here from the whole series (to 1e-9).

// Index loops over parallel tables of bands and measures read better than zipped iterators.
#![allow(clippy::needless_range_loop)]

mod common;

use std::sync::atomic::AtomicBool;
use std::sync::Mutex;

use ctsim::catenary::{
    CatenaryPantographs, CatenaryParams, ModelCache, PantographParams, PantographPlacement,
    PointPlace, WireName, WirePoint, WirePoints,
};
use ctsim::coupling::BaseMotion;
use ctsim::report::{band_statistics, BandStatistics, StopReason, ACCELERATION_BANDS_HZ};
use ctsim::simulation::{self, Simulation, SimulationParams};
use std::f64::consts::PI;

#[test]
fn acceleration_of_a_taut_string_under_a_harmonic_point_load_matches_the_series() {
    let mut params = CatenaryParams {
        static_profile: false,
        ..common::bare_wires(120)
    };
    params.contact_wire.damping_ratio = 0.0;
    params.messenger.damping_ratio = 0.0;
    let (rho, t) = (
        params.contact_wire.mass_per_length,
        params.contact_wire.tension,
    );
    let len = params.length();
    let c = (t / rho).sqrt();
    let a = 0.3 * len;
    let (ks, amp) = (0.01, 1000.0);
    let p = ks * amp;
    // 0.85 Hz: between the string's 2nd (0.68 Hz) and 3rd (1.01 Hz) natural frequencies.
    let omega = 2.0 * PI * 0.85;
    let d = PantographParams::default();
    let rigid = PantographParams {
        contact_stiffness: ks,
        unilateral: false,
        ..PantographParams::two_mass(d.mass[0], d.mass[1], 1e10, 0.0, 1e10, 0.0, 0.0)
    };
    let dt = 1e-4;
    let placement = PantographPlacement {
        params: rigid,
        start: a,
    };
    let mut model = CatenaryPantographs::new(&params, &[placement], 0.0, dt).unwrap();
    // A steady-arm position (60 m), a mid-span (90 m) and a point beyond (150 m).
    let xs = [60.0, 90.0, 150.0];
    let points = WirePoints::new(
        model.model(),
        xs.iter()
            .map(|&x| WirePoint {
                wire: WireName::ContactWire,
                place: PointPlace::MidSpan,
                x,
                section: None,
            })
            .collect(),
    );
    let exact = |x: f64, t: f64, terms: usize| -> f64 {
        (1..=terms)
            .map(|n| {
                let k = n as f64 * PI / len;
                let wn = k * c;
                let f = 2.0 * p * (k * a).sin() / (rho * len);
                (k * x).sin() * f * omega * omega / (wn * wn - omega * omega)
                    * ((omega * t).sin() - omega / wn * (wn * t).sin())
            })
            .sum()
    };
    let steps = 20_000;
    let mut model_acc = vec![Vec::new(); xs.len()];
    let mut times = Vec::new();
    let mut head_error: f64 = 0.0;
    let mut acc = Vec::new();
    for step in 1..=steps {
        let time = step as f64 * dt;
        let base = BaseMotion {
            displacement: amp * (omega * time - (omega * time).sin()),
            velocity: amp * omega * (1.0 - (omega * time).cos()),
            acceleration: amp * omega * omega * (omega * time).sin(),
        };
        model.step(&[base]).unwrap();
        let head = model.state().ydd[0];
        head_error = head_error.max((head - base.acceleration).abs() / (amp * omega * omega));
        if step % 100 == 0 {
            points.evaluate(&model.state().etadd, &mut acc);
            for (m, &v) in model_acc.iter_mut().zip(&acc) {
                m.push(v);
            }
            times.push(time);
        }
    }
    println!("head: largest departure from AΩ² sin Ωt {head_error:.2e} of AΩ²");
    assert!(head_error < 1e-3, "{head_error}");
    let n_model = params.spans * params.terms_per_span;
    for (i, &x) in xs.iter().enumerate() {
        let full: Vec<f64> = times.iter().map(|&t| exact(x, t, 20_000)).collect();
        let same: Vec<f64> = times.iter().map(|&t| exact(x, t, n_model)).collect();
        let scale = full.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let err = |r: &[f64]| {
            model_acc[i]
                .iter()
                .zip(r)
                .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()))
                / scale
        };
        let (e_full, e_same) = (err(&full), err(&same));
        println!(
            "x = {x} m: largest |a| {scale:.4} m/s²; model against the series of 20 000 terms \
             {:.3} %, of its own {n_model} terms {:.3} %",
            100.0 * e_full,
            100.0 * e_same
        );
        assert!(scale > 0.1, "x = {x}: {scale}");
        assert!(e_full < 0.01, "x = {x}: {:.3} %", 100.0 * e_full);
    }
}

/// The bands of the study: the reported ones and, to show where convergence ends, wider ones
/// (`f64::INFINITY`: unfiltered).
const STUDY_BANDS: [f64; 6] = [20.0, 50.0, 100.0, 200.0, 500.0, f64::INFINITY];

/// The eight measures of the study table in one band: peak and RMS at the steady arm at 180 m,
/// over the window, of the head, of the frame.
#[derive(Debug, Clone, Copy)]
struct Measures([f64; 8]);

const MEASURE_NAMES: [&str; 8] = [
    "arm peak",
    "arm rms",
    "window peak",
    "window rms",
    "head peak",
    "head rms",
    "frame peak",
    "frame rms",
];

/// A run's measures in every band of [`STUDY_BANDS`], from its whole series.
fn run_measures(params: &SimulationParams, models: &ModelCache) -> Vec<Measures> {
    let mut sim = Simulation::with_models(params, models).expect("valid");
    let scene = sim.scene();
    let cat = scene.catenary.clone().expect("catenary");
    let setup = params.catenary.as_ref().unwrap();
    let (from, to) = setup.evaluation;
    let dt = params.train_track.dt;
    let points = cat.acceleration_points.clone();
    let mut series = vec![Vec::new(); points.len() + 2];
    let mut position = Vec::new();
    let outcome = simulation::run(&mut sim, &AtomicBool::new(false), |frame| {
        if frame.step > 0 {
            position.push(frame.contact[0].position);
            for (s, &a) in series.iter_mut().zip(&frame.wire_acceleration) {
                s.push(a);
            }
            series[points.len()].push(frame.pantograph_acceleration[0][0]);
            series[points.len() + 1].push(frame.pantograph_acceleration[0][1]);
        }
        true
    });
    assert_eq!(outcome, simulation::RunOutcome::Completed);
    let stats = |x: &[f64], band: f64| -> BandStatistics {
        let b = if band.is_finite() { band } else { 1e12 };
        band_statistics(&position, x, dt, from, to, b).expect("window reached")
    };
    let arm = points
        .iter()
        .position(|p| p.place == PointPlace::SteadyArm && (p.x - 180.0).abs() < 1.0)
        .expect("steady arm at 180 m");
    let contact: Vec<usize> = (0..points.len())
        .filter(|&i| points[i].wire == WireName::ContactWire)
        .collect();
    // The summary's streamed statistics equal the whole series' in the reported bands.
    let summary = sim.summary(StopReason::Completed, 0.0);
    let acc = summary.accelerations.expect("accelerations");
    for (b, &band) in ACCELERATION_BANDS_HZ.iter().enumerate() {
        for (i, p) in acc.points.iter().enumerate() {
            let r = stats(&series[i], band);
            let s = p.bands[b];
            assert!(
                (s.peak_m_s2 - r.peak_m_s2).abs() <= 1e-9 * r.peak_m_s2
                    && (s.rms_m_s2 - r.rms_m_s2).abs() <= 1e-9 * r.rms_m_s2,
                "{band} Hz at {}: {s:?} against {r:?}",
                p.x_m
            );
        }
    }
    STUDY_BANDS
        .iter()
        .map(|&band| {
            let a = stats(&series[arm], band);
            let window: Vec<BandStatistics> =
                contact.iter().map(|&i| stats(&series[i], band)).collect();
            let h = stats(&series[points.len()], band);
            let f = stats(&series[points.len() + 1], band);
            Measures([
                a.peak_m_s2,
                a.rms_m_s2,
                window.iter().map(|w| w.peak_m_s2).fold(0.0, f64::max),
                (window.iter().map(|w| w.rms_m_s2 * w.rms_m_s2).sum::<f64>() / window.len() as f64)
                    .sqrt(),
                h.peak_m_s2,
                h.rms_m_s2,
                f.peak_m_s2,
                f.rms_m_s2,
            ])
        })
        .collect()
}

/// A case of the study: the built-in `name` with `terms` Ritz terms per span (both wires) and
/// the time step divided by `dt_divisor`.
fn variant(name: &str, terms: usize, dt_divisor: f64) -> SimulationParams {
    let mut p = ctsim::scenario::load(name).expect("built-in").params;
    let c = &mut p.catenary.as_mut().unwrap().params;
    c.terms_per_span = terms;
    c.messenger_terms_per_span = terms;
    p.train_track.dt /= dt_divisor;
    p.display_rate = 1.0;
    p
}

/// Largest relative change of each measure between `a` and `b` (relative to `b`), per band.
fn changes(a: &[Measures], b: &[Measures]) -> Vec<[f64; 8]> {
    a.iter()
        .zip(b)
        .map(|(x, y)| {
            let mut out = [0.0; 8];
            for ((o, a), b) in out.iter_mut().zip(&x.0).zip(&y.0) {
                *o = (a - b).abs() / b.abs();
            }
            out
        })
        .collect()
}

fn band_name(b: f64) -> String {
    if b.is_finite() {
        format!("≤ {b} Hz")
    } else {
        "unfiltered".to_owned()
    }
}

fn print_changes(what: &str, c: &[[f64; 8]]) {
    println!("{what}");
    for (band, row) in STUDY_BANDS.iter().zip(c) {
        let cells: Vec<String> = row.iter().map(|v| format!("{:>7.2}%", 100.0 * v)).collect();
        println!("  {:<11} {}", band_name(*band), cells.join(" "));
    }
}

#[test]
fn acceleration_bands_converge_in_the_ritz_terms_and_the_time_step() {
    // (name, built-in terms per span) of each speed's coupled case and reference.
    let speeds = [
        ("paper_type1_v100_primary_only", "paper_reference_v100", 120),
        ("paper_type1_v60_primary_only", "paper_reference_v60", 60),
    ];
    let mut cases: Vec<(String, usize, f64)> = Vec::new();
    for (coupled, reference, _) in speeds {
        for name in [coupled, reference] {
            for terms in [60, 120, 240] {
                cases.push((name.to_owned(), terms, 1.0));
            }
        }
    }
    for (coupled, reference, terms) in speeds {
        for name in [coupled, reference] {
            cases.push((name.to_owned(), terms, 2.0));
        }
    }
    let models = ModelCache::new();
    let results: Mutex<Vec<Option<Vec<Measures>>>> = Mutex::new(vec![None; cases.len()]);
    let next = std::sync::atomic::AtomicUsize::new(0);
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some((name, terms, div)) = cases.get(i) else {
                    break;
                };
                let m = run_measures(&variant(name, *terms, *div), &models);
                results.lock().unwrap()[i] = Some(m);
            });
        }
    });
    let results: Vec<Vec<Measures>> = results
        .into_inner()
        .unwrap()
        .into_iter()
        .map(Option::unwrap)
        .collect();
    let get = |name: &str, terms: usize, div: f64| -> &Vec<Measures> {
        let i = cases
            .iter()
            .position(|(n, t, d)| n == name && *t == terms && *d == div)
            .unwrap();
        &results[i]
    };
    let ratio = |c: &[Measures], r: &[Measures]| -> Vec<Measures> {
        c.iter()
            .zip(r)
            .map(|(c, r)| {
                let mut out = [0.0; 8];
                for ((o, a), b) in out.iter_mut().zip(&c.0).zip(&r.0) {
                    *o = a / b;
                }
                Measures(out)
            })
            .collect()
    };
    println!("measures: {}", MEASURE_NAMES.join(", "));
    let largest = |c: &[[f64; 8]], b: usize| c[b].iter().copied().fold(0.0, f64::max);
    // Per speed and band: the largest change of any measure of the coupled case or the
    // reference, 120 → 240 terms, built-in terms → 240, dt → dt/2; and of any ratio coupled /
    // reference, built-in terms → 240 and dt → dt/2.
    let mut worst = Vec::new();
    for (coupled, reference, terms) in speeds {
        for name in [coupled, reference] {
            for t in [60, 120, 240] {
                println!("{name}, {t} terms:");
                for (band, m) in STUDY_BANDS.iter().zip(get(name, t, 1.0)) {
                    let cells: Vec<String> = m.0.iter().map(|v| format!("{v:>9.3}")).collect();
                    println!("  {:<11} {}", band_name(*band), cells.join(" "));
                }
            }
        }
        let mut w = vec![[0.0_f64; 5]; STUDY_BANDS.len()];
        for name in [coupled, reference] {
            let t = changes(get(name, 120, 1.0), get(name, 240, 1.0));
            print_changes(&format!("{name}: change 120 → 240 terms per span"), &t);
            let tb = changes(get(name, terms, 1.0), get(name, 240, 1.0));
            print_changes(
                &format!("{name}: change {terms} (built-in) → 240 terms per span"),
                &tb,
            );
            let d = changes(get(name, terms, 1.0), get(name, terms, 2.0));
            print_changes(
                &format!("{name}: change dt → dt/2 at {terms} terms per span"),
                &d,
            );
            for b in 0..STUDY_BANDS.len() {
                w[b][0] = w[b][0].max(largest(&t, b));
                w[b][1] = w[b][1].max(largest(&tb, b));
                w[b][2] = w[b][2].max(largest(&d, b));
            }
        }
        let r = |t: usize, d: f64| ratio(get(coupled, t, d), get(reference, t, d));
        let rt = changes(&r(terms, 1.0), &r(240, 1.0));
        let rd = changes(&r(terms, 1.0), &r(terms, 2.0));
        print_changes(
            &format!("{coupled} / {reference}: ratios, {terms} → 240 terms"),
            &rt,
        );
        print_changes(&format!("{coupled} / {reference}: ratios, dt → dt/2"), &rd);
        for b in 0..STUDY_BANDS.len() {
            w[b][3] = largest(&rt, b);
            w[b][4] = largest(&rd, b);
            println!(
                "{coupled}: {}: largest change {:.2} % (120 → 240 terms), {:.2} % ({terms} → 240), \
                 {:.2} % (dt → dt/2); ratios {:.3} % ({terms} → 240), {:.3} % (dt → dt/2)",
                band_name(STUDY_BANDS[b]),
                100.0 * w[b][0],
                100.0 * w[b][1],
                100.0 * w[b][2],
                100.0 * w[b][3],
                100.0 * w[b][4],
            );
        }
        worst.push(w);
    }
    // The reported band (20 Hz): measured at 100 m/s 3.81 % (120 → 240, the head's RMS; the
    // built-in has 120), 0.10 % (dt); ratios 0.12 %, 0.004 %. At 60 m/s 1.12 % (120 → 240),
    // 2.77 % (60 → 240, the built-in's 60), 0.01 % (dt); ratios 1.55 % (the frame's peak; the
    // others ≤ 0.76 %), 0.013 %.
    for (w, (coupled, _, _)) in worst.iter().zip(speeds) {
        for &band in &ACCELERATION_BANDS_HZ {
            let b = STUDY_BANDS.iter().position(|&x| x == band).unwrap();
            let [t, tb, d, rt, rd] = w[b];
            assert!(
                t < 0.05 && tb < 0.05,
                "{coupled} ≤ {band} Hz: terms {t} {tb}"
            );
            assert!(d < 0.005, "{coupled} ≤ {band} Hz: dt {d}");
            assert!(
                rt < 0.02 && rd < 0.001,
                "{coupled} ≤ {band} Hz: ratios {rt} {rd}"
            );
        }
        // Why no wider band is reported: ≤ 200 Hz has not converged in the Ritz terms (measured
        // 55 % at 100 m/s, 40 % at 60 m/s between 120 and 240 terms), nor ≤ 50 Hz at 100 m/s
        // (11 %, the head's RMS) or with the 60 m/s built-in's 60 terms (28 %, the window's
        // peak); the time step has (≤ 0.13 % in every band).
        let at = |f: f64| STUDY_BANDS.iter().position(|&x| x == f).unwrap();
        assert!(
            w[at(200.0)][0] > 0.2,
            "{coupled}: 200 Hz {:?}",
            w[at(200.0)]
        );
        assert!(w[at(50.0)][1] > 0.08, "{coupled}: 50 Hz {:?}", w[at(50.0)]);
        for (b, row) in w.iter().enumerate() {
            assert!(
                row[2] < 0.005,
                "{coupled}: dt in {} {:?}",
                band_name(STUDY_BANDS[b]),
                row
            );
        }
    }
}
