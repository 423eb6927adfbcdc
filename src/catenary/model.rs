//! The catenary–pantographs model: built once, then stepped by Newmark's average-acceleration
//! method (γ = ½, β = ¼) with the dropper iteration.
//!
//! **How a step stays cheap.** The linear part of
//! `B q̈ + C q̇ + [K_const + K^_const − (1−κ)K^_dc(q) + K~(t)] q = f(t)` — wires, steady arms and
//! all droppers taut — is constant, so it is diagonalised once: `Φᵀ B Φ = I`,
//! `Φᵀ (K_const + K^_const) Φ = diag(ω²)`, `C` modal with ratio ζ. In modal coordinates η the
//! Newmark effective matrix of the catenary is diagonal. What changes in time is low rank:
//! every moving contact spring (rank 1, coupling a pantograph head to the wire) and every slack
//! dropper (rank 1, stiffness `−(1−κ)k`). The system is solved by the Sherman–Morrison–Woodbury
//! formula with an r×r capacitance matrix, r = contacts + slack droppers. A step costs
//! O(N·(n_droppers + r)): the modal vectors of the droppers are stored, those of the moving
//! contact point are interpolated (4-point Lagrange) from a table over a fine grid.
//!
//! **Droppers.** Total force `N = N₀ + k·Δ` (Δ = w_m − w_c at the dropper, N₀ the static
//! pre-tension) while `N ≥ 0`, `κ·(N₀ + k·Δ)` otherwise (continuous). A slack dropper therefore
//! changes the taut equations by the stiffness `−(1−κ)k e eᵀ` and the force `+(1−κ)N₀ e`. Each
//! step starts from the previous step's set of slack droppers, solves, re-judges every dropper
//! on its total force and repeats until the set is unchanged.
//!
//! **Contact.** `F = F₀ + k_s(y_h − z_s(x_c) − w_c)`, with `z_s` the contact wire's static
//! profile at the contact point (0 with `static_profile = false`); `F ≤ 0` is a loss of contact.
//! The massless spring's potential depends on time only through the prescribed `x_c = x₀ + vt`,
//! so the profile enters the equations as the known force pair `∓k_s z_s(x_c)` on the wire and
//! the head, with no velocity terms (docs/model.md §3.4). With the unilateral option the spring
//! lets go while `F < 0` (same iteration as the droppers).

use std::sync::Arc;

use nalgebra::DMatrix;

use super::fe::damping::HeldForce;
use super::fe::{FeWires, FreeResponse, NodalRow};
use super::output::{CatenaryStep, PantographState};
use super::pantograph::PantographMatrices;
use super::params::{CatenaryParams, DropperCheck, PantographPlacement, MAX_PANTOGRAPH_MASSES};
use super::points::WireName;
use super::ritz::wires::{modal_rows_of, RitzWires};
use super::ritz::RitzBasis;
use super::statics::CatenaryStatics;
use super::CatenaryError;
use crate::coupling::BaseMotion;
use crate::solver::dense;
use crate::solver::kernels::{self, axpy, dot};
use crate::solver::Newmark;

mod line;
use super::output::WireContact;
use line::LineScratch;
pub(crate) use line::{LineModel, LineSection};

/// Largest number of pantographs on one catenary (the step keeps their unknowns in fixed-size
/// arrays; the paper's trains carry one or two).
pub const MAX_PANTOGRAPHS: usize = 2;
/// Largest number of pantograph DOFs on one catenary (every pantograph a chain of the most
/// masses).
const MAX_PANTOGRAPH_DOFS: usize = MAX_PANTOGRAPHS * MAX_PANTOGRAPH_MASSES;
/// Maximum number of dropper-state iterations per step.
pub const MAX_ITERATIONS: usize = 50;
pub use super::ritz::wires::{memory_estimate, TABLE_REFINEMENT};

/// The constant part of subsystem (A): parameters, statics and the wire dynamics of the chosen
/// method (the Ritz model's modal decomposition and tables, or the FE model's banded matrices
/// and factor), for one time step. Built once and never changed: several runs (and threads)
/// share it behind an [`Arc`].
#[derive(Debug, Clone)]
pub struct CatenaryModel {
    params: CatenaryParams,
    statics: CatenaryStatics,
    dt: f64,
    /// Number of coordinates: modes (Ritz) or nodal coordinates (FE).
    n: usize,
    n0: Vec<f64>,
    kdrop: Vec<f64>,
    wires: Wires,
}

/// The method-specific wire dynamics of a [`CatenaryModel`].
#[derive(Debug, Clone)]
enum Wires {
    Ritz(Box<RitzWires>),
    Fe(Box<FeWires>),
    /// A line of two or more FE sections (`line`).
    Line(Box<LineModel>),
}

/// The state of subsystem (A) at one instant: plain data.
#[derive(Debug, Clone, PartialEq)]
pub struct CatenaryState {
    /// Simulated time [s].
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Modal coordinates η (q = Φη).
    pub eta: Vec<f64>,
    /// Their velocities.
    pub etad: Vec<f64>,
    /// Their accelerations.
    pub etadd: Vec<f64>,
    /// Pantograph DOFs (the masses of each pantograph's chain, head first, pantograph after
    /// pantograph), upward [m].
    pub y: Vec<f64>,
    /// Their velocities.
    pub yd: Vec<f64>,
    /// Their accelerations.
    pub ydd: Vec<f64>,
    /// Which droppers are slack.
    pub slack: Vec<bool>,
    /// Which contact springs have let go (unilateral contact only).
    pub lost: Vec<bool>,
    /// Dynamic elongation of each dropper when it was last judged [m].
    pub delta: Vec<f64>,
    /// A line's contacts: whether pantograph p's head is off section s's contact wire (index
    /// `p·sections + s`; empty for one section).
    pub wire_lost: Vec<bool>,
    /// The pantographs after the last step (or at t = 0).
    pub last: Vec<PantographState>,
}

/// Per-step work buffers, kept so the hot loop does not allocate.
#[derive(Debug, Clone, Default)]
struct Scratch {
    g: Vec<Vec<f64>>,
    gd: Vec<Vec<f64>>,
    /// History part of the next step's modal right-hand side (a function of the state,
    /// written by each Newmark update).
    rw: Vec<f64>,
    /// For each judged dropper of the step (in the order of `check`): `(D⁻¹h_d)·r` and
    /// `(D⁻¹h_d)·g_p` for each pantograph on the wire.
    judged: Vec<[f64; 1 + MAX_PANTOGRAPHS]>,
    check: Vec<usize>,
    mark: Vec<bool>,
    /// FE: the contact rows of the step's pantographs on the wire.
    rows: [NodalRow; MAX_PANTOGRAPHS],
    /// FE: the histories `a0·q + a2·q̇ + a3·q̈` and `a1·q + a4·q̇ + a5·q̈` of the state, padded
    /// for [`crate::solver::BandPair`] (written by each Newmark update).
    pa: Vec<f64>,
    pv: Vec<f64>,
    /// FE, band damping: the force held between its computations (docs/model.md §3.8).
    held: HeldForce,
    /// A line's per-section buffers.
    line: Option<Box<LineScratch>>,
}

#[derive(Debug, Clone)]
struct Pantograph {
    placement: PantographPlacement,
    mats: PantographMatrices,
    ainv: [[f64; MAX_PANTOGRAPH_MASSES]; MAX_PANTOGRAPH_MASSES],
    /// Its first DOF in the state's pantograph vectors.
    offset: usize,
    /// Its static uplift at the run's speed, `F₀(v)` [N].
    f0: f64,
}

/// Subsystem (A) in a run: the shared model, the pantographs running along it at one speed,
/// the state and the scratch space. A clone copies the state, not the model.
#[derive(Debug, Clone)]
pub struct CatenaryPantographs {
    model: Arc<CatenaryModel>,
    pantographs: Vec<Pantograph>,
    speed: f64,
    state: CatenaryState,
    scratch: Scratch,
}

fn check(
    name: &'static str,
    value: f64,
    ok: bool,
    allowed: &'static str,
) -> Result<(), CatenaryError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(CatenaryError::OutOfRange {
            name,
            value,
            allowed,
        })
    }
}

impl CatenaryModel {
    /// Builds the model: statics, Ritz matrices, the modal decomposition and the tables, for
    /// the time step `dt` [s] (the Newmark constants enter the modal effective matrix). It
    /// depends neither on the speed nor on the pantographs, so one model serves every run with
    /// the same catenary and time step ([`CatenaryPantographs::with_model`]).
    pub fn new(params: &CatenaryParams, dt: f64) -> Result<Self, CatenaryError> {
        validate_model(params, dt)?;
        if params.line.len() >= 2 {
            let fe = params.fe().expect("a line is FE (validated)");
            let line = LineModel::new(&params.line, fe, dt)?;
            let n0 = line
                .sections
                .iter()
                .flat_map(|s| s.layout.statics.dropper_tension.iter().copied())
                .collect::<Vec<_>>();
            return Ok(Self {
                params: params.clone(),
                kdrop: line
                    .sections
                    .iter()
                    .flat_map(|s| vec![s.geometry.dropper_stiffness; s.statics.dropper_x.len()])
                    .collect(),
                n0,
                statics: line.sections[0].statics.clone(),
                dt,
                n: line.dofs(),
                wires: Wires::Line(Box::new(line)),
            });
        }
        let section = match params.line.first() {
            Some(s) => s.clone(),
            None => super::section::SectionGeometry::from_params(params),
        };
        let statics = CatenaryStatics::from_section(&section);
        if let Some(fe) = params.fe() {
            let wires = FeWires::new(&section, &statics, fe, dt)?;
            return Ok(Self {
                params: params.clone(),
                n0: wires.statics.dropper_tension.clone(),
                // The droppers hang on nodes of both wires: no residual flexibility in series.
                kdrop: vec![section.dropper_stiffness; statics.dropper_x.len()],
                statics,
                dt,
                n: wires.dofs(),
                wires: Wires::Fe(Box::new(wires)),
            });
        }
        let (ritz, n, kdrop) = RitzWires::new(params, &statics, dt)?;
        Ok(Self {
            params: params.clone(),
            n0: statics.dropper_tension.clone(),
            kdrop,
            statics,
            dt,
            n,
            wires: Wires::Ritz(Box::new(ritz)),
        })
    }

    fn ritz(&self) -> Option<&RitzWires> {
        match &self.wires {
            Wires::Ritz(r) => Some(r),
            _ => None,
        }
    }

    /// The FE wires, when the model is a finite-element one of one section.
    pub fn fe(&self) -> Option<&FeWires> {
        match &self.wires {
            Wires::Fe(f) => Some(f),
            _ => None,
        }
    }

