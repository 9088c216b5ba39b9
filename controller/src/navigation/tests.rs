//! The filter against an exact truth: a base turning at a constant body rate `omega_B` while
//! its origin moves on sinusoids, so that `R(t) = R_0 Exp(omega_B t)`, the gyro reads
//! `R_BI^T omega_B` and the accelerometer `R_BI^T R^T (p_I'' - g)` with
//! `p_I'' = p_O'' + R [omega_B]x^2 r_I`, both with the white noise and biases the filter
//! assumes. No heap here either: the truth, the noise and the filter are fixed-size.

use super::rotation::{add, conjugate, exp, log, matrix, mul_mat, mul_vec, product, scale, skew, sub, tr_mul_vec};
use super::*;

/// splitmix64 and Box-Muller: a reproducible normal generator with no dependency.
struct Normal(u64);

impl Normal {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn sample(&mut self) -> f64 {
        let (u, v) = (self.uniform().max(1e-300), self.uniform());
        libm::sqrt(-2.0 * libm::log(u)) * libm::cos(core::f64::consts::TAU * v)
    }
    fn vector(&mut self, sigma: f64) -> [f64; 3] {
        core::array::from_fn(|_| sigma * self.sample())
    }
}

fn settings() -> NavigationSettings {
    let tilt = exp([0.02, -0.03, 0.5]);
    NavigationSettings { imu_rotation: matrix(tilt), imu_position: [0.03, -0.02, 0.05], ..NavigationSettings::default() }
}

const OMEGA_B: [f64; 3] = [0.2, -0.3, 0.4];
const IMU_PERIOD_US: u64 = 1000;

/// The truth at `t`: the origin's position and acceleration, the attitude.
fn truth(t: f64) -> ([f64; 3], [f64; 3], [f64; 4]) {
    let w = [1.3, 0.9, 1.7];
    let a = [0.3, 0.2, 0.1];
    let p = core::array::from_fn(|k| a[k] * libm::sin(w[k] * t));
    let acc = core::array::from_fn(|k| -a[k] * w[k] * w[k] * libm::sin(w[k] * t));
    let attitude = product(exp([0.05, -0.04, 0.3]), exp(scale(t, OMEGA_B)));
    (p, acc, attitude)
}

/// The base's true state at `t` in the filter's terms (at the IMU), with its biases.
fn true_state(s: &NavigationSettings, t: f64, biases: ([f64; 3], [f64; 3])) -> Nominal<f64> {
    let (p, _, q) = truth(t);
    let r = matrix(q);
    let w = [1.3, 0.9, 1.7];
    let a = [0.3, 0.2, 0.1];
    let v_origin = core::array::from_fn(|k| a[k] * w[k] * libm::cos(w[k] * t));
    let lever = mul_vec(&r, s.imu_position);
    let omega_w = mul_vec(&r, OMEGA_B);
    Nominal {
        position: add(p, lever),
        velocity: add(v_origin, super::rotation::cross(omega_w, lever)),
        attitude: q,
        gyro_bias: biases.0,
        accel_bias: biases.1,
    }
}

/// The IMU's sample stamped `t`: the exact rate and specific force plus biases (base axes) and
/// noise, at the middle of the period it covers (what an IMU's decimation filter reports, to
/// second order; the filter integrates each sample over the period before its stamp).
fn imu(s: &NavigationSettings, t: f64, biases: ([f64; 3], [f64; 3]), noise: &mut Normal) -> Imu<f64> {
    let dt = IMU_PERIOD_US as f64 * 1e-6;
    let (_, acc, q) = truth(t - 0.5 * dt);
    let r = matrix(q);
    let w = skew(OMEGA_B);
    let centripetal = mul_vec(&r, mul_vec(&mul_mat(&w, &w), s.imu_position));
    let specific = tr_mul_vec(&r, sub(add(acc, centripetal), [0.0, 0.0, -s.gravity]));
    let (gyro_sigma, accel_sigma) = (s.gyro_noise_density / libm::sqrt(dt), s.accel_noise_density / libm::sqrt(dt));
    let gyro_b = add(add(OMEGA_B, biases.0), noise.vector(gyro_sigma));
    let accel_b = add(add(specific, biases.1), noise.vector(accel_sigma));
    let stamp_us = libm::round(t * 1e6) as u64;
    Imu { stamp_us, gyro: tr_mul_vec(&s.imu_rotation, gyro_b), accel: tr_mul_vec(&s.imu_rotation, accel_b) }
}

