//! Subsystem (B): the track (beam on a Winkler foundation) and the train running on it.

pub mod params;
