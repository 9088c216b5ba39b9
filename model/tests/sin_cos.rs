//! The kernels' branch-free `sin_cos` (skyarm_model::trig) against `libm`. Tolerance: 2 eps absolute. Both are
//! within an ulp of the true values (fdlibm's polynomials, a reduction exact to ~100 bits of
//! pi/2), and sines and cosines enter the kernels as terms of sums, where an absolute error is
//! what propagates.

use skyarm_model::trig::sin_cos;

fn check(x: f64) {
    let (s, c) = sin_cos(x);
    let (s0, c0) = libm::sincos(x);
    assert!((s - s0).abs() <= 2.0 * f64::EPSILON && (c - c0).abs() <= 2.0 * f64::EPSILON, "x = {x:e}: ({s}, {c}) vs ({s0}, {c0})");
}

#[test]
fn agrees_with_libm_on_random_angles_of_every_scale() {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut uniform = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for scale in [1e-8, 1.0, 4.0, 100.0, 1e4, 9.9e5, 1e9] {
        for _ in 0..100_000 {
            check(scale * uniform());
        }
    }
}

#[test]
fn agrees_with_libm_at_quadrant_boundaries_and_special_values() {
    for k in (-2000..=2000).filter(|&k| k != 0) {
        let x = k as f64 * std::f64::consts::FRAC_PI_4;
        for ulps in -3i64..=3 {
            check(f64::from_bits((x.to_bits() as i64 + ulps) as u64));
        }
    }
    for x in [0.0, -0.0, f64::MIN_POSITIVE, 1e6, -1e6, 1e300] {
        check(x);
    }
    for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let (s, c) = sin_cos(x);
        assert!(s.is_nan() && c.is_nan());
    }
}
