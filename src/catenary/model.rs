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
//! **Contact.** `F = F₀ + k_s(y_h − w_c)`; `F ≤ 0` is a loss of contact. With the unilateral
//! option the spring lets go while `F < 0` (same iteration as the droppers).

use nalgebra::{DMatrix, SymmetricEigen};

use super::pantograph::PantographMatrices;
use super::params::{CatenaryParams, DropperCheck, PantographPlacement};
use super::ritz::{
    assemble, axpy, combine4, dot, dot4, mul_into, newmark_history, newmark_update,
    NewmarkConstants, RitzBasis,
};
use super::statics::CatenaryStatics;
use super::CatenaryError;
use crate::simulation::BaseMotion;

/// Newmark parameters of the average-acceleration method.
const GAMMA: f64 = 0.5;
/// Newmark β.
const BETA: f64 = 0.25;
/// Maximum number of dropper-state iterations per step.
pub const MAX_ITERATIONS: usize = 50;
/// Grid refinement of the contact-point table: grid points per contact wire half-wavelength of
/// the highest term (cubic interpolation error ≈ 5e-4 for the highest term, far less below).
pub const TABLE_REFINEMENT: usize = 8;

/// The state of one pantograph after a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PantographState {
    /// Position of the contact point along the section [m].
    pub position: f64,
    /// Contact force F [N] (positive: pushing the wire up). Under the unilateral option 0 while
    /// separated.
    pub contact_force: f64,
    /// Head displacement from static equilibrium, upward [m].
    pub head: f64,
    /// Frame displacement from static equilibrium, upward [m].
    pub frame: f64,
    /// Contact wire displacement at the contact point, upward [m].
    pub wire: f64,
    /// The head is under the wire (0 ≤ x ≤ L); elsewhere it runs on a rigid level extension.
    pub on_wire: bool,
}

impl PantographState {
    /// Loss of contact: contact force zero or negative (model.md §3).
    pub fn contact_lost(&self) -> bool {
        self.contact_force <= 0.0
    }
}

/// What one step produced.
#[derive(Debug, Clone, PartialEq)]
pub struct CatenaryStep {
    /// Time at the end of the step [s].
    pub time: f64,
    /// Every pantograph, in the order given.
    pub pantographs: Vec<PantographState>,
    /// Number of slack droppers.
    pub slack_droppers: usize,
    /// Dropper-state iterations this step took (1 = the guess was consistent).
    pub iterations: usize,
    /// False if the iteration hit [`MAX_ITERATIONS`] (the last set was kept).
    pub converged: bool,
}

#[derive(Debug, Clone)]
struct Pantograph {
    placement: PantographPlacement,
    mats: PantographMatrices,
    ainv: [[f64; 2]; 2],
}

