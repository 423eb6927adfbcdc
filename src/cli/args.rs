//! The command line (clap derive). Parsing only: what each command does is in
//! [`super::commands`].

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

/// Where `connect` goes when `--connect` is given without a URL: the Rerun viewer's default
/// gRPC proxy on this machine.
pub const DEFAULT_CONNECT_URL: &str = "rerun+http://127.0.0.1:9876/proxy";

/// ctsim: catenary–train–track simulator of high-speed railways (Bryja & Hylański 2019).
///
/// Runs a high-speed trainset crossing a track stiffness discontinuity (train–track) under the
/// catenary (catenary–pantographs), coupled or either alone, and records it as a Rerun
/// recording; validates the catenary model against EN 50318.
#[derive(Debug, Parser)]
#[command(name = "ctsim", version, propagate_version = true)]
pub struct Cli {
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scenario and record it (with no sink flag: save `<scenario-name>.rrd` here); a
    /// recording (`.rrd`) as SCENARIO runs the scenario recorded in it again.
    Run(RunArgs),
    /// List the built-in scenarios, or (`ctsim list pantographs`) the named pantograph models
    /// with their sources.
    List(ListArgs),
    /// Validate a scenario and print its derived quantities and warnings.
    Check(CheckArgs),
    /// Run a set of scenarios in parallel and compare each with its reference run (immovable
    /// base, same speed); with no SCENARIO, the paper's study. Writes `<name>.rrd` per scenario
    /// and `study.csv`, `study.json` into the output folder.
    Study(StudyArgs),
    /// Parameter sweeps: check a sweep file (its cases and their estimated cost), or write
    /// the Slurm job array that runs it in shards and merges their tables.
    #[command(subcommand)]
    Sweep(SweepCommand),
    /// Run the EN 50318:2002 reference cases (250 and 300 km/h) and print each quantity
    /// against its range (a report: exit code 0 even when rows fail).
    Validate(ValidateArgs),
    /// Print what a recording holds: the scenario, the ctsim that made it, the subsystems, the
    /// stop reason, the summary and the entities with their sample counts.
    Info(InfoArgs),
    /// Compare two recordings: the scenario keys, the summary numbers and every time series
    /// (exit code 0 when equal within the tolerance, 1 when not, 2 for unreadable input).
    Compare(CompareArgs),
}

/// `ctsim list`
#[derive(Debug, Clone, Args)]
pub struct ListArgs {
    /// What to list.
    #[arg(value_enum, default_value_t = ListWhat::Scenarios)]
    pub what: ListWhat,
}

/// What `ctsim list` lists.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ListWhat {
    /// The built-in scenarios.
    Scenarios,
    /// The named pantograph models (`model = "…"`) with their sources.
    Pantographs,
}

/// `ctsim info`
#[derive(Debug, Clone, Args)]
pub struct InfoArgs {
    /// The recording (`.rrd`) made by `ctsim run` or `ctsim study`.
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// Print it as JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// `ctsim compare`
#[derive(Debug, Clone, Args)]
pub struct CompareArgs {
    /// The first recording (A).
    #[arg(value_name = "A")]
    pub a: PathBuf,
    /// The second recording (B).
    #[arg(value_name = "B")]
    pub b: PathBuf,
    /// The largest relative difference still counted as equal (summary numbers: |a − b| /
    /// max(|a|, |b|); time series: |a − b| over the series' largest magnitude).
    #[arg(long, value_name = "REL", default_value_t = 0.0, value_parser = parse_tolerance)]
    pub tolerance: f64,
}

/// A relative tolerance: a finite number ≥ 0.
fn parse_tolerance(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!(
            "`{s}` is not a relative tolerance (a number ≥ 0, e.g. 1e-9)"
        )),
    }
}

