//! Dual numbers `a + b eps` with `eps^2 = 0` (forward-mode automatic differentiation):
//! `f(x + eps) = f(x) + f'(x) eps` for every `f` built from `+ - *`, `sin` and `cos`. Run on
//! them, the reference's own recursions give exact derivatives (to round-off, no step size):
//! the independent check of generated derivative kernels, by a method the generator does not
//! use (it differentiates symbols).

use core::ops::{Add, Mul, Neg, Sub};

use crate::linalg::Scalar;

/// The scalars the reference runs on: `f64`, and [`Dual`] for derivatives.
pub trait Real: Scalar {
    fn sin(self) -> Self;
    fn cos(self) -> Self;
}

impl Real for f64 {
    fn sin(self) -> f64 {
        f64::sin(self)
    }
    fn cos(self) -> f64 {
        f64::cos(self)
    }
}

/// `re + eps * du`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual {
    pub re: f64,
    pub du: f64,
}

impl Dual {
    /// The variable itself: derivative 1.
    pub fn variable(re: f64) -> Dual {
        Dual { re, du: 1.0 }
    }
}

impl Add for Dual {
    type Output = Dual;
    fn add(self, o: Dual) -> Dual {
        Dual { re: self.re + o.re, du: self.du + o.du }
    }
}

impl Sub for Dual {
    type Output = Dual;
    fn sub(self, o: Dual) -> Dual {
        Dual { re: self.re - o.re, du: self.du - o.du }
    }
}

impl Mul for Dual {
    type Output = Dual;
    fn mul(self, o: Dual) -> Dual {
        Dual { re: self.re * o.re, du: self.re * o.du + self.du * o.re }
    }
}

impl Neg for Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        Dual { re: -self.re, du: -self.du }
    }
}

impl Scalar for Dual {
    fn constant(value: f64) -> Dual {
        Dual { re: value, du: 0.0 }
    }
}

impl Real for Dual {
    fn sin(self) -> Dual {
        Dual { re: self.re.sin(), du: self.du * self.re.cos() }
    }
    fn cos(self) -> Dual {
        Dual { re: self.re.cos(), du: -self.du * self.re.sin() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// d/dx (x sin x cos x - x^3) = sin x cos x + x cos 2x - 3 x^2.
    #[test]
    fn derivatives_are_exact() {
        for x in [-2.0, -0.3, 0.0, 0.7, 3.1] {
            let d = Dual::variable(x);
            let f = d * d.sin() * d.cos() - d * d * d;
            let want = x.sin() * x.cos() + x * (2.0 * x).cos() - 3.0 * x * x;
            assert!((f.du - want).abs() < 1e-14 * want.abs().max(1.0), "{x}: {} vs {want}", f.du);
            assert_eq!(f.re, x * x.sin() * x.cos() - x * x * x);
        }
    }
}