    /// The sections of a line (two or more; `None` for one section).
    pub(crate) fn line(&self) -> Option<&LineModel> {
        match &self.wires {
            Wires::Line(l) => Some(l),
            _ => None,
        }
    }

    /// Whether the catenary is symmetric about the section's centre, so that its modes were
    /// computed as symmetric and antisymmetric ones separately (docs/model.md §3.5; false for
    /// the FE model, which has no modes).
    pub fn mirror_symmetric(&self) -> bool {
        self.ritz().is_some_and(|r| !r.parity.is_empty())
    }

    /// Whether x lies on the section, between its ends (0 ≤ x ≤ L for the section of the
    /// `[catenary]` keys); on a line, whether a section's contact wire spans x.
    pub fn on_wire(&self, x: f64) -> bool {
        match &self.wires {
            Wires::Line(l) => l.section_at(x).is_some(),
            _ => {
                let s = &self.statics.supports;
                (s[0]..=s[s.len() - 1]).contains(&x)
            }
        }
    }

    /// The contact wire's static height at x that the contact is measured against [m]: the
    /// static profile ([`CatenaryStatics::contact_wire_height`]) with `static_profile`, else 0
    /// (the level wire).
    pub fn contact_reference_height(&self, x: f64) -> f64 {
        if let Wires::Line(l) = &self.wires {
            return l
                .section_at(x)
                .map_or(0.0, |s| s.statics.contact_wire_height(x));
        }
        if self.params.static_profile {
            self.statics.contact_wire_height(x)
        } else {
            0.0
        }
    }

    pub(crate) fn newmark_constants(&self) -> Newmark {
        Newmark::average_acceleration(self.dt)
    }

    /// Time step [s].
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The parameters the model was built from.
    pub fn params(&self) -> &CatenaryParams {
        &self.params
    }

    /// The static state (dropper pre-tensions, messenger sag, geometry).
    pub fn statics(&self) -> &CatenaryStatics {
        &self.statics
    }

    /// The Ritz basis (none for the FE model).
    pub fn basis(&self) -> Option<&RitzBasis> {
        self.ritz().map(|r| &r.basis)
    }

    /// Number of coordinates of the catenary: modes of the Ritz model, nodal coordinates of
    /// the FE model.
    pub fn dofs(&self) -> usize {
        self.n
    }

    /// Natural frequencies of the linear catenary (taut droppers) [Hz], ascending: the Ritz
    /// model's modes; `None` for the FE model, which is never diagonalised.
    pub fn natural_frequencies(&self) -> Option<Vec<f64>> {
        let r = self.ritz()?;
        let mut f: Vec<f64> = r
            .omega
            .iter()
            .map(|w| w / (2.0 * std::f64::consts::PI))
            .collect();
        f.sort_by(f64::total_cmp);
        Some(f)
    }

    /// Modal damping ratios, in the order of the modes (`None` for the FE model: its damping
    /// is a matrix, docs/model.md §3.8).
    pub fn damping_ratios(&self) -> Option<&[f64]> {
        self.ritz().map(|r| &r.zeta[..])
    }

    /// The sections' statics: the one section's, or every section of a line in its order.
    pub fn section_statics(&self) -> Vec<&CatenaryStatics> {
        match &self.wires {
            Wires::Line(l) => l.sections.iter().map(|s| &s.statics).collect(),
            _ => vec![&self.statics],
        }
    }

    /// The steady arms' positions [m], section after section (a line's overlap has two at each
    /// of its supports, one per contact wire).
    pub fn steady_arm_x(&self) -> Vec<f64> {
        self.section_statics()
            .into_iter()
            .flat_map(|s| s.steady_arm_x.iter().copied())
            .collect()
    }

    /// Every dropper, section after section: its position and the contact wire's static height
    /// there [m] (the order of [`Self::dropper_pretensions`]).
    pub fn droppers(&self) -> Vec<(f64, f64)> {
        self.section_statics()
            .into_iter()
            .flat_map(|s| {
                s.dropper_x
                    .iter()
                    .copied()
                    .zip(s.dropper_contact_height.iter().copied())
            })
            .collect()
    }

    /// The supports of every section, ascending, each once [m].
    pub fn supports(&self) -> Vec<f64> {
        let mut x: Vec<f64> = self
            .section_statics()
            .into_iter()
            .flat_map(|s| s.supports.iter().copied())
            .collect();
        x.sort_by(f64::total_cmp);
        x.dedup();
        x
    }

    /// The messenger's static height at x above the registration height [m] (a line: of the
    /// first section spanning x; 0 off the line).
    pub fn messenger_static_height(&self, x: f64) -> f64 {
        match &self.wires {
            Wires::Line(l) => l
                .section_at(x)
                .map_or(0.0, |s| s.statics.messenger_height(x)),
            _ => self.statics.messenger_height(x),
        }
    }

    /// The static heights of every dropper's ends, `(messenger, contact wire)` [m], and the
    /// rows that read the wires' displacements there (each dropper on its own section's
    /// wires).
    pub fn dropper_ends(&self) -> (Vec<(f64, f64)>, PointRows, PointRows) {
        // A dropper's top on the FE wires: the messenger, or its stitch wire.
        let fe_rows = |st: &CatenaryStatics, mesh: &super::fe::FeMesh, d: usize| {
            let x = st.dropper_x[d];
            let top = match st.dropper_stitch.get(d).copied().flatten() {
                Some(i) => mesh.stitch_row(i, x),
                None => mesh.messenger_row(x),
            };
            (top, mesh.contact_row(x))
        };
        let heights = |st: &CatenaryStatics| -> Vec<(f64, f64)> {
            (0..st.dropper_x.len())
                .map(|d| (st.dropper_top(d), st.dropper_contact_height[d]))
                .collect()
        };
        match &self.wires {
            Wires::Line(l) => {
                let (mut all, mut top, mut bottom) = (Vec::new(), Vec::new(), Vec::new());
                for sec in &l.sections {
                    all.extend(heights(&sec.statics));
                    for d in 0..sec.statics.dropper_x.len() {
                        let (t, b) = fe_rows(&sec.statics, &sec.layout.mesh, d);
                        top.push(sec.global(t));
                        bottom.push(sec.global(b));
                    }
                }
                (all, PointRows::Nodal(top), PointRows::Nodal(bottom))
            }
            Wires::Fe(f) if !self.statics.stitches.is_empty() => {
                let (top, bottom) = (0..self.statics.dropper_x.len())
                    .map(|d| fe_rows(&self.statics, &f.mesh, d))
                    .unzip();
                (
                    heights(&self.statics),
                    PointRows::Nodal(top),
                    PointRows::Nodal(bottom),
                )
            }
            _ => {
                let st = &self.statics;
                let at = |w: WireName| -> Vec<(WireName, f64)> {
                    st.dropper_x.iter().map(|&x| (w, x)).collect()
                };
                (
                    heights(st),
                    self.point_rows(&at(WireName::Messenger), true),
                    self.point_rows(&at(WireName::ContactWire), true),
                )
            }
        }
    }

    /// Number of steady arms (of every section of a line, in its order).
    pub fn arm_count(&self) -> usize {
        match &self.wires {
            Wires::Line(l) => l
                .sections
                .iter()
                .map(|s| s.statics.steady_arm_x.len())
                .sum(),
            _ => self.statics.steady_arm_x.len(),
        }
    }

    /// Static dropper pre-tensions N₀ [N].
    pub fn dropper_pretensions(&self) -> &[f64] {
        &self.n0
    }

    /// Effective tensile dropper stiffnesses (k in series with the residual flexibility of the
    /// wires when that correction is on; the FE droppers hang on nodes and need none) [N/m].
    pub fn dropper_stiffness(&self) -> &[f64] {
        &self.kdrop
    }

    /// The rows of the wire values at `points` (a wire and a position each): their
    /// [`PointRows::evaluate`] on the coordinates is the wires' displacement (velocity,
    /// acceleration) there. The Ritz model's rows are modal, `Φᵀψ(x)` (one matrix product,
    /// blocked; on the calling thread alone when `here`, bit for bit the same: for a thread that
    /// must leave the other cores to the simulation), the FE model's read two nodes each.
    pub fn point_rows(&self, points: &[(WireName, f64)], here: bool) -> PointRows {
        match &self.wires {
            Wires::Ritz(r) => {
                let n = self.n;
                if points.is_empty() {
                    return PointRows::Modal {
                        n,
                        rows: Vec::new(),
                    };
                }
                let mut shapes = DMatrix::zeros(n, points.len());
                for (i, &(wire, x)) in points.iter().enumerate() {
                    let v = match wire {
                        WireName::ContactWire => r.basis.contact_vector(x),
                        WireName::Messenger => r.basis.messenger_vector(x),
                    };
                    shapes.set_column(i, &v);
                }
                let rows = if here {
                    dense::tr_mul_here(dense::view(&r.phi), dense::view(&shapes))
                        .data
                        .into()
                } else {
                    modal_rows_of(&r.phi, &shapes)
                };
                PointRows::Modal { n, rows }
            }
            Wires::Fe(f) => PointRows::Nodal(
                points
                    .iter()
                    .map(|&(wire, x)| match wire {
                        WireName::ContactWire => f.mesh.contact_row(x),
                        WireName::Messenger => f.mesh.messenger_row(x),
                    })
                    .collect(),
            ),
            // A line: the first section spanning x (none: a zero row).
            Wires::Line(l) => PointRows::Nodal(
                points
                    .iter()
                    .map(|&(wire, x)| {
                        l.section_at(x).map_or_else(NodalRow::default, |s| {
                            s.global(match wire {
                                WireName::ContactWire => s.layout.mesh.contact_row(x),
                                WireName::Messenger => s.layout.mesh.messenger_row(x),
                            })
                        })
                    })
                    .collect(),
            ),
        }
    }

    /// The nodal rows of a line's points: point i of `points` on the wire of section
    /// `sections[i]` (an overlap has two wires at one x), in the run's coordinates. On a model
    /// that is not a line, the rows of [`Self::point_rows`] (the sections ignored).
    pub fn section_point_rows(&self, sections: &[usize], points: &[(WireName, f64)]) -> PointRows {
        let Wires::Line(l) = &self.wires else {
            return self.point_rows(points, false);
        };
        PointRows::Nodal(
            sections
                .iter()
                .zip(points)
                .map(|(&s, &(wire, x))| {
                    let sec = &l.sections[s];
                    sec.global(match wire {
                        WireName::ContactWire => sec.layout.mesh.contact_row(x),
                        WireName::Messenger => sec.layout.mesh.messenger_row(x),
                    })
                })
                .collect(),
        )
    }

