//! Contact-force statistics in the manner of EN 50317/50318 and the 20 Hz low-pass filter.
//!
//! The filter is a 4th-order Butterworth low-pass (two biquads from the bilinear transform with
//! pre-warped cut-off) run forwards and backwards (zero phase, so the filtered force is not
//! shifted against position; the magnitude response is the square of the 4th-order one: −6 dB
//! at the cut-off). The ends are padded by odd reflection over three cut-off periods to damp the
//! start-up transients.

use serde::Serialize;
use std::f64::consts::PI;

/// One second-order section, direct form II transposed.
#[derive(Debug, Clone, Copy)]
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
}

impl Biquad {
    fn run(&self, x: &mut [f64]) {
        let (mut z1, mut z2) = (0.0, 0.0);
        // Start in the steady state of the first sample (unit DC gain).
        if let Some(&x0) = x.first() {
            let dc = (self.b[0] + self.b[1] + self.b[2]) / (1.0 + self.a[0] + self.a[1]);
            let y0 = dc * x0;
            z1 = y0 - self.b[0] * x0;
            z2 = self.b[2] * x0 - self.a[1] * y0;
        }
        for v in x.iter_mut() {
            let xi = *v;
            let yi = self.b[0] * xi + z1;
            z1 = self.b[1] * xi - self.a[0] * yi + z2;
            z2 = self.b[2] * xi - self.a[1] * yi;
            *v = yi;
        }
    }
}

fn butterworth4(cutoff_hz: f64, sample_rate_hz: f64) -> [Biquad; 2] {
    let k = (PI * cutoff_hz / sample_rate_hz).tan();
    let mut out = [Biquad {
        b: [0.0; 3],
        a: [0.0; 2],
    }; 2];
    // Poles of the 4th-order Butterworth: Q = 1/(2 cos(π/8)), 1/(2 cos(3π/8)).
    for (i, q) in [
        1.0 / (2.0 * (PI / 8.0).cos()),
        1.0 / (2.0 * (3.0 * PI / 8.0).cos()),
    ]
    .into_iter()
    .enumerate()
    {
        let norm = 1.0 / (1.0 + k / q + k * k);
        let b0 = k * k * norm;
        out[i] = Biquad {
            b: [b0, 2.0 * b0, b0],
            a: [2.0 * (k * k - 1.0) * norm, (1.0 - k / q + k * k) * norm],
        };
    }
    out
}

/// Zero-phase 4th-order Butterworth low-pass of `signal` sampled at `sample_rate_hz`.
pub fn lowpass_zero_phase(signal: &[f64], cutoff_hz: f64, sample_rate_hz: f64) -> Vec<f64> {
    let n = signal.len();
    if n < 2 || cutoff_hz <= 0.0 || cutoff_hz >= sample_rate_hz / 2.0 {
        return signal.to_vec();
    }
    let pad = ((3.0 * sample_rate_hz / cutoff_hz) as usize).min(n - 1);
    let mut x = Vec::with_capacity(n + 2 * pad);
    for i in (1..=pad).rev() {
        x.push(2.0 * signal[0] - signal[i]);
    }
    x.extend_from_slice(signal);
    for i in 1..=pad {
        x.push(2.0 * signal[n - 1] - signal[n - 1 - i]);
    }
    let sections = butterworth4(cutoff_hz, sample_rate_hz);
    for s in &sections {
        s.run(&mut x);
    }
    x.reverse();
    for s in &sections {
        s.run(&mut x);
    }
    x.reverse();
    x[pad..pad + n].to_vec()
}

/// A contact loss as an interval of positions [m].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LossEvent {
    /// Where the loss starts [m].
    pub from_m: f64,
    /// Where it ends [m].
    pub to_m: f64,
}

/// Where the statistics were taken.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Evaluation {
    /// Window start [m].
    pub from_m: f64,
    /// Window end [m].
    pub to_m: f64,
    /// Low-pass cut-off [Hz].
    pub filter_hz: f64,
}

/// Contact-force statistics over an evaluation window (summary JSON keys).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactForceStatistics {
    /// Mean Fm [N] (filtered).
    pub mean_n: f64,
    /// Standard deviation σ [N] (filtered, population).
    pub std_n: f64,
    /// Statistical maximum Fm + 3σ [N].
    pub stat_max_n: f64,
    /// Statistical minimum Fm − 3σ [N].
    pub stat_min_n: f64,
    /// Actual maximum [N] (filtered).
    pub max_n: f64,
    /// Actual minimum [N] (filtered).
    pub min_n: f64,
    /// Share of the window's samples with contact force ≤ 0 [%] (unfiltered signal: a loss is
    /// a physical event, not a filtered one).
    pub contact_loss_percent: f64,
    /// Contact losses in the window (unfiltered), as position intervals.
    pub loss_events: Vec<LossEvent>,
    /// The window and the filter.
    pub evaluation: Evaluation,
}

/// Largest uplift at one steady arm (summary JSON `steady_arms[]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SteadyArmUplift {
    /// Position of the steady arm [m].
    pub x_m: f64,
    /// Largest contact wire uplift there during the run [mm].
    pub max_uplift_mm: f64,
}

/// Running maximum of the uplift at a set of steady arms, fed once per step.
#[derive(Debug, Clone, PartialEq)]
pub struct UpliftTracker {
    x: Vec<f64>,
    max: Vec<f64>,
}

impl UpliftTracker {
    /// Track the steady arms at positions `x` [m].
    pub fn new(x: Vec<f64>) -> Self {
        let max = vec![f64::NEG_INFINITY; x.len()];
        Self { x, max }
    }

