//! Reference: Newmark's average-acceleration method is second-order accurate (halving dt cuts
//! the error by about 4; e.g. Hughes, *The Finite Element Method*, §9.1).
//!
//! What is checked: the EN 50318 300 km/h case at dt = 2e-4, 1e-4 and 5e-5 s. The changes of
//! the statistics between successive time steps must shrink (by a factor > 2, allowing for the
//! non-smooth dropper and the filter; second order would give 4), and at dt = 1e-4 s (the
//! reference step) the change to 5e-5 s must stay below 1 % for the mean, the standard deviation,
//! the statistical maximum and the uplift.

mod common;

use common::reference::{reference, statistics};

#[test]
fn statistics_converge_with_the_time_step() {
    let mut v = Vec::new();
    for dt in [2e-4, 1e-4, 5e-5] {
        let summary = reference(300.0, |p| p.train_track.dt = dt);
        let (s, u) = statistics(&summary);
        println!(
            "dt {dt:e}: mean {:.3} std {:.3} max3s {:.3} uplift {:.3} mm",
            s.mean_n,
            s.std_n,
            s.stat_max_n,
            u * 1e3
        );
        v.push([s.mean_n, s.std_n, s.stat_max_n, u]);
    }
    let names = ["mean", "std", "stat max", "uplift"];
    for (q, name) in names.iter().enumerate() {
        let (d1, d2) = ((v[0][q] - v[1][q]).abs(), (v[1][q] - v[2][q]).abs());
        println!(
            "{name}: change {d1:.3e} then {d2:.3e} (ratio {:.2})",
            d1 / d2
        );
        assert!(
            d2 < d1 / 2.0 || d2 < 1e-4 * v[2][q].abs(),
            "{name}: {d1} then {d2}"
        );
        assert!(d2 < 0.01 * v[2][q].abs());
    }
}
