//! Where the train is: the positions of the axles, body centres and pantograph bases along the
//! track at any time. Plain kinematics of a train of rigidly spaced units at constant speed; it
//! needs no track model, so a run without subsystem (B) places its pantographs with it too.

use super::params::{TrainParams, VehicleParams};
use super::vehicle::WHEELSETS;

/// Axle positions of the paper's 10-DOF unit relative to its body centre, positive forwards,
/// leading axle first [m]: two bogies at ±b, two wheelsets each at ±a from the bogie centre.
pub fn ten_dof_axle_offsets(v: &VehicleParams) -> [f64; WHEELSETS] {
    let (b, a) = (v.bogie_half_spacing, v.half_wheelbase);
    [b + a, b - a, -b + a, -b - a]
}

/// The kinematics of a train: units `car_length` apart, moving at constant speed, the leading
/// axle at `leading_axle_start` at t = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainGeometry {
    train: TrainParams,
    axle_offsets: Vec<f64>,
    /// Offset of each unit's body centre behind the leading axle: `x_c = x_lead − offset`.
    body_offsets: Vec<f64>,
}

impl TrainGeometry {
    /// A train of units whose axles sit at `axle_offsets` from the body centre (leading first).
    pub fn new(train: &TrainParams, axle_offsets: Vec<f64>) -> Self {
        let lead = axle_offsets.first().copied().unwrap_or(0.0);
        let body_offsets = (0..train.units)
            .map(|u| lead + u as f64 * train.vehicle.car_length)
            .collect();
        Self {
            train: train.clone(),
            axle_offsets,
            body_offsets,
        }
    }

    /// A train of the paper's 10-DOF units.
    pub fn ten_dof(train: &TrainParams) -> Self {
        Self::new(train, ten_dof_axle_offsets(&train.vehicle).to_vec())
    }

    /// Axle positions relative to the body centre, leading first [m].
    pub fn axle_offsets(&self) -> &[f64] {
        &self.axle_offsets
    }

    /// Position of the leading axle at time `t` [m].
    pub fn leading_axle(&self, t: f64) -> f64 {
        self.train.leading_axle_start + self.train.speed * t
    }

    /// Position of unit `u`'s body centre at time `t` [m].
    pub fn body_centre(&self, u: usize, t: f64) -> f64 {
        self.leading_axle(t) - self.body_offsets[u]
    }

    /// Position of pantograph `p`'s base at time `t` [m].
    pub fn pantograph_x(&self, p: usize, t: f64) -> f64 {
        let m = &self.train.pantographs[p];
        self.body_centre(m.unit, t) + m.offset_from_body_centre
    }

    /// Every pantograph base at t = 0 [m], in scenario order.
    pub fn pantograph_starts(&self) -> Vec<f64> {
        (0..self.train.pantographs.len())
            .map(|p| self.pantograph_x(p, 0.0))
            .collect()
    }

    /// How far the pantograph bases spread along the track: the leading one's position less the
    /// last one's [m] (0 with one pantograph or none). The train moves rigidly, so it holds at
    /// every time.
    pub fn pantograph_spread(&self) -> f64 {
        let starts = self.pantograph_starts();
        let lead = starts.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let last = starts.iter().copied().fold(f64::INFINITY, f64::min);
        if starts.is_empty() {
            0.0
        } else {
            lead - last
        }
    }

    /// Position of the leading pantograph base at time `t` [m]; without pantographs, of the
    /// leading axle.
    pub fn leading_pantograph(&self, t: f64) -> f64 {
        let lead = (0..self.train.pantographs.len())
            .map(|p| self.pantograph_x(p, t))
            .fold(f64::NEG_INFINITY, f64::max);
        if lead.is_finite() {
            lead
        } else {
            self.leading_axle(t)
        }
    }

    /// Position of the last axle of the train at time `t` [m].
    pub fn last_axle(&self, t: f64) -> f64 {
        let last = self.train.units - 1;
        self.body_centre(last, t) + self.axle_offsets.last().copied().unwrap_or(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::train_track::params::Suspension;

    #[test]
    fn pantograph_on_the_second_unit_starts_one_car_length_further_back() {
        let mut train = TrainParams::paper(100.0, Suspension::TwoStage);
        let first = TrainGeometry::ten_dof(&train).pantograph_starts()[0];
        // Over the leading bogie of unit 1: the leading wheelset at 0, the bogie centre 1.25 m
        // behind it.
        assert_eq!(first, -1.25);
        train.pantographs[0].unit = 1;
        let second = TrainGeometry::ten_dof(&train).pantograph_starts()[0];
        assert!((first - second - train.vehicle.car_length).abs() < 1e-12);
    }

    #[test]
    fn the_train_moves_at_its_speed() {
        let train = TrainParams::paper(100.0, Suspension::TwoStage);
        let g = TrainGeometry::ten_dof(&train);
        assert!((g.pantograph_x(0, 0.5) - g.pantograph_x(0, 0.0) - 50.0).abs() < 1e-12);
        // First to last axle of 8 units: 7 car lengths and one unit's axle span, 2·(b + a).
        let span = g.leading_axle(0.0) - g.last_axle(0.0);
        assert!((span - (7.0 * 25.0 + 2.0 * (8.75 + 1.25))).abs() < 1e-12);
    }
}
