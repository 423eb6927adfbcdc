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
//! * **(A) catenary–pantographs** ([`catenary`]): the messenger wire, a multispan cable with a
//!   parabolic route in each span on sliding supports (one tension for all spans, the tension
//!   increment `(EA/L_e)∫z₀'w` coupling them), and the contact wire, a string fixed at the
//!   section ends and registered by steady arms (lumped mass + spring) at every support, both
//!   approximated by sine series (Ritz) and joined by droppers that go slack when their total
//!   force (pre-tension + dynamic) would be compressive; one or two two-mass pantographs on
//!   linear contact springs run along the contact wire at the train speed, driven at the base by
//!   the motion W(t) from (B). The Lagrange equations
//!   `B·q'' + C·q' + [K_const + K^_const − (1−κ)·K^_dc(q) + K~(t)]·q = f(t)` are integrated by
//!   Newmark's average-acceleration method with a dropper iteration per step, in the modal
//!   coordinates of the constant linear part with low-rank (Sherman–Morrison–Woodbury)
//!   corrections for the moving contacts and the slack droppers. [`catenary::en50318`] holds
//!   the EN 50318:2002 reference cases; [`report::statistics`] the 20 Hz filtered contact-force
//!   statistics.
//!
//! Around the physics:
//!
//! * [`scenario`]: the TOML scenario format, validated once into
//!   [`simulation::SimulationParams`] (valid by construction), the built-in scenarios, and the
//!   derived quantities `ctsim check` prints; errors are [`error::ScenarioError`].
//! * [`runner`]: one run with or without a recording (the API the binary, `study`, `validate`
//!   and the tests use); the command line itself lives in the binary (`src/main.rs`, `src/cli/`).
//! * [`study`]: the paper's study: many scenarios in parallel, compared with their reference
//!   runs (`ctsim study`).
//! * [`recording`]: the only module that imports Rerun: the recorder thread, the entity layout
//!   (the recording contract) and the default blueprint; [`recording::reader`] reads a
//!   recording back (`ctsim info`, `ctsim compare`, `ctsim run FILE.rrd`).
//! * [`build_info`]: the version and build every recording carries.
//!
//! Units are SI throughout the library; conversions (mm, km/h, kN) happen only at the edges and
//! are named (`_mm`, `_kmh`).
#![warn(missing_docs)]
// Index loops over the 4 local DOFs of an element read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

pub mod build_info;
pub mod catenary;
pub mod constants;
pub mod coupling;
pub mod error;
pub mod recording;
pub mod report;
pub mod runner;
pub mod scenario;
pub mod simulation;
pub mod solver;
pub mod study;
pub mod sweep;
pub mod train_track;
pub mod validation;
