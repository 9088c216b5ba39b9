//! `(sin x, cos x)` for each of N angles, as the generated kernels compute them: one call per
//! kernel for all its angles, so that the lanes run side by side in vector registers.
//!
//! f64: within an ulp or so, without branches when every `|x| < 1e6` (`libm` otherwise, and
//! for NaN). Cody-Waite reduction by `pi/2` in three parts of 33 bits (fdlibm's pio2_1,
//! pio2_2, pio2_2t; exact products for `|k| < 2^20`), then fdlibm's minimax polynomials on
//! `[-pi/4, pi/4]` (k_sin.c, k_cos.c) and the quadrant in floating point alone, so that the
//! lanes vectorise: adding `1.5 * 2^52` rounds `x 2/pi` to the integer `k`, the same trick on
//! `k / 4` gives `q = k - 4 round(k / 4)` in {-2, ..., 2}, and with `a = cos(q pi/2) = 1 - |q|`,
//! `b = sin(q pi/2) = q (2 - |q|)` (exact: small integers)
//! `sin x = a sin r + b cos r`, `cos x = a cos r - b sin r`, one of `a`, `b` zero and the
//! other +-1, so the selection is exact (up to the sign of a zero). The earlier selection by
//! bit masks moved every lane between float and integer registers and did not vectorise. `libm`'s branch on the quadrant mispredicts on joint angles.
//! f32: the same scheme in single precision (Cephes' reduction and polynomials), within
//! 2 ulp of the true values for `|x| < 8192` (`libm::sincosf` beyond).
//!
//! One copy for every model (generic over N, so each kernel's call is monomorphised and
//! inlined where it is used).

/// Sines and cosines of N angles.
pub trait Trig: Sized {
    fn sin_cos_all<const N: usize>(x: [Self; N]) -> ([Self; N], [Self; N]);
}

impl Trig for f64 {
    #[inline]
    fn sin_cos_all<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
        sin_cos_all(x)
    }
}

impl Trig for f32 {
    #[inline]
    fn sin_cos_all<const N: usize>(x: [f32; N]) -> ([f32; N], [f32; N]) {
        sin_cos_all_f32(x)
    }
}

/// The f32 sines and cosines of the module comment.
pub fn sin_cos_all_f32<const N: usize>(x: [f32; N]) -> ([f32; N], [f32; N]) {
    let (mut sines, mut cosines) = ([0.0; N], [0.0; N]);
    if x.iter().any(|&a| needs_libm_f32(a)) {
        for i in 0..N {
            (sines[i], cosines[i]) = libm::sincosf(x[i]);
        }
        return (sines, cosines);
    }
    for i in 0..N {
        (sines[i], cosines[i]) = reduced_f32(x[i]);
    }
    (sines, cosines)
}

/// Outside the f32 branch-free range (`|x| >= 8192`, where `k P1` stops being exact).
#[inline(always)]
pub(crate) fn needs_libm_f32(x: f32) -> bool {
    x.is_nan() || x.abs() >= 8192.0
}

/// The branch-free f32 `(sin x, cos x)` for `|x| < 8192`: the f64 scheme in single
/// precision, with Cephes' `sinf`/`cosf` reduction constants (`pi/2` in three parts of 8,
/// 11 and 24 bits, so `k P1` and `k P2` are exact for `|k| < 2^13`) and minimax polynomials
/// on `[-pi/4, pi/4]`. No double precision anywhere (a Cortex-M4F emulates it).
#[inline(always)]
#[allow(clippy::excessive_precision)] // Cephes' constants as published
pub(crate) fn reduced_f32(x: f32) -> (f32, f32) {
    const P1: f32 = 1.5703125;
    const P2: f32 = 4.837512969970703125e-4;
    const P3: f32 = 7.549789954891882e-8;
    const ROUND: f32 = 12582912.0;
    let k = (x * core::f32::consts::FRAC_2_PI + ROUND) - ROUND;
    let r = ((x - k * P1) - k * P2) - k * P3;
    let z = r * r;
    let sin = ((-1.9515295891e-4 * z + 8.3321608736e-3) * z - 1.6666654611e-1) * z * r + r;
    let cos = ((2.443315711809948e-5 * z - 1.388731625493765e-3) * z + 4.166664568298827e-2) * z * z - 0.5 * z + 1.0;
    let q = k - 4.0 * ((0.25 * k + ROUND) - ROUND);
    let (a, b) = (1.0 - q.abs(), q * (2.0 - q.abs()));
    (a * sin + b * cos, a * cos - b * sin)
}

/// The f64 sines and cosines of the module comment.
pub fn sin_cos_all<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
    let (mut sines, mut cosines) = ([0.0; N], [0.0; N]);
    if x.iter().any(|&a| needs_libm(a)) {
        for i in 0..N {
            (sines[i], cosines[i]) = libm::sincos(x[i]);
        }
        return (sines, cosines);
    }
    for i in 0..N {
        (sines[i], cosines[i]) = reduced(x[i]);
    }
    (sines, cosines)
}

/// The sines and cosines of the batched kernels: `x` holds `x.len() / lanes` angles of
/// `lanes` states each (angle-major, `x[i * lanes + l]`); each state's angles take the path
/// that state's own [`Trig::sin_cos_all`] call takes, so every lane equals it bit for bit.
pub trait LaneTrig: Sized + Copy {
    fn sin_cos_lanes(x: &[Self], lanes: usize, sines: &mut [Self], cosines: &mut [Self]);
}