fn fix(s: &NavigationSettings, t: f64, noise: &mut Normal) -> Fix<f64> {
    let (p, _, q) = truth(t);
    Fix {
        stamp_us: libm::round(t * 1e6) as u64,
        position: add(p, noise.vector(s.position_noise)),
        attitude: product(q, exp(noise.vector(s.attitude_noise))),
    }
}

/// `dx` of the estimate against the truth, in the error state's coordinates.
fn error(estimate: &Nominal<f64>, truth: &Nominal<f64>) -> [f64; STATES] {
    let parts = [
        sub(truth.position, estimate.position),
        sub(truth.velocity, estimate.velocity),
        log(product(conjugate(estimate.attitude), truth.attitude)),
        sub(truth.gyro_bias, estimate.gyro_bias),
        sub(truth.accel_bias, estimate.accel_bias),
    ];
    core::array::from_fn(|k| parts[k / 3][k % 3])
}

/// `dx^T P^-1 dx` by a Cholesky factor of `P`.
fn nees(dx: &[f64; STATES], p: &Covariance<f64>) -> f64 {
    let l = skyarm_model::cholesky::factor(p).expect("P stays positive definite");
    skyarm_model::cholesky::forward(&l, *dx).iter().map(|w| w * w).sum()
}

/// Flies `seconds` with fixes every 10 ms (100 Hz) arriving `late` IMU samples after their
/// stamp; calls `check(t, filter, truth)` after every fix.
fn fly(seed: u64, seconds: f64, late: usize, mut check: impl FnMut(f64, &mut Navigation<f64, 16>, &Nominal<f64>)) -> Navigation<f64, 16> {
    let s = settings();
    let mut noise = Normal(seed);
    let biases = (noise.vector(s.gyro_bias_sigma), noise.vector(s.accel_bias_sigma));
    let mut filter = Navigation::<f64, 16>::new(s);
    filter.start(&fix(&s, 0.0, &mut noise));
    // The start has no velocity: the truth's is put in so that the test starts consistent.
    filter.ring[0].state.velocity = true_state(&s, 0.0, biases).velocity;
    let steps = libm::round(seconds * 1e6 / IMU_PERIOD_US as f64) as usize;
    let mut pending: Option<(usize, Fix<f64>)> = None;
    for step in 1..=steps {
        let t = (step as u64 * IMU_PERIOD_US) as f64 * 1e-6;
        filter.propagate(&imu(&s, t, biases, &mut noise));
        if step.is_multiple_of(10) {
            pending = Some((step + late, fix(&s, t, &mut noise)));
        }
        if let Some((due, f)) = pending
            && due == step
        {
            // About one fix in a thousand is gated (the gate is the 0.999 quantile).
            let accepted = matches!(filter.fix(&f), FixOutcome::Accepted(_));
            pending = None;
            if accepted {
                check(t, &mut filter, &true_state(&s, t, biases));
            }
        }
    }
    filter
}

