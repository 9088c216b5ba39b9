//! `L` states side by side, the batched kernels' inputs and outputs (README, "Batched
//! kernels"): structure of arrays, `[Lanes<T, L>; NQ]` in (`q[i].0[l]` is coordinate `i` of
//! state `l`), the same layout out. The kernels compute in `crate::simd::Wide`, the same
//! lanes in vector registers; [`Simd`] says which instruction set they may use.

/// `L` values of `T`, one per state.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(transparent)]
pub struct Lanes<T, const L: usize>(pub [T; L]);

impl<T: Copy, const L: usize> Lanes<T, L> {
    /// `x` in every lane (an input or a buffer to fill).
    #[inline(always)]
    pub const fn splat(x: T) -> Self {
        Lanes([x; L])
    }
}

impl<T: Copy + Default, const L: usize> Default for Lanes<T, L> {
    fn default() -> Self {
        Lanes([T::default(); L])
    }
}

/// The vector instructions a batched kernel is compiled for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Isa {
    /// The target's baseline (SSE2 on x86-64: two f64 lanes per instruction).
    Baseline,
    /// AVX2 and FMA (four f64 lanes; FMA enabled, never used for `a * b + c`).
    Avx2,
    /// AVX-512F with AVX2 and FMA (eight f64 lanes).
    Avx512,
}

impl Isa {
    /// Every level, baseline first.
    pub const ALL: [Isa; 3] = [Isa::Baseline, Isa::Avx2, Isa::Avx512];

    pub const fn name(self) -> &'static str {
        match self {
            Isa::Baseline => "baseline",
            Isa::Avx2 => "avx2",
            Isa::Avx512 => "avx512",
        }
    }
}

/// Proof that this CPU runs [`Isa`]'s instructions: the batched kernels' entry points take
/// it and call the variant compiled for it. [`Simd::baseline`] is always safe;
/// [`Simd::detect`] (feature `std`) asks the CPU once.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Simd(Isa);

impl Simd {
    /// The target's baseline instructions, on any CPU.
    pub const fn baseline() -> Self {
        Simd(Isa::Baseline)
    }

    /// # Safety
    /// The CPU this runs on must have `isa`'s features (`avx2` and `fma`; for AVX-512 also
    /// `avx512f`).
    pub const unsafe fn assume(isa: Isa) -> Self {
        Simd(isa)
    }

    /// The widest level this CPU has, detected on the first call (`is_x86_feature_detected!`).
    #[cfg(feature = "std")]
    pub fn detect() -> Self {
        use core::sync::atomic::{AtomicU8, Ordering};
        static DETECTED: AtomicU8 = AtomicU8::new(u8::MAX);
        let level = match DETECTED.load(Ordering::Relaxed) {
            u8::MAX => {
                let level = detect_isa();
                DETECTED.store(level as u8, Ordering::Relaxed);
                level
            }
            k => Isa::ALL[k as usize],
        };
        Simd(level)
    }

    /// This level or `isa`, whichever is lower (to measure or test a narrower variant).
    pub fn at_most(self, isa: Isa) -> Self {
        Simd(self.0.min(isa))
    }

    pub const fn isa(self) -> Isa {
        self.0
    }
}

#[cfg(feature = "std")]
fn detect_isa() -> Isa {
    #[cfg(target_arch = "x86_64")]
    {
        // Each level includes the one below (an AVX-512 CPU runs the AVX2 variants).
        let avx2 = std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma");
        if avx2 && std::is_x86_feature_detected!("avx512f") {
            return Isa::Avx512;
        }
        if avx2 {
            return Isa::Avx2;
        }
    }
    Isa::Baseline
}