    /// The wire's displacement at x from the coordinates `q` (Ritz coordinates of the sine
    /// series, or the FE model's nodal ones).
    fn wire_value(&self, wire: WireName, q: &[f64], x: f64) -> f64 {
        match (&self.wires, wire) {
            (Wires::Ritz(r), WireName::ContactWire) => r.basis.contact_displacement(q, x),
            (Wires::Ritz(r), WireName::Messenger) => r.basis.messenger_displacement(q, x),
            (Wires::Fe(f), WireName::ContactWire) => f.mesh.contact_row(x).apply(q),
            (Wires::Fe(f), WireName::Messenger) => f.mesh.messenger_row(x).apply(q),
            (Wires::Line(_), wire) => match self.point_rows(&[(wire, x)], true) {
                PointRows::Nodal(rows) => rows[0].apply(q),
                PointRows::Modal { .. } => unreachable!("a line's rows are nodal"),
            },
        }
    }

    /// Static response of the linear catenary (all droppers taut, no pantograph) to an upward
    /// point force `force` [N] on the contact wire at `x_force`: the Ritz coordinates
    /// `q = K⁻¹ f = Φ diag(ω⁻²) Φᵀ f`, or the FE model's nodal coordinates `K⁻¹f`.
    pub fn static_response(&self, x_force: f64, force: f64) -> Result<Vec<f64>, CatenaryError> {
        match &self.wires {
            Wires::Ritz(r) => {
                let f = r.basis.contact_vector(x_force) * force;
                let mut eta = r.phi.tr_mul(&f);
                for (e, w) in eta.iter_mut().zip(&r.omega) {
                    *e /= w * w;
                }
                Ok((&r.phi * eta).as_slice().to_vec())
            }
            Wires::Fe(fw) => {
                let mut f = vec![0.0; self.n];
                fw.mesh.contact_row(x_force).scatter(force, &mut f);
                fw.static_solve(&f)
            }
            // A line: the response of the first section spanning x (the sections are
            // independent statically).
            Wires::Line(l) => {
                let mut q = vec![0.0; self.n];
                if let Some(s) = l.section_at(x_force) {
                    let mut f = vec![0.0; s.layout.dofs()];
                    s.layout.mesh.contact_row(x_force).scatter(force, &mut f);
                    q[s.range()].copy_from_slice(&s.wires()?.static_solve(&f)?);
                }
                Ok(q)
            }
        }
    }

    /// The residual flexibility of the discretised contact wire at x [m/N] (the Ritz series'
    /// truncated terms, or the FE element's bubble), 0 when that correction is off.
    fn contact_residual(&self, x: f64) -> f64 {
        if !self.params.residual_flexibility {
            return 0.0;
        }
        match &self.wires {
            Wires::Ritz(r) => r
                .basis
                .contact_residual_flexibility(self.params.contact_wire.tension, x),
            Wires::Fe(f) => f.contact_residual_flexibility(x),
            Wires::Line(l) => l
                .section_at(x)
                .map_or(0.0, |s| s.layout.contact_residual_flexibility(x)),
        }
    }

    /// Static elasticity of the contact wire: uplift at x per unit upward force at x [m/N]
    /// (linear catenary, droppers taut), including the residual flexibility of the
    /// discretisation at x when that correction is on (as the contact spring sees it).
    pub fn static_elasticity(&self, xs: &[f64]) -> Result<Vec<f64>, CatenaryError> {
        xs.iter()
            .map(|&x| {
                let q = self.static_response(x, 1.0)?;
                Ok(self.wire_value(WireName::ContactWire, &q, x) + self.contact_residual(x))
            })
            .collect()
    }
}

/// The rows of wire values at fixed points ([`CatenaryModel::point_rows`]).
#[derive(Debug, Clone, PartialEq)]
pub enum PointRows {
    /// Modal rows of the Ritz model, point i's row `Φᵀψ(x_i)` contiguous (row-major, points × N).
    Modal {
        /// Number of modes.
        n: usize,
        /// The rows.
        rows: Vec<f64>,
    },
    /// The FE model's nodal rows.
    Nodal(Vec<NodalRow>),
}

impl PointRows {
    /// Number of points.
    pub fn len(&self) -> usize {
        match self {
            Self::Modal { n, rows } => rows.len().checked_div(*n).unwrap_or(0),
            Self::Nodal(r) => r.len(),
        }
    }

    /// Whether there is no point.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The value at every point of the functional whose coordinates are `coords` (displacements,
    /// velocities or accelerations), appended to `out` in the order of the points; the modal
    /// rows four at a time in one pass over the coordinates ([`kernels::dot4`]), the last ones
    /// by one dot product each.
    pub fn evaluate(&self, coords: &[f64], out: &mut Vec<f64>) {
        match self {
            Self::Modal { n, rows } => {
                let n = *n;
                let m = self.len();
                let row = |i: usize| &rows[i * n..(i + 1) * n];
                let mut i = 0;
                while i + 4 <= m {
                    out.extend(kernels::dot4(
                        [row(i), row(i + 1), row(i + 2), row(i + 3)],
                        coords,
                    ));
                    i += 4;
                }
                for j in i..m {
                    out.push(dot(row(j), coords));
                }
            }
            Self::Nodal(r) => out.extend(r.iter().map(|row| row.apply(coords))),
        }
    }

    /// [`Self::evaluate`] one point at a time (one dot product per modal row).
    pub fn evaluate_each(&self, coords: &[f64]) -> Vec<f64> {
        match self {
            Self::Modal { n, rows } => rows.chunks_exact(*n).map(|r| dot(r, coords)).collect(),
            Self::Nodal(r) => r.iter().map(|row| row.apply(coords)).collect(),
        }
    }
}

/// The scalars a step's iteration runs on ([`CatenaryPantographs::project`]): for each
/// judged dropper (in the order of `check`) `(D⁻¹h_d)·r` and `(D⁻¹h_d)·g_p`, for the contacts
/// `E_p` and `G_pq`, and the droppers' mutual couplings from the model.
struct StepScalars<'a> {
    model: &'a CatenaryModel,
    check: &'a [usize],
    judged: &'a [[f64; 1 + MAX_PANTOGRAPHS]],
    e_c: [f64; MAX_PANTOGRAPHS],
    g_c: [[f64; MAX_PANTOGRAPHS]; MAX_PANTOGRAPHS],
    on: [bool; MAX_PANTOGRAPHS],
    np: usize,
}

impl StepScalars<'_> {
    /// `h_d·D⁻¹h_e` of droppers `d` and `e` (Ritz: stored; FE: from the band of `B⁻¹`).
    fn gdd(&self, d: usize, e: usize) -> f64 {
        match &self.model.wires {
            Wires::Ritz(r) => r.gdd[d * self.model.n0.len() + e],
            Wires::Fe(f) => f.coupling(f.dropper_row(d), f.dropper_row(e)),
            Wires::Line(_) => unreachable!("a line steps in step_line"),
        }
    }

    /// The projection of `D⁻¹(r + Σ_q cg_q·g_q + Σ_s ch_s·h_s)` (`ch` aligned with `slack`,
    /// positions in `check`) on judged dropper `c`'s row.
    fn on_dropper(
        &self,
        c: usize,
        cg: &[f64; MAX_PANTOGRAPHS],
        slack: &[usize],
        ch: &[f64],
    ) -> f64 {
        let d = self.check[c];
        let mut v = self.judged[c][0];
        for q in 0..self.np {
            v += cg[q] * self.judged[c][1 + q];
        }
        for (&c2, &w) in slack.iter().zip(ch) {
            v += w * self.gdd(d, self.check[c2]);
        }
        v
    }

    /// … and on contact `p`'s vector (0 off the wire).
    fn on_contact(
        &self,
        p: usize,
        cg: &[f64; MAX_PANTOGRAPHS],
        slack: &[usize],
        ch: &[f64],
    ) -> f64 {
        if !self.on[p] {
            return 0.0;
        }
        let mut v = self.e_c[p];
        for q in 0..self.np {
            v += cg[q] * self.g_c[p][q];
        }
        for (&c, &w) in slack.iter().zip(ch) {
            v += w * self.judged[c][1 + p];
        }
        v
    }
}

/// What a step's iteration found: the new pantograph displacements `xp`, the slack droppers
/// (positions in `check`) with their coefficients `ch`, the contacts' coefficients `cg`,
/// forces `fc` and wire displacements `wc`.
struct Solution {
    iterations: usize,
    converged: bool,
    xp: [f64; MAX_PANTOGRAPH_DOFS],
    slack_list: Vec<usize>,
    fc: [f64; MAX_PANTOGRAPHS],
    wc: [f64; MAX_PANTOGRAPHS],
    cg: [f64; MAX_PANTOGRAPHS],
    ch: Vec<f64>,
}

impl CatenaryPantographs {
    /// Builds the model ([`CatenaryModel::new`]) and the run on it: `speed` [m/s] is the
    /// common speed of the pantographs, `dt` [s] the time step.
    pub fn new(
        params: &CatenaryParams,
        pantographs: &[PantographPlacement],
        speed: f64,
        dt: f64,
    ) -> Result<Self, CatenaryError> {
        validate_run(pantographs, speed)?;
        Self::with_model(
            Arc::new(CatenaryModel::new(params, dt)?),
            pantographs,
            speed,
        )
    }

    /// A run on a built model, in the initial state: static equilibrium, the pantographs at
    /// their starts.
    pub fn with_model(
        model: Arc<CatenaryModel>,
        pantographs: &[PantographPlacement],
        speed: f64,
    ) -> Result<Self, CatenaryError> {
        validate_run(pantographs, speed)?;
        let Newmark { a0, a1, .. } = model.newmark_constants();
        let mut offset = 0;
        let pantographs: Vec<Pantograph> = pantographs
            .iter()
            .map(|pl| {
                let mats = PantographMatrices::new(&pl.params);
                let p = Pantograph {
                    placement: *pl,
                    mats,
                    ainv: mats.effective_inverse(a0, a1),
                    offset,
                    f0: pl.params.static_force(speed),
                };
                offset += mats.n;
                p
            })
            .collect();
        let (n, nd, np) = (model.n, model.n0.len(), pantographs.len());
        let (modal, padded, band) = match &model.wires {
            Wires::Ritz(_) => (n, 0, HeldForce::default()),
            Wires::Fe(f) => (0, f.padded_len(), f.held_force()),
            Wires::Line(_) => (0, 0, HeldForce::default()),
        };
        let scratch = Scratch {
            g: vec![vec![0.0; modal]; np],
            gd: vec![vec![0.0; modal]; np],
            rw: vec![0.0; n],
            judged: Vec::new(),
            check: Vec::with_capacity(nd),
            mark: vec![false; nd],
            rows: [NodalRow::default(); MAX_PANTOGRAPHS],
            pa: vec![0.0; padded],
            pv: vec![0.0; padded],
            held: band,
            line: model.line().map(|l| Box::new(LineScratch::new(l))),
        };
        let mut run = Self {
            state: initial_state(&model, np, offset),
            model,
            pantographs,
            speed,
            scratch,
        };
        run.reset();
        Ok(run)
    }

