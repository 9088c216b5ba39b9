//! The flight stack's sensing with the IMU suite: what a flight computer does with its
//! sensors' readings, and nothing else (it never sees the plant): the navigation filter
//! (`skyarm_controller::navigation`) takes the IMU samples and the motion-capture fixes, the
//! joint velocities are the encoders' filtered backward differences (`Differentiator`), and
//! the law reads the filter's base estimate beside the encoders' angles.

use skyarm_controller::Real;
use skyarm_controller::navigation::{Estimate, Fix, Health, Imu, Navigation, NavigationSettings};

use super::Differentiator;

/// Kept filter states: 64 IMU samples, 64 ms of latency at 1 kHz.
pub const HISTORY: usize = 64;

/// A sensor's reading as the flight computer receives it.
#[derive(Clone, Debug, PartialEq)]
pub enum Reading {
    Imu(Imu<f64>),
    Fix(Fix<f64>),
    /// The joints' angles (or prismatic positions) at a control step.
    Encoders(Vec<f64>),
}

/// The navigation filter in either precision, behind f64.
pub trait NavigationFilter: Send {
    fn propagate(&mut self, sample: &Imu<f64>);
    fn fix(&mut self, fix: &Fix<f64>);
    fn estimate(&self) -> Estimate<f64>;
    fn base_state(&self) -> ([f64; 6], [f64; 6]);
    fn health(&self) -> Health;
}

fn narrow<T: Real, const N: usize>(x: [f64; N]) -> [T; N] {
    x.map(T::from_f64)
}

fn widen<T: Real, const N: usize>(x: [T; N]) -> [f64; N] {
    x.map(T::to_f64)
}

impl<T: Real + Send, const H: usize> NavigationFilter for Navigation<T, H> {
    fn propagate(&mut self, s: &Imu<f64>) {
        Navigation::propagate(self, &Imu { stamp_us: s.stamp_us, gyro: narrow(s.gyro), accel: narrow(s.accel) });
    }
    fn fix(&mut self, f: &Fix<f64>) {
        Navigation::fix(self, &Fix { stamp_us: f.stamp_us, position: narrow(f.position), attitude: narrow(f.attitude) });
    }
    fn estimate(&self) -> Estimate<f64> {
        let e = Navigation::estimate(self);
        Estimate {
            position: widen(e.position),
            velocity: widen(e.velocity),
            rpy: widen(e.rpy),
            rpy_rate: widen(e.rpy_rate),
            angular_velocity: widen(e.angular_velocity),
            angular_acceleration: widen(e.angular_acceleration),
            position_sigma: widen(e.position_sigma),
            velocity_sigma: widen(e.velocity_sigma),
            attitude_sigma: widen(e.attitude_sigma),
        }
    }
    fn base_state(&self) -> ([f64; 6], [f64; 6]) {
        let (q, qd) = Navigation::base_state(self);
        (widen(q), widen(qd))
    }
    fn health(&self) -> Health {
        Navigation::health(self)
    }
}

/// The flight computer's sensing.
pub struct FlightStack {
    pub filter: Box<dyn NavigationFilter>,
    joints: Differentiator,
    encoders: Option<Vec<f64>>,
    control_period: f64,
    cutoff: f64,
}

impl FlightStack {
    /// `single`: the filter in f32, as a Cortex-M4F runs it.
    pub fn new(settings: NavigationSettings, single: bool, control_period: f64, cutoff: f64) -> FlightStack {
        let filter: Box<dyn NavigationFilter> =
            if single { Box::new(Navigation::<f32, HISTORY>::new(settings)) } else { Box::new(Navigation::<f64, HISTORY>::new(settings)) };
        FlightStack { filter, joints: Differentiator::default(), encoders: None, control_period, cutoff }
    }

    pub fn read(&mut self, reading: &Reading) {
        match reading {
            Reading::Imu(sample) => self.filter.propagate(sample),
            Reading::Fix(fix) => self.filter.fix(fix),
            Reading::Encoders(angles) => self.encoders = Some(angles.clone()),
        }
    }

    /// What the law reads at a control step, after the step's encoder reading: the filter's
    /// base and the encoders' joints, the joints' velocities differentiated.
    pub fn measure(&mut self) -> (Vec<f64>, Vec<f64>) {
        let angles = self.encoders.take().expect("the encoders are read at every control step");
        let rates = self.joints.step(&angles, 0..0, self.control_period, self.cutoff);
        let (base, base_rates) = self.filter.base_state();
        (base.iter().chain(&angles).copied().collect(), base_rates.iter().chain(&rates).copied().collect())
    }
}
