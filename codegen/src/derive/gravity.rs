//! Gravity as the gradient of the potential energy (paper eq. 1, `g = dV/dq`):
//! `V = -g_W^T (m_total p_r + R_r h(q_m))` with `h = sum_b m_b r_b` the first mass moment in R.
//! Derived twice, and the form that emits fewer operations kept:
//! - differentiating `V` symbolically;
//! - from the joints' screws: `dV/dp = -m_total g_W`, `dV/d eta_k = -T_k . ((R_r h) x g_W)`,
//!   and for arm joint j, moving the links after it (mass `m_j`, first moment `h_j` in R),
//!   `-g_R . (z_j x (h_j - m_j o_j))` (revolute) or `-m_j g_R . z_j` (prismatic), with
//!   `g_R = R_r^T g_W` and the joint's axis `z_j` through `o_j`. The first moments sum from
//!   the tip, so the arm rows cost O(n) where the partials of nested products multiply.

use std::collections::HashMap;

use skyarm_spec::linalg::{Scalar, Vec3};
use skyarm_spec::{JointKind, Model};

use super::{Kinematics, partial};
use crate::sym::Sym;

pub fn gravity(kin: &Kinematics, model: &Model) -> Vec<Sym> {
    super::fewest_operations(differentiated(kin, model), screws(kin, model))
}

fn first_moment(bodies: &[super::Body]) -> Vec3<Sym> {
    bodies.iter().fold(Vec3::zero(), |acc, b| acc + b.com.scale(Sym::constant(b.mass)))
}

fn differentiated(kin: &Kinematics, model: &Model) -> Vec<Sym> {
    let position = Vec3::new(Sym::coordinate(0), Sym::coordinate(1), Sym::coordinate(2));
    let com_world = position.scale(Sym::constant(model.total_mass())) + kin.base.rotation.mul_vec(first_moment(&kin.bodies));
    let potential = -Vec3::<Sym>::from_f64(model.gravity.0).dot(com_world);
    (0..kin.nq).map(|k| partial(potential, k, &mut HashMap::new())).collect()
}

fn screws(kin: &Kinematics, model: &Model) -> Vec<Sym> {
    let gravity = Vec3::<Sym>::from_f64(model.gravity.0);
    let total = Sym::constant(model.total_mass());
    let mut g: Vec<Sym> = gravity.0.iter().map(|&x| -(total * x)).collect();
    let torque = kin.base.rotation.mul_vec(first_moment(&kin.bodies)).cross(gravity);
    g.extend((0..3).map(|k| -kin.base.euler_rates.column(k).dot(torque)));
    let gravity_r = kin.base.rotation.tr_mul_vec(gravity);
    let n = kin.n_joints();
    // Joint j moves the links after it: bodies[j + 1..] (bodies[0] is the base).
    let (mut mass, mut moment) = (0.0, Vec3::<Sym>::zero());
    let mut arm = vec![Sym::zero(); n];
    for j in (0..n).rev() {
        let body = &kin.bodies[j + 1];
        mass += body.mass;
        moment = moment + body.com.scale(Sym::constant(body.mass));
        let (axis, origin) = (kin.axes[j], kin.origins[j]);
        arm[j] = match kin.joints[j] {
            JointKind::Revolute => -gravity_r.dot(axis.cross(moment - origin.scale(Sym::constant(mass)))),
            JointKind::Prismatic => -(Sym::constant(mass) * gravity_r.dot(axis)),
        };
    }
    g.extend(arm);
    g
}