    /// The shared model.
    pub fn model(&self) -> &Arc<CatenaryModel> {
        &self.model
    }

    /// Pantograph `p`'s placement (its parameters and start), in the order given.
    pub fn placement(&self, p: usize) -> &PantographPlacement {
        &self.pantographs[p].placement
    }

    /// The state.
    pub fn state(&self) -> &CatenaryState {
        &self.state
    }

    /// Advance one time step. `base` holds the base motion of every pantograph at the end of
    /// the step (upward positive; all zero for an immovable base).
    pub fn step(&mut self, base: &[BaseMotion]) -> Result<CatenaryStep, CatenaryError> {
        let np = self.pantographs.len();
        if base.len() != np {
            return Err(CatenaryError::BaseMotionCount {
                expected: np,
                got: base.len(),
            });
        }
        if self.model.line().is_some() {
            return self.step_line(base);
        }
        let t1 = self.state.time + self.model.dt;
        let (xs, on) = self.contact_points(t1);
        // Contact springs in series with the residual flexibility of the wire at the contact,
        // and the static height of the wire there.
        let mut kc = [0.0; MAX_PANTOGRAPHS];
        let mut zs = [0.0; MAX_PANTOGRAPHS];
        for p in 0..np {
            kc[p] = self.contact_stiffness_at(p, xs[p]);
            zs[p] = self.model.contact_reference_height(xs[p]);
        }
        // History part of the right-hand side: the Ritz model's was computed by the previous
        // update; the FE model's is formed from the padded histories and solved at once
        // (`rhist` and the scalars `free`: the free response, docs/model.md §3.8).
        let mut rhist = std::mem::take(&mut self.scratch.rw);
        let mut free = FreeResponse::default();
        if let Wires::Fe(f) = &self.model.wires {
            let sc = &mut self.scratch;
            free = f.free_response(&mut sc.pa, &sc.pv, &mut sc.held, &mut rhist);
        }
        let rp_hist = self.pantograph_history(base);
        let check = self.judged_droppers(&xs[..np]);
        // Every scalar the iteration needs, from one pass over the judged droppers' rows and
        // the contact vectors: with z = D⁻¹r the free response and the point forces' responses
        // D⁻¹g_p (contacts) and D⁻¹h_d (slack droppers), the elongations and contact
        // displacements of any combination are sums of
        //   A_d = h_d·D⁻¹r = (D⁻¹h_d)·r,   B_dp = h_d·D⁻¹g_p = (D⁻¹h_d)·g_p,   G_dd' (stored),
        //   E_p = g_p·D⁻¹r,                 G_pq = g_p·D⁻¹g_q,
        // so the iteration over the droppers' states runs on them alone, and the new modal
        // displacements are formed once, in the Newmark update.
        let n_check = check.len();
        let mut judged = std::mem::take(&mut self.scratch.judged);
        judged.clear();
        judged.resize(n_check, [0.0; 1 + MAX_PANTOGRAPHS]);
        let mut on_at = [0usize; MAX_PANTOGRAPHS];
        let mut n_on = 0;
        for p in (0..np).filter(|&p| on[p]) {
            on_at[n_on] = p;
            n_on += 1;
        }
        let on_list = &on_at[..n_on];
        // The step's unknowns are kept for at most two pantographs on the wire.
        const _: () = assert!(MAX_PANTOGRAPHS == 2);
        let (e_c, g_c) = self.project(&check, on_list, &rhist, &free, &mut judged);
        let model = Arc::clone(&self.model);
        let scalars = StepScalars {
            model: &model,
            check: &check,
            judged: &judged,
            e_c,
            g_c,
            on,
            np,
        };
        let Solution {
            iterations,
            converged,
            xp,
            slack_list,
            fc,
            wc,
            cg,
            ch,
        } = self.iterate(&scalars, (&kc, &zs), &rp_hist)?;
        // Newmark update, the new displacements formed from the last solve's parts.
        let kn = self.model.newmark_constants();
        // The FE update sums the new rates in its pass (the non-finite check below).
        let rates_sum = self.update_wires(
            &kn,
            (&on, &cg),
            (&check, &slack_list, &ch),
            &free,
            &mut rhist,
        );
        self.scratch.judged = judged;
        self.advance_pantographs(&kn, &xp, t1);
        self.scratch.rw = rhist;
        self.scratch.check = check;
        let mut states = Vec::with_capacity(np);
        for p in 0..np {
            let (masses, n_masses) = self.chain_displacements(p);
            states.push(PantographState {
                position: xs[p],
                contact_force: if self.state.lost[p] { 0.0 } else { fc[p] },
                head: masses[0],
                frame: masses[n_masses - 1],
                masses,
                n_masses,
                wire: wc[p],
                wire_static: zs[p],
                on_wire: on[p],
                wires: [
                    on[p].then_some(WireContact {
                        section: 0,
                        force: if self.state.lost[p] { 0.0 } else { fc[p] },
                        wire: wc[p],
                        wire_static: zs[p],
                    }),
                    None,
                ],
            });
        }
        // The modal sum covers the whole catenary (also the modes no pantograph or judged
        // dropper sees in this step), the states the pantographs.
        let modal_check = rates_sum
            .unwrap_or_else(|| kernels::sum(&self.state.etad) + kernels::sum(&self.state.etadd));
        self.finish_step(t1, states, modal_check, iterations, converged)
    }

    /// The pantographs' Newmark update to the new displacements `xp`, and the clock to `t1`
    /// (the end of a step, both methods and a line).
    fn advance_pantographs(&mut self, kn: &Newmark, xp: &[f64; MAX_PANTOGRAPH_DOFS], t1: f64) {
        let st = &mut self.state;
        for j in 0..st.y.len() {
            let (v, acc) = kn.advance(st.y[j], st.yd[j], st.ydd[j], xp[j]);
            st.yd[j] = v;
            st.ydd[j] = acc;
            st.y[j] = xp[j];
        }
        st.time = t1;
        st.steps += 1;
    }

    /// The step's outcome from the pantographs' new states and the sum of the wires' new rates
    /// `rates` (the non-finite check of the whole state), kept as the last states.
    fn finish_step(
        &mut self,
        t1: f64,
        states: Vec<PantographState>,
        rates: f64,
        iterations: usize,
        converged: bool,
    ) -> Result<CatenaryStep, CatenaryError> {
        let finite = rates.is_finite()
            && states
                .iter()
                .all(|s| s.contact_force.is_finite() && s.head.is_finite());
        if !finite {
            return Err(CatenaryError::NonFinite {
                subsystem: "catenary-pantographs (A)",
                time: t1,
            });
        }
        self.state.last = states.clone();
        Ok(CatenaryStep {
            time: t1,
            pantographs: states,
            slack_droppers: self.state.slack.iter().filter(|&&s| s).count(),
            iterations,
            converged,
        })
    }

    /// The energy of pantograph p's chain (its masses' kinetic, its stages' potential) [J].
    fn chain_energy(&self, p: usize) -> f64 {
        let m = &self.pantographs[p].mats;
        let r = self.pantograph_dofs(p);
        let (y, yd) = (&self.state.y[r.clone()], &self.state.yd[r]);
        let mut e = 0.0;
        for i in 0..m.n {
            e += 0.5 * m.mass[i] * yd[i] * yd[i];
            for j in 0..m.n {
                e += 0.5 * y[i] * m.stiffness[i][j] * y[j];
            }
        }
        e
    }

    /// The displacements of pantograph p's masses (head first; the entries past its number of
    /// masses 0) and that number.
    fn chain_displacements(&self, p: usize) -> ([f64; MAX_PANTOGRAPH_MASSES], usize) {
        let pan = &self.pantographs[p];
        let mut out = [0.0; MAX_PANTOGRAPH_MASSES];
        out[..pan.mats.n].copy_from_slice(&self.state.y[pan.offset..pan.offset + pan.mats.n]);
        (out, pan.mats.n)
    }

    /// The DOFs of pantograph p's chain in [`CatenaryState::y`] (and its rates), head first.
    pub fn pantograph_dofs(&self, p: usize) -> std::ops::Range<usize> {
        let pan = &self.pantographs[p];
        pan.offset..pan.offset + pan.mats.n
    }

    /// Each pantograph's static uplift at the run's speed, `F₀(v)` [N], in the order given.
    pub fn static_forces(&self) -> Vec<f64> {
        self.pantographs.iter().map(|p| p.f0).collect()
    }

    /// The vertical accelerations of each pantograph's head and lowest mass (the frame of the
    /// two-mass chain) after the last step [m/s²].
    pub fn head_and_frame_accelerations(&self) -> Vec<[f64; 2]> {
        (0..self.pantographs.len())
            .map(|p| {
                let r = self.pantograph_dofs(p);
                [self.state.ydd[r.start], self.state.ydd[r.end - 1]]
            })
            .collect()
    }

    /// The pantographs' contact points at `t1` and which are on the wire; for those, the
    /// method's contact vectors into the scratch (Ritz: the interpolation vector `g` and
    /// `D⁻¹g`; FE: the nodal row).
    fn contact_points(&mut self, t1: f64) -> ([f64; MAX_PANTOGRAPHS], [bool; MAX_PANTOGRAPHS]) {
        let np = self.pantographs.len();
        let mut xs = [0.0; MAX_PANTOGRAPHS];
        let mut on = [false; MAX_PANTOGRAPHS];
        for p in 0..np {
            xs[p] = self.pantographs[p].placement.start + self.speed * t1;
            on[p] = self.model.on_wire(xs[p]);
            if on[p] {
                match &self.model.wires {
                    Wires::Ritz(r) => {
                        let mut g = std::mem::take(&mut self.scratch.g[p]);
                        r.interpolate(xs[p], &mut g);
                        for ((gd, gv), di) in self.scratch.gd[p].iter_mut().zip(&g).zip(&r.dinv) {
                            *gd = gv * di;
                        }
                        self.scratch.g[p] = g;
                    }
                    Wires::Fe(f) => self.scratch.rows[p] = f.mesh.contact_row(xs[p]),
                    Wires::Line(_) => unreachable!("a line steps in step_line"),
                }
            }
        }
        (xs, on)
    }

