//! The finite-element catenary (docs/model.md §3.8): both wires as tensioned strings of linear
//! elements on one mesh along x, droppers as springs between the wires' nodes at the same x,
//! steady arms as a lumped mass and a spring on the contact wire's node at each support, the
//! messenger's EA as the rank-one term of the Ritz model (on the same parabolic route).
//!
//! **Mesh.** Every bay between two holding points (section end, support, dropper) is cut into
//! equal elements no longer than [`FeParams::element_length`], so both wires have a node at every
//! dropper and support. The nodes of both wires are numbered together along x (at each station
//! the contact wire's, then the messenger's), so every matrix is banded: half-bandwidth 2 for the
//! strings and 4 with the contact wire's bending stiffness. The split solver of the track beam,
//! [`crate::solver::SplitLdlt`], serves both: in four interleaved parts at half-bandwidth 2.
//!
//! **Elements.** A string element of length `a` has the stiffness `T/a·[1 −1; −1 1]` and the
//! mass `ρa/12·[5 1; 1 5]`, the mean of the consistent and the lumped mass: its dispersion error
//! is of fourth order in `k·a` instead of second (Marfurt, Geophysics 49(5), 1984): the discrete
//! string has `ω²a²/c² = 12(1 − cos ka)/(5 + cos ka)`, so 0.25 m elements give a wave of 2 m its
//! frequency to 0.09 % and a wave of 1 m to 1.4 % (low). The statics of a string under point
//! loads are exact at the nodes with linear elements, so the dropper pre-tensions on the mesh are
//! those of the closed form (docs/model.md §3.2) to rounding.
//!
//! **The step** is the Ritz model's (docs/model.md §3.5) with the banded effective matrix
//! `B = a0·M + a1·C + K` (wires, steady arms, all droppers taut) in place of the diagonal modal
//! one: `B` is factored once, and its inverse decays fast away from the diagonal (by about a
//! factor of ten per element at dt = 1e-4 s, the mass matrix's coupling of neighbours dominating
//! `B`), so its band, computed once ([`InverseBand`], as for the track: 32 coordinates each side
//! at 0.25 m), gives every coupling the step needs between droppers and contacts. The EA term `s·g·gᵀ` couples the whole section and is a permanent rank-one
//! correction by Sherman–Morrison with the precomputed `w = B⁻¹g`. Per step: one banded solve of
//! the history right-hand side, a few reads of it, the point responses from the band of `B⁻¹`,
//! one pass of the Newmark update: O(N) for N nodes, no dense N × N matrix anywhere.

pub mod damping;

use super::params::{CatenaryParams, FeDamping, FeParams};
use super::section::{SectionEnds, SectionGeometry};
use super::statics::CatenaryStatics;
use super::CatenaryError;
use crate::constants::GRAVITY;
use crate::solver::{
    kernels, BandPair, BandedLdlt, EffectiveSolver, InverseBand, Newmark, SymBandMatrix,
};

/// Shortest element length accepted [m].
pub const MIN_ELEMENT_LENGTH: f64 = 0.02;
/// Longest element length accepted [m] (also at most the shortest bay between holding points).
pub const MAX_ELEMENT_LENGTH: f64 = 5.0;
/// Largest number of FE coordinates (both wires): 100 km of line at 0.25 m, a bound on memory
/// (the band of the inverse holds 65 values per coordinate at 0.25 m and dt = 1e-4 s).
pub const MAX_FE_COORDINATES: usize = 1_000_000;

/// A linear functional of the FE coordinates that reads at most two of them (a wire's value at
/// a point: the linear elements' two shape functions; a dropper's elongation: messenger minus
/// contact wire node). A fixed node's weight is 0.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NodalRow {
    /// The coordinates read.
    pub dofs: [usize; 2],
    /// Their weights.
    pub weights: [f64; 2],
}

impl NodalRow {
    /// The functional's value at the coordinates `x`.
    #[inline]
    pub fn apply(&self, x: &[f64]) -> f64 {
        self.weights[0] * x[self.dofs[0]] + self.weights[1] * x[self.dofs[1]]
    }

    /// Adds `alpha` times the functional to `out`: the nodal forces of a point force `alpha`
    /// on the wire where the row reads it.
    #[inline]
    pub fn scatter(&self, alpha: f64, out: &mut [f64]) {
        for i in 0..2 {
            out[self.dofs[i]] += self.weights[i] * alpha;
        }
    }
}

/// Which wire a nodal functional reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Which {
    Contact,
    Messenger,
}

/// The mesh: stations along x and the coordinates of both wires at each.
#[derive(Debug, Clone, PartialEq)]
pub struct FeMesh {
    /// Station positions along the section [m], ascending, from 0 to L.
    pub x: Vec<f64>,
    /// Element e's length [m] (from station e to e + 1): its bay's length over its number of
    /// elements, the same value for every element of a bay (so the matrices' rows repeat
    /// exactly along a bay, which the history product exploits: [`BandPair`]).
    pub element_length: Vec<f64>,
    /// The contact wire's coordinate at each station (none at the two fixed ends).
    pub contact: Vec<Option<usize>>,
    /// The messenger's coordinate at each station (none at the supports).
    pub messenger: Vec<Option<usize>>,
    /// A stitched section's stitch wire coordinate at each station strictly inside a stitch
    /// wire (none elsewhere; its ends are the messenger's coordinates there).
    pub stitch: Vec<Option<usize>>,
    /// The stations of every stitch wire's two ends.
    pub stitch_station: Vec<(usize, usize)>,
    /// The station of every dropper, in the order of [`CatenaryStatics::dropper_x`].
    pub dropper_station: Vec<usize>,
    /// The station of every steady arm (interior support), in order.
    pub arm_station: Vec<usize>,
    /// The station of every support, the section ends included.
    pub support_station: Vec<usize>,
    /// Number of coordinates.
    pub n: usize,
}