/// The catenary–pantographs subsystem (A): model, state and scratch space.
#[derive(Debug, Clone)]
pub struct CatenaryPantographs {
    params: CatenaryParams,
    statics: CatenaryStatics,
    basis: RitzBasis,
    speed: f64,
    dt: f64,
    n: usize,
    // Model (constant).
    omega: Vec<f64>,
    zeta: Vec<f64>,
    cmodal: Vec<f64>,
    dinv: Vec<f64>,
    phi: DMatrix<f64>,
    /// Dropper modal rows h_d = Φᵀe_d, row-major n_d × N.
    h: Vec<f64>,
    /// D⁻¹h_d rows.
    hd: Vec<f64>,
    /// h_dᵀD⁻¹h_e.
    gdd: Vec<f64>,
    /// Steady arm modal rows.
    sa: Vec<f64>,
    /// Contact-point table: row i = Φ_cᵀψ(i·dx).
    table: Vec<f64>,
    table_dx: f64,
    table_rows: usize,
    /// Residual contact wire flexibility on the table grid [m/N].
    residual_table: Vec<f64>,
    n0: Vec<f64>,
    kdrop: Vec<f64>,
    pantographs: Vec<Pantograph>,
    // State.
    time: f64,
    steps: u64,
    eta: Vec<f64>,
    etad: Vec<f64>,
    etadd: Vec<f64>,
    y: Vec<f64>,
    yd: Vec<f64>,
    ydd: Vec<f64>,
    slack: Vec<bool>,
    lost: Vec<bool>,
    delta: Vec<f64>,
    last: Vec<PantographState>,
    check: Vec<usize>,
    mark: Vec<bool>,
    // Scratch.
    g: Vec<Vec<f64>>,
    gd: Vec<Vec<f64>>,
    rw: Vec<f64>,
    zw: Vec<f64>,
    xw: Vec<f64>,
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

impl CatenaryPantographs {
    /// Build the model: statics, Ritz matrices, the modal decomposition and the tables.
    /// `speed` [m/s] is the common speed of the pantographs, `dt` [s] the time step.
    pub fn new(
        params: &CatenaryParams,
        pantographs: &[PantographPlacement],
        speed: f64,
        dt: f64,
    ) -> Result<Self, CatenaryError> {
        validate(params, pantographs, speed, dt)?;
        let statics = CatenaryStatics::new(params);
        let basis = RitzBasis::new(params);
        let n = basis.dofs();
        let lin = assemble(&basis, params, statics.messenger_sag);
        let k = &lin.wire_stiffness + &lin.dropper_stiffness;
        // Generalised eigenproblem K φ = ω² B φ via B = L Lᵀ.
        let chol = lin.mass.clone().cholesky().ok_or(CatenaryError::Singular(
            "mass matrix is not positive definite",
        ))?;
        let l = chol.l();
        let x = l
            .solve_lower_triangular(&k)
            .ok_or(CatenaryError::Singular("mass factor"))?;
        let mut a = l
            .solve_lower_triangular(&x.transpose())
            .ok_or(CatenaryError::Singular("mass factor"))?;
        a = (&a + a.transpose()) * 0.5;
        let eig = SymmetricEigen::new(a);
        let phi = l
            .transpose()
            .solve_upper_triangular(&eig.eigenvectors)
            .ok_or(CatenaryError::Singular("mass factor"))?;
        let omega: Vec<f64> = eig
            .eigenvalues
            .iter()
            .map(|&w2| w2.max(0.0).sqrt())
            .collect();
        // Modal damping: kinetic-energy-weighted mean of the wires' ratios.
        let mut zeta = vec![0.0; n];
        for (kmode, z) in zeta.iter_mut().enumerate() {
            let col = phi.column(kmode);
            let (mut em, mut ec) = (0.0, 0.0);
            for i in 0..n {
                em += lin.messenger_mass_diag[i] * col[i] * col[i];
                ec += lin.contact_mass_diag[i] * col[i] * col[i];
            }
            *z = (params.messenger.damping_ratio * em + params.contact_wire.damping_ratio * ec)
                / (em + ec);
        }
        let cmodal: Vec<f64> = omega.iter().zip(&zeta).map(|(w, z)| 2.0 * z * w).collect();
        let NewmarkConstants { a0, a1, .. } = NewmarkConstants::new(dt, GAMMA, BETA);
        let dinv: Vec<f64> = omega
            .iter()
            .zip(&cmodal)
            .map(|(w, c)| 1.0 / (w * w + a1 * c + a0))
            .collect();
        // Dropper and steady-arm modal rows.
        let nd = lin.dropper_vectors.len();
        let mut h = vec![0.0; nd * n];
        for (d, e) in lin.dropper_vectors.iter().enumerate() {
            let row = phi.tr_mul(e);
            h[d * n..(d + 1) * n].copy_from_slice(row.as_slice());
        }
        let mut hd = h.clone();
        for d in 0..nd {
            for (v, di) in hd[d * n..(d + 1) * n].iter_mut().zip(&dinv) {
                *v *= di;
            }
        }
        let mut gdd = vec![0.0; nd * nd];
        for d in 0..nd {
            for e in 0..nd {
                gdd[d * nd + e] = dot(&h[d * n..(d + 1) * n], &hd[e * n..(e + 1) * n]);
            }
        }
        let sxs = params.support_positions();
        let mut sa = vec![0.0; sxs.len() * n];
        for (i, &xs) in sxs.iter().enumerate() {
            let row = phi.tr_mul(&basis.contact_vector(xs));
            sa[i * n..(i + 1) * n].copy_from_slice(row.as_slice());
        }
        // Contact-point table.
        let nc = basis.contact_terms;
        let co = basis.contact_offset();
        let len = basis.length();
        let table_rows = TABLE_REFINEMENT * nc + 1;
        let table_dx = len / (table_rows - 1) as f64;
        let mut psi_t = DMatrix::zeros(nc, table_rows);
        let mut tmp = vec![0.0; nc];
        for i in 0..table_rows {
            basis.contact_values(i as f64 * table_dx, &mut tmp);
            psi_t.column_mut(i).copy_from_slice(&tmp);
        }
        let phi_c = phi.rows(co, nc);
        let gt = phi_c.tr_mul(&psi_t); // N × rows, column i contiguous
        let table = gt.as_slice().to_vec();
        let residual_table: Vec<f64> = (0..table_rows)
            .map(|i| {
                basis.contact_residual_flexibility(params.contact_wire.tension, i as f64 * table_dx)
            })
            .collect();
        let pants: Vec<Pantograph> = pantographs
            .iter()
            .map(|pl| {
                let mats = PantographMatrices::new(&pl.params);
                Pantograph {
                    placement: *pl,
                    mats,
                    ainv: mats.effective_inverse(a0, a1),
                }
            })
            .collect();
        let np = pants.len();
        let mut model = Self {
            params: params.clone(),
            n0: statics.dropper_tension.clone(),
            kdrop: lin.dropper_stiffness_eff.clone(),
            statics,
            basis,
            speed,
            dt,
            n,
            omega,
            zeta,
            cmodal,
            dinv,
            phi,
            h,
            hd,
            gdd,
            sa,
            table,
            table_dx,
            table_rows,
            residual_table,
            pantographs: pants,
            time: 0.0,
            steps: 0,
            eta: vec![0.0; n],
            etad: vec![0.0; n],
            etadd: vec![0.0; n],
            y: vec![0.0; 2 * np],
            yd: vec![0.0; 2 * np],
            ydd: vec![0.0; 2 * np],
            slack: vec![false; nd],
            lost: vec![false; np],
            delta: vec![0.0; nd],
            last: Vec::new(),
            check: Vec::with_capacity(nd),
            mark: vec![false; nd],
            g: vec![vec![0.0; n]; np],
            gd: vec![vec![0.0; n]; np],
            rw: vec![0.0; n],
            zw: vec![0.0; n],
            xw: vec![0.0; n],
        };
        // Initial state: static equilibrium; a pantograph starting inside the section applies
        // its static force suddenly, so the initial modal acceleration is F₀·g(x₀).
        model.apply_initial_acceleration();
        model.refresh_history();
        model.last = model.pantograph_states();
        Ok(model)
    }

