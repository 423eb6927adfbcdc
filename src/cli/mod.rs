//! The command line of the `ctsim` binary: [`args`] (clap definitions), [`commands`] (what
//! each command does and prints), [`limits`] (the memory limit of a run) and [`outputs`] (the
//! output paths, checked before anything is built) and [`bug_report`] (`info`, `compare` and
//! the recording as the scenario of `run`) and [`sweep`] (`sweep check`, `sweep slurm`,
//! `study --sweep` and `study merge`). The library knows nothing of them.

pub mod args;
pub mod bug_report;
pub mod commands;
pub mod limits;
pub mod outputs;
pub mod sweep;
