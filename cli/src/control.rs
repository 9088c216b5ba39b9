//! `skyarm control --model NAME --steps STEPS.json [--f32]`: the control law of a compiled
//! model stepped through given measurements, each step's command as JSON (full f64
//! precision: the cross-check of the Python and C bindings' controllers). STEPS.json:
//! `{"settings": {...the scenario's controller: block...}, "steps": [{"q": [...], "qd": [...],
//! "desired": {"position": [3], "rotation": [[3], [3], [3]], "velocity": [3], ...}}]}`.

use serde::Deserialize;
use serde_json::{Value, json};
use skyarm_controller::Desired;
use skyarm_sim::{Command, ControllerConfig, Precision};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Steps {
    #[serde(default)]
    pub settings: ControllerConfig,
    pub steps: Vec<Step>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Step {
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub desired: DesiredMotion,
}

/// [`Desired`] as JSON: position and rotation required, the rest zero when absent.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesiredMotion {
    pub position: [f64; 3],
    pub rotation: [[f64; 3]; 3],
    #[serde(default)]
    pub velocity: [f64; 3],
    #[serde(default)]
    pub acceleration: [f64; 3],
    #[serde(default)]
    pub angular_velocity: [f64; 3],
    #[serde(default)]
    pub angular_acceleration: [f64; 3],
}

impl DesiredMotion {
    pub fn desired(&self) -> Desired {
        Desired {
            position: self.position,
            velocity: self.velocity,
            acceleration: self.acceleration,
            rotation: self.rotation,
            angular_velocity: self.angular_velocity,
            angular_acceleration: self.angular_acceleration,
        }
    }
}

/// A number as JSON, a non-finite one as its name (`"inf"`, `"-inf"`, `"NaN"`: JSON has none,
/// and a clearance with no obstacle is infinite).
fn number(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { json!(x.to_string()) }
}

fn numbers(x: &[f64]) -> Value {
    Value::Array(x.iter().map(|&v| number(v)).collect())
}

/// One step's command (`skyarm_sim::Command`) as JSON.
pub fn command_json(c: &Command) -> Value {
    json!({
        "rotors": numbers(&c.rotors),
        "joints": numbers(&c.joints),
        "clamped": c.clamped,
        "lead_clamped": c.lead_clamped,
        "bounded": c.bounded,
        "unallocated": numbers(&c.unallocated),
        "position_error": number(c.position_error),
        "orientation_error": number(c.orientation_error),
        "sigma_min": number(c.sigma_min),
        "damping": number(c.damping),
        "clearance": number(c.clearance),
        "barrier_saturated": c.barrier_saturated,
        "near_singularity": c.near_singularity,
    })
}

/// The steps of `path` through model `name`'s controller.
pub fn run(name: &str, path: &str, single: bool) -> Result<Vec<Value>, String> {
    let entry = skyarm_sim::registry::find(name)?;
    let text = super::read_text(path)?;
    let steps: Steps = serde_json::from_str(&text).map_err(|e| format!("{path}: {e}"))?;
    steps.settings.validate().map_err(|e| format!("{path}: settings: {e}"))?;
    let nq = entry.info().nq;
    let model = skyarm_sim::compiled_model(entry.info());
    let mut law = entry.controller(if single { Precision::F32 } else { Precision::F64 });
    let mut settings = *law.settings();
    steps.settings.apply(&mut settings, model.rotor_reach());
    law.set_settings(settings);
    steps
        .steps
        .iter()
        .enumerate()
        .map(|(i, s)| {
            if s.q.len() != nq || s.qd.len() != nq {
                return Err(format!("{path}: steps[{i}]: q and qd need {nq} entries each"));
            }
            Ok(match law.step(&s.q, &s.qd, &s.desired.desired()) {
                Ok(c) => command_json(&c),
                Err(fault) => json!({ "fault": fault.to_string() }),
            })
        })
        .collect()
}
