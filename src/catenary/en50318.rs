//! The EN 50318:2002 reference cases: 10 spans of the catenary of Table 2, the two-mass
//! pantograph, 250 and 300 km/h, immovable base, and the result ranges the standard gives
//! (model.md §5).
//!
//! Evaluation (stated, the standard's usual reading): the contact force is low-pass filtered at
//! 20 Hz (zero-phase 4th-order Butterworth, [`crate::report::statistics`]) and evaluated while
//! the pantograph runs over the two central spans, 240–360 m (spans 5 and 6 of 10, see
//! [`evaluation_window`]); the uplift is the largest contact wire uplift during the run at the
//! steady arms of that window (240, 300, 360 m). The pantograph enters at x = 0 and the run
//! ends 30 m after the window.
//!
//! With the default parameters (`tests/en50318.rs` prints the table): at 300 km/h every row
//! lies in its range (Fm 116.3 N, σ 33.0 N, Fm+3σ 215.1 N, Fm−3σ 17.4 N, max 198.4 N, min
//! 41.0 N, uplift 63.5 mm, no contact loss). At 250 km/h Fm 118.5 N, σ 30.8 N, Fm−3σ 26.0 N,
//! max 188.8 N and the contact loss pass; Fm+3σ (211.1 N, range ≤ 210), the actual minimum
//! (42.2 N, range ≥ 50) and the uplift (55.2 mm, range ≤ 55) do not.

use super::model::CatenaryPantographs;
use super::params::{CatenaryParams, PantographParams, PantographPlacement};
use super::CatenaryError;
use crate::report::statistics::{contact_force_statistics, ContactForceStatistics};
use crate::simulation::BaseMotion;

/// The time step of the reference runs [s].
pub const DT: f64 = 1e-4;
/// The low-pass cut-off of the statistics [Hz].
pub const FILTER_HZ: f64 = 20.0;

/// The default evaluation window `(from, to)` [m]: the two central spans for an even number of
/// spans (spans 5–6 of 10), the central span for an odd number.
pub fn evaluation_window(params: &CatenaryParams) -> (f64, f64) {
    let s = params.spans;
    let l = params.span_length;
    if s >= 2 && s.is_multiple_of(2) {
        ((s / 2 - 1) as f64 * l, (s / 2 + 1) as f64 * l)
    } else {
        ((s / 2) as f64 * l, (s / 2 + 1) as f64 * l)
    }
}

/// The outcome of a single-pantograph run with an immovable base.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceRun {
    /// Pantograph position at every step [m].
    pub position: Vec<f64>,
    /// Contact force at every step [N] (unfiltered).
    pub contact_force: Vec<f64>,
    /// Positions of the steady arms inside the window [m].
    pub steady_arm_x: Vec<f64>,
    /// Largest uplift during the run at each of those steady arms [m].
    pub max_uplift: Vec<f64>,
    /// Contact-force statistics over the window.
    pub statistics: ContactForceStatistics,
    /// Most droppers slack at once.
    pub max_slack_droppers: usize,
    /// Most dropper iterations in one step.
    pub max_iterations: usize,
    /// Every step's dropper iteration converged.
    pub converged: bool,
    /// Ritz coordinates of the model.
    pub dofs: usize,
}

/// Run one pantograph from x = 0 at `speed` [m/s] over the catenary `params` with an immovable
/// base, until 30 m past the evaluation `window`, and evaluate.
pub fn simulate(
    params: &CatenaryParams,
    pantograph: PantographParams,
    speed: f64,
    dt: f64,
    window: (f64, f64),
) -> Result<ReferenceRun, CatenaryError> {
    let placement = PantographPlacement {
        params: pantograph,
        start: 0.0,
    };
    let mut model = CatenaryPantographs::new(params, &[placement], speed, dt)?;
    let arms: Vec<(usize, f64)> = model
        .statics()
        .steady_arm_x
        .iter()
        .copied()
        .enumerate()
        .filter(|&(_, x)| x >= window.0 - 1e-9 && x <= window.1 + 1e-9)
        .collect();
    let end = (window.1 + 30.0).min(params.length());
    let steps = if speed > 0.0 {
        (end / speed / dt).ceil() as usize
    } else {
        0
    };
    let mut position = Vec::with_capacity(steps);
    let mut force = Vec::with_capacity(steps);
    let mut max_uplift = vec![f64::MIN; arms.len()];
    let (mut max_slack, mut max_it, mut converged) = (0, 0, true);
    let base = [BaseMotion::default()];
    for _ in 0..steps {
        let s = model.step(&base)?;
        position.push(s.pantographs[0].position);
        force.push(s.pantographs[0].contact_force);
        for (m, &(i, _)) in max_uplift.iter_mut().zip(&arms) {
            *m = m.max(model.steady_arm_uplift_at(i));
        }
        max_slack = max_slack.max(s.slack_droppers);
        max_it = max_it.max(s.iterations);
        converged &= s.converged;
    }
    let statistics = contact_force_statistics(&position, &force, dt, window.0, window.1, FILTER_HZ)
        .ok_or(CatenaryError::OutOfRange {
            name: "evaluation window",
            value: window.0,
            allowed: "inside the run",
        })?;
    Ok(ReferenceRun {
        position,
        contact_force: force,
        steady_arm_x: arms.iter().map(|a| a.1).collect(),
        max_uplift,
        statistics,
        max_slack_droppers: max_slack,
        max_iterations: max_it,
        converged,
        dofs: model.dofs(),
    })
}

