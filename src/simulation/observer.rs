//! The one results path: everything a run reports is accumulated here from its frames — the
//! peaks of the base motion (over the run and over an initial window), the contact-force
//! statistics of every pantograph over the evaluation window and any other window asked for
//! before the run, the largest steady-arm uplift, and the steps whose dropper iteration did not
//! converge. [`Simulation`] feeds it; `ctsim run`, `ctsim study` and `ctsim validate` read
//! their numbers from it.
//!
//! What it keeps does not grow with the length of the run: the contact force goes through a
//! [`ContactForceStream`] per pantograph, which holds at most 50 cut-off periods of samples
//! (2.5 s at 20 Hz: 25 000 samples at dt = 1e-4 s) and accumulates the statistics of the
//! windows as the samples leave it. The windows are therefore fixed before the first frame
//! ([`Observer::with_window`]).
//!
//! [`Simulation`]: super::Simulation

use super::frame::{Frame, WirePoint};
use crate::report::statistics::{
    BandStatistics, BandStream, ContactForceStatistics, ContactForceStream, SteadyArmUplift,
    UpliftTracker, ACCELERATION_BANDS_HZ, FILTER_HZ,
};
use crate::report::{AccelerationSummary, BaseSummary, PantographAcceleration, PointAcceleration};

/// Where subsystem (A) lies and where it is evaluated, for the observer.
#[derive(Debug, Clone, PartialEq)]
pub struct ObservedCatenary {
    /// Start of the catenary section along the track [m] (frame positions are in catenary
    /// coordinates; the outputs are along the track).
    pub start: f64,
    /// The evaluation window of the statistics, catenary coordinates [m].
    pub evaluation: (f64, f64),
    /// Positions along the track of the steady arms whose uplift the frames carry [m].
    pub steady_arm_x: Vec<f64>,
    /// The points whose accelerations the frames carry ([`Frame::wire_acceleration`]), x
    /// along the track [m].
    pub acceleration_points: Vec<WirePoint>,
}

/// Accumulates a run's results from its frames.
#[derive(Debug, Clone)]
pub struct Observer {
    catenary: Option<ObservedCatenary>,
    base_peaks: Vec<BaseSummary>,
    /// Length of the initial window [s] and the base-motion peaks within it.
    initial_window: f64,
    initial_peaks: Vec<BaseSummary>,
    /// The windows of the statistics along the track [m], the evaluation window first; each
    /// pantograph's stream has them in this order.
    windows: Vec<(f64, f64)>,
    /// Each pantograph's contact force (position in catenary coordinates).
    contact: Vec<ContactForceStream>,
    uplift: UpliftTracker,
    /// The bands of the acceleration statistics [Hz].
    bands: Vec<f64>,
    /// The time step [s].
    dt: f64,
    /// The band-limited accelerations of each wire point (judged by the leading pantograph's
    /// contact point in the evaluation window), while the point moves.
    wire_acceleration: Vec<PointStream>,
    /// Each pantograph's head and frame accelerations (judged by its own contact point).
    pantograph_acceleration: Vec<[BandStream; 2]>,
    unconverged_steps: u64,
    max_dropper_iterations: usize,
    /// Every how many steps the traces keep a sample (0: no traces, [`Self::with_traces`]).
    trace_every: u64,
    /// Each pantograph's base-motion trace: W [mm], W' [m/s], W'' [m/s²].
    base_traces: Vec<[Trace; 3]>,
}

/// The band-limited acceleration of one wire point. A point of the one section moves from the
/// first step to the last. A point of a line's section moves only while its section is stepped
/// (docs/model.md §3.10): before, it is at rest (its acceleration exactly zero) and holds no
/// stream; after the last head has left the section, its statistics are kept and its stream
/// (25 cut-off periods of samples) is dropped. So the memory held for the points is that of
/// the sections near the train, not of the line, and a line point's peak and RMS are over the
/// steps its section moves while the leading pantograph is in the evaluation window.
#[derive(Debug, Clone)]
enum PointStream {
    /// Its section not yet stepped.
    AtRest,
    /// Its section stepped.
    Moving(BandStream),
    /// Its section left behind: the statistics of the steps it moved.
    Left(Option<Vec<BandStatistics>>),
}

