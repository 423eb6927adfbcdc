//! Physical constants shared by both subsystems.

/// Standard acceleration of gravity [m/s²] (the value the paper's static loads use).
pub const GRAVITY: f64 = 9.81;