/// `ctsim study`
#[derive(Debug, Clone, Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct StudyArgs {
    /// `ctsim study merge DIR...`: combine the tables of a sweep's shards.
    #[command(subcommand)]
    pub command: Option<StudyCommand>,
    /// Scenario files or built-in names; none: every built-in `paper_*` scenario with a
    /// catenary (the coupled cases and their references).
    #[arg(value_name = "SCENARIO", conflicts_with = "sweep")]
    pub scenarios: Vec<String>,
    /// Run the cases of this sweep file (docs/sweeps.md) instead of scenarios: the cases'
    /// recordings `<sweep>-<case>.rrd`, the table `study.csv`, `study.json` (with --shard or
    /// --cases: `results-<shard|cases>.csv`, and `results-*.toml` for `ctsim study merge`).
    #[arg(long, value_name = "FILE")]
    pub sweep: Option<PathBuf>,
    /// Run only shard K of N of the sweep (1 ≤ K ≤ N; the cases balanced by estimated cost,
    /// the same assignment on every machine).
    #[arg(long, value_name = "K/N", requires = "sweep", conflicts_with = "cases")]
    pub shard: Option<String>,
    /// Run only these cases of the sweep, by index: `3,7-9,12` (what `ctsim study merge`
    /// prints for the missing and failed ones).
    #[arg(long, value_name = "LIST", requires = "sweep")]
    pub cases: Option<String>,
    /// Worker threads (default: the available parallelism, at most 8 and at most the number
    /// of scenarios); each runs one simulation at a time, plus its recorder thread.
    #[arg(long, short, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub jobs: Option<u64>,
    /// Folder of the recordings and of `study.csv`, `study.json` (created if missing).
    #[arg(long, value_name = "DIR", default_value = ".")]
    pub out: PathBuf,
    /// Do not save the cases' recordings (the table and the comparison recording study.rrd
    /// are still written).
    #[arg(long)]
    pub no_recording: bool,
    /// Print nothing but the errors (no progress lines, no table).
    #[arg(long, short)]
    pub quiet: bool,
    /// The memory limit.
    #[command(flatten)]
    pub limit: LimitArgs,
}

/// The subcommands of `ctsim study`.
#[derive(Debug, Clone, Subcommand)]
pub enum StudyCommand {
    /// Combine the results of a sweep's shards (the `results-*.toml` files in each DIR) into
    /// one `study.csv` and `study.json`; check that every case is there exactly once and name
    /// the missing, failed and duplicate ones with the command that runs them again (exit
    /// code 1 when there are any).
    Merge(MergeArgs),
}

/// `ctsim study merge`
#[derive(Debug, Clone, Args)]
pub struct MergeArgs {
    /// Folders holding the shards' `results-*.toml` files (or such files).
    #[arg(value_name = "DIR", required = true)]
    pub dirs: Vec<PathBuf>,
    /// Where `study.csv` and `study.json` go (default: the first DIR).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print nothing but the problems.
    #[arg(long, short)]
    pub quiet: bool,
}

/// `ctsim sweep ...`
#[derive(Debug, Clone, Subcommand)]
pub enum SweepCommand {
    /// Expand a sweep file, validate every case as `ctsim check` does (an invalid case names
    /// its axis values) and print the case count and the estimated cost (exit code 2 when a
    /// case is invalid or over the memory limit).
    Check(SweepCheckArgs),
    /// Write an sbatch job-array script that runs the sweep in N shards (one array task per
    /// shard) and a merge job that depends on it, and print how to submit them.
    Slurm(SweepSlurmArgs),
}

/// `ctsim sweep check`
#[derive(Debug, Clone, Args)]
pub struct SweepCheckArgs {
    /// The sweep file.
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// Estimate the cases without their recordings (as `ctsim study --no-recording`).
    #[arg(long)]
    pub no_recording: bool,
    /// List every invalid case (default: the first 20).
    #[arg(long)]
    pub all: bool,
    /// The memory limit.
    #[command(flatten)]
    pub limit: LimitArgs,
}

