//! Take-off from a stand: until it lets go, a critically damped spring holds each of the
//! base's six coordinates at the start pose `q_0`, with a strength that fades over the
//! release time `T` by the septic smoothstep `s` of `trajectory.rs`:
//!
//! `tau_i += sigma(t) (-omega^2 M_ii(q_0) (q_i - q_0i) - 2 omega M_ii(q_0) qd_i)`,
//! `sigma(t) = 1 - s(t / T)`,  `i = 0..6`.
//!
//! A real flight does not start in free flight with every moment the model misses applied
//! at once: it lifts off a stand (or a hand) and hovers, and whatever the model misses (a
//! centre of mass off its frame, rotors misplaced) loads the stand first and reaches the
//! controller as the stand lets go. `omega` is stiff enough that the stand, not the
//! controller, holds the base while it is on: a moment that would turn the base at
//! 100 rad/s^2 deflects it by 100 / omega^2 = 0.04 rad.

use skyarm_spec::reference::Reference;

/// The stand's natural frequency on each base coordinate, rad/s.
pub const STIFFNESS_FREQUENCY: f64 = 50.0;

/// The simulator's land detector: landed while the stand keeps more than this fraction of its
/// strength (a flight stack's detector decides from thrust and motion; the simulator knows).
pub const LANDED_STRENGTH: f64 = 0.1;

#[derive(Clone, Debug)]
pub struct Support {
    anchor: [f64; 6],
    stiffness: [f64; 6],
    damping: [f64; 6],
    release: f64,
    strength: f64,
}

impl Support {
    /// Holds the base at `q0`'s base coordinates and lets go over `release` seconds.
    pub fn new(reference: &mut Reference, q0: &[f64], release: f64) -> Support {
        let n = q0.len();
        let m = reference.mass_matrix(q0);
        let w = STIFFNESS_FREQUENCY;
        let diagonal: [f64; 6] = core::array::from_fn(|i| m[i * n + i]);
        Support {
            anchor: core::array::from_fn(|i| q0[i]),
            stiffness: diagonal.map(|mii| w * w * mii),
            damping: diagonal.map(|mii| 2.0 * w * mii),
            release,
            strength: 1.0,
        }
    }

    /// Sets the strength for time `t`.
    pub fn at(&mut self, t: f64) {
        self.strength = 1.0 - crate::trajectory::smoothstep(t / self.release).0;
    }

    /// Whether the land detector says landed ([`LANDED_STRENGTH`]).
    pub fn holds(&self) -> bool {
        self.strength > LANDED_STRENGTH
    }

    /// Adds the stand's generalized force to the base's six entries of `tau`.
    pub fn add_wrench(&self, q: &[f64], qd: &[f64], tau: &mut [f64]) {
        if self.strength <= 0.0 {
            return;
        }
        for i in 0..6 {
            tau[i] += self.strength * (-self.stiffness[i] * (q[i] - self.anchor[i]) - self.damping[i] * qd[i]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stand_holds_then_lets_go() {
        let model = crate::compiled_model(&skyarm_generated::MODELS[0]);
        let mut reference = Reference::new(&model);
        let n = model.nq();
        let q0 = vec![0.0; n];
        let mut s = Support::new(&mut reference, &q0, 2.0);
        let mut q = q0.clone();
        q[4] = 0.01;
        let mut tau = [0.0; 6];
        s.at(0.0);
        s.add_wrench(&q, &vec![0.0; n], &mut tau);
        let m = reference.mass_matrix(&q0);
        // At full strength the pitch spring is omega^2 M_44 per radian.
        assert!((tau[4] + 0.01 * STIFFNESS_FREQUENCY.powi(2) * m[4 * n + 4]).abs() < 1e-12 * tau[4].abs());
        s.at(2.0);
        let mut tau = [0.0; 6];
        s.add_wrench(&q, &vec![0.0; n], &mut tau);
        assert_eq!(tau, [0.0; 6]);
    }
}
