//! The IMU suite's sensors, the only part of the IMU suite that reads the plant: the IMU
//! (`imu.rs`) at its rate, motion capture at its own (`motion_capture.rs`), the encoders at
//! the control rate (zero offsets, quantisation). They hand the flight stack (`stack.rs`)
//! [`Reading`]s and nothing else. Stamps count microseconds from the start of the alignment
//! (the flight computer's clock), `alignment` seconds before the run's `t = 0`.

use skyarm_controller::navigation::NavigationSettings;
use skyarm_spec::sample::Rng;

use super::imu::{BaseMotion, ImuConfig, ImuModel};
use super::motion_capture::MotionCapture;
use super::quantize;
use super::stack::{FlightStack, Reading};
use super::telemetry::Telemetry;
use crate::Scenario;

/// One trial's IMU suite.
#[derive(Clone)]
pub struct ImuSuite {
    imu: ImuModel,
    mocap: MotionCapture,
    /// Integration steps per IMU sample.
    imu_steps: usize,
    alignment: f64,
    joint_offsets: Vec<f64>,
    encoder_resolution: f64,
    telemetry: Option<Telemetry>,
}

impl ImuSuite {
    pub fn new(s: &Scenario, config: &ImuConfig, rng: Rng, joint_offsets: Vec<f64>) -> ImuSuite {
        let noise = s.sensor_noise;
        let mocap_noise = if noise { (s.base_position_noise, s.base_attitude_noise) } else { (0.0, 0.0) };
        let rate = if s.motion_capture_rate > 0.0 { s.motion_capture_rate } else { 1.0 / s.control_period };
        let imu_steps = ((1.0 / config.rate / s.sim_dt).round() as usize).max(1);
        // The outputs' words are the scenario's quantisation (off for a linearisation).
        let words = if s.quantization { (config.gyro_resolution, config.accel_resolution) } else { (0.0, 0.0) };
        let config = ImuConfig { gyro_resolution: words.0, accel_resolution: words.1, ..config.clone() };
        ImuSuite {
            imu: ImuModel::new(&config, noise, rng.fork(1)),
            mocap: MotionCapture::new(rate, s.motion_capture_latency, mocap_noise, rng.fork(2)),
            imu_steps,
            alignment: config.alignment,
            joint_offsets,
            encoder_resolution: if noise { s.encoder_resolution } else { 0.0 },
            telemetry: config.rotor_telemetry.map(|c| Telemetry::new(c, noise, rng.fork(3))),
        }
    }

    /// What the flight stack's filter is told: the IMU's mounting and datasheet figures, the
    /// motion capture's noise (floors keep its covariances positive with the noise off).
    pub fn navigation_settings(s: &Scenario, config: &ImuConfig) -> NavigationSettings {
        NavigationSettings {
            imu_rotation: config.axes(),
            imu_position: config.position,
            gyro_noise_density: config.gyro_noise_density.max(1e-6),
            accel_noise_density: config.accel_noise_density.max(1e-5),
            gyro_bias_walk: config.gyro_bias_walk.max(1e-7),
            accel_bias_walk: config.accel_bias_walk.max(1e-6),
            gyro_bias_sigma: config.gyro_bias.max(1e-5),
            accel_bias_sigma: config.accel_bias.max(1e-4),
            position_noise: s.base_position_noise.max(1e-5),
            attitude_noise: s.base_attitude_noise.max(1e-5),
            ..NavigationSettings::default()
        }
    }

    /// Calls `f` on every number the sensors carry between control periods (a closed loop's
    /// linearisation): the frames and reports in flight. The IMU keeps nothing: its biases
    /// and scale factors are the trial's constants, not states.
    pub fn visit_states(&mut self, f: &mut dyn FnMut(&mut f64)) {
        self.mocap.visit_states(f);
        if let Some(telemetry) = self.telemetry.as_mut() {
            telemetry.visit_states(f);
        }
    }

    /// How many of the filter's newest kept states a fix can start from: a frame that has
    /// not arrived was taken at most the motion capture's latency ago (and two more).
    pub fn fix_reach(&self) -> usize {
        (self.mocap.latency() / self.imu.period()).ceil() as usize + 2
    }

    /// The sensors' clock at `t`, µs.
    pub(crate) fn stamp(&self, t: f64) -> u64 {
        ((t + self.alignment) * 1e6).round() as u64
    }

    /// The readings of the base's sensors at integration step `step` (time `t`): an IMU sample
    /// when one is due, of the base in `motion`; a motion-capture frame of the base frame's
    /// `frame_q` when one is due; the frames that arrive.
    pub fn base_readings(&mut self, step: usize, t: f64, frame_q: &[f64], motion: &BaseMotion, out: &mut Vec<Reading>) {
        if step > 0 && step.is_multiple_of(self.imu_steps) {
            out.push(Reading::Imu(self.imu.sample_stamped(self.stamp(t), motion)));
        }
        self.mocap.capture(t + self.alignment, self.stamp(t), frame_q);
        out.extend(self.mocap.arrived(t + self.alignment).map(Reading::Fix));
    }

    /// At a control step at `t`: the ESCs measure the rotors' reached `speeds`, and the
    /// reports that have arrived.
    pub fn rotor_readings(&mut self, t: f64, speeds: &[f64], out: &mut Vec<Reading>) {
        let stamp = self.stamp(t);
        if let Some(telemetry) = self.telemetry.as_mut() {
            telemetry.measure(t, stamp, speeds);
            out.extend(telemetry.arrived(t).map(|(stamp, speeds)| Reading::Rotors(stamp, speeds)));
        }
    }

    /// The encoders' reading of the plant's joints `q[6..]`.
    pub fn encoders(&self, q: &[f64]) -> Reading {
        let offset = |j: usize| self.joint_offsets.get(j).copied().unwrap_or(0.0);
        Reading::Encoders(q[6..].iter().enumerate().map(|(j, x)| quantize(x + offset(j), self.encoder_resolution)).collect())
    }

    /// The alignment: the platform at rest at the base frame's `frame_q0` for `alignment`
    /// seconds before the run, its sensors read by `stack` (the run starts at its last sample).
    /// Returns the readings, in the order taken.
    pub fn align(&mut self, frame_q0: &[f64], reference: [f64; 3], stack: &mut FlightStack) -> Vec<Reading> {
        let rest = BaseMotion::from_coordinates(frame_q0, &[0.0; 6], &[0.0; 6], reference);
        let period = self.imu.period();
        let samples = (self.alignment / period).round() as usize;
        let mut readings = Vec::new();
        for k in 0..samples {
            let t = (k as f64) * period - self.alignment;
            if k > 0 {
                readings.push(Reading::Imu(self.imu.sample_stamped(self.stamp(t), &rest)));
            }
            self.mocap.capture(t + self.alignment, self.stamp(t), frame_q0);
            readings.extend(self.mocap.arrived(t + self.alignment).map(Reading::Fix));
        }
        // The sample at t = 0 closes the alignment.
        readings.push(Reading::Imu(self.imu.sample_stamped(self.stamp(0.0), &rest)));
        readings.iter().for_each(|r| stack.read(r));
        readings
    }
}