/// `ctsim sweep slurm`
#[derive(Debug, Clone, Args)]
pub struct SweepSlurmArgs {
    /// The sweep file.
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// Number of shards: array tasks 1..=N.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=ctsim::sweep::MAX_SHARDS as u64))]
    pub shards: u64,
    /// The shared folder of the scripts, the Slurm logs, the recordings and the tables
    /// (default: a folder named after the sweep in the current folder).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// `#SBATCH --partition`.
    #[arg(long, value_name = "NAME")]
    pub partition: Option<String>,
    /// `#SBATCH --time` of each array task (default: three times the largest shard's
    /// estimate on its CPUs, at least 10 minutes).
    #[arg(long, value_name = "TIME")]
    pub time: Option<String>,
    /// `#SBATCH --cpus-per-task`: each task runs that many cases side by side (`--jobs`).
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub cpus_per_task: u64,
    /// `#SBATCH --mem` of each array task (e.g. 4G).
    #[arg(long, value_name = "SIZE")]
    pub mem: Option<String>,
    /// `#SBATCH --account`.
    #[arg(long, value_name = "NAME")]
    pub account: Option<String>,
    /// Further `#SBATCH` options for both jobs, e.g. --sbatch=--qos=short (repeatable).
    #[arg(long = "sbatch", value_name = "OPTION")]
    pub sbatch: Vec<String>,
    /// Run the cases without their recordings (the tables and study.rrd only).
    #[arg(long)]
    pub no_recording: bool,
    /// The ctsim the jobs run (default: this one).
    #[arg(long, value_name = "PATH")]
    pub ctsim: Option<PathBuf>,
}

/// The memory limit of the commands that build models.
#[derive(Debug, Clone, Default, Args)]
pub struct LimitArgs {
    /// Refuse a scenario whose estimated peak memory exceeds this many gigabytes (10⁹ bytes;
    /// default: half of the machine's physical memory). With several runs side by side
    /// (`study`, `validate`), their peaks together.
    #[arg(long, value_name = "GB", value_parser = super::limits::parse_gigabytes)]
    pub memory_limit_gb: Option<f64>,
}

/// `ctsim validate`
#[derive(Debug, Clone, Args)]
pub struct ValidateArgs {
    /// Run only this reference case: 250 or 300 [km/h].
    #[arg(long, value_name = "KMH")]
    pub speed_kmh: Option<f64>,
    /// The catenary method: the paper's Ritz series, finite elements, or both side by side
    /// with their relative differences.
    #[arg(long, value_enum, default_value_t = ValidateMethod::Ritz)]
    pub method: ValidateMethod,
    /// The memory limit.
    #[command(flatten)]
    pub limit: LimitArgs,
}

/// `ctsim validate --method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ValidateMethod {
    /// The Ritz model of the built-in scenarios (120 terms per span).
    Ritz,
    /// The finite-element catenary (0.25 m elements).
    Fe,
    /// Both, the tables side by side with the relative differences.
    Both,
}

/// `ctsim run`
#[derive(Debug, Clone, Args)]
pub struct RunArgs {
    /// Scenario file or built-in name (see `ctsim list`), or a recording (`.rrd`) whose
    /// scenario is run again (with the end condition it was run with).
    #[arg(value_name = "SCENARIO", default_value = "default")]
    pub scenario: String,
    /// Where the recording goes.
    #[command(flatten)]
    pub sink: SinkArgs,
    /// Write the summary of the results as JSON to this file.
    #[arg(long, value_name = "PATH")]
    pub summary_json: Option<PathBuf>,
    /// Print nothing but warnings and errors (no progress bar, no results table).
    #[arg(long, short)]
    pub quiet: bool,
    /// No progress bar (the results table is still printed).
    #[arg(long)]
    pub no_progress: bool,
    /// Stop after this many seconds of simulated time instead of the scenario's end condition.
    #[arg(long, value_name = "SECONDS")]
    pub duration_s: Option<f64>,
    /// Also record the catenary's accelerations (`plots/acceleration/...`, every 5th step; the
    /// default recording leaves them out: about 3 MB more for the default scenario).
    #[arg(long)]
    pub accelerations: bool,
    /// What the recording holds: `full` (the 3D scene at every snapshot, the plots and the
    /// events), `plots` (the plots and the events), `summary` (the scenario, the summary and
    /// the properties: enough for `ctsim run FILE.rrd` to run it again). `ctsim check` prints
    /// the estimated file size of each.
    #[arg(long, value_name = "LEVEL", value_enum, default_value_t = RecordLevel::Full)]
    pub record: RecordLevel,
    /// The file size a `--record full` recording is kept within when it can [MB, 10⁶ bytes]:
    /// when the estimate exceeds it, the 3D scene is recorded at a lower display rate, then the
    /// series other than the contact force at lower rates, then the contact force, the
    /// wheel–rail forces and the uplift as the minimum and maximum of every block of steps
    /// (said before the run). 0: no limit, the scenario's rates.
    #[arg(long, value_name = "MB", default_value_t = DEFAULT_MAX_FILE_MB, value_parser = parse_file_mb)]
    pub max_file_mb: f64,
    /// With a live viewer (`--connect`, `--spawn`): how long the stream may stand still (the
    /// viewer taking no data) before ctsim warns, with the simulated time at which it stalled
    /// [s, > 0; default 10].
    #[arg(long, value_name = "SECONDS", value_parser = parse_viewer_timeout)]
    pub viewer_timeout_s: Option<f64>,
    /// With a live viewer: what a stalled stream does to the run: `wait` (default: keep
    /// waiting, and say when the stream moves again) or `stop` (stop the run as when the viewer
    /// goes away: INCOMPLETE, exit code 1).
    #[arg(long, value_name = "WHAT", value_enum)]
    pub on_viewer_stall: Option<OnViewerStallArg>,
    /// The memory limit.
    #[command(flatten)]
    pub limit: LimitArgs,
}

