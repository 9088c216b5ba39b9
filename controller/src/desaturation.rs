//! Desaturation by priority (the way PX4's control allocator keeps roll and pitch before
//! thrust and yaw; Durham, Bordignon and Beck 2016, Sec. 4.3's cascade by axes): with the
//! base's generalized forces split by priority level, `w = w_0 + w_1 + ... + w_L` (`w_l`
//! holds the axes of level `l`, 0 the most important), keep the first levels whole and scale
//! the first one that does not fit:
//!
//! `l* = max { l : W_l = w_0 + ... + w_{l-1} is attainable }`,
//! `s* = max { s in [0, 1] : W_l* + s w_l* is attainable }`,   `w' = W_l* + s* w_l*`,
//!
//! the levels after `l*` dropped. Attainable means that [`bounded_inputs`] gives it exactly
//! within the rotor bounds. The attainable set is the image of the input box under `G`, a
//! convex set, so along the segment it is an interval `[0, s*]`: on the minimum-norm line
//! `u(s) = G^# W + s G^# w_l` each rotor's bound gives `s` directly (with six rotors these are
//! the only inputs, so `s*` is exact); with more rotors the null space may reach further, and
//! a bisection on [`bounded_inputs`] continues from there.
//!
//! Why: with six rotors a plain clamp changes every axis of the wrench at once. On a tilted
//! hexarotor lateral force is the expensive axis (it comes from the tilt); when an
//! end-effector task asks for more of it than the rotors have, clamping corrupts roll and
//! pitch too, and the attitude that the task's null space leaves unregulated goes with it.
//! Scaling the lateral force first keeps the moments and the thrust exact.

use skyarm_model::Real;

use crate::allocation::{AllocationError, bounded_inputs, minimum_norm_inputs, redistribute};

/// The priority level of each of the base's six generalized forces (forces along W's x, y,
/// z, then those of roll, pitch and yaw), 0 the most important. Levels need not be
/// consecutive.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Desaturation {
    pub priority: [u8; 6],
}

impl Default for Desaturation {
    /// The thrust and the attitude first, the lateral force last. On tuning seed 1 (100
    /// trials of every realistic error with the IMU suite) yaw before the lateral force loses
    /// 0 and 12 at k = 2 and 3, yaw last 1 and 17, and thrust after roll and pitch changes
    /// nothing (docs/simulation.md).
    fn default() -> Self {
        Desaturation { priority: [1, 1, 0, 0, 0, 0] }
    }
}

/// What the desaturation did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Desaturated<T> {
    /// Rotor inputs at a bound with the wrench left inexact (0: the wrench was met whole).
    pub clamped: usize,
    /// The level scaled (`l*`), or `None` when the wrench was met whole or not even level 0
    /// fitted (then it is clamped).
    pub level: Option<u8>,
    /// `s*` of that level (1 when met whole).
    pub scale: T,
}

/// Bisection steps when the null space is searched (nu > 6): `2^-16` of the level.
const BISECTION_STEPS: usize = 16;

/// Inputs for `wrench` within `[low, high]` written into `u`, the wrench desaturated by
/// `priority` when the rotors cannot give it whole. Not inlined: its buffers would otherwise
/// grow the frame of every control step, saturated or not.
#[inline(never)]
pub fn prioritized_inputs<T: Real>(
    g: &[T],
    wrench: &[T; 6],
    priority: &Desaturation,
    low: T,
    high: T,
    u: &mut [T],
) -> Result<Desaturated<T>, AllocationError> {
    minimum_norm_inputs(g, wrench, u)?;
    prioritized_from_minimum_norm(g, wrench, priority, low, high, u)
}

/// [`prioritized_inputs`] from `u` holding the minimum-norm inputs of `wrench` already.
fn prioritized_from_minimum_norm<T: Real>(
    g: &[T],
    wrench: &[T; 6],
    priority: &Desaturation,
    low: T,
    high: T,
    u: &mut [T],
) -> Result<Desaturated<T>, AllocationError> {
    let whole = Desaturated { clamped: 0, level: None, scale: T::ONE };
    if redistribute(g, wrench, low, high, u)? == 0 {
        return Ok(whole);
    }
    let levels = priority.priority;
    let part =
        |l: u8, keep: fn(u8, u8) -> bool| -> [T; 6] { core::array::from_fn(|r| if keep(levels[r], l) { wrench[r] } else { T::ZERO }) };
    let mut candidates = levels;
    candidates.sort_unstable();
    for &l in candidates.iter().rev().filter(|&&l| l > 0) {
        let kept = part(l, |a, l| a < l);
        let scaled = part(l, |a, l| a == l);
        if let Some(scale) = largest_scale(g, &kept, &scaled, low, high, u)? {
            return Ok(Desaturated { clamped: at_bounds(u, low, high), level: Some(l), scale });
        }
    }
    let first = part(candidates[0], |a, l| a == l);
    let clamped = bounded_inputs(g, &first, low, high, u)?;
    Ok(Desaturated { clamped: clamped.max(at_bounds(u, low, high)), level: None, scale: T::ZERO })
}

