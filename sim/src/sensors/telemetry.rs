//! Rotor-speed feedback (ESC telemetry): each rotor's reached speed as its ESC reports it,
//! every control period, with white noise and a delay (a DShot telemetry frame, or the
//! ESC's serial report, arrives a few milliseconds after the speed it measured). Off unless
//! the scenario's `imu.rotor_telemetry` asks for it; for laws that use the applied wrench
//! (INDI, CONTROL.md): the flight stack keeps the newest report.

use std::collections::VecDeque;

use skyarm_spec::sample::Rng;

/// The telemetry's noise (rad/s, one sigma) and delay (s).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TelemetryConfig {
    pub noise: f64,
    pub delay: f64,
}

impl Default for TelemetryConfig {
    /// An ESC's electrical-speed report: 2 rad/s of noise (a tenth of a per cent at hover's
    /// ~380 rad/s), 4 ms late.
    fn default() -> Self {
        TelemetryConfig { noise: 2.0, delay: 0.004 }
    }
}

/// One trial's telemetry: reports in flight, newest last.
#[derive(Clone)]
pub struct Telemetry {
    config: TelemetryConfig,
    noise: bool,
    in_flight: VecDeque<(f64, u64, Vec<f64>)>,
    rng: Rng,
}

impl Telemetry {
    pub fn new(config: TelemetryConfig, noise: bool, rng: Rng) -> Telemetry {
        Telemetry { config, noise, in_flight: VecDeque::new(), rng }
    }

    /// Measures the reached `speeds` at `t` (stamped `stamp_us`).
    pub fn measure(&mut self, t: f64, stamp_us: u64, speeds: &[f64]) {
        let sigma = if self.noise { self.config.noise } else { 0.0 };
        let reported = speeds.iter().map(|w| w + if sigma > 0.0 { sigma * self.rng.gaussian() } else { 0.0 }).collect();
        self.in_flight.push_back((t + self.config.delay, stamp_us, reported));
    }

    /// Calls `f` on the speeds of the reports in flight (a closed loop's linearisation).
    pub fn visit_states(&mut self, f: &mut dyn FnMut(&mut f64)) {
        self.in_flight.iter_mut().flat_map(|(_, _, speeds)| speeds.iter_mut()).for_each(f);
    }

    /// The reports that have arrived by `t`, oldest first: `(stamp_us, speeds)`.
    pub fn arrived(&mut self, t: f64) -> impl Iterator<Item = (u64, Vec<f64>)> + '_ {
        let count = self.in_flight.iter().take_while(|(at, ..)| *at <= t + 1e-9).count();
        self.in_flight.drain(..count).map(|(_, stamp, speeds)| (stamp, speeds))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A report arrives `delay` after its stamp with the speeds it measured (no noise), and
    /// its noise has the configured size (20,000 reports: the estimate of a standard
    /// deviation is within 1 % of it with ~95 % probability per 0.5 %; 3 % is far outside
    /// chance).
    #[test]
    fn reports_arrive_late_with_their_noise() {
        let mut quiet = Telemetry::new(TelemetryConfig { noise: 2.0, delay: 0.004 }, false, Rng::new(1));
        quiet.measure(0.010, 10_000, &[380.0, 381.0]);
        assert_eq!(quiet.arrived(0.0139).count(), 0, "not before its delay");
        assert_eq!(quiet.arrived(0.014).collect::<Vec<_>>(), vec![(10_000, vec![380.0, 381.0])]);
        let mut noisy = Telemetry::new(TelemetryConfig::default(), true, Rng::new(2));
        let mut sum_sq = 0.0;
        for k in 0..20_000u64 {
            noisy.measure(k as f64 * 0.002, k * 2000, &[400.0]);
            for (_, speeds) in noisy.arrived(k as f64 * 0.002) {
                sum_sq += (speeds[0] - 400.0).powi(2);
            }
        }
        let sigma = (sum_sq / 19_998.0).sqrt();
        assert!((sigma / 2.0 - 1.0).abs() < 0.03, "noise {sigma} rad/s against 2");
    }
}
