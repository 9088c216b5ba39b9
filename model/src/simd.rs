//! The vector registers the batched kernels compute in (README, "Batched kernels"): a
//! width's `L` lanes as `K` registers of `W` lanes (`L = K W`): `__m128d` pairs on the
//! x86-64 baseline (SSE2), one `__m256d` with AVX2, one `__m512d` with AVX-512F, the scalar
//! itself on other targets. The kernels' straight-line body is written once over
//! [`Wide`]; each operator is one instruction per register, so the compiler has nothing to
//! vectorise (lane-by-lane loops left that to LLVM's SLP vectoriser, which took 30 s per
//! width and instruction set on tilthex_arm4's `evaluate`).
//!
//! Bit for bit the scalar code: `add`, `sub`, `mul` are IEEE operations per lane, `neg`
//! flips the sign bit as scalar negation does, and nothing fuses a multiply and an add.
//!
//! Safety: an instruction the CPU lacks is undefined behaviour, so a `Wide` exists only
//! where its instruction set runs: its constructors ([`Wide::splat`], [`load`]) are
//! `unsafe` with that contract, and generated kernels call them only in functions compiled
//! for the instruction set and reached through a `Simd` that proves it.

use core::ops::{Add, Mul, Neg, Sub};

/// One vector register of `WIDTH` lanes of `Scalar`.
pub trait Register: Copy {
    type Scalar: Copy + crate::trig::LaneTrig;
    const WIDTH: usize;
    /// # Safety
    /// The CPU must run the register's instructions (as for every `unsafe fn` here).
    unsafe fn splat(x: Self::Scalar) -> Self;
    /// # Safety
    /// As for [`Register::splat`].
    unsafe fn add(a: Self, b: Self) -> Self;
    /// # Safety
    /// As for [`Register::splat`].
    unsafe fn sub(a: Self, b: Self) -> Self;
    /// # Safety
    /// As for [`Register::splat`].
    unsafe fn mul(a: Self, b: Self) -> Self;
    /// # Safety
    /// As for [`Register::splat`].
    unsafe fn neg(a: Self) -> Self;
}

macro_rules! scalar_register {
    ($t:ty) => {
        impl Register for $t {
            type Scalar = $t;
            const WIDTH: usize = 1;
            #[inline(always)]
            unsafe fn splat(x: $t) -> $t {
                x
            }
            #[inline(always)]
            unsafe fn add(a: $t, b: $t) -> $t {
                a + b
            }
            #[inline(always)]
            unsafe fn sub(a: $t, b: $t) -> $t {
                a - b
            }
            #[inline(always)]
            unsafe fn mul(a: $t, b: $t) -> $t {
                a * b
            }
            #[inline(always)]
            unsafe fn neg(a: $t) -> $t {
                -a
            }
        }
    };
}

scalar_register!(f64);
scalar_register!(f32);

#[cfg(target_arch = "x86_64")]
mod x86 {
    use core::arch::x86_64::*;

    use super::Register;

    macro_rules! register {
        ($r:ty, $s:ty, $w:expr, $set1:ident, $add:ident, $sub:ident, $mul:ident, |$a:ident| $neg:expr) => {
            impl Register for $r {
                type Scalar = $s;
                const WIDTH: usize = $w;
                #[inline(always)]
                unsafe fn splat(x: $s) -> Self {
                    unsafe { $set1(x) }
                }
                #[inline(always)]
                unsafe fn add(a: Self, b: Self) -> Self {
                    unsafe { $add(a, b) }
                }
                #[inline(always)]
                unsafe fn sub(a: Self, b: Self) -> Self {
                    unsafe { $sub(a, b) }
                }
                #[inline(always)]
                unsafe fn mul(a: Self, b: Self) -> Self {
                    unsafe { $mul(a, b) }
                }
                #[inline(always)]
                unsafe fn neg($a: Self) -> Self {
                    unsafe { $neg }
                }
            }
        };
    }

