//! Ablations as runs (`skyarm ablate`): two studies, the default errors at k = 10 and every
//! realistic error (`Scenario::full_uncertainty`) at k = 2 (where some trials fly and some do
//! not), flown with the shipped controller, with each of its additions to the paper removed
//! in turn, with the state estimator switched the other way, with what limits the second
//! study (the base's centre of mass told to the controller or estimated in flight, a take-off
//! from a stand, the estimator's self-motion damping), with the paper's controller as written, and with
//! the paper's controller given only the self-motion damping. Each variant
//! is a change of the scenario (controller settings are part of it), so any row can be flown
//! again with `skyarm montecarlo --scenario`. Writes `summary.json`
//! (`{"studies": [{"study", "variant", "trials", "unstable", "median_rms_m"}]}`) and each
//! variant's usual study outputs in `DIR/STUDY_VARIANT/`.

use std::path::Path;

use serde::Serialize;

use super::montecarlo::{Study, run_study};
use crate::controller_config::{
    AttitudeConfig, BoundedAccelerationConfig, ComEstimationConfig, ControllerConfig, DesaturationConfig, EstimatorConfig,
    JointLimitsConfig, MomentumObserverConfig, ObserverConfig, PostureConfig, RotorIdentificationConfig, RotorLeadConfig,
};
use crate::{ParameterErrors, Scenario};

/// One variant: its name, what it changes, and the change.
pub struct Variant {
    pub name: &'static str,
    pub what: &'static str,
    pub apply: fn(&mut Scenario),
}

