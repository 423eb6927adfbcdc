//! The 10-DOF vehicle (unit) of the paper (Fig. 4): car body (bounce, pitch), two bogies (bounce,
//! pitch), four wheelsets (bounce), two-stage linear suspension.
//!
//! The wheelsets stay in full contact with the rail, so their displacements are not free: they
//! are the rail deflection under the axle (or zero on rigid ground). What remains free are the six
//! sprung DOFs `y = (z_c, θ_c, z₁, θ₁, z₂, θ₂)` (body, leading bogie, trailing bogie), with
//! vertical displacements positive **downwards** (like the rail deflection) and pitch positive
//! when the front goes down, so a point at distance `d` ahead of a body centre moves `z + d·θ`.
//! All are dynamic displacements from the static equilibrium on a rigid track; gravity and the
//! static preloads of the springs cancel out of the equations of motion.
//!
//! From the potential `Σ_bogies ½k₂(z_c + d_j·θ_c − z_j)² + Σ_wheelsets ½k₁(z_j + e_i·θ_j − z_wi)²`
//! and the matching Rayleigh dissipation function,
//! `M·y'' + C·y' + K·y = Σ_i a_i·(k₁·z_wi + c₁·z_wi')`, with `a_i` the attachment vector
//! (`a_iᵀ·y = z_j + e_i·θ_j`) of wheelset `i`, and the wheel–rail contact force (compression
//! positive) is `N_i = P − m_w·z_wi'' + k₁·(a_iᵀy − z_wi) + c₁·(a_iᵀy' − z_wi')`, with `P` the
//! static wheelset load.

use nalgebra::{DMatrix, DVector, SymmetricEigen};

use super::params::{Suspension, VehicleParams};
use crate::constants::GRAVITY;

/// Number of wheelsets of the 10-DOF unit.
pub const WHEELSETS: usize = 4;
/// Number of free (sprung) DOFs of the 10-DOF unit in full wheel–rail contact.
pub const SPRUNG_DOFS: usize = 6;
/// Number of DOFs of the full multibody model (sprung + wheelsets).
pub const UNIT_DOFS: usize = 10;

/// The constant matrices of one unit and its geometry.
///
/// The 10-DOF vehicle of the paper is [`UnitModel::ten_dof`]; the same structure also describes
/// the reference vehicles of the verification cases (a constant moving force, a sprung mass), so
/// they run through exactly the same coupled step.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitModel {
    /// Mass matrix of the sprung DOFs.
    pub mass: DMatrix<f64>,
    /// Damping matrix of the sprung DOFs (wheelsets held).
    pub damping: DMatrix<f64>,
    /// Stiffness matrix of the sprung DOFs (wheelsets held).
    pub stiffness: DMatrix<f64>,
    /// Attachment vector `a_i` of the primary suspension of each wheelset.
    pub attach: Vec<DVector<f64>>,
    /// Effective primary stiffness per wheelset [N/m] (springs per point included).
    pub primary_stiffness: f64,
    /// Effective primary damping per wheelset [N·s/m].
    pub primary_damping: f64,
    /// Wheelset mass [kg].
    pub wheelset_mass: f64,
    /// Static load of each wheelset on the rail [N].
    pub static_load: f64,
    /// Axle positions relative to the body centre, positive forwards, leading axle first [m].
    pub axle_offsets: Vec<f64>,
    /// Bogie centres relative to the body centre [m] (leading, trailing).
    pub bogie_offsets: Vec<f64>,
}

impl UnitModel {
    /// The paper's 10-DOF unit from its parameters and suspension variant.
    pub fn ten_dof(p: &VehicleParams, suspension: Suspension) -> Self {
        let per = f64::from(p.springs_per_point);
        let (k1, c1) = (per * p.primary_stiffness, per * p.primary_damping);
        let (k2, c2) = match suspension {
            Suspension::TwoStage => (per * p.secondary_stiffness, per * p.secondary_damping),
            Suspension::PrimaryOnly { stiffness_factor } => {
                (per * p.secondary_stiffness * stiffness_factor, 0.0)
            }
        };
        let b = p.bogie_half_spacing;
        let a = p.half_wheelbase;
        let bogie_offsets = vec![b, -b];
        let axle_offsets = super::geometry::ten_dof_axle_offsets(p).to_vec();
        let n = SPRUNG_DOFS;
        let mut mass = DMatrix::zeros(n, n);
        mass[(0, 0)] = p.body_mass;
        mass[(1, 1)] = p.body_pitch_inertia;
        for j in 0..2 {
            mass[(2 + 2 * j, 2 + 2 * j)] = p.bogie_mass;
            mass[(3 + 2 * j, 3 + 2 * j)] = p.bogie_pitch_inertia;
        }
        let mut stiffness = DMatrix::zeros(n, n);
        let mut damping = DMatrix::zeros(n, n);
        for (j, d) in bogie_offsets.iter().enumerate() {
            // Secondary: s·y = z_c + d·θ_c − z_j.
            let mut s = DVector::zeros(n);
            s[0] = 1.0;
            s[1] = *d;
            s[2 + 2 * j] = -1.0;
            stiffness += k2 * &s * s.transpose();
            damping += c2 * &s * s.transpose();
        }
        let attach: Vec<DVector<f64>> = (0..WHEELSETS)
            .map(|i| {
                let j = i / 2;
                let e = if i % 2 == 0 { a } else { -a };
                let mut att = DVector::zeros(n);
                att[2 + 2 * j] = 1.0;
                att[3 + 2 * j] = e;
                att
            })
            .collect();
        for att in &attach {
            stiffness += k1 * att * att.transpose();
            damping += c1 * att * att.transpose();
        }
        Self {
            mass,
            damping,
            stiffness,
            attach,
            primary_stiffness: k1,
            primary_damping: c1,
            wheelset_mass: p.wheelset_mass,
            static_load: p.static_wheel_load(),
            axle_offsets,
            bogie_offsets,
        }
    }

