//! The base's centre of mass off its frame, in the frame's coordinates: what moving the
//! base's mass `m` from the frame's origin to `c` (in R) adds to the inverse dynamics. Only
//! the base body moves, so only the base's six generalized forces change:
//!
//! `dF = m (alpha x Rc + omega x (omega x Rc))`
//! `dn = dI alpha + omega x (dI omega) + m Rc x (p_ddot - g)`,  `dI = R m (|c|^2 1 - c c^T) R^T`
//! `dtau = [dF; T(eta)^T dn]`,  `omega = T eta_dot`,  `alpha = T eta_ddot + T_dot eta_dot`
//!
//! (Newton-Euler of one body about a point of it that is not its centre of mass; the moment
//! `dn` is about the frame's origin, in W, and `T^T` maps it onto the Euler rates as
//! `G_w` does, docs/spec.md.) The rotors do not move with the mass, so in these coordinates
//! `G_w` is unchanged. A model whose base mass is at its frame's origin misses exactly this
//! wrench on a plant whose mass is not: in frame coordinates the base is heavier to turn by
//! `m |c|^2` and a translation turns it, which raises the loop gain of some self-motions to
//! several times the model's (`docs/simulation.md`).

use skyarm_model::Real;

use crate::geometry::{Vec3, base_rotation, cross, euler_rate_matrix, mul_vec, tr_mul_vec};

/// `T_dot(eta, eta_dot)` of `T(eta)` (geometry.rs).
fn euler_rate_matrix_dot<T: Real>(eta: [T; 3], rates: [T; 3]) -> [[T; 3]; 3] {
    let (st, ct, sp, cp) = (eta[1].sin(), eta[1].cos(), eta[2].sin(), eta[2].cos());
    let (dt, dp) = (rates[1], rates[2]);
    [[-sp * dp * ct - cp * st * dt, -cp * dp, T::ZERO], [cp * dp * ct - sp * st * dt, -sp * dp, T::ZERO], [-ct * dt, T::ZERO, T::ZERO]]
}

/// `dtau` above, for the base coordinates `q[..6]`, their rates and accelerations.
pub fn base_com_wrench<T: Real>(mass: T, com: Vec3<T>, gravity: Vec3<T>, q: &[T], qd: &[T], qdd: &[T]) -> [T; 6] {
    let eta = [q[3], q[4], q[5]];
    let rates = [qd[3], qd[4], qd[5]];
    let t = euler_rate_matrix(eta);
    let omega = mul_vec(&t, rates);
    let td = euler_rate_matrix_dot(eta, rates);
    let tdr = mul_vec(&td, rates);
    let alpha = mul_vec(&t, [qdd[3], qdd[4], qdd[5]]).map_add(tdr);
    let rc = mul_vec(&base_rotation(eta), com);
    let force = cross(alpha, rc).map_add(cross(omega, cross(omega, rc))).map(|x| mass * x);
    // dI x = m (|c|^2 x - (Rc)(Rc . x)): R (|c|^2 1 - c c^T) R^T = |Rc|^2 1 - Rc Rc^T.
    let c2 = rc[0] * rc[0] + rc[1] * rc[1] + rc[2] * rc[2];
    let inertia = |x: Vec3<T>| {
        let d = rc[0] * x[0] + rc[1] * x[1] + rc[2] * x[2];
        [0, 1, 2].map(|k| mass * (c2 * x[k] - rc[k] * d))
    };
    let relative = [0, 1, 2].map(|k| qdd[k] - gravity[k]);
    let moment = inertia(alpha).map_add(cross(omega, inertia(omega))).map_add(cross(rc, relative).map(|x| mass * x));
    let n = tr_mul_vec(&t, moment);
    [force[0], force[1], force[2], n[0], n[1], n[2]]
}

/// What the base's mass at `c_model + c` adds over the model's at `c_model`, at the
/// acceleration `qdd`: `W(c_model + c) - W(c_model)` (the wrench is quadratic in the offset,
/// so not `W(c)`).
pub fn offset_wrench<T: Real>(mass: T, model_com: Vec3<T>, com: Vec3<T>, gravity: Vec3<T>, q: &[T], qd: &[T], qdd: &[T]) -> [T; 6] {
    let total = core::array::from_fn(|k| model_com[k] + com[k]);
    let mut w = base_com_wrench(mass, total, gravity, q, qd, qdd);
    if model_com != [T::ZERO; 3] {
        let known = base_com_wrench(mass, model_com, gravity, q, qd, qdd);
        w.iter_mut().zip(known).for_each(|(t, d)| *t -= d);
    }
    w
}

trait Add3<T> {
    fn map_add(self, other: Self) -> Self;
}

impl<T: Real> Add3<T> for Vec3<T> {
    fn map_add(self, o: Self) -> Self {
        [self[0] + o[0], self[1] + o[1], self[2] + o[2]]
    }
}