    fn on_wire(&self, x: f64) -> bool {
        (0.0..=self.basis.length()).contains(&x)
    }

    /// Grid node i and the 4-point Lagrange weights of nodes i−1..=i+2 at x.
    fn table_weights(&self, x: f64) -> (usize, [f64; 4]) {
        let s = x / self.table_dx;
        let i = (s.floor() as isize).clamp(1, self.table_rows as isize - 3) as usize;
        let t = s - i as f64; // node i at t=0; nodes at -1,0,1,2
        (
            i,
            [
                -t * (t - 1.0) * (t - 2.0) / 6.0,
                (t + 1.0) * (t - 1.0) * (t - 2.0) / 2.0,
                -(t + 1.0) * t * (t - 2.0) / 2.0,
                (t + 1.0) * t * (t - 1.0) / 6.0,
            ],
        )
    }

    /// Modal vector of the contact wire displacement at x (4-point Lagrange interpolation).
    fn interpolate(&self, x: f64, out: &mut [f64]) {
        let n = self.n;
        let (i, w) = self.table_weights(x);
        let rows = [
            &self.table[(i - 1) * n..i * n],
            &self.table[i * n..(i + 1) * n],
            &self.table[(i + 1) * n..(i + 2) * n],
            &self.table[(i + 2) * n..(i + 3) * n],
        ];
        combine4(w, rows, &mut out[..n]);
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
        let n = self.n;
        let nd = self.slack.len();
        let dt = self.dt;
        let NewmarkConstants {
            a0,
            a1,
            a2,
            a3,
            a4,
            a5,
            ..
        } = self.newmark_constants();
        let t1 = self.time + dt;
        // Contact point vectors at t1.
        let mut xs = [0.0; 2];
        let mut on = [false; 2];
        for p in 0..np {
            xs[p] = self.pantographs[p].placement.start + self.speed * t1;
            on[p] = self.on_wire(xs[p]);
            if on[p] {
                let mut g = std::mem::take(&mut self.g[p]);
                self.interpolate(xs[p], &mut g);
                for ((gd, gv), di) in self.gd[p].iter_mut().zip(&g).zip(&self.dinv) {
                    *gd = gv * di;
                }
                self.g[p] = g;
            }
        }
        // Contact springs in series with the residual flexibility of the wire at the contact.
        let mut kc = [0.0; 2];
        for p in 0..np {
            kc[p] = self.contact_stiffness_at(p, xs[p]);
        }
        // History part of the right-hand side (computed by the previous update).
        let mut rhist = std::mem::take(&mut self.rw);
        let mut rp_hist = [0.0; 4];
        for p in 0..np {
            let m = &self.pantographs[p].mats;
            for i in 0..2 {
                let j = 2 * p + i;
                let hist_m = a0 * self.y[j] + a2 * self.yd[j] + a3 * self.ydd[j];
                rp_hist[j] = m.mass[i] * hist_m;
                for c in 0..2 {
                    let jj = 2 * p + c;
                    rp_hist[j] +=
                        m.damping[i][c] * (a1 * self.y[jj] + a4 * self.yd[jj] + a5 * self.ydd[jj]);
                }
            }
            let pp = &self.pantographs[p].placement.params;
            rp_hist[2 * p + 1] +=
                pp.lower_stiffness * base[p].displacement + pp.lower_damping * base[p].velocity;
        }
        let kappa = self.params.droppers.compressive_factor;
        // The droppers judged in this step.
        let mut check = std::mem::take(&mut self.check);
        check.clear();
        match self.params.dropper_check {
            DropperCheck::All => check.extend(0..nd),
            DropperCheck::Window {
                behind,
                ahead,
                sweep_every,
            } => {
                let sweep = sweep_every.max(1);
                let phase = (self.steps % sweep as u64) as usize;
                let xd = &self.statics.dropper_x;
                let mut mark = std::mem::take(&mut self.mark);
                mark.iter_mut().for_each(|m| *m = false);
                for &x in &xs[..np] {
                    let lo = xd.partition_point(|&v| v < x - behind);
                    let hi = xd.partition_point(|&v| v <= x + ahead);
                    mark[lo..hi].iter_mut().for_each(|m| *m = true);
                }
                for d in 0..nd {
                    if mark[d] || self.slack[d] || d % sweep == phase {
                        check.push(d);
                    }
                }
                self.mark = mark;
            }
        }
        let mut iterations = 0;
        let mut converged = false;
        let mut zp = [0.0; 4];
        let mut xp = [0.0; 4];
        let mut slack_list: Vec<usize> = Vec::new();
        let mut fc = [0.0; 2];
        let mut wc = [0.0; 2];
        while iterations < MAX_ITERATIONS {
            iterations += 1;
            slack_list.clear();
            slack_list.extend((0..nd).filter(|&d| self.slack[d]));
            // Forces: static contact forces, slack-dropper corrections.
            // z = D⁻¹(r_hist + forces), with D⁻¹g and D⁻¹h stored.
            let zw = &mut self.zw;
            mul_into(&rhist, &self.dinv, zw);
            for p in 0..np {
                if on[p] && !self.lost[p] {
                    axpy(
                        self.pantographs[p].placement.params.static_force,
                        &self.gd[p],
                        zw,
                    );
                }
            }
            for &d in &slack_list {
                axpy((1.0 - kappa) * self.n0[d], &self.hd[d * n..(d + 1) * n], zw);
            }
            let mut rp = rp_hist;
            for p in 0..np {
                if self.lost[p] {
                    rp[2 * p] += self.pantographs[p].placement.params.static_force;
                }
                let ai = &self.pantographs[p].ainv;
                zp[2 * p] = ai[0][0] * rp[2 * p] + ai[0][1] * rp[2 * p + 1];
                zp[2 * p + 1] = ai[1][0] * rp[2 * p] + ai[1][1] * rp[2 * p + 1];
            }
            // Woodbury columns: engaged contacts first, then slack droppers.
            let contacts: Vec<usize> = (0..np).filter(|&p| !self.lost[p]).collect();
            let r = contacts.len() + slack_list.len();
            let mut cap = vec![0.0; r * r];
            let mut rhs = vec![0.0; r];
            for (i, &p) in contacts.iter().enumerate() {
                let ks = kc[p];
                for (j, &q) in contacts.iter().enumerate().skip(i) {
                    let mut v = 0.0;
                    if on[p] && on[q] {
                        v += dot(&self.g[p], &self.gd[q]);
                    }
                    if p == q {
                        v += 1.0 / ks + self.pantographs[p].ainv[0][0];
                    }
                    cap[i * r + j] = v;
                    cap[j * r + i] = v;
                }
                for (jd, &d) in slack_list.iter().enumerate() {
                    let j = contacts.len() + jd;
                    let v = if on[p] {
                        -dot(&self.gd[p], &self.h[d * n..(d + 1) * n])
                    } else {
                        0.0
                    };
                    cap[i * r + j] = v;
                    cap[j * r + i] = v;
                }
                rhs[i] = zp[2 * p] - if on[p] { dot(&self.g[p], zw) } else { 0.0 };
            }
            for (id, &d) in slack_list.iter().enumerate() {
                let i = contacts.len() + id;
                for (jd, &e) in slack_list.iter().enumerate() {
                    cap[i * r + contacts.len() + jd] = self.gdd[d * nd + e];
                }
                cap[i * r + i] += -1.0 / ((1.0 - kappa) * self.kdrop[d]);
                rhs[i] = dot(&self.h[d * n..(d + 1) * n], zw);
            }
            let yv = solve_dense(&mut cap, &mut rhs, r)
                .ok_or(CatenaryError::Singular("Woodbury capacitance matrix"))?;
            // x = z − A0⁻¹ U y.
            let xw = &mut self.xw;
            xw.copy_from_slice(zw);
            xp = zp;
            for (i, &p) in contacts.iter().enumerate() {
                if on[p] {
                    axpy(yv[i], &self.gd[p], xw); // column wire part is −g
                }
                let ai = &self.pantographs[p].ainv;
                xp[2 * p] -= ai[0][0] * yv[i];
                xp[2 * p + 1] -= ai[1][0] * yv[i];
            }
            for (id, &d) in slack_list.iter().enumerate() {
                axpy(-yv[contacts.len() + id], &self.hd[d * n..(d + 1) * n], xw);
            }
            // Judge droppers and contacts on the total forces.
            let mut changed = false;
            for chunk in check.chunks(4) {
                let row = |k: usize| {
                    let d = chunk[k.min(chunk.len() - 1)];
                    &self.h[d * n..(d + 1) * n]
                };
                let deltas = dot4([row(0), row(1), row(2), row(3)], xw);
                for (&d, &delta) in chunk.iter().zip(&deltas) {
                    self.delta[d] = delta;
                    let s = self.n0[d] + self.kdrop[d] * delta < 0.0;
                    if s != self.slack[d] {
                        self.slack[d] = s;
                        changed = true;
                    }
                }
            }
            for p in 0..np {
                let pp = &self.pantographs[p].placement.params;
                wc[p] = if on[p] { dot(&self.g[p], xw) } else { 0.0 };
                let f = pp.static_force + kc[p] * (xp[2 * p] - wc[p]);
                fc[p] = f;
                let l = pp.unilateral && f < 0.0;
                if l != self.lost[p] {
                    self.lost[p] = l;
                    changed = true;
                }
            }
            if !changed {
                converged = true;
                break;
            }
        }
        // Newmark update.
        let kn = self.newmark_constants();
        newmark_update(
            &kn,
            &self.xw,
            &self.cmodal,
            &mut self.eta,
            &mut self.etad,
            &mut self.etadd,
            &mut rhist,
        );
        for j in 0..2 * np {
            let acc = a0 * (xp[j] - self.y[j]) - a2 * self.yd[j] - a3 * self.ydd[j];
            self.yd[j] += dt * ((1.0 - GAMMA) * self.ydd[j] + GAMMA * acc);
            self.ydd[j] = acc;
            self.y[j] = xp[j];
        }
        self.rw = rhist;
        self.check = check;
        self.time = t1;
        self.steps += 1;
        let mut states = Vec::with_capacity(np);
        for p in 0..np {
            states.push(PantographState {
                position: xs[p],
                contact_force: if self.lost[p] { 0.0 } else { fc[p] },
                head: self.y[2 * p],
                frame: self.y[2 * p + 1],
                wire: wc[p],
                on_wire: on[p],
            });
        }
        let finite = states
            .iter()
            .all(|s| s.contact_force.is_finite() && s.head.is_finite())
            && self.delta.iter().all(|d| d.is_finite());
        if !finite {
            return Err(CatenaryError::NonFinite {
                subsystem: "catenary-pantographs (A)",
                time: t1,
            });
        }
        self.last = states.clone();
        Ok(CatenaryStep {
            time: t1,
            pantographs: states,
            slack_droppers: self.slack.iter().filter(|&&s| s).count(),
            iterations,
            converged,
        })
    }

