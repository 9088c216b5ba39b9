//! The navigation filter: an error-state Kalman filter (Sola, "Quaternion kinematics for the
//! error-state Kalman filter", 2017, Sec. 5-7; the filter of PX4's EKF2 without its GPS,
//! magnetometer and wind states) that fuses a strapdown IMU on the base with motion-capture
//! fixes of the base's pose.
//!
//! Nominal state `x = (p, v, q, b_g, b_a)`: the IMU's position and velocity in world axes,
//! the base's attitude (unit quaternion, base to world), gyro and accelerometer biases in
//! base axes. Error state `dx = (dp, dv, dtheta, db_g, db_a)` (15), `R_true = R Exp(dtheta)`,
//! with covariance `P`. Every IMU sample propagates both (`propagate.rs`); a fix corrects
//! them (`fix.rs`).
//!
//! Latency: a fix is stamped with when it was taken, not when it arrived. The filter keeps
//! its last `H` states with the IMU samples that led to each; a late fix is applied to the
//! state of its stamp (the newest kept at or before it) and the samples since are propagated
//! again, so a fix `d` late ends in the same state as the same fix on time followed by the
//! same samples, operation for operation. A fix older than every kept state is refused.
//! Only the nominal states are propagated again at once (what the law reads); the
//! covariances after the fix catch up over the next samples, two per sample (the cost of a
//! late fix is then one update and a few nominal steps, not as many covariance steps as
//! the fix is late), with the very operations an on-time fix would have led to.
//!
//! What the law reads (`Estimate`): the base frame's origin (the IMU's position less
//! `R r_I`), roll-pitch-yaw and their rates, the origin's velocity
//! (`v - omega x R r_I`), the angular velocity and its backward difference, and standard
//! deviations from `P`.
//!
//! `no_std`, fixed size, no heap, in `f32` or `f64`; `H` (the latency it covers, in IMU
//! samples) is the caller's choice: `16 * (15 * 15 + 23)` numbers at `H = 16`.

mod fix;
mod propagate;
pub mod rotation;

use skyarm_model::Real;

pub use fix::FixOutcome;
use rotation::{Mat3, Quaternion, Vec3};

/// Size of the error state.
pub const STATES: usize = 15;

pub type Covariance<T> = [[T; STATES]; STATES];

/// One IMU sample in the IMU's own axes: angular rate (rad/s) and specific force (m/s^2),
/// `stamp_us` when it was taken (microseconds on the flight computer's clock).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Imu<T> {
    pub stamp_us: u64,
    pub gyro: Vec3<T>,
    pub accel: Vec3<T>,
}

/// A motion-capture fix of the base frame: its origin (m, world) and attitude (base to
/// world), `stamp_us` when it was taken.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Fix<T> {
    pub stamp_us: u64,
    pub position: Vec3<T>,
    pub attitude: Quaternion<T>,
}

/// Filter settings, in SI units. The noise figures are the IMU's datasheet class (the
/// simulator's defaults, `sim/src/sensors/imu.rs`, say which part).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct NavigationSettings {
    /// The IMU's axes in base axes (`v_B = R_BI v_I`) and its position from the base frame's
    /// origin, m, base axes.
    pub imu_rotation: [[f64; 3]; 3],
    pub imu_position: [f64; 3],
    /// White noise densities: rad/s/sqrt(Hz), m/s^2/sqrt(Hz).
    pub gyro_noise_density: f64,
    pub accel_noise_density: f64,
    /// Bias random walks: rad/s^2/sqrt(Hz), m/s^3/sqrt(Hz).
    pub gyro_bias_walk: f64,
    pub accel_bias_walk: f64,
    /// Prior standard deviations at the start: biases (rad/s, m/s^2) and velocity (m/s).
    pub gyro_bias_sigma: f64,
    pub accel_bias_sigma: f64,
    pub velocity_sigma: f64,
    /// A fix's standard deviations: position (m) and attitude (rad), per axis.
    pub position_noise: f64,
    pub attitude_noise: f64,
    /// Refuse a fix whose normalised innovation squared exceeds this (the chi-square
    /// distribution of 6 degrees of freedom: 22.46 is its 0.999 quantile).
    pub gate: f64,
    /// m/s^2.
    pub gravity: f64,
}

