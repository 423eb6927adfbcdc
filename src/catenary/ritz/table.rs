//! The contact-point table of the catenary model: the modal rows of the contact wire's
//! displacement, `Φ_cᵀψ(x_i)`, on a fine grid `x_i = i·L/R`, i = 0..=R, R = 8·N_c
//! ([`super::model::TABLE_REFINEMENT`] points per half-wavelength of the highest term), from
//! which the step interpolates the moving contact point.
//!
//! **Why by FFT.** Row i of the table is `Σ_k Φ_c[k, m]·sin(kπi/R)` for every mode m: for each
//! mode, a discrete sine transform (DST-I) of its contact wire column. As a matrix product
//! with the sampled sines it costs 2·N·N_c·R flops (6.8 s of the 4800-coordinate build, more
//! than the eigen-solver); a DST by a fast Fourier transform of length 2R costs
//! O(N·R·log R), a fortieth of that there. No crate does a DST-I of real data directly in
//! f64 with a choice of length, so it is written here on rustfft's complex transform: the odd
//! extension `z_k = x_k`, `z_{2R−k} = −x_k` of a real sequence has the transform
//! `Z_i = −2i·Σ_k x_k sin(πik/R)`, purely imaginary, so two modes go through one complex
//! transform (`x = x¹ + i·x²` gives `Z = −2i·y¹ + 2·y²`). The result agrees with the product
//! with directly evaluated sines to rounding (`tests` below: 1e-13 of the column norm).

use std::sync::Arc;

use nalgebra::DMatrix;
use rayon::prelude::*;
use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};

/// Modes per task: each task's rows of the table are written as one contiguous piece of this
/// many values (64 bytes), so that the scatter into the row-major table stays cache friendly.
const MODES_PER_TASK: usize = 8;

/// The table of the modal matrix `phi` (its contact wire rows `co..co + nc`), row-major: row i
/// (grid point i of `rows = R + 1`) holds, for every mode m, `Σ_{k=1}^{nc} Φ[co+k−1, m]·sin(kπi/R)`;
/// only the first `stored` rows are kept.
pub fn contact_table(
    phi: &DMatrix<f64>,
    co: usize,
    nc: usize,
    rows: usize,
    stored: usize,
) -> Vec<f64> {
    let n = phi.ncols();
    assert!(rows >= 2 && co + nc <= phi.nrows() && stored <= rows);
    let r = rows - 1;
    assert!(nc < r, "the grid must be finer than the highest term");
    let fft = FftPlanner::new().plan_fft_forward(2 * r);
    let mut table = vec![0.0; n * stored];
    let tasks: Vec<usize> = (0..n).step_by(MODES_PER_TASK).collect();
    // Groups of tasks run in parallel; their results (rows × MODES_PER_TASK each) are then
    // copied into the table, so that only a group's results exist at a time.
    let group = 4 * rayon::current_num_threads().max(1);
    for chunk in tasks.chunks(group) {
        let pieces: Vec<(usize, Vec<f64>)> = chunk
            .par_iter()
            .map(|&m0| (m0, task(phi, co, nc, r, stored, m0, &fft)))
            .collect();
        for (m0, piece) in pieces {
            let width = MODES_PER_TASK.min(n - m0);
            for i in 0..stored {
                table[i * n + m0..i * n + m0 + width]
                    .copy_from_slice(&piece[i * MODES_PER_TASK..i * MODES_PER_TASK + width]);
            }
        }
    }
    table
}

/// The table's columns m0.. m0 + MODES_PER_TASK (fewer at the end) in its first `rows` rows,
/// row-major with MODES_PER_TASK values per row.
fn task(
    phi: &DMatrix<f64>,
    co: usize,
    nc: usize,
    r: usize,
    rows: usize,
    m0: usize,
    fft: &Arc<dyn Fft<f64>>,
) -> Vec<f64> {
    let n = phi.ncols();
    let mut out = vec![0.0; rows * MODES_PER_TASK];
    let mut buf = vec![Complex::new(0.0, 0.0); 2 * r];
    let mut scratch = vec![Complex::new(0.0, 0.0); fft.get_inplace_scratch_len()];
    for pair in (m0..(m0 + MODES_PER_TASK).min(n)).step_by(2) {
        let second = pair + 1 < n && pair + 1 < m0 + MODES_PER_TASK;
        buf.iter_mut().for_each(|z| *z = Complex::new(0.0, 0.0));
        let c1 = phi.column(pair);
        for k in 1..=nc {
            let re = c1[co + k - 1];
            let im = if second {
                phi[(co + k - 1, pair + 1)]
            } else {
                0.0
            };
            buf[k] = Complex::new(re, im);
            buf[2 * r - k] = Complex::new(-re, -im);
        }
        fft.process_with_scratch(&mut buf, &mut scratch);
        let j = pair - m0;
        for i in 0..rows {
            // Z = −2i·y¹ + 2·y²: y¹ = −Im Z / 2, y² = Re Z / 2.
            out[i * MODES_PER_TASK + j] = -0.5 * buf[i].im;
            if second {
                out[i * MODES_PER_TASK + j + 1] = 0.5 * buf[i].re;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fft_table_equals_the_product_with_the_sines() {
        // 13 modes (odd, and not a multiple of the task width), 6 contact terms after 5
        // messenger rows, a grid of R = 8·6.
        let (nm, nc, n) = (5, 6, 13);
        let phi = DMatrix::from_fn(nm + nc, n, |i, j| {
            ((i * 7 + j * 3) % 11) as f64 - 5.0 + 0.1 * j as f64
        });
        let rows = 8 * nc + 1;
        let r = (rows - 1) as f64;
        let table = contact_table(&phi, nm, nc, rows, rows);
        // The first rows alone are the same numbers.
        let half = contact_table(&phi, nm, nc, rows, rows / 2 + 3);
        assert_eq!(half[..], table[..half.len()]);
        for i in 0..rows {
            for m in 0..n {
                let direct: f64 = (1..=nc)
                    .map(|k| {
                        phi[(nm + k - 1, m)] * (std::f64::consts::PI * (k * i) as f64 / r).sin()
                    })
                    .sum();
                let norm: f64 = (1..=nc).map(|k| phi[(nm + k - 1, m)].abs()).sum();
                assert!(
                    (table[i * n + m] - direct).abs() <= 1e-13 * norm,
                    "row {i}, mode {m}: {} vs {direct}",
                    table[i * n + m]
                );
            }
        }
    }
}
