//! Each rotor's time constant identified in flight from the ESCs' speed reports (telemetry),
//! for the rotor lead (`rotor_lead.rs`), whose zero cancels a rotor's lag only as well as it
//! knows the rotor's time constant:
//!
//! `w[j+1] - w[j] = b (c[j-D] - w[j])`, `b = 1 - exp(-h / tau)`,
//!
//! the first-order lag over a control period `h` with the command held (exact), `c[j-D]` the
//! speed commanded `D` periods before it reached the rotor (the link's delay). Estimated per
//! rotor by instrumental variables with exponential forgetting `l` and a prior `b_0` of
//! weight `W` that never fades (with no excitation, hover at a steady speed, the estimate
//! returns to the prior instead of wandering on noise):
//!
//! `b_hat = (W b_0 + S_zy) / (W + S_zx)`, `S_zy <- l S_zy + z_j y_j`, `S_zx <- l S_zx + z_j x_j`,
//!
//! `x_j = c[j-D] - w[j]` and `y_j = w[j+1] - w[j]` from the reports, the instrument
//! `z_j = c[j-D] - w_hat[j]` from the auxiliary model `w_hat[j+1] = w_hat[j] + b_hat x_hat_j`
//! driven by the commands alone. Why an instrument: a report's noise `n_j` is in both `x_j`
//! and `y_j`, so least squares converges to `(S_xy + s^2) / (S_xx + s^2)` per sample, toward
//! 1; the model's speed is uncorrelated with the reports' noise. The estimate is held within
//! `[tau_0 / 2, 2 tau_0]` of the lead's nominal `tau_0`.

use skyarm_model::Real;

/// Commands kept: enough for the link's delay and the reports' age (`D + age + 1 <= 16`).
pub const HISTORY: usize = 16;

/// Settings (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RotorIdentification {
    /// The forgetting's time constant, s: `l = 1 - h / memory`.
    pub memory: f64,
    /// `W`, (rad/s)^2: the prior's weight, worth `W / x^2` reports at a speed error `x`.
    pub prior: f64,
    /// The commands' delay to the rotors, s (the flight stack's link; a whole number of
    /// control periods, rounded).
    pub delay: f64,
}

impl Default for RotorIdentification {
    /// A rotor's lag does not change within a flight (a battery's sag moves it over
    /// minutes): 10 s of memory average the reports' noise (with commands moving 2 rad/s per
    /// period, as at hover, 1 s leaves errors up to 10 %, 20 s up to 5 %; in the study's
    /// flights 10 s finds every rotor within 2.4 %). The prior weighs what ten reports 15 rad/s
    /// off do; the link's 4 ms is the study's.
    fn default() -> Self {
        RotorIdentification { memory: 10.0, prior: 2000.0, delay: 0.004 }
    }
}

/// The identification's constants in the law's precision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IdentificationCoefficients<T> {
    forget: T,
    prior: T,
    /// `b_0` and the range `b` is held in.
    nominal: T,
    range: (T, T),
    delay: usize,
}

impl<T: Real> IdentificationCoefficients<T> {
    /// For a lead that assumes `time_constant` (s) at the control period `h`.
    pub fn new(s: &RotorIdentification, time_constant: f64, h: f64) -> Self {
        let b = |tau: f64| 1.0 - libm::exp(-h / tau);
        IdentificationCoefficients {
            forget: T::from_f64(1.0 - h / s.memory),
            prior: T::from_f64(s.prior),
            nominal: T::from_f64(b(time_constant)),
            range: (T::from_f64(b(2.0 * time_constant)), T::from_f64(b(0.5 * time_constant))),
            delay: libm::round(s.delay / h) as usize,
        }
    }
}

/// The identification's state, one lane per rotor.
#[derive(Clone, Copy, Debug)]
pub struct IdentificationState<T, const NU: usize> {
    /// The speeds commanded, `sent` of them so far, the newest at `(sent - 1) % HISTORY`.
    commands: [[T; NU]; HISTORY],
    sent: usize,
    /// The newest report: its step and speeds, and the auxiliary model's speeds then.
    last: Option<(usize, [T; NU], [T; NU])>,
    /// `S_zx`, `S_zy` and `b_hat`.
    sums: [(T, T); NU],
    b: Option<[T; NU]>,
}

impl<T: Real, const NU: usize> Default for IdentificationState<T, NU> {
    fn default() -> Self {
        IdentificationState { commands: [[T::ZERO; NU]; HISTORY], sent: 0, last: None, sums: [(T::ZERO, T::ZERO); NU], b: None }
    }
}

impl<T: Real, const NU: usize> IdentificationState<T, NU> {
    /// The speeds commanded this step (after the lead and its clamp).
    pub fn record(&mut self, commanded: &[T; NU]) {
        self.commands[self.sent % HISTORY] = *commanded;
        self.sent += 1;
    }

    /// `b_hat` per rotor (`b_0` before the first report).
    pub fn b(&self, c: &IdentificationCoefficients<T>) -> [T; NU] {
        self.b.unwrap_or([c.nominal; NU])
    }

    /// The speed commanded at step `j` as it reached the rotors over `[j, j + 1]` (before the
    /// first command arrives the rotors hold the first), if still kept.
    fn applied(&self, c: &IdentificationCoefficients<T>, j: usize) -> Option<[T; NU]> {
        let sent_at = j.saturating_sub(c.delay);
        (sent_at < self.sent && self.sent - sent_at <= HISTORY).then(|| self.commands[sent_at % HISTORY])
    }