impl FeMesh {
    /// The mesh of the tension section `section` (its statics `statics`) with elements no longer
    /// than `h`.
    pub fn new(section: &SectionGeometry, statics: &CatenaryStatics, h: f64) -> Self {
        // The stations every bay is cut at: the contact wire's holding points (ends, supports,
        // droppers) and the stitch wires' ends.
        let mut cuts: Vec<f64> = statics.holding_points.iter().map(|h| h.0).collect();
        if !statics.stitches.is_empty() {
            cuts.extend(statics.stitches.iter().flat_map(|sw| [sw.a, sw.b]));
            cuts.sort_by(f64::total_cmp);
            cuts.dedup();
        }
        let mut x = Vec::new();
        let mut element_length = Vec::new();
        let mut holding_station = Vec::with_capacity(cuts.len());
        for pair in cuts.windows(2) {
            let (xa, xb) = (pair[0], pair[1]);
            let m = (((xb - xa) / h) - 1e-9).ceil().max(1.0) as usize;
            holding_station.push(x.len());
            for j in 0..m {
                x.push(xa + (xb - xa) * j as f64 / m as f64);
                element_length.push((xb - xa) / m as f64);
            }
        }
        holding_station.push(x.len());
        x.push(cuts[cuts.len() - 1]);
        // The cuts are the ends and the interior supports (at the section's support positions,
        // the same numbers), the droppers and the stitch wires' ends, in order.
        let mut dropper_station = Vec::new();
        let mut support_station = Vec::new();
        let mut next_support = section.supports.iter().peekable();
        let mut next_dropper = statics.dropper_x.iter().peekable();
        for (&xh, &k) in cuts.iter().zip(&holding_station) {
            if next_support.peek().is_some_and(|&&xs| xs == xh) {
                next_support.next();
                support_station.push(k);
            } else if next_dropper.peek().is_some_and(|&&xd| xd == xh) {
                next_dropper.next();
                dropper_station.push(k);
            }
        }
        let station_of = |xc: f64| holding_station[cuts.partition_point(|&c| c < xc)];
        let stitch_station: Vec<(usize, usize)> = statics
            .stitches
            .iter()
            .map(|sw| (station_of(sw.a), station_of(sw.b)))
            .collect();
        let arm_station = support_station[1..support_station.len() - 1].to_vec();
        let last = x.len() - 1;
        let mut contact = vec![None; x.len()];
        let mut messenger = vec![None; x.len()];
        let mut stitch = vec![None; x.len()];
        let mut n = 0;
        let mut si = 0;
        for k in 0..x.len() {
            if k != 0 && k != last {
                contact[k] = Some(n);
                n += 1;
            }
            if stitch_station.iter().any(|&(a, b)| a < k && k < b) {
                stitch[k] = Some(n);
                n += 1;
            }
            let at_support = si < support_station.len() && support_station[si] == k;
            if at_support {
                si += 1;
            } else {
                messenger[k] = Some(n);
                n += 1;
            }
        }
        Self {
            x,
            element_length,
            contact,
            messenger,
            stitch,
            stitch_station,
            dropper_station,
            arm_station,
            support_station,
            n,
        }
    }

    /// Number of elements of each wire.
    pub fn elements(&self) -> usize {
        self.x.len() - 1
    }

    /// The element holding x (`x_i ≤ x ≤ x_{i+1}`, clamped to the section) and the local
    /// coordinate ξ ∈ [0, 1].
    pub fn locate(&self, x: f64) -> (usize, f64) {
        let last = self.x.len() - 1;
        let i = (self.x.partition_point(|&s| s <= x).max(1) - 1).min(last - 1);
        let a = self.x[i + 1] - self.x[i];
        (i, ((x - self.x[i]) / a).clamp(0.0, 1.0))
    }

    fn row(&self, which: Which, x: f64) -> NodalRow {
        let dofs = match which {
            Which::Contact => &self.contact,
            Which::Messenger => &self.messenger,
        };
        let (i, xi) = self.locate(x);
        let mut row = NodalRow::default();
        for (j, (k, w)) in [(i, 1.0 - xi), (i + 1, xi)].into_iter().enumerate() {
            if let Some(d) = dofs[k] {
                row.dofs[j] = d;
                row.weights[j] = w;
            }
        }
        row
    }

    /// The contact wire's displacement at x as a functional of the coordinates.
    pub fn contact_row(&self, x: f64) -> NodalRow {
        self.row(Which::Contact, x)
    }

    /// The messenger's displacement at x as a functional of the coordinates.
    pub fn messenger_row(&self, x: f64) -> NodalRow {
        self.row(Which::Messenger, x)
    }

    /// Stitch wire `i`'s displacement at x (between its ends) as a functional of the
    /// coordinates: its ends are the messenger's.
    pub fn stitch_row(&self, i: usize, x: f64) -> NodalRow {
        let (a, b) = self.stitch_station[i];
        let (e, xi) = self.locate(x.clamp(self.x[a], self.x[b]));
        let mut row = NodalRow::default();
        for (j, (k, w)) in [(e, 1.0 - xi), (e + 1, xi)].into_iter().enumerate() {
            let d = if k == a || k == b {
                self.messenger[k]
            } else {
                self.stitch[k]
            };
            if let Some(d) = d {
                row.dofs[j] = d;
                row.weights[j] = w;
            }
        }
        row
    }

    /// The coordinate a stitch wire element's end at station k is (its ends on the messenger).
    fn stitch_dof(&self, i: usize, k: usize) -> Option<usize> {
        let (a, b) = self.stitch_station[i];
        if k == a || k == b {
            self.messenger[k]
        } else {
            self.stitch[k]
        }
    }
}

/// The static state on the mesh (docs/model.md §3.8): the contact wire held at its design heights
/// at the holding points and sagging under its weight between them, the dropper pre-tensions as
/// the holding forces, and the messenger on its supports under its weight and the droppers'.
#[derive(Debug, Clone, PartialEq)]
pub struct FeStatics {
    /// Dropper pre-tensions [N], in the order of [`CatenaryStatics::dropper_x`].
    pub dropper_tension: Vec<f64>,
    /// The contact wire's static height at every station, from the registration height [m].
    pub contact_height: Vec<f64>,
    /// The messenger's static height at every station, from the first support's [m] (≤ 0:
    /// sag).
    pub messenger_height: Vec<f64>,
    /// A stitched section's stitch wire height at the stations inside a stitch wire, from the
    /// first support's messenger height [m] (0 elsewhere).
    pub stitch_height: Vec<f64>,
}

/// Solves the string `T·(z_{j+1} − z_j)/a_j − T·(z_j − z_{j−1})/a_{j−1} = f_j` on the stations
/// `from..=to` with `z` given at both ends, writing the interior values of `z`: the stiffness of
/// the interior nodes, symmetric positive definite and tridiagonal, by the banded LDLᵀ.
fn string_between(xs: &[f64], tension: f64, loads: &[f64], z: &mut [f64], from: usize, to: usize) {
    if to - from < 2 {
        return;
    }
    let len = to - from - 1;
    let mut k = SymBandMatrix::zeros(len, 1);
    let mut rhs = vec![0.0; len];
    for r in 0..len {
        let j = from + 1 + r;
        let (lo, up) = (tension / (xs[j] - xs[j - 1]), tension / (xs[j + 1] - xs[j]));
        k.add(r, r, lo + up);
        if r > 0 {
            k.add(r, r - 1, -lo);
        }
        rhs[r] = -loads[j];
    }
    rhs[0] += tension / (xs[from + 1] - xs[from]) * z[from];
    rhs[len - 1] += tension / (xs[to] - xs[to - 1]) * z[to];
    k.factor()
        .expect("a tensioned string between fixed ends is positive definite")
        .solve_in_place(&mut rhs);
    z[from + 1..to].copy_from_slice(&rhs);
}