impl Default for NavigationSettings {
    /// The IMU of the simulator's defaults (an ICM-42688-P class part 3 cm above the base
    /// frame's origin, `sim/src/sensors/imu.rs`) and its motion capture (0.3 mm, 1 mrad).
    fn default() -> Self {
        const G: f64 = 9.81;
        NavigationSettings {
            imu_rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            imu_position: [0.0, 0.0, 0.03],
            gyro_noise_density: 0.005 * core::f64::consts::PI / 180.0,
            accel_noise_density: 150e-6 * G,
            gyro_bias_walk: 1e-5,
            accel_bias_walk: 2e-4,
            gyro_bias_sigma: 0.1 * core::f64::consts::PI / 180.0,
            accel_bias_sigma: 5e-3 * G,
            velocity_sigma: 0.05,
            position_noise: 3e-4,
            attitude_noise: 1e-3,
            gate: 22.46,
            gravity: G,
        }
    }
}

/// The settings in the filter's precision, the noise figures squared.
#[derive(Clone, Copy, Debug)]
struct Coefficients<T> {
    imu_rotation: Mat3<T>,
    imu_position: Vec3<T>,
    gyro_noise: T,
    accel_noise: T,
    gyro_walk: T,
    accel_walk: T,
    position_variance: T,
    attitude_variance: T,
    gate: T,
    gravity: Vec3<T>,
    /// The start's variances of position, velocity, attitude and the biases.
    priors: [T; 5],
}

impl<T: Real> Coefficients<T> {
    fn new(s: &NavigationSettings) -> Self {
        let sq = |x: f64| T::from_f64(x * x);
        Coefficients {
            imu_rotation: s.imu_rotation.map(|row| row.map(T::from_f64)),
            imu_position: s.imu_position.map(T::from_f64),
            gyro_noise: sq(s.gyro_noise_density),
            accel_noise: sq(s.accel_noise_density),
            gyro_walk: sq(s.gyro_bias_walk),
            accel_walk: sq(s.accel_bias_walk),
            position_variance: sq(s.position_noise),
            attitude_variance: sq(s.attitude_noise),
            gate: T::from_f64(s.gate),
            gravity: propagate::gravity(s.gravity),
            priors: [s.position_noise, s.velocity_sigma, s.attitude_noise, s.gyro_bias_sigma, s.accel_bias_sigma].map(sq),
        }
    }
}

/// The nominal state (at the IMU).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Nominal<T> {
    pub position: Vec3<T>,
    pub velocity: Vec3<T>,
    pub attitude: Quaternion<T>,
    pub gyro_bias: Vec3<T>,
    pub accel_bias: Vec3<T>,
}

/// A kept state: the sample that led to it (none for the first), the state and covariance.
#[derive(Clone, Copy, Debug)]
struct Slot<T> {
    stamp_us: u64,
    sample: Option<Imu<T>>,
    state: Nominal<T>,
    covariance: Covariance<T>,
}

/// The estimate of the base the law reads.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Estimate<T> {
    /// The base frame's origin (m) and its velocity (m/s), world axes.
    pub position: Vec3<T>,
    pub velocity: Vec3<T>,
    /// Roll, pitch, yaw (rad) and their rates (rad/s).
    pub rpy: Vec3<T>,
    pub rpy_rate: Vec3<T>,
    /// The base's angular velocity (rad/s) and acceleration (rad/s^2, the backward
    /// difference of the bias-corrected rate over the last sample), world axes.
    pub angular_velocity: Vec3<T>,
    pub angular_acceleration: Vec3<T>,
    /// Standard deviations of the IMU's position (m), velocity (m/s) and attitude (rad,
    /// about base axes), from `P`.
    pub position_sigma: Vec3<T>,
    pub velocity_sigma: Vec3<T>,
    pub attitude_sigma: Vec3<T>,
}

