//! The coupling of the two subsystems: what (B) train–track hands to (A) catenary–pantographs
//! at every step (the paper's one-way coupling; with `[run] coupling = "two_way"` the
//! simulation also feeds the pantographs' force on the roof back into (B),
//! [`crate::simulation::roof_forces`]). Plain data below both subsystems, so that neither
//! imports the other nor the simulation that drives them.

/// Vertical motion of one pantograph base (the kinematic excitation of subsystem (A)).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BaseMotion {
    /// Displacement W, positive upwards [m], measured from static equilibrium.
    pub displacement: f64,
    /// Velocity W' [m/s].
    pub velocity: f64,
    /// Acceleration W'' [m/s²].
    pub acceleration: f64,
}
