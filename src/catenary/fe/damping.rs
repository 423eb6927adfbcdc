//! The FE catenary's damping (docs/model.md §3.8): the band convention, a viscous damping of the
//! linear catenary whose ratio is close to the wires' ratio over a frequency band and falls off
//! outside it, without the stiffness-proportional growth of Rayleigh damping and without the
//! stiffening (dispersion) that internal-variable (Maxwell) models of a constant ratio bring.
//!
//! **The operator.** With `K` the linear catenary's stiffness (wires, steady arms, droppers all
//! taut, the EA term) and `M` its mass,
//!
//! ```text
//!   C = α·M + b·K·(K + t²·M)⁻¹·M = α·M + b·M·(I − t²·(K + t²·M)⁻¹·M)
//! ```
//!
//! is symmetric and positive semi-definite, and diagonal on the linear catenary's modes
//! (`Φᵀ M Φ = I`, `Φᵀ K Φ = diag ω²`): mode n gets `c_n = α + b·ω_n²/(ω_n² + t²)`, the ratio
//!
//! ```text
//!   ζ(ω) = α/(2ω) + (b/2t)·x/(1 + x²),   x = ω/t,
//! ```
//!
//! a mass-proportional part for the lowest modes and a bell in log-frequency centred at `t`. It
//! is that of one Maxwell element on `K` (`(A/2)·x/(1+x²)`), but viscous: no stiffness change
//! at any frequency. `(α, b, t)` are fitted once so that `ζ` stays as close as possible to the
//! wires' ratio over the band `[f₁, f₂]` (a minimax of `ln ζ/ζ₀` on the band): over the default
//! band 1–30 Hz within ±21 %, falling as `1/f` above it (0.5× at 60 Hz, 0.2× at 150 Hz) and
//! rising as `α/(2ω)` below it.
//!
//! **The step.** `C` is not banded (`(K + t²M)⁻¹` couples the whole section), so it is not in the
//! effective matrix: the banded part `α·M` is (with the Newmark step, exactly), and the rest,
//! the force `b·M·(v − t²·(K + t²·M)⁻¹·M·v)`, is applied explicitly from the predicted velocity
//! `v* = q̇ + (Δt/2)·q̈` (read off the step's histories). Its rates are at most `α + b` ≈ 1.84 s⁻¹
//! with the defaults (`(α + b)·Δt` ≈ 1.8e-4: far inside the explicit stability bound). It costs
//! one product with `M` and one split banded solve of `K + t²M` (factored once, the EA term by
//! Sherman–Morrison), computed every `k ≤ 4` steps and held between while its lag stays small
//! ([`REFRESH_LAG`]: no mode's frequency moves by more than 2.5e-4).
//!
//! With different ratios for the two wires, the operator is `D·C₀·D` with `D` the diagonal of
//! `√(ζ_wire/ζ_max)` per coordinate and `C₀` the operator above fitted for `ζ_max`: a mode gets
//! the ratio weighted by its share of each wire's kinetic energy, as the Ritz model's modal
//! damping does (to first order in the difference).

use crate::solver::{kernels, BandPair, EffectiveSolver, SymBandMatrix};

use super::super::CatenaryError;

/// The band convention's fit: `ζ(f)/ζ₀ = p/f + a·x/(1 + x²)`, `x = f/f_p` (f in Hz).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandFit {
    /// `p` [Hz]: the mass-proportional part.
    pub p: f64,
    /// `a`: the height of the bell (its peak is `a/2`).
    pub a: f64,
    /// `f_p` [Hz]: the bell's centre.
    pub peak_hz: f64,
    /// The largest relative deviation of `ζ` from `ζ₀` over the band, `max |ζ/ζ₀ − 1|`.
    pub ripple: f64,
}

/// Points per decade at which the fit evaluates `ζ` over the band.
const FIT_POINTS_PER_DECADE: f64 = 60.0;

impl BandFit {
    /// `ζ(f)/ζ₀`.
    pub fn ratio(&self, f: f64) -> f64 {
        let x = f / self.peak_hz;
        self.p / f + self.a * x / (1.0 + x * x)
    }

