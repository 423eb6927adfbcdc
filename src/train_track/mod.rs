//! Subsystem (B): the track (beam on a Winkler foundation, [`beam`]) and the train of 10-DOF
//! vehicles ([`vehicle`]) running on it in full wheel–rail contact.
//!
//! ## The coupled step
//!
//! With beam DOFs `q` and the sprung DOFs `y_u` of every unit, the wheelset displacement under
//! a moving axle at `x(t) = x₀ + v·t` is `z = hᵀ(x)·q`, with `h` the Hermite shape functions at
//! the contact point, so (complete moving-mass kinematics)
//! `z' = hᵀq' + v·h_xᵀq` and `z'' = hᵀq'' + 2v·h_xᵀq' + v²·h_xxᵀq`. The beam carries the
//! contact forces `N_i` (see [`vehicle`]): `M·q'' + C·q' + K·q = Σ_i h_i·N_i`. Newmark's method
//! at `t_{n+1}` turns the time-varying coupled system `B(t)·q'' + C(t)·q' + K(t)·q = f(t)` into
//!
//! ```text
//!   A·q     = r_b + Σ_i h_i·N_i                     A   = a0·M + a1·C + K       (constant)
//!   A_v·y_u = r_v + Σ_{i∈u} a_i·(m_iᵀq − c₁·h_iᵀp_v) A_v = a0·M_v + a1·C_v + K_v (constant)
//!   N_i     = s_i − ℓ_iᵀq + (k₁ + a1·c₁)·a_iᵀy_u
//! ```
//!
//! where `ℓ_i`, `m_i` are local (one element) vectors and `s_i`, `r_b`, `r_v` come from the
//! state at `t_n`. The matrices of the full system change every step because the contact points
//! move, but only through the contact forces, so they are never assembled: `A` is factored once,
//! the unknown contact forces `N` (at most one per wheelset on the section) are found from a
//! small dense system built from the near-diagonal band of `A⁻¹` ([`inverse_band`]), and then
//! one banded solve gives `q`. The result is the exact solution of the coupled Newmark equations
//! (up to the dropped entries of `A⁻¹`, below double precision).
//!
//! ## The active region
//!
//! The beam is long and the train is short: far from the wheels and from where the beam still
//! moves, the solution is zero to machine precision. The right-hand side `r_b = M·p_a + C·p_v`
//! is zero outside the *support* of the state (the DOFs outside of which `q`, `q'`, `q''` are
//! exactly zero) widened by the matrices' band, and the wheel loads act on their elements. The
//! response of `A⁻¹` to a load decays away from it like `exp(−|x|/ℓ)` (see [`inverse_band`]);
//! the band of `A⁻¹` kept for the interface ends where its dimensionless entries fall below
//! [`inverse_band::TRUNCATION`] (1e-17), so beyond that distance (plus the matrices' band: the
//! *margin*, computed from the matrix, not chosen) the response is below double precision. Each
//! step therefore solves only the rows of the sources widened by the margin
//! ([`BandedLdlt::solve_window_in_place`]: with a right-hand side that is zero before the
//! window, its forward pass is exact; its backward pass leaves out only what lies beyond the
//! margin), forms the right-hand side and the Newmark updates there only, and then trims the
//! support: at its ends, values below [`ACTIVE_TRUNCATION`] of the largest of their kind are set
//! to zero, so the region follows the train and, behind it, the beam for as long as its wake has
//! not decayed. The cost of a step is then set by the train and its wake, not by the track's
//! length. When the window covers most of the beam, the whole beam is solved (the split solve
//! of two interleaved halves is faster than one chain), still with the trimming. The results
//! agree with solving the whole beam every step ([`BeamSolve::Whole`]) as closely as two whole-beam
//! solves that only order their arithmetic differently ([`BeamSolve::WholeSplit`]) agree with
//! each other (tests/active_region.rs).

pub mod beam;
pub mod geometry;
pub mod hertz;
/// The band of the effective matrix's inverse, shared with the FE catenary (`crate::solver`).
pub use crate::solver::inverse_band;
pub mod irregularity;
pub mod output;
pub mod params;
pub mod vehicle;

pub use geometry::TrainGeometry;
pub use output::{TrackSnapshot, UnitPose, WheelRail};

use std::sync::Arc;

use nalgebra::DMatrix;

use crate::coupling::BaseMotion;
use crate::solver::InverseBand;
use crate::solver::{kernels, BandPair, BandedLdlt, EffectiveSolver, Newmark};
use beam::{BeamPoint, TrackMatrices, TrackMesh};
use params::TrainTrackParams;
use vehicle::UnitModel;

/// Errors of subsystem (B).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrainTrackError {
    /// The Newmark effective matrix could not be factored.
    #[error(
        "the track's effective matrix is not positive definite ({0}); check the track parameters"
    )]
    Factorisation(#[from] crate::solver::banded::NotPositiveDefinite),
    /// The vehicle's Newmark effective matrix is singular.
    #[error("the vehicle's effective matrix is singular; check the vehicle parameters")]
    SingularVehicle,
    /// The interface system of the contact forces is singular.
    #[error("the wheel–rail interface system is singular at t = {time:.6} s")]
    SingularInterface {
        /// Simulated time [s].
        time: f64,
    },
    /// The Newton iteration of the Hertz contact forces did not converge.
    #[error(
        "the Hertz wheel–rail contact did not converge at t = {time:.6} s: after {iterations} \
         Newton iterations the largest correction of a compression is {correction:.3e} m \
         (tolerance {tolerance:.3e} m); try a smaller time step"
    )]
    HertzNotConverged {
        /// Simulated time [s].
        time: f64,
        /// Iterations done.
        iterations: usize,
        /// The last correction [m].
        correction: f64,
        /// The tolerance [m].
        tolerance: f64,
    },
    /// The state became NaN or infinite.
    #[error("non-finite state in subsystem (B) train–track at t = {time:.6} s (step {step})")]
    NonFinite {
        /// Simulated time [s].
        time: f64,
        /// Step number.
        step: u64,
    },
}

