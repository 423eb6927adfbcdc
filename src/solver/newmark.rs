//! Newmark's method in the displacement form (Bathe, *Finite Element Procedures*, §9.2.4).
//!
//! With `x''_{n+1} = a0·(x_{n+1} − x_n) − a2·x'_n − a3·x''_n` and
//! `x'_{n+1} = a1·(x_{n+1} − x_n) − a4·x'_n − a5·x''_n`, the equation of motion at `t_{n+1}`
//! becomes `(a0·M + a1·C + K)·x_{n+1} = f_{n+1} + M·(a0·x_n + a2·x'_n + a3·x''_n)
//! + C·(a1·x_n + a4·x'_n + a5·x''_n)`.
//!
//! ctsim uses the unconditionally stable average-acceleration variant, γ = ½, β = ¼.

/// The Newmark integration constants for one time step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Newmark {
    /// Time step [s].
    pub dt: f64,
    /// γ.
    pub gamma: f64,
    /// β.
    pub beta: f64,
    /// 1/(β·dt²).
    pub a0: f64,
    /// γ/(β·dt).
    pub a1: f64,
    /// 1/(β·dt).
    pub a2: f64,
    /// 1/(2β) − 1.
    pub a3: f64,
    /// γ/β − 1.
    pub a4: f64,
    /// dt·(γ/(2β) − 1).
    pub a5: f64,
}

impl Newmark {
    /// The average-acceleration (trapezoidal) variant, γ = ½, β = ¼.
    pub fn average_acceleration(dt: f64) -> Self {
        Self::new(dt, 0.5, 0.25)
    }

    /// General Newmark constants.
    pub fn new(dt: f64, gamma: f64, beta: f64) -> Self {
        Self {
            dt,
            gamma,
            beta,
            a0: 1.0 / (beta * dt * dt),
            a1: gamma / (beta * dt),
            a2: 1.0 / (beta * dt),
            a3: 1.0 / (2.0 * beta) - 1.0,
            a4: gamma / beta - 1.0,
            a5: dt * (gamma / (2.0 * beta) - 1.0),
        }
    }

    /// The acceleration predictor `a0·x + a2·x' + a3·x''` (so that `x''_{n+1} = a0·x_{n+1} − it`).
    #[inline]
    pub fn acceleration_history(&self, x: f64, v: f64, a: f64) -> f64 {
        self.a0 * x + self.a2 * v + self.a3 * a
    }

    /// The velocity predictor `a1·x + a4·x' + a5·x''` (so that `x'_{n+1} = a1·x_{n+1} − it`).
    #[inline]
    pub fn velocity_history(&self, x: f64, v: f64, a: f64) -> f64 {
        self.a1 * x + self.a4 * v + self.a5 * a
    }

    /// The coefficients `[a0, a1, a2, a3, a4, a5]`.
    pub fn coefficients(&self) -> [f64; 6] {
        [self.a0, self.a1, self.a2, self.a3, self.a4, self.a5]
    }

    /// Advances a whole vector of DOFs given their new displacements, and writes the histories
    /// `a0·x + a2·x' + a3·x''` and `a1·x + a4·x' + a5·x''` of the new state (what the next step's
    /// right-hand side needs), in one pass.
    #[allow(clippy::too_many_arguments)]
    pub fn update_vector(
        &self,
        x: &mut [f64],
        v: &mut [f64],
        a: &mut [f64],
        x_new: &[f64],
        acceleration_history: &mut [f64],
        velocity_history: &mut [f64],
    ) {
        let n = x.len();
        assert!(v.len() == n && a.len() == n && x_new.len() == n);
        assert!(acceleration_history.len() == n && velocity_history.len() == n);
        super::kernels::newmark_update(
            &self.coefficients(),
            x,
            v,
            a,
            x_new,
            acceleration_history,
            velocity_history,
        );
    }

    /// Advances one scalar DOF given its new displacement, in the velocity form the catenary
    /// uses: `x''₁ = a0·(x₁ − x₀) − a2·x'₀ − a3·x''₀`, `x'₁ = x'₀ + dt·((1 − γ)·x''₀ + γ·x''₁)`.
    /// Returns (velocity, acceleration): the same values as [`Self::update`] up to rounding
    /// (the track uses that one; unifying them would change the last bits of either result).
    #[inline(always)]
    pub fn advance(&self, x_old: f64, v_old: f64, a_old: f64, x_new: f64) -> (f64, f64) {
        let acc = self.a0 * (x_new - x_old) - self.a2 * v_old - self.a3 * a_old;
        let v = v_old + self.dt * ((1.0 - self.gamma) * a_old + self.gamma * acc);
        (v, acc)
    }

    /// The history part of a modal right-hand side for a mode with modal damping coefficient
    /// `c` (= 2ζω) at the state (x, x', x''): `a0·x + a2·x' + a3·x'' + c·(a1·x + a4·x' + a5·x'')`.
    #[inline(always)]
    pub fn modal_history(&self, c: f64, x: f64, v: f64, a: f64) -> f64 {
        self.a0 * x + self.a2 * v + self.a3 * a + c * (self.a1 * x + self.a4 * v + self.a5 * a)
    }