    /// The minimax fit of `ln(ζ/ζ₀)` over the band `[f1, f2]` Hz (`0 < f1 < f2`): for each
    /// centre `f_p` and ratio `p/a` the best height centres the log-ripple, so the search runs
    /// over the two shape parameters, on a grid refined three times around its best point.
    pub fn new([f1, f2]: [f64; 2]) -> Self {
        let decades = (f2 / f1).log10().max(0.05);
        let points = (decades * FIT_POINTS_PER_DECADE).ceil() as usize + 1;
        let fs: Vec<f64> = (0..points)
            .map(|i| f1 * (f2 / f1).powf(i as f64 / (points - 1) as f64))
            .collect();
        // The log-ripple of the shape (p = r·a, unit a) centred at fp: (half-range, a, centre).
        let shape = |lfp: f64, lr: f64| -> (f64, f64) {
            let (fp, r) = (lfp.exp(), lr.exp());
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for &f in &fs {
                let x = f / fp;
                let v = (r / f + x / (1.0 + x * x)).ln();
                lo = lo.min(v);
                hi = hi.max(v);
            }
            (0.5 * (hi - lo), (-0.5 * (hi + lo)).exp())
        };
        // The centre within a decade of the band, the ratio p/a over nine decades.
        let (mut c0, mut c1) = ((f1 / 10.0).ln(), (f2 * 10.0).ln());
        let (mut r0, mut r1) = ((1e-6 * f1).ln(), (1e3 * f2).ln());
        let mut best = (f64::INFINITY, 0.0, 0.0);
        const GRID: usize = 48;
        for _round in 0..4 {
            for i in 0..=GRID {
                let lfp = c0 + (c1 - c0) * i as f64 / GRID as f64;
                for j in 0..=GRID {
                    let lr = r0 + (r1 - r0) * j as f64 / GRID as f64;
                    let (e, _) = shape(lfp, lr);
                    if e < best.0 {
                        best = (e, lfp, lr);
                    }
                }
            }
            let (dc, dr) = (2.0 * (c1 - c0) / GRID as f64, 2.0 * (r1 - r0) / GRID as f64);
            (c0, c1) = (best.1 - dc, best.1 + dc);
            (r0, r1) = (best.2 - dr, best.2 + dr);
        }
        let (_, a) = shape(best.1, best.2);
        let fit = Self {
            p: best.2.exp() * a,
            a,
            peak_hz: best.1.exp(),
            ripple: 0.0,
        };
        // The ripple on a grid finer than the fit's (the extremes between its points).
        let fine = (decades * 1000.0).ceil() as usize + 1;
        let ripple = (0..fine)
            .map(|i| f1 * (f2 / f1).powf(i as f64 / (fine - 1) as f64))
            .map(|f| (fit.ratio(f) - 1.0).abs())
            .fold(0.0, f64::max);
        Self { ripple, ..fit }
    }
}

/// The bound on `(α + b)·k·Δt` for holding the explicit force over `k` steps. Held over `k` steps
/// after a predictor at the half step, the force lags the velocity by about `k·Δt/2` on
/// average, which shifts a mode's frequency by `c_n·k·Δt/4` relative (a lagged viscous force
/// `c·v(t − τ) ≈ c·v − c·τ·q̈` is a stiffness `c·τ·ω²`), and `c_n ≤ α + b` for every mode: so
/// no mode moves by more than 2.5e-4, and the damping itself by `cos(ω·k·Δt/2)` (0.97 at the
/// FE mesh's highest contact wire mode, 190 Hz at 0.25 m, with the defaults: k = 4).
pub const REFRESH_LAG: f64 = 1e-3;
/// The longest hold [steps].
pub const MAX_REFRESH: u64 = 4;

/// The number of steps the explicit force is held: the largest `k ≤` [`MAX_REFRESH`] with
/// `rate·k·Δt ≤` [`REFRESH_LAG`] (at least 1).
pub fn refresh_interval(rate: f64, dt: f64) -> u64 {
    let k = (REFRESH_LAG / (rate * dt)).floor();
    if k.is_finite() {
        (k as u64).clamp(1, MAX_REFRESH)
    } else {
        MAX_REFRESH
    }
}

/// A run's state of the held force: the force `e` last computed, the solve's scratch `y`, and
/// the steps since `e` was computed (0: compute it at the next step).
#[derive(Debug, Clone, Default)]
pub struct HeldForce {
    y: Vec<f64>,
    e: Vec<f64>,
    age: u64,
}

impl HeldForce {
    /// For `n` coordinates (0 without the band convention's explicit part).
    pub fn new(n: usize) -> Self {
        Self {
            y: vec![0.0; n],
            e: vec![0.0; n],
            age: 0,
        }
    }

