//! Numerical building blocks shared by the subsystems: the Newmark coefficients, a banded
//! symmetric solver and the band of its inverse (the track beam and the FE catenary use them
//! alike).

pub mod banded;
pub mod dense;
pub mod fp;
pub mod inverse_band;
pub mod kernels;
pub mod newmark;

pub use banded::{BandPair, BandedLdlt, EffectiveSolver, SplitLdlt, SymBandMatrix};
pub use inverse_band::InverseBand;
pub use newmark::Newmark;
