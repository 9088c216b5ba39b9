//! The IMU: a gyroscope and an accelerometer rigidly mounted on the base at `r_I` (base axes,
//! from the base frame's origin) with axes `R_BI`. At the IMU's point, for the base's
//! attitude `R`, angular velocity `omega` and acceleration `alpha` (world axes) and its
//! origin's acceleration `a_O`,
//!
//! `f_I = R_BI^T R^T (a_O + alpha x R r_I + omega x (omega x R r_I) - g)`,  `omega_I = R_BI^T R^T omega`
//!
//! (specific force with the lever arm's tangential and centripetal terms; `g = [0, 0, -9.81]`).
//! Each sample adds, per axis, a scale factor (gyro), a constant bias drawn per trial, a bias
//! random walk and white noise, and is quantised to the output's resolution:
//!
//! `y = (1 + s) x + b_0 + b(t) + n`,  `n ~ N(0, N^2 / dt)`,  `b(t + dt) = b(t) + W sqrt(dt) xi`.
//!
//! Defaults: the TDK InvenSense ICM-42688-P, the IMU of current flight controllers (Pixhawk
//! 6C, many PX4 and ArduPilot boards): its datasheet gives 2.8 mdeg/s/sqrt(Hz) and
//! 70 ug/sqrt(Hz) at rest; on a flying frame propeller vibration roughly doubles what reaches
//! the filter, hence 0.005 deg/s/sqrt(Hz) and 150 ug/sqrt(Hz). Its gyro sensitivity
//! tolerance of +-0.5 % is two sigma of the scale factor; the turn-on biases are what the
//! flight computer's start-up calibration leaves (0.1 deg/s, 5 mg one sigma; the datasheet's
//! uncalibrated offsets are 5 and 4 times that); the resolutions are 16-bit words at
//! +-1000 deg/s and +-16 g. The bias random walks (1e-5 rad/s^2/sqrt(Hz), 2e-4
//! m/s^3/sqrt(Hz)) are those of MEMS parts of its class, which the datasheet does not state.

use skyarm_controller::navigation::Imu as ImuSample;
use skyarm_controller::navigation::rotation::{Mat3, Vec3, add, cross, from_rpy, matrix, mul_vec, sub, tr_mul_vec};
use skyarm_spec::reference::euler_rate_matrix;
use skyarm_spec::sample::Rng;

use super::quantize;

/// The IMU's mounting and error model (the scenario's `imu:` section).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ImuConfig {
    /// Samples per second (a whole number of integration steps per sample).
    pub rate: f64,
    /// Position from the base frame's origin, m, base axes; roll-pitch-yaw of its axes, rad.
    pub position: [f64; 3],
    pub rotation: [f64; 3],
    /// Gyroscope: white noise density (rad/s/sqrt(Hz)), bias random walk (rad/s^2/sqrt(Hz)),
    /// turn-on bias and scale factor (one sigma, drawn per trial), resolution (rad/s).
    pub gyro_noise_density: f64,
    pub gyro_bias_walk: f64,
    pub gyro_bias: f64,
    pub gyro_scale_factor: f64,
    pub gyro_resolution: f64,
    /// Accelerometer: the same in m/s^2/sqrt(Hz), m/s^3/sqrt(Hz), m/s^2 and m/s^2.
    pub accel_noise_density: f64,
    pub accel_bias_walk: f64,
    pub accel_bias: f64,
    pub accel_resolution: f64,
    /// Seconds the navigation filter runs on the platform at rest at its start pose before
    /// the run (the flight computer's alignment before take-off).
    pub alignment: f64,
    /// Rotor-speed feedback from the ESCs beside the IMU (`telemetry.rs`; none by default).
    pub rotor_telemetry: Option<super::TelemetryConfig>,
}

impl Default for ImuConfig {
    fn default() -> Self {
        const G: f64 = 9.81;
        ImuConfig {
            rate: 1000.0,
            position: [0.0, 0.0, 0.03],
            rotation: [0.0; 3],
            gyro_noise_density: 0.005f64.to_radians(),
            gyro_bias_walk: 1e-5,
            gyro_bias: 0.1f64.to_radians(),
            gyro_scale_factor: 0.0025,
            gyro_resolution: 1000f64.to_radians() / 32768.0,
            accel_noise_density: 150e-6 * G,
            accel_bias_walk: 2e-4,
            accel_bias: 5e-3 * G,
            accel_resolution: 16.0 * G / 32768.0,
            alignment: 2.0,
            rotor_telemetry: None,
        }
    }
}