/// The constant part of subsystem (B): mesh, matrices, factorisations, vehicle model, geometry.
#[derive(Debug, Clone)]
pub struct TrainTrackModel {
    params: TrainTrackParams,
    mesh: TrackMesh,
    matrices: TrackMatrices,
    newmark: Newmark,
    effective: EffectiveSolver,
    /// The plain factor of `A`, for the solves restricted to the active region.
    factor: BandedLdlt,
    /// Distance [DOFs] beyond which the response of `A⁻¹` to a load is negligible: the band of
    /// `A⁻¹` plus the matrices' band (see [`active_region`](self#the-active-region)).
    margin: usize,
    inverse: InverseBand,
    /// `M·p_a + C·p_v`.
    history_product: BandPair,
    unit: UnitModel,
    /// `A_v⁻¹ = (a0·M_v + a1·C_v + K_v)⁻¹`.
    unit_effective_inv: DMatrix<f64>,
    /// `W_ik = a_iᵀ·A_v⁻¹·a_k`.
    unit_interface: DMatrix<f64>,
    geometry: TrainGeometry,
    /// The Hertz contact's constant part, with `WheelRailContact::Hertz`.
    hertz: Option<hertz::HertzModel>,
}

/// The state of subsystem (B) at one instant: plain data.
///
/// Vehicle quantities are stored flat, unit after unit: DOF `k` of unit `u` is at
/// `u·dofs + k`, wheelset `i` of unit `u` at `u·wheelsets + i`.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainTrackState {
    /// Step number.
    pub step: u64,
    /// Simulated time [s].
    pub time: f64,
    /// Beam DOFs (deflection positive downwards, rotation).
    pub q: Vec<f64>,
    /// Beam velocities.
    pub qd: Vec<f64>,
    /// Beam accelerations.
    pub qdd: Vec<f64>,
    /// Sprung DOFs of every unit (see [`vehicle`]), positive downwards.
    pub y: Vec<f64>,
    /// Their velocities.
    pub yd: Vec<f64>,
    /// Their accelerations.
    pub ydd: Vec<f64>,
    /// Wheel–rail contact force of every wheelset, compression positive [N].
    pub contact_force: Vec<f64>,
    /// Rail deflection under every wheelset (0 on rigid ground), positive downwards [m].
    pub wheel_deflection: Vec<f64>,
    /// The wheelsets' own state with Hertz contact (none in full contact).
    pub hertz: Option<hertz::HertzState>,
}

/// How the beam's equations are solved in a step (see the module documentation, "The active
/// region"). The two whole-beam solves are references: they differ from each other only in the
/// order of their arithmetic, which shows the rounding level any two exact solves agree to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BeamSolve {
    /// Only where the train and the beam's motion are, the rest exactly zero (the default).
    #[default]
    ActiveRegion,
    /// The whole beam by the LDLᵀ factor the active region's windows use.
    Whole,
    /// The whole beam as two interleaved halves and a separator ([`SplitLdlt`](crate::solver::SplitLdlt)).
    WholeSplit,
}

/// Subsystem (B): model and state. The model is shared (it never changes once built), so a
/// clone copies only the state.
#[derive(Debug, Clone)]
pub struct TrainTrack {
    model: Arc<TrainTrackModel>,
    state: TrainTrackState,
    scratch: Scratch,
    /// How the beam is solved each step.
    beam_solve: BeamSolve,
    /// External downward force on the roof at each pantograph's base point [N], applied in
    /// every step until changed ([`Self::set_roof_forces`]); empty: none (one-way coupling).
    roof_forces: Vec<f64>,
}

/// Per-step work buffers, kept so the hot loop does not allocate.
#[derive(Debug, Clone, Default)]
struct Scratch {
    /// Beam acceleration history `a0·q + a2·q' + a3·q''`, padded for [`BandPair`].
    pa: Vec<f64>,
    /// Beam velocity history `a1·q + a4·q' + a5·q''`, padded for [`BandPair`].
    pv: Vec<f64>,
    rhs: Vec<f64>,
    /// Vehicle right-hand sides `b_u`, flat.
    b: Vec<f64>,
    /// Vehicle velocity histories, flat.
    pv_y: Vec<f64>,
    /// `A_v⁻¹·b_u` before the contact forces are known, flat.
    y_free: Vec<f64>,
    /// Work vectors of one unit.
    tmp_a: Vec<f64>,
    tmp_b: Vec<f64>,
    wheels: Vec<ActiveWheel>,
    matrix: Vec<f64>,
    forces: Vec<f64>,
    t_mat: Vec<f64>,
    /// For each active wheel, the range of active wheels within reach through `A⁻¹`.
    near: Vec<(usize, usize)>,
    /// For each row of the interface matrix, its range of columns that may be non-zero.
    rows: Vec<(usize, usize)>,
    /// The beam DOFs outside of which `q`, `q'`, `q''` (and so the histories) are exactly
    /// zero; empty when `start >= end`.
    support: (usize, usize),
    /// The rows of the last solve: outside them `rhs` is zero.
    window: (usize, usize),
    /// The Hertz step's buffers.
    hertz: hertz::HertzScratch,
}

/// A wheelset on the section during one step.
#[derive(Debug, Clone, Copy)]
struct ActiveWheel {
    unit: usize,
    axle: usize,
    point: BeamPoint,
    /// `ℓ` on the element DOFs.
    ell: [f64; 4],
    /// `m` on the element DOFs.
    m: [f64; 4],
    /// `s_i − ℓᵀx₀`.
    s_minus: f64,
}

/// `out = a·x` for a dense square matrix and slices: each `out[r]` is the sum of `a[r][c]·x[c]`
/// in the order of `c` from zero, accumulated column by column (the matrix is column-major, so
/// the inner loop is unit-stride).
#[inline]
fn mat_vec(a: &DMatrix<f64>, x: &[f64], out: &mut [f64]) {
    let n = a.nrows();
    if n == 0 {
        return;
    }
    let out = &mut out[..n];
    out.fill(0.0);
    for (col, xc) in a.as_slice().chunks_exact(n).zip(&x[..n]) {
        for (o, v) in out.iter_mut().zip(col) {
            *o += v * xc;
        }
    }
}

