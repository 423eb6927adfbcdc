//! The static equilibrium of the catenary under gravity (no pantograph).
//!
//! The contact wire is held at its registration height at the section ends and at the steady
//! arms, and at the droppers at the design heights: level (0) by default, `−presag·4ξ(1−ξ)`
//! with a pre-sag. Between two holding points the string carries its weight `q = ρ_c·g`, so the
//! vertical force at a holding point at height `z` with neighbours `z_l`, `z_r` at distances
//! `a_l`, `a_r` is `q(a_l + a_r)/2 + T(z − z_l)/a_l + T(z − z_r)/a_r`: for droppers this is the
//! pre-tension. The messenger carries its own weight and the dropper forces; its unloaded route
//! is the parabola of the same total load per span, sag `f = (ρ_m·g + ΣN_d/l)·l²/(8H)`.

use super::params::CatenaryParams;
use crate::constants::GRAVITY;

/// The static state of the catenary.
#[derive(Debug, Clone, PartialEq)]
pub struct CatenaryStatics {
    /// Dropper positions along the section [m].
    pub dropper_x: Vec<f64>,
    /// Dropper pre-tensions [N] (positive: tension).
    pub dropper_tension: Vec<f64>,
    /// Contact wire height at each dropper relative to the registration height [m].
    pub dropper_contact_height: Vec<f64>,
    /// Interior support (steady arm) positions [m].
    pub steady_arm_x: Vec<f64>,
    /// Static vertical force carried by each steady arm [N].
    pub steady_arm_force: Vec<f64>,
    /// Vertical reactions of the contact wire at the two section ends [N].
    pub end_reactions: [f64; 2],
    /// Messenger sag at mid-span [m].
    pub messenger_sag: f64,
    /// System height at the supports [m].
    pub system_height: f64,
    /// Span length [m].
    pub span_length: f64,
}

impl CatenaryStatics {
    /// Solve the statics of `params`.
    pub fn new(params: &CatenaryParams) -> Self {
        let l = params.span_length;
        let q = params.contact_wire.mass_per_length * GRAVITY;
        let t = params.contact_wire.tension;
        // Holding points in order: (x, z, kind) with kind 0 end/support, 1 dropper.
        let mut pts: Vec<(f64, f64, bool)> = Vec::new();
        for s in 0..params.spans {
            pts.push((s as f64 * l, 0.0, false));
            for &p in &params.droppers.positions {
                let xi = p / l;
                pts.push((
                    s as f64 * l + p,
                    -params.presag * 4.0 * xi * (1.0 - xi),
                    true,
                ));
            }
        }
        pts.push((params.length(), 0.0, false));
        let mut forces = vec![0.0; pts.len()];
        for i in 0..pts.len() {
            let (x, z, _) = pts[i];
            let mut f = 0.0;
            if i > 0 {
                let (xl, zl, _) = pts[i - 1];
                let a = x - xl;
                f += q * a / 2.0 + t * (z - zl) / a;
            }
            if i + 1 < pts.len() {
                let (xr, zr, _) = pts[i + 1];
                let a = xr - x;
                f += q * a / 2.0 + t * (z - zr) / a;
            }
            forces[i] = f;
        }
        let mut st = Self {
            dropper_x: vec![],
            dropper_tension: vec![],
            dropper_contact_height: vec![],
            steady_arm_x: vec![],
            steady_arm_force: vec![],
            end_reactions: [forces[0], forces[pts.len() - 1]],
            messenger_sag: 0.0,
            system_height: params.system_height,
            span_length: l,
        };
        for (i, &(x, z, dropper)) in pts.iter().enumerate() {
            if dropper {
                st.dropper_x.push(x);
                st.dropper_tension.push(forces[i]);
                st.dropper_contact_height.push(z);
            } else if i > 0 && i + 1 < pts.len() {
                st.steady_arm_x.push(x);
                st.steady_arm_force.push(forces[i]);
            }
        }
        let per_span: f64 = st.dropper_tension.iter().sum::<f64>() / params.spans as f64;
        let w = params.messenger.mass_per_length * GRAVITY + per_span / l;
        st.messenger_sag = w * l * l / (8.0 * params.messenger.tension);
        st
    }

    /// Height of the messenger above the contact wire registration height at x [m].
    pub fn messenger_height(&self, x: f64) -> f64 {
        let l = self.span_length;
        let xi = (x / l).fract();
        self.system_height - self.messenger_sag * 4.0 * xi * (1.0 - xi)
    }

    /// Dropper lengths in the static state [m].
    pub fn dropper_lengths(&self) -> Vec<f64> {
        self.dropper_x
            .iter()
            .zip(&self.dropper_contact_height)
            .map(|(&x, &z)| self.messenger_height(x) - z)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dropper_forces_carry_the_contact_wire_weight() {
        for presag in [0.0, 0.05] {
            let p = CatenaryParams {
                presag,
                ..CatenaryParams::default()
            };
            let st = CatenaryStatics::new(&p);
            let total: f64 = st.dropper_tension.iter().sum::<f64>()
                + st.steady_arm_force.iter().sum::<f64>()
                + st.end_reactions.iter().sum::<f64>();
            let weight = p.contact_wire.mass_per_length * GRAVITY * p.length();
            assert!((total - weight).abs() < 1e-9 * weight);
            assert!(st.dropper_tension.iter().all(|&t| t > 0.0));
        }
    }

    #[test]
    fn level_wire_dropper_carries_its_tributary_length() {
        let st = CatenaryStatics::new(&CatenaryParams::default());
        let q = 1.35 * GRAVITY;
        // Dropper at 10.5 m: neighbours at 5.0 and 17.0 m.
        assert!((st.dropper_tension[1] - q * (5.5 + 6.5) / 2.0).abs() < 1e-9);
        assert!(st.messenger_sag > 0.5 && st.messenger_sag < 0.8);
    }
}