/// Consistency: over 20 flights of 4 s, at 20 instants, the mean NEES over the flights lies
/// within the two-sided 99 % interval of chi-square(20 x 15) / 20, [12.0, 18.3] (Wilson and
/// Hilferty's approximation of its quantiles), at no fewer than 18 of the 20 instants (each
/// misses with probability 1 % for a consistent filter; the instants are correlated). The
/// biases are drawn from the filter's priors and held constant: the truth the filter models
/// but for its random walk, which over 4 s moves less than the prior's sigma.
#[test]
fn estimation_error_is_consistent_with_its_covariance() {
    const FLIGHTS: usize = 20;
    const INSTANTS: usize = 20;
    let mut sums = [0.0; INSTANTS];
    for flight in 0..FLIGHTS {
        let mut instant = 0;
        fly(100 + flight as u64, 4.0, 0, |t, filter, truth| {
            // From 2 s on, every 100 ms: after the biases' transient.
            let tick = libm::round(t * 1000.0) as usize;
            if tick >= 2000 && tick.is_multiple_of(100) && instant < INSTANTS {
                let (state, p) = filter.state();
                sums[instant] += nees(&error(state, truth), p);
                instant += 1;
            }
        });
        assert_eq!(instant, INSTANTS);
    }
    let inside = sums.iter().filter(|&&s| (12.0..=18.3).contains(&(s / FLIGHTS as f64))).count();
    assert!(inside >= INSTANTS - 2, "mean NEES at each instant: {:?}", sums.map(|s| s / FLIGHTS as f64));
}

/// The estimate converges: after 4 s the origin is known to about the fix's noise and the
/// attitude to a fraction of it, the biases to a fraction of their priors.
#[test]
fn estimate_tracks_the_truth() {
    let s = settings();
    let mut last = [0.0; STATES];
    fly(7, 4.0, 0, |_, filter, truth| last = error(filter.state().0, truth));
    let norm = |k: usize| libm::sqrt((0..3).map(|i| last[3 * k + i] * last[3 * k + i]).sum());
    assert!(norm(0) < 5.0 * s.position_noise, "position error {}", norm(0));
    assert!(norm(1) < 0.02, "velocity error {}", norm(1));
    assert!(norm(2) < 5.0 * s.attitude_noise, "attitude error {}", norm(2));
    assert!(norm(3) < 0.3 * s.gyro_bias_sigma, "gyro bias error {}", norm(3));
}

/// A fix 5 samples late, applied at its stamp with the samples since propagated again, ends
/// in the very state of the same fix on time followed by the same samples: the same
/// operations in the same order, so bit for bit.
#[test]
fn a_late_fix_equals_the_same_fix_on_time() {
    let on_time = fly(3, 1.0, 0, |_, _, _| {});
    let late = fly(3, 1.0, 5, |_, _, _| {});
    // The last fix of the late flight arrives 5 samples after the end: compare at the last
    // fix both applied, 0.99 s, by flying the on-time one to the same samples.
    let mut on_time_short = fly(3, 0.995, 0, |_, _, _| {});
    let mut late_short = fly(3, 0.995, 5, |_, _, _| {});
    // Before the covariances catch up, the states are already the same.
    assert_eq!(on_time_short.nominal(), late_short.nominal(), "the state at once");
    assert_eq!(on_time_short.state(), late_short.state(), "the state and the covariance caught up");
    assert_eq!(on_time.health().accepted, 100);
    assert_eq!(late.health().accepted, 99, "the last fix of the late flight is still on its way");
}

/// A fix far from the estimate is refused by the gate and changes nothing; the next good fix
/// is taken; a fix older than every kept state is refused as too old; NaN is refused.
#[test]
fn outliers_are_refused() {
    let s = settings();
    let mut filter = fly(11, 1.0, 0, |_, _, _| {});
    let before = *filter.nominal();
    let mut noise = Normal(99);
    let mut bad = fix(&s, 1.0, &mut noise);
    bad.position[0] += 0.05;
    assert!(matches!(filter.fix(&bad), FixOutcome::Gated(nis) if nis > 1e3));
    assert_eq!(*filter.nominal(), before, "a refused fix changes nothing");
    assert!(matches!(filter.fix(&fix(&s, 1.0, &mut noise)), FixOutcome::Accepted(nis) if nis < s.gate));
    let old = fix(&s, 0.5, &mut noise);
    assert_eq!(filter.fix(&old), FixOutcome::TooOld);
    let mut nan = fix(&s, 1.0, &mut noise);
    nan.position[2] = f64::NAN;
    assert_eq!(filter.fix(&nan), FixOutcome::NotFinite);
    let h = filter.health();
    assert_eq!((h.gated, h.too_old, h.not_finite), (1, 1, 1));
}

