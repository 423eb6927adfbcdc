//! Hertz wheel–rail contact with loss of contact (docs/model.md §2.5), the paper's announced
//! extension ("the Hertz contact spring between wheelsets and rails that will allow accounting
//! for the loss of contact").
//!
//! ## The contact law
//!
//! Each wheel is a non-linear spring `F = C_H·δ^{3/2}` for a compression `δ > 0` and `F = 0`
//! otherwise, with `C_H = G^{−3/2}` and the contact constant of a worn (LM) tread
//! `G = 3.86·R^{−0.115}·10⁻⁸ m/N^{2/3}`, R the wheel radius [m] (Zhai, *Vehicle–Track Coupled
//! Dynamics*, Springer 2020; Zhai, Wang & Cai 2009, *Vehicle System Dynamics* 47(11)).
//! The beam stands for both rails and a wheelset has two wheels, so the wheelset–beam force is
//! `N = 2·C_H·δ^{3/2}`. The compression is measured from the undeformed contact:
//! `δ = δ₀ + z_w − hᵀq + r(x)`, with `δ₀ = (P/(2·C_H))^{2/3}` the static compression under the
//! static wheelset load P, `z_w` the wheelset's dynamic displacement (positive downwards),
//! `hᵀq` the rail deflection under it and `r(x)` the rail profile (positive upwards,
//! [`super::irregularity`]).
//!
//! ## The step
//!
//! The wheelsets are now free DOFs: each unit has its sprung DOFs `y` and its wheelset DOFs
//! `z`, `u = (y, z)`, with `M_u·u'' + C_u·u' + K_u·u = (0, P − N)` (the 10-DOF model of the
//! paper, Fig. 4, wheelsets included). Newmark's equations at `t_{n+1}` are linear in the
//! displacements for given contact forces:
//!
//! ```text
//!   A·q   = r_b + Σ_i h_i·N_i      ⇒  hᵀ_i q = w_i⁰ + Σ_j G_ij·N_j,   G_ij = h_iᵀ·A⁻¹·h_j
//!   A_u·u = b_u − Σ_i e_i·N_i      ⇒  z_i    = z_i⁰ − Σ_k E_ik·N_k,   E = (A_u⁻¹)_zz
//! ```
//!
//! with `A` the beam's effective matrix (factored once, as in full contact, [`super`]) and
//! `A_u = a0·M_u + a1·C_u + K_u` inverted once. The compressions then satisfy the small
//! non-linear system `δ = δ⁰ − H·N(δ)`, `H = E + G` (symmetric, positive definite: the
//! compliance of the contact points), solved by Newton's method from the previous step's
//! compressions. `N(δ)` is monotone and `H` positive, so the solution is unique; the iteration
//! stops when the largest correction is below [`NEWTON_TOLERANCE`]·δ₀, and fails (a stop
//! reason of the run, [`TrainTrackError::HertzNotConverged`]) after [`NEWTON_MAX_ITERATIONS`].
//! One banded solve of the beam and one product per unit then give the new state.
//!
//! A loss of contact (δ ≤ 0, so N = 0) is an event: every transition from contact to no contact
//! of any wheelset is counted ([`HertzState::losses`]).

use nalgebra::DMatrix;

use super::beam::BeamPoint;
use super::{local_dot, mat_vec, solve_banded_in_place, TrainTrack};
use super::{TrainTrackError, TrainTrackModel, TrainTrackState, UnitModel};
use crate::solver::banded::dot;
use crate::solver::{kernels, Newmark};

/// Default wheel radius [m]: the Shinkansen's 860 mm new wheel diameter.
pub const DEFAULT_WHEEL_RADIUS: f64 = 0.43;
/// Wheels per wheelset, each a Hertz spring on its rail.
pub const WHEELS_PER_AXLE: f64 = 2.0;
/// Convergence criterion of the Newton iteration: the largest correction of a compression
/// relative to the static compression δ₀.
pub const NEWTON_TOLERANCE: f64 = 1e-10;
/// Iterations after which the Newton iteration is declared failed.
pub const NEWTON_MAX_ITERATIONS: usize = 50;

/// The Hertz contact of one wheel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzContact {
    /// `C_H` of one wheel [N/m^{3/2}].
    pub coefficient: f64,
}

