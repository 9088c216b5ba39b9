//! The rotor allocation matrix `G_w(eta)` (paper eq. 3-6, with the `T(eta)^T` of docs/spec.md):
//! column i is `[R_r k_f n_i; T(eta)^T R_r (k_f p_i x n_i + s_i k_d n_i)]`, so that the base's
//! generalized forces are `G_w u`.

use crate::linalg::{Mat3, Vec3};
use crate::model::Model;

use super::forward_dynamics::{NotPositiveDefinite, cholesky_solve};

/// `T(eta)` with `omega_r = T(eta) eta_dot` in W (docs/spec.md; `det T = cos theta`, eq. 16).
pub fn euler_rate_matrix(phi_theta_psi: [f64; 3]) -> Mat3<f64> {
    let [_, theta, psi] = phi_theta_psi;
    let (st, ct, sp, cp) = (theta.sin(), theta.cos(), psi.sin(), psi.cos());
    Mat3([[cp * ct, -sp, 0.0], [sp * ct, cp, 0.0], [-st, 0.0, 1.0]])
}

/// `R_r = Rz(psi) Ry(theta) Rx(phi)`.
pub fn base_rotation(eta: [f64; 3]) -> Mat3<f64> {
    Mat3::from_rpy(eta)
}

/// `G_w(eta)`, row-major `6 x nu`.
pub fn allocation(model: &Model, eta: [f64; 3], out: &mut [f64]) {
    let r = base_rotation(eta);
    let t = euler_rate_matrix(eta);
    let nu = model.nu();
    for i in 0..nu {
        let (f, m) = model.body_wrench_per_input(i);
        let force: Vec3<f64> = r.mul_vec(f);
        let moment = t.tr_mul_vec(r.mul_vec(m));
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