    /// The history part of the pantographs' right-hand side, with the base driving each
    /// chain's lowest mass through its last stage.
    fn pantograph_history(&self, base: &[BaseMotion]) -> [f64; MAX_PANTOGRAPH_DOFS] {
        let Newmark {
            a0,
            a1,
            a2,
            a3,
            a4,
            a5,
            ..
        } = self.model.newmark_constants();
        let mut rp_hist = [0.0; MAX_PANTOGRAPH_DOFS];
        for p in 0..self.pantographs.len() {
            let pan = &self.pantographs[p];
            let (m, o) = (&pan.mats, pan.offset);
            for i in 0..m.n {
                let j = o + i;
                let hist_m = a0 * self.state.y[j] + a2 * self.state.yd[j] + a3 * self.state.ydd[j];
                rp_hist[j] = m.mass[i] * hist_m;
                for c in 0..m.n {
                    let jj = o + c;
                    rp_hist[j] += m.damping[i][c]
                        * (a1 * self.state.y[jj]
                            + a4 * self.state.yd[jj]
                            + a5 * self.state.ydd[jj]);
                }
            }
            // The base drives the lowest mass through the last stage.
            let pp = &pan.placement.params;
            rp_hist[o + m.n - 1] +=
                pp.base_stiffness() * base[p].displacement + pp.base_damping() * base[p].velocity;
        }
        rp_hist
    }

    /// The droppers judged in this step (all, or those near the pantographs at `xs`, the
    /// slack ones and this step's share of the sweep), in the scratch's list.
    fn judged_droppers(&mut self, xs: &[f64]) -> Vec<usize> {
        let nd = self.state.slack.len();
        let mut check = std::mem::take(&mut self.scratch.check);
        check.clear();
        match self.model.params.dropper_check {
            DropperCheck::All => check.extend(0..nd),
            DropperCheck::Window {
                behind,
                ahead,
                sweep_every,
            } => {
                let sweep = sweep_every.max(1);
                let phase = (self.state.steps % sweep as u64) as usize;
                let xd = &self.model.statics.dropper_x;
                let mut mark = std::mem::take(&mut self.scratch.mark);
                mark.iter_mut().for_each(|m| *m = false);
                for &x in xs {
                    let lo = xd.partition_point(|&v| v < x - behind);
                    let hi = xd.partition_point(|&v| v <= x + ahead);
                    mark[lo..hi].iter_mut().for_each(|m| *m = true);
                }
                for d in 0..nd {
                    if mark[d] || self.state.slack[d] || d % sweep == phase {
                        check.push(d);
                    }
                }
                self.scratch.mark = mark;
            }
        }
        check
    }

    /// The method's projections for the iteration: for each judged dropper (in the order of
    /// `check`) `(D⁻¹h_d)·r` and `(D⁻¹h_d)·g_p` for each pantograph `p` on the wire (into
    /// `judged`), and for the contacts `E_p = g_p·D⁻¹r` and `G_pq = g_p·D⁻¹g_q` (returned):
    /// the Ritz model by dot products with the modal rows, the FE model from the free
    /// response and the band of `B⁻¹`.
    fn project(
        &self,
        check: &[usize],
        on_list: &[usize],
        rhist: &[f64],
        free: &FreeResponse,
        judged: &mut [[f64; 1 + MAX_PANTOGRAPHS]],
    ) -> (
        [f64; MAX_PANTOGRAPHS],
        [[f64; MAX_PANTOGRAPHS]; MAX_PANTOGRAPHS],
    ) {
        let n = self.model.n;
        let n_check = check.len();
        if let Wires::Fe(f) = &self.model.wires {
            // The FE model reads them off the free response and the band of B⁻¹.
            let rows = &self.scratch.rows;
            for (c, j) in judged.iter_mut().enumerate() {
                let h = f.dropper_row(check[c]);
                j[0] = f.project(h, rhist, free);
                for &p in on_list {
                    j[1 + p] = f.coupling(h, &rows[p]);
                }
            }
        } else if let Wires::Ritz(r) = &self.model.wires {
            let hd = &r.hd;
            let g = &self.scratch.g;
            let row = |c: usize| &hd[check[c] * n..(check[c] + 1) * n];
            match on_list[..] {
                [] => kernels::dots_by_four(n_check, row, [rhist], |c, [a]| {
                    judged[c][0] = a;
                }),
                [p] => kernels::dots_by_four(n_check, row, [rhist, &g[p][..]], |c, [a, b]| {
                    judged[c][0] = a;
                    judged[c][1 + p] = b;
                }),
                [p, q] => kernels::dots_by_four(
                    n_check,
                    row,
                    [rhist, &g[p][..], &g[q][..]],
                    |c, [a, bp, bq]| {
                        judged[c][0] = a;
                        judged[c][1 + p] = bp;
                        judged[c][1 + q] = bq;
                    },
                ),
                _ => unreachable!("at most MAX_PANTOGRAPHS pantographs are on the wire"),
            }
        }
        let mut e_c = [0.0; MAX_PANTOGRAPHS];
        let mut g_c = [[0.0; MAX_PANTOGRAPHS]; MAX_PANTOGRAPHS];
        for &p in on_list {
            match &self.model.wires {
                Wires::Ritz(_) => {
                    let gd = &self.scratch.gd[p];
                    e_c[p] = dot(gd, rhist);
                    for &q in on_list.iter().filter(|&&q| q >= p) {
                        g_c[p][q] = dot(gd, &self.scratch.g[q]);
                        g_c[q][p] = g_c[p][q];
                    }
                }
                Wires::Line(_) => unreachable!("a line steps in step_line"),
                Wires::Fe(f) => {
                    let rows = &self.scratch.rows;
                    e_c[p] = f.project(&rows[p], rhist, free);
                    for &q in on_list.iter().filter(|&&q| q >= p) {
                        g_c[p][q] = f.coupling(&rows[p], &rows[q]);
                        g_c[q][p] = g_c[p][q];
                    }
                }
            }
        }
        (e_c, g_c)
    }

    /// The method's Newmark update of the wires to `x = D⁻¹(r + Σ_p cg_p·g_p + Σ_s ch_s·h_s)`
    /// (the contacts `(on, cg)`; the slack droppers as positions in `check`, with their
    /// coefficients `ch`), which also writes the next step's history (`rhist`; the FE model's
    /// padded histories). Returns the FE update's sum of the new rates (its non-finite check).
    fn update_wires(
        &mut self,
        kn: &Newmark,
        (on, cg): (&[bool; MAX_PANTOGRAPHS], &[f64; MAX_PANTOGRAPHS]),
        (check, slack_list, ch): (&[usize], &[usize], &[f64]),
        free: &FreeResponse,
        rhist: &mut [f64],
    ) -> Option<f64> {
        let (n, np) = (self.model.n, self.pantographs.len());
        let model = &*self.model;
        match &model.wires {
            Wires::Ritz(r) => {
                let mut terms: Vec<(f64, &[f64])> = Vec::with_capacity(np + ch.len());
                for p in 0..np {
                    if on[p] && cg[p] != 0.0 {
                        terms.push((cg[p], &self.scratch.gd[p][..]));
                    }
                }
                for (&c, &w) in slack_list.iter().zip(ch) {
                    let d = check[c];
                    terms.push((w, &r.hd[d * n..(d + 1) * n]));
                }
                kn.update_modal(
                    &r.dinv,
                    &terms,
                    &r.cmodal,
                    &mut self.state.eta,
                    &mut self.state.etad,
                    &mut self.state.etadd,
                    rhist,
                );
                None
            }
            Wires::Fe(f) => {
                // x = A⁻¹(r + Σ_p cg_p·g_p + Σ_s ch_s·h_s): the free response plus the point
                // forces' responses from the band of B⁻¹, then the Newmark update with the
                // next step's histories.
                let mut terms: Vec<(f64, NodalRow)> = Vec::with_capacity(np + ch.len());
                for p in 0..np {
                    if on[p] && cg[p] != 0.0 {
                        terms.push((cg[p], self.scratch.rows[p]));
                    }
                }
                for (&c, &w) in slack_list.iter().zip(ch) {
                    terms.push((w, *f.dropper_row(check[c])));
                }
                Some(f.update(
                    rhist,
                    free,
                    &terms,
                    kn,
                    (
                        &mut self.state.eta,
                        &mut self.state.etad,
                        &mut self.state.etadd,
                    ),
                    &mut self.scratch.pa,
                    &mut self.scratch.pv,
                ))
            }
            Wires::Line(_) => unreachable!("a line steps in step_line"),
        }
    }

