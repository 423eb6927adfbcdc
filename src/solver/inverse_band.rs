//! The entries of the inverse of the track's Newmark effective matrix near its diagonal.
//!
//! The effective matrix `A = a0·M + a1·C + K` is dominated by `4M/dt²`, so its inverse is the
//! Green's function of a beam on a very stiff "inertial foundation": it decays like
//! `exp(−|x|/ℓ)` with `ℓ = (4EI·dt²/(4m))^¼` (0.18 m at dt = 1e-4 s). The wheel–rail interface
//! needs `A⁻¹` only between DOFs of elements under the wheels, and only where it is not
//! negligible, so the band `|r − c| ≤ k` of `A⁻¹` is computed once (column by column from the
//! LDLᵀ factor, each column in a window around its diagonal), with `k` the largest distance at which any entry, scaled to be dimensionless as
//! `|A⁻¹_rc|·√(A_rr·A_cc)`, still exceeds [`TRUNCATION`]. Beyond it the entries are below double
//! precision relative to the diagonal and are treated as zero.

use crate::solver::{BandedLdlt, SymBandMatrix};

/// Dimensionless magnitude below which entries of the inverse are dropped.
pub const TRUNCATION: f64 = 1e-17;

/// Dimensionless magnitude of a column of the inverse at the ends of its solve window below
/// which the window is wide enough: 1e-20 of [`TRUNCATION`], so what the window leaves out
/// changes no entry that is kept (it is far below their rounding).
pub const WINDOW_GUARD: f64 = 1e-37;

/// Initial half-width of the solve window of a column [DOFs]; doubled as needed (the band of
/// the paper's track at dt = 1e-4 s is about 60 DOFs wide on each side).
const INITIAL_WINDOW: usize = 128;

/// The band `|r − c| ≤ k` of a symmetric matrix inverse.
#[derive(Debug, Clone, PartialEq)]
pub struct InverseBand {
    n: usize,
    k: usize,
    /// Row r holds columns `r − k ..= r + k`.
    data: Vec<f64>,
}

impl InverseBand {
    /// Computes the band of `A⁻¹` from `A` and its factor, column by column. A column of
    /// `A⁻¹` decays away from its diagonal, so each is solved only in a window around the
    /// diagonal ([`BandedLdlt::solve_window_in_place`]), widened until the solution at both of
    /// its ends is below [`WINDOW_GUARD`]: O(n·window) in all instead of O(n²) for full solves,
    /// with the entries kept (above [`TRUNCATION`], 1e20 times larger than what the window
    /// leaves out) those of the full solve.
    pub fn new(a: &SymBandMatrix, factor: &BandedLdlt) -> Self {
        let n = a.n();
        let diag: Vec<f64> = (0..n).map(|i| a.get(i, i).sqrt()).collect();
        let mut columns: Vec<(usize, Vec<f64>)> = Vec::with_capacity(n);
        let mut k = 0usize;
        let mut half = INITIAL_WINDOW.min(n);
        let mut col = Vec::new();
        for c in 0..n {
            let (start, end) = loop {
                let (start, end) = (c.saturating_sub(half), (c + half + 1).min(n));
                col.clear();
                col.resize(end - start, 0.0);
                col[c - start] = 1.0;
                factor.solve_window_in_place(start, &mut col);
                let scaled = |r: usize| col[r - start].abs() * diag[r] * diag[c];
                let open_start = start > 0 && scaled(start) > WINDOW_GUARD;
                let open_end = end < n && scaled(end - 1) > WINDOW_GUARD;
                if !(open_start || open_end) {
                    break (start, end);
                }
                half *= 2;
            };
            let significant = |r: usize| col[r - start].abs() * diag[r] * diag[c] > TRUNCATION;
            let lo = (start..c).find(|&r| significant(r)).unwrap_or(c);
            let hi = (c..end).rev().find(|&r| significant(r)).unwrap_or(c);
            k = k.max(c - lo).max(hi - c);
            columns.push((lo, col[lo - start..=hi - start].to_vec()));
        }
        let w = 2 * k + 1;
        let mut data = vec![0.0; n * w];
        for (c, (from, values)) in columns.into_iter().enumerate() {
            for (off, v) in values.into_iter().enumerate() {
                let r = from + off;
                // Entry (r, c) sits in row r at column offset c − r + k.
                data[r * w + (c + k - r)] = v;
            }
        }
        Self { n, k, data }
    }

    /// The half-width `k` of the band kept.
    pub fn half_width(&self) -> usize {
        self.k
    }

