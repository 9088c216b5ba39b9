//! `A = L L^T` of a small symmetric positive definite matrix, the solves `L y = b`,
//! `L^T x = y` and the inverse `A^-1 = L^-T L^-1` (Golub and Van Loan, Alg. 4.2.1; no
//! pivoting is needed for a positive definite matrix): the one dense factorisation of the
//! controller (the damped inverse's 6 x 6 `J J^T + lambda^2 I`, the allocation's `G G^T`,
//! the navigation filter's innovation `S`, the momentum observer's `M`), the derivative
//! kernels' `M^-1` and the simulator's LQR. Fixed sizes let the compiler unroll it; the
//! slice forms serve sizes known only at run time. The numeric reference
//! (`skyarm_spec::reference`) keeps a factorisation of its own: it is the tests'
//! independent check of these.

// Index loops read like the sums they implement; `!(x > 0.0)` refuses NaN with the
// non-positive numbers.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

use crate::Real;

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

/// `A x_c = b_c` for each of `K` right-hand sides with one factor, each column's result
/// bit for bit [`solve`]'s (the same operations in the same order), the columns interleaved:
/// each substitution is a chain of divisions, and `K` independent chains keep the divider
/// busy where one waits on its latency.
pub fn solve_each<T: Real, const N: usize, const K: usize>(l: &[[T; N]; N], b: &[[T; N]; K]) -> [[T; N]; K] {
    if cfg!(target_arch = "arm") {
        // A Cortex-M's divider is not pipelined, so interleaving buys nothing there, and
        // unrolled it costs the firmware 15 KB of flash (qemu-test): one column at a time.
        return core::array::from_fn(|c| solve(l, b[c]));
    }
    let mut x = *b;
    for i in 0..N {
        for c in 0..K {
            let mut s = x[c][i];
            for k in 0..i {
                s -= l[i][k] * x[c][k];
            }
            x[c][i] = s / l[i][i];
        }
    }
    for i in (0..N).rev() {
        for c in 0..K {
            let mut s = x[c][i];
            for k in i + 1..N {
                s -= l[k][i] * x[c][k];
            }
            x[c][i] = s / l[i][i];
        }
    }
    x
}

