//! Scenario files: YAML overriding any field of [`Scenario`] (unknown fields are refused),
//! e.g. `{seed: 7, uncertainty_k: 2.0, delay: 0.01, sensor_noise: false}`.

use skyarm_sim::Scenario;

/// The defaults, or those of the file at `path`.
pub fn load(path: Option<&str>) -> Result<Scenario, String> {
    let Some(path) = path else { return Ok(Scenario::default()) };
    parse(&super::read_text(path)?, path)
}

/// A scenario from YAML (or JSON) text; `origin` names it in the errors.
pub fn parse(text: &str, origin: &str) -> Result<Scenario, String> {
    let scenario: Scenario =
        serde_saphyr::from_str(text).map_err(|e| format!("{origin}: {}", e.to_string().lines().next().unwrap_or("invalid scenario")))?;
    validate(&scenario).map_err(|e| format!("{origin}: {e}"))?;
    Ok(scenario)
}

/// One magnitude, its physical range (inclusive) and unit.
struct Range {
    name: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    unit: &'static str,
}

fn range(name: &'static str, value: f64, lo: f64, hi: f64, unit: &'static str) -> Range {
    Range { name, value, lo, hi, unit }
}

/// Refuses settings no simulation can run with, and magnitudes outside the range a real
/// platform, its sensors and its actuators have (docs/simulation.md lists them): relative
/// errors up to a quarter (a parameter known worse than that is not "known"), `k` up to 20,
/// delays and latencies up to 0.1 s, rotor lags up to 0.5 s, noises up to the sizes of the
/// quantities they disturb.
pub fn validate(s: &Scenario) -> Result<(), String> {
    let e = &s.errors;
    let ranges = [
        range("sim_dt", s.sim_dt, 1e-5, 0.01, "s"),
        range("control_period", s.control_period, 1e-4, 0.1, "s"),
        range("rotor_time_constant", s.rotor_time_constant, 1e-4, 0.5, "s"),
        range("uncertainty_k", s.uncertainty_k, 0.0, 20.0, ""),
        range("delay", s.delay, 0.0, 0.1, "s"),
        range("motion_capture_latency", s.motion_capture_latency, 0.0, 0.1, "s"),
        range("release", s.release, 0.0, 60.0, "s"),
        range(
            "motion_capture_rate",
            s.motion_capture_rate,
            0.0,
            1.0 / s.sim_dt,
            "Hz (0: every control step; at most one frame per integration step)",
        ),
        range(
            "velocity_filter_cutoff",
            s.velocity_filter_cutoff,
            0.0,
            0.5 / s.control_period,
            "Hz (up to the control rate's Nyquist frequency)",
        ),
        range("rotor_speed_step", s.rotor_speed_step, 0.0, 100.0, "rad/s"),
        range("torque_step", s.torque_step, 0.0, 1.0, "N m"),
        range("rotor_speed_noise", s.rotor_speed_noise, 0.0, 100.0, "rad/s"),
        range("torque_noise", s.torque_noise, 0.0, 1.0, "N m"),
        range("base_position_noise", s.base_position_noise, 0.0, 0.1, "m"),
        range("base_attitude_noise", s.base_attitude_noise, 0.0, 0.1, "rad"),
        range("base_velocity_noise", s.base_velocity_noise, 0.0, 1.0, "m/s"),
        range("base_rate_noise", s.base_rate_noise, 0.0, 1.0, "rad/s"),
        range("encoder_resolution", s.encoder_resolution, 0.0, 0.1, "rad"),
        range("joint_velocity_noise", s.joint_velocity_noise, 0.0, 1.0, "rad/s"),
        range("errors.mass", e.mass, 0.0, 0.25, "(relative)"),
        range("errors.length", e.length, 0.0, 0.25, "(relative)"),
        range("errors.inertia", e.inertia, 0.0, 0.25, "(relative)"),
        range("errors.rotor_frame", e.rotor_frame, 0.0, 0.25, "(relative)"),
        range("errors.rotor_placement", e.rotor_placement, 0.0, 0.25, "(relative)"),
        range("errors.rotor_time_constant", e.rotor_time_constant, 0.0, 0.25, "(relative)"),
        range("errors.thrust_coefficient", e.thrust_coefficient, 0.0, 0.25, "(relative)"),
        range("errors.drag_coefficient", e.drag_coefficient, 0.0, 0.25, "(relative)"),
        range("errors.rotor_axis", e.rotor_axis, 0.0, 0.1, "rad"),
        range("errors.center_of_mass", e.center_of_mass, 0.0, 0.25, "of the rotor arm length"),
        range("errors.joint_offset", e.joint_offset, 0.0, 0.1, "rad or m"),
        range("errors.truncation", e.truncation, 0.5, 5.0, "standard deviations"),
    ];
    for r in ranges {
        if !(r.value.is_finite() && r.value >= r.lo && r.value <= r.hi) {
            return Err(format!("{} = {} is outside its physical range [{}, {}] {}", r.name, r.value, r.lo, r.hi, r.unit));
        }
    }
    if let Some(imu) = &s.imu {
        validate_imu(s, imu)?;
    }
    if s.control_period < s.sim_dt {
        return Err(format!("control_period ({}) is shorter than sim_dt ({})", s.control_period, s.sim_dt));
    }
    if let Some(w) = s.sensor_dropouts.iter().find(|w| !(w[0].is_finite() && w[1].is_finite() && w[0] <= w[1])) {
        return Err(format!("sensor_dropouts: window {w:?} must be [start, end] with start <= end"));
    }
    s.controller.validate()
}

