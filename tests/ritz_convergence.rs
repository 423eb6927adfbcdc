//! Reference: convergence of the Ritz approximation. The number of terms is chosen so that the
//! statistics and the uplift change by less than 1 % when the terms are doubled.
//!
//! What is checked: the EN 50318 300 km/h case, with the contact against the contact wire's
//! static profile (the default, docs/model.md §3.4), at 60, 120 and 240 terms per span (each
//! wire; 1200, 2400 and 4800 Ritz coordinates). Asserted below 1 % between 120 (the built-in's
//! value) and 240: the mean, the standard deviation, the statistical maximum, the statistical
//! minimum measured against the mean force (it is a difference of two large numbers), and the
//! largest uplift at the steady arms of the window. The actual maximum and minimum of the
//! filtered force (single extreme samples) converge more slowly; their changes are printed, not
//! asserted.
//!
//! Why 120 and not the format's default 60: the head follows the wire's sag between the
//! droppers, a geometric wave with kinks at the droppers, and its response needs finer
//! wavelengths. 60 terms leave σ 3.1 % above the 240-term value, where the level wire had been
//! converged to < 1 % at 60. The changes from 60 to 240 are printed.
//!
//! This test builds a 4800-coordinate model (about a minute on 2 cores, 1 GB) and runs it for
//! about 5 simulated seconds.

mod common;

use common::reference::{reference, statistics};

#[test]
fn statistics_change_less_than_one_percent_when_the_terms_are_doubled() {
    let mut runs = Vec::new();
    for terms in [60, 120, 240] {
        let summary = reference(300.0, |p| {
            let c = &mut p.catenary.as_mut().unwrap().params;
            assert!(c.static_profile, "the built-in runs on the static profile");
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
    let rel = |x: f64, y: f64, scale: f64| (x - y).abs() / scale.abs();
    let changes = |(a, ua): &(ctsim::report::ContactForceStatistics, f64),
                   (b, ub): &(ctsim::report::ContactForceStatistics, f64)| {
        [
            ("mean", rel(a.mean_n, b.mean_n, b.mean_n)),
            ("std", rel(a.std_n, b.std_n, b.std_n)),
            ("stat max", rel(a.stat_max_n, b.stat_max_n, b.stat_max_n)),
            ("stat min / mean", rel(a.stat_min_n, b.stat_min_n, b.mean_n)),
            ("uplift", rel(*ua, *ub, *ub)),
            ("actual max (not asserted)", rel(a.max_n, b.max_n, b.max_n)),
            ("actual min (not asserted)", rel(a.min_n, b.min_n, b.min_n)),
        ]
    };
    for (name, change) in changes(&runs[0], &runs[2]) {
        println!("60 vs 240 terms, {name}: {:.3} %", 100.0 * change);
    }
    for (name, change) in changes(&runs[1], &runs[2]) {
        println!("120 vs 240 terms, {name}: {:.3} %", 100.0 * change);
        if !name.contains("not asserted") {
            assert!(change < 0.01, "{name} changed by {:.3} %", 100.0 * change);
        }
    }
}
