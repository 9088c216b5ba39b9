//! IMU propagation of the error-state Kalman filter (Sola 2017, Sec. 5.4): the nominal state
//! by strapdown integration of the bias-corrected sample over its period `dt`,
//!
//! `omega = R_BI omega_m - b_g`,  `f = R_BI f_m - b_a`,  `a = R (f + omega dt / 2 x f) + g`,
//! `p <- p + v dt + a dt^2 / 2`,  `v <- v + a dt`,  `q <- q Exp(omega dt)`,
//!
//! and the covariance of the error state `dx = [dp, dv, dtheta, db_g, db_a]` (`dtheta` in
//! base axes, `R_true = R Exp(dtheta)`) by `P <- F P F^T + Q`, with
//!
//! `F = [[I, I dt, 0, 0, 0], [0, I, -R [f]x dt, 0, -R dt], [0, 0, Exp(omega dt)^T, -I dt, 0],
//!       [0, 0, 0, I, 0], [0, 0, 0, 0, I]]`,
//! `Q = diag(0, N_a^2 dt I, N_g^2 dt I, W_g^2 dt I, W_a^2 dt I)`
//!
//! (noise densities `N`, bias random walks `W`). `F P F^T` is formed block by block: `F` has
//! about 50 nonzeros of 225, so the sparse product is a tenth of the dense one.

use skyarm_model::Real;

use super::rotation::{Mat3, Vec3, add, cross, exp, matrix, mul_mat, mul_vec, normalized, product, scale, skew, sub, transpose};
use super::{Coefficients, Covariance, Imu, Nominal, STATES};

/// The `F` blocks that are not identities: `A = -R [f]x dt`, `B = -R dt`, `C = Exp(omega dt)^T`.
struct Transition<T> {
    dt: T,
    a: Mat3<T>,
    b: Mat3<T>,
    c: Mat3<T>,
}

/// The bias-corrected rate and specific force of `sample` in base axes.
fn corrected<T: Real>(x: &Nominal<T>, sample: &Imu<T>, k: &Coefficients<T>) -> (Vec3<T>, Vec3<T>) {
    (sub(mul_vec(&k.imu_rotation, sample.gyro), x.gyro_bias), sub(mul_vec(&k.imu_rotation, sample.accel), x.accel_bias))
}

/// The nominal state `dt` after `x` with `sample`.
pub(super) fn nominal<T: Real>(x: &Nominal<T>, sample: &Imu<T>, dt: T, k: &Coefficients<T>) -> Nominal<T> {
    let (omega, f) = corrected(x, sample, k);
    let half = T::from_f64(0.5);
    // The force turned to the middle of the period, `Exp(omega dt / 2) f` to first order: at
    // the start's attitude alone it would lag by `omega dt / 2`, an error that a constant
    // body rate makes look like a constant accelerometer bias.
    let f = add(f, cross(scale(half * dt, omega), f));
    let a = add(mul_vec(&matrix(x.attitude), f), k.gravity);
    Nominal {
        position: add(x.position, add(scale(dt, x.velocity), scale(half * dt * dt, a))),
        velocity: add(x.velocity, scale(dt, a)),
        attitude: normalized(product(x.attitude, exp(scale(dt, omega)))),
        gyro_bias: x.gyro_bias,
        accel_bias: x.accel_bias,
    }
}

/// The transition from `x` with `sample` over `dt`.
fn transition<T: Real>(x: &Nominal<T>, sample: &Imu<T>, dt: T, k: &Coefficients<T>) -> Transition<T> {
    let (omega, f) = corrected(x, sample, k);
    let minus_r_dt: Mat3<T> = matrix(x.attitude).map(|row| row.map(|v| -v * dt));
    Transition { dt, a: mul_mat(&minus_r_dt, &skew(f)), b: minus_r_dt, c: transpose(&matrix(exp(scale(dt, omega)))) }
}

/// `F P` on the rows `F` changes (`p`, `v`, `theta`; the biases' rows are `P`'s own).
fn rows<T: Real>(f: &Transition<T>, p: &Covariance<T>) -> [[T; STATES]; 9] {
    let mut out = [[T::ZERO; STATES]; 9];
    for j in 0..STATES {
        for i in 0..3 {
            out[i][j] = p[i][j] + f.dt * p[3 + i][j];
            let mut v = p[3 + i][j];
            let mut theta = -f.dt * p[9 + i][j];
            for k in 0..3 {
                v += f.a[i][k] * p[6 + k][j] + f.b[i][k] * p[12 + k][j];
                theta += f.c[i][k] * p[6 + k][j];
            }
            out[3 + i][j] = v;
            out[6 + i][j] = theta;
        }
    }
    out
}

