//! The run as the page draws it: the model's fixed geometry (rotors in R, the arm's chain) and,
//! per frame, every pose in W, computed here by the numeric reference's forward kinematics
//! (`Reference::link_poses`, docs/spec.md "Joint frames") so that the page only draws. A frame
//! is one recorded sample; a long run keeps every `stride`-th (at most [`MAX_FRAMES`]), each
//! frame's values its own sample's (nothing is averaged, so a clamped rotor is shown at the
//! very sample the CSV marks it).

use std::fmt::Write as _;

use skyarm_spec::Model;
use skyarm_spec::linalg::{Mat3, Pose};
use skyarm_spec::reference::Reference;

use crate::Recording;

/// Frames in one page: 100 Hz for 30 s (experiment I's page holds 1,201).
pub const MAX_FRAMES: usize = 3000;

/// Keeps every `stride`-th of `rows` samples.
pub fn stride(rows: usize) -> usize {
    rows.div_ceil(MAX_FRAMES).max(1)
}

/// The page's data as JSON (numbers rounded to what a screen shows: 1e-5 m, 1e-5 of a unit
/// vector, 0.01 rad/s).
pub fn json(model: &Model, rec: &Recording) -> Result<String, String> {
    let t = &rec.table;
    let nq = model.nq();
    let nu = model.nu();
    let q_cols = t.coordinates(nq)?;
    let cmd_cols = t.columns((1..=nu).map(|k| format!("rotor{k}_cmd_rad_s")))?;
    let clamped_cols = t.columns((1..=nu).map(|k| format!("rotor{k}_clamped")))?;
    let speed_cols = t.columns((1..=nu).map(|k| format!("rotor{k}_rad_s")))?;
    let pd_cols = t.columns(["pd_x", "pd_y", "pd_z", "pd_roll", "pd_pitch", "pd_yaw"].into_iter().map(String::from))?;
    let [time, error] = [t.column("t")?, t.column("position_error")?];
    let mut reference = Reference::new(model);
    let mut f = Frames::default();
    // A diverged run's last rows are not finite: the page ends where the state still was.
    let used: Vec<usize> = q_cols.iter().chain(&cmd_cols).chain(&speed_cols).chain(&pd_cols).chain(&[time, error]).copied().collect();
    let finite = t.rows.iter().take_while(|row| used.iter().all(|&c| row[c].is_finite())).count();
    if finite == 0 {
        return Err(format!("{}:2: the first sample is not finite: nothing to draw", t.file));
    }
    let step = stride(finite);
    for row in t.rows[..finite].iter().step_by(step) {
        let q: Vec<f64> = q_cols.iter().map(|&c| row[c]).collect();
        let poses = reference.link_poses(&q).to_vec();
        let base = poses[5];
        let ee = reference.end_effector(&q);
        num(&mut f.t, row[time], 4);
        pose(&mut f.base, &base);
        for p in std::iter::once(base.compose(model.mount)).chain(poses[6..].iter().copied()).chain([ee]) {
            vec(&mut f.chain, &p.pos.0, 5);
        }
        rot(&mut f.ee, &ee.rot);
        let desired = Pose {
            rot: Mat3::from_rpy([row[pd_cols[3]], row[pd_cols[4]], row[pd_cols[5]]]),
            pos: skyarm_spec::linalg::Vec3([row[pd_cols[0]], row[pd_cols[1]], row[pd_cols[2]]]),
        };
        pose(&mut f.desired, &desired);
        cmd_cols.iter().for_each(|&c| num(&mut f.command, row[c], 2));
        speed_cols.iter().for_each(|&c| num(&mut f.speed, row[c], 2));
        clamped_cols.iter().for_each(|&c| f.clamped.push_str(if row[c] != 0.0 { "1," } else { "0," }));
        num(&mut f.error, row[error], 6);
        num(&mut f.tilt, q[3].abs().max(q[4].abs()), 6);
    }
    let mut out = format!("{{\"meta\":{},", meta(model, rec, step, finite)?);
    out += &format!("\"geometry\":{},", geometry(model));
    let arrays = [
        ("t", &f.t),
        ("base", &f.base),
        ("chain", &f.chain),
        ("ee", &f.ee),
        ("desired", &f.desired),
        ("command", &f.command),
        ("speed", &f.speed),
        ("clamped", &f.clamped),
        ("error", &f.error),
        ("tilt", &f.tilt),
    ];
    for (name, values) in arrays {
        let _ = write!(out, "\"{name}\":[{}],", values.trim_end_matches(','));
    }
    let obstacles: Vec<String> = rec
        .record
        .obstacles
        .iter()
        .map(|o| format!("{{\"center\":[{},{},{}],\"radius\":{}}}", o.center[0], o.center[1], o.center[2], o.radius))
        .collect();
    let _ = write!(out, "\"obstacles\":[{}]}}", obstacles.join(","));
    Ok(out)
}