/// `M^-1` of a symmetric positive definite `M` by Cholesky (`M = L L^T`, then
/// `M^-1 = L^-T L^-1`); `None` when a pivot is not positive and finite.
pub fn inverse<T: Real, const N: usize>(m: &[[T; N]; N]) -> Option<[[T; N]; N]> {
    // L and the reciprocals of its diagonal (one division per column: a division's latency
    // is that of a dozen multiplications, and each column waits on the last).
    let mut l = [[T::ZERO; N]; N];
    let mut reciprocal = [T::ZERO; N];
    for j in 0..N {
        let mut d = m[j][j];
        for k in 0..j {
            d -= l[j][k] * l[j][k];
        }
        // Written so that a NaN pivot fails too.
        if !(d > T::ZERO && d.is_finite()) {
            return None;
        }
        let ljj = d.sqrt();
        l[j][j] = ljj;
        reciprocal[j] = T::ONE / ljj;
        for i in j + 1..N {
            let mut s = m[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            l[i][j] = s * reciprocal[j];
        }
    }
    // L^-1, lower triangular, by forward substitution of the identity's columns.
    let mut li = [[T::ZERO; N]; N];
    for c in 0..N {
        li[c][c] = reciprocal[c];
        for i in c + 1..N {
            let mut s = T::ZERO;
            for k in c..i {
                s -= l[i][k] * li[k][c];
            }
            li[i][c] = s * reciprocal[i];
        }
    }
    // M^-1 = L^-T L^-1, symmetric: (M^-1)_ij = sum_{k >= max(i, j)} li[k][i] li[k][j].
    let mut inv = [[T::ZERO; N]; N];
    for i in 0..N {
        for j in 0..=i {
            let mut s = T::ZERO;
            for row in li.iter().skip(i) {
                s += row[i] * row[j];
            }
            inv[i][j] = s;
            inv[j][i] = s;
        }
    }
    Some(inv)
}

/// [`factor`] of the `n x n` row-major `a` in place (its lower triangle becomes `L`, the
/// upper is left as it was); `false` when a pivot is not positive and finite.
pub fn factor_slice<T: Real>(a: &mut [T], n: usize) -> bool {
    assert_eq!(a.len(), n * n, "an n x n matrix");
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if !(d > T::ZERO && d.is_finite()) {
            return false;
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
    true
}

/// `X` with `L L^T X = B` in place of the `n x c` row-major `b`, `l` from [`factor_slice`].
pub fn solve_slice<T: Real>(l: &[T], n: usize, b: &mut [T], c: usize) {
    assert!(l.len() == n * n && b.len() == n * c, "an n x n factor and an n x c right-hand side");
    for col in 0..c {
        for i in 0..n {
            let mut s = b[i * c + col];
            for k in 0..i {
                s -= l[i * n + k] * b[k * c + col];
            }
            b[i * c + col] = s / l[i * n + i];
        }
        for i in (0..n).rev() {
            let mut s = b[i * c + col];
            for k in i + 1..n {
                s -= l[k * n + i] * b[k * c + col];
            }
            b[i * c + col] = s / l[i * n + i];
        }
    }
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

    fn test_matrix() -> [[f64; 6]; 6] {
        let b_mat: [[f64; 6]; 6] = core::array::from_fn(|i| core::array::from_fn(|j| (((i * 7 + j * 3) % 11) as f64 - 5.0) / 5.0));
        core::array::from_fn(|i| {
            core::array::from_fn(|j| (0..6).map(|k| b_mat[i][k] * b_mat[j][k]).sum::<f64>() + f64::from(u8::from(i == j)))
        })
    }

    #[test]
    fn refuses_an_indefinite_matrix() {
        assert!(factor(&[[1.0, 2.0], [2.0, 1.0]]).is_none());
        assert!(factor(&[[f64::NAN, 0.0], [0.0, 1.0]]).is_none());
        assert!(inverse(&[[1.0, 2.0], [2.0, 1.0]]).is_none());
        assert!(!factor_slice(&mut [1.0, 2.0, 2.0, 1.0], 2));
    }

    /// `A A^-1 = I` to round-off (cond(A) < 100: 1e-13), and `A^-1` symmetric exactly (each
    /// entry is computed once and mirrored).
    #[test]
    fn the_inverse_inverts() {
        let a = test_matrix();
        let inv = inverse(&a).unwrap();
        for i in 0..6 {
            for j in 0..6 {
                let p: f64 = (0..6).map(|k| a[i][k] * inv[k][j]).sum();
                assert!((p - f64::from(u8::from(i == j))).abs() < 1e-13, "({i}, {j}): {p}");
                assert_eq!(inv[i][j], inv[j][i]);
            }
        }
    }

    /// The slice forms do the fixed forms' operations in the same order: equal bit for bit,
    /// for every column of a right-hand side.
    #[test]
    fn the_slice_forms_equal_the_fixed_ones() {
        let a = test_matrix();
        let l = factor(&a).unwrap();
        let mut flat: [f64; 36] = core::array::from_fn(|k| a[k / 6][k % 6]);
        assert!(factor_slice(&mut flat, 6));
        for i in 0..6 {
            for j in 0..=i {
                assert_eq!(flat[i * 6 + j], l[i][j]);
            }
        }
        let columns = [[1.0, -2.0, 0.5, 3.0, -1.0, 0.25], [0.0, 1.0, 0.0, -4.0, 2.0, 1.0]];
        let mut b: [f64; 12] = core::array::from_fn(|k| columns[k % 2][k / 2]);
        solve_slice(&flat, 6, &mut b, 2);
        for (c, column) in columns.iter().enumerate() {
            let x = solve(&l, *column);
            for i in 0..6 {
                assert_eq!(b[i * 2 + c], x[i], "column {c}, row {i}");
            }
        }
    }

    /// Several right-hand sides at once are each exactly the single solve.
    #[test]
    fn solving_each_column_equals_solving_one_at_a_time() {
        let l = factor(&test_matrix()).unwrap();
        let b: [[f64; 6]; 4] = core::array::from_fn(|c| core::array::from_fn(|i| (1.0 + i as f64 * 0.37 - c as f64).sin()));
        let each = solve_each(&l, &b);
        for c in 0..4 {
            assert_eq!(each[c].map(f64::to_bits), solve(&l, b[c]).map(f64::to_bits), "column {c}");
        }
    }
}
