//! Derivatives of the inverse and forward dynamics (docs/spec.md, "Derivatives"):
//!
//! `tau = M(q) qdd + c(q, qd) + g(q) + D qd`:  `dtau_dq`, `dtau_dqd`, by RNEA on dual numbers
//! (`dual.rs`), one pass per coordinate seeded with `eps`;
//!
//! `qdd = M^-1 (B(q) w - c - g - D qd)`, `B = [[G_w(eta), 0], [0, I]]`, `w = [u; tau_m]`:
//! differentiating `tau(q, qd, qdd(q, qd, w)) = B(q) w` gives
//! `dqdd_dq = M^-1 (d(B w)/dq - dtau_dq)`, `dqdd_dqd = -M^-1 dtau_dqd` (both `dtau` at
//! `qdd = qdd_fd`) and `dqdd_dw = M^-1 B`, with `d(B w)/dq` the turn of the thrust with the
//! attitude (`G_w` on dual numbers). The same identity as Carpentier and Mansard (RSS 2018,
//! eq. 9), here with exact forward-mode partials instead of their analytic recursions; nothing
//! is differenced, so these are the independent check of generated derivative kernels.

use super::dual::Dual;
use super::forward_dynamics::{NotPositiveDefinite, cholesky_solve};
use super::rnea::Passes;
use super::spatial::{Force, Motion, Transform};
use super::{Reference, allocation};
use crate::linalg::Scalar;

/// `dtau_dq`, `dtau_dqd`, row-major `nq x nq`: entry `[i][k]` is `d tau_i / d x_k`.
#[derive(Clone, Debug, PartialEq)]
pub struct InverseDynamicsDerivatives {
    pub dtau_dq: Vec<f64>,
    pub dtau_dqd: Vec<f64>,
}

/// `qdd` and its partials, row-major: `dqdd_dq`, `dqdd_dqd` `nq x nq`, `dqdd_dw` `nq x (nu + n)`.
#[derive(Clone, Debug, PartialEq)]
pub struct ForwardDynamicsDerivatives {
    pub qdd: Vec<f64>,
    pub dqdd_dq: Vec<f64>,
    pub dqdd_dqd: Vec<f64>,
    pub dqdd_dw: Vec<f64>,
}

/// `x = [q; qd]`, `xdot = f(x, w)`: `A = df/dx` (`2nq x 2nq`), `B = df/dw` (`2nq x (nu + n)`).
#[derive(Clone, Debug, PartialEq)]
pub struct Linearization {
    pub a: Vec<f64>,
    pub b: Vec<f64>,
}

fn seeded(x: &[f64], k: Option<usize>) -> Vec<Dual> {
    x.iter().enumerate().map(|(i, &v)| if Some(i) == k { Dual::variable(v) } else { Dual::constant(v) }).collect()
}

impl Reference {
    /// `tau = RNEA(q, qd, qdd)` on dual numbers (gravity on, damping not included).
    fn newton_euler_dual(&self, q: &[Dual], qd: &[Dual], qdd: &[Dual]) -> Vec<Dual> {
        let links = &self.chain.links;
        let n = links.len();
        let xup: Vec<Transform<Dual>> = (0..n).map(|i| Transform::from_pose(self.chain.joint_pose(i, q[links[i].coordinate]))).collect();
        let (mut velocity, mut acceleration, mut force) = (vec![Motion::zero(); n], vec![Motion::zero(); n], vec![Force::zero(); n]);
        let mut tau = vec![Dual::zero(); n];
        let passes = Passes { xup: &xup, velocity: &mut velocity, acceleration: &mut acceleration, force: &mut force };
        passes.run(links, self.chain.model.gravity, qd, qdd, &mut tau);
        tau
    }