/// The variants, the shipped controller first. "Whatever is added later" goes here.
pub const VARIANTS: [Variant; 25] = [
    Variant { name: "shipped", what: "the controller as shipped", apply: |_| {} },
    Variant {
        name: "no_observer",
        what: "without a disturbance estimate (eq. 8 alone: no momentum or velocity observer, the estimator's velocities alone)",
        apply: |s| {
            s.controller.observer = ObserverConfig { enabled: Some(false), ..Default::default() };
            s.controller.momentum_observer = MomentumObserverConfig { enabled: Some(false), ..Default::default() };
            s.controller.estimator.disturbance = Some(false);
        },
    },
    Variant {
        name: "no_rotor_lead",
        what: "without the rotor lead (speeds commanded as allocated)",
        apply: |s| s.controller.rotor_lead = RotorLeadConfig { enabled: Some(false), ..Default::default() },
    },
    Variant {
        name: "no_null_damping",
        what: "without self-motion damping (K_N = 0, eq. 17, also while the estimator is on)",
        apply: |s| {
            s.controller.null_damping = Some(0.0);
            s.controller.estimator.null_damping = Some(0.0);
        },
    },
    Variant {
        name: "stiff_gains",
        what: "with the gains before softening (10 and 15 rad/s)",
        apply: |s| s.controller.gains = ControllerConfig::paper().gains,
    },
    Variant {
        name: "unbounded_barrier",
        what: "H3's stiffness not bounded (the tan^2 barrier up to 98 % of the range)",
        apply: |s| s.controller.joint_limits = JointLimitsConfig { bounded: Some(false), ..Default::default() },
    },
    Variant {
        name: "no_inertia_redraw",
        what: "plants with unrealizable inertias kept as drawn",
        apply: |s| s.errors = ParameterErrors { physical: false, ..s.errors },
    },
    Variant {
        name: "with_estimator",
        what: "with the state estimator on the measured positions, told the motion capture's latency (none left after the IMU suite's filter)",
        apply: |s| {
            let latency = if s.imu.is_some() { 0.0 } else { s.motion_capture_latency };
            s.controller.estimator = EstimatorConfig { enabled: Some(true), base_latency: Some(latency), ..Default::default() }
        },
    },
    Variant {
        name: "no_estimator",
        what: "velocities used as measured: the navigation filter's and the encoders' differences with the IMU suite, differentiated positions otherwise (the previous default; no momentum observer)",
        apply: |s| {
            s.controller.estimator = ControllerConfig::previous().estimator;
            s.controller.momentum_observer = MomentumObserverConfig { enabled: Some(false), ..Default::default() };
        },
    },
    Variant {
        name: "knows_com",
        what: "the controller told where the plant's base centre of mass is",
        apply: |s| s.controller_knows_com = true,
    },
    Variant {
        name: "com_estimation",
        what: "the base's centre of mass estimated in flight (com_estimation.rs)",
        apply: |s| s.controller.com_estimation = ComEstimationConfig { enabled: Some(true), ..Default::default() },
    },
    Variant { name: "take_off", what: "a take-off from a stand that lets go over 2 s (support.rs)", apply: |s| s.release = 2.0 },
    Variant {
        name: "estimator_null_damping_16",
        what: "K_N = 16 with the estimator on too (its default is 40)",
        apply: |s| s.controller.estimator.null_damping = Some(16.0),
    },
    Variant {
        name: "with_posture",
        what: "with H4, the arm held towards its first posture (redundancy.rs `Posture`)",
        apply: |s| s.controller.posture = PostureConfig { enabled: Some(true), ..Default::default() },
    },
    Variant {
        name: "with_attitude_task",
        what: "with the base's roll and pitch as a second task under the end effector's (attitude_task.rs)",
        apply: |s| s.controller.attitude = AttitudeConfig { enabled: Some(true), ..Default::default() },
    },
    Variant {
        name: "velocity_observer",
        what: "the disturbance estimated in acceleration space by the velocity observer (observer.rs, 8 rad/s) instead of the momentum observer in force space (the default before 2026-12-22)",
        apply: |s| {
            s.controller.momentum_observer = MomentumObserverConfig { enabled: Some(false), ..Default::default() };
            s.controller.observer = ObserverConfig { enabled: Some(true), ..Default::default() };
        },
    },
    Variant {
        name: "no_momentum_observer",
        what: "with the IMU suite, the estimator at 25 rad/s and its own disturbance estimate instead of the momentum observer, the rotor lead's 8 ms (the previous default)",
        apply: |s| {
            s.controller.momentum_observer = MomentumObserverConfig { enabled: Some(false), ..Default::default() };
            s.controller.rotor_lead.target = Some(0.008);
            s.controller.estimator.base_bandwidth = Some(25.0);
            s.controller.estimator.joint_bandwidth = Some(25.0);
        },
    },
    Variant {
        name: "no_com_estimation",
        what: "with the IMU suite, the base's centre of mass not estimated in flight (com_estimation.rs; the momentum observer still takes its moment out)",
        apply: |s| s.controller.com_estimation = ComEstimationConfig { enabled: Some(false), ..Default::default() },
    },
    Variant {
        name: "no_desaturation",
        what: "with the IMU suite, a wrench the rotors cannot give clamped rotor by rotor instead of scaled by priority (desaturation.rs)",
        apply: |s| s.controller.desaturation = DesaturationConfig { enabled: Some(false), ..Default::default() },
    },
    Variant {
        name: "with_desaturation",
        what: "a wrench the rotors cannot give scaled by priority, the thrust and the attitude kept (desaturation.rs; on with the IMU suite)",
        apply: |s| s.controller.desaturation = DesaturationConfig { enabled: Some(true), ..Default::default() },
    },
    Variant {
        name: "no_bounded_acceleration",
        what: "a wrench the rotors cannot give clamped (desaturated by axes with the IMU suite) instead of the joint acceleration moved to the nearest the rotors can give, the attitude kept first (bounded_acceleration.rs)",
        apply: |s| s.controller.bounded_acceleration = BoundedAccelerationConfig { enabled: Some(false), ..Default::default() },
    },
    Variant {
        name: "no_rotor_identification",
        what: "with the IMU suite, the ESCs' speed reports not used: every rotor's lag taken as the lead's 25 ms instead of identified in flight (rotor_identification.rs)",
        apply: |s| s.controller.rotor_identification = RotorIdentificationConfig { enabled: Some(false), ..Default::default() },
    },
    Variant {
        name: "level_gain_60",
        what: "with the IMU suite, H1 at the paper's gain 60 instead of critically damped by the estimator's K_N (117 at K_N = 40)",
        apply: |s| s.controller.level.gain = Some(60.0),
    },
    Variant { name: "paper", what: "the paper's controller as written", apply: |s| s.controller = ControllerConfig::paper() },
    Variant {
        name: "paper_with_null_damping",
        what: "the paper's controller with K_N = 16",
        apply: |s| s.controller = ControllerConfig { null_damping: Some(16.0), ..ControllerConfig::paper() },
    },
];

