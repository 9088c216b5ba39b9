//! The controller's settings in a scenario file: every switch and gain of
//! `skyarm_controller::Settings`, each optional (absent: the model's default, or what the
//! experiment sets), applied over the defaults. Unknown fields are refused; every magnitude is
//! checked against the physical range [`ControllerConfig::validate`] states.
//!
//! ```yaml
//! controller:
//!   gains: {position: 36, velocity: 12, orientation: 81, angular_velocity: 18}
//!   null_damping: 16            # K_N, 1/s
//!   observer: {enabled: false}  # eq. (8) alone
//!   estimator: {enabled: true, base_bandwidth: 25, joint_bandwidth: 25, base_latency: 0.004, null_damping: 40, disturbance: true}
//!   rotor_lead: {enabled: true, time_constant: 0.025, target: 0.008}
//!   rotor_identification: {enabled: true, memory: 1.0, prior: 2000, delay: 0.004}
//!   level: {gain: 60, max_tilt: 0.6}
//!   obstacle_avoidance: {gain: 6, activation_distance: 1, closest_distance: 0.03, attitude_weight: 0.3}
//!   joint_limits: {gain: 1, normalized: false}
//!   inverse: {threshold: 0.1, lambda_max: 0.1}
//!   com_estimation: {enabled: true, time_constant: 0.5, limit: 0.15}
//!   momentum_observer: {enabled: true, bandwidth: 80, actuator_lag: 0.008}
//!   desaturation: {enabled: true, priority: [1, 1, 0, 0, 0, 2]}   # x y z roll pitch yaw, 0 first
//!   bounded_acceleration: {enabled: true, attitude: 100, task: 1, rest: 0.01}
//!   base_com: [0.0, 0.0, 0.0]   # m in R, where the estimate starts
//! ```

use serde::{Deserialize, Serialize};
use skyarm_controller::Settings;
use skyarm_controller::estimator::Estimator;
use skyarm_controller::observer::Observer;
use skyarm_controller::redundancy::{JointLimits, LevelPlatform, Posture};
use skyarm_controller::rotor_identification::RotorIdentification;
use skyarm_controller::rotor_lead::RotorLead;
use skyarm_controller::{AttitudeTask, BoundedAcceleration, ComEstimation, Desaturation, MomentumObserver};

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerConfig {
    pub gains: GainsConfig,
    /// `K_N` of `z = -grad H - K_N qd`, 1/s (0: the paper's eq. 17).
    pub null_damping: Option<f64>,
    pub observer: ObserverConfig,
    pub estimator: EstimatorConfig,
    pub rotor_lead: RotorLeadConfig,
    pub rotor_identification: RotorIdentificationConfig,
    pub level: LevelConfig,
    pub obstacle_avoidance: AvoidanceConfig,
    pub joint_limits: JointLimitsConfig,
    pub inverse: InverseConfig,
    pub com_estimation: ComEstimationConfig,
    pub attitude: AttitudeConfig,
    pub posture: PostureConfig,
    pub momentum_observer: MomentumObserverConfig,
    pub desaturation: DesaturationConfig,
    pub bounded_acceleration: BoundedAccelerationConfig,
    /// m in R: where the controller takes the base's centre of mass to be at the start.
    pub base_com: Option<[f64; 3]>,
}

/// H4, the arm's posture (`skyarm_controller::redundancy::Posture`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PostureConfig {
    pub enabled: Option<bool>,
    /// 1/s^2
    pub gain: Option<f64>,
}

/// The generalized-momentum observer (`skyarm_controller::momentum_observer`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MomentumObserverConfig {
    pub enabled: Option<bool>,
    /// rad/s, the base's rows
    pub bandwidth: Option<f64>,
    /// rad/s, the joints' rows (absent: the experiment's own, else the base's)
    pub joint_bandwidth: Option<f64>,
    /// rad/s, a second stage on the residual (absent: the experiment's own, else none)
    pub smoothing: Option<f64>,
    /// s
    pub actuator_lag: Option<f64>,
}

