//! A symmetric banded matrix and its LDLᵀ factorisation.
//!
//! Written by hand because the crates we depend on have no banded solver: nalgebra's
//! factorisations are dense (O(n³) for the 2 400 track DOFs), and the sparse crates bring a
//! general fill-reducing machinery that a 2×2-block tridiagonal beam matrix does not need. With
//! node-interleaved Hermite DOFs `(w₀, θ₀, w₁, θ₁, …)` the beam matrices have a half-bandwidth of
//! 3, so the factorisation costs O(n·p²) and a solve O(n·p), with no pivoting (the Newmark
//! effective matrix of the beam is symmetric positive definite).

pub use super::kernels::dot;

/// A symmetric matrix with half-bandwidth `p`: `A[i][j] = 0` for `|i − j| > p`.
///
/// Storage is the lower band, row by row: `lower[i·(p+1) + k] = A[i][i−k]` for `k = 0..=p`
/// (entries with `i − k < 0` are unused zeros).
#[derive(Debug, Clone, PartialEq)]
pub struct SymBandMatrix {
    n: usize,
    p: usize,
    lower: Vec<f64>,
}

impl SymBandMatrix {
    /// An `n × n` zero matrix of half-bandwidth `p`.
    pub fn zeros(n: usize, p: usize) -> Self {
        Self {
            n,
            p,
            lower: vec![0.0; n * (p + 1)],
        }
    }

    /// Order of the matrix.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Half-bandwidth.
    pub fn half_bandwidth(&self) -> usize {
        self.p
    }

    /// Entry `(i, j)` (zero outside the band).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let (r, c) = if i >= j { (i, j) } else { (j, i) };
        if r - c > self.p {
            0.0
        } else {
            self.lower[r * (self.p + 1) + (r - c)]
        }
    }

    /// Adds `v` to entries `(i, j)` and `(j, i)` (once if `i == j`).
    ///
    /// # Panics
    /// If `|i − j|` exceeds the half-bandwidth: that is an assembly bug, not bad input.
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        let (r, c) = if i >= j { (i, j) } else { (j, i) };
        assert!(r - c <= self.p, "entry ({i}, {j}) outside the band");
        self.lower[r * (self.p + 1) + (r - c)] += v;
    }

    /// `self·α + other·β`, for matrices of the same shape.
    pub fn linear_combination(&self, alpha: f64, other: &Self, beta: f64) -> Self {
        assert_eq!((self.n, self.p), (other.n, other.p));
        Self {
            n: self.n,
            p: self.p,
            lower: self
                .lower
                .iter()
                .zip(&other.lower)
                .map(|(a, b)| alpha * a + beta * b)
                .collect(),
        }
    }

    /// `y = A·x`.
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        assert_eq!(x.len(), self.n);
        assert_eq!(y.len(), self.n);
        y.iter_mut().for_each(|v| *v = 0.0);
        let w = self.p + 1;
        for i in 0..self.n {
            let row = &self.lower[i * w..(i + 1) * w];
            let mut acc = row[0] * x[i];
            for k in 1..=self.p.min(i) {
                acc += row[k] * x[i - k];
                y[i - k] += row[k] * x[i];
            }
            y[i] += acc;
        }
    }

    /// `y = A·x + B·z` in one pass, for two matrices of the same band (the Newmark right-hand
    /// side `M·p + C·s` of the track).
    pub fn mul_vec_pair(a: &Self, x: &[f64], b: &Self, z: &[f64], y: &mut [f64]) {
        assert_eq!((a.n, a.p), (b.n, b.p));
        let n = a.n;
        let p = a.p;
        assert!(x.len() == n && z.len() == n && y.len() == n);
        let w = p + 1;
        y.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..n {
            let ra = &a.lower[i * w..(i + 1) * w];
            let rb = &b.lower[i * w..(i + 1) * w];
            let mut acc = ra[0] * x[i] + rb[0] * z[i];
            for k in 1..=p.min(i) {
                acc += ra[k] * x[i - k] + rb[k] * z[i - k];
                y[i - k] += ra[k] * x[i] + rb[k] * z[i];
            }
            y[i] += acc;
        }
    }

    /// LDLᵀ factorisation without pivoting. Fails if a pivot is not positive and finite, i.e.
    /// the matrix is not positive definite (within rounding).
    pub fn factor(&self) -> Result<BandedLdlt, NotPositiveDefinite> {
        let (n, p) = (self.n, self.p);
        let w = p + 1;
        // l[i*w + k] = L[i][i-k] for k >= 1; d[i] = D[i].
        let mut l = vec![0.0; n * w];
        let mut d = vec![0.0; n];
        for i in 0..n {
            let j0 = i.saturating_sub(p);
            for j in j0..=i {
                // s = A[i][j] - sum_{k<j, k>=j0} L[i][k] D[k] L[j][k]
                let mut s = self.lower[i * w + (i - j)];
                let k0 = j0.max(j.saturating_sub(p));
                for k in k0..j {
                    s -= l[i * w + (i - k)] * d[k] * l[j * w + (j - k)];
                }
                if j == i {
                    if !(s > 0.0 && s.is_finite()) {
                        return Err(NotPositiveDefinite { row: i, pivot: s });
                    }
                    d[i] = s;
                } else {
                    l[i * w + (i - j)] = s / d[j];
                }
            }
        }
        let inv_d = d.iter().map(|v| 1.0 / v).collect();
        // The columns of L, for the backward substitution: lt[i·w + k] = L[i+k][i].
        let mut lt = vec![0.0; n * w];
        for i in 0..n {
            for k in 1..=p {
                if i + k < n {
                    lt[i * w + k] = l[(i + k) * w + k];
                }
            }
        }
        Ok(BandedLdlt { n, p, l, lt, inv_d })
    }
}