impl PointStream {
    /// The statistics so far (as if the signal ended here).
    fn statistics(&self) -> Option<Vec<BandStatistics>> {
        match self {
            Self::AtRest => None,
            Self::Moving(s) => s.statistics(),
            Self::Left(st) => st.clone(),
        }
    }
}

/// Samples of one quantity kept for `ctsim study`'s comparison recording: at every n-th step
/// while the pantograph's contact point is in the evaluation window.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// The step of each sample.
    pub step: Vec<u64>,
    /// The pantograph's contact point along the track [m].
    pub position_m: Vec<f64>,
    /// The values.
    pub values: Vec<f64>,
}

impl Trace {
    fn push(&mut self, step: u64, position_m: f64, value: f64) {
        self.step.push(step);
        self.position_m.push(position_m);
        self.values.push(value);
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Whether it has no sample.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
}

/// One pantograph's traces ([`Observer::traces`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PantographTraces {
    /// The contact force, 20 Hz low-pass filtered as the statistics read it [N].
    pub contact_force: Trace,
    /// The base motion: W [mm], W' [m/s], W'' [m/s²] (as the recording's
    /// `plots/pantograph_base/…` series).
    pub base: [Trace; 3],
}

fn update_peaks(peaks: &mut [BaseSummary], frame: &Frame) {
    for (peak, b) in peaks.iter_mut().zip(&frame.pantographs) {
        peak.max_abs_displacement_mm = peak.max_abs_displacement_mm.max(b.displacement.abs() * 1e3);
        peak.max_abs_velocity_m_s = peak.max_abs_velocity_m_s.max(b.velocity.abs());
        peak.max_abs_acceleration_m_s2 = peak.max_abs_acceleration_m_s2.max(b.acceleration.abs());
    }
}

impl Observer {
    /// An observer of `pantographs` pantographs stepped with `dt` [s], with subsystem (A) as
    /// described, if it runs. The initial window is empty until [`Self::with_initial_window`].
    pub fn new(pantographs: usize, dt: f64, catenary: Option<ObservedCatenary>) -> Self {
        let arms = catenary
            .as_ref()
            .map_or_else(Vec::new, |c| c.steady_arm_x.clone());
        let series = if catenary.is_some() { pantographs } else { 0 };
        let bands = ACCELERATION_BANDS_HZ.to_vec();
        let band_stream =
            |c: &ObservedCatenary| BandStream::new(dt, &bands, c.evaluation.0, c.evaluation.1);
        let (wire_acceleration, pantograph_acceleration) = match &catenary {
            Some(c) => (
                c.acceleration_points
                    .iter()
                    .map(|p| match p.section {
                        None => PointStream::Moving(band_stream(c)),
                        Some(_) => PointStream::AtRest,
                    })
                    .collect(),
                (0..pantographs)
                    .map(|_| [band_stream(c), band_stream(c)])
                    .collect(),
            ),
            None => (Vec::new(), Vec::new()),
        };
        let mut observer = Self {
            catenary,
            base_peaks: vec![BaseSummary::default(); pantographs],
            initial_window: f64::NEG_INFINITY,
            initial_peaks: vec![BaseSummary::default(); pantographs],
            windows: Vec::new(),
            contact: vec![ContactForceStream::new(dt, FILTER_HZ); series],
            uplift: UpliftTracker::new(arms),
            bands,
            dt,
            wire_acceleration,
            pantograph_acceleration,
            unconverged_steps: 0,
            max_dropper_iterations: 0,
            trace_every: 0,
            base_traces: Vec::new(),
        };
        if let Some(c) = &observer.catenary {
            let (from, to) = (c.start + c.evaluation.0, c.start + c.evaluation.1);
            observer = observer.with_window(from, to);
        }
        observer
    }

    /// Also keep the base-motion peaks of the frames with `t ≤ seconds` (the initial
    /// transient, `ctsim study`).
    pub fn with_initial_window(mut self, seconds: f64) -> Self {
        self.initial_window = seconds;
        self
    }

