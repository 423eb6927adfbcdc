//! The two-degree-of-freedom pantograph (Table 2 / EN 50318).
//!
//! Coordinates `[y_h, y_f]`: head and frame displacements, upward positive, measured from the
//! static equilibrium in which the head presses the undeflected wire with the static force
//! `F₀`. Equations (`W` the base displacement):
//!
//! ```text
//! m_h ÿ_h + c_u(ẏ_h − ẏ_f) + k_u(y_h − y_f)                       = −(F − F₀)
//! m_f ÿ_f + c_u(ẏ_f − ẏ_h) + k_u(y_f − y_h) + c_l ẏ_f + k_l y_f = c_l Ẇ + k_l W
//! ```
//!
//! with the contact force `F = F₀ + k_s(y_h − w_c(x_p))` (positive: the head pushes the wire up;
//! the penetration is head minus wire).

use super::params::PantographParams;

/// The constant 2×2 matrices of one pantograph.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PantographMatrices {
    /// Mass (diagonal: head, frame).
    pub mass: [f64; 2],
    /// Stiffness without the contact spring.
    pub stiffness: [[f64; 2]; 2],
    /// Damping.
    pub damping: [[f64; 2]; 2],
}

impl PantographMatrices {
    /// The matrices of `p`.
    pub fn new(p: &PantographParams) -> Self {
        let (ku, kl, cu, cl) = (
            p.upper_stiffness,
            p.lower_stiffness,
            p.upper_damping,
            p.lower_damping,
        );
        Self {
            mass: [p.head_mass, p.frame_mass],
            stiffness: [[ku, -ku], [-ku, ku + kl]],
            damping: [[cu, -cu], [-cu, cu + cl]],
        }
    }

    /// The inverse of the Newmark effective matrix `K + a1·C + a0·M`.
    pub fn effective_inverse(&self, a0: f64, a1: f64) -> [[f64; 2]; 2] {
        let mut a = [[0.0; 2]; 2];
        for i in 0..2 {
            for j in 0..2 {
                a[i][j] = self.stiffness[i][j] + a1 * self.damping[i][j];
            }
            a[i][i] += a0 * self.mass[i];
        }
        let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
        [
            [a[1][1] / det, -a[0][1] / det],
            [-a[1][0] / det, a[0][0] / det],
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matrices_are_symmetric_and_the_inverse_is_one() {
        let m = PantographMatrices::new(&PantographParams::default());
        assert_eq!(m.stiffness[0][1], m.stiffness[1][0]);
        let inv = m.effective_inverse(4e8, 2e4);
        let a00 = m.stiffness[0][0] + 2e4 * m.damping[0][0] + 4e8 * m.mass[0];
        let a01 = m.stiffness[0][1] + 2e4 * m.damping[0][1];
        let one = a00 * inv[0][0] + a01 * inv[1][0];
        assert!((one - 1.0).abs() < 1e-12);
    }
}