/// `A⁻¹[dofs_i, dofs_j]·h_j`: the block of the inverse band between two beam points times the
/// second one's shape functions (the compliance of point i's DOFs to a unit force at point j;
/// zero outside the band). Four entries of a row are read at once when they all lie in the band.
#[inline]
fn compliance_block(inverse: &InverseBand, pi: &BeamPoint, pj: &BeamPoint) -> [f64; 4] {
    let mut g = [0.0; 4];
    let nj = &pj.shape.n;
    let cj = consecutive_dofs(&pj.dofs);
    for (r, gr) in g.iter_mut().enumerate() {
        let Some(dr) = pi.dofs[r] else { continue };
        if let Some(a) = cj.and_then(|c0| inverse.row4(dr, c0)) {
            for c in 0..4 {
                *gr += a[c] * nj[c];
            }
            continue;
        }
        for c in 0..4 {
            if let Some(dc) = pj.dofs[c] {
                *gr += inverse.get(dr, dc) * nj[c];
            }
        }
    }
    g
}

/// The numbers of sub- and super-diagonals of a banded system whose row i has its possibly
/// non-zero columns in `rows[i]`.
fn band_widths(rows: &[(usize, usize)]) -> (usize, usize) {
    rows.iter()
        .enumerate()
        .fold((0, 0), |(l, u), (i, r)| (l.max(i - r.0), u.max(r.1 - i)))
}

/// The four DOFs of a beam point when they are consecutive (an element away from the clamped
/// ends), the first of them.
#[inline]
fn consecutive_dofs(dofs: &[Option<usize>; 4]) -> Option<usize> {
    match *dofs {
        [Some(a), Some(b), Some(c), Some(d)] if b == a + 1 && c == a + 2 && d == a + 3 => Some(a),
        _ => None,
    }
}

use crate::solver::banded::dot;

#[inline]
fn local_dot(dofs: &[Option<usize>; 4], coef: &[f64; 4], v: &[f64]) -> f64 {
    let mut s = 0.0;
    for k in 0..4 {
        if let Some(d) = dofs[k] {
            s += coef[k] * v[d];
        }
    }
    s
}

impl TrainTrackModel {
    /// Builds the model of the paper's train of 10-DOF units.
    pub fn new(params: &TrainTrackParams) -> Result<Self, TrainTrackError> {
        let unit = UnitModel::ten_dof(&params.train.vehicle, params.train.suspension);
        Self::with_unit(params, unit)
    }

