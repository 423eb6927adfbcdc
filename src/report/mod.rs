//! Results of a run: peak values, statistics and the summary written at the end.

pub mod statistics;
pub mod summary;

pub use statistics::{
    contact_force_statistics, lowpass_zero_phase, ContactForceStatistics, ContactForceStream,
    SteadyArmUplift, UpliftTracker,
};
pub use summary::{BaseSummary, DropperIteration, PantographSummary, StopReason, Summary};
