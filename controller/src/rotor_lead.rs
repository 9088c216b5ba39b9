//! Rotor-lag compensation: a lead filter on each rotor-speed command that cancels the
//! first-order lag of ESC, motor and propeller (Sec. 4.1 models it; eq. 8 does not) and puts
//! a faster one in its place,
//!
//! `omega_cmd(s) / omega_des(s) = (tau_m s + 1) / (tau_e s + 1)`, `tau_e < tau_m`,
//!
//! discretised by matched poles and zeros at the control period `h`:
//! `omega_cmd[k] = p omega_cmd[k-1] + K (omega_des[k] - z omega_des[k-1])`,
//! `z = exp(-h / tau_m)`, `p = exp(-h / tau_e)`, `K = (1 - p) / (1 - z)` (unit gain at rest).
//!
//! Why: the lag costs the inner loop `atan(omega tau_m)` of phase, 60 deg at 70 rad/s for
//! 25 ms, and a body lighter in rotation than the model (experiment III's base at a tenth of
//! its inertia) raises the loop's crossover to where that phase is gone. The lead gives back
//! most of it for `tau_m / tau_e` times the high-frequency gain on command changes. The
//! commanded speed is clamped to the rotor bounds and the clamped value is the filter's state,
//! so saturation does not wind it up.

use skyarm_model::Real;

/// Settings: the rotor time constant the controller assumes and the one it asks for.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RotorLead {
    /// `tau_m`, s: the rotors' first-order time constant (an actuator property, identified
    /// on a test stand; not one of the model parameters Sec. 4.1 perturbs).
    pub time_constant: f64,
    /// `tau_e`, s: the time constant left after compensation.
    pub target: f64,
}

impl Default for RotorLead {
    fn default() -> Self {
        RotorLead { time_constant: 0.025, target: 0.008 }
    }
}

/// The filter's state, one lane per rotor: the last desired and commanded speeds.
#[derive(Clone, Copy, Debug)]
pub struct RotorLeadState<T, const NU: usize> {
    previous: Option<([T; NU], [T; NU])>,
}

impl<T, const NU: usize> Default for RotorLeadState<T, NU> {
    fn default() -> Self {
        RotorLeadState { previous: None }
    }
}

impl<T, const NU: usize> RotorLeadState<T, NU> {
    /// Calls `f` on every number the lead carries between steps.
    pub fn visit_states(&mut self, f: &mut dyn FnMut(&mut T)) {
        if let Some((desired, commanded)) = self.previous.as_mut() {
            desired.iter_mut().chain(commanded.iter_mut()).for_each(f);
        }
    }
}

/// The filter's coefficients at a control period, in the law's precision: `z`, `p`, `K`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeadCoefficients<T> {
    z: T,
    p: T,
    gain: T,
}

impl<T: Real> LeadCoefficients<T> {
    pub fn new(lead: &RotorLead, period: f64) -> LeadCoefficients<T> {
        let z = libm::exp(-period / lead.time_constant);
        let p = libm::exp(-period / lead.target);
        LeadCoefficients { z: T::from_f64(z), p: T::from_f64(p), gain: T::from_f64((1.0 - p) / (1.0 - z)) }
    }
}

impl<T: Real, const NU: usize> RotorLeadState<T, NU> {
    /// Rotor speeds to command for the `desired` speeds (rad/s), each clamped to `[low, high]`.
    pub fn filter(&mut self, c: &LeadCoefficients<T>, desired: &[T; NU], low: T, high: T) -> [T; NU] {
        self.filter_counting(c, desired, low, high).0
    }

    /// [`RotorLeadState::filter`] and how many of the commands it clamped.
    pub fn filter_counting(&mut self, c: &LeadCoefficients<T>, desired: &[T; NU], low: T, high: T) -> ([T; NU], usize) {
        self.run(c.p, |_| (c.z, c.gain), desired, low, high)
    }

    /// [`RotorLeadState::filter_counting`] with each rotor's own `z = 1 - b[k]`, its time
    /// constant as identified in flight (`rotor_identification.rs`): `K = (1 - p) / b[k]`.
    pub fn filter_identified(&mut self, c: &LeadCoefficients<T>, b: &[T; NU], desired: &[T; NU], low: T, high: T) -> ([T; NU], usize) {
        self.run(c.p, |k| (T::ONE - b[k], (T::ONE - c.p) / b[k]), desired, low, high)
    }

    fn run(&mut self, p: T, zero: impl Fn(usize) -> (T, T), desired: &[T; NU], low: T, high: T) -> ([T; NU], usize) {
        let raw: [T; NU] = match &self.previous {
            Some((last_desired, last_out)) => core::array::from_fn(|k| {
                let (z, gain) = zero(k);
                p * last_out[k] + gain * (desired[k] - z * last_desired[k])
            }),
            None => *desired,
        };
        let out = raw.map(|w| w.clamp(low, high));
        let clamped = raw.iter().zip(&out).filter(|(r, o)| r != o).count();
        self.previous = Some((*desired, out));
        (out, clamped)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lead followed by the rotor's own first-order lag, held over each period (exact
    /// discretisation `w[k+1] = z w[k] + (1 - z) cmd[k]`), is the target lag exactly: the
    /// zero of the lead cancels the rotor's pole, so `w[k+1] = p w[k] + (1 - p) desired[k]`
    /// and a step of 100 rad/s reaches `100 (1 - p^k)` after k periods. Both recursions are
    /// a few roundings per step on numbers ~400: 1e-9 is round-off over 60 steps.
    #[test]
    fn lead_and_rotor_lag_make_the_target_lag() {
        let lead = RotorLead::default();
        let h = 0.002;
        let (z, p) = ((-h / lead.time_constant).exp(), (-h / lead.target).exp());
        let mut state = RotorLeadState::default();
        let mut rotor: f64 = state.filter(&LeadCoefficients::new(&lead, h), &[300.0], 0.0, 1e4)[0];
        assert_eq!(rotor, 300.0, "the first command passes unchanged");
        for k in 1..=60 {
            let cmd = state.filter(&LeadCoefficients::new(&lead, h), &[400.0], 0.0, 1e4)[0];
            rotor = z * rotor + (1.0 - z) * cmd;
            let target = 300.0 + 100.0 * (1.0 - p.powi(k));
            assert!((rotor - target).abs() < 1e-9, "period {k}: {rotor} against {target}");
        }
    }

    #[test]
    fn clamps_and_does_not_wind_up() {
        let lead = RotorLead::default();
        let mut state = RotorLeadState::<f64, 1>::default();
        let _ = state.filter(&LeadCoefficients::new(&lead, 0.002), &[300.0], 100.0, 500.0);
        let first = state.filter(&LeadCoefficients::new(&lead, 0.002), &[490.0], 100.0, 500.0)[0];
        assert_eq!(first, 500.0);
        // Held at the new desired speed, the command comes down to it instead of staying
        // clamped for as long as an unclamped state would take to unwind.
        let mut last = first;
        for _ in 0..100 {
            last = state.filter(&LeadCoefficients::new(&lead, 0.002), &[490.0], 100.0, 500.0)[0];
        }
        assert!((last - 490.0).abs() < 1e-6, "{last}");
    }
}