    /// Partials of `tau = M qdd + c + g + D qd` at `(q, qd, qdd)`.
    pub fn inverse_dynamics_derivatives(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> InverseDynamicsDerivatives {
        let nq = self.nq();
        let (mut dtau_dq, mut dtau_dqd) = (vec![0.0; nq * nq], vec![0.0; nq * nq]);
        for k in 0..nq {
            let by_q = self.newton_euler_dual(&seeded(q, Some(k)), &seeded(qd, None), &seeded(qdd, None));
            let by_qd = self.newton_euler_dual(&seeded(q, None), &seeded(qd, Some(k)), &seeded(qdd, None));
            for i in 0..nq {
                dtau_dq[i * nq + k] = by_q[i].du;
                dtau_dqd[i * nq + k] = by_qd[i].du;
            }
        }
        for (k, d) in self.chain.model.damping().into_iter().enumerate() {
            dtau_dqd[k * nq + k] += d;
        }
        InverseDynamicsDerivatives { dtau_dq, dtau_dqd }
    }

    /// `B(q)`, row-major `nq x (nu + n)`.
    fn input_matrix(&self, q: &[f64]) -> Vec<f64> {
        let (nq, nu) = (self.nq(), self.model().nu());
        let cols = nu + nq - 6;
        let mut gw = vec![0.0; 6 * nu];
        allocation(self.model(), [q[3], q[4], q[5]], &mut gw);
        let mut b = vec![0.0; nq * cols];
        for r in 0..6 {
            b[r * cols..r * cols + nu].copy_from_slice(&gw[r * nu..(r + 1) * nu]);
        }
        for j in 0..nq - 6 {
            b[(6 + j) * cols + nu + j] = 1.0;
        }
        b
    }

    /// `qdd = M^-1 (B w - c - g - D qd)` and its partials at `(q, qd, w)`.
    pub fn forward_dynamics_derivatives(
        &mut self,
        q: &[f64],
        qd: &[f64],
        w: &[f64],
    ) -> Result<ForwardDynamicsDerivatives, NotPositiveDefinite> {
        let (nq, nu) = (self.nq(), self.model().nu());
        let cols = nu + nq - 6;
        let b = self.input_matrix(q);
        let tau: Vec<f64> = (0..nq).map(|r| (0..cols).map(|c| b[r * cols + c] * w[c]).sum()).collect();
        let qdd = self.forward_dynamics(q, qd, &tau)?;
        let d = self.inverse_dynamics_derivatives(q, qd, &qdd);
        // d(B w)/dq: only the attitude moves G_w (columns 3..6, rows 0..6).
        let mut rhs_q: Vec<f64> = d.dtau_dq.iter().map(|x| -x).collect();
        for k in 3..6 {
            let eta = seeded(&q[3..6], Some(k - 3));
            let mut gw = vec![Dual::zero(); 6 * nu];
            allocation(self.model(), [eta[0], eta[1], eta[2]], &mut gw);
            for r in 0..6 {
                rhs_q[r * nq + k] += (0..nu).map(|i| gw[r * nu + i].du * w[i]).sum::<f64>();
            }
        }
        let m = self.mass_matrix(q);
        let dqdd_dq = solve_columns(&m, &rhs_q, nq)?;
        let minus_dqd: Vec<f64> = d.dtau_dqd.iter().map(|x| -x).collect();
        let dqdd_dqd = solve_columns(&m, &minus_dqd, nq)?;
        let dqdd_dw = solve_columns(&m, &b, cols)?;
        Ok(ForwardDynamicsDerivatives { qdd, dqdd_dq, dqdd_dqd, dqdd_dw })
    }

    /// The continuous-time linearization of `xdot = [qd; qdd(q, qd, w)]` at `(q, qd, w)`.
    pub fn linearize(&mut self, q: &[f64], qd: &[f64], w: &[f64]) -> Result<Linearization, NotPositiveDefinite> {
        let nq = self.nq();
        let cols = w.len();
        let f = self.forward_dynamics_derivatives(q, qd, w)?;
        let n = 2 * nq;
        let mut a = vec![0.0; n * n];
        let mut b = vec![0.0; n * cols];
        for i in 0..nq {
            a[i * n + nq + i] = 1.0;
            for k in 0..nq {
                a[(nq + i) * n + k] = f.dqdd_dq[i * nq + k];
                a[(nq + i) * n + nq + k] = f.dqdd_dqd[i * nq + k];
            }
            b[(nq + i) * cols..(nq + i + 1) * cols].copy_from_slice(&f.dqdd_dw[i * cols..(i + 1) * cols]);
        }
        Ok(Linearization { a, b })
    }
}

/// `M^-1 X` for the `cols` columns of row-major `x` (`nq x cols`), `m` row-major `nq x nq`.
fn solve_columns(m: &[f64], x: &[f64], cols: usize) -> Result<Vec<f64>, NotPositiveDefinite> {
    let nq = x.len() / cols;
    let mut out = vec![0.0; nq * cols];
    for c in 0..cols {
        let mut column: Vec<f64> = (0..nq).map(|r| x[r * cols + c]).collect();
        cholesky_solve(&mut m.to_vec(), nq, &mut column)?;
        for r in 0..nq {
            out[r * cols + c] = column[r];
        }
    }
    Ok(out)
}