/// The row `x F^T` on the columns `F` changes (the same pattern as [`rows`]).
fn columns<T: Real>(f: &Transition<T>, x: &[T; STATES]) -> [T; 9] {
    let mut out = [T::ZERO; 9];
    for i in 0..3 {
        out[i] = x[i] + f.dt * x[3 + i];
        let mut v = x[3 + i];
        let mut theta = -f.dt * x[9 + i];
        for k in 0..3 {
            v += f.a[i][k] * x[6 + k] + f.b[i][k] * x[12 + k];
            theta += f.c[i][k] * x[6 + k];
        }
        out[3 + i] = v;
        out[6 + i] = theta;
    }
    out
}

/// `out = F P F^T + Q`: the `9 x 9` block of `p`, `v`, `theta` by both products (the rows
/// of `F P` times `F^T`, its lower triangle mirrored: exactly symmetric), their rows
/// against the biases by `F P` alone, the biases' own block unchanged but for `Q`.
fn covariance<T: Real>(f: &Transition<T>, p: &Covariance<T>, q: [T; 4], out: &mut Covariance<T>) {
    let g = rows(f, p);
    for r in 0..9 {
        let full = columns(f, &g[r]);
        for c in 0..=r {
            out[r][c] = full[c];
            out[c][r] = full[c];
        }
        for b in 9..STATES {
            out[r][b] = g[r][b];
            out[b][r] = g[r][b];
        }
    }
    for a in 9..STATES {
        out[a][9..].copy_from_slice(&p[a][9..]);
    }
    for (block, variance) in q.into_iter().enumerate() {
        for i in 0..3 {
            out[3 * (block + 1) + i][3 * (block + 1) + i] += variance * f.dt;
        }
    }
}

/// The covariance `dt` after the state `x` with covariance `p`, with `sample`: `p_out`.
pub(super) fn covariance_after<T: Real>(
    (x, p): (&Nominal<T>, &Covariance<T>),
    sample: &Imu<T>,
    dt: T,
    k: &Coefficients<T>,
    p_out: &mut Covariance<T>,
) {
    let f = transition(x, sample, dt, k);
    covariance(&f, p, [k.accel_noise, k.gyro_noise, k.gyro_walk, k.accel_walk], p_out);
}

/// The gravity vector `g_W = [0, 0, -g]` (world z up, docs/spec.md).
pub(super) fn gravity<T: Real>(g: f64) -> Vec3<T> {
    [T::ZERO, T::ZERO, T::from_f64(-g)]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sparse `F P F^T` equals the dense product of the same `F` (for a symmetric `P`).
    #[test]
    fn sparse_product_is_the_dense_one() {
        let f = Transition {
            dt: 0.001,
            a: [[0.1, -0.2, 0.3], [0.4, 0.5, -0.6], [0.7, -0.8, 0.9]],
            b: [[-0.001, 0.0002, 0.0], [0.0003, -0.001, 0.0001], [0.0, 0.0002, -0.001]],
            c: [[0.99, 0.01, -0.02], [-0.01, 0.98, 0.03], [0.02, -0.03, 0.97]],
        };
        let mut dense = [[0.0; STATES]; STATES];
        for i in 0..STATES {
            dense[i][i] = 1.0;
        }
        for i in 0..3 {
            dense[i][3 + i] = f.dt;
            dense[6 + i][9 + i] = -f.dt;
            for k in 0..3 {
                dense[3 + i][6 + k] = f.a[i][k];
                dense[3 + i][12 + k] = f.b[i][k];
                dense[6 + i][6 + k] = f.c[i][k];
            }
        }
        let p: Covariance<f64> =
            core::array::from_fn(|i| core::array::from_fn(|j| 1.0 / (1.0 + (i + j) as f64) + f64::from(u8::from(i == j))));
        let p: Covariance<f64> = core::array::from_fn(|i| core::array::from_fn(|j| p[i.max(j)][i.min(j)]));
        let mut sparse = [[0.0; STATES]; STATES];
        covariance(&f, &p, [0.0; 4], &mut sparse);
        for i in 0..STATES {
            for j in 0..STATES {
                let mut expected = 0.0;
                for a in 0..STATES {
                    for b in 0..STATES {
                        expected += dense[i][a] * p[a][b] * dense[j][b];
                    }
                }
                // Sums of ~20 terms of size ~1: a few ulps.
                assert!((sparse[i][j] - expected).abs() < 1e-14, "({i}, {j}): {} against {expected}", sparse[i][j]);
            }
        }
    }
}
