//! The active region of the track solve (the `train_track` module documentation, "The active
//! region"): solving the beam only where the train and its wake are must give the results of
//! solving the whole beam every step. References:
//! - one step from the same state, active region against the whole beam by the same factor:
//!   what the region leaves out, alone. The target is 1e-12 relative; the bound here is
//!   1e-15 in every quantity (measured: 5e-24 in q, 4e-19 in q'', exactly 0 in the forces);
//! - a whole run (3500 steps): two whole-beam solves that differ only in the order of their
//!   arithmetic (the plain and the split factor) set the rounding level of the scheme itself
//!   (Newmark's acceleration amplifies a rounding of the displacement by a0 = 4/dt², and the
//!   runs drift apart to ~3e-12 in the contact forces, ~1e-9 in q''); the active region must
//!   stay within 10 times that level in every quantity (measured: 0.3 to 1.6 times).

use ctsim::train_track::params::{DiscontinuityType, Suspension, TrainTrackParams};
use ctsim::train_track::{BeamSolve, TrainTrack, TrainTrackState};

/// Largest |a − b| over the largest |b|.
fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let diff = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    if scale == 0.0 {
        diff
    } else {
        diff / scale
    }
}

/// A kilometre of track with the 50-fold stiffness step 150 m in, two units at 100 m/s.
fn long_track(ty: DiscontinuityType) -> TrainTrackParams {
    let mut p = TrainTrackParams::paper(ty, 100.0, Suspension::TwoStage);
    p.track.length = 1000.0;
    p.track.segments[1].start = 150.0;
    p.train.units = 2;
    p
}

/// The quantities compared, by name.
fn quantities(s: &TrainTrackState) -> [(&'static str, &[f64]); 8] {
    [
        ("q", &s.q),
        ("q'", &s.qd),
        ("q''", &s.qdd),
        ("vehicle y", &s.y),
        ("vehicle y'", &s.yd),
        ("vehicle y''", &s.ydd),
        ("contact force", &s.contact_force),
        ("wheel deflection", &s.wheel_deflection),
    ]
}

fn with(tt: &TrainTrack, solve: BeamSolve) -> TrainTrack {
    let mut t = tt.clone();
    t.set_beam_solve(solve);
    t
}

fn compare(p: &TrainTrackParams, steps: u64) {
    let mut active = TrainTrack::new(p).unwrap();
    let mut whole = with(&active, BeamSolve::Whole);
    let mut split = with(&active, BeamSolve::WholeSplit);
    let n = active.state().q.len();
    let mut widest = 0;
    for k in 1..=steps {
        // One step from the same state: the truncation of the region alone.
        if k % 500 == 0 {
            let mut one = with(&active, BeamSolve::Whole);
            let mut region = active.clone();
            one.step().unwrap();
            region.step().unwrap();
            for ((name, x), (_, y)) in quantities(region.state())
                .into_iter()
                .zip(quantities(one.state()))
            {
                let d = relative_difference(x, y);
                assert!(d <= 1e-15, "one step at {k}: {name} differs by {d:e}");
            }
        }
        active.step().unwrap();
        whole.step().unwrap();
        split.step().unwrap();
        widest = widest.max(active.support().len());
    }
    let (a, w, s) = (active.state(), whole.state(), split.state());
    for (((name, x), (_, y)), (_, z)) in quantities(a)
        .into_iter()
        .zip(quantities(w))
        .zip(quantities(s))
    {
        let d = relative_difference(x, y);
        let floor = relative_difference(z, y);

        assert!(
            d <= 10.0 * floor.max(1e-15),
            "{name}: the active region differs by {d:e}, two whole-beam solves by {floor:e}"
        );
    }
    // The comparison means something only if the region was active: the train and its wake
    // covered a small part of the beam, and the whole-beam solve moved the rest by nothing.
    let support = active.support();
    assert!(!support.is_empty(), "the beam under the train moves");
    assert!(
        2 * widest < n,
        "the active region stayed small: at most {widest} of {n} DOFs"
    );
    let outside = w.q[..support.start]
        .iter()
        .chain(&w.q[support.end..])
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let peak = w.q.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(
        outside <= 1e-15 * peak,
        "outside the active region the whole-beam solve is negligible: {outside:e} of {peak:e}"
    );
}

#[test]
fn active_region_matches_the_whole_beam_solve_over_a_stiffness_step() {
    // 0.35 s: the train enters, crosses the step at 150 m and runs on past it.
    compare(&long_track(DiscontinuityType::Type1), 3500);
}

#[test]
fn active_region_matches_the_whole_beam_solve_onto_the_soft_side() {
    compare(&long_track(DiscontinuityType::Type2), 3500);
}

#[test]
fn a_beam_at_rest_has_an_empty_support_and_a_moving_one_follows_the_train() {
    let p = long_track(DiscontinuityType::Type1);
    let mut tt = TrainTrack::new(&p).unwrap();
    assert!(tt.support().is_empty());
    let mut whole = with(&tt, BeamSolve::Whole);
    let mut ends = Vec::new();
    for k in 0..4000 {
        tt.step().unwrap();
        whole.step().unwrap();
        if k % 1000 == 999 {
            ends.push(tt.support().end);
        }
    }
    let dofs_per_metre = tt.state().q.len() as f64 / p.track.length;
    // The region's front runs ahead of the leading axle, and no further than where the
    // whole-beam solution (the reference) falls below the trimming level, by the same rule
    // (all of q, q', q'' below ACTIVE_TRUNCATION of their largest), plus the solve's margin.
    let lead = tt.model().leading_axle(tt.state().time);
    let front = *ends.last().unwrap();
    assert!(
        front as f64 / dofs_per_metre > lead,
        "front {front} (DOF) ahead of the leading axle at {lead} m"
    );
    let w = whole.state();
    let limit = |v: &[f64]| {
        v.iter().fold(0.0f64, |m, x| m.max(x.abs())) * ctsim::train_track::ACTIVE_TRUNCATION
    };
    let (lq, lv, la) = (limit(&w.q), limit(&w.qd), limit(&w.qdd));
    let reference = (0..w.q.len())
        .rev()
        .find(|&i| w.q[i].abs() > lq || w.qd[i].abs() > lv || w.qdd[i].abs() > la)
        .map_or(0, |i| i + 1);
    let margin = tt.model().inverse_half_width() + 4;
    assert!(
        front <= reference + margin,
        "front {front} (DOF), the whole-beam solution above the trimming level up to \
         {reference}, margin {margin}"
    );
    // And it advances with the train.
    assert!(ends.windows(2).all(|w| w[1] > w[0]), "{ends:?}");
}
