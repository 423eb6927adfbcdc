//! The three inner loops of a track step (a banded triangular solve, a banded product, a dot
//! product), written once and compiled twice: with plain `a·b + c`, and with fused multiply–add
//! inside a `#[target_feature(enable = "avx2,fma")]` wrapper chosen at run time when the
//! processor has it. The dependencies are built for the baseline x86-64 target (no FMA), and the
//! triangular solve is latency-bound: a fused multiply–add halves the length of its recurrence.
//!
//! Both paths give results within rounding of each other; on one machine the same path is taken
//! every time, so runs stay bit-for-bit reproducible there.

/// How `a·b + c` is evaluated.
pub(crate) trait MulAdd {
    fn mul_add(a: f64, b: f64, c: f64) -> f64;
}

/// Two roundings.
pub(crate) struct Plain;
impl MulAdd for Plain {
    #[inline(always)]
    fn mul_add(a: f64, b: f64, c: f64) -> f64 {
        a * b + c
    }
}

/// One rounding (only used inside the FMA-enabled wrappers).
pub(crate) struct Fused;
impl MulAdd for Fused {
    #[inline(always)]
    fn mul_add(a: f64, b: f64, c: f64) -> f64 {
        a.mul_add(b, c)
    }
}

/// Whether the fused path is available on this processor (cached by the std macro).
#[inline]
pub(crate) fn has_fma() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("fma") && std::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Generates `$name(args)` dispatching to `$kernel::<Fused>` under AVX2+FMA or
/// `$kernel::<Plain>` otherwise.
macro_rules! dispatch {
    ($(#[$doc:meta])* $vis:vis fn $name:ident($($arg:ident: $ty:ty),*) -> $ret:ty => $kernel:ident) => {
        $(#[$doc])*
        #[inline]
        $vis fn $name($($arg: $ty),*) -> $ret {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2,fma")]
                unsafe fn fused($($arg: $ty),*) -> $ret {
                    $kernel::<Fused>($($arg),*)
                }
                if has_fma() {
                    // SAFETY: the processor supports AVX2 and FMA (checked just above).
                    return unsafe { fused($($arg),*) };
                }
            }
            $kernel::<Plain>($($arg),*)
        }
    };
}

#[inline(always)]
fn dot_kernel<M: MulAdd>(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; 8];
    let mut ca = a.chunks_exact(8);
    let mut cb = b.chunks_exact(8);
    for (x, y) in (&mut ca).zip(&mut cb) {
        for k in 0..8 {
            acc[k] = M::mul_add(x[k], y[k], acc[k]);
        }
    }
    let mut tail = 0.0;
    for (x, y) in ca.remainder().iter().zip(cb.remainder()) {
        tail = M::mul_add(*x, *y, tail);
    }
    ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7])) + tail
}

dispatch! {
    /// `Σ aᵢ·bᵢ` over the common length, with eight independent accumulators so the reduction
    /// pipelines and vectorises (a plain iterator `sum` is one sequential chain of additions).
    pub fn dot(a: &[f64], b: &[f64]) -> f64 => dot_kernel
}

#[inline(always)]
fn band_pair_kernel<M: MulAdd>(
    n: usize,
    da: &[f64],
    db: &[f64],
    x: &[f64],
    z: &[f64],
    y: &mut [f64],
) {
    // Diagonal storage: diagonal k (offset k − p) is da[k·n .. (k+1)·n]; y_i += d_k[i]·x_{i+k}
    // with x padded by p, so every pass is a unit-stride stream that vectorises.
    let y = &mut y[..n];
    y.iter_mut().for_each(|v| *v = 0.0);
    for (k, (ra, rb)) in da.chunks_exact(n).zip(db.chunks_exact(n)).enumerate() {
        let (xs, zs) = (&x[k..k + n], &z[k..k + n]);
        for ((yi, (a, b)), (xv, zv)) in y.iter_mut().zip(ra.iter().zip(rb)).zip(xs.iter().zip(zs)) {
            *yi = M::mul_add(*a, *xv, M::mul_add(*b, *zv, *yi));
        }
    }
}

dispatch! {
    /// `y = A·x + B·z` for diagonal band storage of order `n` and padded `x`, `z`.
    pub fn band_pair(n: usize, da: &[f64], db: &[f64], x: &[f64], z: &[f64], y: &mut [f64]) -> () => band_pair_kernel
}

#[inline(always)]
fn ldlt_p3_kernel<M: MulAdd>(l: &[f64], lt: &[f64], inv_d: &[f64], b: &mut [f64]) {
    let n = b.len();
    let (l, lt, inv_d) = (&l[..n * 4], &lt[..n * 4], &inv_d[..n]);
    // Forward: L·y = b with l[4i + k] = L[i][i−k]; the last three values stay in registers and
    // the newest term comes last, so the recurrence's critical path is one multiply–add.
    let (mut y3, mut y2, mut y1) = (0.0, 0.0, 0.0);
    for (row, bi) in l.chunks_exact(4).zip(b.iter_mut()) {
        let partial = M::mul_add(-row[3], y3, M::mul_add(-row[2], y2, *bi));
        let yi = M::mul_add(-row[1], y1, partial);
        *bi = yi;
        (y3, y2, y1) = (y2, y1, yi);
    }
    for (v, inv) in b.iter_mut().zip(inv_d) {
        *v *= inv;
    }
    // Backward: Lᵀ·x = y with lt[4i + k] = L[i+k][i] (zero past the end).
    let (mut x3, mut x2, mut x1) = (0.0, 0.0, 0.0);
    for (row, bi) in lt.chunks_exact(4).zip(b.iter_mut()).rev() {
        let partial = M::mul_add(-row[3], x3, M::mul_add(-row[2], x2, *bi));
        let xi = M::mul_add(-row[1], x1, partial);
        *bi = xi;
        (x3, x2, x1) = (x2, x1, xi);
    }
}

dispatch! {
    /// Solves `L·D·Lᵀ·x = b` in place for half-bandwidth 3, given `L` by rows (`l`), by
    /// columns (`lt`) and `D⁻¹`.
    pub fn ldlt_p3(l: &[f64], lt: &[f64], inv_d: &[f64], b: &mut [f64]) -> () => ldlt_p3_kernel
}
