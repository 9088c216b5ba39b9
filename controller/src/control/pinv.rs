//! Damped Moore-Penrose inverse of the task Jacobian (paper eq. 11) from faer's
//! self-adjoint eigendecomposition of the Gram matrix `J J^T` (m x m, m = 6).
//!
//! With `J = U S V^T`, `J J^T = U S^2 U^T` and `J^+ = V diag(s_i / (s_i^2 + lambda^2)) U^T
//! = J^T U diag(1 / (s_i^2 + lambda^2)) U^T`: the same inverse as from a thin SVD of `J`, for
//! 60 % of the time (3.7 against 6.3 us for 6 x 10 on this project's machine), which is most
//! of a controller step. Squaring `J` squares its condition number, harmless here: damping
//! takes over at `s_min = 0.1`, where `s_min^2` is still 14 orders above round-off. Away from
//! singularities `lambda = 0` and this is the exact pseudo-inverse; as the smallest singular
//! value drops below `threshold` (pitch approaching +-90 deg, where `det A = cos theta`,
//! eq. 16) the damping grows smoothly to `lambda_max` (Nakamura and Hanafusa 1986;
//! Chiaverini 1997), trading exactness for bounded joint accelerations, and the caller
//! reports it.

use faer::{Mat, Side};

/// Settings of the damped inverse.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Damping {
    /// Below this smallest singular value, damping starts.
    pub threshold: f64,
    /// Damping at a singular value of zero.
    pub lambda_max: f64,
}

impl Default for Damping {
    fn default() -> Self {
        // J's smallest singular value is ~0.5 near hover and tends to |cos theta| x O(1):
        // damping starts at a pitch of about 84 deg.
        Damping { threshold: 0.1, lambda_max: 0.1 }
    }
}

/// The result: `J^+` (row-major `n x m`), the smallest singular value and the damping used.
#[derive(Clone, Debug)]
pub struct PseudoInverse {
    pub inverse: Vec<f64>,
    pub sigma_min: f64,
    pub lambda: f64,
}

/// The damped pseudo-inverse of the row-major `m x n` matrix `a` (`m <= n`), or `None`
/// when the input is not finite.
pub fn damped_pseudo_inverse(a: &[f64], m: usize, n: usize, damping: Damping) -> Option<PseudoInverse> {
    if a.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let gram = Mat::<f64>::from_fn(m, m, |i, j| (0..n).map(|k| a[i * n + k] * a[j * n + k]).sum());
    let eigen = gram.self_adjoint_eigen(Side::Lower).ok()?;
    let (u, s2) = (eigen.U(), eigen.S());
    // Eigenvalues come in nondecreasing order; round-off may leave the smallest just below 0.
    let sigma_min = s2[0].max(0.0).sqrt();
    if !sigma_min.is_finite() {
        return None;
    }
    let lambda =
        if sigma_min >= damping.threshold { 0.0 } else { damping.lambda_max * (1.0 - (sigma_min / damping.threshold).powi(2)).sqrt() };
    let scale: Vec<f64> = (0..m).map(|k| 1.0 / (s2[k].max(0.0) + lambda * lambda)).collect();
    if scale.iter().any(|x| !x.is_finite()) {
        return None;
    }
    // W = U diag(scale) U^T, then J^+ = J^T W.
    let mut w = vec![0.0; m * m];
    for i in 0..m {
        for j in 0..m {
            w[i * m + j] = (0..m).map(|k| u[(i, k)] * scale[k] * u[(j, k)]).sum();
        }
    }
    let mut inverse = vec![0.0; n * m];
    for r in 0..n {
        for c in 0..m {
            inverse[r * m + c] = (0..m).map(|i| a[i * n + r] * w[i * m + c]).sum();
        }
    }
    Some(PseudoInverse { inverse, sigma_min, lambda })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undamped_inverse_satisfies_the_penrose_conditions() {
        let (m, n) = (3, 5);
        let a: Vec<f64> = (0..m * n).map(|k| ((k * 7 % 11) as f64 - 5.0) / 3.0 + if k % 6 == 0 { 2.0 } else { 0.0 }).collect();
        let p = damped_pseudo_inverse(&a, m, n, Damping { threshold: 1e-9, lambda_max: 0.0 }).unwrap();
        // A A^+ = I (full row rank)
        for i in 0..m {
            for j in 0..m {
                let x: f64 = (0..n).map(|k| a[i * n + k] * p.inverse[k * m + j]).sum();
                assert!((x - if i == j { 1.0 } else { 0.0 }).abs() < 1e-13, "A A+ [{i}][{j}] = {x}");
            }
        }
        // A^+ A symmetric
        let pa = |i: usize, j: usize| (0..m).map(|k| p.inverse[i * m + k] * a[k * n + j]).sum::<f64>();
        for i in 0..n {
            for j in 0..n {
                assert!((pa(i, j) - pa(j, i)).abs() < 1e-13);
            }
        }
    }

    /// The same inverse as from faer's thin SVD of `J` (`V diag(s / (s^2 + lambda^2)) U^T`),
    /// undamped and damped, on random 6 x 10 matrices. The Gram route errs by about
    /// `eps s_max^2 / (s_i^2 + lambda^2)` relative: undamped `s_min >= 0.1` and `s_max < 4`
    /// give ~2e-13, damped `lambda^2` takes the place of a small `s_i^2` (~2e-13 again); 1e-11
    /// of the largest entry leaves room for the SVD's own round-off.
    #[test]
    fn matches_the_thin_svd_inverse() {
        let mut rng = skyarm_spec::sample::Rng::new(17);
        for case in 0..300 {
            let shrink = [1.0, 0.05, 1e-3][case % 3];
            let a: Vec<f64> = (0..60).map(|k| rng.range(-1.0, 1.0) * if k < 10 { shrink } else { 1.0 }).collect();
            let p = damped_pseudo_inverse(&a, 6, 10, Damping::default()).unwrap();
            let svd = Mat::<f64>::from_fn(6, 10, |i, j| a[i * 10 + j]).thin_svd().unwrap();
            let (u, sv, v) = (svd.U(), svd.S(), svd.V());
            assert!(sv[0] < 4.0);
            // sqrt of an eigenvalue: an error of eps s_max^2 in s_min^2 costs eps s_max^2 / s_min.
            assert!((p.sigma_min - sv[5]).abs() <= 1e-13 * sv[0] * sv[0] / sv[5], "case {case}: sigma_min {} vs {}", p.sigma_min, sv[5]);
            let l2 = p.lambda * p.lambda;
            let scale = p.inverse.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for r in 0..10 {
                for c in 0..6 {
                    let x: f64 = (0..6).map(|i| v[(r, i)] * sv[i] / (sv[i] * sv[i] + l2) * u[(c, i)]).sum();
                    assert!((x - p.inverse[r * 6 + c]).abs() <= 1e-11 * scale, "case {case} [{r}][{c}]: {x} vs {}", p.inverse[r * 6 + c]);
                }
            }
        }
    }

    #[test]
    fn damping_bounds_the_inverse_of_a_singular_matrix() {
        let a = [1.0, 0.0, 0.0, 0.0, 1e-12, 0.0];
        let p = damped_pseudo_inverse(&a, 2, 3, Damping::default()).unwrap();
        assert!(p.lambda > 0.09 && p.inverse.iter().all(|x| x.abs() <= 1.0 + 1e-12));
    }
}
