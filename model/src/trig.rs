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
//! f32: `libm::sincosf`.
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
        let (mut sines, mut cosines) = ([0.0; N], [0.0; N]);
        for i in 0..N {
            (sines[i], cosines[i]) = libm::sincosf(x[i]);
        }
        (sines, cosines)
    }
}

/// The f64 sines and cosines of the module comment.
pub fn sin_cos_all<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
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
    let (mut sines, mut cosines) = ([0.0; N], [0.0; N]);
    if x.iter().any(|a| a.is_nan() || a.abs() >= 1.0e6) {
        for i in 0..N {
            (sines[i], cosines[i]) = libm::sincos(x[i]);
        }
        return (sines, cosines);
    }
    for i in 0..N {
        let k = (x[i] * core::f64::consts::FRAC_2_PI + ROUND) - ROUND;
        let r = ((x[i] - k * P1) - k * P2) - k * P3;
        let z = r * r;
        let w = z * z;
        let sin_tail = S[1] + z * (S[2] + z * S[3]) + z * w * (S[4] + z * S[5]);
        let sin = r + z * r * (S[0] + z * sin_tail);
        let cos_tail = z * (C[0] + z * (C[1] + z * C[2])) + w * w * (C[3] + z * (C[4] + z * C[5]));
        let (half_z, one_minus) = (0.5 * z, 1.0 - 0.5 * z);
        let cos = one_minus + (((1.0 - one_minus) - half_z) + z * cos_tail);
        let q = k - 4.0 * ((0.25 * k + ROUND) - ROUND);
        let (a, b) = (1.0 - q.abs(), q * (2.0 - q.abs()));
        sines[i] = a * sin + b * cos;
        cosines[i] = a * cos - b * sin;
    }
    (sines, cosines)
}

/// `(sin x, cos x)` as the kernels compute it.
pub fn sin_cos(x: f64) -> (f64, f64) {
    let ([s], [c]) = sin_cos_all([x]);
    (s, c)
}
