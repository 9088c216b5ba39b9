//! The allocation matrix (paper eq. 3-6 with docs/spec.md's `T^T`): column i is
//! `[R_r k_f n_i; T^T R_r (k_f p_i x n_i + s_i k_d n_i)]`. Since `T = R_r W`,
//! `T^T R_r = W^T`, so the moment rows need no rotation at all: `W(eta)^T m_i`.

use skyarm_spec::Model;
use skyarm_spec::linalg::{Scalar, Vec3};

use super::Kinematics;
use crate::sym::Sym;

/// `G_w(eta)`, row-major `6 x nu`.
pub fn allocation(kin: &Kinematics, model: &Model) -> Vec<Sym> {
    let nu = model.nu();
    let mut g = vec![Sym::zero(); 6 * nu];
    for i in 0..nu {
        let (force, moment) = model.body_wrench_per_input(i);
        let f = kin.base.rotation.mul_vec(Vec3::from_f64(force.0));
        let m = kin.base.body_rates.tr_mul_vec(Vec3::from_f64(moment.0));
        for r in 0..3 {
            g[r * nu + i] = f.0[r];
            g[(r + 3) * nu + i] = m.0[r];
        }
    }
    g
}
