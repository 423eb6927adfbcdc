//! Results of a run: peak values, statistics and the summary written at the end.

pub mod summary;

pub use summary::{BaseSummary, PantographSummary, StopReason, Summary};