    /// Also take the contact-force statistics over `from..=to` along the track [m]
    /// ([`Self::contact_force_statistics`]). Before the first frame (panics after it).
    pub fn with_window(mut self, from: f64, to: f64) -> Self {
        if let Some(c) = &self.catenary {
            for s in &mut self.contact {
                s.add_window(from - c.start, to - c.start);
            }
            self.windows.push((from, to));
        }
        self
    }

    /// Also keeps, at every `every`-th step (steps `every`, `2·every`, …) while a pantograph's
    /// contact point is in the evaluation window, its filtered contact force (the values the
    /// statistics read) and its base motion ([`Self::traces`]); without subsystem (A) nothing.
    /// Before the first frame.
    pub fn with_traces(mut self, every: u64) -> Self {
        if self.catenary.is_none() || every == 0 {
            return self;
        }
        self.trace_every = every;
        self.contact = self
            .contact
            .into_iter()
            .map(|s| s.with_trace(every))
            .collect();
        self.base_traces = vec![Default::default(); self.contact.len()];
        self
    }

    /// The traces of [`Self::with_traces`], one per pantograph (empty without).
    pub fn traces(&self) -> Vec<PantographTraces> {
        if self.trace_every == 0 {
            return Vec::new();
        }
        let start = self.catenary.as_ref().map_or(0.0, |c| c.start);
        self.contact
            .iter()
            .zip(&self.base_traces)
            .map(|(s, base)| {
                let mut force = Trace::default();
                for (step, x, f) in s.trace() {
                    force.push(step, x + start, f);
                }
                PantographTraces {
                    contact_force: force,
                    base: base.clone(),
                }
            })
            .collect()
    }

    /// Takes no accelerations of wire points from the frames (their summary lists no point):
    /// [`super::Simulation::without_wire_accelerations`]. Before the first frame.
    pub fn leave_out_wire_accelerations(&mut self) {
        if let Some(c) = &mut self.catenary {
            c.acceleration_points.clear();
        }
        self.wire_acceleration.clear();
    }

    /// Takes one frame: the initial one (step 0) counts for the peaks only, every later one
    /// also for the contact-force statistics and the uplift.
    pub fn observe(&mut self, frame: &Frame) {
        if frame.time <= self.initial_window + 1e-12 {
            update_peaks(&mut self.initial_peaks, frame);
        }
        if frame.step == 0 {
            return;
        }
        update_peaks(&mut self.base_peaks, frame);
        for (s, c) in self.contact.iter_mut().zip(&frame.contact) {
            s.push(c.position, c.contact_force);
        }
        if self.trace_every > 0 && frame.step.is_multiple_of(self.trace_every) {
            // The window as the contact-force streams hold it (catenary coordinates).
            let start = self.catenary.as_ref().map_or(0.0, |c| c.start);
            let (from, to) = self
                .windows
                .first()
                .map_or((0.0, -1.0), |&(a, b)| (a - start, b - start));
            for ((t, c), b) in self
                .base_traces
                .iter_mut()
                .zip(&frame.contact)
                .zip(&frame.pantographs)
            {
                if c.position >= from && c.position <= to {
                    let x = c.position + start;
                    t[0].push(frame.step, x, b.displacement * 1e3);
                    t[1].push(frame.step, x, b.velocity);
                    t[2].push(frame.step, x, b.acceleration);
                }
            }
        }
        self.uplift.update(&frame.uplift);
        if let (Some(lead), Some(c)) = (frame.contact.first(), &self.catenary) {
            for ((s, &a), p) in self
                .wire_acceleration
                .iter_mut()
                .zip(&frame.wire_acceleration)
                .zip(&c.acceleration_points)
            {
                let moving = p
                    .section
                    .is_none_or(|k| frame.sections_stepped.get(k).copied().unwrap_or(false));
                match (moving, &mut *s) {
                    (true, PointStream::Moving(b)) => b.push(lead.position, a),
                    (true, PointStream::AtRest) => {
                        let mut b =
                            BandStream::new(self.dt, &self.bands, c.evaluation.0, c.evaluation.1);
                        b.push(lead.position, a);
                        *s = PointStream::Moving(b);
                    }
                    (false, PointStream::Moving(b)) => *s = PointStream::Left(b.statistics()),
                    // At rest still, or left behind: a line's section is stepped once, from
                    // when the leading head reaches it until the last has left it (the train
                    // runs one way).
                    (false, _) | (true, PointStream::Left(_)) => {}
                }
            }
        }
        for ((s, a), c) in self
            .pantograph_acceleration
            .iter_mut()
            .zip(&frame.pantograph_acceleration)
            .zip(&frame.contact)
        {
            s[0].push(c.position, a[0]);
            s[1].push(c.position, a[1]);
        }
    }