    /// The Newmark update of every mode to its new displacement ([`Self::advance`]), fused
    /// with the history part of the next step's right-hand side ([`Self::modal_history`]).
    /// The new displacements are given by their parts, `x = dinv∘r + Σ c_j·u_j` (the
    /// catenary's modal right-hand side `r` scaled by the diagonal effective compliance, plus
    /// the responses `u_j` to the step's point forces `c_j`), and formed block by block
    /// instead of in a vector of their own. `history` holds `r` on entry and the next step's
    /// history on return.
    #[allow(clippy::too_many_arguments)]
    pub fn update_modal(
        &self,
        dinv: &[f64],
        terms: &[(f64, &[f64])],
        c: &[f64],
        eta: &mut [f64],
        etad: &mut [f64],
        etadd: &mut [f64],
        history: &mut [f64],
    ) {
        super::kernels::modal_newmark_update(self, dinv, terms, c, eta, etad, etadd, history);
    }

    /// [`Self::modal_history`] of every mode (after a state was set).
    pub fn modal_histories(
        &self,
        c: &[f64],
        eta: &[f64],
        etad: &[f64],
        etadd: &[f64],
        history: &mut [f64],
    ) {
        for i in 0..history.len() {
            history[i] = self.modal_history(c[i], eta[i], etad[i], etadd[i]);
        }
    }

    /// Advances one scalar DOF given its new displacement: returns (velocity, acceleration).
    #[inline]
    pub fn update(&self, x_old: f64, v_old: f64, a_old: f64, x_new: f64) -> (f64, f64) {
        let dx = x_new - x_old;
        let a_new = self.a0 * dx - self.a2 * v_old - self.a3 * a_old;
        let v_new = self.a1 * dx - self.a4 * v_old - self.a5 * a_old;
        (v_new, a_new)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vector_update_equals_the_scalar_one_and_gives_the_histories() {
        let nm = Newmark::average_acceleration(1e-3);
        let (mut x, mut v, mut a) = (vec![0.1, -0.2], vec![1.0, 2.0], vec![-3.0, 4.0]);
        let x_new = [0.11, -0.19];
        let (mut pa, mut pv) = (vec![0.0; 2], vec![0.0; 2]);
        let expected: Vec<_> = (0..2)
            .map(|i| nm.update(x[i], v[i], a[i], x_new[i]))
            .collect();
        nm.update_vector(&mut x, &mut v, &mut a, &x_new, &mut pa, &mut pv);
        for i in 0..2 {
            assert!((v[i] - expected[i].0).abs() < 1e-9 && (a[i] - expected[i].1).abs() < 1e-6);
            let pa_i = nm.acceleration_history(x[i], v[i], a[i]);
            assert!((pa[i] - pa_i).abs() < 1e-9 * pa_i.abs());
            assert!((pv[i] - nm.velocity_history(x[i], v[i], a[i])).abs() < 1e-9);
        }
    }

    #[test]
    fn modal_update_forms_the_displacements_from_their_parts() {
        let nm = Newmark::average_acceleration(1e-4);
        // Longer than one block of the kernel, and not a multiple of it.
        let n = 150;
        let f = |i: usize, k: f64| ((i as f64 * k).sin() + 0.3) * 1e-3;
        let dinv: Vec<f64> = (0..n).map(|i| 1.0 / (1e4 + 50.0 * i as f64)).collect();
        let c: Vec<f64> = (0..n).map(|i| 0.02 * i as f64).collect();
        let r: Vec<f64> = (0..n).map(|i| f(i, 0.7) * 1e4).collect();
        let u0: Vec<f64> = (0..n).map(|i| f(i, 1.3)).collect();
        let u1: Vec<f64> = (0..n).map(|i| f(i, 2.1)).collect();
        let (eta0, etad0, etadd0) = (
            (0..n).map(|i| f(i, 0.4)).collect::<Vec<_>>(),
            (0..n).map(|i| f(i, 0.9) * 10.0).collect::<Vec<_>>(),
            (0..n).map(|i| f(i, 1.7) * 100.0).collect::<Vec<_>>(),
        );
        for terms in [
            vec![],
            vec![(2.5, &u0[..])],
            vec![(2.5, &u0[..]), (-0.75, &u1[..])],
        ] {
            let (mut eta, mut etad, mut etadd) = (eta0.clone(), etad0.clone(), etadd0.clone());
            let mut history = r.clone();
            nm.update_modal(
                &dinv,
                &terms,
                &c,
                &mut eta,
                &mut etad,
                &mut etadd,
                &mut history,
            );
            for i in 0..n {
                let x = dinv[i] * r[i] + terms.iter().map(|(cj, u)| cj * u[i]).sum::<f64>();
                let (v, a) = nm.advance(eta0[i], etad0[i], etadd0[i], x);
                let close = |p: f64, q: f64| (p - q).abs() <= 1e-12 * q.abs().max(1e-300);
                assert!(close(eta[i], x), "x at {i}: {} vs {x}", eta[i]);
                assert!(close(etad[i], v) && close(etadd[i], a), "state at {i}");
                let h = nm.modal_history(c[i], x, v, a);
                assert!(
                    close(history[i], h),
                    "history at {i}: {} vs {h}",
                    history[i]
                );
            }
        }
    }

    #[test]
    fn average_acceleration_update_matches_the_trapezoidal_rule() {
        let nm = Newmark::average_acceleration(0.01);
        let (x0, v0, a0) = (0.3, -1.2, 4.0);
        let x1 = 0.29;
        let (v1, a1) = nm.update(x0, v0, a0, x1);
        // Trapezoidal rule: x1 = x0 + dt/2 (v0 + v1), v1 = v0 + dt/2 (a0 + a1).
        assert!((x1 - (x0 + 0.005 * (v0 + v1))).abs() < 1e-14);
        assert!((v1 - (v0 + 0.005 * (a0 + a1))).abs() < 1e-12);
    }
}