/// Fixes the filter took and refused.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Health {
    pub accepted: usize,
    pub gated: usize,
    pub too_old: usize,
    pub not_finite: usize,
    /// IMU samples refused (not finite, or not newer than the last).
    pub samples_refused: usize,
}

/// The filter, keeping its last `H` states (`H >= 2`).
#[derive(Clone, Debug)]
pub struct Navigation<T, const H: usize> {
    coefficients: Coefficients<T>,
    settings: NavigationSettings,
    ring: [Slot<T>; H],
    /// The newest slot and how many are kept (0 before the first fix).
    newest: usize,
    kept: usize,
    /// How many of the newest slots' covariances are still to be propagated.
    stale: usize,
    /// The bias-corrected angular velocity (world axes) of the last two samples, and the
    /// period between them.
    rate: [Vec3<T>; 2],
    rate_period: T,
    health: Health,
}

impl<T: Real, const H: usize> Navigation<T, H> {
    pub fn new(settings: NavigationSettings) -> Self {
        const { assert!(H >= 2, "the filter keeps at least the present and one past state") };
        let zero = [T::ZERO; 3];
        let state =
            Nominal { position: zero, velocity: zero, attitude: [T::ONE, T::ZERO, T::ZERO, T::ZERO], gyro_bias: zero, accel_bias: zero };
        let slot = Slot { stamp_us: 0, sample: None, state, covariance: [[T::ZERO; STATES]; STATES] };
        Navigation {
            coefficients: Coefficients::new(&settings),
            settings,
            ring: [slot; H],
            newest: 0,
            kept: 0,
            stale: 0,
            rate: [zero; 2],
            rate_period: T::ONE,
            health: Health::default(),
        }
    }

    pub fn settings(&self) -> &NavigationSettings {
        &self.settings
    }

    /// Whether a first fix has started the filter.
    pub fn started(&self) -> bool {
        self.kept > 0
    }

    pub fn health(&self) -> Health {
        self.health
    }

    /// The present nominal state and covariance (the covariance caught up first).
    pub fn state(&mut self) -> (&Nominal<T>, &Covariance<T>) {
        self.catch_up(self.stale);
        let slot = &self.ring[self.newest];
        (&slot.state, &slot.covariance)
    }

    /// The present nominal state.
    pub fn nominal(&self) -> &Nominal<T> {
        &self.ring[self.newest].state
    }

    /// Propagates the covariances of the `steps` oldest stale slots.
    fn catch_up(&mut self, steps: usize) {
        for _ in 0..steps.min(self.stale) {
            let slot = (self.newest + H + 1 - self.stale) % H;
            let previous = (slot + H - 1) % H;
            let (from, to) = pair(&mut self.ring, previous, slot);
            let sample = to.sample.expect("every slot after the first has its sample");
            let dt = period(from.stamp_us, sample.stamp_us);
            propagate::covariance_after((&from.state, &from.covariance), &sample, dt, &self.coefficients, &mut to.covariance);
            self.stale -= 1;
        }
    }

    /// Starts the filter at `fix` at rest: velocity zero, biases zero, `P` the priors.
    pub fn start(&mut self, fix: &Fix<T>) {
        let k = &self.coefficients;
        let attitude = rotation::normalized(fix.attitude);
        let lever = rotation::mul_vec(&rotation::matrix(attitude), k.imu_position);
        let zero = [T::ZERO; 3];
        let state = Nominal { position: rotation::add(fix.position, lever), velocity: zero, attitude, gyro_bias: zero, accel_bias: zero };
        let mut covariance = [[T::ZERO; STATES]; STATES];
        for (block, variance) in k.priors.into_iter().enumerate() {
            for i in 0..3 {
                covariance[3 * block + i][3 * block + i] = variance;
            }
        }
        self.ring[0] = Slot { stamp_us: fix.stamp_us, sample: None, state, covariance };
        self.newest = 0;
        self.kept = 1;
        self.stale = 0;
        self.rate = [zero; 2];
    }