/// Desaturation by priority (`skyarm_controller::desaturation`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DesaturationConfig {
    pub enabled: Option<bool>,
    /// The level of each generalized force of the base (x, y, z, roll, pitch, yaw), 0 first.
    pub priority: Option<[u8; 6]>,
}

/// The joint acceleration bounded by the rotors (`skyarm_controller::bounded_acceleration`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BoundedAccelerationConfig {
    pub enabled: Option<bool>,
    /// The weights of the base's roll and pitch, the end effector's task and every coordinate.
    pub attitude: Option<f64>,
    pub task: Option<f64>,
    pub rest: Option<f64>,
    /// A fraction of the input range, [0, 0.4].
    pub margin: Option<f64>,
}

/// The base's attitude as a second task (`skyarm_controller::attitude_task`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AttitudeConfig {
    pub enabled: Option<bool>,
    /// rad/s
    pub frequency: Option<f64>,
    pub damping: Option<f64>,
}

/// The rotors' lags identified from the ESCs' reports (`skyarm_controller::rotor_identification`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RotorIdentificationConfig {
    pub enabled: Option<bool>,
    /// s
    pub memory: Option<f64>,
    /// (rad/s)^2
    pub prior: Option<f64>,
    /// s
    pub delay: Option<f64>,
}

/// The centre-of-mass estimation (`skyarm_controller::com_estimation`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ComEstimationConfig {
    pub enabled: Option<bool>,
    /// s
    pub time_constant: Option<f64>,
    /// m
    pub limit: Option<f64>,
}

/// Eq. (12)-(13): `K_P2`, `K_P1`, `K_w2`, `K_w1`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GainsConfig {
    pub position: Option<f64>,
    pub velocity: Option<f64>,
    pub orientation: Option<f64>,
    pub angular_velocity: Option<f64>,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ObserverConfig {
    pub enabled: Option<bool>,
    /// rad/s
    pub bandwidth: Option<f64>,
    /// Bound on the estimate, m/s^2 or rad/s^2.
    pub limit: Option<f64>,
}

/// The state estimator on the measured positions (`skyarm_controller::estimator`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EstimatorConfig {
    pub enabled: Option<bool>,
    /// rad/s
    pub base_bandwidth: Option<f64>,
    pub joint_bandwidth: Option<f64>,
    /// m/s^2 or rad/s^2
    pub limit: Option<f64>,
    /// s: how late the base's positions arrive.
    pub base_latency: Option<f64>,
    /// `K_N` while the estimator is on, 1/s (the top-level `null_damping` applies without it).
    pub null_damping: Option<f64>,
    /// Estimate the disturbance too (default true; false: velocities alone).
    pub disturbance: Option<bool>,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RotorLeadConfig {
    pub enabled: Option<bool>,
    /// `tau_m`, s
    pub time_constant: Option<f64>,
    /// `tau_e`, s
    pub target: Option<f64>,
}

/// H1, eq. (18).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LevelConfig {
    pub enabled: Option<bool>,
    pub gain: Option<f64>,
    /// rad
    pub max_tilt: Option<f64>,
}

/// H2, eq. (19) (switched on by the experiment that has obstacles).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AvoidanceConfig {
    pub gain: Option<f64>,
    /// m
    pub activation_distance: Option<f64>,
    /// m: clearance below which the virtual force stops growing.
    pub closest_distance: Option<f64>,
    /// Of the attitude part of `grad H2` (1: the plain gradient).
    pub attitude_weight: Option<f64>,
    /// m: the virtual cylinder's radius beyond the rotors, and its half height.
    pub cylinder_margin: Option<f64>,
    pub cylinder_half_height: Option<f64>,
}

/// H3, eq. (20).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct JointLimitsConfig {
    pub enabled: Option<bool>,
    pub gain: Option<f64>,
    /// Terms divided by `gamma_i^2` (`false`: the paper's eq. 20 as written).
    pub normalized: Option<bool>,
    /// Stiffness bounded by `K_N^2 / 4` (`false`: the barrier of eq. 20 up to 98 %).
    pub bounded: Option<bool>,
}

/// The damped inverse `J^#`: damping up to `lambda_max` below `sigma_min = threshold`
/// (`lambda_max: 0`: the plain pseudo-inverse of eq. 11).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InverseConfig {
    pub threshold: Option<f64>,
    pub lambda_max: Option<f64>,
}

