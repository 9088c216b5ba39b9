//! Gravity as the gradient of the potential energy (paper eq. 1, `g = dV/dq`):
//! `V = -g_W^T (m_total p_r + R_r h(q_m))` with `h = sum_b m_b r_b` the first mass moment in R.

use std::collections::HashMap;

use skyarm_spec::Model;
use skyarm_spec::linalg::{Scalar, Vec3};

use super::{Kinematics, partial};
use crate::sym::Sym;

pub fn gravity(kin: &Kinematics, model: &Model) -> Vec<Sym> {
    let first_moment = kin.bodies.iter().fold(Vec3::zero(), |acc, b| acc + b.com.scale(Sym::constant(b.mass)));
    let position = Vec3::new(Sym::coordinate(0), Sym::coordinate(1), Sym::coordinate(2));
    let com_world = position.scale(Sym::constant(model.total_mass())) + kin.base.rotation.mul_vec(first_moment);
    let potential = -Vec3::<Sym>::from_f64(model.gravity.0).dot(com_world);
    (0..kin.nq).map(|k| partial(potential, k, &mut HashMap::new())).collect()
}
