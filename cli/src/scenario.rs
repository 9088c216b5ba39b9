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

/// Refuses settings no simulation can run with.
pub fn validate(s: &Scenario) -> Result<(), String> {
    let positive = [("sim_dt", s.sim_dt), ("control_period", s.control_period), ("rotor_time_constant", s.rotor_time_constant)];
    for (name, v) in positive {
        if !(v.is_finite() && v > 0.0) {
            return Err(format!("{name} must be a positive number of seconds, got {v}"));
        }
    }
    let non_negative = [
        ("uncertainty_k", s.uncertainty_k),
        ("delay", s.delay),
        ("rotor_speed_step", s.rotor_speed_step),
        ("torque_step", s.torque_step),
        ("rotor_speed_noise", s.rotor_speed_noise),
        ("torque_noise", s.torque_noise),
        ("base_position_noise", s.base_position_noise),
        ("base_attitude_noise", s.base_attitude_noise),
        ("base_velocity_noise", s.base_velocity_noise),
        ("base_rate_noise", s.base_rate_noise),
        ("encoder_resolution", s.encoder_resolution),
        ("joint_velocity_noise", s.joint_velocity_noise),
        ("errors.mass", s.errors.mass),
        ("errors.length", s.errors.length),
        ("errors.inertia", s.errors.inertia),
        ("errors.rotor_frame", s.errors.rotor_frame),
        ("errors.rotor_placement", s.errors.rotor_placement),
    ];
    for (name, v) in non_negative {
        if !(v.is_finite() && v >= 0.0) {
            return Err(format!("{name} must be a finite number >= 0, got {v}"));
        }
    }
    if !(s.errors.truncation.is_finite() && s.errors.truncation > 0.0) {
        return Err(format!("errors.truncation must be positive, got {}", s.errors.truncation));
    }
    if s.control_period < s.sim_dt {
        return Err(format!("control_period ({}) is shorter than sim_dt ({})", s.control_period, s.sim_dt));
    }
    if let Some(w) = s.sensor_dropouts.iter().find(|w| !(w[0].is_finite() && w[1].is_finite() && w[0] <= w[1])) {
        return Err(format!("sensor_dropouts: window {w:?} must be [start, end] with start <= end"));
    }
    if s.delay > 1.0 {
        return Err(format!("delay of {} s is longer than any trajectory can tolerate", s.delay));
    }
    Ok(())
}
