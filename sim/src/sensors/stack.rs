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
    /// The ESCs' report of the rotors' speeds (rad/s), stamped when measured.
    Rotors(u64, Vec<f64>),
}

/// The navigation filter in either precision, behind f64.
pub trait NavigationFilter: Send {
    fn propagate(&mut self, sample: &Imu<f64>);
    fn fix(&mut self, fix: &Fix<f64>);
    fn estimate(&self) -> Estimate<f64>;
    fn base_state(&self) -> ([f64; 6], [f64; 6]);
    fn health(&self) -> Health;
    fn clone_box(&self) -> Box<dyn NavigationFilter>;
    /// `Navigation::visit_states`, in f64.
    fn visit_states(&mut self, slots: usize, f: &mut dyn FnMut(&mut f64));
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
    fn clone_box(&self) -> Box<dyn NavigationFilter> {
        Box::new(self.clone())
    }
    fn visit_states(&mut self, slots: usize, f: &mut dyn FnMut(&mut f64)) {
        Navigation::visit_states(self, slots, &mut crate::flight::widened(f));
    }
}

impl Clone for Box<dyn NavigationFilter> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// The flight computer's sensing.
#[derive(Clone)]
pub struct FlightStack {
    pub filter: Box<dyn NavigationFilter>,
    joints: Differentiator,
    encoders: Option<Vec<f64>>,
    /// The newest rotor-speed report (stamp, speeds) the law has not been given yet.
    pub rotor_speeds: Option<(u64, Vec<f64>)>,
    control_period: f64,
    cutoff: f64,
}

impl FlightStack {
    /// `single`: the filter in f32, as a Cortex-M4F runs it.
    pub fn new(settings: NavigationSettings, single: bool, control_period: f64, cutoff: f64) -> FlightStack {
        let filter: Box<dyn NavigationFilter> =
            if single { Box::new(Navigation::<f32, HISTORY>::new(settings)) } else { Box::new(Navigation::<f64, HISTORY>::new(settings)) };
        FlightStack { filter, joints: Differentiator::default(), encoders: None, rotor_speeds: None, control_period, cutoff }
    }

    pub fn read(&mut self, reading: &Reading) {
        match reading {
            Reading::Imu(sample) => self.filter.propagate(sample),
            Reading::Fix(fix) => self.filter.fix(fix),
            Reading::Encoders(angles) => self.encoders = Some(angles.clone()),
            Reading::Rotors(stamp, speeds) => self.rotor_speeds = Some((*stamp, speeds.clone())),
        }
    }

    /// Calls `f` on every number the stack carries between control periods (a closed loop's
    /// linearisation): the filter's `slots` newest states, the joints' differentiation, a
    /// rotor report not yet given to the law.
    pub fn visit_states(&mut self, slots: usize, f: &mut dyn FnMut(&mut f64)) {
        self.filter.visit_states(slots, f);
        self.joints.visit_states(f);
        if let Some((_, speeds)) = self.rotor_speeds.as_mut() {
            speeds.iter_mut().for_each(f);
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

/// What one IMU sample and one motion-capture fix cost the flight computer, ns (medians over
/// rounds of the mean per call): a filter at hover takes samples at 1 kHz and a fix every 10
/// samples, 5 samples late (the latency of the study's motion capture): a fix is its update
/// and 5 nominal steps again, a sample its nominal step and one or two covariance steps (two
/// while the covariances catch up after a fix).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct NavigationTimes {
    pub propagate: f64,
    pub fix: f64,
}

/// [`NavigationTimes`] of the filter in `T` with `H` states kept.
pub fn navigation_times<T: Real, const H: usize>(rounds: usize) -> NavigationTimes {
    use std::hint::black_box;
    let config = super::ImuConfig::default();
    let settings = NavigationSettings { imu_rotation: config.axes(), imu_position: config.position, ..NavigationSettings::default() };
    let hover = [0.0, 0.0, 1.5, 0.0, 0.0, 0.3];
    let rest = super::BaseMotion::from_coordinates(&hover, &[0.0; 6], &[0.0; 6], [0.0; 3]);
    let mut imu = super::ImuModel::new(&config, true, skyarm_spec::sample::Rng::new(5));
    let mut mocap = super::MotionCapture::new(100.0, 0.0, (3e-4, 1e-3), skyarm_spec::sample::Rng::new(6));
    // A second of readings, played again with their stamps shifted a second each time.
    let samples: Vec<Imu<f64>> = (1..=1000).map(|k| imu.sample_stamped(k * 1000, &rest)).collect();
    let fixes: Vec<Fix<f64>> = (0..100)
        .map(|k| {
            mocap.capture(k as f64 * 0.01, k * 10_000, &hover);
            mocap.arrived(k as f64 * 0.01).next().expect("a frame every 10 ms")
        })
        .collect();
    let narrow = |x: [f64; 3]| x.map(T::from_f64);
    let sample = move |k: u64| {
        let s = &samples[(k % 1000) as usize];
        Imu { stamp_us: s.stamp_us + 1_000_000 * (k / 1000), gyro: narrow(s.gyro), accel: narrow(s.accel) }
    };
    let fix = move |k: u64| {
        let f = &fixes[(k % 100) as usize];
        Fix { stamp_us: f.stamp_us + 1_000_000 * (k / 100), position: narrow(f.position), attitude: f.attitude.map(T::from_f64) }
    };
    let mut filter = Box::new(Navigation::<T, H>::new(settings));
    filter.start(&fix(0));
    (1..=2000).for_each(|k| filter.propagate(&sample(k)));
    // Each call timed on its own (Instant costs ~25 ns here, inside both figures).
    let mut cycle = 201u64;
    let (mut propagate, mut update) = (Vec::with_capacity(rounds), Vec::with_capacity(rounds));
    for round in 0..=rounds {
        let (mut p, mut f) = (0.0, 0.0);
        for _ in 0..100 {
            for j in 0..10 {
                let s = sample(10 * cycle - 4 + j);
                let start = std::time::Instant::now();
                filter.propagate(black_box(&s));
                p += start.elapsed().as_nanos() as f64;
            }
            // The fix taken 5 samples before the newest.
            let x = fix(cycle);
            let start = std::time::Instant::now();
            black_box(filter.fix(black_box(&x)));
            f += start.elapsed().as_nanos() as f64;
            black_box(filter.estimate());
            cycle += 1;
        }
        // The first round warms up.
        if round > 0 {
            propagate.push(p / 1000.0);
            update.push(f / 100.0);
        }
    }
    NavigationTimes { propagate: crate::timing::median(&propagate), fix: crate::timing::median(&update) }
}