/// The studies ablated: name, scenario, k.
pub fn studies() -> [(&'static str, Scenario, f64); 2] {
    [("default_k10", Scenario::default(), 10.0), ("full_uncertainty_k2", Scenario::full_uncertainty(), 2.0)]
}

#[derive(Clone, Debug, Serialize)]
pub struct Row {
    pub study: String,
    pub variant: String,
    pub what: String,
    pub trials: usize,
    pub unstable: usize,
    /// Over the stable trials (`null` when none).
    pub median_rms_m: Option<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Ablations {
    pub model: String,
    pub seeds: Vec<u64>,
    pub studies: Vec<Row>,
}

/// Flies every study with every variant into `dir`.
pub fn run(model: &str, trials: usize, seeds: &[u64], threads: usize, dir: &Path, progress: bool) -> Result<Ablations, String> {
    let mut rows = Vec::new();
    for (study_name, scenario, k) in studies() {
        for variant in &VARIANTS {
            let mut scenario = scenario.clone();
            (variant.apply)(&mut scenario);
            let study = Study {
                model: model.into(),
                trials,
                conditions: vec![k],
                seeds: seeds.to_vec(),
                threads,
                scenario,
                bounds: Default::default(),
            };
            let summary = run_study(&study, &dir.join(format!("{study_name}_{}", variant.name)), progress)?;
            let c = &summary.conditions[0];
            rows.push(Row {
                study: study_name.into(),
                variant: variant.name.into(),
                what: variant.what.into(),
                trials: c.trials,
                unstable: c.unstable,
                median_rms_m: (c.trials > c.unstable).then_some(c.rms_position_error_m.median),
            });
            if progress {
                eprintln!("{study_name} {}: {} of {} unstable", variant.name, c.unstable, c.trials);
            }
        }
    }
    let ablations = Ablations { model: model.into(), seeds: seeds.to_vec(), studies: rows };
    let text = serde_json::to_string_pretty(&ablations).map_err(|e| e.to_string())?;
    std::fs::write(dir.join("summary.json"), text + "\n").map_err(|e| format!("{}: {e}", dir.display()))?;
    Ok(ablations)
}

/// The table of the report.
pub fn table(a: &Ablations) -> String {
    let mut out = String::from("| study | variant | unstable | median RMS error [m] |\n|---|---|---|---|\n");
    for r in &a.studies {
        let rms = r.median_rms_m.map_or("-".to_string(), |m| format!("{m:.4}"));
        out += &format!("| {} | {} ({}) | {} / {} | {rms} |\n", r.study, r.variant, r.what, r.unstable, r.trials);
    }
    out
}

#[cfg(test)]
mod tests {
    /// Every variant changes the scenario it is applied to (a variant equal to the shipped
    /// controller would be a row that measures nothing), and no two variants agree.
    #[test]
    fn every_variant_changes_something() {
        for (name, scenario, _) in super::studies() {
            let changed: Vec<crate::Scenario> = super::VARIANTS
                .iter()
                .map(|v| {
                    let mut s = scenario.clone();
                    (v.apply)(&mut s);
                    s
                })
                .collect();
            for (i, a) in changed.iter().enumerate() {
                for b in &changed[i + 1..] {
                    assert_ne!(a, b, "{name}: two variants fly the same scenario");
                }
            }
        }
    }
}