impl ImuConfig {
    /// `R_BI`.
    pub fn axes(&self) -> Mat3<f64> {
        matrix(from_rpy(self.rotation))
    }
}

/// The base's motion at an instant: attitude, angular velocity and acceleration (world
/// axes), and the acceleration of a point `reference` (base axes from the origin) on it.
#[derive(Clone, Copy, Debug)]
pub struct BaseMotion {
    pub rotation: Mat3<f64>,
    pub angular_velocity: Vec3<f64>,
    pub angular_acceleration: Vec3<f64>,
    pub acceleration: Vec3<f64>,
    pub reference: Vec3<f64>,
}

impl BaseMotion {
    /// From the generalized base coordinates `(p, eta)`, their rates and accelerations:
    /// `omega = T(eta) eta_dot`, `alpha = T(eta) eta_ddot + T_dot eta_dot`. `reference` is
    /// the point `p` is the position of (base axes from the sensed frame's origin).
    pub fn from_coordinates(q: &[f64], qd: &[f64], qdd: &[f64], reference: Vec3<f64>) -> BaseMotion {
        let eta = [q[3], q[4], q[5]];
        let eta_dot = [qd[3], qd[4], qd[5]];
        let t = euler_rate_matrix(eta).0;
        let (st, ct, sp, cp) = (eta[1].sin(), eta[1].cos(), eta[2].sin(), eta[2].cos());
        let (theta_dot, psi_dot) = (eta_dot[1], eta_dot[2]);
        let t_dot = [
            [-sp * psi_dot * ct - cp * st * theta_dot, -cp * psi_dot, 0.0],
            [cp * psi_dot * ct - sp * st * theta_dot, -sp * psi_dot, 0.0],
            [-ct * theta_dot, 0.0, 0.0],
        ];
        let eta_ddot = [qdd[3], qdd[4], qdd[5]];
        BaseMotion {
            rotation: matrix(from_rpy(eta)),
            angular_velocity: mul_vec(&t, eta_dot),
            angular_acceleration: add(mul_vec(&t, eta_ddot), mul_vec(&t_dot, eta_dot)),
            acceleration: [qdd[0], qdd[1], qdd[2]],
            reference,
        }
    }
}

/// What a perfect IMU at `position` with axes `axes` reads: `(omega_I, f_I)`.
pub fn ideal_reading(motion: &BaseMotion, position: Vec3<f64>, axes: &Mat3<f64>, gravity: f64) -> (Vec3<f64>, Vec3<f64>) {
    let arm = mul_vec(&motion.rotation, sub(position, motion.reference));
    let omega = motion.angular_velocity;
    let acceleration = add(motion.acceleration, add(cross(motion.angular_acceleration, arm), cross(omega, cross(omega, arm))));
    let specific_force = sub(acceleration, [0.0, 0.0, -gravity]);
    let to_imu = |v: Vec3<f64>| tr_mul_vec(axes, tr_mul_vec(&motion.rotation, v));
    (to_imu(omega), to_imu(specific_force))
}

/// One trial's IMU: its drawn errors and its biases' walk.
#[derive(Clone)]
pub struct ImuModel {
    config: ImuConfig,
    axes: Mat3<f64>,
    noise: bool,
    scale: Vec3<f64>,
    gyro_bias: Vec3<f64>,
    accel_bias: Vec3<f64>,
    rng: Rng,
}

impl ImuModel {
    /// Draws the trial's turn-on biases and scale factors (none without `noise`).
    pub fn new(config: &ImuConfig, noise: bool, mut rng: Rng) -> ImuModel {
        let mut draw = |sigma: f64| -> Vec3<f64> { core::array::from_fn(|_| if noise { sigma * rng.gaussian() } else { 0.0 }) };
        let scale = draw(config.gyro_scale_factor);
        let gyro_bias = draw(config.gyro_bias);
        let accel_bias = draw(config.accel_bias);
        ImuModel { axes: config.axes(), config: config.clone(), noise, scale, gyro_bias, accel_bias, rng }
    }

    pub fn period(&self) -> f64 {
        1.0 / self.config.rate
    }

