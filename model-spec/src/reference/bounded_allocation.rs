//! Rotor inputs within their bounds by the redistributed pseudo-inverse (Durham, Bordignon
//! and Beck, "Aircraft Control Allocation", Wiley 2016, Sec. 4.3; the cascaded generalized
//! inverse): solve `G u = w` with the minimum-norm inverse, fix every input that left
//! `[u_min, u_max]` at the bound it crossed, and solve again for what the fixed inputs leave,
//!
//! `u_free = G_f^T (G_f G_f^T)^-1 (w - G_x u_x)`,
//!
//! over the free inputs only, while at least six remain (`G_f` must keep rank 6). With more
//! rotors than wrench directions the allocation's null space then carries an input off its
//! bound without changing the wrench, so a platform whose minimum-norm hover asks one rotor
//! for negative thrust still hovers. With six rotors there is no null space: the result is
//! the inverse, clamped, as before. When the free set would drop below six, the remaining
//! violators are clamped and the wrench is no longer exact (the rotors cannot give it).

use super::allocation::minimum_norm_inputs;
use super::forward_dynamics::NotPositiveDefinite;

/// Inputs for the wrench `w` (`G` row-major `6 x nu`), each within `[low, high]`, and how
/// many had to be clamped with the wrench left inexact (0 when it is met exactly).
pub fn bounded_inputs(gw: &[f64], nu: usize, wrench: &[f64], low: f64, high: f64) -> Result<(Vec<f64>, usize), NotPositiveDefinite> {
    let mut u = minimum_norm_inputs(gw, nu, wrench)?;
    let mut fixed = vec![false; nu];
    loop {
        let violators: Vec<usize> = (0..nu).filter(|&k| !fixed[k] && !(low..=high).contains(&u[k])).collect();
        if violators.is_empty() {
            return Ok((u, 0));
        }
        let free_after = fixed.iter().filter(|f| !**f).count() - violators.len();
        for &k in &violators {
            u[k] = u[k].clamp(low, high);
            fixed[k] = true;
        }
        if free_after < 6 {
            let clamped = (0..nu).filter(|&k| fixed[k]).count();
            return Ok((clamp_all(u, low, high), clamped));
        }
        // What the fixed inputs leave, over the free columns of G.
        let free: Vec<usize> = (0..nu).filter(|&k| !fixed[k]).collect();
        let rest: Vec<f64> =
            (0..6).map(|r| wrench[r] - (0..nu).filter(|&k| fixed[k]).map(|k| gw[r * nu + k] * u[k]).sum::<f64>()).collect();
        let g_free: Vec<f64> = (0..6).flat_map(|r| free.iter().map(move |&k| gw[r * nu + k])).collect();
        let Ok(u_free) = minimum_norm_inputs(&g_free, free.len(), &rest) else {
            // The free columns lost rank: clamp and stop, as with too few free rotors.
            let clamped = (0..nu).filter(|&k| fixed[k]).count();
            return Ok((clamp_all(u, low, high), clamped));
        };
        for (i, &k) in free.iter().enumerate() {
            u[k] = u_free[i];
        }
    }
}

fn clamp_all(u: Vec<f64>, low: f64, high: f64) -> Vec<f64> {
    u.into_iter().map(|x| x.clamp(low, high)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sample::Rng;

    /// Random full-rank `6 x nu` allocations and wrenches whose minimum-norm inputs leave the
    /// bounds. Whenever the result reports the wrench exact, it must be within the bounds and
    /// give the wrench to round-off (1e-9 relative: two 6 x 6 solves on entries of order 1);
    /// with `nu = 6` it must be the clamped inverse.
    #[test]
    fn redistributes_within_the_bounds_and_keeps_the_wrench() {
        let mut rng = Rng::new(11);
        let (mut exact, mut redistributed) = (0, 0);
        for trial in 0..2000 {
            let nu = 6 + trial % 4;
            let gw: Vec<f64> = (0..6 * nu).map(|_| rng.gaussian()).collect();
            let wrench: Vec<f64> = (0..6).map(|_| 2.0 * rng.gaussian()).collect();
            let Ok(plain) = minimum_norm_inputs(&gw, nu, &wrench) else { continue };
            let (u, clamped) = bounded_inputs(&gw, nu, &wrench, -1.0, 1.0).unwrap();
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
                    let got: f64 = (0..nu).map(|k| gw[r * nu + k] * u[k]).sum();
                    assert!((got - wrench[r]).abs() < 1e-9 * scale, "trial {trial}, row {r}: {got} vs {}", wrench[r]);
                }
            }
        }
        assert!(redistributed > 50, "the test must meet cases the minimum-norm inverse leaves out of bounds: {redistributed} of {exact}");
    }
}