/// Per-frame arrays, flattened, each value followed by a comma.
#[derive(Default)]
struct Frames {
    t: String,
    /// Position, then R row by row: 12 per frame.
    base: String,
    /// The arm's points: its mount on the base, each joint frame, the end effector (3 each).
    chain: String,
    /// The end effector's R (9 per frame; its position is the chain's last point).
    ee: String,
    /// The desired pose as `base` (12 per frame).
    desired: String,
    command: String,
    speed: String,
    clamped: String,
    error: String,
    tilt: String,
}

fn num(out: &mut String, x: f64, decimals: usize) {
    let s = format!("{x:.decimals$}");
    // Trailing zeros carry nothing; "-0" is 0.
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.') } else { &s };
    out.push_str(if s == "-0" { "0" } else { s });
    out.push(',');
}

fn vec(out: &mut String, v: &[f64; 3], decimals: usize) {
    v.iter().for_each(|&x| num(out, x, decimals));
}

fn rot(out: &mut String, r: &Mat3<f64>) {
    r.0.iter().for_each(|row| vec(out, row, 5));
}

fn pose(out: &mut String, p: &Pose<f64>) {
    vec(out, &p.pos.0, 5);
    rot(out, &p.rot);
}

/// The rotors in R (position, thrust axis, spin), the base's size and the rotor bounds.
fn geometry(model: &Model) -> String {
    let rotors: Vec<String> =
        model.rotors.iter().map(|r| format!("{{\"position\":{:?},\"axis\":{:?},\"spin\":{}}}", r.position.0, r.axis.0, r.spin)).collect();
    let bound = |u: f64| if u.is_finite() { format!("{}", u.sqrt()) } else { "null".into() };
    format!(
        "{{\"rotors\":[{}],\"reach\":{},\"joints\":{},\"speed_bounds\":[{},{}]}}",
        rotors.join(","),
        model.rotor_reach(),
        model.joints.len(),
        bound(model.u_min),
        bound(model.u_max)
    )
}

/// What the page prints beside the view: run.json's facts and where the data came from.
fn meta(model: &Model, rec: &Recording, stride: usize, finite: usize) -> Result<String, String> {
    let r = &rec.record;
    let stop = r.stop.as_ref().map(|s| {
        let detail = s.detail.as_ref().map_or(String::new(), |d| format!(" ({d})"));
        format!("{} at t = {:.3} s{detail}", s.reason, s.t)
    });
    let value = serde_json::json!({
        "label": r.label,
        "model": model.name,
        "spec_hash": r.spec_hash,
        "seed": r.seed.to_string(),
        "k": r.k,
        "duration_s": r.duration_s,
        "stop": stop,
        "samples": rec.table.rows.len(),
        "finite_samples": finite,
        "stride": stride,
        "source": rec.dir.display().to_string(),
        "imu": r.scenario.get("imu").is_some_and(serde_json::Value::is_object),
    });
    serde_json::to_string(&value).map_err(|e| e.to_string())
}