    /// `A⁻¹_rc`, zero outside the band.
    #[inline]
    pub fn get(&self, r: usize, c: usize) -> f64 {
        if r.abs_diff(c) > self.k {
            0.0
        } else {
            self.data[r * (2 * self.k + 1) + (c + self.k - r)]
        }
    }

    /// `A⁻¹_rc` for the four consecutive columns `c0 .. c0 + 4`, when all four lie in the band
    /// (as they do for wheels within reach of each other away from the band's edge).
    #[inline]
    pub fn row4(&self, r: usize, c0: usize) -> Option<&[f64; 4]> {
        if c0 + self.k < r || c0 + 3 > r + self.k || c0 + 3 >= self.n {
            return None;
        }
        let at = r * (2 * self.k + 1) + (c0 + self.k - r);
        self.data[at..at + 4].try_into().ok()
    }

    /// `x += α·(column c of A⁻¹)` over the band (row `c` of the symmetric inverse is its column
    /// `c`): the response to a unit load on DOF `c`, as far as it is not below
    /// [`TRUNCATION`].
    #[inline]
    pub fn add_column(&self, c: usize, alpha: f64, x: &mut [f64]) {
        let w = 2 * self.k + 1;
        let r0 = c.saturating_sub(self.k);
        let r1 = (c + self.k).min(self.n - 1);
        let col = &self.data[c * w + (r0 + self.k - c)..=c * w + (r1 + self.k - c)];
        for (xi, v) in x[r0..=r1].iter_mut().zip(col) {
            *xi += alpha * v;
        }
    }

    /// `(A⁻¹·v)_r` from the band of row `r`.
    #[inline]
    pub fn row_dot(&self, r: usize, v: &[f64]) -> f64 {
        let w = 2 * self.k + 1;
        let c0 = r.saturating_sub(self.k);
        let c1 = (r + self.k).min(self.n - 1);
        let row = &self.data[r * w + (c0 + self.k - r)..=r * w + (c1 + self.k - r)];
        crate::solver::banded::dot(row, &v[c0..=c1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_of_the_inverse_reproduces_a_solve() {
        // A diagonally dominant band matrix has a rapidly decaying inverse.
        let n = 60;
        let mut a = SymBandMatrix::zeros(n, 3);
        for i in 0..n {
            a.add(i, i, 10.0);
            for k in 1..=3.min(i) {
                a.add(i, i - k, 1.0 / (k as f64 + 1.0));
            }
        }
        let f = a.factor().unwrap();
        let band = InverseBand::new(&a, &f);
        let v: Vec<f64> = (0..n).map(|i| (i as f64 * 0.3).sin()).collect();
        let mut x = v.clone();
        f.solve_in_place(&mut x);
        for r in 0..n {
            assert!((band.row_dot(r, &v) - x[r]).abs() < 1e-15, "row {r}");
        }
        assert!(band.half_width() < n);
    }

    /// The windowed column solves give the band of full solves bit for bit, on a matrix whose
    /// inverse decays slowly enough that the window must widen (and on its half-bandwidth-3
    /// kernel path).
    #[test]
    fn windowed_band_equals_the_band_of_full_solves() {
        let n = 1500;
        let mut a = SymBandMatrix::zeros(n, 3);
        for i in 0..n {
            a.add(i, i, 3.6);
            for (k, v) in [(1, -1.0), (2, -0.5), (3, -0.25)] {
                if i >= k {
                    a.add(i, i - k, v);
                }
            }
        }
        let f = a.factor().unwrap();
        let band = InverseBand::new(&a, &f);
        let k = band.half_width();
        assert!(k > INITIAL_WINDOW, "the window had to widen (k = {k})");
        assert!(2 * k + 1 < n, "and stays far from the whole matrix");
        let diag: Vec<f64> = (0..n).map(|i| a.get(i, i).sqrt()).collect();
        let mut col = vec![0.0; n];
        for c in (0..n).step_by(7) {
            col.iter_mut().for_each(|v| *v = 0.0);
            col[c] = 1.0;
            f.solve_in_place(&mut col);
            // What the band keeps of a column: from its first to its last significant entry.
            let significant = |r: usize| col[r].abs() * diag[r] * diag[c] > TRUNCATION;
            let lo = (0..c).find(|&r| significant(r)).unwrap_or(c);
            let hi = (c..n).rev().find(|&r| significant(r)).unwrap_or(c);
            for r in c.saturating_sub(k)..(c + k + 1).min(n) {
                let want = if (lo..=hi).contains(&r) { col[r] } else { 0.0 };
                assert_eq!(band.get(r, c).to_bits(), want.to_bits(), "({r}, {c})");
            }
        }
    }
}
