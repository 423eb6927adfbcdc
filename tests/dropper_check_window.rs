//! Reference: the exact dropper iteration (every dropper judged in every iteration,
//! `DropperCheck::All`). The default `DropperCheck::Window` judges the droppers near the
//! pantographs and the slack ones every iteration and the others in a round robin; it exists
//! for speed only.
//!
//! What is checked: the EN 50318 300 km/h statistics and uplift of both agree to 1e-4 relative
//! (they differ only if a dropper far from the pantograph goes slack between two of its
//! round-robin checks, which then takes effect up to 16 steps = 1.6 ms late).

use ctsim::catenary::DropperCheck;

mod common;

use common::reference::{reference, statistics};

#[test]
fn windowed_dropper_check_gives_the_results_of_the_full_check() {
    let mut out = Vec::new();
    for check in [DropperCheck::All, DropperCheck::default()] {
        let summary = reference(300.0, |p| {
            p.catenary.as_mut().unwrap().params.dropper_check = check;
        });
        let (s, u) = statistics(&summary);
        println!("{check:?}: {s:?}, uplift {u}");
        out.push([
            s.mean_n,
            s.std_n,
            s.stat_max_n,
            s.stat_min_n,
            s.max_n,
            s.min_n,
            u,
        ]);
    }
    for (a, b) in out[0].iter().zip(&out[1]) {
        assert!((a - b).abs() <= 1e-4 * a.abs(), "{a} vs {b}");
    }
}
