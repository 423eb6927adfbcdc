//! The results of a run in the shape of the summary JSON (README, "Summary JSON"): the keys
//! other tools read. Units are in the key names.

use serde::Serialize;

use super::statistics::{ContactForceStatistics, SteadyArmUplift};

/// Peak values of one pantograph base's motion.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct BaseSummary {
    /// max |W| [mm].
    pub max_abs_displacement_mm: f64,
    /// max |W'| [m/s].
    pub max_abs_velocity_m_s: f64,
    /// max |W''| [m/s²].
    pub max_abs_acceleration_m_s2: f64,
}

/// Results for one pantograph.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PantographSummary {
    /// Pantograph id (1-based, in scenario order).
    pub id: usize,
    /// Unit carrying it (1-based, 1 = leading unit).
    pub unit: usize,
    /// Base motion peaks.
    pub base: BaseSummary,
    /// Contact-force statistics over the evaluation window, when subsystem (A) runs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact_force: Option<ContactForceStatistics>,
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The end condition of the scenario was reached.
    Completed,
    /// The user interrupted the run (Ctrl-C).
    Interrupted,
    /// The recorder stopped taking frames (its sink failed or went away), so the run was
    /// stopped: what it computed after that point would have been lost.
    RecorderGone,
    /// A subsystem failed to step: a non-finite state or a singular system.
    NumericalError,
}

impl StopReason {
    /// How the summary table and the recording name it.
    pub fn text(self) -> &'static str {
        match self {
            Self::Completed => "completed",
            Self::Interrupted => "interrupted (Ctrl-C)",
            Self::RecorderGone => "stopped: the recorder went away",
            Self::NumericalError => "stopped on a numerical error",
        }
    }
}

/// How the dropper iteration of subsystem (A) went over the run. A step whose iteration
/// reaches the limit keeps its last set of slack droppers and the run goes on (the set is
/// re-judged in the next step); such steps are counted here and warned about, because their
/// dropper forces may be inconsistent by one dropper's switch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct DropperIteration {
    /// Steps whose iteration stopped at the limit without converging.
    pub unconverged_steps: u64,
    /// Most iterations in one step.
    pub max_iterations: usize,
    /// The limit of iterations per step.
    pub limit: usize,
}

/// The summary of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Why the run ended.
    pub stop_reason: StopReason,
    /// Simulated time [s].
    pub simulated_time_s: f64,
    /// Number of time steps taken.
    pub steps: u64,
    /// Time step [s].
    pub dt_s: f64,
    /// Wall-clock time of the simulation [s].
    pub wall_time_s: f64,
    /// Simulated time divided by wall time.
    pub real_time_factor: f64,
    /// Per-pantograph results.
    pub pantographs: Vec<PantographSummary>,
    /// Largest uplift at each steady arm of the evaluation window, when subsystem (A) runs.
    pub steady_arms: Vec<SteadyArmUplift>,
    /// The dropper iteration of subsystem (A), when it runs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dropper_iteration: Option<DropperIteration>,
}

impl Summary {
    /// The results table printed at the end of a run.
    pub fn table(&self) -> String {
        use std::fmt::Write as _;
        let mut o = String::new();
        let stop = self.stop_reason.text();
        let _ = writeln!(o, "scenario        {} ({stop})", self.scenario);
        let _ = writeln!(
            o,
            "simulated       {:.4} s in {} steps of {} s",
            self.simulated_time_s, self.steps, self.dt_s
        );
        let _ = writeln!(
            o,
            "wall time       {:.2} s ({:.2}× real time)",
            self.wall_time_s, self.real_time_factor
        );
        if !self.pantographs.is_empty() {
            let _ = writeln!(o);
            let _ = writeln!(o, "pantograph  unit  max|W| mm  max|W'| m/s  max|W''| m/s²");
            for p in &self.pantographs {
                let _ = writeln!(
                    o,
                    "{:>10}  {:>4}  {:>9.3}  {:>11.4}  {:>14.3}",
                    p.id,
                    p.unit,
                    p.base.max_abs_displacement_mm,
                    p.base.max_abs_velocity_m_s,
                    p.base.max_abs_acceleration_m_s2
                );
            }
        }
        if let Some(d) = &self.dropper_iteration {
            let _ = writeln!(o);
            let _ = writeln!(
                o,
                "dropper iteration  at most {} of {} per step; {} step(s) did not converge",
                d.max_iterations, d.limit, d.unconverged_steps
            );
        }
        o
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary() -> Summary {
        Summary {
            scenario: "s".into(),
            stop_reason: StopReason::Completed,
            simulated_time_s: 1.5,
            steps: 15000,
            dt_s: 1e-4,
            wall_time_s: 0.5,
            real_time_factor: 3.0,
            pantographs: vec![PantographSummary {
                id: 1,
                unit: 1,
                base: BaseSummary {
                    max_abs_displacement_mm: 6.5,
                    max_abs_velocity_m_s: 0.02,
                    max_abs_acceleration_m_s2: 1.25,
                },
                contact_force: None,
            }],
            steady_arms: vec![],
            dropper_iteration: None,
        }
    }

    #[test]
    fn json_has_the_contract_keys() {
        let v = serde_json::to_value(summary()).unwrap();
        for key in [
            "scenario",
            "simulated_time_s",
            "steps",
            "dt_s",
            "wall_time_s",
            "real_time_factor",
        ] {
            assert!(v.get(key).is_some(), "{key}");
        }
        let base = &v["pantographs"][0]["base"];
        for key in [
            "max_abs_displacement_mm",
            "max_abs_velocity_m_s",
            "max_abs_acceleration_m_s2",
        ] {
            assert!(base.get(key).is_some(), "{key}");
        }
        assert_eq!(v["pantographs"][0]["id"], 1);
        assert_eq!(v["pantographs"][0]["unit"], 1);
    }

    #[test]
    fn table_shows_the_peaks() {
        let t = summary().table();
        assert!(
            t.contains("6.500") && t.contains("1.250") && t.contains("3.00× real time"),
            "{t}"
        );
    }
}