impl HertzContact {
    /// `C_H = G^{−3/2}`, `G = 3.86·R^{−0.115}·10⁻⁸ m/N^{2/3}` (worn tread; Zhai 2020).
    pub fn from_wheel_radius(radius: f64) -> Self {
        let g = 3.86e-8 * radius.powf(-0.115);
        Self {
            coefficient: g.powf(-1.5),
        }
    }

    /// `2·C_H`: the wheelset's two wheels in parallel [N/m^{3/2}].
    pub fn axle_coefficient(&self) -> f64 {
        WHEELS_PER_AXLE * self.coefficient
    }

    /// Static compression under the wheelset load `load` [m]: `(P/(2·C_H))^{2/3}`.
    pub fn static_compression(&self, load: f64) -> f64 {
        (load / self.axle_coefficient()).powf(2.0 / 3.0)
    }

    /// Wheelset force at the compression `delta` [N] (zero without contact).
    pub fn force(&self, delta: f64) -> f64 {
        if delta > 0.0 {
            self.axle_coefficient() * delta * delta.sqrt()
        } else {
            0.0
        }
    }

    /// Tangent stiffness of the wheelset contact at the compression `delta`, `dN/dδ` [N/m].
    pub fn tangent(&self, delta: f64) -> f64 {
        if delta > 0.0 {
            1.5 * self.axle_coefficient() * delta.sqrt()
        } else {
            0.0
        }
    }
}

/// The constant part of the Hertz step.
#[derive(Debug, Clone)]
pub(super) struct HertzModel {
    pub(super) contact: HertzContact,
    /// Static compression δ₀ [m].
    pub(super) delta0: f64,
    /// `M_u`, `C_u` of the unit with its wheelsets, `(y, z)`.
    mass: DMatrix<f64>,
    damping: DMatrix<f64>,
    /// `A_u⁻¹`.
    inv: DMatrix<f64>,
}

/// The full mass, damping and stiffness matrices of a unit with its wheelsets free, DOFs
/// `(y, z)`: the sprung matrices of [`UnitModel`] (wheelsets held) bordered by the primary
/// suspension's coupling `−k₁·a_i`, `−c₁·a_i` and the wheelset masses.
pub fn unit_with_wheelsets(unit: &UnitModel) -> [DMatrix<f64>; 3] {
    let (nd, nw) = (unit.dofs(), unit.wheelsets());
    let nf = nd + nw;
    let mut m = DMatrix::zeros(nf, nf);
    let mut c = DMatrix::zeros(nf, nf);
    let mut k = DMatrix::zeros(nf, nf);
    m.view_mut((0, 0), (nd, nd)).copy_from(&unit.mass);
    c.view_mut((0, 0), (nd, nd)).copy_from(&unit.damping);
    k.view_mut((0, 0), (nd, nd)).copy_from(&unit.stiffness);
    for (i, a) in unit.attach.iter().enumerate() {
        let zi = nd + i;
        m[(zi, zi)] = unit.wheelset_mass;
        k[(zi, zi)] = unit.primary_stiffness;
        c[(zi, zi)] = unit.primary_damping;
        for r in 0..nd {
            k[(r, zi)] = -unit.primary_stiffness * a[r];
            k[(zi, r)] = k[(r, zi)];
            c[(r, zi)] = -unit.primary_damping * a[r];
            c[(zi, r)] = c[(r, zi)];
        }
    }
    [m, c, k]
}

impl HertzModel {
    pub(super) fn new(
        contact: HertzContact,
        unit: &UnitModel,
        newmark: &Newmark,
    ) -> Result<Self, TrainTrackError> {
        let [mass, damping, stiffness] = unit_with_wheelsets(unit);
        let a = newmark.a0 * &mass + newmark.a1 * &damping + &stiffness;
        let inv = a.try_inverse().ok_or(TrainTrackError::SingularVehicle)?;
        Ok(Self {
            contact,
            delta0: contact.static_compression(unit.static_load),
            mass,
            damping,
            inv,
        })
    }
}

/// The wheelsets' state with Hertz contact (flat, unit after unit).
#[derive(Debug, Clone, PartialEq)]
pub struct HertzState {
    /// Wheelset displacements from the static equilibrium on a rigid track, positive
    /// downwards [m].
    pub z: Vec<f64>,
    /// Their velocities.
    pub zd: Vec<f64>,
    /// Their accelerations.
    pub zdd: Vec<f64>,
    /// Wheel–rail compression of every wheelset [m] (≤ 0: no contact).
    pub compression: Vec<f64>,
    /// Loss-of-contact events so far (transitions from contact to no contact, all wheelsets).
    pub losses: u64,
    /// Newton iterations of the last step.
    pub iterations: usize,
    /// Most Newton iterations of one step so far.
    pub max_iterations: usize,
}