    // Negation flips the sign bit (`0 - x` would turn -0 into +0). AVX-512F has no float
    // xor (that is AVX-512DQ): the integer one on the same bits.
    register!(__m128d, f64, 2, _mm_set1_pd, _mm_add_pd, _mm_sub_pd, _mm_mul_pd, |a| _mm_xor_pd(a, _mm_set1_pd(-0.0)));
    register!(__m128, f32, 4, _mm_set1_ps, _mm_add_ps, _mm_sub_ps, _mm_mul_ps, |a| _mm_xor_ps(a, _mm_set1_ps(-0.0)));
    register!(__m256d, f64, 4, _mm256_set1_pd, _mm256_add_pd, _mm256_sub_pd, _mm256_mul_pd, |a| _mm256_xor_pd(a, _mm256_set1_pd(-0.0)));
    register!(__m256, f32, 8, _mm256_set1_ps, _mm256_add_ps, _mm256_sub_ps, _mm256_mul_ps, |a| _mm256_xor_ps(a, _mm256_set1_ps(-0.0)));
    register!(__m512d, f64, 8, _mm512_set1_pd, _mm512_add_pd, _mm512_sub_pd, _mm512_mul_pd, |a| _mm512_castsi512_pd(_mm512_xor_si512(
        _mm512_castpd_si512(a),
        _mm512_set1_epi64(i64::MIN)
    )));
    register!(__m512, f32, 16, _mm512_set1_ps, _mm512_add_ps, _mm512_sub_ps, _mm512_mul_ps, |a| _mm512_castsi512_ps(_mm512_xor_si512(
        _mm512_castps_si512(a),
        _mm512_set1_epi32(i32::MIN)
    )));
}

/// `K` registers: one value of a batched kernel, `K * R::WIDTH` lanes.
#[derive(Clone, Copy)]
#[repr(transparent)]
pub struct Wide<R, const K: usize>([R; K]);

impl<R: Register, const K: usize> Wide<R, K> {
    /// `x` in every lane.
    ///
    /// # Safety
    /// The CPU must run `R`'s instructions.
    #[inline(always)]
    pub unsafe fn splat(x: R::Scalar) -> Self {
        Wide([unsafe { R::splat(x) }; K])
    }
}

macro_rules! operator {
    ($trait:ident, $method:ident) => {
        impl<R: Register, const K: usize> $trait for Wide<R, K> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, other: Self) -> Self {
                // SAFETY: `self` exists, so the CPU runs `R`'s instructions (module comment).
                Wide(core::array::from_fn(|k| unsafe { R::$method(self.0[k], other.0[k]) }))
            }
        }
    };
}

operator!(Add, add);
operator!(Sub, sub);
operator!(Mul, mul);

impl<R: Register, const K: usize> Neg for Wide<R, K> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        // SAFETY: as for the operators.
        Wide(self.0.map(|r| unsafe { R::neg(r) }))
    }
}

impl<R: Register, const K: usize> crate::trig::Trig for Wide<R, K> {
    /// Through memory, lane by lane: each state's angles take the path its own call would
    /// (`LaneTrig`).
    #[inline(always)]
    fn sin_cos_all<const N: usize>(x: [Self; N]) -> ([Self; N], [Self; N]) {
        let (mut sines, mut cosines) = (x, x);
        let lanes = K * R::WIDTH;
        // SAFETY: `Wide<R, K>` is `K` registers of `WIDTH` scalars each (repr(transparent)
        // over an array of registers, which are arrays of their lanes): `N * lanes` scalars.
        let (x, s, c) = unsafe {
            (
                core::slice::from_raw_parts(x.as_ptr() as *const R::Scalar, N * lanes),
                core::slice::from_raw_parts_mut(sines.as_mut_ptr() as *mut R::Scalar, N * lanes),
                core::slice::from_raw_parts_mut(cosines.as_mut_ptr() as *mut R::Scalar, N * lanes),
            )
        };
        <R::Scalar as crate::trig::LaneTrig>::sin_cos_lanes(x, lanes, s, c);
        (sines, cosines)
    }
}

/// `a` as a `B` of the same size, whatever their alignments (the kernels' inputs, arrays of
/// [`crate::Lanes`], as arrays of `Wide`).
///
/// # Safety
/// `B` must be `A`'s scalars in the same order (arrays and `repr(C)` structs of `Wide` for
/// arrays and structs of `Lanes` of as many lanes), and the CPU must run `B`'s instructions.
#[inline(always)]
pub unsafe fn load<A, B>(a: &A) -> B {
    const { assert!(core::mem::size_of::<A>() == core::mem::size_of::<B>()) };
    unsafe { core::mem::transmute_copy(a) }
}

/// `b` written into `out` (the inverse of [`load`]).
///
/// # Safety
/// As for [`load`].
#[inline(always)]
pub unsafe fn store<A, B>(out: &mut A, b: B) {
    const { assert!(core::mem::size_of::<A>() == core::mem::size_of::<B>()) };
    unsafe { core::ptr::write_unaligned(out as *mut A as *mut B, b) }
}
