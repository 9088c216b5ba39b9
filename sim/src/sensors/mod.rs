//! The sensors: motion capture on the base, encoders on the joints, and how velocities are
//! obtained. Sec. 4.1 overlays noise on the positions and "their derivatives"; a real
//! system has no velocity sensor there, so besides that model (`velocity_filter_cutoff: 0`)
//! velocities can be what a flight stack computes, the backward difference of the sampled
//! positions through a first-order low-pass filter at the cutoff `f_c`:
//!
//! `v[k] = v[k-1] + alpha ((x[k] - x[k-1]) / h - v[k-1])`, `alpha = 1 - exp(-2 pi f_c h)`,
//!
//! `h` the control period. Its lag (`1 / (2 pi f_c)`) and its amplified noise (standard
//! deviation `sigma alpha sqrt(2 / (2 - alpha)) / h` for white position noise `sigma`: at
//! 20 Hz and 500 Hz, 0.12 rad/s from 1 mrad of attitude noise) are the price.
//! Euler angles are differenced across their wrap.
//!
//! Motion capture can report the base `latency` late (the encoders are read at once); the
//! base is sensed at its frame's origin, which differs from the plant's state when the
//! plant's centre of mass is off the frame (`Draw::com_offset`); each encoder adds its zero
//! offset (`Draw::joint_offsets`).

mod imu;
mod motion_capture;
mod stack;
mod suite;
mod telemetry;

pub use imu::{BaseMotion, ImuConfig, ImuModel, ideal_reading};
pub use motion_capture::MotionCapture;
pub use stack::{FlightStack, HISTORY, NavigationFilter, NavigationTimes, Reading, navigation_times};
pub use suite::ImuSuite;
pub use telemetry::{Telemetry, TelemetryConfig};

use std::collections::VecDeque;

use skyarm_spec::linalg::{Mat3, Vec3};
use skyarm_spec::reference::{base_rotation, euler_rate_matrix};
use skyarm_spec::sample::Rng;

use crate::Scenario;

/// The base frame's `(q, qd)` for the plant's centre-of-mass state, `c` the centre of mass in
/// R: `p_O = p_c - R c`, `v_O = v_c - omega x (R c)`, `omega = T(eta) eta_dot`.
pub fn frame_state(q: &[f64], qd: &[f64], c: [f64; 3]) -> (Vec<f64>, Vec<f64>) {
    let (mut qf, mut qdf) = (q.to_vec(), qd.to_vec());
    if c == [0.0; 3] {
        return (qf, qdf);
    }
    let eta = [q[3], q[4], q[5]];
    let rc = base_rotation(eta).mul_vec(Vec3(c));
    let omega = euler_rate_matrix(eta).mul_vec(Vec3([qd[3], qd[4], qd[5]]));
    let v = omega.cross(rc);
    for k in 0..3 {
        qf[k] -= rc.0[k];
        qdf[k] -= v.0[k];
    }
    (qf, qdf)
}

/// The plant's centre-of-mass state at rest for the base frame at `q` (the inverse of
/// [`frame_state`] at zero velocity).
pub fn plant_state_at_rest(q: &[f64], c: [f64; 3]) -> Vec<f64> {
    let rc: Vec3<f64> = Mat3::from_rpy([q[3], q[4], q[5]]).mul_vec(Vec3(c));
    let mut out = q.to_vec();
    out.iter_mut().zip(rc.0).for_each(|(x, r)| *x += r);
    out
}

/// `x` to the nearest multiple of `step` (unchanged for a step of 0): encoders, commands.
pub(crate) fn quantize(x: f64, step: f64) -> f64 {
    if step > 0.0 { (x / step).round() * step } else { x }
}

/// `x - y` for angles, in `(-pi, pi]`.
fn angle_difference(x: f64, y: f64) -> f64 {
    let d = x - y;
    d - std::f64::consts::TAU * (d / std::f64::consts::TAU).round()
}

/// The sensor chain of one run.
#[derive(Clone)]
pub struct Sensors {
    /// The base frame's true `(t, q, qd)`, newest last, as long as the latency needs.
    history: VecDeque<(f64, Vec<f64>, Vec<f64>)>,
    /// The differentiated velocities' filter.
    velocities: Differentiator,
    joint_offsets: Vec<f64>,
    rng: Rng,
}