impl HertzState {
    pub(super) fn at_rest(wheels: usize, delta0: f64) -> Self {
        Self {
            z: vec![0.0; wheels],
            zd: vec![0.0; wheels],
            zdd: vec![0.0; wheels],
            compression: vec![delta0; wheels],
            losses: 0,
            iterations: 0,
            max_iterations: 0,
        }
    }

    /// Wheelsets out of contact now.
    pub fn out_of_contact(&self) -> usize {
        self.compression.iter().filter(|d| **d <= 0.0).count()
    }
}

/// At t = 0 with a rail profile, the free wheelsets start on it as they would in full contact:
/// `z = −r`, `z' = −v·r'` at the static compression (the rail is undeflected at rest), with the
/// accelerations of the equations of motion (the sprung bodies at rest, pulled by the primary
/// springs). Starting them level instead would drop every wheelset onto a sloping profile at
/// the speed `v·r'` (0.1 m/s for a 1 mrad slope at 100 m/s), an impact the lightly damped
/// wheelset on its Hertz spring answers with a train of bounces.
pub(super) fn follow_profile_at_start(model: &TrainTrackModel, state: &mut TrainTrackState) {
    let unit = &model.unit;
    let profile = &model.params.track.profile;
    let v = model.params.train.speed;
    let (nd, nw) = (unit.dofs(), unit.wheelsets());
    let Some(h) = state.hertz.as_mut() else {
        return;
    };
    let mass_inv = unit.mass.clone().try_inverse();
    for u in 0..model.params.train.units {
        let xc = model.body_centre(u, 0.0);
        let mut drive = nalgebra::DVector::zeros(nd);
        for (axle, off) in unit.axle_offsets.iter().enumerate() {
            let r = profile.at(xc + off);
            let i = u * nw + axle;
            h.z[i] = -r.elevation;
            h.zd[i] = -v * r.slope;
            let spring = unit.primary_stiffness * h.z[i] + unit.primary_damping * h.zd[i];
            h.zdd[i] = -spring / unit.wheelset_mass;
            drive += &unit.attach[axle] * spring;
        }
        if let Some(mi) = &mass_inv {
            let ydd = mi * drive;
            state.ydd[u * nd..(u + 1) * nd].copy_from_slice(ydd.as_slice());
        }
    }
}

/// Work buffers of the Hertz step.
#[derive(Debug, Clone, Default)]
pub(super) struct HertzScratch {
    /// Unit right-hand sides, then their free responses `A_u⁻¹·b_u`, flat `(y, z)` per unit.
    b: Vec<f64>,
    free: Vec<f64>,
    pa: Vec<f64>,
    pv: Vec<f64>,
    points: Vec<Option<BeamPoint>>,
    /// `δ⁰`.
    delta_free: Vec<f64>,
    /// Compliance `H`, row-major.
    h: Vec<f64>,
    /// Per row, the columns of H that may be non-zero.
    rows: Vec<(usize, usize)>,
    jac: Vec<f64>,
    res: Vec<f64>,
    delta: Vec<f64>,
    force: Vec<f64>,
}