/// `s*` with the inputs for `kept + s* scaled` in `u`, or `None` when `kept` itself is not
/// attainable.
fn largest_scale<T: Real>(g: &[T], kept: &[T; 6], scaled: &[T; 6], low: T, high: T, u: &mut [T]) -> Result<Option<T>, AllocationError> {
    let nu = u.len();
    let mut base = [T::ZERO; 64];
    let mut step = [T::ZERO; 64];
    minimum_norm_inputs(g, kept, &mut base[..nu])?;
    minimum_norm_inputs(g, scaled, &mut step[..nu])?;
    let mut s_low = if base[..nu].iter().all(|&x| x >= low && x <= high) {
        Some(line_scale(&base[..nu], &step[..nu], low, high))
    } else if nu > 6 && bounded_inputs(g, kept, low, high, u)? == 0 {
        Some(T::ZERO)
    } else {
        None
    };
    let Some(s) = s_low.as_mut() else { return Ok(None) };
    if nu > 6 {
        *s = bisect(g, kept, scaled, *s, low, high, u)?;
    }
    let w: [T; 6] = core::array::from_fn(|r| kept[r] + *s * scaled[r]);
    if bounded_inputs(g, &w, low, high, u)? != 0 {
        // Round-off at the bound: the minimum-norm line's own point, clamped by at most that.
        for k in 0..nu {
            u[k] = (base[k] + *s * step[k]).clamp(low, high);
        }
    }
    Ok(s_low)
}

/// `max { s in [0, 1] : low <= base + s step <= high }` for `base` within the bounds.
fn line_scale<T: Real>(base: &[T], step: &[T], low: T, high: T) -> T {
    base.iter().zip(step).fold(T::ONE, |s, (&b, &d)| {
        let limit = if d > T::ZERO {
            (high - b) / d
        } else if d < T::ZERO {
            (low - b) / d
        } else {
            T::ONE
        };
        s.min(limit.max(T::ZERO))
    })
}

/// The largest attainable `s` in `[from, 1]` by bisection (attainable at `from`).
fn bisect<T: Real>(g: &[T], kept: &[T; 6], scaled: &[T; 6], from: T, low: T, high: T, u: &mut [T]) -> Result<T, AllocationError> {
    let attainable = |s: T, u: &mut [T]| -> Result<bool, AllocationError> {
        let w: [T; 6] = core::array::from_fn(|r| kept[r] + s * scaled[r]);
        Ok(bounded_inputs(g, &w, low, high, u)? == 0)
    };
    if attainable(T::ONE, u)? {
        return Ok(T::ONE);
    }
    let (mut a, mut b) = (from, T::ONE);
    let half = T::from_f64(0.5);
    for _ in 0..BISECTION_STEPS {
        let m = (a + b) * half;
        if attainable(m, u)? { a = m } else { b = m }
    }
    Ok(a)
}

/// The allocation the law uses: [`prioritized_inputs`] when `desaturation` is set, else
/// [`bounded_inputs`] (a plain clamp with six rotors), from `u` holding the minimum-norm
/// inputs of `wrench` (the law has them from [`crate::allocation::MinimumNorm`]); how many
/// inputs ended at a bound with the wrench left inexact.
pub fn allocate<T: Real>(
    g: &[T],
    wrench: &[T; 6],
    desaturation: Option<&Desaturation>,
    low: T,
    high: T,
    u: &mut [T],
) -> Result<usize, AllocationError> {
    match desaturation {
        Some(d) => prioritized_from_minimum_norm(g, wrench, d, low, high, u).map(|d| d.clamped),
        None => redistribute(g, wrench, low, high, u),
    }
}

/// Whether input `x` is on `low` or `high` to round-off (the limiting rotor of `s*` lands on
/// its bound by a division: within 64 ulps, either side). An infinite bound (a spec without
/// `u_max`) is never met.
pub fn at_bound<T: Real>(x: T, low: T, high: T) -> bool {
    let ulps = T::from_f64(64.0) * T::EPSILON;
    let near = |b: T| b.is_finite() && (x - b).abs() <= ulps * b.abs().max(T::ONE);
    near(low) || near(high)
}

