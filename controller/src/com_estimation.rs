//! Online estimation of the base's centre of mass `c` (in R) from the disturbance the
//! observer (or the state estimator) leaves on the base's rotation: the moment about the
//! frame's origin the model misses, explained as the base's weight and inertial force acting
//! at the offset `c - c_hat` that the inner loop (`base_com.rs`) does not yet add. The plant
//! then does `M w = -dtau(c - c_hat)` beyond what it is asked, so
//!
//! `n = -T(eta)^-T [M w_hat]_eta`,  `a = p_ddot - g`,  `n ~ m R (c - c_hat) x a`
//!
//! whose least-squares offset is the part normal to `a`: `R dc = (a x n) / (m |a|^2)`. The
//! estimate integrates it with time constant `tau_c`,
//!
//! `c_hat' = R^T (a x n) / (m |a|^2 tau_c)`,
//!
//! so at hover (`a` vertical) the horizontal offset converges and the vertical one waits for
//! the tilts and accelerations of flight. `tau_c` is several times the observer's time
//! constant: the observer takes the moment up first, this moves it into the model, where
//! it also corrects the base's inertia about its frame (`m |c|^2`) and its coupling to the
//! translation, which no disturbance estimate can. Anything else that turns the base at
//! hover (a rotor weaker than its peers) reads as an offset too; it is bounded by `limit`.

use skyarm_model::Real;

use crate::geometry::{Vec3, base_rotation, cross, tr_mul_vec};

/// Settings of the centre-of-mass estimation.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ComEstimation {
    /// `tau_c`, s.
    pub time_constant: f64,
    /// Bound on `|c_hat|` per axis, m (a fault cannot wind it past the airframe).
    pub limit: f64,
}

impl Default for ComEstimation {
    fn default() -> Self {
        ComEstimation { time_constant: 1.0, limit: 0.15 }
    }
}

/// The estimation's constants in the law's precision.
#[derive(Clone, Copy, Debug)]
pub struct ComCoefficients<T> {
    /// `h / (m tau_c)`.
    rate: T,
    limit: T,
}

impl<T: Real> ComCoefficients<T> {
    pub fn new(settings: &ComEstimation, period: f64, base_mass: f64) -> ComCoefficients<T> {
        ComCoefficients { rate: T::from_f64(period / (base_mass * settings.time_constant)), limit: T::from_f64(settings.limit) }
    }
}

/// `n` with `T(eta)^T n = tau` (`T` of geometry.rs; `cos theta != 0`, which the law checks).
fn moment_from_euler_forces<T: Real>(eta: [T; 3], tau: [T; 3]) -> Vec3<T> {
    let (st, ct, sp, cp) = (eta[1].sin(), eta[1].cos(), eta[2].sin(), eta[2].cos());
    let along = (tau[0] + st * tau[2]) / ct;
    [cp * along - sp * tau[1], sp * along + cp * tau[1], tau[2]]
}

/// One step of `c_hat'` above: `euler_forces` is `[M w_hat]_eta`, `specific_force` is
/// `p_ddot - g` (W).
pub fn update_com<T: Real>(c: &ComCoefficients<T>, com: &mut Vec3<T>, eta: [T; 3], euler_forces: [T; 3], specific_force: Vec3<T>) {
    let a = specific_force;
    let a2 = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
    if !(a2 > T::ZERO) {
        return;
    }
    let n = moment_from_euler_forces(eta, euler_forces.map(|x| -x));
    let step = tr_mul_vec(&base_rotation(eta), cross(a, n));
    for k in 0..3 {
        com[k] = (com[k] + c.rate * step[k] / a2).clamp(-c.limit, c.limit);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{euler_rate_matrix, mul_vec};

    #[test]
    fn euler_forces_map_back_to_the_moment() {
        let eta = [0.3, -0.5, 1.2];
        let n = [0.7, -0.2, 0.4];
        let tau = tr_mul_vec(&euler_rate_matrix(eta), n);
        let back = moment_from_euler_forces(eta, tau);
        for k in 0..3 {
            assert!((back[k] - n[k]).abs() < 1e-15, "{back:?}");
        }
    }

    /// The moment of a weight at an offset, fed back while the estimate moves, converges on
    /// the offset's component normal to the specific force: the law is a first-order filter
    /// of time constant `tau_c` there.
    #[test]
    fn a_weight_at_an_offset_is_found() {
        let (mass, period) = (2.0, 0.002);
        let settings = ComEstimation { time_constant: 0.5, limit: 0.15 };
        let coefficients = ComCoefficients::<f64>::new(&settings, period, mass);
        let eta = [0.1, -0.2, 0.7];
        let r = base_rotation(eta);
        let truth = [0.03, -0.02, 0.01];
        let a = [0.0, 0.0, 9.81];
        let mut estimate = [0.0; 3];
        for _ in 0..(5.0 * settings.time_constant / period) as usize {
            let offset = mul_vec(&r, [0, 1, 2].map(|k| truth[k] - estimate[k]));
            // What the plant does beyond the command: M w = -dtau(c - c_hat).
            let n = cross(offset, a).map(|x| -mass * x);
            let tau = tr_mul_vec(&euler_rate_matrix(eta), n);
            update_com(&coefficients, &mut estimate, eta, tau, a);
        }
        // Normal to a (world z): the world x, y components of R c must match within e^-5.
        let (got, want) = (mul_vec(&r, estimate), mul_vec(&r, truth));
        for k in 0..2 {
            assert!((got[k] - want[k]).abs() < 0.01 * 0.04, "{got:?} vs {want:?}");
        }
        assert!(got[2].abs() < 1e-12, "nothing is learnt along a: {got:?}");
    }
}