/// `Some(x)` of `value` inside `[lo, hi]` (`open_low`: `lo` itself excluded).
fn check(name: &str, value: Option<f64>, lo: f64, hi: f64, open_low: bool, unit: &str) -> Result<(), String> {
    let Some(v) = value else { return Ok(()) };
    let low_ok = if open_low { v > lo } else { v >= lo };
    if v.is_finite() && low_ok && v <= hi {
        return Ok(());
    }
    let bracket = if open_low { "(" } else { "[" };
    Err(format!("controller.{name} = {v} is outside its physical range {bracket}{lo}, {hi}] {unit}"))
}

fn set(target: &mut f64, value: Option<f64>) {
    if let Some(v) = value {
        *target = v;
    }
}

/// `Some(default)` when `enabled` asks for a part that is off, `None` when it asks for off.
fn toggle<T>(part: &mut Option<T>, enabled: Option<bool>, default: impl FnOnce() -> T) {
    match enabled {
        Some(false) => *part = None,
        Some(true) if part.is_none() => *part = Some(default()),
        _ => {}
    }
}

impl ControllerConfig {
    /// The paper's controller as written (`scenarios/paper_controller.yaml` says why each
    /// setting; a test holds the file to this).
    pub fn paper() -> ControllerConfig {
        ControllerConfig {
            gains: GainsConfig { position: Some(100.0), velocity: Some(20.0), orientation: Some(225.0), angular_velocity: Some(30.0) },
            null_damping: Some(0.0),
            observer: ObserverConfig { enabled: Some(false), ..Default::default() },
            momentum_observer: MomentumObserverConfig { enabled: Some(false), ..Default::default() },
            estimator: EstimatorConfig { enabled: Some(false), ..Default::default() },
            com_estimation: ComEstimationConfig { enabled: Some(false), ..Default::default() },
            rotor_lead: RotorLeadConfig { enabled: Some(false), ..Default::default() },
            obstacle_avoidance: AvoidanceConfig { closest_distance: Some(0.001), attitude_weight: Some(1.0), ..Default::default() },
            joint_limits: JointLimitsConfig { normalized: Some(false), bounded: Some(false), ..Default::default() },
            inverse: InverseConfig { lambda_max: Some(0.0), ..Default::default() },
            bounded_acceleration: BoundedAccelerationConfig { enabled: Some(false), ..Default::default() },
            ..Default::default()
        }
    }

    /// The default before the studies of every realistic error: velocities used as measured
    /// even where they are differentiated positions (no state estimator).
    pub fn previous() -> ControllerConfig {
        ControllerConfig { estimator: EstimatorConfig { enabled: Some(false), ..Default::default() }, ..Default::default() }
    }