    /// Effective contact stiffness of pantograph p at x [N/m].
    fn contact_stiffness_at(&self, p: usize, x: f64) -> f64 {
        let ks = self.pantographs[p].placement.params.contact_stiffness;
        if self.params.residual_flexibility && self.on_wire(x) {
            let (i, w) = self.table_weights(x);
            let r: f64 = (0..4).map(|k| w[k] * self.residual_table[i - 1 + k]).sum();
            1.0 / (1.0 / ks + r.max(0.0))
        } else {
            ks
        }
    }

    fn newmark_constants(&self) -> NewmarkConstants {
        NewmarkConstants::new(self.dt, GAMMA, BETA)
    }

    fn refresh_history(&mut self) {
        let kn = self.newmark_constants();
        newmark_history(
            &kn,
            &self.cmodal,
            &self.eta,
            &self.etad,
            &self.etadd,
            &mut self.rw,
        );
    }

    fn pantograph_states(&self) -> Vec<PantographState> {
        (0..self.pantographs.len())
            .map(|p| {
                let pl = &self.pantographs[p].placement;
                let x = pl.start + self.speed * self.time;
                let wire = self.contact_wire_shape(&[x])[0];
                let f =
                    pl.params.static_force + pl.params.contact_stiffness * (self.y[2 * p] - wire);
                PantographState {
                    position: x,
                    contact_force: if self.lost[p] { 0.0 } else { f },
                    head: self.y[2 * p],
                    frame: self.y[2 * p + 1],
                    wire,
                    on_wire: self.on_wire(x),
                }
            })
            .collect()
    }