/// `--on-viewer-stall`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OnViewerStallArg {
    /// Keep waiting for the viewer.
    Wait,
    /// Stop the run.
    Stop,
}

/// The largest `--viewer-timeout-s`: a day.
pub const MAX_VIEWER_TIMEOUT_S: f64 = 86_400.0;

/// A viewer timeout in seconds: a finite number in (0, [`MAX_VIEWER_TIMEOUT_S`]].
fn parse_viewer_timeout(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v <= MAX_VIEWER_TIMEOUT_S => Ok(v),
        _ => Err(format!(
            "`{s}` is not a timeout in seconds (a number > 0 and ≤ {MAX_VIEWER_TIMEOUT_S}, e.g. 10)"
        )),
    }
}

/// The default of `--max-file-mb`: 25 MB, the attachment limit of the usual issue trackers.
pub const DEFAULT_MAX_FILE_MB: f64 = 25.0;

/// A file size in MB: a finite number ≥ 0.
fn parse_file_mb(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!(
            "`{s}` is not a file size in MB (a number ≥ 0, e.g. 25; 0: no limit)"
        )),
    }
}

/// `--record`: what a recording holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RecordLevel {
    /// The 3D scene at every snapshot, the plots and the events.
    Full,
    /// The plots and the events, no 3D scene.
    Plots,
    /// The scenario, the summary and the properties only.
    Summary,
}

impl RecordLevel {
    /// The recorder's content of this level.
    pub fn content(self) -> ctsim::recording::RecordContent {
        use ctsim::recording::RecordContent;
        match self {
            Self::Full => RecordContent::Full,
            Self::Plots => RecordContent::Plots,
            Self::Summary => RecordContent::Summary,
        }
    }
}

/// The recording sink flags; at most one of them.
#[derive(Debug, Clone, Default, Args)]
#[group(multiple = false)]
pub struct SinkArgs {
    /// Save the recording to this `.rrd` file.
    #[arg(long, value_name = "PATH")]
    pub save: Option<PathBuf>,
    /// Start a Rerun viewer and stream to it.
    #[arg(long)]
    pub spawn: bool,
    /// Stream to a running Rerun viewer.
    #[arg(long, value_name = "URL", num_args = 0..=1, default_missing_value = DEFAULT_CONNECT_URL)]
    pub connect: Option<String>,
    /// Write the recording to standard output (pipe it into `rerun -`).
    #[arg(long)]
    pub stdout: bool,
}

pub use ctsim::recording::Sink;

impl SinkArgs {
    /// The sink the flags ask for; with none of them, save `<scenario_name>.rrd` in the
    /// current folder.
    pub fn sink(&self, scenario_name: &str) -> Sink {
        if let Some(path) = &self.save {
            Sink::Save(path.clone())
        } else if self.spawn {
            Sink::Spawn
        } else if let Some(url) = &self.connect {
            Sink::Connect(url.clone())
        } else if self.stdout {
            Sink::Stdout
        } else {
            Sink::Save(PathBuf::from(format!("{scenario_name}.rrd")))
        }
    }
}