/// How many inputs are at a bound ([`at_bound`]).
fn at_bounds<T: Real>(u: &[T], low: T, high: T) -> usize {
    u.iter().filter(|&&x| at_bound(x, low, high)).count()
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::allocation::tests::Gaussian;
    use std::vec;
    use std::vec::Vec;

    fn wrench_of(g: &[f64], u: &[f64]) -> [f64; 6] {
        let nu = u.len();
        core::array::from_fn(|r| (0..nu).map(|k| g[r * nu + k] * u[k]).sum())
    }

    /// A bound is met to 64 ulps either side; an absent upper bound (+inf) never.
    #[test]
    fn at_bound_is_round_off_and_never_infinity() {
        assert!(at_bound(1.0 + 32.0 * f64::EPSILON, 0.0, 1.0) && at_bound(-1e-300, 0.0, 1.0));
        assert!(!at_bound(1.0 - 128.0 * f64::EPSILON, 0.0, 1.0));
        assert!(!at_bound(5.0, 0.0, f64::INFINITY) && !at_bound(f64::MAX, 0.0, f64::INFINITY));
        assert_eq!(at_bounds(&[0.0, 0.5, 3.0], 0.0, f64::INFINITY), 1);
    }

    /// Random full-rank allocations (six to nine rotors) and wrenches that overrun the bounds:
    /// the inputs stay within them; the levels before the scaled one are met to round-off
    /// (1e-9 relative: two 6 x 6 solves on entries of order 1), the scaled one is `s*` of
    /// itself, those after it are zero; and with six rotors `s*` is the largest such scale
    /// (2 % more would need an input past its bound by more than round-off).
    #[test]
    fn keeps_the_important_axes_and_scales_the_first_that_does_not_fit() {
        let mut rng = Gaussian(5);
        let priority = Desaturation::default();
        let (mut scaled_levels, mut maximal) = (0, 0);
        for trial in 0..6000 {
            let nu = 6 + trial % 4;
            let g: Vec<f64> = (0..6 * nu).map(|_| rng.next()).collect();
            let wrench: [f64; 6] = core::array::from_fn(|_| 1.5 * rng.next());
            let mut u = vec![0.0; nu];
            let Ok(out) = prioritized_inputs(&g, &wrench, &priority, -1.0, 1.0, &mut u) else { continue };
            assert!(u.iter().all(|x| (-1.0..=1.0).contains(x)), "trial {trial}: {u:?}");
            let Some(l) = out.level else { continue };
            scaled_levels += 1;
            let got = wrench_of(&g, &u);
            let scale = wrench.iter().fold(1.0f64, |m, x| m.max(x.abs()));
            for r in 0..6 {
                let p = priority.priority[r];
                let want = if p < l {
                    wrench[r]
                } else if p == l {
                    out.scale * wrench[r]
                } else {
                    0.0
                };
                assert!((got[r] - want).abs() < 1e-9 * scale, "trial {trial}, axis {r} (level {p}, scaled {l}): {} vs {want}", got[r]);
            }
            if nu == 6 && out.scale < 0.98 {
                let more: [f64; 6] = core::array::from_fn(|r| match priority.priority[r] {
                    p if p < l => wrench[r],
                    p if p == l => (out.scale + 0.02) * wrench[r],
                    _ => 0.0,
                });
                let mut plain = vec![0.0; nu];
                minimum_norm_inputs(&g, &more, &mut plain).unwrap();
                assert!(plain.iter().any(|x| x.abs() > 1.0 + 1e-9), "trial {trial}: s* {} is not the largest", out.scale);
                maximal += 1;
            }
        }
        assert!(scaled_levels > 600 && maximal > 80, "the test must meet desaturated wrenches: {scaled_levels}, {maximal}");
    }

    /// A wrench the rotors can give is given whole, as `bounded_inputs` gives it.
    #[test]
    fn an_attainable_wrench_is_untouched() {
        let mut rng = Gaussian(9);
        for trial in 0..500 {
            let nu = 6 + trial % 3;
            let g: Vec<f64> = (0..6 * nu).map(|_| rng.next()).collect();
            let wrench: [f64; 6] = core::array::from_fn(|_| 0.2 * rng.next());
            let (mut a, mut b) = (vec![0.0; nu], vec![0.0; nu]);
            if bounded_inputs(&g, &wrench, -1.0, 1.0, &mut a).unwrap() != 0 {
                continue;
            }
            let out = prioritized_inputs(&g, &wrench, &Desaturation::default(), -1.0, 1.0, &mut b).unwrap();
            assert_eq!((a, out.level, out.clamped), (b, None, 0), "trial {trial}");
        }
    }
}
