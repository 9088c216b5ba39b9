//! Rotations for the navigation filter: unit quaternions `q = [w, x, y, z]` (Hamilton
//! convention, `q` maps base axes to world axes, `v_W = R(q) v_B`), the exponential and
//! logarithm maps between rotation vectors and quaternions (Sola 2017, eqs. 101 and 105),
//! and the roll-pitch-yaw angles of docs/spec.md (`R = Rz(psi) Ry(theta) Rx(phi)`) with
//! their rates, `omega_W = T(eta) eta_dot`.

use skyarm_model::Real;

pub type Vec3<T> = [T; 3];
pub type Mat3<T> = [[T; 3]; 3];
pub type Quaternion<T> = [T; 4];

pub fn add<T: Real>(a: Vec3<T>, b: Vec3<T>) -> Vec3<T> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub fn sub<T: Real>(a: Vec3<T>, b: Vec3<T>) -> Vec3<T> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub fn scale<T: Real>(s: T, a: Vec3<T>) -> Vec3<T> {
    [s * a[0], s * a[1], s * a[2]]
}

pub fn dot<T: Real>(a: Vec3<T>, b: Vec3<T>) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn cross<T: Real>(a: Vec3<T>, b: Vec3<T>) -> Vec3<T> {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// `[a]x`, the matrix of `b -> a x b`.
pub fn skew<T: Real>(a: Vec3<T>) -> Mat3<T> {
    let z = T::ZERO;
    [[z, -a[2], a[1]], [a[2], z, -a[0]], [-a[1], a[0], z]]
}

pub fn mul_vec<T: Real>(m: &Mat3<T>, v: Vec3<T>) -> Vec3<T> {
    core::array::from_fn(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
}

pub fn tr_mul_vec<T: Real>(m: &Mat3<T>, v: Vec3<T>) -> Vec3<T> {
    core::array::from_fn(|i| m[0][i] * v[0] + m[1][i] * v[1] + m[2][i] * v[2])
}

pub fn mul_mat<T: Real>(a: &Mat3<T>, b: &Mat3<T>) -> Mat3<T> {
    core::array::from_fn(|i| core::array::from_fn(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j]))
}

pub fn transpose<T: Real>(m: &Mat3<T>) -> Mat3<T> {
    core::array::from_fn(|i| core::array::from_fn(|j| m[j][i]))
}

/// `p q`.
pub fn product<T: Real>(p: Quaternion<T>, q: Quaternion<T>) -> Quaternion<T> {
    let [pw, px, py, pz] = p;
    let [qw, qx, qy, qz] = q;
    [
        pw * qw - px * qx - py * qy - pz * qz,
        pw * qx + px * qw + py * qz - pz * qy,
        pw * qy - px * qz + py * qw + pz * qx,
        pw * qz + px * qy - py * qx + pz * qw,
    ]
}

pub fn conjugate<T: Real>(q: Quaternion<T>) -> Quaternion<T> {
    [q[0], -q[1], -q[2], -q[3]]
}

/// `q / |q|`, with the sign that makes `w >= 0` (the same rotation).
pub fn normalized<T: Real>(q: Quaternion<T>) -> Quaternion<T> {
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    let s = if q[0] < T::ZERO { -T::ONE / n } else { T::ONE / n };
    q.map(|x| s * x)
}

/// `Exp(theta) = [cos(|theta| / 2), sin(|theta| / 2) theta / |theta|]`; below the angle
/// where the series' next term is under round-off, its Taylor series.
pub fn exp<T: Real>(theta: Vec3<T>) -> Quaternion<T> {
    let angle2 = dot(theta, theta);
    let half = T::from_f64(0.5);
    let (w, s) = if angle2 < T::EPSILON.sqrt() {
        // cos(a/2) = 1 - a^2/8 + a^4/384, sin(a/2)/a = 1/2 - a^2/48 + a^4/3840: for a^2
        // below sqrt(eps) the a^4 terms are below eps / 384.
        (T::ONE - angle2 / T::from_f64(8.0), half - angle2 / T::from_f64(48.0))
    } else {
        let angle = angle2.sqrt();
        ((half * angle).cos(), (half * angle).sin() / angle)
    };
    [w, s * theta[0], s * theta[1], s * theta[2]]
}

/// `Log(q)`, the rotation vector of `q` (the shorter way round).
pub fn log<T: Real>(q: Quaternion<T>) -> Vec3<T> {
    let q = normalized(q);
    let v = [q[1], q[2], q[3]];
    let n = dot(v, v).sqrt();
    let two = T::from_f64(2.0);
    // 2 atan2(n, w) / n, and its series 2 / w (1 - n^2 / (3 w^2)) near the identity.
    let k = if n < T::EPSILON.sqrt() { two / q[0] * (T::ONE - n * n / (T::from_f64(3.0) * q[0] * q[0])) } else { two * n.atan2(q[0]) / n };
    scale(k, v)
}

/// `R(q)`.
pub fn matrix<T: Real>(q: Quaternion<T>) -> Mat3<T> {
    let [w, x, y, z] = q;
    let (o, two) = (T::ONE, T::from_f64(2.0));
    [
        [o - two * (y * y + z * z), two * (x * y - w * z), two * (x * z + w * y)],
        [two * (x * y + w * z), o - two * (x * x + z * z), two * (y * z - w * x)],
        [two * (x * z - w * y), two * (y * z + w * x), o - two * (x * x + y * y)],
    ]
}

/// The quaternion of `Rz(psi) Ry(theta) Rx(phi)`.
pub fn from_rpy<T: Real>(eta: Vec3<T>) -> Quaternion<T> {
    let half = T::from_f64(0.5);
    let z = T::ZERO;
    let axis = |k: usize, a: T| {
        let mut q = [(half * a).cos(), z, z, z];
        q[k + 1] = (half * a).sin();
        q
    };
    product(product(axis(2, eta[2]), axis(1, eta[1])), axis(0, eta[0]))
}

/// Roll, pitch and yaw of `R` (pitch in `[-pi/2, pi/2]`).
pub fn rpy<T: Real>(r: &Mat3<T>) -> Vec3<T> {
    let s = (-r[2][0]).clamp(-T::ONE, T::ONE);
    [r[2][1].atan2(r[2][2]), s.asin(), r[1][0].atan2(r[0][0])]
}

/// `eta_dot = T(eta)^-1 omega_W` for `T = [[c_psi c_theta, -s_psi, 0], [s_psi c_theta,
/// c_psi, 0], [-s_theta, 0, 1]]` (singular at pitch +-pi/2, which the platform never flies).
pub fn rpy_rate<T: Real>(eta: Vec3<T>, omega: Vec3<T>) -> Vec3<T> {
    let (st, ct, sp, cp) = (eta[1].sin(), eta[1].cos(), eta[2].sin(), eta[2].cos());
    let roll = (cp * omega[0] + sp * omega[1]) / ct;
    [roll, -sp * omega[0] + cp * omega[1], omega[2] + st * roll]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Mat3<f64>, b: &Mat3<f64>, tol: f64) -> bool {
        (0..3).all(|i| (0..3).all(|j| (a[i][j] - b[i][j]).abs() < tol))
    }

    /// Exp and Log are inverse, `R(Exp(theta))` is Rodrigues' formula, RPY round-trips, and
    /// `T(eta)^-1` inverts `T(eta)`: every identity to a few ulps of values ~1.
    #[test]
    fn maps_are_consistent() {
        for theta in [[0.3, -0.2, 0.9], [1e-5, 2e-6, -3e-6], [1e-9, 0.0, 0.0], [0.0, 0.0, 0.0], [2.0, 1.0, -0.5]] {
            let back = log(exp(theta));
            for k in 0..3 {
                assert!((back[k] - theta[k]).abs() < 1e-15, "{theta:?} -> {back:?}");
            }
            let a = dot(theta, theta).sqrt();
            let k = skew(theta);
            let k2 = mul_mat(&k, &k);
            let (s, c) = if a > 0.0 { (a.sin() / a, (1.0 - a.cos()) / (a * a)) } else { (1.0, 0.5) };
            let rodrigues: Mat3<f64> =
                core::array::from_fn(|i| core::array::from_fn(|j| f64::from(u8::from(i == j)) + s * k[i][j] + c * k2[i][j]));
            assert!(close(&matrix(exp(theta)), &rodrigues, 1e-15), "{theta:?}");
        }
        let eta = [0.2, -0.4, 2.9];
        let back = rpy(&matrix(from_rpy(eta)));
        for k in 0..3 {
            assert!((back[k] - eta[k]).abs() < 1e-15);
        }
        let rate = [0.3, -0.7, 1.1];
        let (st, ct, sp, cp) = (eta[1].sin(), eta[1].cos(), eta[2].sin(), eta[2].cos());
        let omega = [cp * ct * rate[0] - sp * rate[1], sp * ct * rate[0] + cp * rate[1], -st * rate[0] + rate[2]];
        let back = rpy_rate(eta, omega);
        for k in 0..3 {
            assert!((back[k] - rate[k]).abs() < 1e-15);
        }
    }
}