    /// Feed this step's uplifts [m], in the order of the positions.
    pub fn update(&mut self, uplift: &[f64]) {
        for (m, u) in self.max.iter_mut().zip(uplift) {
            *m = m.max(*u);
        }
    }

    /// The results so far.
    pub fn results(&self) -> Vec<SteadyArmUplift> {
        self.x
            .iter()
            .zip(&self.max)
            .map(|(&x_m, &m)| SteadyArmUplift {
                x_m,
                max_uplift_mm: 1e3 * m,
            })
            .collect()
    }
}

/// The low-pass cut-off of the contact-force statistics [Hz] (EN 50317/50318: 20 Hz).
pub const FILTER_HZ: f64 = 20.0;

/// Statistics of the contact force `force[i]` sampled at `position[i]` with the time step `dt`:
/// the whole signal is low-pass filtered at `filter_hz`, then the samples with
/// `from_m ≤ position ≤ to_m` are evaluated. `None` if the window holds no sample.
pub fn contact_force_statistics(
    position: &[f64],
    force: &[f64],
    dt: f64,
    from_m: f64,
    to_m: f64,
    filter_hz: f64,
) -> Option<ContactForceStatistics> {
    let filtered = lowpass_zero_phase(force, filter_hz, 1.0 / dt);
    let idx: Vec<usize> = (0..position.len().min(force.len()))
        .filter(|&i| position[i] >= from_m && position[i] <= to_m)
        .collect();
    if idx.is_empty() {
        return None;
    }
    let n = idx.len() as f64;
    let mean = idx.iter().map(|&i| filtered[i]).sum::<f64>() / n;
    let var = idx
        .iter()
        .map(|&i| (filtered[i] - mean).powi(2))
        .sum::<f64>()
        / n;
    let std = var.sqrt();
    let max = idx.iter().map(|&i| filtered[i]).fold(f64::MIN, f64::max);
    let min = idx.iter().map(|&i| filtered[i]).fold(f64::MAX, f64::min);
    let lost = idx.iter().filter(|&&i| force[i] <= 0.0).count();
    let mut events = Vec::new();
    let mut open: Option<f64> = None;
    for (k, &i) in idx.iter().enumerate() {
        if force[i] <= 0.0 {
            if open.is_none() {
                open = Some(position[i]);
            }
            if k + 1 == idx.len() || force[idx[k + 1]] > 0.0 {
                events.push(LossEvent {
                    from_m: open.take().unwrap_or(position[i]),
                    to_m: position[i],
                });
            }
        }
    }
    Some(ContactForceStatistics {
        mean_n: mean,
        std_n: std,
        stat_max_n: mean + 3.0 * std,
        stat_min_n: mean - 3.0 * std,
        max_n: max,
        min_n: min,
        contact_loss_percent: 100.0 * lost as f64 / n,
        loss_events: events,
        evaluation: Evaluation {
            from_m,
            to_m,
            filter_hz,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine(f: f64, fs: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| (2.0 * PI * f * i as f64 / fs).sin())
            .collect()
    }

    fn rms(x: &[f64]) -> f64 {
        (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
    }

    #[test]
    fn filter_passes_low_and_stops_high_frequencies() {
        let fs = 10_000.0;
        let n = 40_000;
        let mid = n / 4..3 * n / 4;
        let low = lowpass_zero_phase(&sine(2.0, fs, n), 20.0, fs);
        let cut = lowpass_zero_phase(&sine(20.0, fs, n), 20.0, fs);
        let high = lowpass_zero_phase(&sine(80.0, fs, n), 20.0, fs);
        let r = |x: &[f64]| rms(&x[mid.clone()]) * 2f64.sqrt();
        assert!((r(&low) - 1.0).abs() < 1e-3);
        // Forwards-backwards: |H|² = 0.5 at the cut-off.
        assert!((r(&cut) - 0.5).abs() < 5e-3, "{}", r(&cut));
        // 2 octaves above: (1/(1+4^8)) = 1.5e-5.
        assert!(r(&high) < 1e-4);
    }

    #[test]
    fn filter_has_zero_phase() {
        let fs = 10_000.0;
        let x = sine(5.0, fs, 20_000);
        let y = lowpass_zero_phase(&x, 20.0, fs);
        // Zero crossing of the input at i = 10000 stays there.
        assert!(y[10_000].abs() < 2e-3);
    }

    #[test]
    fn uplift_tracker_keeps_the_maximum_in_millimetres() {
        let mut t = UpliftTracker::new(vec![240.0, 300.0]);
        t.update(&[0.01, -0.002]);
        t.update(&[0.005, 0.03]);
        let r = t.results();
        assert_eq!(r[0].x_m, 240.0);
        assert!((r[0].max_uplift_mm - 10.0).abs() < 1e-12);
        assert!((r[1].max_uplift_mm - 30.0).abs() < 1e-12);
    }

    #[test]
    fn statistics_of_a_constant_force_with_a_loss() {
        let pos: Vec<f64> = (0..1000).map(|i| i as f64 * 0.1).collect();
        let mut f = vec![100.0; 1000];
        for v in &mut f[400..420] {
            *v = -1.0;
        }
        let s = contact_force_statistics(&pos, &f, 1e-3, 10.0, 90.0, 1e9).unwrap();
        assert!((s.contact_loss_percent - 100.0 * 20.0 / 801.0).abs() < 1e-9);
        assert_eq!(s.loss_events.len(), 1);
        assert!((s.loss_events[0].from_m - 40.0).abs() < 1e-9);
        assert!((s.loss_events[0].to_m - 41.9).abs() < 1e-9);
    }
}
