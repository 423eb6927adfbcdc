//! The text documents of a recording: the scenario as a fenced markdown block and the results as
//! markdown tables.

use crate::report::Summary;

/// Wraps `text` in a fenced markdown code block with the info string `lang`. The fence is one
/// backtick longer than the longest run of backticks in `text` (at least three), so the text
/// cannot close it early.
pub fn fenced(text: &str, lang: &str) -> String {
    let mut longest = 0;
    let mut run = 0;
    for c in text.chars() {
        if c == '`' {
            run += 1;
            longest = longest.max(run);
        } else {
            run = 0;
        }
    }
    let fence = "`".repeat((longest + 1).max(3));
    let newline = if text.ends_with('\n') { "" } else { "\n" };
    format!("{fence}{lang}\n{text}{newline}{fence}\n")
}

/// The scenario document: a title, the exaggeration factors of the 3D view (the track and
/// train's; the catenary's when it is drawn) and the TOML text in a fenced block.
pub fn scenario_markdown(
    name: &str,
    toml_text: &str,
    exaggeration: f64,
    catenary_exaggeration: Option<f64>,
) -> String {
    let catenary = catenary_exaggeration.map_or_else(String::new, |f| {
        format!(
            " The catenary's and the pantographs' motions are exaggerated ×{}.",
            format_number(f)
        )
    });
    format!(
        "# Scenario `{name}`\n\nDynamic displacements of the track and the train in the 3D view \
         are exaggerated ×{}.{catenary}\n\n{}",
        format_number(exaggeration),
        fenced(toml_text, "toml")
    )
}

/// The results of a run as markdown: a table of the run and one of the pantograph-base peaks;
/// with subsystem (A) also the contact-force statistics, the contact-loss events and the
/// largest uplift at each steady arm. No wall-clock value (wall time, real-time factor): two
/// runs of the same scenario record the same document.
pub fn summary_markdown(summary: &Summary) -> String {
    let mut md = format!("# Results of `{}`\n\n", summary.scenario);
    md.push_str("| quantity | value |\n|---|---|\n");
    let rows = [
        ("stop reason", summary.stop_reason.text().to_owned()),
        (
            "simulated time",
            format!("{} s", format_number(summary.simulated_time_s)),
        ),
        ("steps", summary.steps.to_string()),
        ("time step", format!("{} s", format_number(summary.dt_s))),
    ];
    for (quantity, value) in rows {
        md.push_str(&format!("| {quantity} | {value} |\n"));
    }
    if let Some(d) = &summary.dropper_iteration {
        md.push_str(&format!(
            "| dropper iteration | at most {} of {} per step; {} step(s) did not converge |\n",
            d.max_iterations, d.limit, d.unconverged_steps
        ));
    }
    if let Some(w) = &summary.wheel_rail {
        md.push_str(&format!(
            "| wheel–rail (Hertz) | {} loss-of-contact event(s), {} wheelset(s) out of contact \
             at the end; Newton at most {} of {} iterations per step |\n",
            w.losses, w.out_of_contact_at_end, w.max_newton_iterations, w.newton_limit
        ));
    }
    if !summary.pantographs.is_empty() {
        md.push_str(
            "\n## Pantograph base\n\n\
             | pantograph | unit | max abs W [mm] | max abs W' [m/s] | max abs W'' [m/s²] |\n\
             |---|---|---|---|---|\n",
        );
        for p in &summary.pantographs {
            md.push_str(&format!(
                "| {} | {} | {} | {} | {} |\n",
                p.id,
                p.unit,
                format_number(p.base.max_abs_displacement_mm),
                format_number(p.base.max_abs_velocity_m_s),
                format_number(p.base.max_abs_acceleration_m_s2),
            ));
        }
    }
    contact_force_markdown(summary, &mut md);
    if !summary.steady_arms.is_empty() {
        md.push_str(
            "\n## Uplift at the steady arms\n\n| steady arm at [m] | max uplift [mm] |\n|---|---|\n",
        );
        for a in &summary.steady_arms {
            md.push_str(&format!(
                "| {} | {} |\n",
                format_number(a.x_m),
                format_number(a.max_uplift_mm)
            ));
        }
    }
    if let Some(a) = &summary.accelerations {
        md.push_str(&format!(
            "\n## Accelerations\n\nOver {} m to {} m (the contact point of the leading \
             pantograph; of each pantograph for its head and frame), low-pass filtered per band; \
             peak / RMS [m/s²].\n\n| where |",
            format_number(a.from_m),
            format_number(a.to_m)
        ));
        for b in &a.bands_hz {
            md.push_str(&format!(" ≤ {} Hz |", format_number(*b)));
        }
        md.push_str("\n|---|");
        md.push_str(&"---|".repeat(a.bands_hz.len()));
        md.push('\n');
        let mut row = |name: String, bands: &[crate::report::BandStatistics]| {
            md.push_str(&format!("| {name} |"));
            for b in bands {
                md.push_str(&format!(
                    " {} / {} |",
                    format_number(b.peak_m_s2),
                    format_number(b.rms_m_s2)
                ));
            }
            md.push('\n');
        };
        for p in &a.points {
            row(
                format!(
                    "{}{}, {} {} m",
                    p.section
                        .map_or_else(String::new, |s| format!("section {s}, ")),
                    p.wire.replace('_', " "),
                    p.place.replace('_', " "),
                    format_number(p.x_m)
                ),
                &p.bands,
            );
        }
        for p in &a.pantographs {
            row(format!("pantograph {} head", p.id), &p.head);
            row(format!("pantograph {} frame", p.id), &p.frame);
        }
    }
    md
}