    /// The iteration over the judged droppers' and the contacts' states on the step's scalars
    /// (docs/model.md §3.5): the Woodbury capacitance system of the engaged contacts and the
    /// slack droppers, solved and judged again until no state changes (at most
    /// [`MAX_ITERATIONS`] times); written once for both methods.
    fn iterate(
        &mut self,
        scalars: &StepScalars,
        (kc, zs): (&[f64; MAX_PANTOGRAPHS], &[f64; MAX_PANTOGRAPHS]),
        rp_hist: &[f64; MAX_PANTOGRAPH_DOFS],
    ) -> Result<Solution, CatenaryError> {
        let np = self.pantographs.len();
        let check = scalars.check;
        let kappa = self.model.params.droppers.compressive_factor;
        let mut iterations = 0;
        let mut converged = false;
        let mut zp = [0.0; MAX_PANTOGRAPH_DOFS];
        let mut xp = [0.0; MAX_PANTOGRAPH_DOFS];
        // The slack droppers as positions in `check` (every slack dropper is judged).
        let mut slack_list: Vec<usize> = Vec::new();
        let mut fc = [0.0; MAX_PANTOGRAPHS];
        let mut wc = [0.0; MAX_PANTOGRAPHS];
        // The new modal displacements x = D⁻¹r + Σ_p cg_p·D⁻¹g_p + Σ_s ch_s·D⁻¹h_s of the
        // last solve.
        let mut cg = [0.0; MAX_PANTOGRAPHS];
        let mut ch: Vec<f64> = Vec::new();
        while iterations < MAX_ITERATIONS {
            iterations += 1;
            slack_list.clear();
            slack_list.extend((0..check.len()).filter(|&c| self.state.slack[check[c]]));
            // Forces: static contact forces with the static profile's pair ∓k·z_s (wire, head),
            // slack-dropper corrections: z = D⁻¹(r + α_p·g_p + β_s·h_s).
            let mut alpha = [0.0; MAX_PANTOGRAPHS];
            for p in 0..np {
                if scalars.on[p] && !self.state.lost[p] {
                    alpha[p] = self.pantographs[p].f0 - kc[p] * zs[p];
                }
            }
            // β of each slack dropper; after the solve, the coefficient β − y of its D⁻¹h.
            ch.clear();
            ch.extend(
                slack_list
                    .iter()
                    .map(|&c| (1.0 - kappa) * self.model.n0[check[c]]),
            );
            let mut rp = *rp_hist;
            for p in 0..np {
                let pan = &self.pantographs[p];
                let (o, nm) = (pan.offset, pan.mats.n);
                if self.state.lost[p] {
                    rp[o] += pan.f0;
                } else {
                    rp[o] += kc[p] * zs[p];
                }
                let ai = &pan.ainv;
                for i in 0..nm {
                    let mut z = ai[i][0] * rp[o];
                    for c in 1..nm {
                        z += ai[i][c] * rp[o + c];
                    }
                    zp[o + i] = z;
                }
            }
            // Woodbury columns: engaged contacts first, then slack droppers.
            let contacts: Vec<usize> = (0..np).filter(|&p| !self.state.lost[p]).collect();
            let r = contacts.len() + slack_list.len();
            let mut cap = vec![0.0; r * r];
            let mut rhs = vec![0.0; r];
            for (i, &p) in contacts.iter().enumerate() {
                let ks = kc[p];
                for (j, &q) in contacts.iter().enumerate().skip(i) {
                    let mut v = 0.0;
                    if scalars.on[p] && scalars.on[q] {
                        v += scalars.g_c[p][q];
                    }
                    if p == q {
                        v += 1.0 / ks + self.pantographs[p].ainv[0][0];
                    }
                    cap[i * r + j] = v;
                    cap[j * r + i] = v;
                }
                for (jd, &c) in slack_list.iter().enumerate() {
                    let j = contacts.len() + jd;
                    let v = if scalars.on[p] {
                        -scalars.judged[c][1 + p]
                    } else {
                        0.0
                    };
                    cap[i * r + j] = v;
                    cap[j * r + i] = v;
                }
                rhs[i] = zp[self.pantographs[p].offset]
                    - scalars.on_contact(p, &alpha, &slack_list, &ch);
            }
            for (id, &c) in slack_list.iter().enumerate() {
                let i = contacts.len() + id;
                let d = check[c];
                for (jd, &c2) in slack_list.iter().enumerate() {
                    cap[i * r + contacts.len() + jd] = scalars.gdd(d, check[c2]);
                }
                cap[i * r + i] += -1.0 / ((1.0 - kappa) * self.model.kdrop[d]);
                rhs[i] = scalars.on_dropper(c, &alpha, &slack_list, &ch);
            }
            let yv = solve_dense(&mut cap, &mut rhs, r)
                .ok_or(CatenaryError::Singular("Woodbury capacitance matrix"))?;
            // x = z − A0⁻¹ U y: the contacts' columns' wire part is −g, the slack droppers' h.
            cg = alpha;
            xp = zp;
            for (i, &p) in contacts.iter().enumerate() {
                if scalars.on[p] {
                    cg[p] += yv[i];
                }
                let pan = &self.pantographs[p];
                for j in 0..pan.mats.n {
                    xp[pan.offset + j] -= pan.ainv[j][0] * yv[i];
                }
            }
            for (w, y) in ch.iter_mut().zip(&yv[contacts.len()..]) {
                *w -= y;
            }
            // Judge droppers and contacts on the total forces.
            let mut changed = false;
            for (c, &d) in check.iter().enumerate() {
                let delta = scalars.on_dropper(c, &cg, &slack_list, &ch);
                self.state.delta[d] = delta;
                let s = self.model.n0[d] + self.model.kdrop[d] * delta < 0.0;
                if s != self.state.slack[d] {
                    self.state.slack[d] = s;
                    changed = true;
                }
            }
            for p in 0..np {
                let pan = &self.pantographs[p];
                wc[p] = scalars.on_contact(p, &cg, &slack_list, &ch);
                let f = pan.f0 + kc[p] * (xp[pan.offset] - zs[p] - wc[p]);
                fc[p] = f;
                let l = pan.placement.params.unilateral && f < 0.0;
                if l != self.state.lost[p] {
                    self.state.lost[p] = l;
                    changed = true;
                }
            }
            if !changed {
                converged = true;
                break;
            }
        }
        Ok(Solution {
            iterations,
            converged,
            xp,
            slack_list,
            fc,
            wc,
            cg,
            ch,
        })
    }

    /// Effective contact stiffness of pantograph p at x [N/m].
    fn contact_stiffness_at(&self, p: usize, x: f64) -> f64 {
        let ks = self.pantographs[p].placement.params.contact_stiffness;
        if self.model.params.residual_flexibility && self.model.on_wire(x) {
            let r = match &self.model.wires {
                Wires::Ritz(r) => r.residual_at(x),
                Wires::Fe(f) => f.contact_residual_flexibility(x),
                Wires::Line(_) => self.model.contact_residual(x),
            };
            1.0 / (1.0 / ks + r.max(0.0))
        } else {
            ks
        }
    }

    fn refresh_history(&mut self) {
        // A new state: the band damping's held force is computed again at the next step.
        self.scratch.held.reset();
        if self.model.line().is_some() {
            return self.refresh_line_history();
        }
        let kn = self.model.newmark_constants();
        let st = &self.state;
        match &self.model.wires {
            Wires::Ritz(r) => kn.modal_histories(
                &r.cmodal,
                &st.eta,
                &st.etad,
                &st.etadd,
                &mut self.scratch.rw,
            ),
            Wires::Fe(f) => {
                let pad = f.pad();
                for i in 0..self.model.n {
                    let (q, v, a) = (st.eta[i], st.etad[i], st.etadd[i]);
                    self.scratch.pa[pad + i] = kn.acceleration_history(q, v, a);
                    self.scratch.pv[pad + i] = kn.velocity_history(q, v, a);
                }
            }
            Wires::Line(_) => unreachable!("refreshed above"),
        }
    }

    fn pantograph_states(&self) -> Vec<PantographState> {
        if self.model.line().is_some() {
            return self.line_pantograph_states();
        }
        (0..self.pantographs.len())
            .map(|p| {
                let pl = &self.pantographs[p].placement;
                let x = pl.start + self.speed * self.state.time;
                let wire = self.contact_wire_shape(&[x])[0];
                let wire_static = self.model.contact_reference_height(x);
                let (masses, n_masses) = self.chain_displacements(p);
                let gap = masses[0] - wire_static - wire;
                let f = self.pantographs[p].f0 + self.contact_stiffness_at(p, x) * gap;
                PantographState {
                    position: x,
                    contact_force: if self.state.lost[p] { 0.0 } else { f },
                    head: masses[0],
                    frame: masses[n_masses - 1],
                    masses,
                    n_masses,
                    wire,
                    wire_static,
                    on_wire: self.model.on_wire(x),
                    wires: [
                        self.model.on_wire(x).then_some(WireContact {
                            section: 0,
                            force: if self.state.lost[p] { 0.0 } else { f },
                            wire,
                            wire_static,
                        }),
                        None,
                    ],
                }
            })
            .collect()
    }

    /// Time [s].
    pub fn time(&self) -> f64 {
        self.state.time
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.state.steps
    }

    /// Speed of the pantographs [m/s].
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// The pantograph states after the last step (or at t = 0).
    pub fn pantograph_state(&self) -> &[PantographState] {
        &self.state.last
    }

    /// Which droppers are slack (in the order of [`CatenaryParams::dropper_positions`]). With
    /// [`DropperCheck::Window`] a dropper outside the windows is re-judged only every
    /// `sweep_every` steps, so its flag can be that many steps old.
    pub fn slack_droppers(&self) -> &[bool] {
        &self.state.slack
    }

    /// Dynamic dropper elongations Δ = w_m − w_c at the droppers [m] (evaluated now for all
    /// droppers: O(N) each for the Ritz model, two reads for the FE one).
    pub fn dropper_elongations(&self) -> Vec<f64> {
        let n = self.model.n;
        let eta = &self.state.eta;
        match &self.model.wires {
            Wires::Ritz(r) => (0..self.state.slack.len())
                .map(|d| dot(&r.h[d * n..(d + 1) * n], eta))
                .collect(),
            Wires::Fe(f) => (0..self.state.slack.len())
                .map(|d| f.dropper_row(d).apply(eta))
                .collect(),
            Wires::Line(l) => (0..self.state.slack.len())
                .map(|d| {
                    let (s, local) = l.dropper(d);
                    let sec = &l.sections[s];
                    sec.global(*sec.layout.dropper_row(local)).apply(eta)
                })
                .collect(),
        }
    }

    /// Total dropper forces (pre-tension + dynamic; κ-scaled when slack) [N].
    pub fn dropper_forces(&self) -> Vec<f64> {
        let kappa = self.model.params.droppers.compressive_factor;
        self.model
            .n0
            .iter()
            .zip(&self.dropper_elongations())
            .zip(&self.model.kdrop)
            .map(|((n0, d), k)| {
                let f = n0 + k * d;
                if f < 0.0 {
                    kappa * f
                } else {
                    f
                }
            })
            .collect()
    }

    /// Contact wire uplift at every steady arm (interior supports, in order) [m].
    pub fn steady_arm_uplift(&self) -> Vec<f64> {
        let arms: Vec<usize> = (0..self.model.arm_count()).collect();
        let mut out = Vec::with_capacity(arms.len());
        self.steady_arm_uplifts(&arms, &mut out);
        out
    }

    /// The catenary's coordinates of the current state: the modal coordinates η of the Ritz
    /// model (q = Φη), the nodal displacements of the FE model.
    pub fn modal_coordinates(&self) -> &[f64] {
        &self.state.eta
    }

    /// Contact wire uplift [m] at the steady arms `arms` (indices into the interior supports),
    /// appended to `out` in their order (the Ritz model four arms per pass over the modal
    /// coordinates, the FE model one read each).
    pub fn steady_arm_uplifts(&self, arms: &[usize], out: &mut Vec<f64>) {
        let n = self.model.n;
        match &self.model.wires {
            Wires::Ritz(r) => {
                let row = |k: usize| &r.sa[arms[k] * n..(arms[k] + 1) * n];
                kernels::dots_by_four(arms.len(), row, [&self.state.eta[..]], |_, [v]| out.push(v));
            }
            Wires::Fe(f) => out.extend(arms.iter().map(|&a| self.state.eta[f.arm_dof(a)])),
            Wires::Line(l) => out.extend(arms.iter().map(|&a| {
                let (s, local) = l.arm(a);
                let sec = &l.sections[s];
                self.state.eta[sec.offset + sec.layout.arm_dof(local)]
            })),
        }
    }