    /// Time [s].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Time step [s].
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Speed of the pantographs [m/s].
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// The parameters the model was built from.
    pub fn params(&self) -> &CatenaryParams {
        &self.params
    }

    /// The static state (dropper pre-tensions, messenger sag, geometry).
    pub fn statics(&self) -> &CatenaryStatics {
        &self.statics
    }

    /// The Ritz basis.
    pub fn basis(&self) -> &RitzBasis {
        &self.basis
    }

    /// Number of generalised coordinates (= modes) of the catenary.
    pub fn dofs(&self) -> usize {
        self.n
    }

    /// Natural frequencies of the linear catenary (taut droppers) [Hz], ascending.
    pub fn natural_frequencies(&self) -> Vec<f64> {
        let mut f: Vec<f64> = self
            .omega
            .iter()
            .map(|w| w / (2.0 * std::f64::consts::PI))
            .collect();
        f.sort_by(f64::total_cmp);
        f
    }

    /// Modal damping ratios, in the order of the modes.
    pub fn damping_ratios(&self) -> &[f64] {
        &self.zeta
    }

    /// The pantograph states after the last step (or at t = 0).
    pub fn pantograph_state(&self) -> &[PantographState] {
        &self.last
    }

    /// Which droppers are slack (in the order of [`CatenaryParams::dropper_positions`]). With
    /// [`DropperCheck::Window`] a dropper outside the windows is re-judged only every
    /// `sweep_every` steps, so its flag can be that many steps old.
    pub fn slack_droppers(&self) -> &[bool] {
        &self.slack
    }