/// The law's view: the base frame's origin, roll-pitch-yaw and their rates from the filter
/// equal the truth's to the filter's accuracy, and the lever arm is taken out (the IMU sits
/// 6 cm from the origin: its velocity differs from the origin's by `omega x R r`, ~3 cm/s).
#[test]
fn the_law_reads_the_base_frame() {
    let s = settings();
    let t = 3.0;
    let filter = fly(5, t, 0, |_, _, _| {});
    let (q, qd) = filter.base_state();
    let (p, _, attitude) = truth(t);
    let eta = super::rotation::rpy(&matrix(attitude));
    let w = [1.3, 0.9, 1.7];
    let a = [0.3, 0.2, 0.1];
    let v: [f64; 3] = core::array::from_fn(|k| a[k] * w[k] * libm::cos(w[k] * t));
    let rate = super::rotation::rpy_rate(eta, mul_vec(&matrix(attitude), OMEGA_B));
    for k in 0..3 {
        assert!((q[k] - p[k]).abs() < 5.0 * s.position_noise, "position {k}");
        assert!((q[3 + k] - eta[k]).abs() < 5.0 * s.attitude_noise, "angle {k}");
        assert!((qd[k] - v[k]).abs() < 0.02, "velocity {k}: {} against {}", qd[k], v[k]);
        // The per-sample gyro noise (0.005 deg/s/sqrt(Hz) at 1 kHz: 2.8 mrad/s) dominates.
        assert!((qd[3 + k] - rate[k]).abs() < 0.015, "rate {k}: {} against {}", qd[3 + k], rate[k]);
    }
}

/// The f32 filter follows the f64 one on the same samples: within one f32 ulp of a unit value
/// per step over the 1,000 steps, 1,000 x 6e-8 = 6e-5 (1.6e-5 measured; the fixes pull the
/// two together, a gain below one per fix, so round-off does not compound).
#[test]
fn single_precision_follows_double() {
    let s = settings();
    let mut noise = Normal(21);
    let biases = (noise.vector(s.gyro_bias_sigma), noise.vector(s.accel_bias_sigma));
    let mut double = Navigation::<f64, 16>::new(s);
    let mut single = Navigation::<f32, 16>::new(s);
    let first = fix(&s, 0.0, &mut noise);
    double.start(&first);
    single.start(&narrow_fix(&first));
    for step in 1..=1000u64 {
        let t = (step * IMU_PERIOD_US) as f64 * 1e-6;
        let sample = imu(&s, t, biases, &mut noise);
        double.propagate(&sample);
        single.propagate(&Imu { stamp_us: sample.stamp_us, gyro: sample.gyro.map(|x| x as f32), accel: sample.accel.map(|x| x as f32) });
        if step.is_multiple_of(10) {
            let f = fix(&s, t, &mut noise);
            double.fix(&f);
            single.fix(&narrow_fix(&f));
        }
    }
    let (d, s32) = (double.base_state(), single.base_state());
    for k in 0..6 {
        assert!((d.0[k] - f64::from(s32.0[k])).abs() < 6e-5, "q {k}: {} against {}", d.0[k], s32.0[k]);
        assert!((d.1[k] - f64::from(s32.1[k])).abs() < 6e-5, "qd {k}: {} against {}", d.1[k], s32.1[k]);
    }
}

fn narrow_fix(f: &Fix<f64>) -> Fix<f32> {
    Fix { stamp_us: f.stamp_us, position: f.position.map(|x| x as f32), attitude: f.attitude.map(|x| x as f32) }
}
