//! The results of a run in the shape of the summary JSON (docs/summary-json.md): the keys
//! other tools read. Units are in the key names.

use serde::Serialize;

use super::statistics::{BandStatistics, ContactForceStatistics, SteadyArmUplift};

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

/// The band-limited accelerations at one fixed point of a wire over the evaluation window.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PointAcceleration {
    /// `contact_wire` or `messenger`.
    pub wire: &'static str,
    /// `steady_arm` or `mid_span`.
    pub place: &'static str,
    /// Position along the track [m].
    pub x_m: f64,
    /// On a line of tension sections, the section (1-based) whose wire it is; its statistics
    /// are over the steps its section moved (docs/model.md §3.10). Absent for one section.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub section: Option<usize>,
    /// Peak and RMS in each band of [`AccelerationSummary::bands_hz`].
    pub bands: Vec<BandStatistics>,
}

/// The band-limited accelerations of one pantograph's head and frame over the evaluation
/// window.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PantographAcceleration {
    /// Pantograph id (1-based).
    pub id: usize,
    /// The head (collector) mass, in each band.
    pub head: Vec<BandStatistics>,
    /// The frame mass, in each band.
    pub frame: Vec<BandStatistics>,
}

/// The accelerations of subsystem (A) (docs/accelerations.md): vertical, upward
/// positive, each low-pass filtered in each band, peak and RMS while the leading pantograph's
/// contact point is in the evaluation window (the pantograph's own for its head and frame).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AccelerationSummary {
    /// The bands (their upper limits, the low-pass cut-offs) [Hz].
    pub bands_hz: Vec<f64>,
    /// The evaluation window along the track [m].
    pub from_m: f64,
    /// Its end [m].
    pub to_m: f64,
    /// The contact wire at every steady arm and mid-span of the window (along the track), then
    /// the messenger at the same mid-spans.
    pub points: Vec<PointAcceleration>,
    /// Each pantograph's head and frame.
    pub pantographs: Vec<PantographAcceleration>,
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

/// The Hertz wheel–rail contact over the run (`[train] wheel_rail = "hertz"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct WheelRailSummary {
    /// Loss-of-contact events: transitions of any wheelset from contact to no contact.
    pub losses: u64,
    /// Wheelsets out of contact at the end of the run.
    pub out_of_contact_at_end: usize,
    /// Most Newton iterations of one step.
    pub max_newton_iterations: usize,
    /// The limit of Newton iterations per step (reaching it stops the run).
    pub newton_limit: usize,
}

/// How the stream to a live viewer (`ctsim run --connect`, `--spawn`) ended
/// (docs/recording.md, "A live viewer").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StreamEnd {
    /// The viewer took everything the run recorded (after any stalls it recovered from).
    Complete,
    /// The viewer's connection closed during the run.
    ViewerWentAway,
    /// The viewer stopped taking data and the run was stopped (`--on-viewer-stall stop`).
    StoppedOnStall,
}

/// A stretch of the run during which the stream to a live viewer stood still for longer than
/// `--viewer-timeout-s` (the viewer took no data: a frozen window, a suspended process).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StreamStall {
    /// Simulated time of the last frame the stream carried when it stood still [s].
    pub time_s: f64,
    /// Step of that frame.
    pub step: u64,
    /// Where the simulation was when the stall was noticed [s] (it runs ahead of the stream by
    /// up to the recorder channel's capacity, then waits).
    pub simulation_time_s: f64,
    /// Wall time from the stream's last move to the next (or to the end of the wait) [s].
    pub stalled_s: f64,
    /// Whether the stream moved again.
    pub resumed: bool,
}

/// The stream to a live viewer, as the run saw it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ViewerStream {
    /// Whether the viewer got everything the run recorded.
    pub complete: bool,
    /// How the stream ended.
    pub end: StreamEnd,
    /// Simulated time of the last frame the stream carried [s].
    pub last_time_s: f64,
    /// The stalls, in order.
    pub stalls: Vec<StreamStall>,
}