impl FeStatics {
    /// The statics of the tension section `section` on `mesh`.
    pub fn new(section: &SectionGeometry, statics: &CatenaryStatics, mesh: &FeMesh) -> Self {
        let xs = &mesh.x;
        let ns = xs.len();
        let qc = section.contact_wire.mass_per_length * GRAVITY;
        let tc = section.contact_wire.tension;
        // Consistent nodal weights of a uniform load on linear elements: q·(a_l + a_r)/2.
        let tributary = |k: usize| {
            let al = if k > 0 { xs[k] - xs[k - 1] } else { 0.0 };
            let ar = if k + 1 < ns { xs[k + 1] - xs[k] } else { 0.0 };
            0.5 * (al + ar)
        };
        // Contact wire: the holding points at their design heights, the nodes between them free.
        let mut holding: Vec<usize> = mesh
            .support_station
            .iter()
            .chain(&mesh.dropper_station)
            .copied()
            .collect();
        holding.sort_unstable();
        let mut zc = vec![0.0; ns];
        for (&(_, z), &k) in statics.holding_points.iter().zip(&holding) {
            zc[k] = z;
        }
        let loads: Vec<f64> = (0..ns).map(|k| qc * tributary(k)).collect();
        for pair in holding.windows(2) {
            string_between(xs, tc, &loads, &mut zc, pair[0], pair[1]);
        }
        // The holding force at a holding node: its weight plus the jumps of T·z′ on both sides.
        let holding_force = |k: usize| {
            let mut f = loads[k];
            if k > 0 {
                f += tc * (zc[k] - zc[k - 1]) / (xs[k] - xs[k - 1]);
            }
            if k + 1 < ns {
                f += tc * (zc[k] - zc[k + 1]) / (xs[k + 1] - xs[k]);
            }
            f
        };
        let dropper_tension: Vec<f64> = mesh
            .dropper_station
            .iter()
            .map(|&k| holding_force(k))
            .collect();
        // Messenger: its weight and the droppers' pull, between its supports.
        let qm = section.messenger.mass_per_length * GRAVITY;
        let mut fm: Vec<f64> = (0..ns).map(|k| qm * tributary(k)).collect();
        for (&k, &n0) in mesh.dropper_station.iter().zip(&dropper_tension) {
            fm[k] += n0;
        }
        let mut zm = vec![0.0; ns];
        for (&k, &h) in mesh
            .support_station
            .iter()
            .zip(&statics.support_messenger_height)
        {
            zm[k] = h - statics.system_height;
        }
        let mut zs = vec![0.0; ns];
        match section.stitch {
            None => {
                for pair in mesh.support_station.windows(2) {
                    string_between(
                        xs,
                        section.messenger.tension,
                        &fm,
                        &mut zm,
                        pair[0],
                        pair[1],
                    );
                }
            }
            Some(sw) => {
                // The messenger and the stitch wires as one network of strings: the stitched
                // droppers' pull on the stitch wires, whose ends hang on the messenger.
                let n = mesh.n;
                let mut k = SymBandMatrix::zeros(n, 3);
                let mut rhs = vec![0.0; n];
                let mut string =
                    |d0: Option<usize>, d1: Option<usize>, z: [f64; 2], t: f64, a: f64| {
                        let c = t / a;
                        match (d0, d1) {
                            (Some(i), Some(j)) => {
                                k.add(i, i, c);
                                k.add(j, j, c);
                                k.add(j.max(i), j.min(i), -c);
                            }
                            (Some(i), None) => {
                                k.add(i, i, c);
                                rhs[i] += c * z[1];
                            }
                            (None, Some(j)) => {
                                k.add(j, j, c);
                                rhs[j] += c * z[0];
                            }
                            (None, None) => {}
                        }
                    };
                for e in 0..mesh.elements() {
                    let a = mesh.element_length[e];
                    let (m0, m1) = (mesh.messenger[e], mesh.messenger[e + 1]);
                    string(m0, m1, [zm[e], zm[e + 1]], section.messenger.tension, a);
                }
                let qs = sw.mass_per_length * GRAVITY;
                let mut loads = vec![0.0; n];
                for i in 0..mesh.stitch_station.len() {
                    let (sa, sb) = mesh.stitch_station[i];
                    for e in sa..sb {
                        let a = mesh.element_length[e];
                        let (d0, d1) = (mesh.stitch_dof(i, e), mesh.stitch_dof(i, e + 1));
                        string(d0, d1, [0.0; 2], sw.tension, a);
                        for d in [d0, d1].into_iter().flatten() {
                            loads[d] += 0.5 * qs * a;
                        }
                    }
                }
                for kk in 0..ns {
                    if let Some(m) = mesh.messenger[kk] {
                        loads[m] += qm * tributary(kk);
                    }
                    if let Some(c) = mesh.contact[kk] {
                        k.add(c, c, 1.0);
                    }
                }
                for (d, (&kk, &n0)) in mesh
                    .dropper_station
                    .iter()
                    .zip(&dropper_tension)
                    .enumerate()
                {
                    let top = match statics.dropper_stitch[d] {
                        Some(_) => mesh.stitch[kk],
                        None => mesh.messenger[kk],
                    };
                    loads[top.expect("a dropper hangs from a coordinate")] += n0;
                }
                for i in 0..n {
                    rhs[i] -= loads[i];
                }
                k.factor()
                    .expect(
                        "a tensioned string network between fixed supports is positive definite",
                    )
                    .solve_in_place(&mut rhs);
                for kk in 0..ns {
                    if let Some(m) = mesh.messenger[kk] {
                        zm[kk] = rhs[m];
                    }
                    if let Some(st) = mesh.stitch[kk] {
                        zs[kk] = rhs[st];
                    }
                }
            }
        }
        Self {
            dropper_tension,
            contact_height: zc,
            messenger_height: zm,
            stitch_height: zs,
        }
    }
}

