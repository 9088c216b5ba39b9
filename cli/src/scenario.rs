//! Scenario files: YAML overriding any field of [`Scenario`] (unknown fields are refused),
//! e.g. `{seed: 7, uncertainty_k: 2.0, delay: 0.01, sensor_noise: false}`.

use skyarm_sim::Scenario;

/// The defaults, or those of the file at `path`.
pub fn load(path: Option<&str>) -> Result<Scenario, String> {
    let Some(path) = path else { return Ok(Scenario::default()) };
    let text = super::read_text(path)?;
    let scenario: Scenario =
        serde_saphyr::from_str(&text).map_err(|e| format!("{path}: {}", e.to_string().lines().next().unwrap_or("invalid scenario")))?;
    validate(&scenario).map_err(|e| format!("{path}: {e}"))?;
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
    if s.control_period < s.sim_dt {
        return Err(format!("control_period ({}) is shorter than sim_dt ({})", s.control_period, s.sim_dt));
    }
    if let Some(w) = s.sensor_dropouts.iter().find(|w| !(w[0].is_finite() && w[1].is_finite() && w[0] <= w[1])) {
        return Err(format!("sensor_dropouts: window {w:?} must be [start, end] with start <= end"));
    }
    s.controller.validate()
}