impl ViewerStream {
    /// The results table's line.
    pub fn line(&self) -> String {
        let state = match self.end {
            StreamEnd::Complete => "complete".to_owned(),
            StreamEnd::ViewerWentAway => format!(
                "INCOMPLETE: the viewer went away at t = {:.6} s",
                self.last_time_s
            ),
            StreamEnd::StoppedOnStall => format!(
                "INCOMPLETE: the viewer stopped taking data at t = {:.6} s and was not waited for",
                self.last_time_s
            ),
        };
        if self.stalls.is_empty() {
            return state;
        }
        let waited: f64 = self.stalls.iter().map(|s| s.stalled_s).sum();
        format!(
            "{state} ({} stall(s) of the viewer, {waited:.1} s in all)",
            self.stalls.len()
        )
    }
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
    /// The accelerations of subsystem (A), when it runs and the evaluation window was reached.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub accelerations: Option<AccelerationSummary>,
    /// The Hertz wheel–rail contact, when the scenario chooses it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wheel_rail: Option<WheelRailSummary>,
    /// The stream to a live viewer, when the run streamed to one (set when the recorder has
    /// ended, so the recording's own summary does not have it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub viewer_stream: Option<ViewerStream>,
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
        self.write_contact_force(&mut o);
        self.write_accelerations(&mut o);
        if let Some(w) = &self.wheel_rail {
            let _ = writeln!(o);
            let _ = writeln!(
                o,
                "wheel–rail      Hertz contact: {} loss-of-contact event(s), {} wheelset(s) out \
                 of contact at the end; Newton at most {} of {} iterations per step",
                w.losses, w.out_of_contact_at_end, w.max_newton_iterations, w.newton_limit
            );
        }
        if let Some(d) = &self.dropper_iteration {
            let _ = writeln!(o);
            let _ = writeln!(
                o,
                "dropper iteration  at most {} of {} per step; {} step(s) did not converge",
                d.max_iterations, d.limit, d.unconverged_steps
            );
        }
        if let Some(v) = &self.viewer_stream {
            let _ = writeln!(o);
            let _ = writeln!(o, "viewer stream   {}", v.line());
        }
        o
    }
}

impl Summary {
    /// The part of [`Self::table`] for the accelerations: per point and per pantograph mass
    /// the peak and the RMS in each band.
    fn write_accelerations(&self, o: &mut String) {
        use std::fmt::Write as _;
        let Some(a) = &self.accelerations else {
            return;
        };
        let _ = writeln!(o);
        let _ = writeln!(
            o,
            "accelerations over {}–{} m along the track (peak / RMS in m/s², low-pass per band)",
            a.from_m, a.to_m
        );
        let mut head = format!("{:<32}", "point");
        for b in &a.bands_hz {
            let _ = write!(head, "  {:>17}", format!("≤ {b} Hz"));
        }
        let _ = writeln!(o, "{}", head.trim_end());
        let line = |o: &mut String, name: String, bands: &[BandStatistics]| {
            let mut l = format!("{name:<32}");
            for b in bands {
                let _ = write!(
                    l,
                    "  {:>17}",
                    format!("{:.3} / {:.3}", b.peak_m_s2, b.rms_m_s2)
                );
            }
            let _ = writeln!(o, "{}", l.trim_end());
        };
        for p in &a.points {
            let wire = p.wire.replace('_', " ");
            let place = p.place.replace('_', " ");
            let section = p
                .section
                .map_or_else(String::new, |s| format!("section {s}, "));
            line(o, format!("{section}{wire}, {place} {} m", p.x_m), &p.bands);
        }
        for p in &a.pantographs {
            line(o, format!("pantograph {} head", p.id), &p.head);
            line(o, format!("pantograph {} frame", p.id), &p.frame);
        }
    }
}

/// Loss events the results table lists per pantograph; the rest are counted (the summary JSON
/// has them all).
pub const TABLE_LOSS_EVENTS: usize = 8;

