//! The end-effector pose `p_e = p_r + R_r r_e(q_m)`, `R_e = R_r R_Re(q_m)`, the geometric
//! Jacobian (paper eq. 9) and its time derivative. Angular rows are
//! `[0 | T(eta) | R_r z_j (revolute joints)]`; the linear rows `dp_e/dq` are derived twice,
//! by differentiating `p_e` and from the joints' screws (Pinocchio's frame Jacobian):
//!
//!   revolute joint j: `R_r (z_j x (r_e - o_j))`, prismatic: `R_r z_j`,
//!   base rotation k:  `T_k x (R_r r_e)` (`T_k` the k-th column of `T(eta)`),
//!
//! with `z_j`, `o_j` the joint's axis and a point of it in R. `Jdot = sum_k dJ/dq_k qd_k`
//! of whichever form emits fewer operations, and `J` the form that adds fewer to Jdot's
//! (`evaluate` computes both): the screws win on generic link frames, where the partials of
//! the nested products multiply.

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

/// `(J, Jdot)`, row-major `6 x nq`, each the shorter of its two derivations.
pub fn jacobian_and_derivative(kin: &Kinematics) -> (Vec<Sym>, Vec<Sym>) {
    let (differentiated, screws) = (jacobian(kin, differentiated_column), jacobian(kin, screw_column));
    let derivative = |jac: &[Sym]| {
        let mut memo = HashMap::new();
        jac.iter().map(|&e| time_derivative(e, &mut memo)).collect::<Vec<_>>()
    };
    let jac_dot = super::fewest_operations(derivative(&differentiated), derivative(&screws));
    // `evaluate` computes J beside Jdot: the form that adds fewer operations to Jdot's.
    let with_derivative = |jac: &[Sym]| jac.iter().chain(&jac_dot).copied().collect::<Vec<_>>();
    let jac = if super::operations(&with_derivative(&screws)) < super::operations(&with_derivative(&differentiated)) {
        screws
    } else {
        differentiated
    };
    (jac, jac_dot)
}

/// Column `k` of the linear rows: `dp_e/dq_k`.
fn differentiated_column(kin: &Kinematics, k: usize) -> Vec3<Sym> {
    let position = world_position(kin);
    let mut memo = HashMap::new();
    Vec3(position.0.map(|x| partial(x, k, &mut memo)))
}

/// Column `k` of the linear rows from the joints' screws (the module's opening).
fn screw_column(kin: &Kinematics, k: usize) -> Vec3<Sym> {
    let rotation = kin.base.rotation;
    match k {
        0..3 => Vec3::unit(k),
        3..6 => kin.base.euler_rates.column(k - 3).cross(rotation.mul_vec(kin.end_effector.pos)),
        _ => {
            let j = k - 6;
            match kin.joints[j] {
                JointKind::Revolute => rotation.mul_vec(kin.axes[j].cross(kin.end_effector.pos - kin.origins[j])),
                JointKind::Prismatic => rotation.mul_vec(kin.axes[j]),
            }
        }
    }
}

/// `J` with its linear rows' columns from `linear`.
fn jacobian(kin: &Kinematics, linear: fn(&Kinematics, usize) -> Vec3<Sym>) -> Vec<Sym> {
    let nq = kin.nq;
    let mut jac = vec![Sym::zero(); 6 * nq];
    for k in 0..nq {
        let column = linear(kin, k);
        for r in 0..3 {
            jac[r * nq + k] = column.0[r];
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
    jac
}
