//! The EN 50318:2002 reference cases: 10 spans of the catenary of Table 2, the two-mass
//! pantograph, 250 and 300 km/h, immovable base, and the result ranges the standard gives
//! (docs/model.md §5).
//!
//! Evaluation (stated, the standard's usual reading): the contact force is low-pass filtered at
//! 20 Hz (zero-phase 4th-order Butterworth, [`crate::report::statistics`]) and evaluated while
//! the pantograph runs over the two central spans, 240–360 m (spans 5 and 6 of 10, see
//! [`evaluation_window`]); the uplift is the largest contact wire uplift during the run at the
//! steady arms of that window (240, 300, 360 m). `ctsim validate` runs them as the built-in
//! scenarios `en50318_250kmh` and `en50318_300kmh` ([`crate::validation`]): the contact point
//! starts at x = −1.25 m and the run ends when it leaves the section.
//!
//! With the built-ins' parameters (`tests/en50318.rs` prints the table): 120 Ritz terms per
//! span, the contact against the contact wire's static profile (`static_profile = true`).
//! Every row of both speeds lies in its range. At 250 km/h: Fm 118.6 N, σ 26.9 N, Fm+3σ
//! 199.2 N, Fm−3σ 38.0 N, max 183.5 N, min 65.0 N, uplift 54.2 mm, no contact loss. At
//! 300 km/h: 116.3, 32.8, 214.7, 17.9, 193.4 and 47.4 N, 62.9 mm, none. With a level static
//! wire (`static_profile = false`) four rows at 250 km/h do not pass: σ (31.3 N, range ≤ 31),
//! Fm+3σ (212.4 N, ≤ 210), the actual minimum (41.8 N, ≥ 50) and the uplift (55.8 mm, ≤ 55)
//! (docs/model.md §5.1).

use super::params::CatenaryParams;

/// The time step of the reference runs [s].
pub const DT: f64 = 1e-4;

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

/// The validation rows of measured values against the ranges of `speed_kmh` (250 or 300):
/// `values` in the order of [`ranges`] (mean, σ, Fm + 3σ, Fm − 3σ, actual max, actual min [N],
/// the largest uplift at the steady arms of the window [mm], contact loss [%]).
pub fn validation_rows(values: [f64; 8], speed_kmh: f64) -> Option<Vec<ValidationRow>> {
    let r = ranges(speed_kmh)?;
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
    fn other_speeds_have_no_ranges() {
        assert!(ranges(200.0).is_none());
        assert!(validation_rows([0.0; 8], 200.0).is_none());
    }

    #[test]
    fn a_row_passes_inside_its_inclusive_range() {
        let mut v = [115.0, 35.0, 220.0, 10.0, 200.0, 40.0, 60.0, 0.0];
        assert!(validation_rows(v, 300.0).unwrap().iter().all(|r| r.pass));
        v[1] = 40.0; // the upper bound itself
        assert!(validation_rows(v, 300.0).unwrap()[1].pass);
        v[7] = 0.1;
        assert!(!validation_rows(v, 300.0).unwrap()[7].pass);
    }
}