/// What a section's FE model is read through without its matrices: the mesh, the statics on
/// it, the droppers' elongation rows and the steady arms' coordinates (a line keeps these for
/// every section and builds the matrices, [`FeWires`], only while the section is stepped).
#[derive(Debug, Clone)]
pub struct FeLayout {
    /// The mesh.
    pub mesh: FeMesh,
    /// The statics on the mesh.
    pub statics: FeStatics,
    dropper_rows: Vec<NodalRow>,
    arm_dofs: Vec<usize>,
    contact_tension: f64,
    bending: bool,
}

impl FeLayout {
    /// The layout of the tension section `section` (its statics `statics`) with elements no
    /// longer than `h` and the contact wire's bending stiffness `ei`.
    pub fn new(section: &SectionGeometry, statics: &CatenaryStatics, h: f64, ei: f64) -> Self {
        let mesh = FeMesh::new(section, statics, h);
        let fe_statics = FeStatics::new(section, statics, &mesh);
        let dropper_rows = (0..mesh.dropper_station.len())
            .map(|d| {
                let (c, m) = mesh.dropper_dofs(statics, d);
                NodalRow {
                    dofs: [m, c],
                    weights: [1.0, -1.0],
                }
            })
            .collect();
        let arm_dofs = mesh.arm_dofs();
        Self {
            mesh,
            statics: fe_statics,
            dropper_rows,
            arm_dofs,
            contact_tension: section.contact_wire.tension,
            bending: ei > 0.0,
        }
    }

    /// Number of coordinates.
    pub fn dofs(&self) -> usize {
        self.mesh.n
    }

    /// Dropper `d`'s elongation functional.
    pub fn dropper_row(&self, d: usize) -> &NodalRow {
        &self.dropper_rows[d]
    }

    /// The contact wire's coordinate at steady arm `a`.
    pub fn arm_dof(&self, a: usize) -> usize {
        self.arm_dofs[a]
    }

    /// [`FeWires::contact_residual_flexibility`].
    pub fn contact_residual_flexibility(&self, x: f64) -> f64 {
        if self.bending {
            return 0.0;
        }
        let (i, xi) = self.mesh.locate(x);
        xi * (1.0 - xi) * self.mesh.element_length[i] / self.contact_tension
    }
}

impl FeMesh {
    /// The coordinates dropper `d` joins: `(contact wire, messenger or its stitch wire)`.
    fn dropper_dofs(&self, statics: &CatenaryStatics, d: usize) -> (usize, usize) {
        let k = self.dropper_station[d];
        // A stitched dropper hangs from the stitch wire.
        let top = match statics.dropper_stitch.get(d).copied().flatten() {
            Some(_) => self.stitch[k],
            None => self.messenger[k],
        };
        (
            self.contact[k].expect("a dropper is inside"),
            top.expect("not at a support"),
        )
    }

    /// The contact wire's coordinate at every steady arm.
    fn arm_dofs(&self) -> Vec<usize> {
        self.arm_station
            .iter()
            .map(|&k| self.contact[k].expect("a steady arm is inside"))
            .collect()
    }
}

/// The wire dynamics of the FE catenary: mesh, banded matrices, the factored effective matrix,
/// the band of its inverse and the messenger's EA correction, for one time step.
#[derive(Debug, Clone)]
pub struct FeWires {
    /// The mesh.
    pub mesh: FeMesh,
    /// The statics on the mesh.
    pub statics: FeStatics,
    options: FeParams,
    mass: SymBandMatrix,
    damping: SymBandMatrix,
    stiffness: SymBandMatrix,
    /// `M·p_a + C·p_v`, on padded vectors.
    history: BandPair,
    solver: EffectiveSolver,
    mass_factor: BandedLdlt,
    inverse: InverseBand,
    /// The messenger's EA functional `g` (`h = (EA/L_e)·gᵀq` is the tension increment).
    ea_g: Vec<f64>,
    /// `w = B⁻¹·g`.
    ea_w: Vec<f64>,
    /// `gᵀw`.
    ea_gw: f64,
    /// `EA/L_e` [N].
    ea_s: f64,
    /// The Rayleigh stiffness factor of the messenger, which damps the EA term too.
    ea_beta: f64,
    /// Sherman–Morrison factor `s′/(1 + s′·gᵀw)`, `s′ = (1 + a1·β)·s`.
    ea_sigma: f64,
    /// The droppers' elongation functionals (messenger minus contact wire node).
    dropper_rows: Vec<NodalRow>,
    /// The contact wire's coordinate at each steady arm.
    arm_dofs: Vec<usize>,
    /// The banded damping's `(α, β)` of the contact wire and the messenger (Rayleigh's; with the
    /// band convention `β = 0` and `α` its mass-proportional part).
    rayleigh: [(f64, f64); 2],
    /// The band convention's non-banded part, applied explicitly each step.
    band: Option<damping::BandDamping>,
    /// The contact wire's tension [N].
    contact_tension: f64,
}

/// The free response of a step beyond the vector `B⁻¹(M·p_a + C_band·p_v)`
/// ([`FeWires::free_response`]): the free response is that vector plus `(cw − σ·ez)·w`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FreeResponse {
    /// `gᵀB⁻¹r`, the EA coupling of the whole right-hand side.
    pub ez: f64,
    /// The coefficient `c` of `w` that the EA term's damping force `c·g` adds.
    pub cw: f64,
}

/// Rayleigh coefficients `(α, β)` of `C = αM + βK` giving the damping ratio `zeta` at the
/// frequencies `f` [Hz]: `ζ(ω) = α/(2ω) + βω/2`.
pub fn rayleigh(zeta: f64, f: [f64; 2]) -> (f64, f64) {
    let (w1, w2) = (
        2.0 * std::f64::consts::PI * f[0],
        2.0 * std::f64::consts::PI * f[1],
    );
    (2.0 * zeta * w1 * w2 / (w1 + w2), 2.0 * zeta / (w1 + w2))
}

/// The damping ratio of Rayleigh damping `(α, β)` at the frequency `f` [Hz].
pub fn rayleigh_ratio((alpha, beta): (f64, f64), f: f64) -> f64 {
    let w = 2.0 * std::f64::consts::PI * f;
    alpha / (2.0 * w) + beta * w / 2.0
}

/// Adds the 2 × 2 element matrix `v·[d o; o d]` on the coordinates `(i, j)` (either may be
/// fixed: then only the other's diagonal entry).
fn add_pair(m: &mut SymBandMatrix, i: Option<usize>, j: Option<usize>, d: f64, o: f64) {
    if let Some(i) = i {
        m.add(i, i, d);
    }
    if let Some(j) = j {
        m.add(j, j, d);
    }
    if let (Some(i), Some(j)) = (i, j) {
        m.add(i, j, o);
    }
}