    /// Dynamic dropper elongations Δ = w_m − w_c at the droppers [m] (evaluated now for all
    /// droppers: O(N) each).
    pub fn dropper_elongations(&self) -> Vec<f64> {
        let n = self.n;
        (0..self.slack.len())
            .map(|d| dot(&self.h[d * n..(d + 1) * n], &self.eta))
            .collect()
    }

    /// Static dropper pre-tensions N₀ [N].
    pub fn dropper_pretensions(&self) -> &[f64] {
        &self.n0
    }

    /// Effective tensile dropper stiffnesses (k in series with the residual flexibility of the
    /// wires when that correction is on) [N/m].
    pub fn dropper_stiffness(&self) -> &[f64] {
        &self.kdrop
    }

    /// Total dropper forces (pre-tension + dynamic; κ-scaled when slack) [N].
    pub fn dropper_forces(&self) -> Vec<f64> {
        let kappa = self.params.droppers.compressive_factor;
        self.n0
            .iter()
            .zip(&self.dropper_elongations())
            .zip(&self.kdrop)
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
        let n = self.n;
        (0..self.statics.steady_arm_x.len())
            .map(|i| dot(&self.sa[i * n..(i + 1) * n], &self.eta))
            .collect()
    }

    /// The modal row `Φᵀ·v` of a linear functional `v` of the Ritz coordinates (for instance
    /// the shape functions of a wire at a point, [`RitzBasis::contact_vector`]): its dot
    /// product with [`Self::modal_coordinates`] is the functional's current value. Lets a
    /// caller that samples the same points many times precompute their rows once.
    pub fn modal_row(&self, v: &nalgebra::DVector<f64>) -> Vec<f64> {
        self.phi.tr_mul(v).as_slice().to_vec()
    }

