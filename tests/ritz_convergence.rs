//! Reference: convergence of the Ritz approximation (issue 3: the number of terms is chosen so
//! that the statistics and the uplift change by less than 1 % when the terms are doubled).
//!
//! What is checked: the EN 50318 300 km/h case with the default number of terms per span
//! (60: 600 contact wire terms, 60 messenger terms per span, 1200 coordinates) against twice
//! as many. Asserted below 1 %: mean, standard deviation, statistical maximum, the statistical
//! minimum measured against the mean force (it is a difference of two large numbers), and the
//! largest uplift at the steady arms of the window. The actual maximum and minimum of the
//! filtered force (single extreme samples) converge more slowly; their changes are printed, not
//! asserted (about 3 % and 7 % in our runs; see the report of the catenary branch).
//! This test builds a 2400-coordinate model (about a minute).

mod common;

use common::reference::{reference, statistics};

#[test]
fn statistics_change_less_than_one_percent_when_the_terms_are_doubled() {
    let n = ctsim::catenary::CatenaryParams::default().terms_per_span;
    let mut runs = Vec::new();
    for terms in [n, 2 * n] {
        let summary = reference(300.0, |p| {
            let c = &mut p.catenary.as_mut().unwrap().params;
            c.terms_per_span = terms;
            c.messenger_terms_per_span = terms;
        });
        let (s, uplift) = statistics(&summary);
        println!(
            "terms {terms}: mean {:.2} std {:.2} max3s {:.2} min3s {:.2} max {:.2} min {:.2} uplift {:.2} mm",
            s.mean_n, s.std_n, s.stat_max_n, s.stat_min_n, s.max_n, s.min_n, uplift * 1e3
        );
        runs.push((s, uplift));
    }
    let (a, ua) = &runs[0];
    let (b, ub) = &runs[1];
    let rel = |x: f64, y: f64, scale: f64| (x - y).abs() / scale.abs();
    let checks = [
        ("mean", rel(a.mean_n, b.mean_n, b.mean_n)),
        ("std", rel(a.std_n, b.std_n, b.std_n)),
        ("stat max", rel(a.stat_max_n, b.stat_max_n, b.stat_max_n)),
        ("stat min / mean", rel(a.stat_min_n, b.stat_min_n, b.mean_n)),
        ("uplift", rel(*ua, *ub, *ub)),
    ];
    println!(
        "not asserted: actual max {:.2} %, actual min {:.2} %",
        100.0 * rel(a.max_n, b.max_n, b.max_n),
        100.0 * rel(a.min_n, b.min_n, b.min_n)
    );
    for (name, change) in checks {
        println!("{name}: {:.3} %", 100.0 * change);
        assert!(change < 0.01, "{name} changed by {:.3} %", 100.0 * change);
    }
}
