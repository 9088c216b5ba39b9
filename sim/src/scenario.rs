//! What a simulation flies with: every effect of Sec. 4.1 and beyond and its magnitude
//! ([`Scenario`], the scenario files' `simulation:` section, docs/simulation.md), and when a
//! run counts as unstable ([`Bounds`]) and why it ended ([`Stop`]).

use crate::perturb::ParameterErrors;

/// Every effect and its magnitude. Defaults are those of a motion-capture lab with
/// encoder-driven servos and ESC-controlled rotors (documented in docs/simulation.md).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scenario {
    pub seed: u64,
    /// Integration step, s.
    pub sim_dt: f64,
    /// Control period, s (a whole number of steps).
    pub control_period: f64,
    pub parameter_errors: bool,
    /// `k`: scales the parameter errors.
    pub uncertainty_k: f64,
    pub errors: ParameterErrors,
    /// Commands reach the actuators this late, s (0 turns it off).
    pub delay: f64,
    pub quantization: bool,
    /// Resolution of rotor-speed commands, rad/s.
    pub rotor_speed_step: f64,
    /// Resolution of joint torque commands, N m (N for prismatic joints).
    pub torque_step: f64,
    pub actuation_noise: bool,
    /// Standard deviation of the rotor speed actually reached, rad/s.
    pub rotor_speed_noise: f64,
    pub torque_noise: f64,
    pub sensor_noise: bool,
    /// Motion capture: position (m), attitude (rad), their rates (m/s, rad/s).
    pub base_position_noise: f64,
    pub base_attitude_noise: f64,
    pub base_velocity_noise: f64,
    pub base_rate_noise: f64,
    /// Encoder resolution (rad or m) and joint velocity noise.
    pub encoder_resolution: f64,
    pub joint_velocity_noise: f64,
    pub rotor_dynamics: bool,
    /// First-order time constant of ESC, motor and propeller, s.
    pub rotor_time_constant: f64,
    /// Fault injection: time windows `[start, end]` (s) in which every sensor reads NaN.
    pub sensor_dropouts: Vec<[f64; 2]>,
    /// Rotor-speed noise on the speed the rotor reaches (what makes thrust), held over a
    /// control period, rather than on the command before the rotor's lag filters it.
    pub rotor_noise_on_reached_speed: bool,
    /// Motion capture reports the base this late, s (the encoders are read at once).
    pub motion_capture_latency: f64,
    /// Velocities by filtered differentiation of the sampled positions, cutoff in Hz
    /// (`sensors.rs`); 0: the true velocities plus noise, as Sec. 4.1 reads.
    pub velocity_filter_cutoff: f64,
    /// Motion capture's frames per second (0: one per control step).
    pub motion_capture_rate: f64,
    /// The IMU suite: the base sensed by an IMU and motion capture through the navigation
    /// filter (`sensors/suite.rs`), the joint velocities differentiated from the encoders at
    /// `velocity_filter_cutoff`; absent, the base is sensed as above.
    pub imu: Option<crate::sensors::ImuConfig>,
    /// The controller's settings over its defaults (`controller_config.rs`).
    pub controller: crate::ControllerConfig,
    /// The controller is told where the plant's base centre of mass is (`Settings::base_com`
    /// set to the drawn offset): an ablation, what a measured centre of mass is worth.
    pub controller_knows_com: bool,
    /// Take-off from a stand, s (0: the run starts in free flight): the base is held at its
    /// start pose by a critically damped spring that lets go over this time (`support.rs`).
    pub release: f64,
}

impl Default for Scenario {
    fn default() -> Self {
        Scenario {
            seed: 1,
            sim_dt: 0.001,
            control_period: 0.002,
            parameter_errors: true,
            uncertainty_k: 1.0,
            errors: ParameterErrors::default(),
            delay: 0.004,
            quantization: true,
            rotor_speed_step: 0.5,
            torque_step: 1e-4,
            actuation_noise: true,
            rotor_speed_noise: 1.0,
            torque_noise: 1e-4,
            sensor_noise: true,
            base_position_noise: 3e-4,
            base_attitude_noise: 1e-3,
            base_velocity_noise: 5e-3,
            base_rate_noise: 5e-3,
            encoder_resolution: std::f64::consts::TAU / 4096.0,
            joint_velocity_noise: 5e-3,
            rotor_dynamics: true,
            rotor_time_constant: 0.025,
            sensor_dropouts: Vec::new(),
            rotor_noise_on_reached_speed: true,
            motion_capture_latency: 0.0,
            velocity_filter_cutoff: 0.0,
            motion_capture_rate: 0.0,
            imu: None,
            controller: crate::ControllerConfig::default(),
            release: 0.0,
            controller_knows_com: false,
        }
    }
}