fn contact_force_markdown(summary: &Summary, md: &mut String) {
    let with_stats: Vec<_> = summary
        .pantographs
        .iter()
        .filter_map(|p| p.contact_force.as_ref().map(|c| (p.id, c)))
        .collect();
    if with_stats.is_empty() {
        return;
    }
    let e = &with_stats[0].1.evaluation;
    md.push_str(&format!(
        "\n## Contact force\n\nOver {} m to {} m, low-pass filtered at {} Hz (contact loss: \
         unfiltered force ≤ 0).\n\n\
         | pantograph | mean [N] | std [N] | stat max [N] | stat min [N] | max [N] | min [N] | \
         contact loss [%] | loss events |\n|---|---|---|---|---|---|---|---|---|\n",
        format_number(e.from_m),
        format_number(e.to_m),
        format_number(e.filter_hz)
    ));
    for (id, c) in &with_stats {
        md.push_str(&format!(
            "| {id} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            format_number(c.mean_n),
            format_number(c.std_n),
            format_number(c.stat_max_n),
            format_number(c.stat_min_n),
            format_number(c.max_n),
            format_number(c.min_n),
            format_number(c.contact_loss_percent),
            c.loss_events.len()
        ));
    }
    let events: Vec<_> = with_stats
        .iter()
        .flat_map(|(id, c)| c.loss_events.iter().map(move |ev| (*id, ev)))
        .collect();
    md.push_str("\n### Contact-loss events\n\n");
    if events.is_empty() {
        md.push_str("None in the evaluation window.\n");
    } else {
        md.push_str("| pantograph | from [m] | to [m] |\n|---|---|---|\n");
        for (id, ev) in events {
            md.push_str(&format!(
                "| {id} | {} | {} |\n",
                format_number(ev.from_m),
                format_number(ev.to_m)
            ));
        }
    }
}