    /// The sample of the base in `motion`, stamped `stamp_us`.
    pub fn sample_stamped(&mut self, stamp_us: u64, motion: &BaseMotion) -> ImuSample<f64> {
        let (omega, force) = ideal_reading(motion, self.config.position, &self.axes, 9.81);
        let c = &self.config;
        let dt = self.period();
        let mut gyro = [0.0; 3];
        let mut accel = [0.0; 3];
        for k in 0..3 {
            let (mut g, mut a) = ((1.0 + self.scale[k]) * omega[k] + self.gyro_bias[k], force[k] + self.accel_bias[k]);
            if self.noise {
                g += c.gyro_noise_density / dt.sqrt() * self.rng.gaussian();
                a += c.accel_noise_density / dt.sqrt() * self.rng.gaussian();
                self.gyro_bias[k] += c.gyro_bias_walk * dt.sqrt() * self.rng.gaussian();
                self.accel_bias[k] += c.accel_bias_walk * dt.sqrt() * self.rng.gaussian();
            }
            gyro[k] = quantize(g, c.gyro_resolution);
            accel[k] = quantize(a, c.accel_resolution);
        }
        ImuSample { stamp_us, gyro, accel }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A base spinning up about world z at `alpha` (`psi = alpha t^2 / 2`) while its origin
    /// accelerates at `a`: a point at radius `r` in the horizontal plane feels the tangential
    /// `alpha r` and the centripetal `omega^2 r` toward the axis, in polar coordinates by hand.
    /// The IMU's axes are turned 90 deg about z: its x reads what the base's y does.
    #[test]
    fn specific_force_of_a_spinning_accelerating_base() {
        let (alpha, t, r, a) = (3.0, 0.7, 0.2, [0.5, -0.25, 1.5]);
        let (omega, psi) = (alpha * t, 0.5 * alpha * t * t);
        let q = [0.1, 0.2, 0.3, 0.0, 0.0, psi];
        let qd = [0.0, 0.0, 0.0, 0.0, 0.0, omega];
        let qdd = [a[0], a[1], a[2], 0.0, 0.0, alpha];
        let motion = BaseMotion::from_coordinates(&q, &qd, &qdd, [0.0; 3]);
        let axes = matrix(from_rpy([0.0, 0.0, std::f64::consts::FRAC_PI_2]));
        let (gyro, force) = ideal_reading(&motion, [r, 0.0, 0.0], &axes, 9.81);
        // In base axes the point sits on x: centripetal -omega^2 r along x, tangential
        // alpha r along y; the origin's acceleration and gravity turned by -psi about z.
        let (s, c) = (psi.sin(), psi.cos());
        let origin = [c * a[0] + s * a[1], -s * a[0] + c * a[1], a[2] + 9.81];
        let base = [origin[0] - omega * omega * r, origin[1] + alpha * r, origin[2]];
        // IMU x = base y, IMU y = -base x.
        let expected = [base[1], -base[0], base[2]];
        for k in 0..3 {
            assert!((force[k] - expected[k]).abs() < 1e-14, "axis {k}: {} against {}", force[k], expected[k]);
        }
        assert!(gyro[0].abs() < 1e-15 && gyro[1].abs() < 1e-15 && (gyro[2] - omega).abs() < 1e-15, "{gyro:?}");
    }

    /// `alpha = T eta_ddot + T_dot eta_dot` against a central difference of `omega(t) = T(eta(t))
    /// eta_dot(t)` along a quadratic `eta(t)`: the difference's error is O(h^2) ~ 1e-8 at
    /// h = 1e-4 on rates ~1, its round-off ~1e-12.
    #[test]
    fn angular_acceleration_is_the_derivative_of_the_rate() {
        let (eta0, rate, acc) = ([0.3, -0.4, 1.2], [0.7, -0.5, 0.9], [1.1, 0.6, -0.8]);
        let at = |t: f64| -> ([f64; 6], [f64; 6]) {
            let q = core::array::from_fn(|k| if k < 3 { 0.0 } else { eta0[k - 3] + rate[k - 3] * t + 0.5 * acc[k - 3] * t * t });
            let qd = core::array::from_fn(|k| if k < 3 { 0.0 } else { rate[k - 3] + acc[k - 3] * t });
            (q, qd)
        };
        let qdd = [0.0, 0.0, 0.0, acc[0], acc[1], acc[2]];
        let h = 1e-4;
        let omega = |t: f64| {
            let (q, qd) = at(t);
            BaseMotion::from_coordinates(&q, &qd, &qdd, [0.0; 3]).angular_velocity
        };
        let (q, qd) = at(0.0);
        let alpha = BaseMotion::from_coordinates(&q, &qd, &qdd, [0.0; 3]).angular_acceleration;
        let (plus, minus) = (omega(h), omega(-h));
        for k in 0..3 {
            let numeric = (plus[k] - minus[k]) / (2.0 * h);
            assert!((alpha[k] - numeric).abs() < 1e-7, "axis {k}: {} against {numeric}", alpha[k]);
        }
    }
}
