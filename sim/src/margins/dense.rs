//! Dense linear algebra for the linearisation: `A x = b` by Gaussian elimination with
//! partial pivoting, and an eigenvector of a known eigenvalue `lambda` by inverse iteration,
//! `(A - mu I) v_{k+1} = v_k / |v_k|` with `mu` a hair off `lambda` (complex arithmetic:
//! oscillatory modes have complex eigenvectors).

// Index loops read like the elimination as written; iterators over two rows would not.
#![allow(clippy::needless_range_loop)]

use core::ops::{Add, Div, Mul, Sub};

/// A complex number, enough for an elimination.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Complex(pub f64, pub f64);

impl Complex {
    pub fn norm(self) -> f64 {
        self.0.hypot(self.1)
    }
}
impl Add for Complex {
    type Output = Complex;
    fn add(self, o: Complex) -> Complex {
        Complex(self.0 + o.0, self.1 + o.1)
    }
}
impl Sub for Complex {
    type Output = Complex;
    fn sub(self, o: Complex) -> Complex {
        Complex(self.0 - o.0, self.1 - o.1)
    }
}
impl Mul for Complex {
    type Output = Complex;
    fn mul(self, o: Complex) -> Complex {
        Complex(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
}
impl Div for Complex {
    type Output = Complex;
    fn div(self, o: Complex) -> Complex {
        let d = o.0 * o.0 + o.1 * o.1;
        Complex((self.0 * o.0 + self.1 * o.1) / d, (self.1 * o.0 - self.0 * o.1) / d)
    }
}

/// The numbers an elimination needs.
trait Field: Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Default {
    fn magnitude(self) -> f64;
}
impl Field for f64 {
    fn magnitude(self) -> f64 {
        self.abs()
    }
}
impl Field for Complex {
    fn magnitude(self) -> f64 {
        self.norm()
    }
}

/// `x` with `A x = b` (`a` row-major `n x n`), or `None` when a pivot is zero or not finite.
fn eliminate<T: Field>(mut m: Vec<Vec<T>>, mut b: Vec<T>) -> Option<Vec<T>> {
    let n = b.len();
    for col in 0..n {
        let pivot = (col..n).max_by(|&i, &j| m[i][col].magnitude().total_cmp(&m[j][col].magnitude()))?;
        let p = m[pivot][col].magnitude();
        if p == 0.0 || !p.is_finite() {
            return None;
        }
        m.swap(col, pivot);
        b.swap(col, pivot);
        for row in col + 1..n {
            let factor = m[row][col] / m[col][col];
            for k in col..n {
                m[row][k] = m[row][k] - factor * m[col][k];
            }
            b[row] = b[row] - factor * b[col];
        }
    }
    let mut x = vec![T::default(); n];
    for i in (0..n).rev() {
        let s = (i + 1..n).fold(T::default(), |s, k| s + m[i][k] * x[k]);
        x[i] = (b[i] - s) / m[i][i];
    }
    Some(x)
}

/// `det(M)` by elimination with partial pivoting (for tests of eigenvalues).
#[cfg(test)]
pub(super) fn determinant(mut m: Vec<Vec<Complex>>) -> Complex {
    let n = m.len();
    let mut det = Complex(1.0, 0.0);
    for col in 0..n {
        let pivot = (col..n).max_by(|&i, &j| m[i][col].norm().total_cmp(&m[j][col].norm())).unwrap_or(col);
        if m[pivot][col].norm() == 0.0 {
            return Complex(0.0, 0.0);
        }
        if pivot != col {
            m.swap(col, pivot);
            det = Complex(0.0, 0.0) - det;
        }
        det = det * m[col][col];
        for row in col + 1..n {
            let factor = m[row][col] / m[col][col];
            for k in col..n {
                let sub = factor * m[col][k];
                m[row][k] = m[row][k] - sub;
            }
        }
    }
    det
}

/// `x` with `A x = b` for the row-major `n x n` matrix `a`, or `None` for a singular `A`.
pub fn solve(a: &[f64], n: usize, b: &[f64]) -> Option<Vec<f64>> {
    eliminate((0..n).map(|i| a[i * n..(i + 1) * n].to_vec()).collect(), b.to_vec())
}

/// A unit eigenvector of the row-major `n x n` matrix `a` for its eigenvalue `lambda`
/// (three inverse iterations from a vector of ones; `mu = lambda (1 + 1e-9)` keeps
/// `A - mu I` invertible and the iteration converges at `|mu - lambda| / |lambda' - mu|`
/// per step, `lambda'` the next-nearest eigenvalue).
pub fn eigenvector(a: &[f64], n: usize, lambda: Complex) -> Option<Vec<Complex>> {
    let mu = lambda * Complex(1.0 + 1e-9, 0.0) + Complex(1e-12, 1e-12);
    let shifted: Vec<Vec<Complex>> =
        (0..n).map(|i| (0..n).map(|j| Complex(a[i * n + j], 0.0) - if i == j { mu } else { Complex::default() }).collect()).collect();
    let mut v = vec![Complex(1.0, 0.0); n];
    for _ in 0..3 {
        v = eliminate(shifted.clone(), v)?;
        let norm = v.iter().map(|c| c.0 * c.0 + c.1 * c.1).sum::<f64>().sqrt();
        if !norm.is_finite() || norm == 0.0 {
            return None;
        }
        v.iter_mut().for_each(|c| *c = *c / Complex(norm, 0.0));
    }
    Some(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_pivoted_system() {
        // [[0 2 1] [1 1 0] [2 0 3]] x = b for x = (1, -2, 3): the first pivot is zero.
        let a = [0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 2.0, 0.0, 3.0];
        let x = solve(&a, 3, &[-1.0, -1.0, 11.0]).unwrap();
        for (got, want) in x.iter().zip([1.0, -2.0, 3.0]) {
            assert!((got - want).abs() < 1e-15, "{x:?}");
        }
        assert!(solve(&[1.0, 2.0, 2.0, 4.0], 2, &[1.0, 1.0]).is_none());
    }

    #[test]
    fn finds_the_eigenvector_of_a_rotation_block() {
        // A rotation by 0.3 rad scaled by 0.9 beside a real eigenvalue 0.5: the complex pair's
        // eigenvector lies in the first two coordinates, (1, -i)/sqrt(2) up to a phase.
        let (c, s) = (0.9 * 0.3f64.cos(), 0.9 * 0.3f64.sin());
        let a = [c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 0.5];
        let v = eigenvector(&a, 3, Complex(c, s)).unwrap();
        // A v = lambda v to round-off.
        for i in 0..3 {
            let av = (0..3).fold(Complex::default(), |sum, j| sum + Complex(a[i * 3 + j], 0.0) * v[j]);
            assert!((av - Complex(c, s) * v[i]).norm() < 1e-12, "{v:?}");
        }
        assert!(v[2].norm() < 1e-12 && (v[0].norm() - 0.5f64.sqrt()).abs() < 1e-12, "{v:?}");
    }
}