    /// The generalised coordinates the wires' shapes are read from: the Ritz coordinates
    /// q = Φη, or the FE model's nodal displacements.
    pub fn ritz_coordinates(&self) -> Vec<f64> {
        match &self.model.wires {
            Wires::Ritz(r) => (&r.phi * nalgebra::DVector::from_column_slice(&self.state.eta))
                .as_slice()
                .to_vec(),
            Wires::Fe(_) | Wires::Line(_) => self.state.eta.clone(),
        }
    }

    /// Both wires' displacements (upward, from static equilibrium) at the given x [m]:
    /// `(contact wire, messenger)`, from one evaluation of the coordinates (for the Ritz model
    /// O(N²) + O(N) per point: meant for the display rate, not every step).
    pub fn wire_shapes(&self, xs: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let q = self.ritz_coordinates();
        (
            xs.iter()
                .map(|&x| self.model.wire_value(WireName::ContactWire, &q, x))
                .collect(),
            xs.iter()
                .map(|&x| self.model.wire_value(WireName::Messenger, &q, x))
                .collect(),
        )
    }

    /// Contact wire displacement (upward, from static equilibrium) at the given x [m].
    pub fn contact_wire_shape(&self, xs: &[f64]) -> Vec<f64> {
        let q = self.ritz_coordinates();
        xs.iter()
            .map(|&x| self.model.wire_value(WireName::ContactWire, &q, x))
            .collect()
    }

    /// Messenger displacement (upward, from static equilibrium) at the given x [m].
    pub fn messenger_shape(&self, xs: &[f64]) -> Vec<f64> {
        let q = self.ritz_coordinates();
        xs.iter()
            .map(|&x| self.model.wire_value(WireName::Messenger, &q, x))
            .collect()
    }

    /// Dropper end points in the drawn geometry, `(x, z_top, z_bottom)` [m]: z from the
    /// contact wire registration height, static geometry plus the dynamic displacements.
    pub fn dropper_endpoints(&self) -> Vec<(f64, f64, f64)> {
        let q = self.ritz_coordinates();
        self.model
            .statics
            .dropper_x
            .iter()
            .zip(&self.model.statics.dropper_contact_height)
            .map(|(&x, &z)| {
                (
                    x,
                    self.model.statics.messenger_height(x)
                        + self.model.wire_value(WireName::Messenger, &q, x),
                    z + self.model.wire_value(WireName::ContactWire, &q, x),
                )
            })
            .collect()
    }

    /// Mechanical energy of the linear system (wires, taut droppers, pantographs, engaged
    /// contact springs) [J]; conserved by an undamped step without slack droppers.
    pub fn energy(&self) -> f64 {
        if self.model.line().is_some() {
            return self.line_energy();
        }
        let mut e = 0.0;
        match &self.model.wires {
            Wires::Ritz(r) => {
                for k in 0..self.model.n {
                    e += 0.5
                        * (self.state.etad[k].powi(2) + (r.omega[k] * self.state.eta[k]).powi(2));
                }
            }
            Wires::Fe(f) => {
                let mut y = vec![0.0; self.model.n];
                f.mass_mul(&self.state.etad, &mut y);
                e += 0.5 * dot(&y, &self.state.etad);
                f.stiffness_mul(&self.state.eta, &mut y);
                e += 0.5 * dot(&y, &self.state.eta);
            }
            Wires::Line(_) => unreachable!("a line's energy is line_energy"),
        }
        for p in 0..self.pantographs.len() {
            e += self.chain_energy(p);
            if !self.state.lost[p] {
                let s = &self.state.last[p];
                let gap = s.head - s.wire_static - s.wire;
                e += 0.5 * self.contact_stiffness_at(p, s.position) * gap.powi(2);
            }
        }
        e
    }

    /// Return to the initial state (t = 0, static equilibrium, pantographs at their starts).
    pub fn reset(&mut self) {
        let dofs = self.pantographs.iter().map(|p| p.mats.n).sum();
        self.state = initial_state(&self.model, self.pantographs.len(), dofs);
        if let Some(l) = self.model.line() {
            // A line's heads start off every wire's contact (a head on a wire is judged at the
            // first step; the built-ins start before the line).
            self.state.wire_lost = vec![true; self.pantographs.len() * l.sections.len()];
        } else {
            self.settle_on_static_profile();
            self.apply_initial_acceleration();
        }
        self.refresh_history();
        self.state.last = self.pantograph_states();
    }

    /// A pantograph that starts on the wire where its static profile is not at the
    /// registration height starts at rest against it: its masses in the static equilibrium of
    /// the springs in series (contact, then the chain's stages) with the wire held at
    /// `z_s(x₀)`: `y_0 = k z_s/(k + K_0)` and `y_i = k_{i−1} y_{i−1}/(k_{i−1} + K_i)`, `K_i`
    /// the stages below mass i in series (for the two-mass chain `y_h = k z_s/(k + k_ul)`,
    /// `y_f = k_u y_h/(k_u + k_l)`, `k_ul = k_u k_l/(k_u + k_l)`).
    fn settle_on_static_profile(&mut self) {
        for p in 0..self.pantographs.len() {
            let x = self.pantographs[p].placement.start;
            let z = self.model.contact_reference_height(x);
            if z != 0.0 && self.model.on_wire(x) {
                let k = self.contact_stiffness_at(p, x);
                let pan = &self.pantographs[p];
                let (pp, o) = (&pan.placement.params, pan.offset);
                let mut y = k * z / (k + pp.series_stiffness_below(0));
                self.state.y[o] = y;
                for i in 1..pp.n_masses {
                    let above = pp.stiffness[i - 1];
                    y = above * y / (above + pp.series_stiffness_below(i));
                    self.state.y[o + i] = y;
                }
            }
        }
    }

    /// The wire's initial modal accelerations under the pantographs' contact forces at t = 0
    /// (`F₀`, or `F₀ + k(y_h − z_s)` on a static profile).
    fn apply_initial_acceleration(&mut self) {
        for p in 0..self.pantographs.len() {
            let x = self.pantographs[p].placement.start;
            if self.model.on_wire(x) {
                let pan = &self.pantographs[p];
                let f = pan.f0
                    + self.contact_stiffness_at(p, x)
                        * (self.state.y[pan.offset] - self.model.contact_reference_height(x));
                match &self.model.wires {
                    Wires::Ritz(r) => {
                        let mut g = vec![0.0; self.model.n];
                        r.interpolate(x, &mut g);
                        axpy(f, &g, &mut self.state.etadd);
                    }
                    Wires::Fe(fw) => {
                        // q̈ = M⁻¹·f of the force on the wire at rest.
                        let mut acc = vec![0.0; self.model.n];
                        fw.mesh.contact_row(x).scatter(f, &mut acc);
                        fw.mass_solve(&mut acc);
                        axpy(1.0, &acc, &mut self.state.etadd);
                    }
                    Wires::Line(_) => unreachable!("a line starts without initial contacts"),
                }
            }
        }
    }

    /// Set the modal displacements and velocities (for verification: free vibration).
    pub fn set_modal_state(&mut self, eta: &[f64], etad: &[f64]) {
        self.state.eta.copy_from_slice(eta);
        self.state.etad.copy_from_slice(etad);
        match &self.model.wires {
            Wires::Ritz(r) => {
                for k in 0..self.model.n {
                    self.state.etadd[k] =
                        -r.omega[k].powi(2) * self.state.eta[k] - r.cmodal[k] * self.state.etad[k];
                }
            }
            Wires::Fe(f) => {
                // q̈ = −M⁻¹(K·q + C·q̇).
                let n = self.model.n;
                let (mut kq, mut cv) = (vec![0.0; n], vec![0.0; n]);
                f.stiffness_mul(eta, &mut kq);
                f.damping_mul(etad, &mut cv);
                for i in 0..n {
                    kq[i] = -(kq[i] + cv[i]);
                }
                f.mass_solve(&mut kq);
                self.state.etadd.copy_from_slice(&kq);
            }
            Wires::Line(l) => {
                for sec in &l.sections {
                    let f = sec.wires().expect("a valid section's wires build");
                    let r = sec.range();
                    let n = f.dofs();
                    let (mut kq, mut cv) = (vec![0.0; n], vec![0.0; n]);
                    f.stiffness_mul(&eta[r.clone()], &mut kq);
                    f.damping_mul(&etad[r.clone()], &mut cv);
                    for i in 0..n {
                        kq[i] = -(kq[i] + cv[i]);
                    }
                    f.mass_solve(&mut kq);
                    self.state.etadd[r].copy_from_slice(&kq);
                }
            }
        }
        self.refresh_history();
        self.state.last = self.pantograph_states();
    }
}

/// The state at rest: static equilibrium at t = 0, every dropper taut, every contact engaged
/// (the initial accelerations of the pantographs' static forces are added by
/// [`CatenaryPantographs::reset`]).
fn initial_state(model: &CatenaryModel, np: usize, dofs: usize) -> CatenaryState {
    let (n, nd) = (model.n, model.n0.len());
    CatenaryState {
        time: 0.0,
        steps: 0,
        eta: vec![0.0; n],
        etad: vec![0.0; n],
        etadd: vec![0.0; n],
        y: vec![0.0; dofs],
        yd: vec![0.0; dofs],
        ydd: vec![0.0; dofs],
        slack: vec![false; nd],
        lost: vec![false; np],
        delta: vec![0.0; nd],
        wire_lost: Vec::new(),
        last: Vec::new(),
    }
}

/// Solve the small dense system `a·x = b` (row-major r×r) by Gaussian elimination with partial
/// pivoting.
fn solve_dense(a: &mut [f64], b: &mut [f64], r: usize) -> Option<Vec<f64>> {
    for c in 0..r {
        let piv = (c..r).max_by(|&i, &j| a[i * r + c].abs().total_cmp(&a[j * r + c].abs()))?;
        if a[piv * r + c] == 0.0 || !a[piv * r + c].is_finite() {
            return None;
        }
        if piv != c {
            for k in 0..r {
                a.swap(c * r + k, piv * r + k);
            }
            b.swap(c, piv);
        }
        let d = a[c * r + c];
        for i in c + 1..r {
            let f = a[i * r + c] / d;
            if f != 0.0 {
                for k in c..r {
                    a[i * r + k] -= f * a[c * r + k];
                }
                b[i] -= f * b[c];
            }
        }
    }
    let mut x = vec![0.0; r];
    for i in (0..r).rev() {
        let mut s = b[i];
        for k in i + 1..r {
            s -= a[i * r + k] * x[k];
        }
        x[i] = s / a[i * r + i];
    }
    Some(x)
}

/// Checks the parameters as [`CatenaryPantographs::new`] does, without building the model
/// (the scenario validation calls it so that a valid scenario always builds).
pub fn check_parameters(
    params: &CatenaryParams,
    pantographs: &[PantographPlacement],
    speed: f64,
    dt: f64,
) -> Result<(), CatenaryError> {
    validate_model(params, dt)?;
    validate_run(pantographs, speed)
}

