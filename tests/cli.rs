//! The `ctsim` binary as a user runs it: `list`, `check`, `--help`, and exit code 2 with a
//! message naming the file, line and key for bad input (design.md, "Command line").

use std::process::{Command, Output};

fn ctsim(args: &[&str], dir: &std::path::Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ctsim"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn tmpdir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("ctsim-cli-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn list_shows_every_builtin_with_its_description() {
    let out = ctsim(&["list"], &tmpdir("list"));
    assert!(out.status.success());
    let stdout = text(&out.stdout);
    for b in ctsim::scenario::BUILTINS {
        let line = stdout
            .lines()
            .find(|l| l.starts_with(b.name))
            .unwrap_or_else(|| panic!("{stdout}"));
        assert!(line.len() > b.name.len() + 5, "{line}");
    }
}

#[test]
fn check_default_prints_the_derived_quantities_from_any_folder() {
    let out = ctsim(&["check", "default"], &tmpdir("check"));
    assert!(out.status.success(), "{}", text(&out.stderr));
    let s = text(&out.stdout);
    for needle in [
        "1200",
        "2398",
        "30125",
        "136.1",
        "788",
        "296",
        "0.749",
        "warnings     none",
    ] {
        assert!(s.contains(needle), "missing {needle} in\n{s}");
    }
}

#[test]
fn check_bad_file_exits_2_naming_file_line_and_key() {
    let dir = tmpdir("bad");
    std::fs::write(
        dir.join("bad.toml"),
        "name = \"bad\"\n\n[train.vehicle]\nbody_mass_kg = -1\n",
    )
    .unwrap();
    let out = ctsim(&["check", "bad.toml"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let e = text(&out.stderr);
    assert!(
        e.contains("bad.toml:4") && e.contains("train.vehicle.body_mass_kg") && e.contains("> 0"),
        "{e}"
    );

    std::fs::write(dir.join("typo.toml"), "[run]\ndt = 1e-4\n").unwrap();
    let out = ctsim(&["check", "typo.toml"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let e = text(&out.stderr);
    assert!(
        e.contains("typo.toml:2") && e.contains("run.dt") && e.contains("dt_s"),
        "{e}"
    );
}

#[test]
fn check_of_a_missing_scenario_exits_2() {
    let out = ctsim(&["check", "no_such_scenario"], &tmpdir("missing"));
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("default"), "lists the built-ins");
}

#[test]
fn warnings_are_printed_by_check() {
    let dir = tmpdir("warn");
    std::fs::write(dir.join("fast.toml"), "[train]\nspeed_m_s = 400\n").unwrap();
    let out = ctsim(&["check", "fast.toml"], &dir);
    assert!(out.status.success());
    assert!(
        text(&out.stdout).contains("critical speed"),
        "{}",
        text(&out.stdout)
    );
}

#[test]
fn help_describes_ctsim_and_its_commands() {
    let out = ctsim(&["--help"], &tmpdir("help"));
    assert!(out.status.success());
    let s = text(&out.stdout);
    for needle in ["catenary–train–track", "run", "list", "check"] {
        assert!(s.contains(needle), "{s}");
    }
    let out = ctsim(&["run", "--help"], &tmpdir("help"));
    let s = text(&out.stdout);
    for needle in [
        "--save",
        "--spawn",
        "--connect",
        "--stdout",
        "--summary-json",
    ] {
        assert!(s.contains(needle), "{s}");
    }
}

#[test]
fn two_sink_flags_are_a_usage_error() {
    let out = ctsim(&["run", "--spawn", "--stdout"], &tmpdir("sinks"));
    assert_eq!(out.status.code(), Some(2));
}

/// `ctsim validate`: both EN 50318 reference cases (about 5 s each in release, run on two
/// threads), one table per speed with every quantity, its range and pass/fail, and the count;
/// exit code 0 even though rows fail (it is a report). The values are asserted in
/// `tests/en50318.rs`; here only the shape of the report.
#[test]
fn validate_prints_both_reference_tables_and_exits_0() {
    let out = ctsim(&["validate"], &tmpdir("validate"));
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let s = text(&out.stdout);
    for needle in [
        "EN 50318, 250 km/h",
        "EN 50318, 300 km/h",
        "mean contact force Fm",
        "standard deviation σ",
        "statistical maximum Fm + 3σ",
        "statistical minimum Fm − 3σ",
        "actual maximum",
        "actual minimum",
        "maximum uplift at support",
        "contact loss",
        "[ 110.0,  120.0]",
        "240–360 m",
        "rows pass",
        "total ",
    ] {
        assert!(s.contains(needle), "missing {needle} in\n{s}");
    }
    let rows = s
        .lines()
        .filter(|l| l.ends_with(" pass") || l.ends_with(" FAIL"))
        .count();
    assert_eq!(rows, 16, "{s}");
}

#[test]
fn validate_at_another_speed_exits_2_naming_the_flag() {
    let out = ctsim(&["validate", "--speed-kmh", "200"], &tmpdir("validate-bad"));
    assert_eq!(out.status.code(), Some(2));
    let e = text(&out.stderr);
    assert!(e.contains("--speed-kmh") && e.contains("250 or 300"), "{e}");
}