impl FeWires {
    /// The FE wires of the tension section `section` (its statics `statics`) for the time step
    /// `dt`.
    pub fn new(
        section: &SectionGeometry,
        statics: &CatenaryStatics,
        options: &FeParams,
        dt: f64,
    ) -> Result<Self, CatenaryError> {
        let mesh = FeMesh::new(section, statics, options.element_length);
        let fe_statics = FeStatics::new(section, statics, &mesh);
        let n = mesh.n;
        let ei = options.contact_wire_bending_stiffness;
        // The matrices' own band (the history product streams it every step); the effective
        // matrix is stored with at least the track's band of 3 for the split solver.
        // A stitched section has up to three coordinates per station (half-bandwidth 3; 6 with
        // the bending stiffness).
        let p = match (ei > 0.0, section.stitch.is_some()) {
            (false, false) => 2,
            (true, false) => 4,
            (false, true) => 3,
            (true, true) => 6,
        };
        let mut mass_c = SymBandMatrix::zeros(n, p);
        let mut mass_m = SymBandMatrix::zeros(n, p);
        let mut stiff_c = SymBandMatrix::zeros(n, p);
        let mut stiff_m = SymBandMatrix::zeros(n, p);
        let mut stiff_d = SymBandMatrix::zeros(n, p);
        let (rc, tc) = (
            section.contact_wire.mass_per_length,
            section.contact_wire.tension,
        );
        let (rm, tm) = (section.messenger.mass_per_length, section.messenger.tension);
        let xs = &mesh.x;
        for e in 0..mesh.elements() {
            let a = mesh.element_length[e];
            let (c0, c1) = (mesh.contact[e], mesh.contact[e + 1]);
            let (m0, m1) = (mesh.messenger[e], mesh.messenger[e + 1]);
            add_pair(&mut mass_c, c0, c1, 5.0 * rc * a / 12.0, rc * a / 12.0);
            add_pair(&mut stiff_c, c0, c1, tc / a, -tc / a);
            add_pair(&mut mass_m, m0, m1, 5.0 * rm * a / 12.0, rm * a / 12.0);
            add_pair(&mut stiff_m, m0, m1, tm / a, -tm / a);
        }
        // The stitch wires: strings between their ends on the messenger (damped as the
        // messenger).
        if let Some(sw) = section.stitch {
            let (rs, ts) = (sw.mass_per_length, sw.tension);
            for i in 0..mesh.stitch_station.len() {
                let (sa, sb) = mesh.stitch_station[i];
                for e in sa..sb {
                    let a = mesh.element_length[e];
                    let (d0, d1) = (mesh.stitch_dof(i, e), mesh.stitch_dof(i, e + 1));
                    add_pair(&mut mass_m, d0, d1, 5.0 * rs * a / 12.0, rs * a / 12.0);
                    add_pair(&mut stiff_m, d0, d1, ts / a, -ts / a);
                }
            }
        }
        // Bending of the contact wire: the curvature at each interior station from its two
        // neighbours, κ_k = 2·[(w₊ − w)/a₊ − (w − w₋)/a₋]/(a₋ + a₊), energy ½·EI·κ²·(a₋ + a₊)/2
        // (pinned at the fixed ends, where κ = 0).
        if ei > 0.0 {
            for k in 1..xs.len() - 1 {
                let (al, ar) = (mesh.element_length[k - 1], mesh.element_length[k]);
                let f = 2.0 / (al + ar);
                let b = [f / al, -f * (1.0 / al + 1.0 / ar), f / ar];
                let dofs = [mesh.contact[k - 1], mesh.contact[k], mesh.contact[k + 1]];
                let wgt = ei * (al + ar) / 2.0;
                for i in 0..3 {
                    for j in 0..=i {
                        if let (Some(di), Some(dj)) = (dofs[i], dofs[j]) {
                            stiff_c.add(di, dj, wgt * b[i] * b[j]);
                        }
                    }
                }
            }
        }
        let kd = section.dropper_stiffness;
        let mut dropper_rows = Vec::with_capacity(mesh.dropper_station.len());
        for d in 0..mesh.dropper_station.len() {
            let (c, m) = mesh.dropper_dofs(statics, d);
            add_pair(&mut stiff_d, Some(c), Some(m), kd, -kd);
            dropper_rows.push(NodalRow {
                dofs: [m, c],
                weights: [1.0, -1.0],
            });
        }
        let arm_dofs = mesh.arm_dofs();
        for (&c, arm) in arm_dofs.iter().zip(&section.arms) {
            mass_c.add(c, c, arm.mass);
            stiff_c.add(c, c, arm.stiffness);
        }
        let (zc, zm) = (
            section.contact_wire.damping_ratio,
            section.messenger.damping_ratio,
        );
        let mass = mass_c.linear_combination(1.0, &mass_m, 1.0);
        let stiffness = stiff_c
            .linear_combination(1.0, &stiff_m, 1.0)
            .linear_combination(1.0, &stiff_d, 1.0);
        // The messenger's EA term as in the Ritz model (docs/model.md §3.1): Irvine's linear
        // theory on the parabolic route of each span's load, sag f_j, so that
        // ∫z₀′·w′ dx = −(8f_j/l_j²)∫w dx over span j, exactly −(8f_j/l_j²)·(a₋ + a₊)/2 per
        // messenger node for linear elements (the messenger has no node at a support). With
        // balance weights the tension stays constant and the term is absent (§3.10).
        let mut ea_g = vec![0.0; n];
        let mut span = 0;
        for k in 1..xs.len() - 1 {
            while mesh.support_station[span + 1] < k {
                span += 1;
            }
            if let Some(m) = mesh.messenger[k] {
                let l = section.span_length(span);
                let curvature = 8.0 * statics.span_sag[span] / (l * l);
                ea_g[m] = -curvature * 0.5 * (xs[k + 1] - xs[k - 1]);
            }
        }
        let effective_length = if section.uniform() {
            let l = statics.span_length;
            section.length() * (1.0 + 8.0 * (statics.messenger_sag / l).powi(2))
        } else {
            (0..section.spans())
                .map(|j| {
                    let l = section.span_length(j);
                    l * (1.0 + 8.0 * (statics.span_sag[j] / l).powi(2))
                })
                .sum()
        };
        let ea_s = match section.ends {
            SectionEnds::Fixed => section.messenger_axial_stiffness / effective_length,
            SectionEnds::BalanceWeight => 0.0,
        };
        // The damping: the banded part's (α, β) per wire and, with the band convention, the
        // explicit part (docs/model.md §3.8).
        let (rayleigh_c, rayleigh_m, band) = match options.damping {
            FeDamping::Rayleigh(f) => (rayleigh(zc, f), rayleigh(zm, f), None),
            FeDamping::Band(f) => {
                let zmax = zc.max(zm);
                if zmax > 0.0 {
                    let scale = (zc != zm).then(|| {
                        let mut d = vec![0.0; n];
                        for k in 0..xs.len() {
                            if let Some(c) = mesh.contact[k] {
                                d[c] = (zc / zmax).sqrt();
                            }
                            if let Some(m) = mesh.messenger[k].or(mesh.stitch[k]) {
                                d[m] = (zm / zmax).sqrt();
                            }
                            if let (Some(_), Some(m)) = (mesh.messenger[k], mesh.stitch[k]) {
                                d[m] = (zm / zmax).sqrt();
                            }
                        }
                        d
                    });
                    let band = damping::BandDamping::new(
                        zmax,
                        f,
                        &mass,
                        &stiffness,
                        (&ea_g, ea_s),
                        scale,
                        dt,
                    )?;
                    let alpha = band.alpha / zmax;
                    ((alpha * zc, 0.0), (alpha * zm, 0.0), Some(band))
                } else {
                    ((0.0, 0.0), (0.0, 0.0), None)
                }
            }
        };
        let beta_d = 0.5 * (rayleigh_c.1 + rayleigh_m.1);
        let damping = mass_c
            .linear_combination(rayleigh_c.0, &mass_m, rayleigh_m.0)
            .linear_combination(1.0, &stiff_c, rayleigh_c.1)
            .linear_combination(1.0, &stiff_m, rayleigh_m.1)
            .linear_combination(1.0, &stiff_d, beta_d);
        let nm = Newmark::average_acceleration(dt);
        let b = mass
            .linear_combination(nm.a0, &damping, nm.a1)
            .linear_combination(1.0, &stiffness, 1.0);
        let singular = |_| CatenaryError::Singular("FE effective matrix");
        let factor = b.factor().map_err(singular)?;
        let solver = EffectiveSolver::new(&b, &factor).map_err(singular)?;
        let inverse = InverseBand::new(&b, &factor);
        let mass_factor = mass
            .factor()
            .map_err(|_| CatenaryError::Singular("FE mass matrix"))?;
        let ea_beta = rayleigh_m.1;
        let mut ea_w = ea_g.clone();
        solver.solve_in_place(&mut ea_w);
        let s1 = (1.0 + nm.a1 * ea_beta) * ea_s;
        let ea_gw = kernels::dot(&ea_g, &ea_w);
        let ea_sigma = s1 / (1.0 + s1 * ea_gw);
        let history = BandPair::new(&mass, &damping);
        Ok(Self {
            mesh,
            statics: fe_statics,
            options: *options,
            mass,
            damping,
            stiffness,
            history,
            solver,
            mass_factor,
            inverse,
            ea_g,
            ea_w,
            ea_gw,
            ea_s,
            ea_beta,
            ea_sigma,
            dropper_rows,
            arm_dofs,
            rayleigh: [rayleigh_c, rayleigh_m],
            band,
            contact_tension: tc,
        })
    }

