//! An extended-state observer per coordinate (Han 2009, "From PID to active disturbance
//! rejection control"): it estimates the generalized acceleration `w` that the model misses
//! (parameter errors, actuator lag, delay) from the measured velocities. The inner loop asks
//! the plant for `a = u_q - w_hat`, `M a + c + d + g`, and the plant does `a + w`; the
//! observer integrates that model,
//!
//! `v_hat' = a + w_hat + l1 (qd - v_hat)`,  `w_hat' = l2 (qd - v_hat)`,
//!
//! so `w_hat -> w` and the plant does `u_q`. With the observer off the inner loop is exactly
//! eq. (8). Not part of the paper: the PD of eq. (12)-(13) acts on the end-effector only and
//! the attitude is held in the null space alone, so a constant moment the model misses
//! (rotors misplaced, a centre of mass off) tilts the platform until something cancels it.

use skyarm_model::Real;

/// Observer settings.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Observer {
    /// Bandwidth `omega_o` (rad/s): `l1 = 2 omega_o`, `l2 = omega_o^2`.
    pub bandwidth: f64,
    /// Bound on each `|w_hat|` (rad/s^2 or m/s^2), so that a fault cannot wind it up.
    pub limit: f64,
}

impl Default for Observer {
    fn default() -> Self {
        Observer { bandwidth: 8.0, limit: 50.0 }
    }
}

/// The observer's gains at a control period, in the law's precision: `l1`, `l2`, `h`, limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObserverCoefficients<T> {
    l1: T,
    l2: T,
    period: T,
    limit: T,
}

impl<T: Real> ObserverCoefficients<T> {
    pub fn new(settings: &Observer, period: f64) -> ObserverCoefficients<T> {
        ObserverCoefficients {
            l1: T::from_f64(2.0 * settings.bandwidth),
            l2: T::from_f64(settings.bandwidth * settings.bandwidth),
            period: T::from_f64(period),
            limit: T::from_f64(settings.limit),
        }
    }
}

/// The observer's state, one lane per coordinate.
#[derive(Clone, Copy, Debug)]
pub struct ObserverState<T, const NQ: usize> {
    velocity: [T; NQ],
    disturbance: [T; NQ],
    /// The acceleration the last step asked the plant for, `u_q - w_hat`.
    last_applied: Option<[T; NQ]>,
}

impl<T: Real, const NQ: usize> Default for ObserverState<T, NQ> {
    fn default() -> Self {
        ObserverState { velocity: [T::ZERO; NQ], disturbance: [T::ZERO; NQ], last_applied: None }
    }
}

impl<T: Real, const NQ: usize> ObserverState<T, NQ> {
    /// Calls `f` on every number the observer carries between steps (for a linearisation
    /// of the closed loop; nothing before its first step).
    pub fn visit_states(&mut self, f: &mut dyn FnMut(&mut T)) {
        if let Some(applied) = self.last_applied.as_mut() {
            self.velocity.iter_mut().chain(self.disturbance.iter_mut()).chain(applied.iter_mut()).for_each(f);
        }
    }

    pub fn disturbance(&self) -> &[T; NQ] {
        &self.disturbance
    }

    /// Advances the observer by one `period` with the measured velocities (explicit Euler).
    /// `learn`: whether the disturbance integrates (not while the vehicle is landed).
    pub fn observe(&mut self, c: &ObserverCoefficients<T>, qd: &[T; NQ], learn: bool) {
        let Some(applied) = &self.last_applied else {
            self.velocity = *qd;
            return;
        };
        let (l1, l2, h, limit) = (c.l1, c.l2, c.period, c.limit);
        for k in 0..NQ {
            let e = qd[k] - self.velocity[k];
            self.velocity[k] += h * (applied[k] + self.disturbance[k] + l1 * e);
            if learn {
                self.disturbance[k] = (self.disturbance[k] + h * l2 * e).clamp(-limit, limit);
            }
        }
    }

    /// Records what this step asked the plant for.
    pub fn applied(&mut self, a: &[T; NQ]) {
        self.last_applied = Some(*a);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plant that does the asked acceleration plus a constant `w`: the estimate must reach
    /// `w` itself (an observer fed `u_q` instead of what was asked settles at `w / 2`). The
    /// error decays as `exp(-omega_o t)`: after 5 s at 8 rad/s it is ~e^-40 of `w`, so the
    /// bound is round-off of the 2,500 steps.
    #[test]
    fn estimates_the_whole_disturbance() {
        const NQ: usize = 10;
        let gains = ObserverCoefficients::new(&Observer::default(), 0.002);
        let period = 0.002;
        let mut state = ObserverState::<f64, NQ>::default();
        let applied: [f64; NQ] = core::array::from_fn(|k| 0.3 * k as f64 - 1.0);
        let w: [f64; NQ] = core::array::from_fn(|k| 2.0 - 0.45 * k as f64);
        let mut qd = [0.1; NQ];
        state.observe(&gains, &qd, true);
        state.applied(&applied);
        for _ in 0..2500 {
            for k in 0..NQ {
                qd[k] += period * (applied[k] + w[k]);
            }
            state.observe(&gains, &qd, true);
        }
        for (k, (estimate, truth)) in state.disturbance().iter().zip(&w).enumerate() {
            assert!((estimate - truth).abs() < 1e-9, "coordinate {k}: {estimate} vs {truth}");
        }
    }
}
