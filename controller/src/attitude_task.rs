//! The platform's attitude as a second task under the end effector's (Siciliano and
//! Slotine 1991; Nakamura, Hanafusa and Yoshikawa 1987): with `u` the joint acceleration of
//! eq. (11), `N = I - J^# J` the end-effector task's null-space projector and `S` the rows
//! of the base's roll and pitch,
//!
//! `u' = u + N S^T (S N S^T + mu^2 I)^-1 (a_2 - S u)`,  `a_2 = -K_p eta - K_d eta_dot`,
//!
//! so that `S u' = a_2` (roll and pitch follow a critically damped second order towards
//! level) while `J u' = J u` (the end effector's task is untouched: `J N = 0`). `S N S^T`
//! is the 2 x 2 block of `N` on roll and pitch; it is singular only where the arm cannot take
//! the base's rotation without the end effector's (then `mu` bounds the correction). H1's
//! gradient (eq. 18) leaves the attitude to the null-space motion `z`, which the arm's
//! self-motion shares; this task gives it stiffness and damping of its own.

use skyarm_model::Real;

use crate::damped_inverse::DampedInverse;

/// The attitude task's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct AttitudeTask {
    /// Natural frequency of roll and pitch towards level, rad/s (critically damped).
    pub frequency: f64,
    /// `mu`: the damping of the 2 x 2 inverse (dimensionless, `S N S^T` is a projector's block).
    pub damping: f64,
}

impl Default for AttitudeTask {
    fn default() -> Self {
        AttitudeTask { frequency: 8.0, damping: 0.05 }
    }
}

/// `K_p`, `K_d` and `mu^2` in the law's precision.
#[derive(Clone, Copy, Debug)]
pub struct AttitudeCoefficients<T> {
    stiffness: T,
    damping: T,
    mu2: T,
}

impl<T: Real> AttitudeCoefficients<T> {
    pub fn new(task: &AttitudeTask) -> Self {
        AttitudeCoefficients {
            stiffness: T::from_f64(task.frequency * task.frequency),
            damping: T::from_f64(2.0 * task.frequency),
            mu2: T::from_f64(task.damping * task.damping),
        }
    }
}

/// `u` corrected so that roll and pitch (coordinates 3 and 4) accelerate as `a_2` at
/// `(q, qd)`, within the null space of `J` (`inverse` its damped inverse).
pub fn attitude_correction<T: Real, const NQ: usize>(
    c: &AttitudeCoefficients<T>,
    jacobian: &[[T; NQ]; 6],
    inverse: &DampedInverse<T>,
    q: &[T; NQ],
    qd: &[T; NQ],
    u: &mut [T; NQ],
) {
    // N e_k = e_k - J^# (J e_k) for k = roll, pitch: the columns of N S^T.
    let column = |k: usize| -> [T; NQ] {
        let jk: [T; 6] = core::array::from_fn(|r| jacobian[r][k]);
        let back = inverse.apply(jacobian, jk);
        core::array::from_fn(|i| if i == k { T::ONE - back[i] } else { -back[i] })
    };
    let (n3, n4) = (column(3), column(4));
    let e = [3, 4].map(|k| -c.stiffness * q[k] - c.damping * qd[k] - u[k]);
    // (S N S^T + mu^2 I) y = e, a 2 x 2 solve.
    let (a, b, b2, d) = (n3[3] + c.mu2, n4[3], n3[4], n4[4] + c.mu2);
    let det = a * d - b * b2;
    if det.abs() <= T::from_f64(1e-12) {
        return;
    }
    let y = [(d * e[0] - b * e[1]) / det, (a * e[1] - b2 * e[0]) / det];
    for i in 0..NQ {
        u[i] = u[i] + n3[i] * y[0] + n4[i] * y[1];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::damped_inverse::{Damping, damped_inverse};

    /// On random full-rank Jacobians of a 10-coordinate robot (far from singular: the
    /// inverse undamped), the corrected acceleration gives roll and pitch exactly `a_2`
    /// (with `mu = 0`) and leaves `J u` as it was, to round-off of the products (1e-12).
    #[test]
    fn roll_and_pitch_follow_a2_and_the_task_is_untouched() {
        const NQ: usize = 10;
        let mut seed = 7u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let c = AttitudeCoefficients::<f64>::new(&AttitudeTask { frequency: 8.0, damping: 0.0 });
        for _ in 0..50 {
            let j: [[f64; NQ]; 6] = core::array::from_fn(|_| core::array::from_fn(|_| next()));
            let (q, qd): ([f64; NQ], [f64; NQ]) = (core::array::from_fn(|_| 0.3 * next()), core::array::from_fn(|_| next()));
            let u0: [f64; NQ] = core::array::from_fn(|_| 5.0 * next());
            let inverse = damped_inverse(&j, Damping::default().coefficients(), &mut [1.0; 6]).unwrap();
            assert_eq!(inverse.lambda, 0.0, "undamped: sigma_min {}", inverse.sigma_min);
            let mut u = u0;
            attitude_correction(&c, &j, &inverse, &q, &qd, &mut u);
            for k in [3, 4] {
                let a2 = -64.0 * q[k] - 16.0 * qd[k];
                assert!((u[k] - a2).abs() < 1e-12 * (1.0 + a2.abs()), "{k}: {} against {a2}", u[k]);
            }
            for row in &j {
                let (before, after): (f64, f64) =
                    (row.iter().zip(&u0).map(|(a, b)| a * b).sum(), row.iter().zip(&u).map(|(a, b)| a * b).sum());
                assert!((before - after).abs() < 1e-12 * (1.0 + before.abs()), "{before} against {after}");
            }
        }
    }
}