    /// Number of coordinates.
    pub fn dofs(&self) -> usize {
        self.mesh.n
    }

    /// The FE options.
    pub fn options(&self) -> &FeParams {
        &self.options
    }

    /// The banded damping's `(α, β)` of the contact wire and the messenger (with the band
    /// convention, its mass-proportional part and `β = 0`).
    pub fn rayleigh(&self) -> [(f64, f64); 2] {
        self.rayleigh
    }

    /// A run's state of the band convention's held force ([`Self::free_response`]; empty
    /// without its explicit part).
    pub fn held_force(&self) -> damping::HeldForce {
        damping::HeldForce::new(self.band.as_ref().map_or(0, |_| self.mesh.n))
    }

    /// The band convention's explicit part (`None` with Rayleigh damping or undamped wires).
    pub fn band_damping(&self) -> Option<&damping::BandDamping> {
        self.band.as_ref()
    }

    /// Half-width of the band of the effective matrix's inverse kept [coordinates].
    pub fn inverse_half_width(&self) -> usize {
        self.inverse.half_width()
    }

    /// Half-bandwidth of the matrices (2, or 4 with the contact wire's bending stiffness; the
    /// effective matrix is solved with at least 3).
    pub fn half_bandwidth(&self) -> usize {
        self.mass.half_bandwidth()
    }

    /// Padding of the history vectors ([`BandPair::pad`]).
    pub fn pad(&self) -> usize {
        self.history.pad()
    }

    /// Length of the padded history vectors.
    pub fn padded_len(&self) -> usize {
        self.history.padded_len()
    }

    /// Dropper `d`'s elongation functional.
    pub fn dropper_row(&self, d: usize) -> &NodalRow {
        &self.dropper_rows[d]
    }

    /// The contact wire's coordinate at steady arm `a`.
    pub fn arm_dof(&self, a: usize) -> usize {
        self.arm_dofs[a]
    }

    /// The local flexibility of the contact wire's element at x that the linear shape functions
    /// miss [m/N]: a string element under a point force at ξ deflects `ξ(1 − ξ)·a/T` more than
    /// its nodes' interpolation (exact for the string; none with bending stiffness, whose
    /// elements are not strings).
    pub fn contact_residual_flexibility(&self, x: f64) -> f64 {
        if self.options.contact_wire_bending_stiffness > 0.0 {
            return 0.0;
        }
        let (i, xi) = self.mesh.locate(x);
        xi * (1.0 - xi) * self.mesh.element_length[i] / self.contact_tension
    }

    /// The free response of the step, `A⁻¹r` with the history right-hand side
    /// `r = M·p_a + C·p_v` of the padded histories `pa`, `pv`: into `r` goes `B⁻¹(M·p_a +
    /// C_band·p_v)`; the EA term's damping `c·g` (`C = C_band + β_m·s·g gᵀ`) and the EA
    /// correction are kept as the scalars of [`FreeResponse`] (`B⁻¹(c·g) = c·w`), so that
    /// neither costs a pass of its own. With the band convention its explicit force of the
    /// predicted velocity `q̇ + (Δt/2)·q̈` is added to `p_a` first (`−f = M·e`), computed every
    /// [`damping::BandDamping::refresh`] steps and held between (`held`, from
    /// [`Self::held_force`]).
    pub fn free_response(
        &self,
        pa: &mut [f64],
        pv: &[f64],
        held: &mut damping::HeldForce,
        r: &mut [f64],
    ) -> FreeResponse {
        let pad = self.pad();
        let n = self.dofs();
        if let Some(band) = &self.band {
            band.add_force(&self.ea_g, pa, pv, held);
        }
        self.history.apply(pa, pv, r);
        let c = self.ea_beta * self.ea_s * kernels::dot(&self.ea_g, &pv[pad..pad + n]);
        self.solver.solve_in_place(r);
        FreeResponse {
            ez: kernels::dot(&self.ea_g, r) + c * self.ea_gw,
            cw: c,
        }
    }