    /// [`Self::modal_row`] of many functionals at once: column `i` of the result is the modal
    /// row of column `i` of `functionals` (N × m). One matrix product (blocked, cache-friendly)
    /// instead of m matrix–vector products.
    pub fn modal_rows(&self, functionals: &nalgebra::DMatrix<f64>) -> nalgebra::DMatrix<f64> {
        self.phi.transpose() * functionals
    }

    /// The modal coordinates η (q = Φη) of the current state.
    pub fn modal_coordinates(&self) -> &[f64] {
        &self.eta
    }

    /// Contact wire uplift at steady arm `i` [m].
    pub fn steady_arm_uplift_at(&self, i: usize) -> f64 {
        let n = self.n;
        dot(&self.sa[i * n..(i + 1) * n], &self.eta)
    }

    /// Generalised (Ritz) coordinates q = Φη.
    pub fn ritz_coordinates(&self) -> Vec<f64> {
        (&self.phi * nalgebra::DVector::from_column_slice(&self.eta))
            .as_slice()
            .to_vec()
    }

    /// Both wires' displacements (upward, from static equilibrium) at the given x [m]:
    /// `(contact wire, messenger)`, from one evaluation of the Ritz coordinates (O(N²) + O(N)
    /// per point: meant for the display rate, not every step).
    pub fn wire_shapes(&self, xs: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let q = self.ritz_coordinates();
        (
            xs.iter()
                .map(|&x| self.basis.contact_displacement(&q, x))
                .collect(),
            xs.iter()
                .map(|&x| self.basis.messenger_displacement(&q, x))
                .collect(),
        )
    }

    /// Contact wire displacement (upward, from static equilibrium) at the given x [m].
    pub fn contact_wire_shape(&self, xs: &[f64]) -> Vec<f64> {
        let q = self.ritz_coordinates();
        xs.iter()
            .map(|&x| self.basis.contact_displacement(&q, x))
            .collect()
    }

    /// Messenger displacement (upward, from static equilibrium) at the given x [m].
    pub fn messenger_shape(&self, xs: &[f64]) -> Vec<f64> {
        let q = self.ritz_coordinates();
        xs.iter()
            .map(|&x| self.basis.messenger_displacement(&q, x))
            .collect()
    }

    /// Dropper end points in the drawn geometry, `(x, z_top, z_bottom)` [m]: z from the
    /// contact wire registration height, static geometry plus the dynamic displacements.
    pub fn dropper_endpoints(&self) -> Vec<(f64, f64, f64)> {
        let q = self.ritz_coordinates();
        self.statics
            .dropper_x
            .iter()
            .zip(&self.statics.dropper_contact_height)
            .map(|(&x, &z)| {
                (
                    x,
                    self.statics.messenger_height(x) + self.basis.messenger_displacement(&q, x),
                    z + self.basis.contact_displacement(&q, x),
                )
            })
            .collect()
    }

    /// Static response of the linear catenary (all droppers taut, no pantograph) to an upward
    /// point force `force` [N] on the contact wire at `x_force`: the Ritz coordinates
    /// `q = K⁻¹ f = Φ diag(ω⁻²) Φᵀ f`.
    pub fn static_response(&self, x_force: f64, force: f64) -> Vec<f64> {
        let f = self.basis.contact_vector(x_force) * force;
        let mut eta = self.phi.tr_mul(&f);
        for (e, w) in eta.iter_mut().zip(&self.omega) {
            *e /= w * w;
        }
        (&self.phi * eta).as_slice().to_vec()
    }

