//! Motion capture at its own rate: frame `k` is taken at `k / rate`, at the first integration
//! step at or after that instant (a rate that does not divide the step, 120 or 240 Hz at
//! 1 ms, takes its frames up to one step late: the jitter of a camera clock against the
//! flight computer's), stamped with that step's time, and arrives `latency` later. The pose
//! is the base frame's, with white noise on each position coordinate and a rotation
//! `Exp(n)` of white noise `n` on the attitude.

use std::collections::VecDeque;

use skyarm_controller::navigation::Fix;
use skyarm_controller::navigation::rotation::{add, exp, from_rpy, product};
use skyarm_spec::sample::Rng;

/// One trial's motion-capture system.
#[derive(Clone)]
pub struct MotionCapture {
    rate: f64,
    latency: f64,
    /// Per-axis standard deviations (0 without sensor noise).
    position_noise: f64,
    attitude_noise: f64,
    next_frame: u64,
    in_flight: VecDeque<(f64, Fix<f64>)>,
    rng: Rng,
}

impl MotionCapture {
    pub fn new(rate: f64, latency: f64, noise: (f64, f64), rng: Rng) -> MotionCapture {
        MotionCapture { rate, latency, position_noise: noise.0, attitude_noise: noise.1, next_frame: 0, in_flight: VecDeque::new(), rng }
    }

    /// Takes a frame at `t` of the base frame's `q` (position and roll-pitch-yaw) when one is
    /// due, stamped `stamp_us`.
    pub fn capture(&mut self, t: f64, stamp_us: u64, q: &[f64]) {
        if (self.next_frame as f64) / self.rate > t + 1e-9 {
            return;
        }
        while (self.next_frame as f64) / self.rate <= t + 1e-9 {
            self.next_frame += 1;
        }
        let rng = &mut self.rng;
        let mut noise = |sigma: f64| -> [f64; 3] { core::array::from_fn(|_| if sigma > 0.0 { sigma * rng.gaussian() } else { 0.0 }) };
        let position = add([q[0], q[1], q[2]], noise(self.position_noise));
        let attitude = product(from_rpy([q[3], q[4], q[5]]), exp(noise(self.attitude_noise)));
        self.in_flight.push_back((t + self.latency, Fix { stamp_us, position, attitude }));
    }

    pub fn latency(&self) -> f64 {
        self.latency
    }

    /// Calls `f` on the poses of the frames in flight (a closed loop's linearisation).
    pub fn visit_states(&mut self, f: &mut dyn FnMut(&mut f64)) {
        for (_, fix) in self.in_flight.iter_mut() {
            fix.position.iter_mut().chain(&mut fix.attitude).for_each(&mut *f);
        }
    }

    /// The frames that have arrived by `t`, oldest first.
    pub fn arrived(&mut self, t: f64) -> impl Iterator<Item = Fix<f64>> + '_ {
        let count = self.in_flight.iter().take_while(|(at, _)| *at <= t + 1e-9).count();
        self.in_flight.drain(..count).map(|(_, fix)| fix)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 120 Hz on a 1 ms step: 120 frames a second, each at the first step at or after its
    /// instant (never more than a step late), each arriving 5 ms after its stamp.
    #[test]
    fn a_rate_that_does_not_divide_the_step() {
        let mut mocap = MotionCapture::new(120.0, 0.005, (0.0, 0.0), Rng::new(1));
        let mut frames = Vec::new();
        for step in 0..=1000u64 {
            let t = step as f64 * 1e-3;
            mocap.capture(t, step * 1000, &[0.0; 6]);
            frames.extend(mocap.arrived(t).map(|f| (t, f.stamp_us)));
        }
        // Frames 0..=119 are taken within the first second; the last arrives at 0.9967 s.
        assert_eq!(frames.len(), 120);
        for (k, (arrived, stamp)) in frames.iter().enumerate() {
            let taken = *stamp as f64 * 1e-6;
            let instant = k as f64 / 120.0;
            assert!(taken >= instant - 1e-9 && taken < instant + 1e-3, "frame {k} taken at {taken}");
            assert!((arrived - taken - 0.005).abs() < 1e-3 + 1e-9, "frame {k} arrived at {arrived}");
        }
    }
}
