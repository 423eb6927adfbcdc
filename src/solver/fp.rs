//! Floating-point environment of the threads that compute.
//!
//! Away from the loads the beam's deflection (and the entries of `A⁻¹` far from the diagonal)
//! decays exponentially, through the subnormal range (below 2.2e-308) to zero. Arithmetic on
//! subnormal operands or results is handled in microcode on x86, about a hundred times slower
//! than on normal numbers: a 3 km track ran 28× slower than a 1 km one for 3× the DOFs.
//! Flushing subnormal results to zero (FTZ) and treating subnormal inputs as zero (DAZ) removes
//! that cliff. It changes only values below 2.2e-308 directly, but the track's results move by
//! rounding: switching it on moved the golden numbers of `tests/golden.rs` by at most 1.2e-10
//! relative (the peak base acceleration of `paper_b_type2_v60_two_stage`; 3.5e-12 for the
//! default's peak base displacement; the catenary-only case did not move at all), far below the
//! discretisation error of any reported quantity.
//!
//! The mode is per thread (the MXCSR register), so it is set where each computing thread
//! starts: the binary's main thread, the simulation thread, the study workers and the
//! validation runs ([`flush_subnormals`]).

/// MXCSR bit 15: flush-to-zero.
#[cfg(target_arch = "x86_64")]
const FTZ: u32 = 1 << 15;
/// MXCSR bit 6: denormals-are-zero.
#[cfg(target_arch = "x86_64")]
const DAZ: u32 = 1 << 6;

/// Sets flush-to-zero and denormals-are-zero on the calling thread (x86-64; elsewhere it does
/// nothing). Idempotent and cheap.
pub fn flush_subnormals() {
    #[cfg(target_arch = "x86_64")]
    {
        let csr = mxcsr() | FTZ | DAZ;
        // SAFETY: LDMXCSR loads the SSE control register of this thread from a valid u32;
        // only the FTZ and DAZ bits are changed, every exception stays masked as it was.
        unsafe {
            std::arch::asm!("ldmxcsr [{}]", in(reg) &csr, options(nostack, readonly));
        }
    }
}

/// Whether flush-to-zero and denormals-are-zero are set on the calling thread (always false
/// off x86-64).
pub fn subnormals_flushed() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        mxcsr() & (FTZ | DAZ) == FTZ | DAZ
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

#[cfg(target_arch = "x86_64")]
fn mxcsr() -> u32 {
    let mut csr: u32 = 0;
    // SAFETY: STMXCSR stores the SSE control register of this thread into a valid u32.
    unsafe {
        std::arch::asm!("stmxcsr [{}]", in(reg) &mut csr, options(nostack));
    }
    csr
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[cfg(target_arch = "x86_64")]
    fn flushing_makes_subnormal_results_zero_on_this_thread_only() {
        std::thread::spawn(|| {
            use std::hint::black_box;
            // Every operand through black_box, so the products are computed where they stand.
            let quarter = |x: f64| black_box(black_box(x) / 4.0);
            assert!(!subnormals_flushed());
            assert!(
                quarter(f64::MIN_POSITIVE) > 0.0,
                "a subnormal result by default"
            );
            flush_subnormals();
            assert!(subnormals_flushed());
            assert_eq!(quarter(f64::MIN_POSITIVE), 0.0, "flushed to zero");
            let scaled = black_box(black_box(f64::from_bits(1)) * black_box(1e300));
            assert_eq!(scaled, 0.0, "a subnormal input counts as zero");
        })
        .join()
        .unwrap();
        // Another thread keeps the default mode.
        std::thread::spawn(|| assert!(!subnormals_flushed()))
            .join()
            .unwrap();
    }
}
