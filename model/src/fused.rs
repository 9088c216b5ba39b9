//! Fused multiply-add, `fma(a, b, c) = round(a b + c)`, one rounding instead of two: what the
//! fused kernels (README, "Fused kernels") write where the expression graph has a sum with a
//! product for an operand. Rust never contracts `a * b + c` on its own, and on stable Rust
//! `f64::mul_add` needs std while `libm::fma` is a software routine unless the crate is
//! compiled for FMA, so the fused kernels call these, compiled with the `fma` target feature
//! (x86-64 only: elsewhere there are no fused kernels).
//!
//! [`available`] asks the CPU (CPUID and XGETBV, no std) once; the fused `Model` of every
//! generated module calls its fused kernels when it says yes and the portable ones otherwise.

use core::arch::x86_64::{__cpuid, _xgetbv};
use core::sync::atomic::{AtomicU8, Ordering};

/// Whether this CPU runs FMA instructions (and its OS saves the registers they use).
pub fn available() -> bool {
    static DETECTED: AtomicU8 = AtomicU8::new(u8::MAX);
    match DETECTED.load(Ordering::Relaxed) {
        u8::MAX => {
            let yes = detect();
            DETECTED.store(yes as u8, Ordering::Relaxed);
            yes
        }
        k => k == 1,
    }
}

fn detect() -> bool {
    // CPUID leaf 1, ECX: FMA (bit 12), OSXSAVE (27: XGETBV may be used), AVX (28); XCR0's
    // bits 1 and 2: the OS saves the SSE and AVX state on a context switch.
    let ecx = __cpuid(1).ecx;
    let (fma, osxsave, avx) = (ecx >> 12 & 1 == 1, ecx >> 27 & 1 == 1, ecx >> 28 & 1 == 1);
    // SAFETY: OSXSAVE says the CPU has XGETBV and the OS enabled it.
    fma && osxsave && avx && unsafe { xcr0() } & 0b110 == 0b110
}

/// # Safety
/// The CPU must have XGETBV, enabled by its OS (CPUID's OSXSAVE).
#[target_feature(enable = "xsave")]
unsafe fn xcr0() -> u64 {
    // SAFETY: the caller's contract.
    unsafe { _xgetbv(0) }
}

/// In double precision.
pub mod f64 {
    use core::arch::x86_64::{_mm_cvtsd_f64, _mm_fmadd_sd, _mm_set_sd};

    /// `a b + c`, rounded once.
    ///
    /// # Safety
    /// Called from code not compiled for FMA, the CPU must have it ([`super::available`]).
    #[inline]
    #[target_feature(enable = "fma")]
    pub fn mul_add(a: f64, b: f64, c: f64) -> f64 {
        _mm_cvtsd_f64(_mm_fmadd_sd(_mm_set_sd(a), _mm_set_sd(b), _mm_set_sd(c)))
    }
}

/// In single precision.
pub mod f32 {
    use core::arch::x86_64::{_mm_cvtss_f32, _mm_fmadd_ss, _mm_set_ss};

    /// `a b + c`, rounded once.
    ///
    /// # Safety
    /// As the `f64` one's.
    #[inline]
    #[target_feature(enable = "fma")]
    pub fn mul_add(a: f32, b: f32, c: f32) -> f32 {
        _mm_cvtss_f32(_mm_fmadd_ss(_mm_set_ss(a), _mm_set_ss(b), _mm_set_ss(c)))
    }
}

#[cfg(test)]
mod tests {
    /// One rounding: `(1 + e)(1 - e) - 1 = -e^2` exactly, which the product rounded first
    /// (to 1) loses.
    #[test]
    fn rounds_once() {
        if !super::available() {
            return;
        }
        let e = 2f64.powi(-30);
        // SAFETY: `available` said the CPU has FMA.
        assert_eq!(unsafe { super::f64::mul_add(1.0 + e, 1.0 - e, -1.0) }, -e * e);
        assert_eq!((1.0 + e) * (1.0 - e) - 1.0, 0.0);
        let e = 2f32.powi(-12);
        assert_eq!(unsafe { super::f32::mul_add(1.0 + e, 1.0 - e, -1.0) }, -e * e);
    }

    /// The answer matches std's, where the test has std.
    #[test]
    fn detection_agrees() {
        extern crate std;
        assert_eq!(super::available(), std::is_x86_feature_detected!("fma") && std::is_x86_feature_detected!("avx"));
    }
}
