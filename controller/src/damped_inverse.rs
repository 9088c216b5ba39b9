//! The damped least-squares inverse of the task Jacobian (paper eq. 11; Nakamura and
//! Hanafusa 1986, Wampler 1986, Chiaverini 1997):
//!
//! `J^# r = J^T (J J^T + lambda^2 I)^-1 r`,
//!
//! from a Cholesky factorisation of the 6 x 6 Gram matrix. With `J = U S V^T` this is
//! `V diag(s_i / (s_i^2 + lambda^2)) U^T r`: at `lambda = 0` the Moore-Penrose inverse of a
//! full-row-rank `J`, and as the smallest singular value `s_min` drops below `threshold`
//! (pitch approaching +-90 deg, where `det T = cos theta`, eq. 16) `lambda` grows smoothly to
//! `lambda_max`, `lambda^2 = lambda_max^2 (1 - (s_min / threshold)^2)`, trading exactness for
//! bounded joint accelerations.
//!
//! `s_min` comes from inverse iteration with the same factor (`x <- (J J^T)^-1 x`, then the
//! Rayleigh quotient `x^T J J^T x`), warm-started from the previous step's vector: a few
//! triangular solves instead of an eigendecomposition. The Rayleigh quotient is never below
//! `s_min^2`, and the iteration converges at the rate `s_1^2 / s_2^2`, fastest exactly near a
//! singularity, where `s_min` matters. Squaring `J` squares its condition number, harmless
//! here: damping takes over at `s_min = 0.1`, where `s_min^2` is 14 orders above f64
//! round-off and 5 above f32's.

use skyarm_model::Real;

use skyarm_model::cholesky;

/// Settings of the damped inverse.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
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

impl Damping {
    /// `(threshold, lambda_max)` in the law's precision.
    pub fn coefficients<T: Real>(&self) -> (T, T) {
        (T::from_f64(self.threshold), T::from_f64(self.lambda_max))
    }
}

/// Inverse-iteration steps per call (warm-started; see the module comment).
const ITERATIONS: usize = 3;

/// `J J^T + lambda^2 I` factored, with the `s_min` estimate and the `lambda` it gave.
#[derive(Clone, Copy, Debug)]
pub struct DampedInverse<T> {
    factor: [[T; 6]; 6],
    pub sigma_min: T,
    pub lambda: T,
}

/// `J J^T` of six rows (the damped inverse's, and `G G^T` of the allocation's minimum-norm
/// inverse): the lower triangle, mirrored.
pub(crate) fn gram<T: Real, const N: usize>(j: &[[T; N]; 6]) -> [[T; 6]; 6] {
    let mut g = [[T::ZERO; 6]; 6];
    for r in 0..6 {
        for c in 0..=r {
            let mut s = T::ZERO;
            for k in 0..N {
                s += j[r][k] * j[c][k];
            }
            g[r][c] = s;
            g[c][r] = s;
        }
    }
    g
}

/// The smallest eigenvalue of `g = L L^T` by inverse iteration from `guess` (updated).
fn smallest_eigenvalue<T: Real>(g: &[[T; 6]; 6], l: &[[T; 6]; 6], guess: &mut [T; 6]) -> T {
    let normalise = |x: [T; 6]| -> Option<[T; 6]> {
        let n = x.iter().fold(T::ZERO, |s, v| s + *v * *v).sqrt();
        (n > T::ZERO && n.is_finite()).then(|| x.map(|v| v / n))
    };
    let mut x = normalise(*guess).unwrap_or([T::from_f64(0.408_248_290_463_863_1); 6]);
    for _ in 0..ITERATIONS {
        match normalise(cholesky::solve(l, x)) {
            Some(y) => x = y,
            None => break,
        }
    }
    *guess = x;
    let mut rayleigh = T::ZERO;
    for r in 0..6 {
        for c in 0..6 {
            rayleigh += x[r] * g[r][c] * x[c];
        }
    }
    rayleigh.max(T::ZERO)
}

/// The damped inverse of `j` (6 x N), or `None` when `j` is not finite. `guess` carries the
/// inverse iteration's vector from one call to the next.
pub fn damped_inverse<T: Real, const N: usize>(
    j: &[[T; N]; 6],
    (threshold, lambda_max): (T, T),
    guess: &mut [T; 6],
) -> Option<DampedInverse<T>> {
    if j.iter().flatten().any(|x| !x.is_finite()) {
        return None;
    }
    let g = gram(j);
    let undamped = cholesky::factor(&g);
    let sigma_min = match &undamped {
        Some(l) => smallest_eigenvalue(&g, l, guess).sqrt(),
        None => T::ZERO, // rank-deficient to round-off
    };
    if sigma_min >= threshold {
        // No damping: `J J^T` itself, already factored.
        return undamped.map(|factor| DampedInverse { factor, sigma_min, lambda: T::ZERO });
    }
    let ratio = sigma_min / threshold;
    let lambda = lambda_max * (T::ONE - ratio * ratio).sqrt();
    let mut damped = g;
    for (k, row) in damped.iter_mut().enumerate() {
        row[k] += lambda * lambda;
    }
    let factor = cholesky::factor(&damped)?;
    Some(DampedInverse { factor, sigma_min, lambda })
}