    /// The band-limited accelerations over the evaluation window (peak and RMS per band):
    /// `None` without subsystem (A) or before the evaluation window was reached.
    pub fn accelerations(&self) -> Option<AccelerationSummary> {
        let c = self.catenary.as_ref()?;
        let points = c
            .acceleration_points
            .iter()
            .zip(&self.wire_acceleration)
            .filter_map(|(p, s)| {
                Some(PointAcceleration {
                    wire: p.wire.name(),
                    place: p.place.name(),
                    x_m: p.x,
                    section: p.section.map(|s| s + 1),
                    bands: s.statistics()?,
                })
            })
            .collect();
        let pantographs = self
            .pantograph_acceleration
            .iter()
            .enumerate()
            .map(|(i, [head, frame])| {
                Some(PantographAcceleration {
                    id: i + 1,
                    head: head.statistics()?,
                    frame: frame.statistics()?,
                })
            })
            .collect::<Option<Vec<_>>>()?;
        Some(AccelerationSummary {
            bands_hz: self.bands.clone(),
            from_m: c.start + c.evaluation.0,
            to_m: c.start + c.evaluation.1,
            points,
            pantographs,
        })
    }

    /// Takes the dropper iteration of one step of subsystem (A): how many iterations it took
    /// and whether it converged.
    pub fn observe_dropper_iteration(&mut self, iterations: usize, converged: bool) {
        self.max_dropper_iterations = self.max_dropper_iterations.max(iterations);
        if !converged {
            self.unconverged_steps += 1;
        }
    }

    /// Peaks of each pantograph's base motion over the run.
    pub fn base_peaks(&self) -> &[BaseSummary] {
        &self.base_peaks
    }

    /// Peaks of each pantograph's base motion over the initial window.
    pub fn initial_peaks(&self) -> &[BaseSummary] {
        &self.initial_peaks
    }

    /// Steps whose dropper iteration stopped at its limit without converging.
    pub fn unconverged_dropper_steps(&self) -> u64 {
        self.unconverged_steps
    }

    /// Most dropper iterations in one step.
    pub fn max_dropper_iterations(&self) -> usize {
        self.max_dropper_iterations
    }

    /// Statistics of pantograph `p`'s contact force (20 Hz low-pass filtered) while its contact
    /// point is within `from..=to` along the track [m], with positions along the track: the
    /// evaluation window or one asked for with [`Self::with_window`] (the same numbers). `None`
    /// without subsystem (A), for a window not asked for, or when no step falls in it.
    pub fn contact_force_statistics(
        &self,
        p: usize,
        from: f64,
        to: f64,
    ) -> Option<ContactForceStatistics> {
        let w = self.windows.iter().position(|&w| w == (from, to))?;
        self.window_statistics(p, w)
    }

    /// The statistics of pantograph `p` over the evaluation window.
    pub fn evaluation_statistics(&self, p: usize) -> Option<ContactForceStatistics> {
        self.window_statistics(p, 0)
    }

    /// Statistics over window `w` of [`Self::windows`], reported along the track.
    fn window_statistics(&self, p: usize, w: usize) -> Option<ContactForceStatistics> {
        let c = self.catenary.as_ref()?;
        let mut s = self.contact.get(p)?.statistics().into_iter().nth(w)??;
        let (from, to) = self.windows[w];
        s.evaluation.from_m = from;
        s.evaluation.to_m = to;
        for e in &mut s.loss_events {
            e.from_m += c.start;
            e.to_m += c.start;
        }
        Some(s)
    }

    /// Contact-force samples held now, all pantographs together (bounded: see the module
    /// documentation).
    pub fn held_samples(&self) -> usize {
        self.contact
            .iter()
            .map(ContactForceStream::held_samples)
            .sum()
    }