/// The checks of [`CatenaryModel::new`].
fn validate_model(p: &CatenaryParams, dt: f64) -> Result<(), CatenaryError> {
    check("dt", dt, dt > 0.0, "> 0 s")?;
    check("spans", p.spans as f64, p.spans >= 1, ">= 1")?;
    check("span_length", p.span_length, p.span_length > 0.0, "> 0 m")?;
    check(
        "terms_per_span",
        p.terms_per_span as f64,
        p.terms_per_span >= 1,
        ">= 1",
    )?;
    for (name, w) in [
        ("messenger", &p.messenger),
        ("contact_wire", &p.contact_wire),
    ] {
        check(
            name,
            w.mass_per_length,
            w.mass_per_length > 0.0,
            "mass per length > 0",
        )?;
        check(name, w.tension, w.tension > 0.0, "tension > 0")?;
        check(
            name,
            w.damping_ratio,
            (0.0..1.0).contains(&w.damping_ratio),
            "damping ratio in [0, 1)",
        )?;
    }
    check(
        "messenger_axial_stiffness",
        p.messenger_axial_stiffness,
        p.messenger_axial_stiffness >= 0.0,
        ">= 0 N",
    )?;
    check(
        "droppers.stiffness",
        p.droppers.stiffness,
        p.droppers.stiffness > 0.0,
        "> 0 N/m",
    )?;
    let kappa = p.droppers.compressive_factor;
    check(
        "droppers.compressive_factor",
        kappa,
        (0.0..1.0).contains(&kappa),
        "[0, 1)",
    )?;
    let mut prev = 0.0;
    for &x in &p.droppers.positions {
        check(
            "droppers.positions",
            x,
            x > prev && x < p.span_length,
            "increasing, inside (0, span_length)",
        )?;
        prev = x;
    }
    check(
        "steady_arm.mass",
        p.steady_arm.mass,
        p.steady_arm.mass >= 0.0,
        ">= 0 kg",
    )?;
    check(
        "steady_arm.stiffness",
        p.steady_arm.stiffness,
        p.steady_arm.stiffness >= 0.0,
        ">= 0 N/m",
    )?;
    if let Some(fe) = p.fe() {
        super::fe::validate(p, fe)?;
    }
    if p.line.len() >= 2 {
        // A line (docs/model.md §3.10): FE, against the wires' static profiles (the overlap's
        // rise is part of it), and no point under more than two contact wires.
        check(
            "line",
            p.line.len() as f64,
            p.fe().is_some(),
            "a line needs the FE method",
        )?;
        check(
            "static_profile",
            0.0,
            p.static_profile,
            "true on a line (the contact meets each wire at its design heights)",
        )?;
        for (i, a) in p.line.iter().enumerate() {
            for b in p.line.iter().skip(i + 2) {
                check(
                    "line",
                    b.start(),
                    b.start() >= a.end(),
                    "sections overlapping only their neighbours (no span under three wires)",
                )?;
            }
        }
    }
    Ok(())
}

/// The checks of [`CatenaryPantographs::with_model`].
fn validate_run(pants: &[PantographPlacement], speed: f64) -> Result<(), CatenaryError> {
    check("speed", speed, speed >= 0.0, ">= 0 m/s")?;
    check(
        "pantographs",
        pants.len() as f64,
        pants.len() <= MAX_PANTOGRAPHS,
        "at most 2",
    )?;
    for pl in pants {
        let q = &pl.params;
        let n = q.n_masses;
        check(
            "pantograph.masses",
            n as f64,
            (1..=MAX_PANTOGRAPH_MASSES).contains(&n),
            "1 to 3 masses",
        )?;
        for &m in q.masses() {
            check("pantograph.masses", m, m > 0.0, "> 0 kg")?;
        }
        for &k in q.stiffnesses() {
            check("pantograph.stiffnesses", k, k >= 0.0, ">= 0 N/m")?;
        }
        for &c in q.dampings() {
            check("pantograph.dampings", c, c >= 0.0, ">= 0 N·s/m")?;
        }
        check(
            "pantograph.contact_stiffness",
            q.contact_stiffness,
            q.contact_stiffness > 0.0,
            "> 0",
        )?;
        check("pantograph.start", pl.start, true, "finite")?;
        check(
            "pantograph.static_force",
            q.static_force(speed),
            true,
            "finite at the run's speed",
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catenary::params::PantographParams;

    fn small() -> CatenaryParams {
        CatenaryParams {
            spans: 2,
            terms_per_span: 8,
            messenger_terms_per_span: 8,
            ..CatenaryParams::default()
        }
    }

    #[test]
    fn negative_time_step_is_rejected() {
        let e = CatenaryPantographs::new(&small(), &[], 10.0, -1e-4).unwrap_err();
        assert!(matches!(e, CatenaryError::OutOfRange { name: "dt", .. }));
    }

    #[test]
    fn three_pantographs_are_rejected() {
        let p = [PantographPlacement::default(); 3];
        assert!(CatenaryPantographs::new(&small(), &p, 10.0, 1e-4).is_err());
    }

    #[test]
    fn compressive_factor_of_one_is_rejected() {
        let mut p = small();
        p.droppers.compressive_factor = 1.0;
        assert!(CatenaryPantographs::new(&p, &[], 10.0, 1e-4).is_err());
    }

    #[test]
    fn wrong_number_of_base_motions_is_an_error() {
        let mut m =
            CatenaryPantographs::new(&small(), &[PantographPlacement::default()], 10.0, 1e-4)
                .unwrap();
        let e = m.step(&[]).unwrap_err();
        assert_eq!(
            e,
            CatenaryError::BaseMotionCount {
                expected: 1,
                got: 0
            }
        );
    }

    #[test]
    fn non_finite_base_motion_is_reported_with_the_time() {
        let mut m =
            CatenaryPantographs::new(&small(), &[PantographPlacement::default()], 10.0, 1e-4)
                .unwrap();
        m.step(&[BaseMotion::default()]).unwrap();
        let bad = BaseMotion {
            displacement: f64::NAN,
            ..BaseMotion::default()
        };
        match m.step(&[bad]) {
            Err(CatenaryError::NonFinite { time, .. }) => assert!((time - 2e-4).abs() < 1e-12),
            other => panic!("expected NonFinite, got {other:?}"),
        }
    }

    #[test]
    fn static_state_is_kept_without_pantographs() {
        let mut m = CatenaryPantographs::new(&small(), &[], 10.0, 1e-4).unwrap();
        for _ in 0..100 {
            m.step(&[]).unwrap();
        }
        assert!(m.steady_arm_uplift().iter().all(|u| u.abs() < 1e-15));
        assert!(m.slack_droppers().iter().all(|s| !s));
    }

    #[test]
    fn pantograph_before_the_section_presses_its_static_force() {
        let pl = PantographPlacement {
            params: PantographParams::default(),
            start: -5.0,
        };
        let mut m = CatenaryPantographs::new(&small(), &[pl], 10.0, 1e-4).unwrap();
        let s = m.step(&[BaseMotion::default()]).unwrap();
        assert!(!s.pantographs[0].on_wire);
        assert!((s.pantographs[0].contact_force - 120.0).abs() < 1e-9);
    }

    /// A pantograph set at rest in a 6.5 m bay on the sagged wire: it starts in the static
    /// equilibrium of its springs against the wire held at `z_s` (head `k z_s/(k + k_ul)`,
    /// contact force `F₀ + ΔF`, `ΔF = −k k_ul z_s/(k + k_ul)` ≈ 0.17 N), and the profile's force
    /// pair keeps it near there. Against the same run on a level wire (the same sudden `F₀` on
    /// the wire, the same transient) the only difference is `ΔF`, applied suddenly to the
    /// yielding wire: a linear system's response to a suddenly applied load stays within twice
    /// its static value, so the difference of the contact forces stays within `ΔF ± ΔF`. A
    /// wrong sign of either half of the pair would move it by up to `2 k z_s` ≈ 350 N within a
    /// few periods of the head on its contact spring (13 Hz).
    #[test]
    fn a_pantograph_at_rest_on_the_sagged_wire_stays_in_its_static_equilibrium() {
        let x0 = 20.25; // mid-bay between the droppers at 17.0 and 23.5 m
        let runs: Vec<(Vec<f64>, f64, f64)> = [false, true]
            .into_iter()
            .map(|static_profile| {
                let params = CatenaryParams {
                    static_profile,
                    ..small()
                };
                let pl = PantographPlacement {
                    params: PantographParams::default(),
                    start: x0,
                };
                let mut m = CatenaryPantographs::new(&params, &[pl], 1e-3, 1e-4).unwrap();
                let head0 = m.state().y[0];
                let k = m.contact_stiffness_at(0, x0);
                let forces = (0..1000)
                    .map(|_| m.step(&[BaseMotion::default()]).unwrap().pantographs[0].contact_force)
                    .collect();
                (forces, head0, k)
            })
            .collect();
        let (level, profile) = (&runs[0], &runs[1]);
        let p = PantographParams::default();
        let q = small().contact_wire.mass_per_length * crate::constants::GRAVITY;
        let zs = -q * 6.5 * 6.5 / (8.0 * small().contact_wire.tension);
        let k = profile.2;
        let (ku, kl) = (p.stiffness[0], p.stiffness[1]);
        let kul = ku * kl / (ku + kl);
        assert_eq!(level.1, 0.0);
        assert!((profile.1 - k * zs / (k + kul)).abs() < 1e-15);
        let expected = -k * kul * zs / (k + kul);
        assert!(expected > 0.1 && expected < 0.2, "{expected}");
        let worst = level
            .0
            .iter()
            .zip(&profile.0)
            .map(|(l, pr)| (pr - l - expected).abs())
            .fold(0.0, f64::max);
        println!("ΔF = {expected:.4} N; largest departure of the difference {worst:.4} N");
        assert!(
            worst < expected,
            "the profile moved the contact force by {worst} N more"
        );
    }

    #[test]
    fn reset_repeats_the_run() {
        let mut m =
            CatenaryPantographs::new(&small(), &[PantographPlacement::default()], 50.0, 1e-4)
                .unwrap();
        let a: Vec<f64> = (0..500)
            .map(|_| m.step(&[BaseMotion::default()]).unwrap().pantographs[0].contact_force)
            .collect();
        m.reset();
        let b: Vec<f64> = (0..500)
            .map(|_| m.step(&[BaseMotion::default()]).unwrap().pantographs[0].contact_force)
            .collect();
        assert_eq!(a, b);
    }
}