/// The IMU suite's ranges: rates from 100 Hz to one sample per integration step (a whole
/// number of steps per sample), mounts within a metre, noise densities up to 100 times a
/// consumer part's, biases up to its uncalibrated offsets (5 deg/s, 0.5 m/s^2) and beyond
/// them tenfold, resolutions up to 8-bit words; a latency the filter's history covers.
fn validate_imu(s: &Scenario, imu: &skyarm_sim::sensors::ImuConfig) -> Result<(), String> {
    let ranges = [
        range("imu.rate", imu.rate, 100.0, 1.0 / s.sim_dt, "Hz (at most one sample per integration step)"),
        range("imu.gyro_noise_density", imu.gyro_noise_density, 0.0, 1e-2, "rad/s/sqrt(Hz)"),
        range("imu.gyro_bias_walk", imu.gyro_bias_walk, 0.0, 1e-2, "rad/s^2/sqrt(Hz)"),
        range("imu.gyro_bias", imu.gyro_bias, 0.0, 0.1, "rad/s"),
        range("imu.gyro_scale_factor", imu.gyro_scale_factor, 0.0, 0.05, "(relative)"),
        range("imu.gyro_resolution", imu.gyro_resolution, 0.0, 0.1, "rad/s"),
        range("imu.accel_noise_density", imu.accel_noise_density, 0.0, 0.1, "m/s^2/sqrt(Hz)"),
        range("imu.accel_bias_walk", imu.accel_bias_walk, 0.0, 0.1, "m/s^3/sqrt(Hz)"),
        range("imu.accel_bias", imu.accel_bias, 0.0, 5.0, "m/s^2"),
        range("imu.accel_resolution", imu.accel_resolution, 0.0, 1.0, "m/s^2"),
        range("imu.alignment", imu.alignment, 0.0, 60.0, "s"),
        range("imu.rotor_telemetry.noise", imu.rotor_telemetry.map_or(0.0, |t| t.noise), 0.0, 100.0, "rad/s"),
        range("imu.rotor_telemetry.delay", imu.rotor_telemetry.map_or(0.0, |t| t.delay), 0.0, 0.1, "s"),
    ];
    for r in ranges {
        if !(r.value.is_finite() && r.value >= r.lo && r.value <= r.hi) {
            return Err(format!("{} = {} is outside its physical range [{}, {}] {}", r.name, r.value, r.lo, r.hi, r.unit));
        }
    }
    for (k, (p, a)) in imu.position.iter().zip(&imu.rotation).enumerate() {
        if !(p.is_finite() && p.abs() <= 1.0) {
            return Err(format!("imu.position[{k}] = {p} is outside its physical range [-1, 1] m"));
        }
        if !(a.is_finite() && a.abs() <= std::f64::consts::PI) {
            return Err(format!("imu.rotation[{k}] = {a} is outside its range [-pi, pi] rad"));
        }
    }
    let steps = 1.0 / imu.rate / s.sim_dt;
    if (steps - steps.round()).abs() > 1e-6 {
        return Err(format!("imu.rate = {} Hz is not a whole number of integration steps of sim_dt = {} s", imu.rate, s.sim_dt));
    }
    let covered = (skyarm_sim::sensors::HISTORY - 2) as f64 / imu.rate;
    if s.motion_capture_latency > covered {
        return Err(format!(
            "motion_capture_latency = {} s is longer than the navigation filter's history covers at imu.rate = {} Hz ({covered} s)",
            s.motion_capture_latency, imu.rate
        ));
    }
    if s.velocity_filter_cutoff <= 0.0 {
        return Err("imu: the IMU suite differentiates the encoders: velocity_filter_cutoff must be above 0 Hz".into());
    }
    Ok(())
}