    /// `uᵀA⁻¹r` for the free response ([`Self::free_response`]: `zb` and its scalars).
    #[inline]
    pub fn project(&self, u: &NodalRow, zb: &[f64], free: &FreeResponse) -> f64 {
        u.apply(zb) + (free.cw - self.ea_sigma * free.ez) * u.apply(&self.ea_w)
    }

    /// `uᵀA⁻¹v`, from the band of `B⁻¹` and the EA correction.
    #[inline]
    pub fn coupling(&self, u: &NodalRow, v: &NodalRow) -> f64 {
        let mut s = 0.0;
        for i in 0..2 {
            for j in 0..2 {
                let w = u.weights[i] * v.weights[j];
                if w != 0.0 {
                    s += w * self.inverse.get(u.dofs[i], v.dofs[j]);
                }
            }
        }
        s - self.ea_sigma * u.apply(&self.ea_w) * v.apply(&self.ea_w)
    }

    /// The Newmark update to the new coordinates `x = A⁻¹(r + Σ c_j·v_j)`, from the free
    /// response (`zb` and its scalars) and the point forces `(c_j, v_j)`: the point forces'
    /// responses from the band of `B⁻¹` added to `zb` (a few entries each), the EA term's
    /// multiple of `w` formed inside the update's pass, which writes the next step's padded
    /// histories. Returns the sum of the new velocities and accelerations (the step's
    /// non-finite check).
    #[allow(clippy::too_many_arguments)]
    pub fn update(
        &self,
        zb: &mut [f64],
        free: &FreeResponse,
        terms: &[(f64, NodalRow)],
        nm: &Newmark,
        state: (&mut [f64], &mut [f64], &mut [f64]),
        pa: &mut [f64],
        pv: &mut [f64],
    ) -> f64 {
        let mut total = free.ez;
        for (c, v) in terms {
            for i in 0..2 {
                if v.weights[i] != 0.0 {
                    self.inverse.add_column(v.dofs[i], c * v.weights[i], zb);
                }
            }
            total += c * v.apply(&self.ea_w);
        }
        let (pad, n) = (self.pad(), self.dofs());
        let (q, qd, qdd) = state;
        kernels::newmark_update_axpy(
            &nm.coefficients(),
            q,
            qd,
            qdd,
            zb,
            free.cw - self.ea_sigma * total,
            &self.ea_w,
            &mut pa[pad..pad + n],
            &mut pv[pad..pad + n],
        )
    }

    /// `M⁻¹·f` in place (the accelerations of forces on the system at rest).
    pub fn mass_solve(&self, f: &mut [f64]) {
        self.mass_factor.solve_in_place(f);
    }

    /// `y = M·x`.
    pub fn mass_mul(&self, x: &[f64], y: &mut [f64]) {
        self.mass.mul_vec(x, y);
    }

    /// `y = C·x` (the EA term's damping and the band convention's explicit part included).
    pub fn damping_mul(&self, x: &[f64], y: &mut [f64]) {
        self.damping.mul_vec(x, y);
        let c = self.ea_beta * self.ea_s * kernels::dot(&self.ea_g, x);
        kernels::axpy(c, &self.ea_g, y);
        if let Some(band) = &self.band {
            band.mul_add(&self.mass, &self.ea_g, x, y);
        }
    }

    /// `y = K·x` (wires, droppers taut, steady arms, EA).
    pub fn stiffness_mul(&self, x: &[f64], y: &mut [f64]) {
        self.stiffness.mul_vec(x, y);
        let c = self.ea_s * kernels::dot(&self.ea_g, x);
        kernels::axpy(c, &self.ea_g, y);
    }

    /// The static response `K⁻¹·f` (droppers taut, no pantograph).
    pub fn static_solve(&self, f: &[f64]) -> Result<Vec<f64>, CatenaryError> {
        let k = self
            .stiffness
            .factor()
            .map_err(|_| CatenaryError::Singular("FE stiffness matrix"))?;
        let mut x = f.to_vec();
        k.solve_in_place(&mut x);
        let mut w = self.ea_g.clone();
        k.solve_in_place(&mut w);
        let s = self.ea_s / (1.0 + self.ea_s * kernels::dot(&self.ea_g, &w));
        let c = s * kernels::dot(&self.ea_g, &x);
        kernels::axpy(-c, &w, &mut x);
        Ok(x)
    }
}

/// The number of FE coordinates of `params` with elements no longer than `h` (the mesh's
/// count, without building anything but the mesh).
pub fn coordinates(params: &CatenaryParams, h: f64) -> usize {
    let sections = match params.line.is_empty() {
        true => vec![SectionGeometry::from_params(params)],
        false => params.line.clone(),
    };
    sections
        .iter()
        .map(|s| FeMesh::new(s, &CatenaryStatics::from_section(s), h).n)
        .sum()
}

/// The coordinates a run of `params` holds matrices for at most: all of them for one section;
/// for a line, those of the sections it steps at once when its pantographs span `spread`
/// metres ([`super::section::most_stepped_at_once`]).
pub fn stepped_coordinates(params: &CatenaryParams, h: f64, spread: f64) -> usize {
    if params.line.is_empty() {
        return coordinates(params, h);
    }
    let each: Vec<usize> = params
        .line
        .iter()
        .map(|s| FeMesh::new(s, &CatenaryStatics::from_section(s), h).n)
        .collect();
    super::section::most_stepped_at_once(&params.line, spread, &each)
}

/// The half-width [coordinates] of the band of the effective matrix's inverse that
/// [`InverseBand`] keeps, estimated from each wire's decay per element: with the diagonal
/// `d = a0·5ρa/6 + 2T/a` and the neighbour coupling `o = a0·ρa/12 − T/a` of a string's
/// effective matrix, a column of its inverse decays by `|λ| = (d − √(d² − 4o²))/(2|o|)` per
/// element, so its dimensionless entries fall below [`crate::solver::inverse_band::TRUNCATION`]
/// after `ln(1/TRUNCATION)/ln(1/|λ|)` elements, two coordinates each (and the droppers' band).
pub fn inverse_half_width(params: &CatenaryParams, h: f64, dt: f64) -> usize {
    let a0 = Newmark::average_acceleration(dt).a0;
    let mut k = 0usize;
    for w in [&params.contact_wire, &params.messenger] {
        let d = a0 * 5.0 * w.mass_per_length * h / 6.0 + 2.0 * w.tension / h;
        let o = (a0 * w.mass_per_length * h / 12.0 - w.tension / h).abs();
        let elements = if o <= 0.0 {
            1.0
        } else {
            let lambda = (d - (d * d - 4.0 * o * o).max(0.0).sqrt()) / (2.0 * o);
            (1.0 / crate::solver::inverse_band::TRUNCATION).ln() / (1.0 / lambda).ln()
        };
        k = k.max(2 * elements.ceil() as usize + 3);
    }
    k
}

