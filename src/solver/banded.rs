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

    /// The principal sub-matrix of rows and columns `range`.
    pub fn principal(&self, range: std::ops::Range<usize>) -> Self {
        let mut out = Self::zeros(range.len(), self.p);
        for i in range.clone() {
            for j in i.saturating_sub(self.p).max(range.start)..=i {
                out.add(i - range.start, j - range.start, self.get(i, j));
            }
        }
        out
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

/// The product `y = A·x + B·z` of two symmetric band matrices of equal band, stored by their
/// `p + 1` lower diagonals (zero-padded; the upper ones are the same, shifted) so the product is
/// a few unit-stride streams with no scatter and no bounds tests: the Newmark right-hand side
/// `M·p_a + C·p_v` of the track, once per step.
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
    /// Stores `a` and `b` by lower diagonals.
    pub fn new(a: &SymBandMatrix, b: &SymBandMatrix) -> Self {
        assert_eq!((a.n, a.p), (b.n, b.p));
        let (n, p) = (a.n, a.p);
        // Lower diagonal k holds A[i][i − k] at k·(n + p) + i (zero for i < k and past n).
        let stride = n + p;
        let full = |m: &SymBandMatrix| {
            let mut out = vec![0.0; (p + 1) * stride];
            for k in 0..=p {
                for i in k..n {
                    out[k * stride + i] = m.get(i, i - k);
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
        super::kernels::band_pair(self.n, self.p, &self.a, &self.b, x, z, y, (0, self.n));
    }

    /// [`Self::apply`] on the rows `rows` only (the other entries of `y` are left alone); the
    /// values on those rows are the full product's, bit for bit.
    pub fn apply_rows(&self, x: &[f64], z: &[f64], y: &mut [f64], rows: std::ops::Range<usize>) {
        assert!(x.len() == self.padded_len() && z.len() == self.padded_len());
        assert_eq!(y.len(), self.n);
        assert!(rows.start <= rows.end && rows.end <= self.n);
        super::kernels::band_pair(
            self.n,
            self.p,
            &self.a,
            &self.b,
            x,
            z,
            y,
            (rows.start, rows.end),
        );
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
    /// Solves the equations of rows `start .. start + b.len()` with every unknown and every
    /// right-hand side outside that window taken as zero (`b` holds the window's right-hand
    /// side and becomes its solution). The arithmetic inside the window is that of
    /// [`Self::solve_in_place`]: for a right-hand side that is zero before the window, the
    /// forward pass is the same; the backward pass differs only by the solution past the window's
    /// end, taken as zero. So when the solution is negligible there (a column of the inverse,
    /// which decays away from its diagonal), the window gives the full solve's values.
    pub fn solve_window_in_place(&self, start: usize, b: &mut [f64]) {
        let end = start + b.len();
        assert!(end <= self.n);
        let (p, w) = (self.p, self.p + 1);
        if p == 3 && b.len() >= 4 {
            super::kernels::ldlt_p3(
                &self.l[start * w..end * w],
                &self.lt[start * w..end * w],
                &self.inv_d[start..end],
                b,
            );
            return;
        }
        let m = b.len();
        for i in 1..m {
            let row = &self.l[(start + i) * w..(start + i + 1) * w];
            let mut s = b[i];
            for k in 1..=p.min(i) {
                s -= row[k] * b[i - k];
            }
            b[i] = s;
        }
        for (v, inv) in b.iter_mut().zip(&self.inv_d[start..end]) {
            *v *= inv;
        }
        for i in (0..m).rev() {
            let xi = b[i];
            let row = &self.l[(start + i) * w..(start + i + 1) * w];
            for k in 1..=p.min(i) {
                b[i - k] -= row[k] * xi;
            }
        }
    }

    /// The solve for half-bandwidth 3 (the Hermite beam): the hot path of every track step.
    fn solve_p3(&self, b: &mut [f64]) {
        super::kernels::ldlt_p3(&self.l, &self.lt, &self.inv_d, b);
    }
}

/// A symmetric positive definite band matrix of half-bandwidth 3 solved as two independent
/// halves and a separator (one level of nested dissection).
///
/// A banded triangular solve is a chain of dependent multiply–adds, so its speed is set by the
/// latency of one multiply–add per row, not by arithmetic throughput. Ordering the unknowns as
/// top `T = [0, m)`, bottom `B = [m+3, n)` and separator `S = [m, m+3)` (with half-bandwidth 3,
/// the three separator rows are all that couple T and B) splits the work into two independent
/// chains that run interleaved, plus a 3×3 Schur complement:
///
/// ```text
///   u_T = A_TT⁻¹·b_T,  u_B = A_BB⁻¹·b_B                    (interleaved)
///   x_S = Σ⁻¹·(b_S − A_ST·u_T − A_SB·u_B),  Σ = A_SS − A_ST·G_T − A_SB·G_B
///   x_T = u_T − G_T·x_S,  x_B = u_B − G_B·x_S,  G_T = A_TT⁻¹·A_TS,  G_B = A_BB⁻¹·A_BS
/// ```
///
/// The columns of `G` decay away from the separator like the inverse itself; entries below
/// [`SPLIT_TRUNCATION`] (dimensionless, `|G_rs|·√(A_rr/A_ss)`) are dropped, so updating x costs
/// a few dozen entries instead of three passes over the vector.
#[derive(Debug, Clone, PartialEq)]
pub struct SplitLdlt {
    n: usize,
    m: usize,
    top: BandedLdlt,
    bottom: BandedLdlt,
    /// `A[m+s][m−3+c]`.
    a_st: [[f64; 3]; 3],
    /// `A[m+s][m+3+c]`.
    a_sb: [[f64; 3]; 3],
    /// Column s of `G_T`: its first kept row and the values down to row m − 1.
    g_top: [(usize, Vec<f64>); 3],
    /// Column s of `G_B`: the values from the first row of B, and how many are kept.
    g_bottom: [Vec<f64>; 3],
    /// `Σ⁻¹`.
    schur_inv: [[f64; 3]; 3],
}

/// Dimensionless magnitude below which entries of the separator columns are dropped.
pub const SPLIT_TRUNCATION: f64 = 1e-17;

impl SplitLdlt {
    /// Factors `a` (half-bandwidth 3, order at least 16).
    pub fn new(a: &SymBandMatrix) -> Result<Self, NotPositiveDefinite> {
        assert!(
            a.p == 3 && a.n >= 16,
            "split solve needs half-bandwidth 3 and n >= 16"
        );
        let n = a.n;
        let m = (n - 3) / 2;
        let top = a.principal(0..m).factor()?;
        let bottom = a
            .principal(m + 3..n)
            .factor()
            .map_err(|e| NotPositiveDefinite {
                row: e.row + m + 3,
                pivot: e.pivot,
            })?;
        let mut a_st = [[0.0; 3]; 3];
        let mut a_sb = [[0.0; 3]; 3];
        for s in 0..3 {
            for c in 0..3 {
                a_st[s][c] = a.get(m + s, m - 3 + c);
                a_sb[s][c] = a.get(m + s, m + 3 + c);
            }
        }
        let nb = n - m - 3;
        let diag = |i: usize| a.get(i, i);
        let mut g_top: [(usize, Vec<f64>); 3] = Default::default();
        let mut g_bottom: [Vec<f64>; 3] = Default::default();
        let mut schur = [[0.0; 3]; 3];
        for s in 0..3 {
            // G_T column s = A_TT⁻¹·A_T,(m+s).
            let mut col = vec![0.0; m];
            for c in 0..3 {
                col[m - 3 + c] = a_st[s][c];
            }
            top.solve_in_place(&mut col);
            let scale = diag(m + s);
            let first = (0..m)
                .find(|&r| col[r].abs() * (diag(r) / scale).sqrt() > SPLIT_TRUNCATION)
                .unwrap_or(m - 1);
            g_top[s] = (first, col[first..].to_vec());
            let mut col = vec![0.0; nb];
            col[..3].copy_from_slice(&a_sb[s]);
            bottom.solve_in_place(&mut col);
            let last = (0..nb)
                .rev()
                .find(|&r| col[r].abs() * (diag(m + 3 + r) / scale).sqrt() > SPLIT_TRUNCATION)
                .unwrap_or(0);
            col.truncate(last + 1);
            g_bottom[s] = col;
        }
        // Σ = A_SS − A_ST·G_T − A_SB·G_B (only G's rows next to the separator meet A_ST, A_SB).
        for r in 0..3 {
            for s in 0..3 {
                let mut v = a.get(m + r, m + s);
                let (first, g) = &g_top[s];
                for c in 0..3 {
                    let row = m - 3 + c;
                    if row >= *first {
                        v -= a_st[r][c] * g[row - first];
                    }
                    if let Some(gb) = g_bottom[s].get(c) {
                        v -= a_sb[r][c] * gb;
                    }
                }
                schur[r][s] = v;
            }
        }
        let sm = nalgebra::Matrix3::from_fn(|r, c| schur[r][c]);
        let inv = sm.try_inverse().ok_or(NotPositiveDefinite {
            row: m,
            pivot: sm.determinant(),
        })?;
        let schur_inv = std::array::from_fn(|r| std::array::from_fn(|c| inv[(r, c)]));
        Ok(Self {
            n,
            m,
            top,
            bottom,
            a_st,
            a_sb,
            g_top,
            g_bottom,
            schur_inv,
        })
    }

    /// Order of the matrix.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Solves `A·x = b` in place.
    pub fn solve_in_place(&self, b: &mut [f64]) {
        assert_eq!(b.len(), self.n);
        let m = self.m;
        let (bt, rest) = b.split_at_mut(m);
        let (bs, bb) = rest.split_at_mut(3);
        let (t, u) = (&self.top, &self.bottom);
        super::kernels::ldlt_p3_pair(&t.l, &t.lt, &t.inv_d, bt, &u.l, &u.lt, &u.inv_d, bb);
        let mut r = [0.0; 3];
        for s in 0..3 {
            let mut v = bs[s];
            for c in 0..3 {
                v -= self.a_st[s][c] * bt[m - 3 + c] + self.a_sb[s][c] * bb[c];
            }
            r[s] = v;
        }
        let xs: [f64; 3] =
            std::array::from_fn(|s| (0..3).map(|c| self.schur_inv[s][c] * r[c]).sum());
        for s in 0..3 {
            let (first, g) = &self.g_top[s];
            for (x, gv) in bt[*first..].iter_mut().zip(g) {
                *x -= gv * xs[s];
            }
            for (x, gv) in bb.iter_mut().zip(&self.g_bottom[s]) {
                *x -= gv * xs[s];
            }
        }
        bs.copy_from_slice(&xs);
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
    fn band_pair_equals_two_products_at_another_size() {
        let a = test_matrix(17, 3);
        let b = a.linear_combination(0.5, &test_matrix(17, 3), -2.0);
        let x: Vec<f64> = (0..17).map(|i| i as f64).collect();
        let z: Vec<f64> = (0..17).map(|i| (i as f64).cos()).collect();
        let (mut y1, mut y2, mut y) = (vec![0.0; 17], vec![0.0; 17], vec![0.0; 17]);
        a.mul_vec(&x, &mut y1);
        b.mul_vec(&z, &mut y2);
        let pad = |v: &[f64]| [vec![0.0; 3], v.to_vec(), vec![0.0; 3]].concat();
        BandPair::new(&a, &b).apply(&pad(&x), &pad(&z), &mut y);
        for i in 0..17 {
            assert!((y[i] - y1[i] - y2[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn band_pair_on_a_range_of_rows_is_the_full_product_there_bit_for_bit() {
        let n = 600;
        let a = test_matrix(n, 3);
        let b = a.linear_combination(0.3, &test_matrix(n, 3), 1.5);
        let pad = |v: Vec<f64>| [vec![0.0; 3], v, vec![0.0; 3]].concat();
        let x = pad((0..n).map(|i| (i as f64 * 0.7).sin()).collect());
        let z = pad((0..n).map(|i| (i as f64 * 0.2).cos()).collect());
        let pair = BandPair::new(&a, &b);
        let mut full = vec![0.0; n];
        pair.apply(&x, &z, &mut full);
        for rows in [0..n, 1..2, 257..513, 300..600, 599..600, 5..5] {
            let mut y = vec![f64::NAN; n];
            pair.apply_rows(&x, &z, &mut y, rows.clone());
            for i in 0..n {
                if rows.contains(&i) {
                    assert_eq!(y[i].to_bits(), full[i].to_bits(), "row {i} of {rows:?}");
                } else {
                    assert!(y[i].is_nan(), "row {i} outside {rows:?} was written");
                }
            }
        }
    }

    #[test]
    fn band_pair_equals_two_products() {
        let a = test_matrix(19, 3);
        let b = a.linear_combination(0.3, &test_matrix(19, 3), 1.5);
        let x: Vec<f64> = (0..19).map(|i| (i as f64).sin()).collect();
        let z: Vec<f64> = (0..19).map(|i| (i as f64 * 0.2).cos()).collect();
        let mut expected = vec![0.0; 19];
        let (mut ax, mut bz) = (vec![0.0; 19], vec![0.0; 19]);
        a.mul_vec(&x, &mut ax);
        b.mul_vec(&z, &mut bz);
        for i in 0..19 {
            expected[i] = ax[i] + bz[i];
        }
        let pair = BandPair::new(&a, &b);
        let pad = |v: &[f64]| [vec![0.0; 3], v.to_vec(), vec![0.0; 3]].concat();
        let mut y = vec![0.0; 19];
        pair.apply(&pad(&x), &pad(&z), &mut y);
        for (u, v) in y.iter().zip(&expected) {
            assert!((u - v).abs() < 1e-12);
        }
    }

    #[test]
    fn split_solve_equals_the_plain_one() {
        for n in [16, 17, 40, 41] {
            let a = test_matrix(n, 3);
            let split = SplitLdlt::new(&a).unwrap();
            let plain = a.factor().unwrap();
            let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin() + 0.1).collect();
            let (mut x1, mut x2) = (b.clone(), b.clone());
            split.solve_in_place(&mut x1);
            plain.solve_in_place(&mut x2);
            for (u, v) in x1.iter().zip(&x2) {
                assert!((u - v).abs() < 1e-13, "n = {n}: {u} vs {v}");
            }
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