impl Sensors {
    pub fn new(rng: Rng, joint_offsets: Vec<f64>) -> Sensors {
        Sensors { history: VecDeque::new(), velocities: Differentiator::default(), joint_offsets, rng }
    }

    /// Calls `f` on every number the sensor chain carries between steps: the kept frame
    /// states and the differentiation's filter (a linearisation of the closed loop).
    pub fn visit_states(&mut self, f: &mut dyn FnMut(&mut f64)) {
        for (_, q, qd) in self.history.iter_mut() {
            q.iter_mut().chain(qd.iter_mut()).for_each(&mut *f);
        }
        self.velocities.visit_states(f);
    }

    /// Keeps the true frame state at time `t` (every integration step).
    pub fn record(&mut self, t: f64, q: Vec<f64>, qd: Vec<f64>, latency: f64) {
        self.history.push_back((t, q, qd));
        while self.history.len() > 2 && self.history[1].0 <= t - latency + 1e-12 {
            self.history.pop_front();
        }
    }

    /// What the controller reads at `t` (after [`Sensors::record`] of `t`).
    pub fn measure(&mut self, t: f64, s: &Scenario) -> (Vec<f64>, Vec<f64>) {
        let (_, now_q, now_qd) = self.history.back().expect("record before measure");
        let (mut q, mut qd) = (now_q.clone(), now_qd.clone());
        // The newest base sample at least `latency` old (the oldest kept at the start).
        let late = self.history.iter().rev().find(|(at, ..)| *at <= t - s.motion_capture_latency + 1e-12).unwrap_or(&self.history[0]);
        q[..6].copy_from_slice(&late.1[..6]);
        qd[..6].copy_from_slice(&late.2[..6]);
        for (j, offset) in self.joint_offsets.iter().enumerate() {
            q[6 + j] += offset;
        }
        let differentiate = s.velocity_filter_cutoff > 0.0;
        if s.sensor_noise {
            for k in 0..q.len() {
                let (pos, vel) = match k {
                    0..3 => (s.base_position_noise, s.base_velocity_noise),
                    3..6 => (s.base_attitude_noise, s.base_rate_noise),
                    _ => (0.0, s.joint_velocity_noise),
                };
                q[k] += pos * self.rng.gaussian();
                if !differentiate {
                    qd[k] += vel * self.rng.gaussian();
                }
                if k >= 6 {
                    q[k] = quantize(q[k], s.encoder_resolution);
                }
            }
        }
        if differentiate {
            qd = self.velocities.step(&q, 3..6, s.control_period, s.velocity_filter_cutoff);
        }
        (q, qd)
    }
}

/// Velocities by the filtered backward difference of sampled positions (the module's
/// equation), the coordinates in `angles` differenced across their wrap.
#[derive(Clone, Default)]
pub struct Differentiator {
    previous: Option<Vec<f64>>,
    velocity: Vec<f64>,
}

impl Differentiator {
    /// Calls `f` on the filter's memory: the last positions and the velocities.
    pub fn visit_states(&mut self, f: &mut dyn FnMut(&mut f64)) {
        self.previous.iter_mut().flatten().chain(self.velocity.iter_mut()).for_each(f);
    }