/// The product `y = A·x + B·z` of two symmetric band matrices of equal band, stored by
/// diagonals (`2p + 1` of them, zero-padded) so the product is a few unit-stride streams with no
/// scatter and no bounds tests: the Newmark right-hand side `M·p_a + C·p_v` of the track, once
/// per step.
///
/// `x` and `z` are passed **padded**: `p` zeros, the `n` values, `p` zeros.
#[derive(Debug, Clone, PartialEq)]
pub struct BandPair {
    n: usize,
    p: usize,
    a: Vec<f64>,
    b: Vec<f64>,
}

impl BandPair {
    /// Stores `a` and `b` as full rows.
    pub fn new(a: &SymBandMatrix, b: &SymBandMatrix) -> Self {
        assert_eq!((a.n, a.p), (b.n, b.p));
        let (n, p) = (a.n, a.p);
        let w = 2 * p + 1;
        // Diagonal k holds A[i][i + k − p] at k·n + i.
        let full = |m: &SymBandMatrix| {
            let mut out = vec![0.0; n * w];
            for k in 0..w {
                for i in 0..n {
                    let j = i as isize + k as isize - p as isize;
                    if j >= 0 && (j as usize) < n {
                        out[k * n + i] = m.get(i, j as usize);
                    }
                }
            }
            out
        };
        Self {
            n,
            p,
            a: full(a),
            b: full(b),
        }
    }

    /// Length of a padded vector, `n + 2p`.
    pub fn padded_len(&self) -> usize {
        self.n + 2 * self.p
    }

    /// Offset of the first value in a padded vector, `p`.
    pub fn pad(&self) -> usize {
        self.p
    }

    /// `y = A·x + B·z` with padded `x`, `z`.
    pub fn apply(&self, x: &[f64], z: &[f64], y: &mut [f64]) {
        assert!(x.len() == self.padded_len() && z.len() == self.padded_len());
        assert_eq!(y.len(), self.n);
        super::kernels::band_pair(self.n, &self.a, &self.b, x, z, y);
    }
}

/// The factorisation met a non-positive pivot.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("matrix is not positive definite: pivot {pivot:e} at row {row}")]
pub struct NotPositiveDefinite {
    /// Row of the failing pivot.
    pub row: usize,
    /// The pivot value.
    pub pivot: f64,
}

/// `A = L·D·Lᵀ` of a [`SymBandMatrix`], `L` unit lower triangular with the same band.
#[derive(Debug, Clone, PartialEq)]
pub struct BandedLdlt {
    n: usize,
    p: usize,
    /// `l[i·(p+1) + k] = L[i][i−k]`.
    l: Vec<f64>,
    /// `lt[i·(p+1) + k] = L[i+k][i]`.
    lt: Vec<f64>,
    inv_d: Vec<f64>,
}

impl BandedLdlt {
    /// Order of the matrix.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Solves `A·x = b` in place (`b` becomes `x`).
    pub fn solve_in_place(&self, b: &mut [f64]) {
        assert_eq!(b.len(), self.n);
        if self.p == 3 && self.n >= 4 {
            self.solve_p3(b);
            return;
        }
        let (n, p) = (self.n, self.p);
        let w = p + 1;
        // Forward: L·y = b.
        for i in 1..n {
            let row = &self.l[i * w..(i + 1) * w];
            let mut s = b[i];
            for k in 1..=p.min(i) {
                s -= row[k] * b[i - k];
            }
            b[i] = s;
        }
        // Diagonal.
        for (v, inv) in b.iter_mut().zip(&self.inv_d) {
            *v *= inv;
        }
        // Backward: Lᵀ·x = y.
        for i in (0..n).rev() {
            let xi = b[i];
            let row = &self.l[i * w..(i + 1) * w];
            for k in 1..=p.min(i) {
                b[i - k] -= row[k] * xi;
            }
        }
    }
}