/// Bytes an FE model of `n` coordinates with half-bandwidth `p` and the band of the inverse of
/// half-width `k` holds (three band matrices, the history product's streams, three factors, the
/// band of the inverse, the EA vectors, the mesh; the state and scratch of a run; with the band
/// damping's explicit part, its factor of `K + t²M`, its product's streams and three vectors
/// more), and what its build needs besides (the effective matrix, the combinations and the
/// inverse's columns before they are packed).
pub fn memory_estimate(n: usize, p: usize, k: usize, band_damping: bool) -> (u64, u64) {
    let (n, p, k) = (n as u64, p as u64, k as u64);
    // The factors' band: at least 3.
    let f = p.max(3);
    let mut per = 5 * (p + 1) + 3 * (2 * f + 3) + (2 * k + 1) + 11;
    let mut build = 6 * (p + 1) + (2 * k + 1) + 6;
    if band_damping {
        per += 2 * (p + 1) + (2 * f + 3) + 3;
        build += 2 * (p + 1);
    }
    (8 * n * per, 8 * n * build)
}

/// The shortest distance between two holding points of a span (its supports and the droppers
/// at `positions` from its left support) [m]: the longest element every dropper and support
/// can be a node of. Every span is the same, so it is the section's.
pub fn shortest_bay(positions: &[f64], span_length: f64) -> f64 {
    let mut holding = vec![0.0];
    holding.extend(positions.iter().copied());
    holding.push(span_length);
    holding
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min)
}

/// Checks the FE options against the section (docs/model.md §3.8), naming the offending key.
pub fn validate(params: &CatenaryParams, fe: &FeParams) -> Result<(), CatenaryError> {
    let h = fe.element_length;
    let fail = |name: &'static str, value: f64, allowed: &'static str| {
        Err(CatenaryError::OutOfRange {
            name,
            value,
            allowed,
        })
    };
    if !(h.is_finite() && (MIN_ELEMENT_LENGTH..=MAX_ELEMENT_LENGTH).contains(&h)) {
        return fail("element_length", h, "0.02 to 5 m");
    }
    let bay = shortest_bay(&params.droppers.positions, params.span_length);
    if h > bay * (1.0 + 1e-9) {
        return fail(
            "element_length",
            h,
            "at most the shortest distance between two droppers or a dropper and a support",
        );
    }
    let ei = fe.contact_wire_bending_stiffness;
    if !(ei.is_finite() && ei >= 0.0) {
        return fail("contact_wire.bending_stiffness", ei, ">= 0 N·m²");
    }
    let [f1, f2] = fe.damping.frequencies();
    if !(f1.is_finite() && f1 > 0.0) {
        return fail("damping_match_hz", f1, "0 < f1 < f2 <= 1000 Hz");
    }
    if !(f2.is_finite() && f2 > f1 && f2 <= 1000.0) {
        return fail("damping_match_hz", f2, "0 < f1 < f2 <= 1000 Hz");
    }
    let coordinates = 2.0 * params.length() / h;
    if coordinates > MAX_FE_COORDINATES as f64 {
        return fail(
            "element_length",
            h,
            "long enough for at most 1 000 000 FE coordinates on the section",
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rayleigh_damping_has_the_ratio_at_both_match_frequencies_and_less_between() {
        let r = rayleigh(0.005, [1.5, 15.0]);
        for f in [1.5, 15.0] {
            assert!((rayleigh_ratio(r, f) - 0.005).abs() < 1e-15);
        }
        // The minimum at the geometric mean: 2ζ√(f₁f₂)/(f₁ + f₂).
        let mid = (1.5f64 * 15.0).sqrt();
        let expected = 2.0 * 0.005 * mid / 16.5;
        assert!((rayleigh_ratio(r, mid) - expected).abs() < 1e-15);
    }

    #[test]
    fn the_estimated_band_of_the_inverse_bounds_the_built_one_closely() {
        for (h, dt) in [(0.25, 1e-4), (0.125, 1e-4), (0.5, 5e-5), (0.25, 1e-3)] {
            let p = CatenaryParams {
                spans: 2,
                method: super::super::CatenaryMethod::Fe(FeParams {
                    element_length: h,
                    ..FeParams::default()
                }),
                ..CatenaryParams::default()
            };
            let statics = CatenaryStatics::new(&p);
            let s = SectionGeometry::from_params(&p);
            let wires = FeWires::new(&s, &statics, p.fe().unwrap(), dt).unwrap();
            let (built, estimate) = (wires.inverse_half_width(), inverse_half_width(&p, h, dt));
            println!("h {h} dt {dt}: band of the inverse {built}, estimated {estimate}");
            assert!(estimate >= built, "h {h} dt {dt}: {estimate} < {built}");
            assert!(
                estimate <= 2 * built + 8,
                "h {h} dt {dt}: {estimate} vs {built}"
            );
        }
    }

    #[test]
    fn a_nodal_row_reads_the_two_nodes_of_its_element() {
        let p = CatenaryParams {
            spans: 1,
            ..CatenaryParams::default()
        };
        let statics = CatenaryStatics::new(&p);
        let mesh = FeMesh::new(&SectionGeometry::from_params(&p), &statics, 0.25);
        let q: Vec<f64> = (0..mesh.n).map(|i| i as f64).collect();
        // Half-way between the stations at 20.0 and 20.25 m (in the bay 17.0–23.5 m).
        let row = mesh.contact_row(20.125);
        let (i, xi) = mesh.locate(20.125);
        assert!((xi - 0.5).abs() < 1e-9);
        let expected = 0.5 * (mesh.contact[i].unwrap() + mesh.contact[i + 1].unwrap()) as f64;
        assert!((row.apply(&q) - expected).abs() < 1e-12);
        // At a fixed end the contact wire reads zero weight on its absent node.
        let end = mesh.contact_row(0.0);
        assert_eq!(end.weights[0], 0.0);
    }
}