    /// Builds the model with another vehicle model (the verification cases: a moving force, a
    /// sprung mass); `params.train.vehicle.car_length` still spaces the units.
    pub fn with_unit(params: &TrainTrackParams, unit: UnitModel) -> Result<Self, TrainTrackError> {
        let mesh = TrackMesh::new(
            params.track.length,
            params.track.element_length,
            params.track.ends,
        );
        let matrices = beam::assemble(&params.track, &mesh);
        let newmark = Newmark::average_acceleration(params.dt);
        let a = matrices
            .mass
            .linear_combination(newmark.a0, &matrices.damping, newmark.a1)
            .linear_combination(1.0, &matrices.stiffness, 1.0);
        let factor = a.factor()?;
        let inverse = InverseBand::new(&a, &factor);
        let effective = EffectiveSolver::new(&a, &factor)?;
        let margin = inverse.half_width() + a.half_bandwidth() + 1;
        let history_product = BandPair::new(&matrices.mass, &matrices.damping);
        let unit_effective = newmark.a0 * &unit.mass + newmark.a1 * &unit.damping + &unit.stiffness;
        let unit_effective_inv = if unit.dofs() == 0 {
            DMatrix::zeros(0, 0)
        } else {
            unit_effective
                .try_inverse()
                .ok_or(TrainTrackError::SingularVehicle)?
        };
        let nw = unit.wheelsets();
        let unit_interface = DMatrix::from_fn(nw, nw, |i, k| {
            if unit.dofs() == 0 {
                0.0
            } else {
                unit.attach[i].dot(&(&unit_effective_inv * &unit.attach[k]))
            }
        });
        let geometry = TrainGeometry::new(&params.train, unit.axle_offsets.clone());
        let hertz = match params.train.wheel_rail {
            params::WheelRailContact::FullContact => None,
            params::WheelRailContact::Hertz(c) => Some(hertz::HertzModel::new(c, &unit, &newmark)?),
        };
        Ok(Self {
            params: params.clone(),
            mesh,
            matrices,
            newmark,
            effective,
            factor,
            margin,
            inverse,
            history_product,
            unit,
            unit_effective_inv,
            unit_interface,
            geometry,
            hertz,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &TrainTrackParams {
        &self.params
    }

    /// The mesh.
    pub fn mesh(&self) -> &TrackMesh {
        &self.mesh
    }

    /// The assembled track matrices.
    pub fn matrices(&self) -> &TrackMatrices {
        &self.matrices
    }

    /// The unit model.
    pub fn unit(&self) -> &UnitModel {
        &self.unit
    }

    /// Half-width of the band of `A⁻¹` kept for the interface.
    pub fn inverse_half_width(&self) -> usize {
        self.inverse.half_width()
    }

    /// Where the train is ([`TrainGeometry`]).
    pub fn geometry(&self) -> &TrainGeometry {
        &self.geometry
    }

    /// Position of the leading axle at time `t` [m].
    pub fn leading_axle(&self, t: f64) -> f64 {
        self.geometry.leading_axle(t)
    }

    /// Position of unit `u`'s body centre at time `t` [m].
    pub fn body_centre(&self, u: usize, t: f64) -> f64 {
        self.geometry.body_centre(u, t)
    }

    /// Position of pantograph `p`'s base at time `t` [m].
    pub fn pantograph_x(&self, p: usize, t: f64) -> f64 {
        self.geometry.pantograph_x(p, t)
    }

    /// The state at rest in static equilibrium at t = 0 (all dynamic displacements zero, the
    /// train on rigid ground behind the section entry).
    pub fn initial_state(&self) -> TrainTrackState {
        let n = self.mesh.dofs();
        let units = self.params.train.units;
        let nv = units * self.unit.dofs();
        let nw = units * self.unit.wheelsets();
        let mut state = TrainTrackState {
            step: 0,
            time: 0.0,
            q: vec![0.0; n],
            qd: vec![0.0; n],
            qdd: vec![0.0; n],
            y: vec![0.0; nv],
            yd: vec![0.0; nv],
            ydd: vec![0.0; nv],
            contact_force: vec![self.unit.static_load; nw],
            wheel_deflection: vec![0.0; nw],
            hertz: self
                .hertz
                .as_ref()
                .map(|h| hertz::HertzState::at_rest(nw, h.delta0)),
        };
        if self.hertz.is_some() && !self.params.track.profile.is_empty() {
            hertz::follow_profile_at_start(self, &mut state);
        }
        state
    }
}

impl TrainTrack {
    /// Builds subsystem (B) in static equilibrium at t = 0.
    pub fn new(params: &TrainTrackParams) -> Result<Self, TrainTrackError> {
        let model = TrainTrackModel::new(params)?;
        let state = model.initial_state();
        Ok(Self::from_parts(model, state))
    }

    /// Builds subsystem (B) from a model and a given state (e.g. a free-vibration test).
    pub fn from_parts(model: impl Into<Arc<TrainTrackModel>>, state: TrainTrackState) -> Self {
        let model = model.into();
        let pad = model.history_product.pad();
        let nm = model.newmark;
        let mut pa = vec![0.0; model.history_product.padded_len()];
        let mut pv = pa.clone();
        for (i, ((q, qd), qdd)) in state.q.iter().zip(&state.qd).zip(&state.qdd).enumerate() {
            pa[pad + i] = nm.acceleration_history(*q, *qd, *qdd);
            pv[pad + i] = nm.velocity_history(*q, *qd, *qdd);
        }
        let n = model.mesh.dofs();
        let units = model.params.train.units;
        let nd = model.unit.dofs();
        let wheels = units * model.unit.wheelsets();
        Self {
            scratch: Scratch {
                pa,
                pv,
                rhs: vec![0.0; n],
                b: vec![0.0; units * nd],
                pv_y: vec![0.0; units * nd],
                y_free: vec![0.0; units * nd],
                tmp_a: vec![0.0; nd],
                tmp_b: vec![0.0; nd],
                wheels: Vec::with_capacity(wheels),
                matrix: Vec::with_capacity(wheels * wheels),
                forces: Vec::with_capacity(wheels),
                t_mat: Vec::with_capacity(wheels * wheels),
                near: Vec::with_capacity(wheels),
                rows: Vec::with_capacity(wheels),
                support: nonzero_range(&[&state.q, &state.qd, &state.qdd]),
                window: (0, 0),
                hertz: hertz::HertzScratch::default(),
            },
            model,
            state,
            beam_solve: BeamSolve::ActiveRegion,
            roof_forces: Vec::new(),
        }
    }

    /// Sets the downward force [N] that each pantograph (in the order of
    /// `TrainParams::pantographs`) exerts on its car's roof at the base point, applied in the
    /// following steps as a load at their end time (two-way coupling: the force is that of the
    /// state of (A) one step earlier). On the 10-DOF unit a downward force F at the offset d
    /// from the body centre is the generalised force F on the bounce DOF and d·F on the pitch
    /// DOF (the base's downward displacement is `y₀ + d·y₁`, [`Self::base_motion`]). Extra
    /// entries are ignored, missing ones are zero.
    pub fn set_roof_forces(&mut self, forces: &[f64]) {
        self.roof_forces.clear();
        self.roof_forces.extend_from_slice(forces);
    }

    /// Chooses how the beam is solved ([`BeamSolve`]; the default is the active region).
    pub fn set_beam_solve(&mut self, solve: BeamSolve) {
        self.beam_solve = solve;
    }

    /// The beam DOFs `start..end` outside of which the beam's state is exactly zero (empty
    /// when the beam is at rest).
    pub fn support(&self) -> std::ops::Range<usize> {
        let (a, b) = self.scratch.support;
        a..b.max(a)
    }

    /// The beam DOFs of the elements from the last to the leading wheel on the section at time
    /// `t` (a superset of the wheels' own DOFs), if any wheel is on it. From the axle positions
    /// alone: the wheel loop of the step evaluates the shape functions.
    fn wheel_dofs(&self, t: f64) -> Option<(usize, usize)> {
        let m = &self.model;
        let offsets = &m.unit.axle_offsets;
        let (lead, last) = offsets
            .iter()
            .fold((f64::NEG_INFINITY, f64::INFINITY), |(a, b), &o| {
                (a.max(o), b.min(o))
            });
        let (mut front, mut rear) = (f64::NEG_INFINITY, f64::INFINITY);
        for u in 0..m.params.train.units {
            let xc = m.body_centre(u, t);
            front = front.max(xc + lead);
            rear = rear.min(xc + last);
        }
        let mesh = &m.mesh;
        // Some axle is on the section unless they all are before its start or past its end
        // (an axle exactly at an end stands on rigid ground; the superset may include it).
        if !(front > 0.0 && rear < mesh.length()) {
            return None;
        }
        let first = mesh
            .element_dofs(mesh.element_at(rear))
            .into_iter()
            .flatten()
            .min()?;
        let end = mesh
            .element_dofs(mesh.element_at(front))
            .into_iter()
            .flatten()
            .max()?;
        Some((first, end + 1))
    }

    /// The rows to solve in the step to time `t`, and whether by the split solve: the sources
    /// of the right-hand side (the support widened by the matrices' band, and the wheels)
    /// widened by the model's margin, or the whole beam by the split solve when that is most
    /// of it (two interleaved halves are then faster than one chain over the window); the
    /// whole beam for the reference solves.
    fn solve_window(&self, t: f64) -> (usize, usize, bool) {
        let m = &self.model;
        let n = self.state.q.len();
        match self.beam_solve {
            BeamSolve::Whole => return (0, n, false),
            BeamSolve::WholeSplit => return (0, n, true),
            BeamSolve::ActiveRegion => {}
        }
        let p = m.history_product.pad();
        let (s0, s1) = self.scratch.support;
        let mut src = (s0 < s1).then(|| (s0.saturating_sub(p), (s1 + p).min(n)));
        if let Some((w0, w1)) = self.wheel_dofs(t) {
            src = Some(src.map_or((w0, w1), |(a, b)| (a.min(w0), b.max(w1))));
        }
        let Some((a, b)) = src else {
            return (0, 0, false);
        };
        let (lo, hi) = (a.saturating_sub(m.margin), (b + m.margin).min(n));
        if 2 * (hi - lo) > n {
            (0, n, true)
        } else {
            (lo, hi, false)
        }
    }

    /// The model.
    pub fn model(&self) -> &TrainTrackModel {
        &self.model
    }

    /// The current state.
    pub fn state(&self) -> &TrainTrackState {
        &self.state
    }

    /// Advances one time step `t_n → t_n + dt`.
    pub fn step(&mut self) -> Result<(), TrainTrackError> {
        // Time from the step count, so it does not drift by repeated addition.
        let t1 = (self.state.step + 1) as f64 * self.model.newmark.dt;
        let (w0, w1, full) = self.solve_window(t1);
        // Hertz contact: the wheelsets free, their forces by Newton's method (hertz.rs).
        if self.model.hertz.is_some() {
            return self.step_hertz(t1, (w0, w1, full));
        }
        let m = &self.model;
        let nm = m.newmark;
        let s = &mut self.state;
        let sc = &mut self.scratch;
        let v = m.params.train.speed;
        let unit = &m.unit;
        let (nd, nwu) = (unit.dofs(), unit.wheelsets());
        let (k1, c1, mw) = (
            unit.primary_stiffness,
            unit.primary_damping,
            unit.wheelset_mass,
        );
        let kappa = k1 + nm.a1 * c1;
        let units = m.params.train.units;

        // The beam's right-hand side r_b = M·p_a + C·p_v (the histories p_a, p_v of the state
        // at t_n were written by the previous update).
        // Only on the solve window: outside it the right-hand side is zero (see the module
        // documentation, "The active region").
        let pad = m.history_product.pad();
        let n = s.q.len();
        sc.history_rhs(m, (w0, w1));
        let (beam_pa, beam_pv) = (&sc.pa[pad..pad + n], &sc.pv[pad..pad + n]);

        // Vehicles: b_u = M_v·p_a + C_v·p_v (the wheel drives are added below).
        for u in 0..units {
            let r = u * nd..(u + 1) * nd;
            for k in 0..nd {
                let i = u * nd + k;
                sc.tmp_a[k] = nm.acceleration_history(s.y[i], s.yd[i], s.ydd[i]);
                sc.pv_y[i] = nm.velocity_history(s.y[i], s.yd[i], s.ydd[i]);
            }
            mat_vec(&unit.mass, &sc.tmp_a, &mut sc.b[r.clone()]);
            mat_vec(&unit.damping, &sc.pv_y[r.clone()], &mut sc.tmp_b);
            for (bk, ck) in sc.b[r].iter_mut().zip(&sc.tmp_b) {
                *bk += ck;
            }
        }

        // Two-way coupling: the pantographs' forces on the roofs.
        for (mount, &f) in m.params.train.pantographs.iter().zip(&self.roof_forces) {
            let i = mount.unit * nd;
            sc.b[i] += f;
            sc.b[i + 1] += mount.offset_from_body_centre * f;
        }

        // Wheelsets on the section at t_{n+1}.
        sc.wheels.clear();
        let profile = &m.params.track.profile;
        for u in 0..units {
            let xc = m.body_centre(u, t1);
            for (axle, off) in unit.axle_offsets.iter().enumerate() {
                let x = xc + off;
                let Some(point) = m.mesh.point(x) else {
                    // Rail profile on the rigid ground: the wheel follows it, z = −r, z' = −v·r'
                    // (irregularity.rs).
                    if !profile.is_empty() {
                        let r = profile.at(x);
                        let drive = -(k1 * r.elevation + c1 * v * r.slope);
                        let vr = u * nd..(u + 1) * nd;
                        for (bk, ak) in sc.b[vr].iter_mut().zip(unit.attach[axle].iter()) {
                            *bk += ak * drive;
                        }
                    }
                    continue;
                };
                let sh = &point.shape;
                let mut ell = [0.0; 4];
                let mut mv = [0.0; 4];
                for k in 0..4 {
                    let acc = nm.a0 * sh.n[k] + 2.0 * v * nm.a1 * sh.dx[k] + v * v * sh.dxx[k];
                    let vel = nm.a1 * sh.n[k] + v * sh.dx[k];
                    mv[k] = k1 * sh.n[k] + c1 * vel;
                    ell[k] = mw * acc + mv[k];
                }
                let h_pa = local_dot(&point.dofs, &sh.n, beam_pa);
                let h_pv = local_dot(&point.dofs, &sh.n, beam_pv);
                let hx_pv = local_dot(&point.dofs, &sh.dx, beam_pv);
                let a_i = unit.attach[axle].as_slice();
                let vr = u * nd..(u + 1) * nd;
                let s_i = unit.static_load + mw * (h_pa + 2.0 * v * hx_pv) + c1 * h_pv
                    - c1 * dot(a_i, &sc.pv_y[vr.clone()]);
                // x₀ = A⁻¹·r_b on the element DOFs.
                let mut x0 = [0.0; 4];
                for k in 0..4 {
                    if let Some(d) = point.dofs[k] {
                        x0[k] = m.inverse.row_dot(d, &sc.rhs);
                    }
                }
                let ell_x0: f64 = (0..4).map(|k| ell[k] * x0[k]).sum();
                let m_x0: f64 = (0..4).map(|k| mv[k] * x0[k]).sum();
                let drive = m_x0 - c1 * h_pv;
                // Rail profile: the wheel follows the rail plus the profile, z = hᵀq − r, with
                // the convective terms −v·r' and −v²·r'' (irregularity.rs).
                let (s_i, drive) = if profile.is_empty() {
                    (s_i, drive)
                } else {
                    let r = profile.at(x);
                    let follow = k1 * r.elevation + c1 * v * r.slope;
                    (s_i + mw * v * v * r.curvature + follow, drive - follow)
                };
                for (bk, ak) in sc.b[vr].iter_mut().zip(a_i) {
                    *bk += ak * drive;
                }
                sc.wheels.push(ActiveWheel {
                    unit: u,
                    axle,
                    point,
                    ell,
                    m: mv,
                    s_minus: s_i - ell_x0,
                });
            }
        }
        for u in 0..units {
            let r = u * nd..(u + 1) * nd;
            mat_vec(&m.unit_effective_inv, &sc.b[r.clone()], &mut sc.y_free[r]);
        }

        // The interface system (I + S − κ·W·T)·N = s − ℓᵀx₀ + κ·a_iᵀ·A_v⁻¹·b_u. The wheels are
        // listed front to back, so the ones within reach of each other through A⁻¹ form a
        // contiguous range, and the system is banded in that order.
        let na = sc.wheels.len();
        sc.matrix.clear();
        sc.matrix.resize(na * na, 0.0);
        sc.t_mat.clear();
        sc.t_mat.resize(na * na, 0.0);
        sc.forces.clear();
        for wi in &sc.wheels {
            let vr = wi.unit * nd..(wi.unit + 1) * nd;
            let a_y = dot(unit.attach[wi.axle].as_slice(), &sc.y_free[vr]);
            sc.forces.push(wi.s_minus + kappa * a_y);
        }
        let reach = m.inverse.half_width() + 4;
        let near = |a: &ActiveWheel, b: &ActiveWheel| {
            2 * a.point.element.abs_diff(b.point.element) <= reach
        };
        sc.near.clear();
        let mut lo = 0;
        for (i, wi) in sc.wheels.iter().enumerate() {
            while !near(&sc.wheels[lo], wi) {
                lo += 1;
            }
            let mut hi = i;
            while hi + 1 < na && near(&sc.wheels[hi + 1], wi) {
                hi += 1;
            }
            sc.near.push((lo, hi));
        }
        for (i, wi) in sc.wheels.iter().enumerate() {
            let (lo, hi) = sc.near[i];
            for j in lo..=hi {
                let wj = &sc.wheels[j];
                let g = compliance_block(&m.inverse, &wi.point, &wj.point);
                sc.matrix[i * na + j] += (0..4).map(|k| wi.ell[k] * g[k]).sum::<f64>();
                sc.t_mat[i * na + j] = (0..4).map(|k| wi.m[k] * g[k]).sum();
            }
            sc.matrix[i * na + i] += 1.0;
        }
        // − κ·Σ_{k ∈ unit(i)} W_ik·T_kj; the wheels of a unit are contiguous in the list.
        sc.rows.clear();
        sc.rows.extend(sc.near.iter().copied());
        if nd > 0 {
            let mut start = 0;
            while start < na {
                let u = sc.wheels[start].unit;
                let end = start
                    + sc.wheels[start..]
                        .iter()
                        .take_while(|w| w.unit == u)
                        .count();
                for i in start..end {
                    for k in start..end {
                        let w_ik = kappa * m.unit_interface[(sc.wheels[i].axle, sc.wheels[k].axle)];
                        let (lo, hi) = sc.near[k];
                        for jj in lo..=hi {
                            sc.matrix[i * na + jj] -= w_ik * sc.t_mat[k * na + jj];
                        }
                        sc.rows[i] = (sc.rows[i].0.min(lo), sc.rows[i].1.max(hi));
                    }
                }
                start = end;
            }
        }
        let (lower, upper) = band_widths(&sc.rows);
        if !solve_banded_in_place(&mut sc.matrix, &mut sc.forces, na, lower, upper) {
            return Err(TrainTrackError::SingularInterface { time: t1 });
        }

        // Vehicles: y_u = A_v⁻¹·(b_u + Σ_{k∈u} a_k·Σ_j T_kj·N_j).
        for (k, wk) in sc.wheels.iter().enumerate() {
            let (lo, hi) = sc.near[k];
            let tn = dot(&sc.t_mat[k * na + lo..=k * na + hi], &sc.forces[lo..=hi]);
            let vr = wk.unit * nd..(wk.unit + 1) * nd;
            for (bk, ak) in sc.b[vr].iter_mut().zip(unit.attach[wk.axle].iter()) {
                *bk += ak * tn;
            }
        }

        // Beam: A·q = r_b + Σ h_i·N_i.
        for (w, n) in sc.wheels.iter().zip(&sc.forces) {
            for k in 0..4 {
                if let Some(d) = w.point.dofs[k] {
                    sc.rhs[d] += w.point.shape.n[k] * n;
                }
            }
        }
        let mut sum = finish_beam(
            m,
            self.beam_solve,
            (w0, w1, full),
            [&mut s.q, &mut s.qd, &mut s.qdd],
            sc.beam(),
        );
        for u in 0..units {
            let r = u * nd..(u + 1) * nd;
            mat_vec(&m.unit_effective_inv, &sc.b[r.clone()], &mut sc.tmp_a);
            for (k, i) in r.enumerate() {
                let (v1, a1) = nm.update(s.y[i], s.yd[i], s.ydd[i], sc.tmp_a[k]);
                s.y[i] = sc.tmp_a[k];
                s.yd[i] = v1;
                s.ydd[i] = a1;
                sum += a1;
            }
        }
        s.time = t1;
        s.step += 1;

        // Contact forces and deflections of every wheelset at t_{n+1}.
        for u in 0..units {
            let vr = u * nd..(u + 1) * nd;
            for axle in 0..nwu {
                let a_i = unit.attach[axle].as_slice();
                s.contact_force[u * nwu + axle] = unit.static_load
                    + k1 * dot(a_i, &s.y[vr.clone()])
                    + c1 * dot(a_i, &s.yd[vr.clone()]);
                if !profile.is_empty() {
                    let x = m.body_centre(u, t1) + unit.axle_offsets[axle];
                    let r = profile.at(x);
                    s.contact_force[u * nwu + axle] +=
                        mw * v * v * r.curvature + k1 * r.elevation + c1 * v * r.slope;
                }
                s.wheel_deflection[u * nwu + axle] = 0.0;
            }
        }
        for (w, n) in sc.wheels.iter().zip(&sc.forces) {
            s.contact_force[w.unit * nwu + w.axle] = *n;
            s.wheel_deflection[w.unit * nwu + w.axle] =
                local_dot(&w.point.dofs, &w.point.shape.n, &s.q);
            sum += n;
        }
        if !sum.is_finite() {
            return Err(TrainTrackError::NonFinite {
                time: s.time,
                step: s.step,
            });
        }
        Ok(())
    }

    /// Vertical motion of pantograph base `p`, positive upwards (body bounce plus pitch times
    /// the lever arm; the 10-DOF unit's DOFs 0 and 1).
    pub fn base_motion(&self, p: usize) -> BaseMotion {
        let mount = &self.model.params.train.pantographs[p];
        let d = mount.offset_from_body_centre;
        let i = mount.unit * self.model.unit.dofs();
        let s = &self.state;
        // `0 − x`, not `−x`: the same value, but +0 at rest (the sprung DOFs are positive
        // downwards), not −0.
        BaseMotion {
            displacement: 0.0 - (s.y[i] + d * s.y[i + 1]),
            velocity: 0.0 - (s.yd[i] + d * s.yd[i + 1]),
            acceleration: 0.0 - (s.ydd[i] + d * s.ydd[i + 1]),
        }
    }

    /// The wheel–rail contacts of unit `u`.
    pub fn wheel_rail(&self, u: usize) -> Vec<WheelRail> {
        let xc = self.model.body_centre(u, self.state.time);
        let nw = self.model.unit.wheelsets();
        (0..nw)
            .map(|axle| WheelRail {
                unit: u,
                axle,
                x: xc + self.model.unit.axle_offsets[axle],
                contact_force: self.state.contact_force[u * nw + axle],
                rail_deflection: self.state.wheel_deflection[u * nw + axle],
            })
            .collect()
    }

    /// Rail deflection at every node (positive downwards), supported ends included.
    pub fn rail_deflection(&self) -> Vec<f64> {
        let mesh = &self.model.mesh;
        (0..mesh.nodes())
            .map(|i| mesh.deflection_dof(i).map_or(0.0, |d| self.state.q[d]))
            .collect()
    }

    /// Rail deflection at `x` [m] (positive downwards; 0 off the section).
    pub fn deflection_at(&self, x: f64) -> f64 {
        self.model
            .mesh
            .point(x)
            .map_or(0.0, |p| local_dot(&p.dofs, &p.shape.n, &self.state.q))
    }

    /// The poses of every 10-DOF unit (upward positive, see [`output`]).
    pub fn unit_poses(&self) -> Vec<UnitPose> {
        let s = &self.state;
        let (nd, nw) = (self.model.unit.dofs(), self.model.unit.wheelsets());
        if nd != vehicle::SPRUNG_DOFS || nw != vehicle::WHEELSETS {
            return Vec::new();
        }
        (0..self.model.params.train.units)
            .map(|u| {
                let y = &s.y[u * nd..(u + 1) * nd];
                // The wheelsets follow the rail in full contact; with Hertz contact they are
                // free.
                // free. In full contact the wheel also follows the rail's profile.
                let xc = self.model.body_centre(u, s.time);
                let profile = &self.model.params.track.profile;
                let bounce = |a: usize| match &s.hertz {
                    Some(h) => -h.z[u * nw + a],
                    None if profile.is_empty() => -s.wheel_deflection[u * nw + a],
                    None => {
                        let x = xc + self.model.unit.axle_offsets[a];
                        profile.at(x).elevation - s.wheel_deflection[u * nw + a]
                    }
                };
                UnitPose {
                    x: xc,
                    body_bounce: -y[0],
                    body_pitch: y[1],
                    bogie_bounce: [-y[2], -y[4]],
                    bogie_pitch: [y[3], y[5]],
                    wheelset_bounce: [bounce(0), bounce(1), bounce(2), bounce(3)],
                }
            })
            .collect()
    }

    /// A spatial snapshot of the current state.
    pub fn snapshot(&self) -> TrackSnapshot {
        TrackSnapshot {
            rail_deflection: self.rail_deflection(),
            units: self.unit_poses(),
        }
    }
}

/// Magnitude, relative to the largest of the same quantity on the beam, below which the
/// displacements, velocities and accelerations at the ends of the active region are set to
/// zero (see the module documentation, "The active region").
pub const ACTIVE_TRUNCATION: f64 = 1e-18;

/// The beam's part of a step once the right-hand side on the window holds the wheel forces
/// (both contact models): the solve, the Newmark update with the histories of the new state for
/// the next step (outside the window the state is zero and stays zero) and, for the active
/// region, the trimmed support. Returns the sum of every new beam velocity and acceleration,
/// which checks the whole beam state, the separator of the split solve included (a NaN there
/// need not reach the halves); a NaN in a displacement reaches both.
fn finish_beam(
    m: &TrainTrackModel,
    beam_solve: BeamSolve,
    (w0, w1, full): (usize, usize, bool),
    [q, qd, qdd]: [&mut Vec<f64>; 3],
    beam: BeamScratch,
) -> f64 {
    let BeamScratch {
        rhs,
        pa,
        pv,
        support,
    } = beam;
    let pad = m.history_product.pad();
    let n = q.len();
    if full {
        m.effective.solve_in_place(rhs);
    } else {
        m.factor.solve_window_in_place(w0, &mut rhs[w0..w1]);
    }
    m.newmark.update_vector(
        &mut q[w0..w1],
        &mut qd[w0..w1],
        &mut qdd[w0..w1],
        &rhs[w0..w1],
        &mut pa[pad + w0..pad + w1],
        &mut pv[pad + w0..pad + w1],
    );
    let sum = kernels::sum(&qd[w0..w1]) + kernels::sum(&qdd[w0..w1]);
    if beam_solve == BeamSolve::ActiveRegion {
        *support = trim_support(
            (w0, w1),
            [q, qd, qdd],
            [&mut pa[pad..pad + n], &mut pv[pad..pad + n]],
        );
    }
    sum
}

/// The scratch vectors of [`finish_beam`], borrowed apart from the others of [`Scratch`].
struct BeamScratch<'a> {
    rhs: &'a mut [f64],
    pa: &'a mut [f64],
    pv: &'a mut [f64],
    support: &'a mut (usize, usize),
}

impl Scratch {
    /// The beam's right-hand side of a step on the window `w0..w1`, `r_b = M·p_a + C·p_v` (the
    /// histories of the state at t_n); the rows of the old window outside the new one are
    /// cleared (the product writes every row of the new one), so `rhs` is zero outside it.
    fn history_rhs(&mut self, m: &TrainTrackModel, (w0, w1): (usize, usize)) {
        let (old0, old1) = self.window;
        self.rhs[old0..old1.min(w0).max(old0)].fill(0.0);
        self.rhs[old0.max(w1).min(old1)..old1].fill(0.0);
        self.window = (w0, w1);
        m.history_product
            .apply_rows(&self.pa, &self.pv, &mut self.rhs, w0..w1);
    }

    fn beam(&mut self) -> BeamScratch<'_> {
        BeamScratch {
            rhs: &mut self.rhs,
            pa: &mut self.pa,
            pv: &mut self.pv,
            support: &mut self.support,
        }
    }
}

/// The first and one past the last index of `range` where `live` holds (an empty range at
/// `range.start` if nowhere).
fn live_range(range: std::ops::Range<usize>, live: impl Fn(usize) -> bool) -> (usize, usize) {
    match range.clone().find(|&i| live(i)) {
        Some(a) => (
            a,
            (a..range.end).rev().find(|&i| live(i)).map_or(a, |b| b + 1),
        ),
        None => (range.start, range.start),
    }
}

/// The range of indices outside of which every vector of `vs` is zero.
fn nonzero_range(vs: &[&Vec<f64>]) -> (usize, usize) {
    let n = vs.first().map_or(0, |v| v.len());
    let (a, b) = live_range(0..n, |i| vs.iter().any(|v| v[i] != 0.0));
    if a < b {
        (a, b)
    } else {
        (0, 0)
    }
}

/// The new support of the beam's state after a solve on `window`: the state is zero outside
/// the window; at its ends, the values below [`ACTIVE_TRUNCATION`] of the largest of the same
/// quantity (all three negligible) are set to zero, together with their histories. Returns the
/// range outside of which the state is now exactly zero.
fn trim_support(
    (w0, w1): (usize, usize),
    state: [&mut Vec<f64>; 3],
    histories: [&mut [f64]; 2],
) -> (usize, usize) {
    let mut limit = [0.0f64; 3];
    for (l, v) in limit.iter_mut().zip(&state) {
        *l = kernels::max_abs(&v[w0..w1]) * ACTIVE_TRUNCATION;
    }
    let (s0, s1) = live_range(w0..w1, |i| {
        state.iter().zip(&limit).any(|(v, &l)| v[i].abs() > l)
    });
    for v in state {
        v[w0..s0].fill(0.0);
        v[s1..w1].fill(0.0);
    }
    for h in histories {
        h[w0..s0].fill(0.0);
        h[s1..w1].fill(0.0);
    }
    if s0 < s1 {
        (s0, s1)
    } else {
        (0, 0)
    }
}

/// Solves the row-major `n × n` system in place by Gaussian elimination with partial pivoting
/// for a band matrix of `lower` sub- and `upper` super-diagonals (LAPACK's `gbsv` scheme: row
/// interchanges widen the upper band to `lower + upper`). Hand-written because it runs on
/// preallocated buffers every step (at most four wheelsets per unit, a few dozen unknowns),
/// where a library call's allocation would dominate. Returns false if the matrix is singular.
fn solve_banded_in_place(
    a: &mut [f64],
    b: &mut [f64],
    n: usize,
    lower: usize,
    upper: usize,
) -> bool {
    let width = lower + upper;
    for col in 0..n {
        let rows = (col + lower + 1).min(n);
        let cols = (col + width + 1).min(n);
        let (mut piv, mut best) = (col, a[col * n + col].abs());
        for r in col + 1..rows {
            let v = a[r * n + col].abs();
            if v > best {
                (piv, best) = (r, v);
            }
        }
        if !(best > 0.0 && best.is_finite()) {
            return false;
        }
        if piv != col {
            for c in col..cols {
                a.swap(col * n + c, piv * n + c);
            }
            b.swap(col, piv);
        }
        let inv = 1.0 / a[col * n + col];
        for r in col + 1..rows {
            let f = a[r * n + col] * inv;
            if f == 0.0 {
                continue;
            }
            for c in col + 1..cols {
                a[r * n + c] -= f * a[col * n + c];
            }
            b[r] -= f * b[col];
        }
    }
    for r in (0..n).rev() {
        let cols = (r + width + 1).min(n);
        let mut s = b[r];
        for c in r + 1..cols {
            s -= a[r * n + c] * b[c];
        }
        b[r] = s / a[r * n + r];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn banded_solve_with_pivoting_solves_a_band_system() {
        // A tridiagonal system whose first pivot is zero forces a row interchange.
        let n = 6;
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            a[i * n + i] = if i == 0 { 0.0 } else { 4.0 };
            if i + 1 < n {
                a[i * n + i + 1] = 1.0 + i as f64;
                a[(i + 1) * n + i] = 2.0;
            }
        }
        let x: Vec<f64> = (0..n).map(|i| i as f64 - 2.5).collect();
        let mut b: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| a[i * n + j] * x[j]).sum())
            .collect();
        let mut work = a.clone();
        assert!(solve_banded_in_place(&mut work, &mut b, n, 1, 1));
        for (u, v) in b.iter().zip(&x) {
            assert!((u - v).abs() < 1e-12, "{u} vs {v}");
        }
    }
}
