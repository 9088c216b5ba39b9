//! Rotor inputs within their bounds by the redistributed pseudo-inverse (Durham, Bordignon
//! and Beck, "Aircraft Control Allocation", Wiley 2016, Sec. 4.3; the cascaded generalized
//! inverse): solve `G u = w` with the minimum-norm inverse `u = G^T (G G^T)^-1 w`, fix every
//! input that left `[u_min, u_max]` at the bound it crossed, and solve again for what the
//! fixed inputs leave,
//!
//! `u_free = G_f^T (G_f G_f^T)^-1 (w - G_x u_x)`,
//!
//! over the free inputs only, while at least six remain (`G_f` must keep rank 6). With more
//! rotors than wrench directions the allocation's null space then carries an input off its
//! bound without changing the wrench, so a platform whose minimum-norm hover asks one rotor
//! for negative thrust still hovers. With six rotors there is no null space: the result is
//! the inverse, clamped. When the free set would drop below six, the remaining violators are
//! clamped and the wrench is no longer exact (the rotors cannot give it).
//!
//! On slices (`G` row-major `6 x nu`), so that a simulator or a checker with a model loaded at
//! run time uses the same code as the controller; no heap (the free set is a bit mask, so at
//! most 64 rotors).

use skyarm_model::Real;

use skyarm_model::cholesky;

use crate::damped_inverse::gram;

/// Why no inputs could be computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AllocationError {
    /// `G` (or its free columns) lost rank 6, or is not finite.
    Singular,
    /// More than 64 rotors, or slices of the wrong length.
    Size,
}

/// The minimum-norm `u` over the columns in `free` with `G_f u_f = w`; other entries untouched.
fn minimum_norm_over<T: Real>(g: &[T], nu: usize, free: u64, w: &[T; 6], u: &mut [T]) -> Result<(), AllocationError> {
    let mut gram = [[T::ZERO; 6]; 6];
    for r in 0..6 {
        for c in 0..=r {
            let mut s = T::ZERO;
            for k in (0..nu).filter(|k| free >> k & 1 == 1) {
                s += g[r * nu + k] * g[c * nu + k];
            }
            gram[r][c] = s;
            gram[c][r] = s;
        }
    }
    let l = cholesky::factor(&gram).ok_or(AllocationError::Singular)?;
    let y = cholesky::solve(&l, *w);
    for k in (0..nu).filter(|k| free >> k & 1 == 1) {
        let mut s = T::ZERO;
        for r in 0..6 {
            s += g[r * nu + k] * y[r];
        }
        u[k] = s;
    }
    Ok(())
}

/// `u = G^T (G G^T)^-1 w` (the inverse when `nu = 6`), written into `u`.
pub fn minimum_norm_inputs<T: Real>(g: &[T], wrench: &[T; 6], u: &mut [T]) -> Result<(), AllocationError> {
    let nu = u.len();
    if nu > 64 || g.len() != 6 * nu {
        return Err(AllocationError::Size);
    }
    minimum_norm_over(g, nu, all(nu), wrench, u)
}

fn all(nu: usize) -> u64 {
    if nu == 64 { u64::MAX } else { (1u64 << nu) - 1 }
}

/// The minimum-norm inverse `G^T (G G^T)^-1` of a model's allocation from one factorisation
/// of `G G^T`, for several wrenches a step: each wrench's inputs as [`minimum_norm_inputs`]
/// computes them, the same operations in the same order (the same bits: a unit test holds
/// them to it), without factoring again.
pub struct MinimumNorm<'a, T, const NU: usize> {
    g: &'a [[T; NU]; 6],
    pub(crate) l: [[T; 6]; 6],
}

impl<'a, T: Real, const NU: usize> MinimumNorm<'a, T, NU> {
    /// `None` when `G` has lost rank 6 or is not finite.
    pub fn new(g: &'a [[T; NU]; 6]) -> Option<Self> {
        Some(MinimumNorm { g, l: cholesky::factor(&gram(g))? })
    }

    /// `G^T (G G^T)^-1 w`.
    pub fn inputs(&self, w: [T; 6]) -> [T; NU] {
        self.times(&cholesky::solve(&self.l, w))
    }

    /// `G^T y`.
    pub(crate) fn times(&self, y: &[T; 6]) -> [T; NU] {
        core::array::from_fn(|k| {
            let mut s = T::ZERO;
            for r in 0..6 {
                s += self.g[r][k] * y[r];
            }
            s
        })
    }
}

/// Inputs for the wrench `w` written into `u` (its length is `nu`), each within
/// `[low, high]`, and how many had to be clamped with the wrench left inexact (0 when it is
/// met exactly).
pub fn bounded_inputs<T: Real>(g: &[T], wrench: &[T; 6], low: T, high: T, u: &mut [T]) -> Result<usize, AllocationError> {
    minimum_norm_inputs(g, wrench, u)?;
    redistribute(g, wrench, low, high, u)
}

