//! What a run leaves for a replay (docs/simulation.md, "Replay"): `timeseries.csv`, one row per
//! recorded control step, and `run.json` beside it: the model (by name and spec hash), the
//! scenario, seed and k, why and when the run stopped, and the obstacles. `skyarm replay DIR`
//! reads the two; the columns are named in the header, so a reader finds them by name and new
//! columns go at the end.

use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};
use skyarm_controller::Obstacle;

use crate::{Run, Scenario, Stop};

/// The time series' file name in a run's directory.
pub const TIMESERIES: &str = "timeseries.csv";
/// The run's description beside it.
pub const RUN_JSON: &str = "run.json";

/// `run.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// What the run is, as a title: "experiment II (with H2)".
    pub label: String,
    pub model: String,
    /// FNV-1a 64 of the model's spec, 16 hex digits: a replay refuses a model whose spec
    /// is not the one the run flew.
    pub spec_hash: String,
    pub seed: u64,
    /// The parameter errors' scale (0 where the scenario has none).
    pub k: f64,
    /// Simulated time, s.
    pub duration_s: f64,
    pub stop: Option<StopRecord>,
    pub obstacles: Vec<ObstacleRecord>,
    /// The whole scenario as the simulator read it.
    pub scenario: serde_json::Value,
}

/// Why a run ended early, and when.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StopRecord {
    /// `Stop::label` (`tilt_bound`, `control_fault`, ..).
    pub reason: String,
    pub t: f64,
    /// The control fault's message, for a fault.
    pub detail: Option<String>,
}

/// A sphere in W (a point when `radius` is 0), m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObstacleRecord {
    pub center: [f64; 3],
    pub radius: f64,
}

impl RunRecord {
    /// The record of `run`, flown in `scenario` on the model `model` past `obstacles`.
    pub fn of(label: String, run: &Run, scenario: &Scenario, model: &skyarm_spec::Model, obstacles: &[Obstacle]) -> RunRecord {
        let s = &run.summary;
        RunRecord {
            label,
            model: model.name.clone(),
            spec_hash: format!("{:016x}", model.hash),
            seed: scenario.seed,
            k: scenario.error_scale(),
            duration_s: s.duration,
            stop: s.stop.as_ref().map(|(t, why)| StopRecord {
                reason: why.label().into(),
                t: *t,
                detail: match why {
                    Stop::ControlFault(fault) => Some(fault.clone()),
                    _ => None,
                },
            }),
            obstacles: obstacles.iter().map(|o| ObstacleRecord { center: o.center, radius: o.radius }).collect(),
            scenario: serde_json::to_value(scenario).unwrap_or(serde_json::Value::Null),
        }
    }

    /// Writes `dir/run.json` and `dir/timeseries.csv` (creating `dir`).
    pub fn write_with(&self, dir: &Path, run: &Run, nq: usize) -> Result<(), String> {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let path = dir.join(RUN_JSON);
        let text = serde_json::to_string_pretty(self).map_err(|e| format!("{}: {e}", path.display()))?;
        std::fs::write(&path, text + "\n").map_err(|e| format!("{}: {e}", path.display()))?;
        write_csv(&dir.join(TIMESERIES), run, nq)
    }

    /// Reads `dir/run.json`; a malformed file is named with the line and column.
    pub fn read(dir: &Path) -> Result<RunRecord, String> {
        let path = dir.join(RUN_JSON);
        let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        serde_json::from_str(&text).map_err(|e| {
            // serde_json ends its message with the position, which leads ours.
            let message = e.to_string();
            let cause = message.rsplit_once(" at line ").map_or(message.as_str(), |(cause, _)| cause);
            format!("{}:{}:{}: {cause}", path.display(), e.line(), e.column())
        })
    }
}

/// `[roll, pitch, yaw]` of `R = Rz(yaw) Ry(pitch) Rx(roll)` (docs/spec.md's Euler angles).
pub(crate) fn euler(r: &[[f64; 3]; 3]) -> [f64; 3] {
    skyarm_spec::export::rpy_of(&skyarm_spec::linalg::Mat3(*r))
}

/// The estimate's columns, `est_` before each: the base's coordinates, then their rates.
const ESTIMATE_COLUMNS: [&str; 12] = ["x", "y", "z", "roll", "pitch", "yaw", "vx", "vy", "vz", "roll_rate", "pitch_rate", "yaw_rate"];

/// A run's recorded samples as CSV, one row per sample: end-effector and desired positions,
/// errors, clearance, `q` and rotor speeds; with the IMU suite the base's true rates and the
/// estimate; then the desired orientation (roll, pitch, yaw), each rotor's command and
/// whether it is at a bound (0 or 1).
pub(crate) fn write_csv(path: &Path, run: &Run, nq: usize) -> Result<(), String> {
    let mut out = String::from("t,pe_x,pe_y,pe_z,pd_x,pd_y,pd_z,position_error,orientation_error,clearance");
    for k in 0..nq {
        let _ = write!(out, ",q{k}");
    }
    let nu = run.samples.first().map_or(0, |s| s.rotor_speeds.len());
    for k in 0..nu {
        let _ = write!(out, ",rotor{}_rad_s", k + 1);
    }
    let estimated = run.samples.first().is_some_and(|s| s.estimate.is_some());
    if estimated {
        for k in 0..6 {
            let _ = write!(out, ",qd{k}");
        }
        for name in ESTIMATE_COLUMNS {
            let _ = write!(out, ",est_{name}");
        }
    }
    out += ",pd_roll,pd_pitch,pd_yaw";
    for k in 0..nu {
        let _ = write!(out, ",rotor{}_cmd_rad_s", k + 1);
    }
    for k in 0..nu {
        let _ = write!(out, ",rotor{}_clamped", k + 1);
    }
    out.push('\n');
    for s in &run.samples {
        let _ = write!(out, "{:.4}", s.t);
        for v in s
            .end_effector
            .iter()
            .chain(&s.desired)
            .chain([s.position_error, s.orientation_error, s.clearance].iter())
            .chain(&s.q)
            .chain(&s.rotor_speeds)
        {
            let _ = write!(out, ",{v:.6e}");
        }
        if let Some(e) = s.estimate.as_ref().filter(|_| estimated) {
            for v in e.true_qd.iter().chain(&e.q).chain(&e.qd) {
                let _ = write!(out, ",{v:.6e}");
            }
        }
        for v in euler(&s.desired_rotation).iter().chain(&s.rotor_commands) {
            let _ = write!(out, ",{v:.6e}");
        }
        for &c in &s.rotor_clamped {
            out += if c { ",1" } else { ",0" };
        }
        out.push('\n');
    }
    std::fs::write(path, out).map_err(|e| format!("{}: {e}", path.display()))
}
