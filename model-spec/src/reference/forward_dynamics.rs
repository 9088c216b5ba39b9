//! Forward dynamics for the simulator: `M(q) qdd = tau - c(q, qd) - d(qd) - g(q)` (eq. 1),
//! solved by Cholesky factorisation `M = L L^T` (M is symmetric positive definite).

use super::Reference;

/// The inertia matrix was not positive definite at this state (a broken model or a
/// non-finite state); the simulator reports it instead of integrating garbage.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("the inertia matrix is not positive definite (pivot {pivot} is {value:e})")]
pub struct NotPositiveDefinite {
    pub pivot: usize,
    pub value: f64,
}

impl Reference {
    /// `qdd` from `tau` at `(q, qd)`, including the viscous damping of the spec.
    pub fn forward_dynamics_into(&mut self, qdd: &mut [f64], q: &[f64], qd: &[f64], tau: &[f64]) -> Result<(), NotPositiveDefinite> {
        let n = self.nq();
        let mut m = std::mem::take(&mut self.workspace.mass_matrix);
        self.mass_matrix_into(&mut m, q);
        let mut bias = std::mem::take(&mut self.workspace.bias);
        self.bias_into(&mut bias, q, qd);
        for (k, b) in bias.iter_mut().enumerate() {
            let damping = if k < 6 { self.chain.model.base_damping[k] } else { self.chain.model.joints[k - 6].damping };
            qdd[k] = tau[k] - *b - damping * qd[k];
        }
        let result = cholesky_solve(&mut m, n, qdd);
        self.workspace.mass_matrix = m;
        self.workspace.bias = bias;
        result
    }

    pub fn forward_dynamics(&mut self, q: &[f64], qd: &[f64], tau: &[f64]) -> Result<Vec<f64>, NotPositiveDefinite> {
        let mut qdd = vec![0.0; self.nq()];
        self.forward_dynamics_into(&mut qdd, q, qd, tau)?;
        Ok(qdd)
    }
}

/// Solves `A x = b` in place (`b` becomes `x`) for symmetric positive definite `A`
/// (row-major `n x n`, overwritten by its Cholesky factor).
pub fn cholesky_solve(a: &mut [f64], n: usize, b: &mut [f64]) -> Result<(), NotPositiveDefinite> {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if !(d > 0.0) {
            return Err(NotPositiveDefinite { pivot: j, value: d });
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i * n + k] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[k * n + i] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    Ok(())
}