    /// The ESCs' report of the speeds the rotors had `age` control steps before this one
    /// (before this step's command is recorded). Non-finite reports are ignored.
    pub fn report(&mut self, c: &IdentificationCoefficients<T>, age: usize, speeds: &[T; NU]) {
        if !speeds.iter().all(|w| w.is_finite()) || age > self.sent {
            return;
        }
        let j = self.sent - age;
        let mut model = *speeds;
        if let Some((step, previous, previous_model)) = self.last
            && step + 1 == j
            && let Some(command) = self.applied(c, step)
        {
            let mut b = self.b(c);
            for k in 0..NU {
                let x = command[k] - previous[k];
                let y = speeds[k] - previous[k];
                let z = command[k] - previous_model[k];
                let (sx, sy) = self.sums[k];
                let sums = (c.forget * sx + z * x, c.forget * sy + z * y);
                self.sums[k] = sums;
                b[k] = ((c.prior * c.nominal + sums.1) / (c.prior + sums.0)).clamp(c.range.0, c.range.1);
                model[k] = previous_model[k] + b[k] * z;
            }
            self.b = Some(b);
        }
        self.last = Some((j, *speeds, model));
    }
}

/// The time constant (s) of a rotor whose `b` is `b` at the period `h`: `-h / ln(1 - b)`.
pub fn time_constant<T: Real>(b: T, h: f64) -> f64 {
    -h / libm::log(1.0 - b.to_f64())
}

#[cfg(test)]
mod tests {
    use super::*;
    use skyarm_spec::sample::Rng;
    use std::collections::VecDeque;

    /// Flies six first-order rotors behind a 2-period link, their speeds reported 2 periods
    /// late with `noise` rad/s; commands a random walk of `step` rad/s per period about 380.
    fn fly(taus: [f64; 6], step: f64, noise: f64, periods: usize, prior: f64) -> [f64; 6] {
        fly_with(taus, step, noise, periods, RotorIdentification { prior, ..RotorIdentification::default() })
    }

    fn fly_with(taus: [f64; 6], step: f64, noise: f64, periods: usize, settings: RotorIdentification) -> [f64; 6] {
        let h = 0.002;
        let c = IdentificationCoefficients::<f64>::new(&settings, 0.025, h);
        let mut rng = Rng::new(7);
        let mut state = IdentificationState::<f64, 6>::default();
        let (mut w, mut command) = ([380.0; 6], [380.0; 6]);
        let mut link = VecDeque::from([[380.0; 6]; 2]);
        let mut reports = VecDeque::new();
        for n in 0..periods {
            reports.push_back(w.map(|s| s + noise * rng.gaussian()));
            if reports.len() > 2 {
                state.report(&c, 2, &reports.pop_front().unwrap());
            }
            // The first command is what the link holds before it arrives (as the simulator's).
            if n > 0 {
                command = command.map(|s| (s + step * rng.gaussian()).clamp(300.0, 460.0));
            }
            state.record(&command);
            link.push_back(command);
            let applied = link.pop_front().unwrap();
            for k in 0..6 {
                w[k] += (1.0 - (-h / taus[k]).exp()) * (applied[k] - w[k]);
            }
        }
        state.b(&c).map(|b| time_constant(b, h))
    }

    /// Lags from 15 to 40 ms (the lead assumes 25), commands moving as a flight's do, the
    /// ESCs' 2 rad/s of noise: after 3 s each estimate is within 3 % of its rotor's (the
    /// estimate's spread over seeds is about 1 %; a lost period of delay puts it 20 % off).
    #[test]
    fn finds_each_rotors_lag_through_noise_and_delay() {
        let taus = [0.015, 0.02, 0.025, 0.03, 0.035, 0.04];
        let found = fly(taus, 20.0, 2.0, 1500, RotorIdentification::default().prior);
        for k in 0..6 {
            assert!((found[k] / taus[k] - 1.0).abs() < 0.03, "rotor {k}: {} s against {}", found[k], taus[k]);
        }
    }

    /// Noise-free reports of exact first-order rotors and no prior to pull: the instrument's
    /// model then is the rotors, and the estimate is their time constant to round-off (sums
    /// of ~1e3 products of ~50 rad/s, 1e-9 relative).
    #[test]
    fn is_exact_on_exact_data() {
        let taus = [0.02, 0.03, 0.022, 0.028, 0.025, 0.018];
        let found = fly(taus, 20.0, 0.0, 5000, 1e-12);
        for k in 0..6 {
            assert!((found[k] / taus[k] - 1.0).abs() < 1e-9, "rotor {k}: {} s against {}", found[k], taus[k]);
        }
    }

    /// At a steady command (hover) there is nothing to identify: the estimate stays at the
    /// prior rather than following the noise (within 5 % after 10 s of 2 rad/s reports).
    #[test]
    fn holds_the_prior_without_excitation() {
        let found = fly([0.04; 6], 0.0, 2.0, 5000, RotorIdentification::default().prior);
        for (k, tau) in found.iter().enumerate() {
            assert!((tau / 0.025 - 1.0).abs() < 0.05, "rotor {k}: {tau} s");
        }
    }
}