/// [`bounded_inputs`] from `u` holding the minimum-norm inputs of `wrench` already (as
/// [`minimum_norm_inputs`] or [`MinimumNorm::inputs`] computes them).
pub fn redistribute<T: Real>(g: &[T], wrench: &[T; 6], low: T, high: T, u: &mut [T]) -> Result<usize, AllocationError> {
    let nu = u.len();
    if nu > 64 || g.len() != 6 * nu {
        return Err(AllocationError::Size);
    }
    let mut free = all(nu);
    let inside = |x: T| x >= low && x <= high;
    loop {
        let violators = (0..nu).filter(|&k| free >> k & 1 == 1 && !inside(u[k])).fold(0u64, |m, k| m | 1 << k);
        if violators == 0 {
            return Ok(0);
        }
        free &= !violators;
        for k in (0..nu).filter(|k| violators >> k & 1 == 1) {
            u[k] = u[k].clamp(low, high);
        }
        let fixed = nu - free.count_ones() as usize;
        if free.count_ones() < 6 {
            u.iter_mut().for_each(|x| *x = x.clamp(low, high));
            return Ok(fixed);
        }
        // What the fixed inputs leave, over the free columns of G.
        let rest: [T; 6] = core::array::from_fn(|r| {
            let mut s = wrench[r];
            for k in (0..nu).filter(|k| free >> k & 1 == 0) {
                s -= g[r * nu + k] * u[k];
            }
            s
        });
        if minimum_norm_over(g, nu, free, &rest, u).is_err() {
            // The free columns lost rank: clamp and stop, as with too few free rotors.
            u.iter_mut().for_each(|x| *x = x.clamp(low, high));
            return Ok(fixed);
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    extern crate std;
    use super::*;
    use std::vec;
    use std::vec::Vec;

    /// A reproducible normal sampler (an LCG and Box-Muller) for the allocation's tests and
    /// the desaturation's.
    pub(crate) struct Gaussian(pub(crate) u64);
    impl Gaussian {
        fn uniform(&mut self) -> f64 {
            self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        }
        pub(crate) fn next(&mut self) -> f64 {
            let (a, b) = (self.uniform(), self.uniform());
            (-2.0 * a.ln()).sqrt() * (core::f64::consts::TAU * b).cos()
        }
    }

    /// Random full-rank `6 x nu` allocations and wrenches whose minimum-norm inputs leave the
    /// bounds. Whenever the result reports the wrench exact, it must be within the bounds and
    /// give the wrench to round-off (1e-9 relative: two 6 x 6 solves on entries of order 1);
    /// with `nu = 6` it must be the clamped inverse.
    #[test]
    fn redistributes_within_the_bounds_and_keeps_the_wrench() {
        let mut rng = Gaussian(11);
        let (mut exact, mut redistributed) = (0, 0);
        for trial in 0..2000 {
            let nu = 6 + trial % 4;
            let g: Vec<f64> = (0..6 * nu).map(|_| rng.next()).collect();
            let wrench: [f64; 6] = core::array::from_fn(|_| 2.0 * rng.next());
            let mut plain = vec![0.0; nu];
            if minimum_norm_inputs(&g, &wrench, &mut plain).is_err() {
                continue;
            }
            let mut u = vec![0.0; nu];
            let clamped = bounded_inputs(&g, &wrench, -1.0, 1.0, &mut u).unwrap();
            assert!(u.iter().all(|x| (-1.0..=1.0).contains(x)), "trial {trial}: {u:?}");
            if nu == 6 {
                let clamped_inverse: Vec<f64> = plain.iter().map(|x| x.clamp(-1.0, 1.0)).collect();
                assert_eq!(u, clamped_inverse, "trial {trial}: six rotors have no null space");
                continue;
            }
            if clamped == 0 {
                exact += 1;
                redistributed += usize::from(plain.iter().any(|x| x.abs() > 1.0));
                let scale = wrench.iter().fold(1.0f64, |m, x| m.max(x.abs()));
                for r in 0..6 {
                    let got: f64 = (0..nu).map(|k| g[r * nu + k] * u[k]).sum();
                    assert!((got - wrench[r]).abs() < 1e-9 * scale, "trial {trial}, row {r}: {got} vs {}", wrench[r]);
                }
            }
        }
        assert!(redistributed > 50, "the test must meet cases the minimum-norm inverse leaves out of bounds: {redistributed} of {exact}");
    }

    #[test]
    fn refuses_a_rank_deficient_allocation_and_wrong_sizes() {
        let g = [0.0; 36];
        assert_eq!(minimum_norm_inputs(&g, &[1.0; 6], &mut [0.0; 6]), Err(AllocationError::Singular));
        assert_eq!(minimum_norm_inputs(&g, &[1.0; 6], &mut [0.0; 5]), Err(AllocationError::Size));
    }
}
