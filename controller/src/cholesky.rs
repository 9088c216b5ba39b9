//! `A = L L^T` of a small symmetric positive definite matrix of fixed size, and the solves
//! `L y = b`, `L^T x = y`: what the damped inverse (6 x 6 `J J^T + lambda^2 I`), the rotor
//! allocation (6 x 6 `G G^T`) and the navigation filter's innovation (6 x 6 `S`) need.
//! Fixed sizes let the compiler unroll it; no pivoting is needed for a positive definite
//! matrix (Golub and Van Loan, Alg. 4.2.1).

use skyarm_model::Real;

/// The lower factor `L` (the upper triangle left as zeros), or `None` when a pivot is not
/// positive (the matrix is not positive definite, or not finite).
pub fn factor<T: Real, const N: usize>(a: &[[T; N]; N]) -> Option<[[T; N]; N]> {
    let mut l = [[T::ZERO; N]; N];
    for j in 0..N {
        let mut d = a[j][j];
        for k in 0..j {
            d -= l[j][k] * l[j][k];
        }
        if !(d > T::ZERO) || !d.is_finite() {
            return None;
        }
        let d = d.sqrt();
        l[j][j] = d;
        for i in j + 1..N {
            let mut s = a[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            l[i][j] = s / d;
        }
    }
    Some(l)
}

/// `x` with `L L^T x = b`.
pub fn solve<T: Real, const N: usize>(l: &[[T; N]; N], b: [T; N]) -> [T; N] {
    backward(l, forward(l, b))
}

/// `y` with `L y = b` (whitening: `|y|^2 = b^T A^-1 b`).
pub fn forward<T: Real, const N: usize>(l: &[[T; N]; N], b: [T; N]) -> [T; N] {
    let mut y = b;
    for i in 0..N {
        let mut s = y[i];
        for k in 0..i {
            s -= l[i][k] * y[k];
        }
        y[i] = s / l[i][i];
    }
    y
}

/// `x` with `L^T x = y`.
pub fn backward<T: Real, const N: usize>(l: &[[T; N]; N], y: [T; N]) -> [T; N] {
    let mut x = y;
    for i in (0..N).rev() {
        let mut s = x[i];
        for k in i + 1..N {
            s -= l[k][i] * x[k];
        }
        x[i] = s / l[i][i];
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `A x = b` for `A = B B^T + I` of a fixed pseudo-random `B`: cond(A) < 100 here, so the
    /// residual is round-off, 1e-13 of `|b|`.
    #[test]
    fn solves_a_positive_definite_system() {
        let b_mat: [[f64; 6]; 6] = core::array::from_fn(|i| core::array::from_fn(|j| (((i * 7 + j * 3) % 11) as f64 - 5.0) / 5.0));
        let a: [[f64; 6]; 6] = core::array::from_fn(|i| {
            core::array::from_fn(|j| (0..6).map(|k| b_mat[i][k] * b_mat[j][k]).sum::<f64>() + f64::from(u8::from(i == j)))
        });
        let b = [1.0, -2.0, 0.5, 3.0, -1.0, 0.25];
        let x = solve(&factor(&a).unwrap(), b);
        for i in 0..6 {
            let r: f64 = (0..6).map(|k| a[i][k] * x[k]).sum::<f64>() - b[i];
            assert!(r.abs() < 1e-13 * 3.0, "row {i}: residual {r}");
        }
    }

    #[test]
    fn refuses_an_indefinite_matrix() {
        assert!(factor(&[[1.0, 2.0], [2.0, 1.0]]).is_none());
        assert!(factor(&[[f64::NAN, 0.0], [0.0, 1.0]]).is_none());
    }
}
