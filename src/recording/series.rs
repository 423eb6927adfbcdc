//! The per-step time series, buffered in columns and sent in blocks with
//! [`RecordingStream::send_columns`] (one chunk per series and block), each row carrying the
//! three timelines `step`, `sim_time` and `position`.
//!
//! The content is the same as logging one `Scalars` per series and step with the time set, but
//! costs one call per series and block instead of one per series and step.

use rerun::{RecordingStream, Scalars, SeriesLines, TimeColumn};

use super::paths::{self, BaseQuantity, WheelRailQuantity};
use super::RecordingError;
use crate::simulation::Frame;

/// Palette of the series of one plot (pantograph p or axle a takes colour p or a).
const PALETTE: [[u8; 3]; 8] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [23, 190, 207],
];

/// Simulated time in integer nanoseconds, as stored on the `sim_time` timeline.
pub fn sim_time_nanos(t: f64) -> i64 {
    clamp_to_time_int((t * 1e9).round())
}

/// Position along the section in integer millimetres, as stored on the `position` timeline.
pub fn position_mm(x: f64) -> i64 {
    clamp_to_time_int((x * 1e3).round())
}

/// Rerun reserves `i64::MIN` for static data; NaN maps to 0.
fn clamp_to_time_int(v: f64) -> i64 {
    if v.is_nan() {
        0
    } else {
        (v as i64).max(i64::MIN + 1)
    }
}

/// What the frames of a run contain: the series follow from the first frame.
#[derive(Debug, Clone, PartialEq)]
struct FrameLayout {
    pantographs: usize,
    wheel_rail: Vec<(usize, usize)>,
    contacts: usize,
    uplifts: usize,
}

impl FrameLayout {
    fn of(frame: &Frame) -> Self {
        Self {
            pantographs: frame.pantographs.len(),
            wheel_rail: frame.wheel_rail.iter().map(|w| (w.unit, w.axle)).collect(),
            contacts: frame.contact.len(),
            uplifts: frame.uplift.len(),
        }
    }
}

/// Column buffers of every series, flushed in blocks.
pub(crate) struct SeriesBuffer {
    layout: FrameLayout,
    entities: Vec<String>,
    steps: Vec<i64>,
    nanos: Vec<i64>,
    positions: Vec<i64>,
    values: Vec<Vec<f64>>,
    rows_sent: u64,
}

impl SeriesBuffer {
    /// Creates the buffers for the series of `first` and logs their static styling; the
    /// steady arms of `first.uplift` are named after `uplift_x` (their positions along the
    /// track, [`crate::simulation::SceneCatenary::uplift_x`]).
    pub(crate) fn new(
        rec: &RecordingStream,
        first: &Frame,
        uplift_x: &[f64],
    ) -> Result<Self, RecordingError> {
        let layout = FrameLayout::of(first);
        if layout.uplifts != uplift_x.len() {
            return Err(RecordingError::FrameLayout {
                step: first.step,
                expected: format!("{} steady-arm uplifts (the scene's)", uplift_x.len()),
                found: format!("{}", layout.uplifts),
            });
        }
        let mut entities = Vec::new();
        for p in 0..layout.contacts {
            let path = paths::contact_force(p);
            rec.log_static(
                path.as_str(),
                &SeriesLines::new()
                    .with_names([format!("pantograph {}: contact force [N]", p + 1)])
                    .with_colors([PALETTE[p % PALETTE.len()]]),
            )?;
            entities.push(path);
        }
        for (i, &x) in uplift_x.iter().enumerate() {
            let path = paths::steady_arm_uplift(x);
            rec.log_static(
                path.as_str(),
                &SeriesLines::new()
                    .with_names([format!(
                        "steady arm at {} m: uplift [mm]",
                        super::text::format_number(x)
                    )])
                    .with_colors([PALETTE[i % PALETTE.len()]]),
            )?;
            entities.push(path);
        }
        for p in 0..layout.pantographs {
            for q in BaseQuantity::ALL {
                let path = paths::pantograph_base(p, q);
                let symbol = match q {
                    BaseQuantity::Displacement => "W",
                    BaseQuantity::Velocity => "W'",
                    BaseQuantity::Acceleration => "W''",
                };
                let name = format!("pantograph {}: {symbol} [{}]", p + 1, q.unit());
                rec.log_static(
                    path.as_str(),
                    &SeriesLines::new()
                        .with_names([name])
                        .with_colors([PALETTE[p % PALETTE.len()]]),
                )?;
                entities.push(path);
            }
        }
        for (i, &(u, a)) in layout.wheel_rail.iter().enumerate() {
            for q in WheelRailQuantity::ALL {
                let path = paths::wheel_rail(u, a, q);
                let what = match q {
                    WheelRailQuantity::ContactForce => "contact force",
                    WheelRailQuantity::RailDeflection => "rail deflection (down)",
                };
                let name = format!("unit {} axle {}: {what} [{}]", u + 1, a + 1, q.unit());
                rec.log_static(
                    path.as_str(),
                    &SeriesLines::new()
                        .with_names([name])
                        .with_colors([PALETTE[i % PALETTE.len()]]),
                )?;
                entities.push(path);
            }
        }
        let values = vec![Vec::new(); entities.len()];
        Ok(Self {
            layout,
            entities,
            steps: Vec::new(),
            nanos: Vec::new(),
            positions: Vec::new(),
            values,
            rows_sent: 0,
        })
    }

