//! The `ctsim` binary: parse the command line, run the command, map the error to an exit code
//! (0 success, 2 bad input, 1 any other failure).

use std::process::ExitCode;

use clap::Parser;
use ctsim::cli::{Cli, Command};
use ctsim::error::ScenarioError;

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Run(args) => ctsim::app::run_command(args),
        Command::List => ctsim::app::list_command(),
        Command::Check(args) => ctsim::app::check_command(args),
        Command::Study(args) => ctsim::app::study_command(args),
        Command::Validate(args) => ctsim::app::validate_command(args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            if e.downcast_ref::<ScenarioError>().is_some() {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}