    /// Propagates with one IMU sample (ignored before the first fix, and refused when not
    /// finite or not newer than the last).
    pub fn propagate(&mut self, sample: &Imu<T>) {
        if !self.started() {
            return;
        }
        let last = &self.ring[self.newest];
        let finite = sample.gyro.iter().chain(&sample.accel).all(|x| x.is_finite());
        if !finite || sample.stamp_us <= last.stamp_us {
            self.health.samples_refused += 1;
            return;
        }
        let dt = period(last.stamp_us, sample.stamp_us);
        let next = (self.newest + 1) % H;
        if self.kept == H && self.stale == H - 1 {
            // The oldest slot is about to go: its covariance is needed by the next one.
            self.catch_up(1);
        }
        let (from, to) = pair(&mut self.ring, self.newest, next);
        to.state = propagate::nominal(&from.state, sample, dt, &self.coefficients);
        to.stamp_us = sample.stamp_us;
        to.sample = Some(*sample);
        self.newest = next;
        self.kept = (self.kept + 1).min(H);
        self.stale += 1;
        // Two covariance steps while behind, one otherwise.
        self.catch_up(2);
        let state = self.ring[next].state;
        self.rate = [self.rate[1], self.angular_velocity(&state, sample)];
        self.rate_period = dt;
    }

    /// Applies a motion-capture fix at its stamp and propagates the samples since again
    /// (the first fix starts the filter).
    pub fn fix(&mut self, fix: &Fix<T>) -> FixOutcome<T> {
        let finite = fix.position.iter().chain(&fix.attitude).all(|x| x.is_finite());
        if !finite {
            self.health.not_finite += 1;
            return FixOutcome::NotFinite;
        }
        if !self.started() {
            self.start(fix);
            self.health.accepted += 1;
            return FixOutcome::Accepted(T::ZERO);
        }
        // The newest kept state at or before the stamp, `back` slots behind the newest.
        let mut back = 0;
        while self.ring[(self.newest + H - back) % H].stamp_us > fix.stamp_us {
            back += 1;
            if back == self.kept {
                self.health.too_old += 1;
                return FixOutcome::TooOld;
            }
        }
        let at = (self.newest + H - back) % H;
        // The fix needs the covariance at its stamp.
        self.catch_up(self.stale.saturating_sub(back));
        let slot = &mut self.ring[at];
        let outcome = fix::update(&mut slot.state, &mut slot.covariance, fix, &self.coefficients);
        match outcome {
            FixOutcome::Accepted(_) => self.health.accepted += 1,
            FixOutcome::Gated(_) => self.health.gated += 1,
            FixOutcome::NotFinite => self.health.not_finite += 1,
            FixOutcome::TooOld => self.health.too_old += 1,
        }
        if !matches!(outcome, FixOutcome::Accepted(_)) {
            return outcome;
        }
        for b in (0..back).rev() {
            let slot = (self.newest + H - b) % H;
            let previous = (slot + H - 1) % H;
            let (from, to) = pair(&mut self.ring, previous, slot);
            let sample = to.sample.expect("every slot after the first has its sample");
            to.state = propagate::nominal(&from.state, &sample, period(from.stamp_us, sample.stamp_us), &self.coefficients);
        }
        self.stale = back;
        let newest = &self.ring[self.newest];
        if let Some(sample) = newest.sample {
            let state = newest.state;
            self.rate[1] = self.angular_velocity(&state, &sample);
        }
        outcome
    }

