//! Numerical building blocks shared by the subsystems: the Newmark coefficients and a banded
//! symmetric solver.

pub mod banded;
pub mod dense;
pub mod fp;
pub mod kernels;
pub mod newmark;

pub use banded::{BandPair, BandedLdlt, SplitLdlt, SymBandMatrix};
pub use newmark::Newmark;
