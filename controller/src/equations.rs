//! The control law's equations at one state (Ryll et al. 2018, Sec. 3), in the order
//! `Controller::step` applies them:
//! - eq. (12)-(14), [`task_acceleration`]: `u_e = [p_d'' + K_v (p_d' - p_e') + K_p e_p;
//!   w_d' + K_w (w_d - w_e) + K_o R_e e_o]`, with `e_o` the vee of the skew part of
//!   `R_e^T R_d` (and the errors the report gives);
//! - eq. (11), [`joint_acceleration`]: `u_q = J^# (u_e - Jdot qd - J z) + z`, `z` the
//!   null-space motion (`-grad H - K_N qd`, from `redundancy.rs`);
//! - eq. (8), [`generalized_forces`]: `tau = M u_q + c + D qd + g` (what the rotors and the
//!   joints must produce; the allocation turns its base part into rotor inputs).

use skyarm_model::{Quantities, Real};

use crate::Desired;
use crate::damped_inverse::DampedInverse;
use crate::geometry::{tr_mul, vee_of_skew_part};

pub(crate) fn row_dot<T: Real, const N: usize>(row: &[T; N], x: &[T; N]) -> T {
    let mut s = T::ZERO;
    for i in 0..N {
        s += row[i] * x[i];
    }
    s
}

/// Eq. (12)-(14)'s `u_e`, with `|e_p|^2` and the angle of `R_e^T R_d`.
pub(crate) struct TaskAcceleration<T> {
    pub task: [T; 6],
    pub position_error_squared: T,
    pub orientation_error: T,
}

/// Eq. (12)-(14) at the kernels `k` and velocities `qd`, with the gains `[K_p, K_v, K_o, K_w]`.
#[inline]
pub(crate) fn task_acceleration<T: Real, const NQ: usize, const NU: usize>(
    k: &Quantities<T, NQ, NU>,
    qd: &[T; NQ],
    desired: &Desired<T>,
    gains: [T; 4],
) -> TaskAcceleration<T> {
    let (jac, re) = (&k.jacobian, &k.rotation);
    let ve: [T; 6] = core::array::from_fn(|r| row_dot(&jac[r], qd));
    let [kp, kv, ko, kw] = gains;
    let mut task = [T::ZERO; 6];
    let mut position_error_squared = T::ZERO;
    for i in 0..3 {
        let e = desired.position[i] - k.position[i];
        position_error_squared += e * e;
        task[i] = desired.acceleration[i] + kv * (desired.velocity[i] - ve[i]) + kp * e;
    }
    let relative = tr_mul(re, &desired.rotation);
    let e_rotation = vee_of_skew_part(&relative);
    for i in 0..3 {
        let e_world = re[i][0] * e_rotation[0] + re[i][1] * e_rotation[1] + re[i][2] * e_rotation[2];
        task[3 + i] = desired.angular_acceleration[i] + kw * (desired.angular_velocity[i] - ve[3 + i]) + ko * e_world;
    }
    let trace = relative[0][0] + relative[1][1] + relative[2][2];
    let half = T::from_f64(0.5);
    let orientation_error = ((trace - T::ONE) * half).clamp(-T::ONE, T::ONE).acos();
    TaskAcceleration { task, position_error_squared, orientation_error }
}

/// Eq. (11): the joint-space acceleration from the task's, the damped inverse of `J` and the
/// null-space motion `z`.
#[inline]
pub(crate) fn joint_acceleration<T: Real, const NQ: usize, const NU: usize>(
    k: &Quantities<T, NQ, NU>,
    qd: &[T; NQ],
    task: &[T; 6],
    inverse: &DampedInverse<T>,
    z: &[T; NQ],
) -> [T; NQ] {
    let jac = &k.jacobian;
    let residual: [T; 6] = core::array::from_fn(|r| task[r] - row_dot(&k.jacobian_dot[r], qd) - row_dot(&jac[r], z));
    let correction = inverse.apply(jac, residual);
    core::array::from_fn(|i| correction[i] + z[i])
}

/// Eq. (8) before the allocation: `M u_q + c + D qd + g` for the (disturbance-compensated)
/// acceleration `uq`, `viscous` the diagonal of `D`.
#[inline]
pub(crate) fn generalized_forces<T: Real, const NQ: usize, const NU: usize>(
    k: &Quantities<T, NQ, NU>,
    qd: &[T; NQ],
    uq: &[T; NQ],
    viscous: &[T; NQ],
) -> [T; NQ] {
    core::array::from_fn(|i| row_dot(&k.mass_matrix[i], uq) + k.coriolis[i] + viscous[i] * qd[i] + k.gravity[i])
}
