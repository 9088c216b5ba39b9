//! Coriolis and centrifugal forces by a symbolic floating-base recursive Newton-Euler
//! algorithm (Featherstone 2008, Sec. 9.3, in base coordinates). The base moves with
//! `nu = (omega_b, u)`; `c` does not depend on `p_dot` (see coriolis.rs), so `u = 0` and
//! the base's bias acceleration is `(d/dt omega_b, 0)` at `qdd = 0`. Outward:
//! `v_i = X_i v_p + S_i qd_i`, `a_i = X_i a_p + v_i x S_i qd_i`,
//! `f_i = I_i a_i + v_i x* I_i v_i`; inward: `f_p += X_i^T f_i`, `tau_i = S_i . f_i`; the base
//! wrench `(n, f)` in R gives `c_p = R_r f`, `c_eta = W^T n`.
//!
//! The same quantity as coriolis.rs by a recursive route: O(n) instead of O(n^2) products,
//! so fewer operations for longer arms. `derive` keeps whichever emits fewer.
//!
//! With the base accelerating at `-g` (`a_0 = (alpha_b, -R_r^T g_W)`, Featherstone's
//! gravity trick for spatial accelerations) the same pass gives `c + g` at once
//! ([`nonlinear_effects`]): every body's `m (a - g)` and the base wrench carry gravity.
//!
//! With the accelerations as inputs too (`a_0 += (W eta_ddot, R_r^T p_ddot)`,
//! `a_i += S_i qdd_i`) it is the whole inverse dynamics `M qdd + c + g`
//! ([`inverse_dynamics`], what the derivative kernels differentiate): `M qdd` does not
//! depend on the velocities, so `u = 0` stays exact.

use std::collections::HashMap;

use skyarm_spec::Model;
use skyarm_spec::linalg::{Scalar, Vec3};

use super::spatial::{Chain, Motion};
use super::{Kinematics, time_derivative};
use crate::sym::Sym;

pub fn coriolis(kin: &Kinematics, model: &Model) -> Vec<Sym> {
    recursion(kin, model, false, false)
}

/// `c + g` in one recursion.
pub fn nonlinear_effects(kin: &Kinematics, model: &Model) -> Vec<Sym> {
    recursion(kin, model, true, false)
}

/// `M(q) qdd + c(q, qd) + g(q)` in one recursion, `qdd` the acceleration leaves.
pub fn inverse_dynamics(kin: &Kinematics, model: &Model) -> Vec<Sym> {
    recursion(kin, model, true, true)
}

fn recursion(kin: &Kinematics, model: &Model, with_gravity: bool, accelerated: bool) -> Vec<Sym> {
    let n = model.joints.len();
    let chain = Chain::new(model);
    let omega_b = kin.body_rate();
    let mut memo = HashMap::new();
    let mut alpha_b = Vec3(omega_b.0.map(|x| time_derivative(x, &mut memo)));
    let base = &chain.base_inertia;
    let mut velocity = vec![Motion { w: omega_b, v: Vec3::zero() }];
    let mut base_linear = if with_gravity {
        kin.base.rotation.tr_mul_vec(Vec3::<Sym>::from_f64(model.gravity.0)).scale(Sym::constant(-1.0))
    } else {
        Vec3::zero()
    };
    let joint_acceleration = |i: usize| accelerated.then(|| Sym::acceleration(6 + i));
    if accelerated {
        let [x, y, z, phi, theta, psi] = [0, 1, 2, 3, 4, 5].map(Sym::acceleration);
        alpha_b = alpha_b + kin.base.body_rates.mul_vec(Vec3::new(phi, theta, psi));
        base_linear = base_linear + kin.base.rotation.tr_mul_vec(Vec3::new(x, y, z));
    }
    let mut acceleration = vec![Motion { w: alpha_b, v: base_linear }];
    let mut forces = vec![base.apply(acceleration[0]).add_force(velocity[0].cross_force(base.apply(velocity[0])))];
    for i in 0..n {
        let (x, s, inertia) = (&chain.transforms[i], chain.subspaces[i], &chain.inertias[i]);
        let vj = s.scale(kin.joint_velocity(i));
        let v = x.apply(velocity[i]).add(vj);
        let mut a = x.apply(acceleration[i]).add(v.cross_motion(vj));
        if let Some(qdd) = joint_acceleration(i) {
            a = a.add(s.scale(qdd));
        }
        forces.push(inertia.apply(a).add_force(v.cross_force(inertia.apply(v))));
        velocity.push(v);
        acceleration.push(a);
    }
    let mut tau = vec![Sym::zero(); n];
    for i in (0..n).rev() {
        tau[i] = chain.subspaces[i].dot(forces[i + 1]);
        let up = chain.transforms[i].transpose_apply(forces[i + 1]);
        forces[i] = forces[i].add_force(up);
    }
    let p = kin.base.rotation.mul_vec(forces[0].f);
    let eta = kin.base.body_rates.tr_mul_vec(forces[0].n);
    p.0.into_iter().chain(eta.0).chain(tau).collect()
}
