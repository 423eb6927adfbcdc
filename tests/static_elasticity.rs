//! Reference: a direct static solve of the same cable equations (docs/model.md §5, "static
//! elasticity"). Messenger: strings of tension H between rigid supports plus the common tension
//! increment (EA/L_e)(∫z₀'w)²; contact wire: a string of tension T fixed at the section ends with
//! the steady-arm springs; droppers: springs of stiffness k between the wires. The direct solve
//! uses finite differences on a 0.5 m grid that has a node at every dropper, support and force
//! point: for strings loaded only at nodes the exact solution is piecewise linear and the
//! three-point scheme (and the trapezoidal ∫w) reproduces it exactly at the nodes, so the grid
//! solve is the exact static solution of the model, not an approximation of it.
//!
//! What is checked: the elasticity (uplift per unit upward force at the same point) along the
//! central spans of a 4-span catenary with the default parameters, Ritz model (default terms,
//! residual-flexibility correction on, which adds the closed-form flexibility of the omitted
//! contact wire terms at the force point) against the direct solve: the RMS difference over the
//! points below 1 %, the largest below 2 %, both smaller with 60 terms than with 30. The largest
//! difference (1.7 %) is with the force right on a dropper: there the omitted terms are counted
//! as the bare string's both at the force point and in series with the dropper, which slightly
//! overstates the flexibility; between droppers the difference is a few 0.1 %. As in a simple catenary the elasticity is largest in the
//! middle third of each span and smallest in the support region (within 6 m of the support).
//! The minimum itself sits at the first dropper, not at the support: the hinged steady arm
//! (200 N/m) gives hardly any vertical support, so at the support the contact wire is the middle
//! of a 10 m free length between the droppers at ±5 m.

use ctsim::catenary::{CatenaryPantographs, CatenaryParams, CatenaryStatics};
use nalgebra::{DMatrix, DVector};

/// Direct static solve: elasticity at each x in `xs` (multiples of h).
fn direct_elasticity(p: &CatenaryParams, xs: &[f64], h: f64) -> Vec<f64> {
    let l = p.span_length;
    let len = p.length();
    let m = (l / h).round() as usize; // intervals per span
    let mc = (len / h).round() as usize;
    let nm = p.spans * (m - 1);
    let n = nm + mc - 1;
    let mi = |x: f64| -> Option<usize> {
        let s = (x / l).floor() as usize;
        let i = ((x - s as f64 * l) / h).round() as usize;
        (i > 0 && i < m).then(|| s * (m - 1) + i - 1)
    };
    let ci = |x: f64| -> Option<usize> {
        let i = (x / h).round() as usize;
        (i > 0 && i < mc).then(|| nm + i - 1)
    };
    let mut k = DMatrix::<f64>::zeros(n, n);
    let hm = p.messenger.tension;
    for s in 0..p.spans {
        for i in 1..m {
            let a = s * (m - 1) + i - 1;
            k[(a, a)] += 2.0 * hm / h;
            if i > 1 {
                k[(a, a - 1)] -= hm / h;
            }
            if i + 1 < m {
                k[(a, a + 1)] -= hm / h;
            }
        }
    }
    // Common tension increment (same Irvine L_e as the Ritz model).
    let st = CatenaryStatics::new(p);
    let f = st.messenger_sag;
    let le = len * (1.0 + 8.0 * (f / l).powi(2));
    let coef = p.messenger_axial_stiffness / le * (8.0 * f / (l * l)).powi(2);
    let g = DVector::from_fn(n, |i, _| if i < nm { h } else { 0.0 });
    k += coef * &g * g.transpose();
    let t = p.contact_wire.tension;
    for i in 1..mc {
        let a = nm + i - 1;
        k[(a, a)] += 2.0 * t / h;
        if i > 1 {
            k[(a, a - 1)] -= t / h;
        }
        if i + 1 < mc {
            k[(a, a + 1)] -= t / h;
        }
    }
    for xs_ in p.support_positions() {
        let a = ci(xs_).unwrap();
        k[(a, a)] += p.steady_arm.stiffness;
    }
    for xd in p.dropper_positions() {
        let (a, b) = (mi(xd).unwrap(), ci(xd).unwrap());
        let kd = p.droppers.stiffness;
        k[(a, a)] += kd;
        k[(b, b)] += kd;
        k[(a, b)] -= kd;
        k[(b, a)] -= kd;
    }
    let lu = k.lu();
    xs.iter()
        .map(|&x| {
            let a = ci(x).unwrap();
            let mut rhs = DVector::zeros(n);
            rhs[a] = 1.0;
            lu.solve(&rhs).unwrap()[a]
        })
        .collect()
}

#[test]
fn ritz_elasticity_matches_the_direct_static_solve() {
    let p = CatenaryParams {
        spans: 4,
        ..CatenaryParams::default()
    };
    let xs: Vec<f64> = (0..=40).map(|i| 60.0 + 3.0 * i as f64).collect(); // spans 2 and 3
    let direct = direct_elasticity(&p, &xs, 0.5);
    let mut max_err = Vec::new();
    let mut rms_err = Vec::new();
    for terms in [30, 60] {
        let q = CatenaryParams {
            terms_per_span: terms,
            messenger_terms_per_span: terms,
            ..p.clone()
        };
        let m = CatenaryPantographs::new(&q, &[], 0.0, 1e-4).unwrap();
        let ritz = m.model().static_elasticity(&xs).unwrap();
        let err = ritz
            .iter()
            .zip(&direct)
            .map(|(r, d)| (r - d).abs() / d)
            .fold(0.0, f64::max);
        let rms = (ritz
            .iter()
            .zip(&direct)
            .map(|(r, d)| ((r - d) / d).powi(2))
            .sum::<f64>()
            / xs.len() as f64)
            .sqrt();
        println!("terms {terms}: max relative difference {err:.3e}, rms {rms:.3e}");
        rms_err.push(rms);
        if terms == 60 {
            for ((x, r), d) in xs.iter().zip(&ritz).zip(&direct) {
                println!(
                    "x = {x:6.1} m: Ritz {:.4} mm/N, direct {:.4} mm/N",
                    r * 1e3,
                    d * 1e3
                );
            }
        }
        max_err.push(err);
    }
    assert!(max_err[1] < 0.02, "{max_err:?}");
    assert!(rms_err[1] < 0.01, "{rms_err:?}");
    assert!(max_err[1] < max_err[0], "{max_err:?}");
    assert!(rms_err[1] < rms_err[0], "{rms_err:?}");
    // Largest in the span interior, smallest at the supports (x = 60, 120, 180).
    for span in [1usize, 2] {
        let idx: Vec<usize> = (0..xs.len())
            .filter(|&i| xs[i] >= span as f64 * 60.0 && xs[i] <= (span + 1) as f64 * 60.0)
            .collect();
        let (imax, _) = idx
            .iter()
            .map(|&i| (i, direct[i]))
            .fold((0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a });
        let xm = xs[imax] - span as f64 * 60.0;
        assert!(
            (20.0..=40.0).contains(&xm),
            "maximum at {xm} m into the span"
        );
        let (imin, _) = idx
            .iter()
            .map(|&i| (i, direct[i]))
            .fold((0, f64::MAX), |a, b| if b.1 < a.1 { b } else { a });
        let xmin = xs[imin] - span as f64 * 60.0;
        assert!(
            !(6.0..=54.0).contains(&xmin),
            "minimum at {xmin} m into the span, not in a support region"
        );
    }
}
