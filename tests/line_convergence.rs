//! Convergence of the realistic line, `line_s25` (docs/line-parameters.md, docs/model.md
//! §3.10), in the catenary's element length and in the time step, on the coupled built-in as
//! it is (two pantographs 200 m apart at 250 km/h, the stitched System 25 catenary).
//!
//! The run: the built-in for 22 s, the leading contact point from −1.25 m to 1526 m, through
//! the first tension section, its overlap with the second (1260–1440 m), and into the second;
//! the second pantograph reaches 1326 m, inside the overlap. What is compared: each
//! pantograph's contact-force statistics over the evaluation window (EN 50317: the 20 Hz
//! filtered force's σ, maximum and minimum).
//!
//! Reference: the FE strings converge in the element length h at second order (linear
//! elements) and Newmark's average-acceleration rule in the time step at second order (e.g.
//! Hughes, *The Finite Element Method*, §9.1). The dropper's slack and the contact's
//! unilateral law are not smooth, so the test asks the changes of σ between successive
//! refinements to shrink (not by the factor 4) and the built-in's discretisation (h = 0.25 m,
//! dt = 2e-4 s), measured against the next finer, to be within an eighth of the half-width of
//! the range EN 50318 accepts for each statistic at 250 km/h, relative to the range's middle
//! (`ctsim::catenary::en50318::ranges`: σ 26–31 N gives 1.10 %, the maximum 175–210 N 1.14 %,
//! the minimum 50–75 N 2.50 %): an error the validation of a model could not see.

use ctsim::catenary::CatenaryMethod;
use ctsim::report::ContactForceStatistics;
use ctsim::scenario;
use ctsim::simulation::{EndCondition, SimulationParams};

/// The built-in `line_s25` run for 22 s with its catenary's elements at most `h` metres long and
/// the time step `dt`: each pantograph's contact-force statistics.
fn run(h: f64, dt: f64) -> Vec<ContactForceStatistics> {
    let mut p: SimulationParams = scenario::load("line_s25").unwrap().params;
    assert_eq!(p.train_track.dt, 2e-4, "the built-in's time step");
    p.train_track.dt = dt;
    match &mut p.catenary.as_mut().unwrap().params.method {
        CatenaryMethod::Fe(f) => {
            assert_eq!(f.element_length, 0.25, "the built-in's element length");
            f.element_length = h;
        }
        CatenaryMethod::Ritz => panic!("a line is FE"),
    }
    p.end = EndCondition::Duration(22.0);
    let s = ctsim::validation::run(&p).unwrap();
    let stats: Vec<ContactForceStatistics> = s
        .pantographs
        .iter()
        .map(|p| p.contact_force.clone().expect("in the window"))
        .collect();
    for (i, c) in stats.iter().enumerate() {
        println!(
            "h {h} m, dt {dt:e} s, pantograph {}: Fm {:.3} sigma {:.3} max {:.3} min {:.3} N",
            i + 1,
            c.mean_n,
            c.std_n,
            c.max_n,
            c.min_n
        );
    }
    stats
}

/// Relative change of each pantograph's σ, maximum and minimum from `a` to `b`, against `b`.
fn changes(a: &[ContactForceStatistics], b: &[ContactForceStatistics]) -> Vec<[f64; 3]> {
    a.iter()
        .zip(b)
        .map(|(a, b)| {
            [
                ((a.std_n - b.std_n) / b.std_n).abs(),
                ((a.max_n - b.max_n) / b.max_n).abs(),
                ((a.min_n - b.min_n) / b.min_n).abs(),
            ]
        })
        .collect()
}

/// The tolerances on the relative changes of σ, the maximum and the minimum: an eighth of the
/// half-width of each one's EN 50318 range at 250 km/h, relative to its middle.
fn tolerances() -> [f64; 3] {
    let r = ctsim::catenary::en50318::ranges(250.0).unwrap();
    // The rows: mean, σ, Fm + 3σ, Fm − 3σ, actual max, actual min, uplift, loss.
    let (sigma, max, min) = (r[1].2, r[4].2, r[5].2);
    [sigma, max, min].map(|(lo, hi)| (hi - lo) / (hi + lo) / 8.0)
}

/// Three runs from coarse to fine: σ's changes shrink for each pantograph (or are below 0.1 %,
/// where the dropper's and the contact's non-smooth events set the level rather than the
/// discretisation), and the middle one (the built-in's) is within [`tolerances`] of the finest
/// in σ, the maximum and the minimum.
fn check(what: &str, runs: &[Vec<ContactForceStatistics>; 3]) {
    let tolerance = tolerances();
    let coarse = changes(&runs[0], &runs[1]);
    let fine = changes(&runs[1], &runs[2]);
    for (p, (c, f)) in coarse.iter().zip(&fine).enumerate() {
        println!(
            "{what}, pantograph {}: sigma {:.3} % then {:.3} %, max {:.3} % then {:.3} %, \
             min {:.3} % then {:.3} %",
            p + 1,
            100.0 * c[0],
            100.0 * f[0],
            100.0 * c[1],
            100.0 * f[1],
            100.0 * c[2],
            100.0 * f[2]
        );
        assert!(
            f[0] < c[0] || f[0] < 1e-3,
            "{what}, pantograph {}: sigma does not converge ({} then {})",
            p + 1,
            c[0],
            f[0]
        );
        for (q, name) in ["sigma", "max", "min"].iter().enumerate() {
            assert!(
                f[q] < tolerance[q],
                "{what}, pantograph {}: the built-in's {name} is {:.3} % from the finer run \
                 (tolerance {:.3} %)",
                p + 1,
                100.0 * f[q],
                100.0 * tolerance[q]
            );
        }
    }
}

#[test]
fn the_realistic_line_converges_in_the_element_length_and_the_time_step() {
    let built_in = run(0.25, 2e-4);
    check(
        "element length 0.5, 0.25, 0.125 m",
        &[run(0.5, 2e-4), built_in.clone(), run(0.125, 2e-4)],
    );
    check(
        "time step 4e-4, 2e-4, 1e-4 s",
        &[run(0.25, 4e-4), built_in, run(0.25, 1e-4)],
    );
}