/// Four significant digits, switching to scientific notation outside 1e-3..1e6.
pub fn format_number(x: f64) -> String {
    if !x.is_finite() {
        return x.to_string();
    }
    if x == 0.0 {
        return "0".to_owned();
    }
    let magnitude = x.abs();
    if !(1e-3..1e6).contains(&magnitude) {
        return format!("{x:.3e}");
    }
    let digits_before_point = magnitude.log10().floor() as i32 + 1;
    let decimals = (4 - digits_before_point).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::{BaseSummary, PantographSummary};

    fn summary() -> Summary {
        Summary {
            scenario: "seed".into(),
            stop_reason: crate::report::StopReason::Completed,
            simulated_time_s: 3.0,
            steps: 30_000,
            dt_s: 1e-4,
            wall_time_s: 12.5,
            real_time_factor: 0.24,
            pantographs: vec![
                PantographSummary {
                    id: 1,
                    unit: 1,
                    base: BaseSummary {
                        max_abs_displacement_mm: 1.23456,
                        max_abs_velocity_m_s: 0.0123,
                        max_abs_acceleration_m_s2: 2.5,
                    },
                    contact_force: None,
                },
                PantographSummary {
                    id: 2,
                    unit: 1,
                    base: BaseSummary::default(),
                    contact_force: None,
                },
            ],
            steady_arms: vec![],
            dropper_iteration: None,
            accelerations: None,
            wheel_rail: None,
            viewer_stream: None,
        }
    }

    #[test]
    fn summary_table_has_one_row_per_pantograph() {
        let md = summary_markdown(&summary());
        assert!(md.contains("| steps | 30000 |"), "{md}");
        assert!(md.contains("| time step | 1.000e-4 s |"), "{md}");
        assert!(!md.contains("wall") && !md.contains("real time"), "{md}");
        assert!(md.contains("| 1 | 1 | 1.235 | 0.0123 | 2.5 |"), "{md}");
        assert!(md.contains("| 2 | 1 | 0 | 0 | 0 |"), "{md}");
        // Every table line has the same number of cells as its header.
        for line in md.lines().filter(|l| l.starts_with('|')) {
            let cells = line.matches('|').count();
            assert!(cells == 3 || cells == 6, "{line}");
        }
    }

    #[test]
    fn summary_has_the_contact_force_statistics_and_the_uplifts() {
        use crate::report::statistics::{Evaluation, LossEvent};
        use crate::report::{ContactForceStatistics, SteadyArmUplift};
        let mut s = summary();
        s.pantographs[0].contact_force = Some(ContactForceStatistics {
            mean_n: 120.0,
            std_n: 30.0,
            stat_max_n: 210.0,
            stat_min_n: 30.0,
            max_n: 250.5,
            min_n: -5.0,
            contact_loss_percent: 0.25,
            loss_events: vec![LossEvent {
                from_m: 151.25,
                to_m: 151.75,
            }],
            evaluation: Evaluation {
                from_m: 60.0,
                to_m: 240.0,
                filter_hz: 20.0,
            },
        });
        s.steady_arms = vec![SteadyArmUplift {
            x_m: 180.0,
            max_uplift_mm: 61.5,
        }];
        let md = summary_markdown(&s);
        assert!(
            md.contains("Over 60 m to 240 m, low-pass filtered at 20 Hz"),
            "{md}"
        );
        assert!(
            md.contains("| 1 | 120 | 30 | 210 | 30 | 250.5 | -5 | 0.25 | 1 |"),
            "{md}"
        );
        assert!(md.contains("| 1 | 151.2 | 151.8 |"), "{md}");
        assert!(md.contains("| 180 | 61.5 |"), "{md}");
        for line in md.lines().filter(|l| l.starts_with("| pantograph |")) {
            assert!(line.matches('|').count() >= 4, "{line}");
        }
    }

    #[test]
    fn fence_is_longer_than_backticks_in_text() {
        assert_eq!(fenced("a = 1", "toml"), "```toml\na = 1\n```\n");
        let tricky = "s = \"````\"\n";
        assert!(fenced(tricky, "toml").starts_with("`````toml\n"));
    }

    #[test]
    fn numbers_have_four_significant_digits() {
        assert_eq!(format_number(300.0), "300");
        assert_eq!(format_number(83.33333), "83.33");
        assert_eq!(format_number(0.012346), "0.01235");
        assert_eq!(format_number(1.1e8), "1.100e8");
        assert_eq!(format_number(-2.5), "-2.5");
    }
}
