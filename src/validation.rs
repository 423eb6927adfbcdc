//! `ctsim validate`: the EN 50318:2002 reference cases, run as the built-in scenarios
//! `en50318_250kmh` and `en50318_300kmh` through [`Simulation`] and its observer — the same path
//! as `ctsim run en50318_300kmh`, less the wire points' accelerations that the table does not
//! read ([`Simulation::without_wire_accelerations`]: the contact force and the uplift are the
//! same bit for bit) — and compared with the ranges of the standard
//! ([`crate::catenary::en50318`]).

use crate::catenary::en50318::{self, ValidationRow};
use crate::catenary::{CatenaryMethod, FeParams, ModelCache};
use crate::error::ScenarioError;
use crate::report::Summary;
use crate::scenario::{self, Scenario};
use crate::simulation::{self, Simulation, SimulationError, SimulationParams};

/// The speeds of the EN 50318 reference cases [km/h].
pub const SPEEDS_KMH: [f64; 2] = [250.0, 300.0];

/// Errors of a validation run.
#[derive(Debug, thiserror::Error)]
pub enum ValidationError {
    /// No reference case at this speed.
    #[error("no EN 50318 reference case at {0} km/h (250 or 300)")]
    Speed(f64),
    /// The built-in scenario did not load (a bug).
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The run failed.
    #[error(transparent)]
    Simulation(#[from] SimulationError),
    /// The run stopped before the end of the evaluation window.
    #[error("the reference run at {0} km/h did not reach the end of its evaluation window")]
    Incomplete(f64),
}

/// The built-in reference scenario at `speed_kmh` (250 or 300).
pub fn reference_scenario(speed_kmh: f64) -> Result<Scenario, ValidationError> {
    let name = if (speed_kmh - 250.0).abs() < 1e-9 {
        "en50318_250kmh"
    } else if (speed_kmh - 300.0).abs() < 1e-9 {
        "en50318_300kmh"
    } else {
        return Err(ValidationError::Speed(speed_kmh));
    };
    let builtin = scenario::BUILTINS
        .iter()
        .find(|b| b.name == name)
        .expect("the EN 50318 scenarios are built in");
    Ok(scenario::load_builtin(builtin)?)
}

/// Runs `params` without a recording and without the wire points' accelerations, and returns
/// the summary.
pub fn run(params: &SimulationParams) -> Result<Summary, ValidationError> {
    run_with(params, &ModelCache::new())
}

/// [`run`] with the catenary model taken from `models`.
pub fn run_with(
    params: &SimulationParams,
    models: &ModelCache,
) -> Result<Summary, ValidationError> {
    // The table reads the contact force and the uplift only: the wire points' accelerations
    // (an output the dynamics do not read) are left out.
    let mut sim = Simulation::with_models(params, models)?.without_wire_accelerations();
    let start = std::time::Instant::now();
    let outcome = simulation::run(&mut sim, &std::sync::atomic::AtomicBool::new(false), |_| {
        true
    });
    if let Some(e) = outcome.error() {
        return Err(e.clone().into());
    }
    Ok(sim.summary(outcome.stop_reason(), start.elapsed().as_secs_f64()))
}

/// The validation rows of a run's summary (its first pantograph and the steady arms of its
/// evaluation window) against the ranges of `speed_kmh`; `None` if the summary has no
/// contact-force statistics or the speed no ranges.
pub fn rows(summary: &Summary, speed_kmh: f64) -> Option<Vec<ValidationRow>> {
    let s = summary.pantographs.first()?.contact_force.as_ref()?;
    let uplift_mm = summary
        .steady_arms
        .iter()
        .map(|a| a.max_uplift_mm)
        .fold(f64::MIN, f64::max);
    en50318::validation_rows(
        [
            s.mean_n,
            s.std_n,
            s.stat_max_n,
            s.stat_min_n,
            s.max_n,
            s.min_n,
            uplift_mm,
            s.contact_loss_percent,
        ],
        speed_kmh,
    )
}

/// Runs the reference case at `speed_kmh` (250 or 300) and returns its table.
pub fn validate(speed_kmh: f64) -> Result<Vec<ValidationRow>, ValidationError> {
    validate_with(speed_kmh, Method::Ritz, &ModelCache::new())
}

/// How the reference catenary is discretised for `ctsim validate --method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// The built-in scenarios as written: the Ritz model, 120 terms per span.
    Ritz,
    /// The same catenary by finite elements, with the FE method's defaults (docs/model.md
    /// §3.8: 0.25 m elements, the band damping over 1–30 Hz).
    Fe,
}

impl Method {
    /// The catenary method it stands for.
    pub fn catenary_method(self) -> CatenaryMethod {
        match self {
            Self::Ritz => CatenaryMethod::Ritz,
            Self::Fe => CatenaryMethod::Fe(FeParams::default()),
        }
    }

    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ritz => "ritz",
            Self::Fe => "fe",
        }
    }
}

/// The reference scenario's parameters at `speed_kmh` with its catenary discretised by
/// `method`.
pub fn reference_params(
    speed_kmh: f64,
    method: Method,
) -> Result<SimulationParams, ValidationError> {
    let mut params = reference_scenario(speed_kmh)?.params;
    if let Some(c) = params.catenary.as_mut() {
        c.params.method = method.catenary_method();
    }
    Ok(params)
}

/// [`validate`] by `method`, with the catenary model taken from `models`: both speeds have the
/// same catenary and time step, so `ctsim validate` builds one model for the two.
pub fn validate_with(
    speed_kmh: f64,
    method: Method,
    models: &ModelCache,
) -> Result<Vec<ValidationRow>, ValidationError> {
    let params = reference_params(speed_kmh, method)?;
    let summary = run_with(&params, models)?;
    rows(&summary, speed_kmh).ok_or(ValidationError::Incomplete(speed_kmh))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn other_speeds_are_refused() {
        assert!(matches!(validate(200.0), Err(ValidationError::Speed(v)) if v == 200.0));
    }

    #[test]
    fn the_reference_scenarios_are_the_catenary_alone_at_their_speed() {
        for v in SPEEDS_KMH {
            let s = reference_scenario(v).unwrap();
            assert!(!s.params.track_dynamics);
            assert!((s.params.train_track.train.speed * 3.6 - v).abs() < 1e-9);
            let c = s.params.catenary.unwrap();
            assert_eq!(c.evaluation, en50318::evaluation_window(&c.params));
        }
    }
}