    /// Number of series.
    pub(crate) fn len(&self) -> usize {
        self.entities.len()
    }

    /// Rows buffered and not yet sent.
    pub(crate) fn pending(&self) -> usize {
        self.steps.len()
    }

    /// Rows sent so far, per series.
    pub(crate) fn rows_sent(&self) -> u64 {
        self.rows_sent
    }

    /// Appends the scalars of one frame (in the plotted units).
    pub(crate) fn push(&mut self, frame: &Frame) -> Result<(), RecordingError> {
        let layout = FrameLayout::of(frame);
        if layout != self.layout {
            return Err(RecordingError::FrameLayout {
                step: frame.step,
                expected: format!("{:?}", self.layout),
                found: format!("{layout:?}"),
            });
        }
        self.steps
            .push(i64::try_from(frame.step).unwrap_or(i64::MAX));
        self.nanos.push(sim_time_nanos(frame.time));
        self.positions.push(position_mm(frame.position));
        let mut series = self.values.iter_mut();
        let mut put = |v: f64| {
            if let Some(column) = series.next() {
                column.push(v);
            }
        };
        for c in &frame.contact {
            put(c.contact_force);
        }
        for u in &frame.uplift {
            put(u * 1e3);
        }
        for base in &frame.pantographs {
            put(base.displacement * 1e3);
            put(base.velocity);
            put(base.acceleration);
        }
        for wr in &frame.wheel_rail {
            put(wr.contact_force * 1e-3);
            put(wr.rail_deflection * 1e3);
        }
        Ok(())
    }

    /// Sends the buffered rows of every series, one chunk each, and empties the buffers.
    pub(crate) fn flush(&mut self, rec: &RecordingStream) -> Result<(), RecordingError> {
        if self.steps.is_empty() {
            return Ok(());
        }
        for (entity, values) in self.entities.iter().zip(&mut self.values) {
            let times = [
                TimeColumn::new_sequence(paths::STEP, self.steps.iter().copied()),
                TimeColumn::new_duration_nanos(paths::SIM_TIME, self.nanos.iter().copied()),
                TimeColumn::new_sequence(paths::POSITION, self.positions.iter().copied()),
            ];
            let columns = Scalars::new(values.drain(..)).columns_of_unit_batches()?;
            rec.send_columns(entity.as_str(), times, columns)?;
        }
        self.rows_sent += self.steps.len() as u64;
        self.steps.clear();
        self.nanos.clear();
        self.positions.clear();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_indices_round_to_nearest_and_avoid_the_static_sentinel() {
        assert_eq!(sim_time_nanos(1e-4), 100_000);
        assert_eq!(sim_time_nanos(2.9999999999), 3_000_000_000);
        assert_eq!(position_mm(-12.3456), -12_346);
        assert_eq!(position_mm(f64::NEG_INFINITY), i64::MIN + 1);
        assert_eq!(position_mm(f64::NAN), 0);
    }
}