    /// A constant vertical force `force` [N] moving with the train (no vehicle dynamics): the
    /// load case of Frýba's moving-force solutions.
    pub fn moving_force(force: f64) -> Self {
        Self {
            mass: DMatrix::zeros(0, 0),
            damping: DMatrix::zeros(0, 0),
            stiffness: DMatrix::zeros(0, 0),
            attach: vec![DVector::zeros(0)],
            primary_stiffness: 0.0,
            primary_damping: 0.0,
            wheelset_mass: 0.0,
            static_load: force,
            axle_offsets: vec![0.0],
            bogie_offsets: vec![],
        }
    }

    /// A sprung mass `mass` [kg] on a spring `stiffness` [N/m] and damper `damping` [N·s/m]
    /// with a massless contact point (Yang & Wu 2001; Biggs 1964).
    pub fn sprung_mass(mass: f64, stiffness: f64, damping: f64) -> Self {
        let one = DMatrix::from_element(1, 1, 1.0);
        Self {
            mass: &one * mass,
            damping: &one * damping,
            stiffness: &one * stiffness,
            attach: vec![DVector::from_element(1, 1.0)],
            primary_stiffness: stiffness,
            primary_damping: damping,
            wheelset_mass: 0.0,
            static_load: mass * GRAVITY,
            axle_offsets: vec![0.0],
            bogie_offsets: vec![],
        }
    }

    /// Number of sprung DOFs.
    pub fn dofs(&self) -> usize {
        self.mass.nrows()
    }

    /// Number of wheelsets (contact points).
    pub fn wheelsets(&self) -> usize {
        self.axle_offsets.len()
    }

    /// Undamped natural frequencies [Hz] on a rigid track (wheelsets held), ascending, from the
    /// generalised eigenproblem `K·φ = ω²·M·φ`; M is diagonal, so it is solved as the symmetric
    /// problem `M^-½·K·M^-½`.
    pub fn rigid_track_frequencies(&self) -> Vec<f64> {
        self.rigid_track_modes().0
    }

    /// Frequencies [Hz] and mass-normalised mode shapes (columns) on a rigid track.
    pub fn rigid_track_modes(&self) -> (Vec<f64>, DMatrix<f64>) {
        let inv_sqrt = DMatrix::from_diagonal(&self.mass.diagonal().map(|m| 1.0 / m.sqrt()));
        let a = &inv_sqrt * &self.stiffness * &inv_sqrt;
        let eig = SymmetricEigen::new(a);
        let mut order: Vec<usize> = (0..self.dofs()).collect();
        order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
        let freqs = order
            .iter()
            .map(|&i| eig.eigenvalues[i].max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
            .collect();
        let shapes = DMatrix::from_fn(self.dofs(), self.dofs(), |r, c| {
            (&inv_sqrt * eig.eigenvectors.column(order[c]))[r]
        });
        (freqs, shapes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_1_vehicle_has_the_frequencies_of_model_md() {
        // docs/model.md §2: body bounce ≈ 1.03 Hz, pitch ≈ 1.24 Hz, bogie modes 5.5–5.7 Hz.
        let f = UnitModel::ten_dof(&VehicleParams::default(), Suspension::TwoStage)
            .rigid_track_frequencies();
        assert!((f[0] - 1.03).abs() < 0.01, "{f:?}");
        assert!((f[1] - 1.24).abs() < 0.01, "{f:?}");
        for fb in &f[2..] {
            assert!((5.4..5.8).contains(fb), "{f:?}");
        }
    }

    #[test]
    fn static_wheel_load_is_136_kn() {
        let u = UnitModel::ten_dof(&VehicleParams::default(), Suspension::TwoStage);
        assert!((u.static_load - 136.1e3).abs() < 0.1e3);
    }

    #[test]
    fn stiffness_and_damping_are_symmetric() {
        let u = UnitModel::ten_dof(&VehicleParams::default(), Suspension::TwoStage);
        assert_eq!(u.stiffness, u.stiffness.transpose());
        assert_eq!(u.damping, u.damping.transpose());
    }
}