    /// Refuses magnitudes no controller on a flying platform would be set to. The ranges:
    /// stiffnesses `K_P2`, `K_w2` up to 1e4 1/s^2 and dampings up to 200 1/s (a 100 rad/s
    /// loop, far past what a 500 Hz loop with rotor lag holds); `K_N` up to 200 1/s; an
    /// observer up to 200 rad/s bounded at most at 1e3; time constants up to 0.5 s with the
    /// lead's target no slower than the rotor; H1's tilt below 90 deg; distances up to 10 m;
    /// weights in [0, 1]; gains of H1-H3 up to 1e3; damping of the inverse up to 10.
    pub fn validate(&self) -> Result<(), String> {
        let g = &self.gains;
        check("gains.position", g.position, 0.0, 1e4, true, "1/s^2")?;
        check("gains.orientation", g.orientation, 0.0, 1e4, true, "1/s^2")?;
        check("gains.velocity", g.velocity, 0.0, 200.0, true, "1/s")?;
        check("gains.angular_velocity", g.angular_velocity, 0.0, 200.0, true, "1/s")?;
        check("null_damping", self.null_damping, 0.0, 200.0, false, "1/s")?;
        check("observer.bandwidth", self.observer.bandwidth, 0.0, 200.0, true, "rad/s")?;
        check("observer.limit", self.observer.limit, 0.0, 1e3, true, "m/s^2 or rad/s^2")?;
        let e = &self.estimator;
        check("estimator.base_bandwidth", e.base_bandwidth, 0.0, 80.0, true, "rad/s")?;
        check("estimator.joint_bandwidth", e.joint_bandwidth, 0.0, 80.0, true, "rad/s")?;
        check("estimator.limit", e.limit, 0.0, 1e3, true, "m/s^2 or rad/s^2")?;
        check("estimator.base_latency", e.base_latency, 0.0, 0.03, false, "s")?;
        check("estimator.null_damping", e.null_damping, 0.0, 200.0, false, "1/s")?;
        let lead = &self.rotor_lead;
        check("rotor_lead.time_constant", lead.time_constant, 0.0, 0.5, true, "s")?;
        check("rotor_lead.target", lead.target, 0.0, 0.5, true, "s")?;
        if let (Some(tau_m), Some(tau_e)) = (lead.time_constant, lead.target)
            && tau_e > tau_m
        {
            return Err(format!("controller.rotor_lead.target ({tau_e} s) is slower than the rotor it leads ({tau_m} s)"));
        }
        let id = &self.rotor_identification;
        check("rotor_identification.memory", id.memory, 0.0, 60.0, true, "s")?;
        check("rotor_identification.prior", id.prior, 0.0, 1e9, true, "(rad/s)^2")?;
        check("rotor_identification.delay", id.delay, 0.0, 0.02, false, "s")?;
        check("level.gain", self.level.gain, 0.0, 1e3, false, "")?;
        check("level.max_tilt", self.level.max_tilt, 0.0, 1.5, true, "rad")?;
        let h2 = &self.obstacle_avoidance;
        check("obstacle_avoidance.gain", h2.gain, 0.0, 1e3, false, "")?;
        check("obstacle_avoidance.activation_distance", h2.activation_distance, 0.0, 10.0, true, "m")?;
        check("obstacle_avoidance.closest_distance", h2.closest_distance, 0.0, 10.0, true, "m")?;
        check("obstacle_avoidance.attitude_weight", h2.attitude_weight, 0.0, 1.0, false, "")?;
        check("obstacle_avoidance.cylinder_margin", h2.cylinder_margin, 0.0, 2.0, false, "m")?;
        check("obstacle_avoidance.cylinder_half_height", h2.cylinder_half_height, 0.0, 2.0, true, "m")?;
        check("joint_limits.gain", self.joint_limits.gain, 0.0, 1e3, false, "")?;
        check("inverse.threshold", self.inverse.threshold, 0.0, 10.0, false, "")?;
        check("inverse.lambda_max", self.inverse.lambda_max, 0.0, 10.0, false, "")?;
        check("com_estimation.time_constant", self.com_estimation.time_constant, 0.0, 60.0, true, "s")?;
        check("com_estimation.limit", self.com_estimation.limit, 0.0, 1.0, true, "m")?;
        check("attitude.frequency", self.attitude.frequency, 0.0, 100.0, true, "rad/s")?;
        check("attitude.damping", self.attitude.damping, 0.0, 1.0, false, "")?;
        check("momentum_observer.bandwidth", self.momentum_observer.bandwidth, 0.0, 500.0, true, "rad/s")?;
        check("momentum_observer.joint_bandwidth", self.momentum_observer.joint_bandwidth, 0.0, 500.0, true, "rad/s")?;
        check("momentum_observer.smoothing", self.momentum_observer.smoothing, 0.0, 500.0, true, "rad/s")?;
        check("momentum_observer.actuator_lag", self.momentum_observer.actuator_lag, 0.0, 0.5, false, "s")?;
        check("posture.gain", self.posture.gain, 0.0, 1e4, false, "1/s^2")?;
        let b = &self.bounded_acceleration;
        check("bounded_acceleration.attitude", b.attitude, 0.0, 1e6, false, "")?;
        check("bounded_acceleration.task", b.task, 0.0, 1e6, false, "")?;
        check("bounded_acceleration.rest", b.rest, 0.0, 1e6, true, "")?;
        check("bounded_acceleration.margin", b.margin, 0.0, 0.4, false, "")?;
        for (axis, c) in self.base_com.iter().flatten().enumerate() {
            check(&format!("base_com[{axis}]"), Some(*c), -1.0, 1.0, false, "m")?;
        }
        Ok(())
    }

