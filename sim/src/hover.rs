//! Whether a plant can hover at all: the inputs `u` with `G_w(eta) u = g(q)` that hold the
//! state `q` at rest, minimum-norm and redistributed within the rotor bounds as the
//! controller's allocation does, and how many stay clamped with the hover wrench unmet. A
//! perturbed plant whose hover needs a rotor past its bounds (a centre of mass far off its
//! frame, weak rotors) cannot be flown by any controller; the studies count such draws apart.

use skyarm_spec::Model;
use skyarm_spec::reference::{Reference, allocation};

/// The hover inputs of `model` at `q` and how many are clamped; `None` where `G_w` loses rank.
pub fn hover_inputs(model: &Model, q: &[f64]) -> Option<(Vec<f64>, usize)> {
    let nu = model.nu();
    let g = Reference::new(model).gravity(q);
    let mut gw = vec![0.0; 6 * nu];
    allocation(model, [q[3], q[4], q[5]], &mut gw);
    let wrench = [g[0], g[1], g[2], g[3], g[4], g[5]];
    let mut u = vec![0.0; nu];
    let clamped = skyarm_controller::allocation::bounded_inputs(&gw, &wrench, model.u_min, model.u_max, &mut u).ok()?;
    Some((u, clamped))
}

/// The smallest distance of the speeds `sqrt(u)` to a rotor bound, as a fraction of the
/// speed range (0.5 at most: every rotor mid-range). NaN for a spec without `u_max`: a
/// range without an end has no fraction.
pub fn speed_margin(model: &Model, u: &[f64]) -> f64 {
    let (low, high) = (model.u_min.max(0.0).sqrt(), model.u_max.sqrt());
    if !high.is_finite() {
        return f64::NAN;
    }
    u.iter().map(|&u| u.max(0.0).sqrt()).map(|w| (w - low).min(high - w) / (high - low)).fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Speeds 100 and 600 in [0, 1000] rad/s: the nearer bound is 100 away, a tenth of the
    /// range; without an upper bound there is no range to take a fraction of.
    #[test]
    fn the_margin_is_a_fraction_of_the_speed_range() {
        let mut model = crate::compiled_model(&skyarm_generated::MODELS[0]);
        (model.u_min, model.u_max) = (0.0, 1.0e6);
        let u = [1.0e4, 3.6e5];
        assert!((speed_margin(&model, &u) - 0.1).abs() < 1e-15);
        model.u_max = f64::INFINITY;
        assert!(speed_margin(&model, &u).is_nan());
    }
}
