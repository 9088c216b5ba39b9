//! The motion-capture update of the error-state Kalman filter (Sola 2017, Sec. 6): a fix is
//! the base frame's position `z_p` and attitude `z_q`, with the filter's state at the IMU,
//! `r` the IMU's position in base axes,
//!
//! `y = [z_p - (p - R r), Log(q^-1 z_q)]`,  `H = [[I, 0, R [r]x, 0, 0], [0, 0, I, 0, 0]]`,
//! `S = H P H^T + V`,  `K = P H^T S^-1`,  `dx = K y`,  `P <- P - K S K^T`
//! (by `S`'s Cholesky factor: `W = P H^T L^-T`, `dx = W L^-1 y`, `K S K^T = W W^T`),
//!
//! refused when the normalised innovation `y^T S^-1 y` exceeds the gate (a chi-square
//! quantile of 6 degrees of freedom). The error is injected into the nominal state
//! (`q <- q Exp(dtheta)`, the rest added) and the error state reset, `P <- G P G^T` with
//! `G = blockdiag(I, I, I - [dtheta / 2]x, I, I)` (Sola eq. 287).

use skyarm_model::Real;

use super::rotation::{Mat3, add, conjugate, exp, log, matrix, mul_mat, mul_vec, normalized, product, scale, skew, sub};
use super::{Coefficients, Covariance, Fix, Nominal, STATES};
use skyarm_model::cholesky;

/// Measured quantities: position (3) and attitude (3).
const MEASURED: usize = 6;

/// What became of a fix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FixOutcome<T> {
    /// Applied; its normalised innovation squared.
    Accepted(T),
    /// Refused by the gate; its normalised innovation squared.
    Gated(T),
    /// Older than every state the filter keeps.
    TooOld,
    /// A component was not finite.
    NotFinite,
}

/// `fix` applied to `(x, p)` (left unchanged unless accepted).
pub(super) fn update<T: Real>(x: &mut Nominal<T>, p: &mut Covariance<T>, fix: &Fix<T>, k: &Coefficients<T>) -> FixOutcome<T> {
    let r = matrix(x.attitude);
    let lever = mul_vec(&r, k.imu_position);
    let mut y = [T::ZERO; MEASURED];
    y[..3].copy_from_slice(&sub(fix.position, sub(x.position, lever)));
    y[3..].copy_from_slice(&log(product(conjugate(x.attitude), fix.attitude)));
    // The position rows' attitude block, R [r]x.
    let m: Mat3<T> = mul_mat(&r, &skew(k.imu_position));
    let pht = gain_numerator(p, &m);
    let mut s = [[T::ZERO; MEASURED]; MEASURED];
    for i in 0..MEASURED {
        for j in 0..MEASURED {
            s[i][j] = if i < 3 { pht[i][j] + (0..3).fold(T::ZERO, |a, c| a + m[i][c] * pht[6 + c][j]) } else { pht[6 + i - 3][j] };
        }
        s[i][i] += if i < 3 { k.position_variance } else { k.attitude_variance };
    }
    let Some(l) = cholesky::factor(&s) else { return FixOutcome::NotFinite };
    // With S = L L^T: the whitened innovation e = L^-1 y, W = P H^T L^-T, so that
    // y^T S^-1 y = |e|^2, K = W L^-1, dx = W e and K S K^T = W W^T.
    let whitened = cholesky::forward(&l, y);
    let nis = dot6(&whitened, &whitened);
    if !nis.is_finite() {
        return FixOutcome::NotFinite;
    }
    if nis > k.gate {
        return FixOutcome::Gated(nis);
    }
    let w: [[T; MEASURED]; STATES] = core::array::from_fn(|a| cholesky::forward(&l, pht[a]));
    let dx: [T; STATES] = core::array::from_fn(|a| dot6(&w[a], &whitened));
    for a in 0..STATES {
        for b in 0..=a {
            let v = p[a][b] - dot6(&w[a], &w[b]);
            p[a][b] = v;
            p[b][a] = v;
        }
    }
    inject(x, &dx);
    reset(p, [dx[6], dx[7], dx[8]]);
    FixOutcome::Accepted(nis)
}

fn dot6<T: Real>(a: &[T; MEASURED], b: &[T; MEASURED]) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]
}

/// `P H^T` (15 x 6): the position columns `P_:p + P_:theta (R [r]x)^T`, the attitude ones `P_:theta`.
fn gain_numerator<T: Real>(p: &Covariance<T>, m: &Mat3<T>) -> [[T; MEASURED]; STATES] {
    core::array::from_fn(|a| {
        core::array::from_fn(|i| if i < 3 { p[a][i] + (0..3).fold(T::ZERO, |acc, c| acc + m[i][c] * p[a][6 + c]) } else { p[a][6 + i - 3] })
    })
}

fn inject<T: Real>(x: &mut Nominal<T>, dx: &[T; STATES]) {
    let part = |k: usize| [dx[3 * k], dx[3 * k + 1], dx[3 * k + 2]];
    x.position = add(x.position, part(0));
    x.velocity = add(x.velocity, part(1));
    x.attitude = normalized(product(x.attitude, exp(part(2))));
    x.gyro_bias = add(x.gyro_bias, part(3));
    x.accel_bias = add(x.accel_bias, part(4));
}

/// `P <- G P G^T`, `G` the identity but for `I - [dtheta / 2]x` on the attitude block.
fn reset<T: Real>(p: &mut Covariance<T>, dtheta: [T; 3]) {
    let half = skew(scale(T::from_f64(0.5), dtheta));
    let g: Mat3<T> = core::array::from_fn(|i| core::array::from_fn(|j| if i == j { T::ONE - half[i][j] } else { -half[i][j] }));
    for col in 0..STATES {
        let column = [p[6][col], p[7][col], p[8][col]];
        let rotated = mul_vec(&g, column);
        (0..3).for_each(|i| p[6 + i][col] = rotated[i]);
    }
    for row in 0..STATES {
        let line = [p[row][6], p[row][7], p[row][8]];
        let rotated = mul_vec(&g, line);
        (0..3).for_each(|i| p[row][6 + i] = rotated[i]);
    }
}
