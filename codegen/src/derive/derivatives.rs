//! The partial derivatives of the inverse dynamics (docs/spec.md, "Derivatives"),
//!
//! `tau(q, qd, qdd) = M(q) qdd + c(q, qd) + g(q) + D qd`,
//! `dtau_dq[i][k] = d tau_i / d q_k`, `dtau_dqd[i][k] = d tau_i / d qd_k`,
//!
//! by forward-mode differentiation of a closed form of `tau` (one pass per coordinate,
//! sharing every node the passes have in common), and `dG_w / d eta_j`, the turn of the
//! thrust with the attitude that the forward dynamics' derivatives add. Two closed forms of
//! `tau` are differentiated and the one whose derivatives emit fewer operations is kept:
//! the accelerated recursion (newton_euler.rs, O(n) per pass) and `M qdd + (c + g)` from the
//! kernels `derive` chose (cheaper for short arms, whose `M` is small). `D` is a constant
//! diagonal, added to `dtau_dqd` last.

use std::collections::HashMap;

use skyarm_spec::Model;
use skyarm_spec::linalg::Scalar;

use super::{Kinematics, fewest_operations, newton_euler, partial, partial_velocity};
use crate::sym::Sym;

/// `(dtau_dq, dtau_dqd)`, each row-major `nq x nq`. `mass_matrix` (row-major) and
/// `nonlinear_effects` are the derivations of M and `c + g` chosen for their own kernels.
pub fn rnea_derivatives(kin: &Kinematics, model: &Model, mass_matrix: &[Sym], nonlinear_effects: &[Sym]) -> (Vec<Sym>, Vec<Sym>) {
    let nq = model.nq();
    let recursive = newton_euler::inverse_dynamics(kin, model);
    let composed: Vec<Sym> =
        (0..nq).map(|i| (0..nq).fold(nonlinear_effects[i], |acc, j| acc + mass_matrix[i * nq + j] * Sym::acceleration(j))).collect();
    let by_position = |tau: &[Sym]| jacobian(tau, nq, partial);
    let by_velocity = |tau: &[Sym]| jacobian(tau, nq, partial_velocity);
    let dtau_dq = fewest_operations(by_position(&recursive), by_position(&composed));
    let mut dtau_dqd = fewest_operations(by_velocity(&recursive), by_velocity(&composed));
    for (k, d) in model.damping().into_iter().enumerate() {
        dtau_dqd[k * nq + k] = dtau_dqd[k * nq + k] + Sym::constant(d);
    }
    (dtau_dq, dtau_dqd)
}

/// `d e_i / d x_k` for every entry of `e`, row-major `len x nq`, one shared pass per `k`.
fn jacobian(e: &[Sym], nq: usize, by: fn(Sym, usize, &mut HashMap<crate::expr::Id, crate::expr::Id>) -> Sym) -> Vec<Sym> {
    let mut d = vec![Sym(crate::expr::Id(0)); e.len() * nq];
    for k in 0..nq {
        let mut memo = HashMap::new();
        for (i, &x) in e.iter().enumerate() {
            d[i * nq + k] = by(x, k, &mut memo);
        }
    }
    d
}

/// `dG_w / d eta_j` for `j = 0, 1, 2` (`phi, theta, psi`), stacked: row `6 j + r` of the
/// `18 x nu` result is row `r` of `dG_w / d eta_j`. `allocation` is `G_w`, row-major `6 x nu`.
pub fn allocation_derivative(allocation: &[Sym], nu: usize) -> Vec<Sym> {
    let mut d = Vec::with_capacity(18 * nu);
    for j in 0..3 {
        let mut memo = HashMap::new();
        d.extend(allocation.iter().map(|&x| partial(x, 3 + j, &mut memo)));
    }
    d
}
