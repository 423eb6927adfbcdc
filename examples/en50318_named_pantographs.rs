//! The EN 50318 statistics of every named pantograph model (`ctsim list pantographs`) on the
//! EN 50318 reference catenary at 250 and 300 km/h: the built-in scenarios `en50318_250kmh`
//! and `en50318_300kmh` with the pantograph swapped, run as `ctsim validate` runs them
//! (Ritz, 120 terms per span, immovable base). Each model runs with its own uplift and, for
//! comparison with the standard's ranges (which are those of a 120 N pantograph), with
//! F₀ = 120 N.
//!
//! `cargo run --release --example en50318_named_pantographs`

use ctsim::catenary::{Uplift, NAMED_PANTOGRAPHS};
use ctsim::validation;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    for model in &NAMED_PANTOGRAPHS {
        let mut variants = vec![(model.params, "its own F0")];
        if model.params.uplift != Uplift::Constant(120.0) {
            let mut p = model.params;
            p.uplift = Uplift::Constant(120.0);
            variants.push((p, "F0 = 120 N"));
        }
        for (params, label) in variants {
            for speed in validation::SPEEDS_KMH {
                let mut s = validation::reference_scenario(speed)?;
                if let Some(c) = s.params.catenary.as_mut() {
                    c.pantograph = params;
                }
                let summary = validation::run(&s.params)?;
                println!(
                    "{} ({label}: F0 = {} N), {speed} km/h:",
                    model.name,
                    params.static_force(speed / 3.6)
                );
                for row in validation::rows(&summary, speed).unwrap_or_default() {
                    println!("  {row}");
                }
            }
        }
    }
    Ok(())
}