    /// The velocities after the positions `q` sampled `h` after the last; zero at the first.
    pub fn step(&mut self, q: &[f64], angles: std::ops::Range<usize>, h: f64, cutoff: f64) -> Vec<f64> {
        let alpha = 1.0 - (-std::f64::consts::TAU * cutoff * h).exp();
        match &self.previous {
            None => self.velocity = vec![0.0; q.len()],
            Some(previous) => {
                for k in 0..q.len() {
                    let dx = if angles.contains(&k) { angle_difference(q[k], previous[k]) } else { q[k] - previous[k] };
                    self.velocity[k] += alpha * (dx / h - self.velocity[k]);
                }
            }
        }
        self.previous = Some(q.to_vec());
        self.velocity.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A base frame moving at constant velocity, sensed without noise: after the filter's
    /// transient the differentiated velocity is the true one (a backward difference of a
    /// linear motion is exact; the filter's fixed point is its input), and with latency the
    /// positions are the ones `latency` ago.
    #[test]
    fn differentiated_velocities_and_latency() {
        let s = Scenario {
            sensor_noise: false,
            velocity_filter_cutoff: 30.0,
            motion_capture_latency: 0.005,
            control_period: 0.001,
            ..Scenario::default()
        };
        let mut sensors = Sensors::new(Rng::new(1), vec![0.01]);
        let v = [0.3, -0.2, 0.1, 0.05, -0.04, 3.0, 0.7];
        let mut last = (vec![], vec![]);
        for step in 0..2000 {
            let t = step as f64 * 0.001;
            // Yaw runs across the wrap at pi.
            let q: Vec<f64> =
                v.iter().enumerate().map(|(k, vk)| if k == 5 { angle_difference(3.0 + vk * t, 0.0) } else { vk * t }).collect();
            sensors.record(t, q, v.to_vec(), s.motion_capture_latency);
            last = sensors.measure(t, &s);
        }
        let t = 1.999;
        for (k, (measured, truth)) in last.1.iter().zip(v).enumerate() {
            // 2,000 steps of round-off on values ~1: 1e-9.
            assert!((measured - truth).abs() < 1e-9, "velocity {k}: {measured} against {truth}");
        }
        assert!((last.0[0] - v[0] * (t - 0.005)).abs() < 1e-12, "the base 5 ms late");
        assert!((last.0[6] - (v[6] * t + 0.01)).abs() < 1e-12, "the joint now, with its zero offset");
    }

    /// The documented noise of differentiated velocities: white position noise `sigma` through
    /// the difference and the filter has standard deviation `sigma alpha sqrt(2 / (2 - alpha)) / h`
    /// (0.12 rad/s for 1 mrad at 20 Hz and 500 Hz). Over 200,000 samples the estimate of a
    /// standard deviation is within ~0.5 % (its relative error is ~1/sqrt(2 N) per
    /// independent sample, and the filter correlates ~5 samples): 3 % is far outside chance.
    #[test]
    fn differentiated_noise_has_the_documented_size() {
        let s = Scenario { velocity_filter_cutoff: 20.0, control_period: 0.002, base_attitude_noise: 1e-3, ..Scenario::default() };
        let mut sensors = Sensors::new(Rng::new(9), vec![]);
        let n = 200_000;
        let mut sum_sq = 0.0;
        for step in 0..n {
            sensors.record(step as f64 * 0.002, vec![0.0; 6], vec![0.0; 6], 0.0);
            let (_, qd) = sensors.measure(step as f64 * 0.002, &s);
            if step >= 1000 {
                sum_sq += qd[3] * qd[3];
            }
        }
        let measured = (sum_sq / (n - 1000) as f64).sqrt();
        let alpha = 1.0 - (-std::f64::consts::TAU * 20.0 * 0.002f64).exp();
        let formula = 1e-3 * alpha * (2.0 / (2.0 - alpha)).sqrt() / 0.002;
        assert!((measured / formula - 1.0).abs() < 0.03, "measured {measured} against {formula}");
        assert!((formula - 0.118).abs() < 0.001, "the documented 0.12 rad/s: {formula}");
    }

    /// The frame's origin of a plant whose centre of mass is off the frame: at rest the two
    /// conversions are inverse; turning about z at rate w, the origin moves at `-w x R c`.
    #[test]
    fn frame_of_an_offset_centre_of_mass() {
        let c = [0.01, -0.02, 0.005];
        let q = [0.1, 0.2, 1.5, 0.05, -0.03, 0.4, 0.3];
        let (back, _) = frame_state(&plant_state_at_rest(&q, c), &[0.0; 7], c);
        for k in 0..7 {
            assert!((back[k] - q[k]).abs() < 1e-15, "coordinate {k}");
        }
        let level = [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0];
        let (_, qd) = frame_state(&level, &[0.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0], c);
        // omega = (0, 0, 2), R c = c: -omega x c = (2 c_y, -2 c_x, 0).
        assert_eq!([qd[0], qd[1], qd[2]], [2.0 * c[1], -2.0 * c[0], 0.0]);
    }
}
