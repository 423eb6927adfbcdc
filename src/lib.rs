//! # ctsim: a catenary–train–track simulator for high-speed railways
//!
//! ctsim follows D. Bryja, A. Hylański, "An influence of track stiffness discontinuity on
//! pantograph base vibrations and catenary–pantograph dynamic interaction", Studia Geotechnica et
//! Mechanica 41(4), 2019, doi 10.2478/sgem-2019-0035.
//!
//! The system is split into two subsystems coupled one way through the pantograph base:
//!
//! * **(B) train–track** ([`train_track`]): a Galerkin-FEM Euler–Bernoulli beam with cubic
//!   Hermite elements on a viscoelastic Winkler foundation (piecewise constant stiffness and
//!   damping), clamped at both ends, carrying a train of 10-DOF vehicles whose wheelsets stay in
//!   full contact with the rail. The coupled equations
//!   `B(t)·q'' + C(t)·q' + K(t)·q = f(t)` have time-varying matrices because the contact points
//!   move; they are integrated by Newmark's average-acceleration method.
//!
//! Units are SI throughout the library; conversions (mm, km/h, kN) happen only at the edges and
//! are named (`_mm`, `_kmh`).
#![warn(missing_docs)]

pub mod catenary;
pub mod report;
pub mod simulation;
pub mod train_track;