impl LaneTrig for f64 {
    #[inline(always)]
    fn sin_cos_lanes(x: &[f64], lanes: usize, sines: &mut [f64], cosines: &mut [f64]) {
        for i in 0..x.len() {
            (sines[i], cosines[i]) = reduced(x[i]);
        }
        // A state with an angle outside the range: all its angles by `libm`, as its call.
        for l in 0..lanes {
            if (l..x.len()).step_by(lanes).any(|j| needs_libm(x[j])) {
                for j in (l..x.len()).step_by(lanes) {
                    (sines[j], cosines[j]) = libm::sincos(x[j]);
                }
            }
        }
    }
}

impl LaneTrig for f32 {
    #[inline(always)]
    fn sin_cos_lanes(x: &[f32], lanes: usize, sines: &mut [f32], cosines: &mut [f32]) {
        for i in 0..x.len() {
            (sines[i], cosines[i]) = reduced_f32(x[i]);
        }
        for l in 0..lanes {
            if (l..x.len()).step_by(lanes).any(|j| needs_libm_f32(x[j])) {
                for j in (l..x.len()).step_by(lanes) {
                    (sines[j], cosines[j]) = libm::sincosf(x[j]);
                }
            }
        }
    }
}

/// Outside the branch-free range: one such angle sends a call's every angle to `libm`.
#[inline(always)]
pub(crate) fn needs_libm(x: f64) -> bool {
    x.is_nan() || x.abs() >= 1.0e6
}

/// The branch-free `(sin x, cos x)` for `|x| < 1e6`.
#[inline(always)]
pub(crate) fn reduced(x: f64) -> (f64, f64) {
    const P1: f64 = 1.5707963267341256;
    const P2: f64 = 6.077100506303966e-11;
    const P3: f64 = 2.0222662487959506e-21;
    const ROUND: f64 = 6755399441055744.0;
    const S: [f64; 6] = [
        -0.16666666666666632,
        0.00833333333332249,
        -0.0001984126982985795,
        2.7557313707070068e-06,
        -2.5050760253406863e-08,
        1.58969099521155e-10,
    ];
    const C: [f64; 6] = [
        0.0416666666666666,
        -0.001388888888887411,
        2.480158728947673e-05,
        -2.7557314351390663e-07,
        2.087572321298175e-09,
        -1.1359647557788195e-11,
    ];
    let k = (x * core::f64::consts::FRAC_2_PI + ROUND) - ROUND;
    let r = ((x - k * P1) - k * P2) - k * P3;
    let z = r * r;
    let w = z * z;
    let sin_tail = S[1] + z * (S[2] + z * S[3]) + z * w * (S[4] + z * S[5]);
    let sin = r + z * r * (S[0] + z * sin_tail);
    let cos_tail = z * (C[0] + z * (C[1] + z * C[2])) + w * w * (C[3] + z * (C[4] + z * C[5]));
    let (half_z, one_minus) = (0.5 * z, 1.0 - 0.5 * z);
    let cos = one_minus + (((1.0 - one_minus) - half_z) + z * cos_tail);
    let q = k - 4.0 * ((0.25 * k + ROUND) - ROUND);
    let (a, b) = (1.0 - q.abs(), q * (2.0 - q.abs()));
    (a * sin + b * cos, a * cos - b * sin)
}

/// `(sin x, cos x)` as the kernels compute it.
pub fn sin_cos(x: f64) -> (f64, f64) {
    let ([s], [c]) = sin_cos_all([x]);
    (s, c)
}

/// `(sin x, cos x)` as the f32 kernels compute it.
pub fn sin_cos_f32(x: f32) -> (f32, f32) {
    let ([s], [c]) = sin_cos_all_f32([x]);
    (s, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every lane's sine and cosine are its state's own call's, bits included, also where a
    /// state leaves the branch-free range and its neighbours do not.
    #[test]
    fn lanes_match_single_calls() {
        // Two angles of four states, angle-major.
        let x = [0.3, -2.0, 1.0e7, f64::NAN, 7.5, -1.0e6, 1e-300, 3.0];
        let (mut s, mut c) = ([0.0; 8], [0.0; 8]);
        f64::sin_cos_lanes(&x, 4, &mut s, &mut c);
        for l in 0..4 {
            let (s1, c1) = sin_cos_all([x[l], x[4 + l]]);
            for i in 0..2 {
                assert_eq!(s[4 * i + l].to_bits(), s1[i].to_bits(), "sin, angle {i} state {l}");
                assert_eq!(c[4 * i + l].to_bits(), c1[i].to_bits(), "cos, angle {i} state {l}");
            }
        }
        let x = [0.3f32, -2.0, 1.0e4, f32::NAN, 7.5, -8192.0, 1e-30, 3.0];
        let (mut s, mut c) = ([0.0f32; 8], [0.0f32; 8]);
        f32::sin_cos_lanes(&x, 4, &mut s, &mut c);
        for l in 0..4 {
            let (s1, c1) = sin_cos_all_f32([x[l], x[4 + l]]);
            for i in 0..2 {
                let same = |a: f32, b: f32| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
                assert!(same(s[4 * i + l], s1[i]) && same(c[4 * i + l], c1[i]), "f32, angle {i} state {l}");
            }
        }
    }
}
