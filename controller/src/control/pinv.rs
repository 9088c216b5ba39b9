//! Damped Moore-Penrose inverse of the task Jacobian (paper eq. 11) from faer's thin SVD.
//!
//! `J = U S V^T`, `J^+ = V diag(s_i / (s_i^2 + lambda^2)) U^T`. Away from singularities
//! `lambda = 0` and this is the exact pseudo-inverse; as the smallest singular value drops
//! below `threshold` (pitch approaching +-90 deg, where `det A = cos theta`, eq. 16) the
//! damping grows smoothly to `lambda_max` (Nakamura and Hanafusa 1986; Chiaverini 1997),
//! trading exactness for bounded joint accelerations, and the caller reports it.

use faer::Mat;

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
/// when the SVD fails (non-finite input).
pub fn damped_pseudo_inverse(a: &[f64], m: usize, n: usize, damping: Damping) -> Option<PseudoInverse> {
    let mat = Mat::<f64>::from_fn(m, n, |i, j| a[i * n + j]);
    let svd = mat.thin_svd().ok()?;
    let (u, s, v) = (svd.U(), svd.S(), svd.V());
    let k = m.min(n);
    let sigma_min = (0..k).map(|i| s[i]).fold(f64::INFINITY, f64::min);
    if !sigma_min.is_finite() {
        return None;
    }
    let lambda =
        if sigma_min >= damping.threshold { 0.0 } else { damping.lambda_max * (1.0 - (sigma_min / damping.threshold).powi(2)).sqrt() };
    let factors: Vec<f64> = (0..k).map(|i| s[i] / (s[i] * s[i] + lambda * lambda)).collect();
    let mut inverse = vec![0.0; n * m];
    for r in 0..n {
        for c in 0..m {
            inverse[r * m + c] = (0..k).map(|i| v[(r, i)] * factors[i] * u[(c, i)]).sum();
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

    #[test]
    fn damping_bounds_the_inverse_of_a_singular_matrix() {
        let a = [1.0, 0.0, 0.0, 0.0, 1e-12, 0.0];
        let p = damped_pseudo_inverse(&a, 2, 3, Damping::default()).unwrap();
        assert!(p.lambda > 0.09 && p.inverse.iter().all(|x| x.abs() <= 1.0 + 1e-12));
    }
}
