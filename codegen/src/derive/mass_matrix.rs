//! The inertia matrix from the kinetic energy (paper eq. 1; Siciliano et al. 2009, eq. 7.32):
//! `T = sum_b 1/2 (m_b |v_b|^2 + Omega_b^T I_b Omega_b)`, with each body's CoM velocity `v_b`
//! (in R) and angular velocity `Omega_b` (in its own axes) linear in the quasi-velocities
//! `nu = [u, omega_b, qd_m]`: `v_b = u + omega_b x r_b + sum_j dr_b/dq_j qd_j`,
//! `Omega_b = R_Rb^T omega_b + sum_j R_Rb^T z_j qd_j`. Hence
//! `M_R = sum_b m_b Av_b^T Av_b + AOmega_b^T I_b AOmega_b` and `M = S^T M_R S`.

use skyarm_spec::linalg::{Mat3, Scalar, Vec3};

use super::Kinematics;
use super::kinematics::Body;
use crate::sym::Sym;

/// Column `i` of `Av_b = d v_b / d nu` (CoM velocity in R).
pub fn linear_column(body: &Body, i: usize) -> Vec3<Sym> {
    match i {
        0..3 => Vec3::unit(i),
        3..6 => Vec3::<Sym>::unit(i - 3).cross(body.com),
        _ => body.com_rates[i - 6],
    }
}

/// Column `i` of `AOmega_b = d Omega_b / d nu` (angular velocity in body axes).
pub fn angular_column(body: &Body, i: usize) -> Vec3<Sym> {
    match i {
        0..3 => Vec3::zero(),
        3..6 => Vec3(body.rotation.0[i - 3]),
        _ => body.joint_rates[i - 6],
    }
}

/// `M_R(q_m)`, the inertia matrix in quasi-velocities (row-major, `nq x nq`).
pub fn quasi_velocity_mass_matrix(kin: &Kinematics) -> Vec<Sym> {
    let nq = kin.nq;
    let mut m = vec![Sym::zero(); nq * nq];
    for body in &kin.bodies {
        let inertia = Mat3::<Sym>::from_f64(body.inertia.0);
        let mass = Sym::constant(body.mass);
        let lin: Vec<Vec3<Sym>> = (0..nq).map(|i| linear_column(body, i)).collect();
        let ang: Vec<Vec3<Sym>> = (0..nq).map(|i| angular_column(body, i)).collect();
        let inertia_ang: Vec<Vec3<Sym>> = ang.iter().map(|a| inertia.mul_vec(*a)).collect();
        for i in 0..nq {
            for j in i..nq {
                let term = mass * lin[i].dot(lin[j]) + ang[i].dot(inertia_ang[j]);
                m[i * nq + j] = m[i * nq + j] + term;
            }
        }
    }
    for i in 0..nq {
        for j in 0..i {
            m[i * nq + j] = m[j * nq + i];
        }
    }
    m
}

/// `M(q) = S^T M_R S`, `S = blockdiag(R_r^T, W, I)`, written out by blocks.
pub fn mass_matrix(kin: &Kinematics, mr: &[Sym]) -> Vec<Sym> {
    let nq = kin.nq;
    let at = |i: usize, j: usize| mr[i * nq + j];
    let block = |r: usize, c: usize| Mat3([0, 1, 2].map(|i| [0, 1, 2].map(|j| at(r + i, c + j))));
    let (rot, w) = (kin.base.rotation, kin.base.body_rates);
    let mut m = vec![Sym::zero(); nq * nq];
    let mut set = |i: usize, j: usize, v: Sym| {
        m[i * nq + j] = v;
        m[j * nq + i] = v;
    };
    // R_r (m_total I) R_r^T = m_total I: the translational block is constant.
    for i in 0..3 {
        set(i, i, at(i, i));
    }
    let p_eta = rot.mul_mat(block(0, 3)).mul_mat(w);
    let eta_eta = w.transpose().mul_mat(block(3, 3)).mul_mat(w);
    for i in 0..3 {
        for j in 0..3 {
            set(i, 3 + j, p_eta.0[i][j]);
            if j >= i {
                set(3 + i, 3 + j, eta_eta.0[i][j]);
            }
        }
    }
    for k in 6..nq {
        let u_col = Vec3([at(0, k), at(1, k), at(2, k)]);
        let w_col = Vec3([at(3, k), at(4, k), at(5, k)]);
        let p = rot.mul_vec(u_col);
        let e = w.tr_mul_vec(w_col);
        for i in 0..3 {
            set(i, k, p.0[i]);
            set(3 + i, k, e.0[i]);
        }
        for l in k..nq {
            set(k, l, at(k, l));
        }
    }
    m
}