/// `ctsim check`
#[derive(Debug, Clone, Args)]
pub struct CheckArgs {
    /// Scenario file or built-in name.
    #[arg(value_name = "SCENARIO")]
    pub scenario: String,
    /// The limit the estimated peak memory is compared with (as `run` would).
    #[command(flatten)]
    pub limit: LimitArgs,
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    fn run_args(args: &[&str]) -> Result<RunArgs, clap::Error> {
        let cli = Cli::try_parse_from(std::iter::once("ctsim").chain(args.iter().copied()))?;
        match cli.command {
            Command::Run(r) => Ok(r),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn no_sink_flag_saves_scenario_name_rrd() {
        let r = run_args(&["run"]).unwrap();
        assert_eq!(r.scenario, "default");
        assert_eq!(r.sink.sink("default"), Sink::Save("default.rrd".into()));
    }

    #[test]
    fn connect_without_url_uses_default_proxy() {
        let r = run_args(&["run", "--connect"]).unwrap();
        assert_eq!(r.sink.sink("x"), Sink::Connect(DEFAULT_CONNECT_URL.into()));
        let r = run_args(&["run", "x", "--connect", "rerun+http://h:1/proxy"]).unwrap();
        assert_eq!(
            r.sink.sink("x"),
            Sink::Connect("rerun+http://h:1/proxy".into())
        );
    }

    #[test]
    fn each_sink_flag_maps_to_its_sink() {
        assert_eq!(
            run_args(&["run", "--save", "a.rrd"])
                .unwrap()
                .sink
                .sink("x"),
            Sink::Save("a.rrd".into())
        );
        assert_eq!(
            run_args(&["run", "--spawn"]).unwrap().sink.sink("x"),
            Sink::Spawn
        );
        assert_eq!(
            run_args(&["run", "--stdout"]).unwrap().sink.sink("x"),
            Sink::Stdout
        );
    }

    #[test]
    fn two_sink_flags_are_refused() {
        assert!(run_args(&["run", "--spawn", "--stdout"]).is_err());
        assert!(run_args(&["run", "--save", "a.rrd", "--connect"]).is_err());
    }

    #[test]
    fn study_takes_scenarios_jobs_out_and_no_recording() {
        let cli = Cli::try_parse_from(["ctsim", "study"]).unwrap();
        let Command::Study(a) = cli.command else {
            panic!()
        };
        assert!(a.scenarios.is_empty() && a.jobs.is_none() && !a.no_recording);
        assert_eq!(a.out, PathBuf::from("."));
        let cli = Cli::try_parse_from([
            "ctsim",
            "study",
            "a",
            "b.toml",
            "--jobs",
            "3",
            "--out",
            "d",
            "--no-recording",
        ])
        .unwrap();
        let Command::Study(a) = cli.command else {
            panic!()
        };
        assert_eq!(a.scenarios, ["a", "b.toml"]);
        assert_eq!(a.jobs, Some(3));
        assert_eq!(a.out, PathBuf::from("d"));
        assert!(a.no_recording);
        assert!(Cli::try_parse_from(["ctsim", "study", "--jobs", "0"]).is_err());
    }

    #[test]
    fn study_takes_a_sweep_with_a_shard_or_cases_and_merges() {
        let parse = |args: &[&str]| {
            Cli::try_parse_from(std::iter::once("ctsim").chain(args.iter().copied()))
        };
        let Command::Study(a) = parse(&["study", "--sweep", "s.toml", "--shard", "2/3"])
            .unwrap()
            .command
        else {
            panic!()
        };
        assert_eq!(a.sweep, Some(PathBuf::from("s.toml")));
        assert_eq!(a.shard.as_deref(), Some("2/3"));
        assert!(a.command.is_none() && a.scenarios.is_empty());
        let Command::Study(a) = parse(&["study", "merge", "a", "b", "--out", "m"])
            .unwrap()
            .command
        else {
            panic!()
        };
        let Some(StudyCommand::Merge(m)) = a.command else {
            panic!()
        };
        assert_eq!(m.dirs, [PathBuf::from("a"), PathBuf::from("b")]);
        assert_eq!(m.out, Some(PathBuf::from("m")));
        // A shard or a case list needs a sweep; not both; not with scenarios.
        assert!(parse(&["study", "--shard", "1/2"]).is_err());
        assert!(parse(&["study", "--cases", "1"]).is_err());
        assert!(parse(&["study", "--sweep", "s", "--shard", "1/2", "--cases", "1"]).is_err());
        assert!(parse(&["study", "x.toml", "--sweep", "s"]).is_err());
        assert!(parse(&["study", "merge"]).is_err());
        let Command::Sweep(SweepCommand::Slurm(s)) = parse(&[
            "sweep",
            "slurm",
            "s.toml",
            "--shards",
            "4",
            "--partition",
            "p",
        ])
        .unwrap()
        .command
        else {
            panic!()
        };
        assert_eq!(
            (s.shards, s.cpus_per_task, s.partition.as_deref()),
            (4, 1, Some("p"))
        );
        assert!(parse(&["sweep", "slurm", "s.toml", "--shards", "0"]).is_err());
        assert!(parse(&["sweep", "slurm", "s.toml"]).is_err());
        assert!(parse(&["sweep", "check", "s.toml", "--memory-limit-gb", "1"]).is_ok());
    }

    #[test]
    fn validate_takes_an_optional_speed() {
        let cli = Cli::try_parse_from(["ctsim", "validate", "--speed-kmh", "300"]).unwrap();
        assert!(matches!(
            cli.command,
            Command::Validate(ValidateArgs { speed_kmh: Some(s), .. }) if s == 300.0
        ));
        let cli = Cli::try_parse_from(["ctsim", "validate"]).unwrap();
        assert!(matches!(
            cli.command,
            Command::Validate(ValidateArgs {
                speed_kmh: None,
                ..
            })
        ));
    }

    #[test]
    fn every_command_that_builds_takes_a_memory_limit() {
        let r = run_args(&["run", "--memory-limit-gb", "2.5"]).unwrap();
        assert_eq!(r.limit.memory_limit_gb, Some(2.5));
        assert_eq!(run_args(&["run"]).unwrap().limit.memory_limit_gb, None);
        assert!(run_args(&["run", "--memory-limit-gb", "-1"]).is_err());
        assert!(run_args(&["run", "--memory-limit-gb", "lots"]).is_err());
        for cmd in ["check x", "study", "validate"] {
            let mut args: Vec<&str> = std::iter::once("ctsim").chain(cmd.split(' ')).collect();
            args.extend(["--memory-limit-gb", "1"]);
            assert!(Cli::try_parse_from(&args).is_ok(), "{cmd}");
        }
    }

    #[test]
    fn info_and_compare_take_files_json_and_a_tolerance() {
        let cli = Cli::try_parse_from(["ctsim", "info", "a.rrd", "--json"]).unwrap();
        assert!(matches!(
            cli.command,
            Command::Info(InfoArgs { json: true, .. })
        ));
        let cli = Cli::try_parse_from(["ctsim", "compare", "a.rrd", "b.rrd"]).unwrap();
        let Command::Compare(c) = cli.command else {
            panic!()
        };
        assert_eq!(
            (c.a, c.b, c.tolerance),
            ("a.rrd".into(), "b.rrd".into(), 0.0)
        );
        let cli =
            Cli::try_parse_from(["ctsim", "compare", "a", "b", "--tolerance", "1e-6"]).unwrap();
        assert!(
            matches!(cli.command, Command::Compare(CompareArgs { tolerance, .. }) if tolerance == 1e-6)
        );
        for bad in ["-1", "nan", "inf", "x"] {
            assert!(
                Cli::try_parse_from(["ctsim", "compare", "a", "b", "--tolerance", bad]).is_err(),
                "{bad}"
            );
        }
        assert!(Cli::try_parse_from(["ctsim", "compare", "a"]).is_err());
    }

    #[test]
    fn help_shows_ctsim_about() {
        let help = Cli::command().render_help().to_string();
        assert!(help.contains("catenary–train–track"), "{help}");
    }
}