    /// The most contact-force samples held at any time, all pantographs together.
    pub fn peak_held_samples(&self) -> usize {
        self.contact
            .iter()
            .map(ContactForceStream::peak_held_samples)
            .sum()
    }

    /// The largest uplift at each observed steady arm (empty without subsystem (A)).
    pub fn steady_arms(&self) -> Vec<SteadyArmUplift> {
        self.uplift.results()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catenary::PantographState;
    use crate::coupling::BaseMotion;

    fn frame(step: u64, dt: f64, x: f64, force: f64, base: f64) -> Frame {
        Frame {
            step,
            time: step as f64 * dt,
            position: x,
            pantographs: vec![BaseMotion {
                displacement: base,
                velocity: -2.0 * base,
                acceleration: 3.0 * base,
            }],
            wheel_rail: Vec::new(),
            contact: vec![PantographState {
                position: x,
                contact_force: force,
                head: 0.0,
                frame: 0.0,
                masses: [0.0; 3],
                n_masses: 2,
                wire: 0.0,
                wire_static: 0.0,
                on_wire: true,
                wires: [None; 2],
            }],
            uplift: vec![1e-3 * base],
            wire_acceleration: vec![2.0 * base],
            pantograph_acceleration: vec![[4.0 * base, -base]],
            sections_stepped: Vec::new(),
            snapshot: None,
        }
    }

    fn observed(start: f64) -> Observer {
        Observer::new(
            1,
            0.01,
            Some(ObservedCatenary {
                start,
                evaluation: (1.0, 3.0),
                steady_arm_x: vec![start + 2.0],
                acceleration_points: vec![WirePoint {
                    wire: crate::catenary::WireName::ContactWire,
                    place: crate::catenary::PointPlace::SteadyArm,
                    x: start + 2.0,
                    section: None,
                }],
            }),
        )
        .with_initial_window(0.02)
    }

    #[test]
    fn peaks_skip_the_initial_frame_and_the_initial_window_keeps_its_own() {
        let mut o = observed(0.0);
        o.observe(&frame(0, 0.01, 0.0, 120.0, 5.0));
        for (s, b) in [(1, 0.5), (2, -1.5), (3, 4.0)] {
            o.observe(&frame(s, 0.01, s as f64, 120.0, b));
        }
        // Step 0 is the state before the run: not a peak of the run.
        assert_eq!(o.base_peaks()[0].max_abs_displacement_mm, 4000.0);
        assert_eq!(o.base_peaks()[0].max_abs_velocity_m_s, 8.0);
        // t ≤ 0.02 s: steps 0, 1, 2.
        assert_eq!(o.initial_peaks()[0].max_abs_displacement_mm, 5000.0);
        assert_eq!(o.initial_peaks()[0].max_abs_acceleration_m_s2, 15.0);
        assert!((o.steady_arms()[0].max_uplift_mm - 4.0).abs() < 1e-12);
    }

    /// The accelerations are taken over the evaluation window, the wire points by the leading
    /// pantograph's contact point, the head and frame by their own. At dt = 0.05 s the 20 Hz
    /// band is above the 10 Hz Nyquist frequency, so the values pass unfiltered: steps 1..=5
    /// at x = 0..4 m (window 1–3 m: steps 2, 3, 4), wire 2·base, head 4·base, frame −base.
    #[test]
    fn accelerations_are_taken_over_the_evaluation_window() {
        let dt = 0.05;
        let mut o = Observer::new(
            1,
            dt,
            Some(ObservedCatenary {
                start: 10.0,
                evaluation: (1.0, 3.0),
                steady_arm_x: vec![],
                acceleration_points: vec![WirePoint {
                    wire: crate::catenary::WireName::ContactWire,
                    place: crate::catenary::PointPlace::SteadyArm,
                    x: 12.0,
                    section: None,
                }],
            }),
        );
        assert!(o.accelerations().is_none(), "nothing before the window");
        o.observe(&frame(0, dt, 0.0, 120.0, 9.0));
        for (s, b) in [(1, 100.0), (2, 0.5), (3, -1.5), (4, 4.0), (5, 100.0)] {
            o.observe(&frame(s, dt, (s - 1) as f64, 120.0, b));
        }
        let a = o.accelerations().unwrap();
        assert_eq!(a.bands_hz, ACCELERATION_BANDS_HZ.to_vec());
        assert_eq!((a.from_m, a.to_m), (11.0, 13.0));
        assert_eq!(
            (a.points[0].wire, a.points[0].place),
            ("contact_wire", "steady_arm")
        );
        assert_eq!(a.points[0].x_m, 12.0);
        let wire = a.points[0].bands[0];
        assert!((wire.peak_m_s2 - 8.0).abs() < 1e-12, "{wire:?}");
        let rms = ((1.0f64 + 9.0 + 64.0) / 3.0).sqrt();
        assert!((wire.rms_m_s2 - rms).abs() < 1e-12, "{wire:?}");
        assert!((a.pantographs[0].head[0].peak_m_s2 - 16.0).abs() < 1e-12);
        assert!((a.pantographs[0].frame[0].peak_m_s2 - 4.0).abs() < 1e-12);
    }

    /// A line's point takes its samples only while its section is stepped: the point of
    /// section 1 (stepped at steps 1–3) and that of section 2 (stepped from step 3) each give
    /// the statistics of their own steps in the window (the leading contact at x = s − 1: the
    /// window 1–3 m holds steps 2, 3, 4), and the first keeps its statistics after its section
    /// was left (its stream dropped). dt = 0.05 s: the values pass the 20 Hz band unfiltered.
    #[test]
    fn a_line_point_is_evaluated_while_its_section_is_stepped() {
        let dt = 0.05;
        let point = |section, x| WirePoint {
            wire: crate::catenary::WireName::ContactWire,
            place: crate::catenary::PointPlace::MidSpan,
            x,
            section: Some(section),
        };
        let mut o = Observer::new(
            1,
            dt,
            Some(ObservedCatenary {
                start: 0.0,
                evaluation: (1.0, 3.0),
                steady_arm_x: vec![],
                acceleration_points: vec![point(0, 1.0), point(1, 2.0)],
            }),
        );
        let stepped = [
            [false, false],
            [true, false],
            [true, false],
            [true, true],
            [false, true],
            [false, true],
        ];
        // The frames' accelerations: section 1's point 10·s, section 2's 100·s while stepped
        // (a left section's coordinates keep their last values: they must not count).
        for (s, on) in stepped.iter().enumerate() {
            let mut f = frame(s as u64, dt, s as f64 - 1.0, 120.0, 0.0);
            f.sections_stepped = on.to_vec();
            f.wire_acceleration = vec![10.0 * s as f64, 100.0 * s as f64];
            o.observe(&f);
            if s == 4 {
                assert!(matches!(o.wire_acceleration[0], PointStream::Left(_)));
            }
        }
        let a = o.accelerations().unwrap();
        assert_eq!(a.points.len(), 2);
        assert_eq!(
            (a.points[0].section, a.points[1].section),
            (Some(1), Some(2))
        );
        // Section 1: steps 2 and 3 in the window (step 4 no longer stepped): 20, 30.
        let first = a.points[0].bands[0];
        assert!((first.peak_m_s2 - 30.0).abs() < 1e-12, "{first:?}");
        let rms = ((400.0f64 + 900.0) / 2.0).sqrt();
        assert!((first.rms_m_s2 - rms).abs() < 1e-12, "{first:?}");
        // Section 2: steps 3 and 4 in the window: 300, 400.
        let second = a.points[1].bands[0];
        assert!((second.peak_m_s2 - 400.0).abs() < 1e-12, "{second:?}");
        let rms = ((90_000.0f64 + 160_000.0) / 2.0).sqrt();
        assert!((second.rms_m_s2 - rms).abs() < 1e-12, "{second:?}");
    }

    #[test]
    fn statistics_are_reported_along_the_track_for_any_window_asked_for() {
        let mut o = observed(10.0)
            .with_window(11.5, 12.5)
            .with_window(20.0, 30.0);
        o.observe(&frame(0, 0.01, 0.0, 120.0, 0.0));
        for s in 1..=400 {
            let x = s as f64 * 0.01;
            o.observe(&frame(s, 0.01, x, if s == 200 { -1.0 } else { 100.0 }, 0.0));
        }
        let eval = o.evaluation_statistics(0).unwrap();
        assert_eq!((eval.evaluation.from_m, eval.evaluation.to_m), (11.0, 13.0));
        // The evaluation window asked for along the track gives the same statistics.
        let same = o.contact_force_statistics(0, 11.0, 13.0).unwrap();
        assert_eq!(eval, same);
        // The loss at catenary x = 2 m is at 12 m along the track, in both windows.
        assert_eq!(eval.loss_events.len(), 1);
        assert!((eval.loss_events[0].from_m - 12.0).abs() < 1e-12);
        let inner = o.contact_force_statistics(0, 11.5, 12.5).unwrap();
        assert_eq!(
            (inner.evaluation.from_m, inner.evaluation.to_m),
            (11.5, 12.5)
        );
        assert_eq!(inner.loss_events, eval.loss_events);
        assert!(inner.contact_loss_percent > eval.contact_loss_percent);
        // No step in 20–30 m; 14–15 m was not asked for.
        assert!(o.contact_force_statistics(0, 20.0, 30.0).is_none());
        assert!(o.contact_force_statistics(0, 14.0, 15.0).is_none());
    }

    /// What the observer keeps for the statistics does not grow with the run. A
    /// catenary run of one simulated hour holds no more contact-force samples at its peak than
    /// one of a minute (both are bounded by the stream's capacity, 2.5 s of samples), and its
    /// statistics still cover the whole window. dt = 1 ms keeps the 3.6 million frames quick.
    #[test]
    fn an_hour_long_run_holds_no_more_samples_than_a_minute_long_one() {
        let dt = 1e-3;
        let run = |seconds: f64| {
            // A slow pantograph, 0.1 m/s, the window 10–300 m: in it for most of the hour.
            let mut o = Observer::new(
                1,
                dt,
                Some(ObservedCatenary {
                    start: 0.0,
                    evaluation: (10.0, 300.0),
                    steady_arm_x: vec![],
                    acceleration_points: vec![],
                }),
            );
            let mut f = frame(0, dt, 0.0, 120.0, 0.0);
            o.observe(&f);
            let steps = (seconds / dt).round() as u64;
            for step in 1..=steps {
                let t = step as f64 * dt;
                f.step = step;
                f.time = t;
                f.contact[0].position = 0.1 * t;
                f.contact[0].contact_force = 120.0 + 30.0 * (2.0 * std::f64::consts::PI * t).sin();
                o.observe(&f);
            }
            o
        };
        let minute = run(60.0);
        let hour = run(3600.0);
        let capacity = ContactForceStream::new(dt, FILTER_HZ).capacity();
        assert_eq!(capacity, 2500);
        assert!(minute.peak_held_samples() <= capacity);
        assert!(
            hour.peak_held_samples() <= minute.peak_held_samples(),
            "{} against {}",
            hour.peak_held_samples(),
            minute.peak_held_samples()
        );
        assert!(hour.held_samples() <= capacity);
        // The hour's statistics cover its 2900 s in the window (t = 100 to 3000 s).
        let s = hour.evaluation_statistics(0).unwrap();
        assert!(
            (s.mean_n - 120.0).abs() < 0.1 && (s.std_n - 30.0 / 2f64.sqrt()).abs() < 0.1,
            "{s:?}"
        );
    }

    #[test]
    fn unconverged_dropper_iterations_are_counted() {
        let mut o = observed(0.0);
        o.observe_dropper_iteration(3, true);
        o.observe_dropper_iteration(50, false);
        o.observe_dropper_iteration(50, false);
        assert_eq!(o.unconverged_dropper_steps(), 2);
        assert_eq!(o.max_dropper_iterations(), 50);
    }

    #[test]
    fn without_the_catenary_there_are_no_statistics() {
        let mut o = Observer::new(1, 0.01, None);
        o.observe(&frame(1, 0.01, 1.0, 100.0, 1.0));
        assert!(o.evaluation_statistics(0).is_none());
        assert!(o.steady_arms().is_empty());
        assert_eq!(o.base_peaks()[0].max_abs_displacement_mm, 1000.0);
    }
}