/// Loss events per line of the results table.
const EVENTS_PER_LINE: usize = 4;

impl Summary {
    /// The part of [`Self::table`] for subsystem (A): per pantograph the contact-force
    /// statistics over the evaluation window, then its loss events (the first
    /// [`TABLE_LOSS_EVENTS`] and the count), then the largest steady-arm uplift and where.
    fn write_contact_force(&self, o: &mut String) {
        use std::fmt::Write as _;
        let with: Vec<(usize, &ContactForceStatistics)> = self
            .pantographs
            .iter()
            .filter_map(|p| p.contact_force.as_ref().map(|c| (p.id, c)))
            .collect();
        let Some((_, first)) = with.first() else {
            return;
        };
        let e = first.evaluation;
        let _ = writeln!(o);
        let _ = writeln!(
            o,
            "contact force over {}–{} m along the track ({} Hz low-pass; loss: unfiltered F ≤ 0)",
            e.from_m, e.to_m, e.filter_hz
        );
        let _ = writeln!(
            o,
            "pantograph     Fm N     σ N  Fm+3σ N  Fm−3σ N    max N    min N  loss %"
        );
        for (id, c) in &with {
            let _ = writeln!(
                o,
                "{id:>10}  {:>7.2}  {:>6.2}  {:>7.2}  {:>7.2}  {:>7.2}  {:>7.2}  {:>6.2}",
                c.mean_n,
                c.std_n,
                c.stat_max_n,
                c.stat_min_n,
                c.max_n,
                c.min_n,
                c.contact_loss_percent
            );
        }
        let _ = writeln!(o, "loss events (from–to along the track, m)");
        for (id, c) in &with {
            let n = c.loss_events.len();
            let shown: Vec<String> = c
                .loss_events
                .iter()
                .take(TABLE_LOSS_EVENTS)
                .map(|e| format!("{:.2}–{:.2}", e.from_m, e.to_m))
                .collect();
            let head = format!("  pantograph {id}: ");
            if shown.is_empty() {
                let _ = writeln!(o, "{head}none");
                continue;
            }
            let _ = writeln!(o, "{head}{n} event{}", if n == 1 { "" } else { "s" });
            for line in shown.chunks(EVENTS_PER_LINE) {
                let _ = writeln!(o, "    {}", line.join(", "));
            }
            if n > shown.len() {
                let _ = writeln!(
                    o,
                    "    … and {} more (the summary JSON lists them all)",
                    n - shown.len()
                );
            }
        }
        let max = self
            .steady_arms
            .iter()
            .max_by(|a, b| a.max_uplift_mm.total_cmp(&b.max_uplift_mm));
        match max {
            Some(a) => {
                let _ = writeln!(
                    o,
                    "steady-arm uplift  max {:.2} mm at {} m (of {} steady arm{} in the window)",
                    a.max_uplift_mm,
                    a.x_m,
                    self.steady_arms.len(),
                    if self.steady_arms.len() == 1 { "" } else { "s" }
                );
            }
            None => {
                let _ = writeln!(o, "steady-arm uplift  no steady arm in the window");
            }
        }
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
            accelerations: None,
            wheel_rail: None,
            viewer_stream: None,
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
    fn table_shows_the_contact_force_the_first_loss_events_and_the_uplift() {
        use crate::report::statistics::{Evaluation, LossEvent};
        let mut s = summary();
        s.pantographs[0].contact_force = Some(ContactForceStatistics {
            mean_n: 119.164,
            std_n: 34.919,
            stat_max_n: 223.92,
            stat_min_n: 14.406,
            max_n: 196.98,
            min_n: -23.5,
            contact_loss_percent: 1.8249,
            loss_events: (0..11)
                .map(|i| LossEvent {
                    from_m: 100.0 + 10.0 * i as f64,
                    to_m: 100.5 + 10.0 * i as f64,
                })
                .collect(),
            evaluation: Evaluation {
                from_m: 30.0,
                to_m: 270.0,
                filter_hz: 20.0,
            },
        });
        s.steady_arms = vec![
            SteadyArmUplift {
                x_m: 120.0,
                max_uplift_mm: 50.0,
            },
            SteadyArmUplift {
                x_m: 180.0,
                max_uplift_mm: 61.234,
            },
        ];
        let t = s.table();
        for needle in [
            "contact force over 30–270 m along the track (20 Hz low-pass",
            "         1   119.16   34.92   223.92    14.41   196.98   -23.50    1.82",
            "  pantograph 1: 11 events",
            "    100.00–100.50, 110.00–110.50, 120.00–120.50, 130.00–130.50",
            "    140.00–140.50, 150.00–150.50, 160.00–160.50, 170.00–170.50\n",
            "    … and 3 more (the summary JSON lists them all)",
            "steady-arm uplift  max 61.23 mm at 180 m (of 2 steady arms in the window)",
        ] {
            assert!(t.contains(needle), "missing {needle:?} in\n{t}");
        }
        assert!(!t.contains("180.00–180.50"), "{t}");
        // Without subsystem (A) there is no such part.
        assert!(!summary().table().contains("contact force"));
    }

    #[test]
    fn hertz_contact_is_in_the_table_and_the_json_only_when_chosen() {
        let mut s = summary();
        assert!(!s.table().contains("wheel–rail"));
        assert!(serde_json::to_value(&s)
            .unwrap()
            .get("wheel_rail")
            .is_none());
        s.wheel_rail = Some(WheelRailSummary {
            losses: 6,
            out_of_contact_at_end: 1,
            max_newton_iterations: 4,
            newton_limit: 50,
        });
        let t = s.table();
        assert!(
            t.contains("Hertz contact: 6 loss-of-contact event(s), 1 wheelset(s)")
                && t.contains("at most 4 of 50"),
            "{t}"
        );
        let v = serde_json::to_value(&s).unwrap();
        assert_eq!(v["wheel_rail"]["losses"], 6);
        assert_eq!(v["wheel_rail"]["newton_limit"], 50);
    }

    #[test]
    fn table_shows_the_accelerations_per_band() {
        let band = |band_hz, peak_m_s2, rms_m_s2| BandStatistics {
            band_hz,
            peak_m_s2,
            rms_m_s2,
        };
        let mut s = summary();
        s.accelerations = Some(AccelerationSummary {
            bands_hz: vec![20.0, 200.0],
            from_m: 30.0,
            to_m: 270.0,
            points: vec![PointAcceleration {
                wire: "contact_wire",
                place: "steady_arm",
                x_m: 180.0,
                section: None,
                bands: vec![band(20.0, 1.5, 0.25), band(200.0, 12.0, 2.125)],
            }],
            pantographs: vec![PantographAcceleration {
                id: 1,
                head: vec![band(20.0, 3.0, 1.0), band(200.0, 30.0, 4.0)],
                frame: vec![band(20.0, 0.5, 0.1), band(200.0, 0.75, 0.125)],
            }],
        });
        let t = s.table();
        for needle in [
            "accelerations over 30–270 m along the track",
            "≤ 20 Hz",
            "≤ 200 Hz",
            "contact wire, steady arm 180 m",
            "1.500 / 0.250",
            "12.000 / 2.125",
            "pantograph 1 head",
            "30.000 / 4.000",
            "pantograph 1 frame",
        ] {
            assert!(t.contains(needle), "missing {needle:?} in\n{t}");
        }
        let v = serde_json::to_value(&s).unwrap();
        assert_eq!(
            v["accelerations"]["points"][0]["bands"][1]["rms_m_s2"],
            2.125
        );
        assert_eq!(
            v["accelerations"]["pantographs"][0]["head"][0]["peak_m_s2"],
            3.0
        );
        assert!(serde_json::to_value(summary())
            .unwrap()
            .get("accelerations")
            .is_none());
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
