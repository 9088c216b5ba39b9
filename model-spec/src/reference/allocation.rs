//! The rotor allocation matrix `G_w(eta)` (paper eq. 3-6, with the `T(eta)^T` of docs/spec.md):
//! column i is `[R_r k_f n_i; T(eta)^T R_r (k_f p_i x n_i + s_i k_d n_i)]`, so that the base's
//! generalized forces are `G_w u`.

use crate::linalg::{Mat3, Vec3};
use crate::model::Model;

use super::dual::Real;
use super::forward_dynamics::{NotPositiveDefinite, cholesky_solve};

/// `T(eta)` with `omega_r = T(eta) eta_dot` in W (docs/spec.md; `det T = cos theta`, eq. 16).
pub fn euler_rate_matrix<T: Real>(phi_theta_psi: [T; 3]) -> Mat3<T> {
    let [_, theta, psi] = phi_theta_psi;
    let (st, ct, sp, cp) = (theta.sin(), theta.cos(), psi.sin(), psi.cos());
    let (o, z) = (T::one(), T::zero());
    Mat3([[cp * ct, -sp, z], [sp * ct, cp, z], [-st, z, o]])
}

/// `R_r = Rz(psi) Ry(theta) Rx(phi)`.
pub fn base_rotation<T: Real>(eta: [T; 3]) -> Mat3<T> {
    let r = |k: usize, a: T| Mat3::rotation(k, a.sin(), a.cos());
    r(2, eta[2]).mul_mat(r(1, eta[1])).mul_mat(r(0, eta[0]))
}

/// `G_w(eta)`, row-major `6 x nu` (over `f64`, or dual numbers for its derivative).
pub fn allocation<T: Real>(model: &Model, eta: [T; 3], out: &mut [T]) {
    let r = base_rotation(eta);
    let t = euler_rate_matrix(eta);
    let nu = model.nu();
    for i in 0..nu {
        let (f, m) = model.body_wrench_per_input(i);
        let force = r.mul_vec(Vec3::from_f64(f.0));
        let moment = t.tr_mul_vec(r.mul_vec(Vec3::from_f64(m.0)));
        for k in 0..3 {
            out[k * nu + i] = force.0[k];
            out[(k + 3) * nu + i] = moment.0[k];
        }
    }
}

/// The minimum-norm inputs `u = G^T (G G^T)^-1 w` with `G u = w` for the base's generalized
/// forces `w` (`G` row-major `6 x nu`; the inverse when `nu = 6`). Fails where `G` loses rank.
pub fn minimum_norm_inputs(gw: &[f64], nu: usize, wrench: &[f64]) -> Result<Vec<f64>, NotPositiveDefinite> {
    let mut gram = [0.0; 36];
    for r in 0..6 {
        for c in 0..6 {
            gram[r * 6 + c] = (0..nu).map(|k| gw[r * nu + k] * gw[c * nu + k]).sum();
        }
    }
    let mut y = [wrench[0], wrench[1], wrench[2], wrench[3], wrench[4], wrench[5]];
    cholesky_solve(&mut gram, 6, &mut y)?;
    Ok((0..nu).map(|k| (0..6).map(|r| gw[r * nu + k] * y[r]).sum()).collect())
}
