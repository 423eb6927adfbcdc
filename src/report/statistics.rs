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
    /// The state `(z1, z2)` in the steady state of the constant input `x0` (unit DC gain).
    fn steady(&self, x0: f64) -> [f64; 2] {
        let dc = (self.b[0] + self.b[1] + self.b[2]) / (1.0 + self.a[0] + self.a[1]);
        let y0 = dc * x0;
        [y0 - self.b[0] * x0, self.b[2] * x0 - self.a[1] * y0]
    }

    /// One sample through the section in state `z`.
    #[inline]
    fn step(&self, z: &mut [f64; 2], x: f64) -> f64 {
        let y = self.b[0] * x + z[0];
        z[0] = self.b[1] * x - self.a[0] * y + z[1];
        z[1] = self.b[2] * x - self.a[1] * y;
        y
    }

    /// Filters `x` in place, starting in the steady state of its first sample.
    fn run(&self, x: &mut [f64]) {
        let Some(&x0) = x.first() else { return };
        let mut z = self.steady(x0);
        for v in x.iter_mut() {
            *v = self.step(&mut z, *v);
        }
    }
}

/// The two sections of [`butterworth4`] in series, sample by sample, each started in the steady
/// state of its first input (as [`Biquad::run`] starts them): the same arithmetic as running
/// the first section over a whole signal and then the second.
fn cascade(sections: &[Biquad; 2], state: &mut Option<[[f64; 2]; 2]>, x: f64) -> f64 {
    match state {
        Some([z0, z1]) => {
            let o = sections[0].step(z0, x);
            sections[1].step(z1, o)
        }
        None => {
            let mut z0 = sections[0].steady(x);
            let o = sections[0].step(&mut z0, x);
            let mut z1 = sections[1].steady(o);
            let y = sections[1].step(&mut z1, o);
            *state = Some([z0, z1]);
            y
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

/// The sections of the low-pass at `cutoff_hz` for `sample_rate_hz`, `None` where it does not
/// filter (a cut-off at or above the Nyquist frequency, or not positive).
fn lowpass_sections(cutoff_hz: f64, sample_rate_hz: f64) -> Option<[Biquad; 2]> {
    (cutoff_hz > 0.0 && cutoff_hz < sample_rate_hz / 2.0)
        .then(|| butterworth4(cutoff_hz, sample_rate_hz))
}

/// Samples of the odd reflection at each end: three cut-off periods (fewer on a signal shorter
/// than that: one less than its length).
fn reflection_samples(cutoff_hz: f64, sample_rate_hz: f64) -> usize {
    (3.0 * sample_rate_hz / cutoff_hz) as usize
}

/// Zero-phase 4th-order Butterworth low-pass of `signal` sampled at `sample_rate_hz`.
pub fn lowpass_zero_phase(signal: &[f64], cutoff_hz: f64, sample_rate_hz: f64) -> Vec<f64> {
    let n = signal.len();
    let Some(sections) = lowpass_sections(cutoff_hz, sample_rate_hz).filter(|_| n >= 2) else {
        return signal.to_vec();
    };
    let pad = reflection_samples(cutoff_hz, sample_rate_hz).min(n - 1);
    let mut x = Vec::with_capacity(n + 2 * pad);
    for i in (1..=pad).rev() {
        x.push(2.0 * signal[0] - signal[i]);
    }
    x.extend_from_slice(signal);
    for i in 1..=pad {
        x.push(2.0 * signal[n - 1] - signal[n - 1 - i]);
    }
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
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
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

/// The statistics of one window, accumulated sample by sample in the order of the signal: the
/// mean as the plain sum, σ by Welford's update, the extremes, the losses and their events. A
/// sample counts when `from ≤ position ≤ to`; two losing samples of the window with no
/// contact between them are one event (samples outside the window do not split it).
#[derive(Debug, Clone, PartialEq)]
struct WindowAccumulator {
    from: f64,
    to: f64,
    n: u64,
    sum: f64,
    /// Welford's running mean and sum of squared deviations.
    mean: f64,
    m2: f64,
    max: f64,
    min: f64,
    lost: u64,
    events: Vec<LossEvent>,
    /// The loss under way: where it started and the last position in it.
    open: Option<(f64, f64)>,
}

impl WindowAccumulator {
    fn new(from: f64, to: f64) -> Self {
        Self {
            from,
            to,
            n: 0,
            sum: 0.0,
            mean: 0.0,
            m2: 0.0,
            max: f64::MIN,
            min: f64::MAX,
            lost: 0,
            events: Vec::new(),
            open: None,
        }
    }

    fn contains(&self, position: f64) -> bool {
        position >= self.from && position <= self.to
    }

    /// One sample: its position, its raw force and its filtered force.
    fn push(&mut self, position: f64, force: f64, filtered: f64) {
        if !self.contains(position) {
            return;
        }
        self.n += 1;
        self.sum += filtered;
        let delta = filtered - self.mean;
        self.mean += delta / self.n as f64;
        self.m2 += delta * (filtered - self.mean);
        self.max = self.max.max(filtered);
        self.min = self.min.min(filtered);
        if force <= 0.0 {
            self.lost += 1;
            let from = self.open.map_or(position, |(from, _)| from);
            self.open = Some((from, position));
        } else if let Some((from_m, to_m)) = self.open.take() {
            self.events.push(LossEvent { from_m, to_m });
        }
    }

    /// The statistics of the samples so far; a loss still under way ends at its last sample.
    fn result(&self, filter_hz: f64) -> Option<ContactForceStatistics> {
        if self.n == 0 {
            return None;
        }
        let n = self.n as f64;
        let mean = self.sum / n;
        let std = (self.m2 / n).sqrt();
        let mut loss_events = self.events.clone();
        if let Some((from_m, to_m)) = self.open {
            loss_events.push(LossEvent { from_m, to_m });
        }
        Some(ContactForceStatistics {
            mean_n: mean,
            std_n: std,
            stat_max_n: mean + 3.0 * std,
            stat_min_n: mean - 3.0 * std,
            max_n: self.max,
            min_n: self.min,
            contact_loss_percent: 100.0 * self.lost as f64 / n,
            loss_events,
            evaluation: Evaluation {
                from_m: self.from,
                to_m: self.to,
                filter_hz,
            },
        })
    }
}

/// Statistics of the contact force `force[i]` sampled at `position[i]` with the time step `dt`:
/// the whole signal is low-pass filtered at `filter_hz`, then the samples with
/// `from_m ≤ position ≤ to_m` are evaluated. `None` if the window holds no sample. The whole
/// series at once; [`ContactForceStream`] gives the same statistics from a bounded memory.
pub fn contact_force_statistics(
    position: &[f64],
    force: &[f64],
    dt: f64,
    from_m: f64,
    to_m: f64,
    filter_hz: f64,
) -> Option<ContactForceStatistics> {
    let filtered = lowpass_zero_phase(force, filter_hz, 1.0 / dt);
    let mut window = WindowAccumulator::new(from_m, to_m);
    for ((&x, &f), &y) in position.iter().zip(force).zip(&filtered) {
        window.push(x, f, y);
    }
    window.result(filter_hz)
}

/// Cut-off periods the backward pass of [`ContactForceStream`] starts ahead of the samples it
/// gives out. The slowest poles of the 4th-order Butterworth decay as `exp(−cos(3π/8)·2π·f_c·t)`,
/// so over 25 periods the state it starts from (the steady state of the sample there instead
/// of the true one) fades by `exp(−60) ≈ 1e-26`: far below the rounding of the output.
pub const STREAM_LOOKAHEAD_PERIODS: f64 = 25.0;

/// One sample held by [`ContactForceStream`]: where, the raw force, the force after the
/// forward pass.
#[derive(Debug, Clone, Copy, PartialEq)]
struct StreamSample {
    position: f64,
    force: f64,
    forward: f64,
}

/// The statistics of [`contact_force_statistics`] over windows fixed in advance, computed as
/// the samples arrive, holding at most `2 · lookahead` of them (25 cut-off periods each,
/// [`STREAM_LOOKAHEAD_PERIODS`]: 25 000 samples at dt = 1e-4 s and 20 Hz, whatever the length
/// of the run).
///
/// The zero-phase filter runs forwards then backwards over the whole signal. The forward pass
/// is causal: it runs on each sample as it comes (after the first three cut-off periods, which
/// the odd reflection at the start needs). The backward pass needs what comes after a
/// sample, so the samples wait: every `lookahead` samples, the backward pass runs from the
/// newest sample down over the `2 · lookahead` held and gives out the oldest `lookahead`,
/// which go into the window statistics and are dropped. Started `lookahead` samples ahead, it
/// gives the values of a pass from the end of the signal to rounding (see
/// [`STREAM_LOOKAHEAD_PERIODS`]). At the end (on a copy, so a run can be asked at any time),
/// the reflection at the end is added and the backward pass gives out the rest exactly as
/// [`lowpass_zero_phase`] does. A run shorter than the reflection is filtered at once at the
/// end, as [`lowpass_zero_phase`] would. Blocks with no sample in any window are dropped
/// without the backward pass.
#[derive(Debug, Clone)]
pub struct ContactForceStream {
    filter_hz: f64,
    sample_rate_hz: f64,
    /// `None`: the filter passes the signal unchanged (the cut-off at or above Nyquist).
    sections: Option<[Biquad; 2]>,
    /// Samples of the reflection at each end (the signal is longer once started).
    reflection: usize,
    /// How far ahead of what it gives out the backward pass starts, and how many it gives out
    /// at a time [samples].
    lookahead: usize,
    /// The forward pass's state; `None` until the signal is longer than the reflection.
    forward: Option<[[f64; 2]; 2]>,
    /// The samples not yet given out, oldest first.
    held: std::collections::VecDeque<StreamSample>,
    /// Work buffer of the backward pass.
    backward: Vec<f64>,
    peak_held: usize,
    /// Samples taken.
    samples: u64,
    windows: Vec<WindowAccumulator>,
    /// Samples given out (to the windows or dropped), oldest first.
    given: u64,
    /// Every how many samples the trace keeps one (0: no trace, [`Self::with_trace`]).
    trace_every: u64,
    /// The kept samples of the first window: (1-based sample number, position, filtered).
    trace: Vec<(u64, f64, f64)>,
}

impl ContactForceStream {
    /// A stream of a force sampled every `dt` [s], low-pass filtered at `filter_hz`, with no
    /// window yet ([`Self::add_window`]).
    pub fn new(dt: f64, filter_hz: f64) -> Self {
        let sample_rate_hz = 1.0 / dt;
        let sections = lowpass_sections(filter_hz, sample_rate_hz);
        let reflection = sections.map_or(0, |_| reflection_samples(filter_hz, sample_rate_hz));
        let lookahead = sections.map_or(0, |_| {
            ((STREAM_LOOKAHEAD_PERIODS * sample_rate_hz / filter_hz).ceil() as usize)
                .max(reflection + 1)
        });
        Self {
            filter_hz,
            sample_rate_hz,
            sections,
            reflection,
            lookahead,
            forward: None,
            held: std::collections::VecDeque::new(),
            backward: Vec::new(),
            peak_held: 0,
            samples: 0,
            windows: Vec::new(),
            given: 0,
            trace_every: 0,
            trace: Vec::new(),
        }
    }

    /// Also keeps the filtered force of every `every`-th sample (the 1-based sample numbers
    /// `every`, `2·every`, …) that falls in the first window: the trace `ctsim study` draws
    /// ([`Self::trace`]). The same values the window's statistics read; before the first
    /// sample.
    pub fn with_trace(mut self, every: u64) -> Self {
        assert_eq!(
            self.samples, 0,
            "a trace is asked for before the first sample"
        );
        self.trace_every = every;
        self
    }

    /// The trace of [`Self::with_trace`] as if the signal ended here: `(sample number,
    /// position, filtered force)` in order.
    pub fn trace(&self) -> Vec<(u64, f64, f64)> {
        let mut end = self.clone();
        end.finish();
        end.trace
    }

    /// Gives one sample out to the windows (and the trace).
    fn give(&mut self, position: f64, force: f64, filtered: f64) {
        self.given += 1;
        for w in &mut self.windows {
            w.push(position, force, filtered);
        }
        if self.trace_every > 0
            && self.given.is_multiple_of(self.trace_every)
            && self.windows.first().is_some_and(|w| w.contains(position))
        {
            self.trace.push((self.given, position, filtered));
        }
    }

    /// Adds the window `from..=to` (the positions' coordinates) and returns its index. Only
    /// before the first sample: a window added later would miss the samples given out.
    pub fn add_window(&mut self, from: f64, to: f64) -> usize {
        assert_eq!(self.samples, 0, "a window is added before the first sample");
        self.windows.push(WindowAccumulator::new(from, to));
        self.windows.len() - 1
    }

    /// Takes the next sample: the contact point's position and the contact force.
    pub fn push(&mut self, position: f64, force: f64) {
        self.samples += 1;
        let Some(sections) = self.sections else {
            self.give(position, force, force);
            return;
        };
        let forward = if self.forward.is_some() {
            cascade(&sections, &mut self.forward, force)
        } else {
            f64::NAN
        };
        self.held.push_back(StreamSample {
            position,
            force,
            forward,
        });
        self.peak_held = self.peak_held.max(self.held.len());
        if self.forward.is_none() && self.held.len() > self.reflection {
            self.start_forward(&sections);
        }
        if self.held.len() >= 2 * self.lookahead {
            self.give_out(&sections);
        }
    }

    /// The signal is now longer than the reflection: the forward pass runs over the reflection
    /// at the start, then over the samples held so far.
    fn start_forward(&mut self, sections: &[Biquad; 2]) {
        let x0 = self.held[0].force;
        for i in (1..=self.reflection).rev() {
            cascade(sections, &mut self.forward, 2.0 * x0 - self.held[i].force);
        }
        for s in self.held.iter_mut() {
            s.forward = cascade(sections, &mut self.forward, s.force);
        }
    }

    /// The backward pass over the held samples, from `ahead` (its values, already forward
    /// filtered, taken first) and then the held ones from the newest: their filtered values
    /// in `self.backward`, oldest first.
    fn backward_pass(&mut self, sections: &[Biquad; 2], ahead: &[f64]) {
        let mut state = None;
        for &v in ahead.iter().rev() {
            cascade(sections, &mut state, v);
        }
        self.backward.clear();
        self.backward.extend(
            self.held
                .iter()
                .rev()
                .map(|s| cascade(sections, &mut state, s.forward)),
        );
        self.backward.reverse();
    }

    /// Gives out the oldest `lookahead` held samples.
    fn give_out(&mut self, sections: &[Biquad; 2]) {
        let count = self.held.len() - self.lookahead;
        let wanted = self
            .held
            .iter()
            .take(count)
            .any(|s| self.windows.iter().any(|w| w.contains(s.position)));
        if wanted {
            self.backward_pass(sections, &[]);
            let held = std::mem::take(&mut self.held);
            let backward = std::mem::take(&mut self.backward);
            for (s, &y) in held.iter().zip(&backward).take(count) {
                self.give(s.position, s.force, y);
            }
            self.held = held;
            self.backward = backward;
        } else {
            self.given += count as u64;
        }
        self.held.drain(..count);
    }

    /// Gives out every held sample as the end of the signal.
    fn finish(&mut self) {
        let Some(sections) = self.sections else {
            return;
        };
        if self.forward.is_none() {
            // Shorter than the reflection: all of it is still here.
            let force: Vec<f64> = self.held.iter().map(|s| s.force).collect();
            let filtered = lowpass_zero_phase(&force, self.filter_hz, self.sample_rate_hz);
            let out: Vec<(f64, f64, f64)> = self
                .held
                .iter()
                .zip(filtered)
                .map(|(s, y)| (s.position, s.force, y))
                .collect();
            for (position, force, y) in out {
                self.give(position, force, y);
            }
        } else {
            let n = self.held.len();
            let last = self.held[n - 1].force;
            let end: Vec<f64> = (1..=self.reflection)
                .map(|i| {
                    let x = 2.0 * last - self.held[n - 1 - i].force;
                    cascade(&sections, &mut self.forward, x)
                })
                .collect();
            self.backward_pass(&sections, &end);
            let out: Vec<(f64, f64, f64)> = self
                .held
                .iter()
                .zip(&self.backward)
                .map(|(s, &y)| (s.position, s.force, y))
                .collect();
            for (position, force, y) in out {
                self.give(position, force, y);
            }
        }
        self.held.clear();
    }

    /// The statistics of each window (in the order they were added) over the samples so far,
    /// as if the signal ended here; `None` for a window that holds no sample.
    pub fn statistics(&self) -> Vec<Option<ContactForceStatistics>> {
        let mut end = self.clone();
        end.finish();
        end.windows
            .iter()
            .map(|w| w.result(self.filter_hz))
            .collect()
    }

    /// Samples held now.
    pub fn held_samples(&self) -> usize {
        self.held.len()
    }

    /// The most samples held at any time.
    pub fn peak_held_samples(&self) -> usize {
        self.peak_held
    }

    /// The most memory the stream holds [bytes]: its samples at [`Self::capacity`], the
    /// backward pass's buffer, and the copy that [`Self::statistics`] finishes.
    pub fn memory_bytes(&self) -> u64 {
        let samples = self.capacity() * std::mem::size_of::<StreamSample>();
        let backward = self.capacity() * std::mem::size_of::<f64>();
        2 * (samples + backward) as u64
    }

    /// The most samples the stream ever holds (`2 · lookahead`): bounded, whatever the length
    /// of the signal.
    pub fn capacity(&self) -> usize {
        (2 * self.lookahead).max(self.reflection + 1)
    }
}

/// The frequency bands of the acceleration statistics [Hz]: each acceleration is low-pass
/// filtered at the band's limit by the filter of the contact-force statistics (4th-order
/// Butterworth, forwards and backwards: −6 dB at the limit) before its peak and RMS are
/// taken. Only the 20 Hz band of the contact-force statistics (EN 50317/50318) is reported:
/// it is the only one that has converged in the Ritz terms with the built-ins' terms (within
/// 3.8 % between 120 and 240 terms per span at 100 m/s, 2.8 % between 60 and 240 at 60 m/s;
/// the ratios coupled / reference within 0.12 % and 1.6 %). Wider bands have not: at ≤ 50 Hz
/// the head's RMS still changes by 11 % between 120 and 240 terms at 100 m/s, at ≤ 200 Hz the
/// contact wire's peaks by 17–55 % (docs/accelerations.md;
/// `tests/catenary_accelerations.rs` shows it). The time step is not the limit: halving it
/// changes every band by ≤ 0.13 %.
pub const ACCELERATION_BANDS_HZ: [f64; 1] = [20.0];

/// The peak and the RMS of a band-limited signal over a window (summary JSON
/// `accelerations.…bands[]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BandStatistics {
    /// The band's upper limit (the low-pass cut-off) [Hz].
    pub band_hz: f64,
    /// Largest absolute value of the filtered signal over the window [m/s²].
    pub peak_m_s2: f64,
    /// Root mean square of the filtered signal over the window [m/s²].
    pub rms_m_s2: f64,
}

impl BandStatistics {
    /// From the statistics of the filtered signal: the peak is the larger of |max| and |min|,
    /// the RMS `√(mean² + σ²)` (σ is the population deviation, so this is the root of the
    /// mean square).
    fn of(band_hz: f64, s: &ContactForceStatistics) -> Self {
        Self {
            band_hz,
            peak_m_s2: s.max_n.abs().max(s.min_n.abs()),
            rms_m_s2: (s.mean_n * s.mean_n + s.std_n * s.std_n).sqrt(),
        }
    }
}

/// One signal's band-limited peak and RMS over a window of positions fixed in advance,
/// computed as the samples arrive: one [`ContactForceStream`] per band (the same zero-phase
/// filter and the same bounded memory, 50 cut-off periods of samples per band).
#[derive(Debug, Clone)]
pub struct BandStream {
    bands: Vec<f64>,
    streams: Vec<ContactForceStream>,
}

impl BandStream {
    /// A signal sampled every `dt` [s], filtered in each band of `bands_hz`, evaluated over
    /// `from..=to` (the positions' coordinates).
    pub fn new(dt: f64, bands_hz: &[f64], from: f64, to: f64) -> Self {
        let streams = bands_hz
            .iter()
            .map(|&b| {
                let mut s = ContactForceStream::new(dt, b);
                s.add_window(from, to);
                s
            })
            .collect();
        Self {
            bands: bands_hz.to_vec(),
            streams,
        }
    }

    /// Takes the next sample: the position the window is judged by and the value.
    pub fn push(&mut self, position: f64, value: f64) {
        for s in &mut self.streams {
            s.push(position, value);
        }
    }

    /// Each band's peak and RMS over the window so far (as if the signal ended here), in the
    /// order of the bands; `None` for all while no sample fell in the window.
    pub fn statistics(&self) -> Option<Vec<BandStatistics>> {
        self.bands
            .iter()
            .zip(&self.streams)
            .map(|(&b, s)| {
                s.statistics()
                    .into_iter()
                    .next()
                    .flatten()
                    .map(|st| BandStatistics::of(b, &st))
            })
            .collect()
    }

    /// The most memory one stream of samples every `dt` in the bands `bands_hz` holds
    /// [bytes] ([`ContactForceStream::memory_bytes`] summed over the bands).
    pub fn memory_bytes(dt: f64, bands_hz: &[f64]) -> u64 {
        bands_hz
            .iter()
            .map(|&b| ContactForceStream::new(dt, b).memory_bytes())
            .sum()
    }
}

/// [`BandStatistics`] of a whole series at once (the reference of [`BandStream`]): `value[i]`
/// at `position[i]`, sampled every `dt`, low-pass filtered at `band_hz` over the whole series,
/// then evaluated over `from..=to`. `None` if no sample lies in the window.
pub fn band_statistics(
    position: &[f64],
    value: &[f64],
    dt: f64,
    from: f64,
    to: f64,
    band_hz: f64,
) -> Option<BandStatistics> {
    contact_force_statistics(position, value, dt, from, to, band_hz)
        .map(|s| BandStatistics::of(band_hz, &s))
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
    /// A doubled loss event once came from the study's merged list (`study.rs`), not from here, but the
    /// extraction is where an event at the end of the window or of the run would be closed
    /// twice or not at all: a series that ends inside a loss has that loss once, ending at its
    /// last sample, in the batch statistics and in the stream.
    #[test]
    fn a_series_ending_inside_a_loss_closes_that_event_once() {
        let pos: Vec<f64> = (0..500).map(|i| i as f64 * 0.1).collect();
        let mut f = vec![100.0; 500];
        for v in &mut f[100..110] {
            *v = -2.0;
        }
        for v in &mut f[480..] {
            *v = -1.0;
        }
        let expected = [(10.0, 10.9), (48.0, 49.9)];
        let check = |s: &ContactForceStatistics| {
            assert_eq!(s.loss_events.len(), 2, "{:?}", s.loss_events);
            for (e, (from, to)) in s.loss_events.iter().zip(expected) {
                assert!(
                    (e.from_m - from).abs() < 1e-9 && (e.to_m - to).abs() < 1e-9,
                    "{e:?}"
                );
            }
        };
        check(&contact_force_statistics(&pos, &f, 1e-3, 0.0, 100.0, 20.0).unwrap());
        let mut stream = ContactForceStream::new(1e-3, 20.0);
        stream.add_window(0.0, 100.0);
        for (&x, &y) in pos.iter().zip(&f) {
            stream.push(x, y);
        }
        check(stream.statistics()[0].as_ref().unwrap());
        // Asked twice (each time as if the run ended there), the answer is the same.
        assert_eq!(stream.statistics(), stream.statistics());
    }

    /// A force with content below and above the cut-off and two contact losses, through windows
    /// before, across and after the blocks the stream gives out, and one at the very end.
    fn long_signal(n: usize, dt: f64) -> (Vec<f64>, Vec<f64>) {
        let pos: Vec<f64> = (0..n).map(|i| i as f64 * dt * 50.0).collect();
        let f: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 * dt;
                let v = 120.0
                    + 60.0 * (2.0 * PI * 1.7 * t).sin()
                    + 25.0 * (2.0 * PI * 55.0 * t).sin()
                    + 10.0 * (2.0 * PI * 13.0 * t).cos();
                if (0.4..0.43).contains(&(t % 2.0)) {
                    -5.0
                } else {
                    v
                }
            })
            .collect();
        (pos, f)
    }

    #[test]
    fn the_stream_gives_the_statistics_of_the_whole_series_to_rounding() {
        let dt = 1e-3;
        let (pos, f) = long_signal(40_000, dt);
        let end = *pos.last().unwrap();
        let windows = [
            (0.0, 10.0),
            (30.0, 1_500.0),
            (700.0, 701.0),
            (end - 40.0, end),
            (-5.0, end + 1.0),
        ];
        let mut stream = ContactForceStream::new(dt, FILTER_HZ);
        for &(a, b) in &windows {
            stream.add_window(a, b);
        }
        for (&x, &y) in pos.iter().zip(&f) {
            stream.push(x, y);
        }
        assert!(stream.peak_held_samples() <= stream.capacity());
        assert!(stream.capacity() < 5_000, "{}", stream.capacity());
        for (s, &(a, b)) in stream.statistics().iter().zip(&windows) {
            let s = s.as_ref().unwrap();
            let r = contact_force_statistics(&pos, &f, dt, a, b, FILTER_HZ).unwrap();
            let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * y.abs().max(1.0);
            assert!(
                close(s.mean_n, r.mean_n)
                    && close(s.std_n, r.std_n)
                    && close(s.max_n, r.max_n)
                    && close(s.min_n, r.min_n),
                "window {a}–{b}: {s:?} against {r:?}"
            );
            assert_eq!(
                (s.contact_loss_percent, &s.loss_events, s.evaluation),
                (r.contact_loss_percent, &r.loss_events, r.evaluation)
            );
        }
    }

    #[test]
    fn a_series_shorter_than_the_reflection_is_filtered_as_a_whole() {
        let dt = 1e-4;
        let (pos, f) = long_signal(700, dt);
        let mut stream = ContactForceStream::new(dt, FILTER_HZ);
        stream.add_window(0.0, 100.0);
        for (&x, &y) in pos.iter().zip(&f) {
            stream.push(x, y);
        }
        let r = contact_force_statistics(&pos, &f, dt, 0.0, 100.0, FILTER_HZ);
        assert_eq!(stream.statistics()[0], r);
    }

    /// Without a filter (cut-off above Nyquist) nothing is held.
    #[test]
    fn without_a_filter_the_stream_holds_nothing() {
        let (pos, f) = long_signal(1000, 0.05);
        let mut stream = ContactForceStream::new(0.05, FILTER_HZ);
        stream.add_window(0.0, 1e9);
        for (&x, &y) in pos.iter().zip(&f) {
            stream.push(x, y);
        }
        assert_eq!(stream.peak_held_samples(), 0);
        let r = contact_force_statistics(&pos, &f, 0.05, 0.0, 1e9, FILTER_HZ);
        assert_eq!(stream.statistics()[0], r);
    }

    /// The band stream gives the peak and RMS of the whole series filtered at once, and the
    /// 20 Hz band of a 5 Hz + 120 Hz signal keeps the 5 Hz part only (RMS 1/√2 of its
    /// amplitude) while the 200 Hz band keeps both.
    #[test]
    fn band_stream_gives_the_peak_and_rms_of_each_band() {
        let dt = 1e-4;
        let n = 40_000;
        let pos: Vec<f64> = (0..n).map(|i| i as f64 * dt * 50.0).collect();
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 * dt;
                2.0 * (2.0 * PI * 5.0 * t).sin() + 1.0 * (2.0 * PI * 120.0 * t).sin()
            })
            .collect();
        let bands = [20.0, 200.0];
        let mut s = BandStream::new(dt, &bands, 50.0, 150.0);
        for (&p, &v) in pos.iter().zip(&x) {
            s.push(p, v);
        }
        let got = s.statistics().unwrap();
        for (g, &b) in got.iter().zip(&bands) {
            let r = band_statistics(&pos, &x, dt, 50.0, 150.0, b).unwrap();
            assert!(
                (g.peak_m_s2 - r.peak_m_s2).abs() < 1e-12 * r.peak_m_s2,
                "{g:?} {r:?}"
            );
            assert!(
                (g.rms_m_s2 - r.rms_m_s2).abs() < 1e-12 * r.rms_m_s2,
                "{g:?} {r:?}"
            );
        }
        // 20 Hz band: the 120 Hz part is attenuated by |H|² = 1/(1 + 6^8) ≈ 6e-7.
        assert!(
            (got[0].rms_m_s2 - 2.0 / 2f64.sqrt()).abs() < 2e-3,
            "{:?}",
            got[0]
        );
        // 200 Hz band: both parts (5 Hz passed, 120 Hz at |H|² = 1/(1 + 0.6^8) = 0.983).
        let both = (2.0f64.powi(2) / 2.0 + (0.983f64).powi(2) / 2.0).sqrt();
        assert!((got[1].rms_m_s2 - both).abs() < 3e-3, "{:?} {both}", got[1]);
        assert!(BandStream::new(dt, &[], 0.0, 1.0)
            .statistics()
            .unwrap()
            .is_empty());
    }
}
