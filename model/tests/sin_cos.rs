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

/// The f32 version against the f64 `libm` of the same f32 angle, rounded: within 2 ulp of the
/// rounded value's magnitude or 2 eps absolute, whichever is larger (kernels sum sines and
/// cosines into terms, where the absolute error is what propagates; measured: see the test's
/// message on failure).
fn check_f32(x: f32) {
    let (s, c) = skyarm_model::trig::sin_cos_f32(x);
    let (s0, c0) = libm::sincos(x as f64);
    let tolerance = |v: f64| 2.0 * f32::EPSILON as f64 * v.abs().max(1.0);
    assert!((s as f64 - s0).abs() <= tolerance(s0) && (c as f64 - c0).abs() <= tolerance(c0), "x = {x:e}: ({s}, {c}) vs ({s0}, {c0})");
}

#[test]
fn f32_agrees_with_libm_on_random_angles_and_quadrant_boundaries() {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut uniform = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for scale in [1e-6, 1.0, 4.0, 100.0, 8191.0, 1e6] {
        for _ in 0..100_000 {
            check_f32((scale * uniform()) as f32);
        }
    }
    for k in (-5000..=5000).filter(|&k| k != 0) {
        let x = (k as f64 * std::f64::consts::FRAC_PI_4) as f32;
        for ulps in -3i32..=3 {
            check_f32(f32::from_bits((x.to_bits() as i32 + ulps) as u32));
        }
    }
    for x in [f32::NAN, f32::INFINITY] {
        let (s, c) = skyarm_model::trig::sin_cos_f32(x);
        assert!(s.is_nan() && c.is_nan());
    }
}