impl Scenario {
    /// Every realistic error at once (`scenarios/full_uncertainty.yaml` says why each; a test
    /// holds the file to this).
    pub fn full_uncertainty() -> Scenario {
        Scenario {
            motion_capture_rate: 100.0,
            imu: Some(crate::sensors::ImuConfig {
                rotor_telemetry: Some(crate::sensors::TelemetryConfig::default()),
                ..crate::sensors::ImuConfig::default()
            }),
            ..Scenario::full_uncertainty_differentiated()
        }
    }

    /// Every realistic error sensed as before the IMU suite: the base's velocities by filtered
    /// differentiation of motion capture (`scenarios/full_uncertainty_differentiated.yaml`).
    pub fn full_uncertainty_differentiated() -> Scenario {
        let errors = ParameterErrors {
            rotor_placement: 0.02,
            rotor_time_constant: 0.05,
            thrust_coefficient: 0.02,
            drag_coefficient: 0.02,
            rotor_axis: 0.005,
            center_of_mass: 0.02,
            joint_offset: 0.002,
            ..ParameterErrors::default()
        };
        Scenario {
            errors,
            motion_capture_latency: 0.005,
            velocity_filter_cutoff: 20.0,
            rotor_noise_on_reached_speed: true,
            ..Scenario::default()
        }
    }

    /// The parameter errors' scale `k`, 0 where the scenario has none.
    pub fn error_scale(&self) -> f64 {
        if self.parameter_errors { self.uncertainty_k } else { 0.0 }
    }

    /// Every effect off: the plant is the nominal model, perfectly sensed and actuated.
    pub fn ideal() -> Scenario {
        Scenario {
            parameter_errors: false,
            delay: 0.0,
            quantization: false,
            actuation_noise: false,
            sensor_noise: false,
            rotor_dynamics: false,
            ..Scenario::default()
        }
    }
}

/// When a run counts as unstable (Monte Carlo) or must stop.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Bounds {
    /// End-effector position error, m.
    pub position_error: f64,
    /// Platform roll or pitch, rad.
    pub tilt: f64,
    /// Longest time with some rotor clamped at a bound, s.
    pub saturation: f64,
}

impl Default for Bounds {
    fn default() -> Self {
        // 0.5 m is 25 times the paper's tracking figure; 60 deg is where the platform can no
        // longer hover with positive rotor speeds; 1 s of saturation is ~40 rotor time constants.
        Bounds { position_error: 0.5, tilt: 60f64.to_radians(), saturation: 1.0 }
    }
}

/// Why a run ended early.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub enum Stop {
    NonFiniteState,
    InertiaNotPositiveDefinite,
    ControlFault(String),
    PositionErrorBound,
    TiltBound,
    SaturationBound,
}

impl Stop {
    pub fn label(&self) -> &'static str {
        match self {
            Stop::NonFiniteState => "non_finite_state",
            Stop::InertiaNotPositiveDefinite => "inertia_not_positive_definite",
            Stop::ControlFault(_) => "control_fault",
            Stop::PositionErrorBound => "position_error_bound",
            Stop::TiltBound => "tilt_bound",
            Stop::SaturationBound => "saturation_bound",
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_shipped_full_uncertainty_is_the_preset() {
        let text = include_str!("../../scenarios/full_uncertainty.yaml");
        let scenario: super::Scenario = serde_saphyr::from_str(text).unwrap();
        assert_eq!(scenario, super::Scenario::full_uncertainty());
        let text = include_str!("../../scenarios/full_uncertainty_differentiated.yaml");
        let scenario: super::Scenario = serde_saphyr::from_str(text).unwrap();
        assert_eq!(scenario, super::Scenario::full_uncertainty_differentiated());
    }
}