impl ReferenceRun {
    /// The steady arms of the window with their largest uplift (summary JSON shape).
    pub fn steady_arms(&self) -> Vec<crate::report::statistics::SteadyArmUplift> {
        self.steady_arm_x
            .iter()
            .zip(&self.max_uplift)
            .map(|(&x_m, &u)| crate::report::statistics::SteadyArmUplift {
                x_m,
                max_uplift_mm: 1e3 * u,
            })
            .collect()
    }
}

/// One line of the validation table.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidationRow {
    /// What is compared.
    pub quantity: &'static str,
    /// Unit of `value` and `range`.
    pub unit: &'static str,
    /// Our value.
    pub value: f64,
    /// The EN 50318 range (inclusive).
    pub range: (f64, f64),
    /// Whether the value lies in the range.
    pub pass: bool,
}

/// One quantity of the table: name, unit, inclusive range.
pub type Range = (&'static str, &'static str, (f64, f64));

impl std::fmt::Display for ValidationRow {
    /// One table line: quantity, value, unit, range, pass/FAIL.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{:<30} {:>8.2} {:<3} [{:>6.1}, {:>6.1}]  {}",
            self.quantity,
            self.value,
            self.unit,
            self.range.0,
            self.range.1,
            if self.pass { "pass" } else { "FAIL" }
        )
    }
}

/// The EN 50318 result ranges for 250 or 300 km/h, in the order of [`validation_rows`].
pub fn ranges(speed_kmh: f64) -> Option<[Range; 8]> {
    let r250 = [
        (110.0, 120.0),
        (26.0, 31.0),
        (190.0, 210.0),
        (20.0, 40.0),
        (175.0, 210.0),
        (50.0, 75.0),
        (48.0, 55.0),
        (0.0, 0.0),
    ];
    let r300 = [
        (110.0, 120.0),
        (32.0, 40.0),
        (210.0, 230.0),
        (-5.0, 20.0),
        (190.0, 225.0),
        (30.0, 55.0),
        (55.0, 65.0),
        (0.0, 0.0),
    ];
    let r = if (speed_kmh - 250.0).abs() < 1e-9 {
        r250
    } else if (speed_kmh - 300.0).abs() < 1e-9 {
        r300
    } else {
        return None;
    };
    let names = [
        ("mean contact force Fm", "N"),
        ("standard deviation σ", "N"),
        ("statistical maximum Fm + 3σ", "N"),
        ("statistical minimum Fm − 3σ", "N"),
        ("actual maximum", "N"),
        ("actual minimum", "N"),
        ("maximum uplift at support", "mm"),
        ("contact loss", "%"),
    ];
    let mut out = [("", "", (0.0, 0.0)); 8];
    for i in 0..8 {
        out[i] = (names[i].0, names[i].1, r[i]);
    }
    Some(out)
}

/// The validation rows of a finished run against the ranges of `speed_kmh` (250 or 300).
pub fn validation_rows(run: &ReferenceRun, speed_kmh: f64) -> Option<Vec<ValidationRow>> {
    let r = ranges(speed_kmh)?;
    let s = &run.statistics;
    let uplift_mm = 1e3 * run.max_uplift.iter().copied().fold(f64::MIN, f64::max);
    let values = [
        s.mean_n,
        s.std_n,
        s.stat_max_n,
        s.stat_min_n,
        s.max_n,
        s.min_n,
        uplift_mm,
        s.contact_loss_percent,
    ];
    Some(
        r.iter()
            .zip(values)
            .map(|(&(quantity, unit, range), value)| ValidationRow {
                quantity,
                unit,
                value,
                range,
                pass: value >= range.0 && value <= range.1,
            })
            .collect(),
    )
}

/// Run the EN 50318 reference case at `speed_kmh` (250 or 300) with the default parameters and
/// return the table.
pub fn validate(speed_kmh: f64) -> Result<Vec<ValidationRow>, CatenaryError> {
    validate_with(&CatenaryParams::default(), speed_kmh, DT)
}

/// [`validate`] with other catenary parameters or time step (numerical studies).
pub fn validate_with(
    params: &CatenaryParams,
    speed_kmh: f64,
    dt: f64,
) -> Result<Vec<ValidationRow>, CatenaryError> {
    if ranges(speed_kmh).is_none() {
        return Err(CatenaryError::OutOfRange {
            name: "speed_kmh",
            value: speed_kmh,
            allowed: "250 or 300 (the EN 50318 reference cases)",
        });
    }
    let run = simulate(
        params,
        PantographParams::default(),
        speed_kmh / 3.6,
        dt,
        evaluation_window(params),
    )?;
    Ok(validation_rows(&run, speed_kmh).unwrap_or_default())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_is_spans_five_and_six_of_ten() {
        assert_eq!(
            evaluation_window(&CatenaryParams::default()),
            (240.0, 360.0)
        );
        assert_eq!(evaluation_window(&CatenaryParams::paper()), (120.0, 180.0));
    }

    #[test]
    fn other_speeds_are_refused() {
        assert!(validate(200.0).is_err());
    }
}
