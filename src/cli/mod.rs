//! The command line of the `ctsim` binary: [`args`] (clap definitions) and [`commands`] (what
//! each command does and prints). The library knows nothing of either.

pub mod args;
pub mod commands;