impl BandedLdlt {
    /// The solve for half-bandwidth 3 (the Hermite beam): the hot path of every track step.
    fn solve_p3(&self, b: &mut [f64]) {
        super::kernels::ldlt_p3(&self.l, &self.lt, &self.inv_d, b);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn test_matrix(n: usize, p: usize) -> SymBandMatrix {
        let mut a = SymBandMatrix::zeros(n, p);
        for i in 0..n {
            a.add(i, i, 10.0 + i as f64 * 0.1);
            for k in 1..=p.min(i) {
                a.add(i, i - k, 1.0 / (k as f64 + 1.0) + 0.01 * i as f64);
            }
        }
        a
    }

    #[test]
    fn solve_inverts_mul_vec() {
        let a = test_matrix(40, 3);
        let x: Vec<f64> = (0..40).map(|i| (i as f64 * 0.7).sin()).collect();
        let mut b = vec![0.0; 40];
        a.mul_vec(&x, &mut b);
        a.factor().unwrap().solve_in_place(&mut b);
        for (u, v) in x.iter().zip(&b) {
            assert!((u - v).abs() < 1e-13, "{u} vs {v}");
        }
    }

    #[test]
    fn unrolled_solve_equals_the_general_one() {
        let a = test_matrix(23, 3);
        let f = a.factor().unwrap();
        let b: Vec<f64> = (0..23).map(|i| (i as f64 * 1.3).cos()).collect();
        let mut x = b.clone();
        f.solve_p3(&mut x);
        let mut r = vec![0.0; 23];
        a.mul_vec(&x, &mut r);
        for (u, v) in r.iter().zip(&b) {
            assert!((u - v).abs() < 1e-13);
        }
    }

    #[test]
    fn dot_equals_the_plain_sum() {
        let a: Vec<f64> = (0..37).map(|i| i as f64 * 0.5).collect();
        let b: Vec<f64> = (0..37).map(|i| 1.0 / (i as f64 + 1.0)).collect();
        let plain: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
        assert!((dot(&a, &b) - plain).abs() < 1e-12);
    }

    #[test]
    fn mul_vec_pair_equals_two_products() {
        let a = test_matrix(17, 3);
        let b = a.linear_combination(0.5, &test_matrix(17, 3), -2.0);
        let x: Vec<f64> = (0..17).map(|i| i as f64).collect();
        let z: Vec<f64> = (0..17).map(|i| (i as f64).cos()).collect();
        let (mut y1, mut y2, mut y) = (vec![0.0; 17], vec![0.0; 17], vec![0.0; 17]);
        a.mul_vec(&x, &mut y1);
        b.mul_vec(&z, &mut y2);
        SymBandMatrix::mul_vec_pair(&a, &x, &b, &z, &mut y);
        for i in 0..17 {
            assert!((y[i] - y1[i] - y2[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn band_pair_equals_mul_vec_pair() {
        let a = test_matrix(19, 3);
        let b = a.linear_combination(0.3, &test_matrix(19, 3), 1.5);
        let x: Vec<f64> = (0..19).map(|i| (i as f64).sin()).collect();
        let z: Vec<f64> = (0..19).map(|i| (i as f64 * 0.2).cos()).collect();
        let mut expected = vec![0.0; 19];
        SymBandMatrix::mul_vec_pair(&a, &x, &b, &z, &mut expected);
        let pair = BandPair::new(&a, &b);
        let pad = |v: &[f64]| [vec![0.0; 3], v.to_vec(), vec![0.0; 3]].concat();
        let mut y = vec![0.0; 19];
        pair.apply(&pad(&x), &pad(&z), &mut y);
        for (u, v) in y.iter().zip(&expected) {
            assert!((u - v).abs() < 1e-12);
        }
    }

    #[test]
    fn indefinite_matrix_is_refused() {
        let mut a = SymBandMatrix::zeros(3, 1);
        a.add(0, 0, 1.0);
        a.add(1, 0, 2.0);
        a.add(1, 1, 1.0);
        a.add(2, 2, 1.0);
        assert!(a.factor().is_err());
    }
}
