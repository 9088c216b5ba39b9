//! The base's attitude (docs/spec.md, "Frames"): `R_r = Rz(psi) Ry(theta) Rx(phi)` and the
//! Euler-rate matrix `T(eta)` with `omega = T(eta) eta_dot` (eq. 16), on fixed-size arrays,
//! and the few 3-vector operations the redundancy objectives need.

use skyarm_model::Real;

pub type Vec3<T> = [T; 3];
pub type Mat3<T> = [[T; 3]; 3];

/// `R_r(eta)`, rows.
pub fn base_rotation<T: Real>(eta: [T; 3]) -> Mat3<T> {
    let (sf, cf, st, ct, sp, cp) = (eta[0].sin(), eta[0].cos(), eta[1].sin(), eta[1].cos(), eta[2].sin(), eta[2].cos());
    [
        [cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf],
        [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf],
        [-st, ct * sf, ct * cf],
    ]
}

/// `T(eta)`: world angular velocity per Euler-angle rate.
pub fn euler_rate_matrix<T: Real>(eta: [T; 3]) -> Mat3<T> {
    let (st, ct, sp, cp) = (eta[1].sin(), eta[1].cos(), eta[2].sin(), eta[2].cos());
    [[cp * ct, -sp, T::ZERO], [sp * ct, cp, T::ZERO], [-st, T::ZERO, T::ONE]]
}

pub fn mul_vec<T: Real>(a: &Mat3<T>, x: Vec3<T>) -> Vec3<T> {
    [0, 1, 2].map(|i| a[i][0] * x[0] + a[i][1] * x[1] + a[i][2] * x[2])
}

/// `a^T x`.
pub fn tr_mul_vec<T: Real>(a: &Mat3<T>, x: Vec3<T>) -> Vec3<T> {
    [0, 1, 2].map(|i| a[0][i] * x[0] + a[1][i] * x[1] + a[2][i] * x[2])
}

/// `a^T b`.
pub fn tr_mul<T: Real>(a: &Mat3<T>, b: &Mat3<T>) -> Mat3<T> {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| a[0][i] * b[0][j] + a[1][i] * b[1][j] + a[2][i] * b[2][j]))
}

pub fn sub<T: Real>(a: Vec3<T>, b: Vec3<T>) -> Vec3<T> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub fn cross<T: Real>(a: Vec3<T>, b: Vec3<T>) -> Vec3<T> {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// `[a]_v` of the skew part: `1/2 (a - a^T)` as a vector.
pub fn vee_of_skew_part<T: Real>(a: &Mat3<T>) -> Vec3<T> {
    let half = T::from_f64(0.5);
    [half * (a[2][1] - a[1][2]), half * (a[0][2] - a[2][0]), half * (a[1][0] - a[0][1])]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `R_r` is `Rz(psi) Ry(theta) Rx(phi)` and `T` maps Euler rates to `omega`: checked by
    /// finite differences of `R_r`, `[omega]_x = R_r_dot R_r^T`. Central differences at
    /// h = 1e-6 err by ~h^2 = 1e-12 plus 1e-10 of round-off.
    #[test]
    fn euler_rates_give_the_angular_velocity() {
        let eta = [0.3, -0.7, 2.1];
        let rates = [0.4, -1.1, 0.6];
        let h = 1e-6;
        let at = |s: f64| base_rotation([0, 1, 2].map(|k| eta[k] + s * rates[k]));
        let (plus, minus, r) = (at(h), at(-h), at(0.0));
        let rdot: Mat3<f64> = [0, 1, 2].map(|i| [0, 1, 2].map(|j| (plus[i][j] - minus[i][j]) / (2.0 * h)));
        // W = Rdot R^T.
        let w: Mat3<f64> = [0, 1, 2].map(|i| [0, 1, 2].map(|j| (0..3).map(|k| rdot[i][k] * r[j][k]).sum()));
        let omega = mul_vec(&euler_rate_matrix(eta), rates);
        let from_r = [w[2][1], w[0][2], w[1][0]];
        for k in 0..3 {
            assert!((omega[k] - from_r[k]).abs() < 1e-9, "{omega:?} vs {from_r:?}");
        }
    }
}