    /// A new state of the run: the force is computed again at the next step.
    pub fn reset(&mut self) {
        self.age = 0;
    }
}

/// The non-banded part of the band convention, `b·K·(K + t²M)⁻¹·M` (scaled by `D` on both sides
/// when the wires' ratios differ), applied explicitly each step.
#[derive(Debug, Clone)]
pub struct BandDamping {
    /// The fit.
    pub fit: BandFit,
    /// `α` of the banded part `α·M` [1/s] (for the largest of the wires' ratios).
    pub alpha: f64,
    /// `b` [1/s].
    pub b: f64,
    /// `t²` [1/s²].
    pub t2: f64,
    /// `√(ζ_wire/ζ_max)` per coordinate; `None` when both wires' ratios are equal.
    pub scale: Option<Vec<f64>>,
    /// The split solver of `K_band + t²M`.
    solver: EffectiveSolver,
    /// `(Δt/2)·M` and `−M`: the product `M·v*` of the predicted velocity `v* = (Δt/2)·p_a −
    /// p_v` from the step's padded histories.
    pair: BandPair,
    /// `Δt/2` [s].
    half_dt: f64,
    /// The force is computed every `refresh` steps and held between ([`REFRESH_LAG`]).
    pub refresh: u64,
    /// The EA term of `K`, `s·g·gᵀ`, by Sherman–Morrison: `w = (K_band + t²M)⁻¹g`, and
    /// `s/(1 + s·gᵀw)`.
    ea_w: Vec<f64>,
    ea_sigma: f64,
}

impl BandDamping {
    /// The band convention for the ratio `zeta` (the largest of the wires') over `band` [Hz],
    /// on the linear catenary `K = stiffness + s·g·gᵀ` with mass `mass`.
    pub fn new(
        zeta: f64,
        band: [f64; 2],
        mass: &SymBandMatrix,
        stiffness: &SymBandMatrix,
        ea: (&[f64], f64),
        scale: Option<Vec<f64>>,
        dt: f64,
    ) -> Result<Self, CatenaryError> {
        let fit = BandFit::new(band);
        let tau = 2.0 * std::f64::consts::PI;
        // ζ = α/(2ω) = ζ₀·p/f, so α = 4π·ζ₀·p; the bell (b/2t)·x/(1+x²) = ζ₀·a·x/(1+x²).
        let alpha = 2.0 * tau * zeta * fit.p;
        let t = tau * fit.peak_hz;
        let b = 2.0 * t * zeta * fit.a;
        let t2 = t * t;
        let kt = stiffness.linear_combination(1.0, mass, t2);
        let singular = |_| CatenaryError::Singular("FE damping matrix K + t²M");
        let factor = kt.factor().map_err(singular)?;
        let solver = EffectiveSolver::new(&kt, &factor).map_err(singular)?;
        let (g, s) = ea;
        let mut ea_w = g.to_vec();
        solver.solve_in_place(&mut ea_w);
        let ea_sigma = s / (1.0 + s * kernels::dot(g, &ea_w));
        Ok(Self {
            fit,
            alpha,
            b,
            t2,
            scale,
            solver,
            pair: BandPair::new(
                &mass.linear_combination(0.5 * dt, mass, 0.0),
                &mass.linear_combination(-1.0, mass, 0.0),
            ),
            half_dt: 0.5 * dt,
            refresh: refresh_interval(alpha + b, dt),
            ea_w,
            ea_sigma,
        })
    }

