//! The end-effector pose `p_e = p_r + R_r r_e(q_m)`, `R_e = R_r R_Re(q_m)`, the geometric
//! Jacobian (paper eq. 9) and its time derivative. Linear rows are `dp_e/dq`; angular rows
//! are `[0 | T(eta) | R_r z_j (revolute joints)]`; `Jdot = sum_k dJ/dq_k qd_k`.

use std::collections::HashMap;

use skyarm_spec::JointKind;
use skyarm_spec::linalg::{Scalar, Vec3};

use super::{Kinematics, partial, time_derivative};
use crate::sym::Sym;

/// `(p_e, R_e)` in W, the rotation row-major.
pub fn end_effector_pose(kin: &Kinematics) -> (Vec<Sym>, Vec<Sym>) {
    let position = world_position(kin);
    let rotation = kin.base.rotation.mul_mat(kin.end_effector.rot);
    (position.0.to_vec(), rotation.0.iter().flatten().copied().collect())
}

fn world_position(kin: &Kinematics) -> Vec3<Sym> {
    let base = Vec3::new(Sym::coordinate(0), Sym::coordinate(1), Sym::coordinate(2));
    base + kin.base.rotation.mul_vec(kin.end_effector.pos)
}

/// `(J, Jdot)`, row-major `6 x nq`.
pub fn jacobian_and_derivative(kin: &Kinematics) -> (Vec<Sym>, Vec<Sym>) {
    let nq = kin.nq;
    let position = world_position(kin);
    let mut jac = vec![Sym::zero(); 6 * nq];
    for k in 0..nq {
        let mut memo = HashMap::new();
        for r in 0..3 {
            jac[r * nq + k] = partial(position.0[r], k, &mut memo);
        }
        let angular = match k {
            0..3 => Vec3::zero(),
            3..6 => kin.base.euler_rates.column(k - 3),
            _ => match kin.joints[k - 6] {
                JointKind::Revolute => kin.base.rotation.mul_vec(kin.axes[k - 6]),
                JointKind::Prismatic => Vec3::zero(),
            },
        };
        for r in 0..3 {
            jac[(r + 3) * nq + k] = angular.0[r];
        }
    }
    let mut memo = HashMap::new();
    let jac_dot = jac.iter().map(|&e| time_derivative(e, &mut memo)).collect();
    (jac, jac_dot)
}