    /// These settings over `settings`; `rotor_reach` is the model's (for the cylinder margin).
    pub fn apply(&self, settings: &mut Settings, rotor_reach: f64) {
        let g = &mut settings.gains;
        set(&mut g.position, self.gains.position);
        set(&mut g.velocity, self.gains.velocity);
        set(&mut g.orientation, self.gains.orientation);
        set(&mut g.angular_velocity, self.gains.angular_velocity);
        toggle(&mut settings.observer, self.observer.enabled, Observer::default);
        if let Some(o) = settings.observer.as_mut() {
            set(&mut o.bandwidth, self.observer.bandwidth);
            set(&mut o.limit, self.observer.limit);
        }
        toggle(&mut settings.estimator, self.estimator.enabled, Estimator::default);
        if let Some(e) = settings.estimator.as_mut() {
            set(&mut e.base_bandwidth, self.estimator.base_bandwidth);
            set(&mut e.joint_bandwidth, self.estimator.joint_bandwidth);
            set(&mut e.limit, self.estimator.limit);
            set(&mut e.base_latency, self.estimator.base_latency);
            set(&mut e.null_damping, self.estimator.null_damping);
            if let Some(d) = self.estimator.disturbance {
                e.disturbance = d;
            }
        }
        toggle(&mut settings.rotor_lead, self.rotor_lead.enabled, RotorLead::default);
        if let Some(l) = settings.rotor_lead.as_mut() {
            set(&mut l.time_constant, self.rotor_lead.time_constant);
            set(&mut l.target, self.rotor_lead.target);
        }
        toggle(&mut settings.rotor_identification, self.rotor_identification.enabled, RotorIdentification::default);
        if let Some(i) = settings.rotor_identification.as_mut() {
            set(&mut i.memory, self.rotor_identification.memory);
            set(&mut i.prior, self.rotor_identification.prior);
            set(&mut i.delay, self.rotor_identification.delay);
        }
        toggle(&mut settings.com_estimation, self.com_estimation.enabled, ComEstimation::default);
        if let Some(e) = settings.com_estimation.as_mut() {
            set(&mut e.time_constant, self.com_estimation.time_constant);
            set(&mut e.limit, self.com_estimation.limit);
        }
        toggle(&mut settings.attitude, self.attitude.enabled, AttitudeTask::default);
        if let Some(a) = settings.attitude.as_mut() {
            set(&mut a.frequency, self.attitude.frequency);
            set(&mut a.damping, self.attitude.damping);
        }
        toggle(&mut settings.momentum_observer, self.momentum_observer.enabled, MomentumObserver::default);
        if let Some(m) = settings.momentum_observer.as_mut() {
            set(&mut m.bandwidth, self.momentum_observer.bandwidth);
            set(&mut m.actuator_lag, self.momentum_observer.actuator_lag);
            if let Some(b) = self.momentum_observer.joint_bandwidth {
                m.joint_bandwidth = Some(b);
            }
            if let Some(b) = self.momentum_observer.smoothing {
                m.smoothing = Some(b);
            }
        }
        toggle(&mut settings.desaturation, self.desaturation.enabled, Desaturation::default);
        if let (Some(d), Some(p)) = (settings.desaturation.as_mut(), self.desaturation.priority) {
            d.priority = p;
        }
        toggle(&mut settings.bounded_acceleration, self.bounded_acceleration.enabled, BoundedAcceleration::default);
        if let Some(b) = settings.bounded_acceleration.as_mut() {
            set(&mut b.attitude, self.bounded_acceleration.attitude);
            set(&mut b.task, self.bounded_acceleration.task);
            set(&mut b.rest, self.bounded_acceleration.rest);
            set(&mut b.margin, self.bounded_acceleration.margin);
        }
        if let Some(c) = self.base_com {
            settings.base_com = c;
        }
        set(&mut settings.damping.threshold, self.inverse.threshold);
        set(&mut settings.damping.lambda_max, self.inverse.lambda_max);
        let r = &mut settings.redundancy;
        set(&mut r.null_damping, self.null_damping);
        toggle(&mut r.posture, self.posture.enabled, || Posture { gain: 16.0 });
        if let Some(p) = r.posture.as_mut() {
            set(&mut p.gain, self.posture.gain);
        }
        toggle(&mut r.level, self.level.enabled, || LevelPlatform { gain: 60.0, max_tilt: 0.6 });
        if let Some(h1) = r.level.as_mut() {
            set(&mut h1.gain, self.level.gain);
            set(&mut h1.max_tilt, self.level.max_tilt);
        }
        if let Some(h2) = r.obstacles.as_mut() {
            let c = &self.obstacle_avoidance;
            set(&mut h2.gain, c.gain);
            set(&mut h2.activation_distance, c.activation_distance);
            set(&mut h2.closest_distance, c.closest_distance);
            set(&mut h2.attitude_weight, c.attitude_weight);
            set(&mut h2.cylinder_half_height, c.cylinder_half_height);
            if let Some(margin) = c.cylinder_margin {
                h2.cylinder_radius = rotor_reach + margin;
            }
        }
        toggle(&mut r.joint_limits, self.joint_limits.enabled, || JointLimits { gain: 1.0, normalized: true, bounded: true });
        if let Some(h3) = r.joint_limits.as_mut() {
            set(&mut h3.gain, self.joint_limits.gain);
            if let Some(n) = self.joint_limits.normalized {
                h3.normalized = n;
            }
            if let Some(b) = self.joint_limits.bounded {
                h3.bounded = b;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> Settings {
        Settings::for_model(&skyarm_generated::tilthex_arm4::PARAMETERS)
    }

    #[test]
    fn an_empty_section_changes_nothing_and_each_switch_acts() {
        let defaults = settings();
        let mut s = defaults;
        ControllerConfig::default().apply(&mut s, 0.4);
        assert_eq!(s, defaults);
        let text = "observer: {enabled: false}\nrotor_lead: {enabled: false}\nnull_damping: 0\njoint_limits: {normalized: false}\ninverse: {lambda_max: 0}\ngains: {position: 100}\n";
        let config: ControllerConfig = serde_saphyr::from_str(text).unwrap();
        config.validate().unwrap();
        config.apply(&mut s, 0.4);
        assert!(s.observer.is_none() && s.rotor_lead.is_none());
        assert_eq!(s.redundancy.null_damping, 0.0);
        assert_eq!(s.redundancy.joint_limits.map(|h3| h3.normalized), Some(false));
        assert_eq!(s.damping.lambda_max, 0.0);
        assert_eq!(s.gains.position, 100.0);
        assert_eq!(s.gains.velocity, defaults.gains.velocity);
    }

    #[test]
    fn the_shipped_paper_controller_is_the_paper_preset() {
        let text = include_str!("../../scenarios/paper_controller.yaml");
        let scenario: crate::Scenario = serde_saphyr::from_str(text).unwrap();
        assert_eq!(scenario.controller, ControllerConfig::paper());
        assert_eq!(crate::Scenario { controller: ControllerConfig::default(), ..scenario }, crate::Scenario::default());
    }

    #[test]
    fn magnitudes_outside_their_ranges_and_unknown_fields_are_refused() {
        for (text, field) in [
            ("gains: {position: -1}", "gains.position"),
            ("null_damping: 1e9", "null_damping"),
            ("level: {max_tilt: 2.0}", "level.max_tilt"),
            ("rotor_lead: {time_constant: 0.01, target: 0.02}", "rotor_lead.target"),
            ("obstacle_avoidance: {attitude_weight: .nan}", "attitude_weight"),
        ] {
            let config: ControllerConfig = serde_saphyr::from_str(text).unwrap();
            let e = config.validate().unwrap_err();
            assert!(e.contains(field), "{text}: {e}");
        }
        assert!(serde_saphyr::from_str::<ControllerConfig>("observer: {bandwith: 3}").is_err());
    }
}
