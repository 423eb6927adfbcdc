//! What the commands do, and the text they print. `main` parses the command line and calls
//! these; the library functions they use ([`crate::scenario`]) print nothing.

use std::fmt::Write as _;
use std::process::ExitCode;

use crate::cli::{CheckArgs, RunArgs};
use crate::scenario::{self, Derived, Scenario, BUILTINS};
use crate::simulation::EndCondition;
use crate::train_track::params::Suspension;

/// `ctsim list`: prints the built-in scenarios.
pub fn list_command() -> anyhow::Result<ExitCode> {
    print!("{}", format_list()?);
    Ok(ExitCode::SUCCESS)
}

/// The text of `ctsim list`: one line per built-in, name and description.
pub fn format_list() -> anyhow::Result<String> {
    let width = BUILTINS.iter().map(|b| b.name.len()).max().unwrap_or(0);
    let mut out = String::new();
    for b in BUILTINS {
        let s = scenario::load_builtin(b)?;
        writeln!(out, "{:width$}  {}", b.name, s.description)?;
    }
    Ok(out)
}

/// `ctsim check SCENARIO`: validates the scenario and prints the derived quantities.
pub fn check_command(args: &CheckArgs) -> anyhow::Result<ExitCode> {
    let s = scenario::load(&args.scenario)?;
    let d = scenario::derive(&s.params);
    print!("{}", format_check(&s, &d));
    Ok(ExitCode::SUCCESS)
}

/// `ctsim run`: loads and validates the scenario and prints its warnings.
///
/// The simulation and the recording are not wired into the command line on this branch yet:
/// after validation this returns an error saying so. The body is replaced at integration.
pub fn run_command(args: &RunArgs) -> anyhow::Result<ExitCode> {
    let mut s = scenario::load(&args.scenario)?;
    if let Some(d) = args.duration_s {
        s = s.with_duration(d, "--duration-s")?;
    }
    print_warnings(&s);
    let _sink = args.sink.sink(&s.params.name);
    anyhow::bail!(
        "the run command is not wired yet (scenario `{}` is valid)",
        s.params.name
    )
}

/// Prints the scenario's warnings to standard error.
pub fn print_warnings(s: &Scenario) {
    for w in &s.warnings {
        eprintln!("warning: {}: {w}", s.source.label());
    }
}

/// The text of `ctsim check`.
pub fn format_check(s: &Scenario, d: &Derived) -> String {
    let p = &s.params;
    let tt = &p.train_track;
    let tr = &tt.train;
    let mut o = String::new();
    let _ = (|| -> std::fmt::Result {
        writeln!(o, "scenario     {} ({})", p.name, s.source.label())?;
        if !s.description.is_empty() {
            writeln!(o, "             {}", s.description)?;
        }
        writeln!(o, "status       valid")?;
        writeln!(o)?;
        writeln!(
            o,
            "track        {} m, {} foundation segment(s)",
            tt.track.length,
            tt.track.segments.len()
        )?;
        writeln!(
            o,
            "  elements   {} of {:.4} m (requested {} m)",
            d.elements, d.element_length, tt.track.element_length
        )?;
        writeln!(o, "  nodes      {}", d.beam_nodes)?;
        writeln!(
            o,
            "  beam DOFs  {} (2 per node, 4 clamped at the ends removed)",
            d.beam_dofs
        )?;
        let susp = match tr.suspension {
            Suspension::TwoStage => "two-stage suspension".to_string(),
            Suspension::PrimaryOnly { stiffness_factor } => {
                format!("primary suspension only (secondary spring ×{stiffness_factor}, no secondary damper)")
            }
        };
        writeln!(
            o,
            "train        {} unit(s), {:.2} m/s ({:.1} km/h), {susp}",
            tr.units,
            tr.speed,
            tr.speed * 3.6
        )?;
        writeln!(
            o,
            "  vehicle DOFs {} (10 per unit), {} independent (wheelsets follow the rail)",
            d.vehicle_dofs, d.independent_vehicle_dofs
        )?;
        writeln!(o, "  static wheel load {:.1} kN", d.static_wheel_load / 1e3)?;
        let f: Vec<String> = d
            .rigid_track_frequencies
            .iter()
            .map(|f| format!("{f:.2}"))
            .collect();
        writeln!(o, "  rigid-track frequencies {} Hz", f.join(", "))?;
        for (i, (m, x0)) in tr.pantographs.iter().zip(&d.pantograph_start).enumerate() {
            writeln!(
                o,
                "  pantograph {}: unit {}, {:+.2} m from the body centre, at x = {:.2} m at t = 0",
                i + 1,
                m.unit + 1,
                m.offset_from_body_centre,
                x0
            )?;
        }
        writeln!(
            o,
            "total DOFs   {} (beam + independent vehicle DOFs)",
            d.total_dofs
        )?;
        writeln!(o)?;
        let end = match p.end {
            EndCondition::Duration(_) => "fixed duration",
            EndCondition::PantographLeavesSection => {
                "until the leading pantograph leaves the section"
            }
        };
        writeln!(
            o,
            "time         dt = {} s, {:.4} s simulated ({end})",
            tt.dt, d.duration
        )?;
        writeln!(o, "  steps      {}", d.steps)?;
        writeln!(
            o,
            "  display    {} frames, one every {} steps ({} Hz)",
            d.display_frames, d.display_every_steps, d.display_rate
        )?;
        writeln!(o)?;
        writeln!(o, "foundation segments (λ⁻¹ = (4EI/k)^¼, v_cr = (4kEI/m²)^¼, w₀ = Pλ/2k, w_v = w₀/√(1−α²))")?;
        writeln!(
            o,
            "  {:>3} {:>8} {:>8} {:>10} {:>10} {:>8} {:>6} {:>9} {:>7} {:>8} {:>8}",
            "#",
            "from m",
            "to m",
            "k N/m²",
            "c N·s/m²",
            "λ⁻¹ m",
            "h/λ⁻¹",
            "v_cr m/s",
            "α",
            "w₀ mm",
            "w_v mm"
        )?;
        for (i, g) in d.segments.iter().enumerate() {
            let wv = g
                .moving_deflection
                .map_or("-".to_string(), |w| format!("{:.3}", w * 1e3));
            writeln!(
                o,
                "  {:>3} {:>8.2} {:>8.2} {:>10.4e} {:>10.4e} {:>8.3} {:>6.3} {:>9.1} {:>7.3} {:>8.3} {:>8}",
                i + 1,
                g.start,
                g.end,
                g.stiffness,
                g.damping,
                g.characteristic_length,
                g.element_ratio,
                g.critical_speed,
                g.alpha,
                g.static_deflection * 1e3,
                wv
            )?;
        }
        writeln!(o)?;
        if s.warnings.is_empty() {
            writeln!(o, "warnings     none")?;
        } else {
            writeln!(o, "warnings     {}", s.warnings.len())?;
            for w in &s.warnings {
                writeln!(o, "  warning: {w}")?;
            }
        }
        Ok(())
    })();
    o
}