    /// Static elasticity of the contact wire: uplift at x per unit upward force at x [m/N]
    /// (linear catenary, droppers taut), including the residual flexibility of the truncated
    /// contact wire series at x when that correction is on (as the contact spring sees it).
    pub fn static_elasticity(&self, xs: &[f64]) -> Vec<f64> {
        let t = self.params.contact_wire.tension;
        xs.iter()
            .map(|&x| {
                let ritz = self
                    .basis
                    .contact_displacement(&self.static_response(x, 1.0), x);
                if self.params.residual_flexibility {
                    ritz + self.basis.contact_residual_flexibility(t, x)
                } else {
                    ritz
                }
            })
            .collect()
    }

    /// Mechanical energy of the linear system (wires, taut droppers, pantographs, engaged
    /// contact springs) [J]; conserved by an undamped step without slack droppers.
    pub fn energy(&self) -> f64 {
        let mut e = 0.0;
        for k in 0..self.n {
            e += 0.5 * (self.etad[k].powi(2) + (self.omega[k] * self.eta[k]).powi(2));
        }
        for (p, pan) in self.pantographs.iter().enumerate() {
            let m = &pan.mats;
            let (y, yd) = (&self.y[2 * p..2 * p + 2], &self.yd[2 * p..2 * p + 2]);
            for i in 0..2 {
                e += 0.5 * m.mass[i] * yd[i] * yd[i];
                for j in 0..2 {
                    e += 0.5 * y[i] * m.stiffness[i][j] * y[j];
                }
            }
            if !self.lost[p] {
                let s = &self.last[p];
                e += 0.5 * self.contact_stiffness_at(p, s.position) * (s.head - s.wire).powi(2);
            }
        }
        e
    }

    /// Return to the initial state (t = 0, static equilibrium, pantographs at their starts).
    pub fn reset(&mut self) {
        self.time = 0.0;
        self.steps = 0;
        for v in [&mut self.eta, &mut self.etad, &mut self.etadd] {
            v.iter_mut().for_each(|x| *x = 0.0);
        }
        for v in [&mut self.y, &mut self.yd, &mut self.ydd] {
            v.iter_mut().for_each(|x| *x = 0.0);
        }
        self.slack.iter_mut().for_each(|s| *s = false);
        self.lost.iter_mut().for_each(|s| *s = false);
        self.delta.iter_mut().for_each(|s| *s = 0.0);
        self.apply_initial_acceleration();
        self.refresh_history();
        self.last = self.pantograph_states();
    }

    fn apply_initial_acceleration(&mut self) {
        for p in 0..self.pantographs.len() {
            let x = self.pantographs[p].placement.start;
            if self.on_wire(x) {
                let f0 = self.pantographs[p].placement.params.static_force;
                let mut g = vec![0.0; self.n];
                self.interpolate(x, &mut g);
                axpy(f0, &g, &mut self.etadd);
            }
        }
    }

    /// Set the modal displacements and velocities (for verification: free vibration).
    pub fn set_modal_state(&mut self, eta: &[f64], etad: &[f64]) {
        self.eta.copy_from_slice(eta);
        self.etad.copy_from_slice(etad);
        for k in 0..self.n {
            self.etadd[k] = -self.omega[k].powi(2) * self.eta[k] - self.cmodal[k] * self.etad[k];
        }
        self.refresh_history();
        self.last = self.pantograph_states();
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
    validate(params, pantographs, speed, dt)
}

fn validate(
    p: &CatenaryParams,
    pants: &[PantographPlacement],
    speed: f64,
    dt: f64,
) -> Result<(), CatenaryError> {
    check("dt", dt, dt > 0.0, "> 0 s")?;
    check("speed", speed, speed >= 0.0, ">= 0 m/s")?;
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
    check(
        "pantographs",
        pants.len() as f64,
        pants.len() <= 2,
        "at most 2",
    )?;
    for pl in pants {
        let q = &pl.params;
        for (name, v) in [
            ("pantograph.head_mass", q.head_mass),
            ("pantograph.frame_mass", q.frame_mass),
            ("pantograph.contact_stiffness", q.contact_stiffness),
        ] {
            check(name, v, v > 0.0, "> 0")?;
        }
        for (name, v) in [
            ("pantograph.upper_stiffness", q.upper_stiffness),
            ("pantograph.lower_stiffness", q.lower_stiffness),
            ("pantograph.upper_damping", q.upper_damping),
            ("pantograph.lower_damping", q.lower_damping),
        ] {
            check(name, v, v >= 0.0, ">= 0")?;
        }
        check("pantograph.start", pl.start, true, "finite")?;
        check("pantograph.static_force", q.static_force, true, "finite")?;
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