    /// The explicit damping force of the step from its padded histories `pa = a0·q + a2·q̇ +
    /// a3·q̈`, `pv = a1·q + a4·q̇ + a5·q̈` (Newmark average acceleration: `v* = (Δt/2)·pa − pv =
    /// q̇ + (Δt/2)·q̈`), added to `pa` as the vector `e` with `−f = M·e`: `f = b·D·M·(v′ −
    /// t²·y)`, `v′ = D·v*`, `y = (K + t²M)⁻¹·M·v′`, `e = b·D·(t²·y − v′)` (`D` commutes with
    /// the mass matrix, which couples no coordinates of different wires). `e` is computed every
    /// [`Self::refresh`] steps and held between (`held`); `g` is the EA functional.
    pub fn add_force(&self, g: &[f64], pa: &mut [f64], pv: &[f64], held: &mut HeldForce) {
        let fresh = held.age == 0;
        held.age = (held.age + 1) % self.refresh;
        let HeldForce { y, e, .. } = held;
        if !fresh {
            let pad = self.pair.pad();
            for (a, ei) in pa[pad..pad + e.len()].iter_mut().zip(e.iter()) {
                *a += ei;
            }
            return;
        }
        let n = y.len();
        let pad = self.pair.pad();
        self.pair.apply(pa, pv, y);
        if let Some(d) = &self.scale {
            for (yi, di) in y.iter_mut().zip(d) {
                *yi *= di;
            }
        }
        self.solver.solve_in_place(y);
        // The EA term by Sherman–Morrison, fused into the force's pass.
        let c = self.ea_sigma * kernels::dot(g, y);
        let (b, bt2, h) = (self.b, self.b * self.t2, self.half_dt);
        let w = &self.ea_w[..n];
        let (pa, pv) = (&mut pa[pad..pad + n], &pv[pad..pad + n]);
        // Zipped, so that the pass vectorises (no bounds checks).
        let rows = pa.iter_mut().zip(pv).zip(y.iter().zip(w));
        match &self.scale {
            None => {
                for (((a, v), (yi, wi)), ei) in rows.zip(e.iter_mut()) {
                    let v = h * *a - v;
                    *ei = bt2 * (yi - c * wi) - b * v;
                    *a += *ei;
                }
            }
            Some(d) => {
                for (((a, v), (yi, wi)), di) in rows.zip(d) {
                    let v = di * (h * *a - v);
                    *a += di * (bt2 * (yi - c * wi) - b * v);
                }
            }
        }
    }

    /// `y += C_nl·x` (the non-banded part alone; for checks, allocates).
    pub fn mul_add(&self, mass: &SymBandMatrix, g: &[f64], x: &[f64], y: &mut [f64]) {
        let n = x.len();
        let pad = self.pair.pad();
        // Histories whose predicted velocity is x: pa = x/(Δt/2), pv = 0.
        let mut pa = vec![0.0; self.pair.padded_len()];
        for (a, xi) in pa[pad..pad + n].iter_mut().zip(x) {
            *a = xi / self.half_dt;
        }
        let pv = vec![0.0; self.pair.padded_len()];
        self.add_force(g, &mut pa, &pv, &mut HeldForce::new(n));
        let e: Vec<f64> = pa[pad..pad + n]
            .iter()
            .zip(x)
            .map(|(a, xi)| a - xi / self.half_dt)
            .collect();
        // e with −f = M·e: f = −M·e.
        let mut me = vec![0.0; n];
        mass.mul_vec(&e, &mut me);
        for (yi, mi) in y.iter_mut().zip(&me) {
            *yi -= mi;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_band_fit_keeps_the_ratio_within_its_ripple_and_falls_off_outside() {
        let fit = BandFit::new([1.0, 30.0]);
        assert!(fit.ripple < 0.25, "{fit:?}");
        for i in 0..=1000 {
            let f = 30f64.powf(i as f64 / 1000.0);
            assert!((fit.ratio(f) - 1.0).abs() <= fit.ripple + 1e-4, "{f} Hz");
        }
        // Above the band the bell falls as 1/f; it never exceeds its in-band maximum.
        assert!(fit.ratio(300.0) < 0.15 && fit.ratio(300.0) > 0.0);
        for f in [40.0, 60.0, 100.0, 200.0, 1000.0] {
            assert!(fit.ratio(f) <= 1.0 + fit.ripple);
        }
    }

    #[test]
    fn the_force_is_held_only_while_its_lag_stays_below_the_bound() {
        // The defaults: α + b ≈ 1.84 s⁻¹ at dt = 1e-4 s allow 5 steps; at most 4 are taken.
        assert_eq!(refresh_interval(1.7, 1e-4), MAX_REFRESH);
        assert_eq!(refresh_interval(4.0, 1e-4), 2);
        // Heavy damping or a long step: every step.
        assert_eq!(refresh_interval(20.0, 1e-4), 1);
        assert_eq!(refresh_interval(1.7, 1e-3), 1);
        assert_eq!(refresh_interval(0.0, 1e-4), MAX_REFRESH);
    }

    #[test]
    fn a_narrower_band_is_fitted_more_closely() {
        let wide = BandFit::new([0.5, 50.0]).ripple;
        let default = BandFit::new([1.0, 30.0]).ripple;
        let narrow = BandFit::new([2.0, 10.0]).ripple;
        assert!(
            narrow < default && default < wide,
            "{narrow} {default} {wide}"
        );
    }
}