    /// The bias-corrected angular velocity of `sample` in world axes.
    fn angular_velocity(&self, state: &Nominal<T>, sample: &Imu<T>) -> Vec3<T> {
        let body = rotation::sub(rotation::mul_vec(&self.coefficients.imu_rotation, sample.gyro), state.gyro_bias);
        rotation::mul_vec(&rotation::matrix(state.attitude), body)
    }

    /// What the law reads, at the newest state.
    /// The standard deviations come from the newest covariance propagated (a few samples
    /// behind the state while it catches up after a late fix).
    pub fn estimate(&self) -> Estimate<T> {
        let x = &self.ring[self.newest].state;
        let p = &self.ring[(self.newest + H - self.stale) % H].covariance;
        let r = rotation::matrix(x.attitude);
        let lever = rotation::mul_vec(&r, self.coefficients.imu_position);
        let omega = self.rate[1];
        let rpy = rotation::rpy(&r);
        let sigma = |block: usize| core::array::from_fn(|i| p[3 * block + i][3 * block + i].max(T::ZERO).sqrt());
        Estimate {
            position: rotation::sub(x.position, lever),
            velocity: rotation::sub(x.velocity, rotation::cross(omega, lever)),
            rpy,
            rpy_rate: rotation::rpy_rate(rpy, omega),
            angular_velocity: omega,
            angular_acceleration: rotation::scale(T::ONE / self.rate_period, rotation::sub(self.rate[1], self.rate[0])),
            position_sigma: sigma(0),
            velocity_sigma: sigma(1),
            attitude_sigma: sigma(2),
        }
    }

    /// Calls `f` on every number a closed loop's next steps read from the filter (for its
    /// linearisation, `skyarm margins`): the `slots` newest kept states with the samples that
    /// led to them (a fix up to `slots - 1` samples late starts from one of them) and the
    /// last two rates. Not the covariances: a linearisation at a fixed point, where every
    /// innovation is zero, does not see the gains move (the filter is linearised with its
    /// gains frozen, as a steady-state Kalman filter).
    pub fn visit_states(&mut self, slots: usize, f: &mut dyn FnMut(&mut T)) {
        for back in 0..slots.min(self.kept) {
            let slot = &mut self.ring[(self.newest + H - back) % H];
            let x = &mut slot.state;
            let nominal =
                x.position.iter_mut().chain(&mut x.velocity).chain(&mut x.attitude).chain(&mut x.gyro_bias).chain(&mut x.accel_bias);
            nominal.for_each(&mut *f);
            if let Some(sample) = slot.sample.as_mut() {
                sample.gyro.iter_mut().chain(&mut sample.accel).for_each(&mut *f);
            }
        }
        self.rate.iter_mut().flatten().for_each(f);
    }

    /// The base's `(q, qd)` as the law reads them: origin and roll-pitch-yaw, and their rates.
    pub fn base_state(&self) -> ([T; 6], [T; 6]) {
        let e = self.estimate();
        let q = [e.position[0], e.position[1], e.position[2], e.rpy[0], e.rpy[1], e.rpy[2]];
        let qd = [e.velocity[0], e.velocity[1], e.velocity[2], e.rpy_rate[0], e.rpy_rate[1], e.rpy_rate[2]];
        (q, qd)
    }
}

/// Slot `a` to read and slot `b` to write (`a != b`).
fn pair<S>(ring: &mut [S], a: usize, b: usize) -> (&S, &mut S) {
    if a < b {
        let (low, high) = ring.split_at_mut(b);
        (&low[a], &mut high[0])
    } else {
        let (low, high) = ring.split_at_mut(a);
        (&high[0], &mut low[b])
    }
}

/// Seconds from `from` to `to` (microseconds, `to > from`; a gap beyond u32's 71 minutes
/// saturates), in the filter's precision alone.
fn period<T: Real>(from: u64, to: u64) -> T {
    let micros = u32::try_from(to - from).unwrap_or(u32::MAX);
    T::from_u32(micros) / T::from_u32(1_000_000)
}

#[cfg(test)]
mod tests;