impl TrainTrack {
    /// The step with Hertz contact (see the module documentation). The beam's part (right-hand
    /// side, window, solve, Newmark update, support) is that of the full-contact step.
    pub(super) fn step_hertz(
        &mut self,
        t1: f64,
        (w0, w1, full): (usize, usize, bool),
    ) -> Result<(), TrainTrackError> {
        let m = &self.model;
        let Some(hz) = m.hertz.as_ref() else {
            unreachable!("step_hertz without a Hertz model")
        };
        let nm = m.newmark;
        let s = &mut self.state;
        let sc = &mut self.scratch;
        let Some(hs) = s.hertz.as_mut() else {
            unreachable!("a Hertz model with a full-contact state")
        };
        // The beam's right-hand side on the window, as in full contact.
        sc.history_rhs(m, (w0, w1));
        let w = &mut sc.hertz;
        let unit = &m.unit;
        let (nd, nwu) = (unit.dofs(), unit.wheelsets());
        let nf = nd + nwu;
        let units = m.params.train.units;
        let na = units * nwu;
        let profile = &m.params.track.profile;

        // Units: b_u = M_u·p_a + C_u·p_v + (roof forces, P), and the free response A_u⁻¹·b_u.
        w.b.resize(units * nf, 0.0);
        w.free.resize(units * nf, 0.0);
        w.pa.resize(nf, 0.0);
        w.pv.resize(nf, 0.0);
        for u in 0..units {
            for k in 0..nd {
                let i = u * nd + k;
                w.pa[k] = nm.acceleration_history(s.y[i], s.yd[i], s.ydd[i]);
                w.pv[k] = nm.velocity_history(s.y[i], s.yd[i], s.ydd[i]);
            }
            for k in 0..nwu {
                let i = u * nwu + k;
                w.pa[nd + k] = nm.acceleration_history(hs.z[i], hs.zd[i], hs.zdd[i]);
                w.pv[nd + k] = nm.velocity_history(hs.z[i], hs.zd[i], hs.zdd[i]);
            }
            let b = &mut w.b[u * nf..(u + 1) * nf];
            mat_vec(&hz.mass, &w.pa, b);
            for (r, br) in b.iter_mut().enumerate() {
                *br += (0..nf).map(|c| hz.damping[(r, c)] * w.pv[c]).sum::<f64>();
            }
            for bz in &mut b[nd..] {
                *bz += unit.static_load;
            }
        }
        for (mount, &f) in m.params.train.pantographs.iter().zip(&self.roof_forces) {
            let i = mount.unit * nf;
            w.b[i] += f;
            w.b[i + 1] += mount.offset_from_body_centre * f;
        }
        for u in 0..units {
            let r = u * nf..(u + 1) * nf;
            mat_vec(&hz.inv, &w.b[r.clone()], &mut w.free[r]);
        }

        // Every wheelset: where it is, and its free compression δ⁰.
        w.points.clear();
        w.delta_free.clear();
        for u in 0..units {
            let xc = m.body_centre(u, t1);
            for (axle, off) in unit.axle_offsets.iter().enumerate() {
                let x = xc + off;
                let point = m.mesh.point(x);
                let rail = point.as_ref().map_or(0.0, |p| {
                    (0..4)
                        .filter_map(|k| {
                            p.dofs[k].map(|d| p.shape.n[k] * m.inverse.row_dot(d, &sc.rhs))
                        })
                        .sum()
                });
                let r = if profile.is_empty() {
                    0.0
                } else {
                    profile.at(x).elevation
                };
                w.delta_free
                    .push(hz.delta0 + w.free[u * nf + nd + axle] - rail + r);
                w.points.push(point);
            }
        }

        // The compliance H = E + G, banded in the front-to-back order of the wheelsets.
        w.h.clear();
        w.h.resize(na * na, 0.0);
        w.rows.clear();
        let reach = m.inverse.half_width() + 4;
        for i in 0..na {
            let (ui, ai) = (i / nwu, i % nwu);
            let (mut lo, mut hi) = (ui * nwu, (ui + 1) * nwu - 1);
            for ak in 0..nwu {
                w.h[i * na + ui * nwu + ak] = hz.inv[(nd + ai, nd + ak)];
            }
            if let Some(pi) = &w.points[i] {
                for j in 0..na {
                    let Some(pj) = &w.points[j] else { continue };
                    if 2 * pi.element.abs_diff(pj.element) > reach {
                        continue;
                    }
                    let col = super::compliance_block(&m.inverse, pi, pj);
                    w.h[i * na + j] += (0..4).map(|r| pi.shape.n[r] * col[r]).sum::<f64>();
                    lo = lo.min(j);
                    hi = hi.max(j);
                }
            }
            w.rows.push((lo, hi));
        }
        let (lower, upper) = super::band_widths(&w.rows);

        // Newton's method on δ − δ⁰ + H·N(δ) = 0 from the last step's compressions.
        let c = hz.contact;
        let tol = NEWTON_TOLERANCE * hz.delta0;
        w.delta.clear();
        w.delta.extend_from_slice(&hs.compression);
        w.force.resize(na, 0.0);
        let mut converged = false;
        let mut correction = f64::INFINITY;
        let mut iterations = 0;
        while iterations < NEWTON_MAX_ITERATIONS {
            iterations += 1;
            for (f, d) in w.force.iter_mut().zip(&w.delta) {
                *f = c.force(*d);
            }
            w.jac.clear();
            w.jac.resize(na * na, 0.0);
            w.res.clear();
            for i in 0..na {
                let (lo, hi) = w.rows[i];
                let hn = dot(&w.h[i * na + lo..=i * na + hi], &w.force[lo..=hi]);
                w.res.push(w.delta_free[i] - w.delta[i] - hn);
                for j in lo..=hi {
                    w.jac[i * na + j] = w.h[i * na + j] * c.tangent(w.delta[j]);
                }
                w.jac[i * na + i] += 1.0;
            }
            if !solve_banded_in_place(&mut w.jac, &mut w.res, na, lower, upper) {
                return Err(TrainTrackError::SingularInterface { time: t1 });
            }
            correction = kernels::max_abs(&w.res);
            for (d, r) in w.delta.iter_mut().zip(&w.res) {
                *d += r;
            }
            // NaN fails the test and runs out of iterations.
            if correction <= tol {
                converged = true;
                break;
            }
        }
        if !converged {
            return Err(TrainTrackError::HertzNotConverged {
                time: t1,
                iterations,
                correction,
                tolerance: tol,
            });
        }
        for (f, d) in w.force.iter_mut().zip(&w.delta) {
            *f = c.force(*d);
        }

        // Beam: A·q = r_b + Σ h_i·N_i, solved and advanced as in full contact.
        for (p, f) in w.points.iter().zip(&w.force) {
            let Some(p) = p else { continue };
            for k in 0..4 {
                if let Some(d) = p.dofs[k] {
                    sc.rhs[d] += p.shape.n[k] * f;
                }
            }
        }
        let mut sum = super::finish_beam(
            m,
            self.beam_solve,
            (w0, w1, full),
            [&mut s.q, &mut s.qd, &mut s.qdd],
            super::BeamScratch {
                rhs: &mut sc.rhs,
                pa: &mut sc.pa,
                pv: &mut sc.pv,
                support: &mut sc.support,
            },
        );

        // Units: u = A_u⁻¹·b_u − Σ_k (A_u⁻¹)_{·,z_k}·N_k.
        for u in 0..units {
            for k in 0..nf {
                let mut x = w.free[u * nf + k];
                for a in 0..nwu {
                    x -= hz.inv[(k, nd + a)] * w.force[u * nwu + a];
                }
                let (old, vel, acc) = if k < nd {
                    let i = u * nd + k;
                    (&mut s.y[i], &mut s.yd[i], &mut s.ydd[i])
                } else {
                    let i = u * nwu + k - nd;
                    (&mut hs.z[i], &mut hs.zd[i], &mut hs.zdd[i])
                };
                let (v1, a1) = nm.update(*old, *vel, *acc, x);
                *old = x;
                *vel = v1;
                *acc = a1;
                sum += a1;
            }
        }
        s.time = t1;
        s.step += 1;

        // Forces, deflections, compressions and losses of contact.
        for i in 0..na {
            let was = hs.compression[i] > 0.0;
            let now = w.delta[i] > 0.0;
            if was && !now {
                hs.losses += 1;
            }
            hs.compression[i] = w.delta[i];
            s.contact_force[i] = w.force[i];
            s.wheel_deflection[i] = w.points[i]
                .as_ref()
                .map_or(0.0, |p| local_dot(&p.dofs, &p.shape.n, &s.q));
            sum += w.force[i];
        }
        hs.iterations = iterations;
        hs.max_iterations = hs.max_iterations.max(iterations);
        if !sum.is_finite() {
            return Err(TrainTrackError::NonFinite {
                time: s.time,
                step: s.step,
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coefficient_follows_the_formula_and_inverts_the_compression() {
        let c = HertzContact::from_wheel_radius(0.43);
        let g = 3.86e-8 * 0.43f64.powf(-0.115);
        // δ = G·F^{2/3} per wheel.
        let f: f64 = 68.05e3;
        let delta = g * f.powf(2.0 / 3.0);
        assert!((c.coefficient * delta.powf(1.5) / f - 1.0).abs() < 1e-12);
        assert!((c.static_compression(2.0 * f) / delta - 1.0).abs() < 1e-12);
        assert_eq!(c.force(-1e-6), 0.0);
        assert_eq!(c.tangent(0.0), 0.0);
    }
}
