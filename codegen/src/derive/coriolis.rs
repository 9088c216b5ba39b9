//! Coriolis and centrifugal forces by d'Alembert's principle (Kane's form; Siciliano et al.
//! 2009, sec. 7.5): with the body Jacobians of mass_matrix.rs and the velocity-product
//! accelerations at `qdd = 0`,
//! `b = sum_b Av_b^T m_b a_b + AOmega_b^T (I_b alpha_b + Omega_b x I_b Omega_b)`, `c = S^T b`.
//! In R, which turns at `omega_b`, the CoM acceleration is `a_b = d/dt v_b + omega_b x v_b`;
//! the base-translation part `u` drops out exactly (`d/dt u = -omega_b x u` at `p_ddot = 0`),
//! so only `v'_b = omega_b x r_b + r_b_dot` enters. `Omega_b` is in body axes, where
//! `alpha_b = d/dt Omega_b`.

use std::collections::HashMap;

use skyarm_spec::linalg::{Mat3, Scalar, Vec3};

use super::mass_matrix::{angular_column, linear_column};
use super::{Kinematics, time_derivative};
use crate::sym::Sym;

pub fn coriolis(kin: &Kinematics) -> Vec<Sym> {
    let nq = kin.nq;
    let omega_b = kin.body_rate();
    let mut memo = HashMap::new();
    let mut dt = |v: Vec3<Sym>| Vec3(v.0.map(|x| time_derivative(x, &mut memo)));
    let mut b = vec![Sym::zero(); nq];
    for body in &kin.bodies {
        let joint_part =
            |columns: &[Vec3<Sym>]| (0..kin.n_joints()).fold(Vec3::zero(), |acc, j| acc + columns[j].scale(kin.joint_velocity(j)));
        let v = omega_b.cross(body.com) + joint_part(&body.com_rates);
        let omega = body.rotation.tr_mul_vec(omega_b) + joint_part(&body.joint_rates);
        let a = dt(v) + omega_b.cross(v);
        let alpha = dt(omega);
        let inertia = Mat3::<Sym>::from_f64(body.inertia.0);
        let force = a.scale(Sym::constant(body.mass));
        let moment = inertia.mul_vec(alpha) + omega.cross(inertia.mul_vec(omega));
        for (i, bi) in b.iter_mut().enumerate() {
            *bi = *bi + linear_column(body, i).dot(force) + angular_column(body, i).dot(moment);
        }
    }
    let p = kin.base.rotation.mul_vec(Vec3([b[0], b[1], b[2]]));
    let eta = kin.base.body_rates.tr_mul_vec(Vec3([b[3], b[4], b[5]]));
    p.0.into_iter().chain(eta.0).chain(b[6..].iter().copied()).collect()
}