impl<T: Real> DampedInverse<T> {
    /// `J^# r = J^T (J J^T + lambda^2 I)^-1 r`.
    pub fn apply<const N: usize>(&self, j: &[[T; N]; 6], r: [T; 6]) -> [T; N] {
        let y = cholesky::solve(&self.factor, r);
        core::array::from_fn(|k| {
            let mut s = T::ZERO;
            for (row, yr) in j.iter().zip(&y) {
                s += row[k] * *yr;
            }
            s
        })
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use faer::Mat;

    fn random(seed: u64, shrink: f64) -> [[f64; 10]; 6] {
        let mut state = seed;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        core::array::from_fn(|i| core::array::from_fn(|_| next() * if i == 0 { shrink } else { 1.0 }))
    }

    /// Against faer's thin SVD of `J` (`V diag(s / (s^2 + lambda^2)) U^T`), undamped and
    /// damped, on random 6 x 10 matrices with one row shrunk to reach the damped range.
    /// - The estimate of `s_min` is a Rayleigh quotient: never below `s_1` (to round-off), and
    ///   where `s_1 < s_2 / 2` the three warm-started steps (one call warms up) leave
    ///   `(s_1/s_2)^12 < 3e-4` of the next direction, so it is within 1e-6 relative of `s_1`.
    /// - The inverse, applied to a vector, equals the SVD's with the same `lambda` to
    ///   `eps s_max^2 / (s_min^2 + lambda^2)` relative, ~2e-13 here; 1e-11 of the largest
    ///   entry leaves room for the SVD's own round-off.
    #[test]
    fn matches_the_thin_svd_inverse() {
        for case in 0..300u64 {
            let shrink = [1.0, 0.05, 1e-3][case as usize % 3];
            let j = random(case + 1, shrink);
            let mut guess = [0.0; 6];
            let _ = damped_inverse(&j, Damping::default().coefficients(), &mut guess).unwrap();
            let p = damped_inverse(&j, Damping::default().coefficients(), &mut guess).unwrap();
            let svd = Mat::<f64>::from_fn(6, 10, |r, c| j[r][c]).thin_svd().unwrap();
            let (u, sv, v) = (svd.U(), svd.S(), svd.V());
            let (s1, s2) = (sv[5], sv[4]);
            assert!(p.sigma_min >= s1 * (1.0 - 1e-9) - 1e-12, "case {case}: estimate {} below s_min {s1}", p.sigma_min);
            if s1 < 0.5 * s2 {
                assert!((p.sigma_min - s1).abs() <= 1e-6 * s1 + 1e-12, "case {case}: estimate {} vs s_min {s1}", p.sigma_min);
            }
            let l2 = p.lambda * p.lambda;
            let r = [0.3, -1.0, 0.7, 0.2, -0.4, 1.1];
            let got = p.apply(&j, r);
            let want: std::vec::Vec<f64> = (0..10)
                .map(|k| (0..6).map(|i| v[(k, i)] * sv[i] / (sv[i] * sv[i] + l2) * (0..6).map(|c| u[(c, i)] * r[c]).sum::<f64>()).sum())
                .collect();
            let scale = want.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for k in 0..10 {
                assert!((got[k] - want[k]).abs() <= 1e-11 * scale, "case {case} [{k}]: {} vs {}", got[k], want[k]);
            }
        }
    }

    #[test]
    fn damping_bounds_the_inverse_of_a_singular_matrix() {
        let mut j = [[0.0; 10]; 6];
        for (k, row) in j.iter_mut().enumerate() {
            row[k] = if k == 0 { 1e-12 } else { 1.0 };
        }
        let p = damped_inverse(&j, Damping::default().coefficients(), &mut [0.0; 6]).unwrap();
        assert!(p.lambda > 0.09, "lambda {}", p.lambda);
        let x = p.apply(&j, [1.0; 6]);
        assert!(x.iter().all(|v| v.abs() <= 1.0 + 1e-12), "{x:?}");
    }

    #[test]
    fn refuses_a_non_finite_jacobian() {
        let mut j = random(3, 1.0);
        j[2][7] = f64::NAN;
        assert!(damped_inverse(&j, Damping::default().coefficients(), &mut [0.0; 6]).is_none());
    }
}
