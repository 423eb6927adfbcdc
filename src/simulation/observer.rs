//! The one results path: everything a run reports is accumulated here from its frames — the
//! peaks of the base motion (over the run and over an initial window), the contact force and
//! position of every pantograph at every step (for the statistics over any window), the largest
//! steady-arm uplift, and the steps whose dropper iteration did not converge. [`Simulation`]
//! feeds it; `ctsim run`, `ctsim study` and `ctsim validate` read their numbers from it.
//!
//! [`Simulation`]: super::Simulation

use super::frame::Frame;
use crate::report::statistics::{
    contact_force_statistics, ContactForceStatistics, SteadyArmUplift, UpliftTracker, FILTER_HZ,
};
use crate::report::BaseSummary;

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
}

/// Accumulates a run's results from its frames.
#[derive(Debug, Clone)]
pub struct Observer {
    dt: f64,
    catenary: Option<ObservedCatenary>,
    base_peaks: Vec<BaseSummary>,
    /// Length of the initial window [s] and the base-motion peaks within it.
    initial_window: f64,
    initial_peaks: Vec<BaseSummary>,
    /// Contact point (catenary coordinates) and contact force of each pantograph at every step.
    positions: Vec<Vec<f64>>,
    forces: Vec<Vec<f64>>,
    uplift: UpliftTracker,
    unconverged_steps: u64,
    max_dropper_iterations: usize,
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
        Self {
            dt,
            catenary,
            base_peaks: vec![BaseSummary::default(); pantographs],
            initial_window: f64::NEG_INFINITY,
            initial_peaks: vec![BaseSummary::default(); pantographs],
            positions: vec![Vec::new(); series],
            forces: vec![Vec::new(); series],
            uplift: UpliftTracker::new(arms),
            unconverged_steps: 0,
            max_dropper_iterations: 0,
        }
    }

    /// Also keep the base-motion peaks of the frames with `t ≤ seconds` (the initial
    /// transient, `ctsim study`).
    pub fn with_initial_window(mut self, seconds: f64) -> Self {
        self.initial_window = seconds;
        self
    }

    /// Takes one frame: the initial one (step 0) counts for the peaks only, every later one
    /// also for the contact-force series and the uplift.
    pub fn observe(&mut self, frame: &Frame) {
        if frame.time <= self.initial_window + 1e-12 {
            update_peaks(&mut self.initial_peaks, frame);
        }
        if frame.step == 0 {
            return;
        }
        update_peaks(&mut self.base_peaks, frame);
        for (p, c) in frame.contact.iter().enumerate().take(self.positions.len()) {
            self.positions[p].push(c.position);
            self.forces[p].push(c.contact_force);
        }
        self.uplift.update(&frame.uplift);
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
    /// point is within `from..=to` along the track [m], with positions along the track. `None`
    /// without subsystem (A) or when no step falls in the window.
    pub fn contact_force_statistics(
        &self,
        p: usize,
        from: f64,
        to: f64,
    ) -> Option<ContactForceStatistics> {
        let c = self.catenary.as_ref()?;
        self.statistics_local(p, from - c.start, to - c.start)
    }

    /// The statistics of pantograph `p` over the evaluation window.
    pub fn evaluation_statistics(&self, p: usize) -> Option<ContactForceStatistics> {
        let c = self.catenary.as_ref()?;
        self.statistics_local(p, c.evaluation.0, c.evaluation.1)
    }

    /// Statistics over a window in catenary coordinates, reported along the track.
    fn statistics_local(&self, p: usize, from: f64, to: f64) -> Option<ContactForceStatistics> {
        let c = self.catenary.as_ref()?;
        let mut s = contact_force_statistics(
            self.positions.get(p)?,
            self.forces.get(p)?,
            self.dt,
            from,
            to,
            FILTER_HZ,
        )?;
        s.evaluation.from_m += c.start;
        s.evaluation.to_m += c.start;
        for e in &mut s.loss_events {
            e.from_m += c.start;
            e.to_m += c.start;
        }
        Some(s)
    }

    /// The largest uplift at each observed steady arm (empty without subsystem (A)).
    pub fn steady_arms(&self) -> Vec<SteadyArmUplift> {
        self.uplift.results()
    }
}
