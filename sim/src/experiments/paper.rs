//! Experiments I and II of Sec. 5.1 (on tilthex_arm2 in the report; any compiled model with
//! `skyarm experiment N --model NAME`), each run twice: with the redundancy objective under
//! test and without it, to show what it buys.
//!
//! I: the end-effector holds its position while turning 360 deg about its own y axis (2 s
//! hold, then a 10 s turn on the smooth profile of `trajectory.rs`; the run ends with the
//! turn). II: the end-effector translates 2 m along x_W at constant orientation (1 s hold,
//! 10 s translation) while a ball 0.5 m across lies in the platform's way
//! (`experiment2_course`): the platform's nominal path runs through it, and without H2 the
//! platform hits it. Neither trajectory depends on the arm's reach (the platform carries the
//! end-effector); the start is `setup::bent_arm` and the obstacle is placed on the model's
//! own nominal path.

use std::path::Path;

use serde::Serialize;
use skyarm_spec::reference::Reference;

use super::plot::{self, Panel, Pose2d, Series};
use super::record::{RunRecord, euler, write_csv};
use super::setup::{Plantable, RunOptions, model, run, start_state};
use crate::trajectory::Trajectory;
use crate::{Precision, Run, Scenario};
use skyarm_controller::{Obstacle, Settings};

/// The figures every experiment reports (`metrics.json`).
#[derive(Clone, Debug, Serialize)]
pub struct Metrics {
    pub max_position_error_m: f64,
    pub rms_position_error_m: f64,
    pub max_orientation_error_rad: f64,
    /// max of |roll|, |pitch|
    pub max_platform_tilt_rad: f64,
    pub max_platform_pitch_rad: f64,
    pub min_rotor_speed_rad_s: f64,
    pub max_rotor_speed_rad_s: f64,
    pub rotor_speed_bounds_rad_s: [f64; 2],
    pub rotor_clamps: usize,
    pub min_clearance_m: Option<f64>,
    pub uncertainty_k: f64,
    pub seed: u64,
    pub duration_s: f64,
    /// Why and when the run stopped early, if it did.
    pub stop: Option<String>,
    /// With the IMU suite and samples recorded: the navigation filter's errors.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub estimation: Option<EstimationErrors>,
}

/// The base's estimation errors over a run's recorded control steps, RMS and largest:
/// position (m, Euclidean), attitude (rad, the largest of roll, pitch and yaw), velocity
/// (m/s, Euclidean) and roll-pitch-yaw rates (rad/s, the largest).
#[derive(Clone, Debug, Serialize)]
pub struct EstimationErrors {
    pub position_rms_m: f64,
    pub position_max_m: f64,
    pub attitude_rms_rad: f64,
    pub attitude_max_rad: f64,
    pub velocity_rms_m_s: f64,
    pub velocity_max_m_s: f64,
    pub rate_rms_rad_s: f64,
    pub rate_max_rad_s: f64,
}

/// Per sample: (t, position, attitude, velocity, rate) errors of the estimate.
pub fn estimation_errors(run: &Run) -> Vec<(f64, [f64; 4])> {
    let angle = |x: f64| x - std::f64::consts::TAU * (x / std::f64::consts::TAU).round();
    run.samples
        .iter()
        .filter_map(|s| {
            let e = s.estimate.as_ref()?;
            let norm = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt();
            let largest = |a: &[f64], b: &[f64], wrap: bool| {
                a.iter().zip(b).map(|(x, y)| if wrap { angle(x - y).abs() } else { (x - y).abs() }).fold(0.0, f64::max)
            };
            let errors = [
                norm(&e.q[..3], &s.q[..3]),
                largest(&e.q[3..], &s.q[3..6], true),
                norm(&e.qd[..3], &e.true_qd[..3]),
                largest(&e.qd[3..], &e.true_qd[3..], false),
            ];
            Some((s.t, errors))
        })
        .collect()
}

impl EstimationErrors {
    fn of(run: &Run) -> Option<EstimationErrors> {
        let errors = estimation_errors(run);
        if errors.is_empty() {
            return None;
        }
        let rms = |k: usize| (errors.iter().map(|(_, e)| e[k] * e[k]).sum::<f64>() / errors.len() as f64).sqrt();
        let max = |k: usize| errors.iter().map(|(_, e)| e[k]).fold(0.0, f64::max);
        Some(EstimationErrors {
            position_rms_m: rms(0),
            position_max_m: max(0),
            attitude_rms_rad: rms(1),
            attitude_max_rad: max(1),
            velocity_rms_m_s: rms(2),
            velocity_max_m_s: max(2),
            rate_rms_rad_s: rms(3),
            rate_max_rad_s: max(3),
        })
    }
}

impl Metrics {
    pub fn of(run: &Run, scenario: &Scenario, plantable: &Plantable, with_obstacles: bool) -> Metrics {
        let s = &run.summary;
        Metrics {
            max_position_error_m: s.max_position_error,
            rms_position_error_m: s.rms_position_error,
            max_orientation_error_rad: s.max_orientation_error,
            max_platform_tilt_rad: s.max_tilt,
            max_platform_pitch_rad: s.max_pitch,
            min_rotor_speed_rad_s: s.min_rotor_speed,
            max_rotor_speed_rad_s: s.max_rotor_speed,
            rotor_speed_bounds_rad_s: [plantable.model.u_min.sqrt(), plantable.model.u_max.sqrt()],
            rotor_clamps: s.rotor_clamps,
            min_clearance_m: with_obstacles.then_some(s.min_clearance),
            uncertainty_k: scenario.error_scale(),
            seed: scenario.seed,
            duration_s: s.duration,
            stop: s.stop.as_ref().map(|(t, why)| format!("{} at t = {t:.3} s", why.label())),
            estimation: EstimationErrors::of(run),
        }
    }
}

/// One experiment's two runs and its metrics.
pub struct Outcome {
    pub name: &'static str,
    pub with: Metrics,
    pub without: Metrics,
    /// The objective switched off in the second run.
    pub objective: &'static str,
    /// The first run again with the control law in single precision on the f32 kernels (what
    /// a Cortex-M4F runs), where the experiment flies it.
    pub single_precision: Option<Metrics>,
    /// Experiment II's ball and how close the nominal path comes to its centre (m).
    pub obstacle: Option<(Obstacle, f64)>,
}

/// Removes 2 pi jumps so that a full turn plots as a ramp.
fn unwrap(values: &mut [f64]) {
    for i in 1..values.len() {
        let d = values[i] - values[i - 1];
        let k = (d / std::f64::consts::TAU).round();
        for v in values[i..].iter_mut() {
            *v -= k * std::f64::consts::TAU;
        }
    }
}

fn series(label: &str, run: &Run, f: impl Fn(&crate::Sample) -> f64) -> Series {
    Series { label: label.into(), points: run.samples.iter().map(|s| (s.t, f(s))).collect() }
}

/// The robot at `q` in the x-z plane of W.
fn pose_2d(reference: &mut Reference, q: &[f64], platform_radius: f64) -> Pose2d {
    let poses = reference.link_poses(q).to_vec();
    let base = poses[5];
    let x_axis = base.rot.column(0);
    let platform = [
        (base.pos.0[0] - platform_radius * x_axis.0[0], base.pos.0[2] - platform_radius * x_axis.0[2]),
        (base.pos.0[0] + platform_radius * x_axis.0[0], base.pos.0[2] + platform_radius * x_axis.0[2]),
    ];
    let model = reference.model().clone();
    let mount = base.compose(model.mount).pos;
    let mut arm = vec![(base.pos.0[0], base.pos.0[2]), (mount.0[0], mount.0[2])];
    arm.extend(poses[6..].iter().map(|p| (p.pos.0[0], p.pos.0[2])));
    let e = reference.end_effector(q).pos;
    arm.push((e.0[0], e.0[2]));
    Pose2d { platform, arm }
}

fn snapshots(p: &Plantable, run: &Run, count: usize) -> Vec<Pose2d> {
    let mut reference = Reference::new(&p.model);
    let radius = p.model.rotor_reach();
    let n = run.samples.len();
    (0..count)
        .filter_map(|i| run.samples.get(i * (n.saturating_sub(1)) / (count - 1).max(1)))
        .map(|s| pose_2d(&mut reference, &s.q, radius))
        .collect()
}

/// The six panels shared by Fig. 4 and Fig. 6 (the last one differs).
fn common_panels(run: &Run, first: Panel, last: Panel) -> Vec<Panel> {
    let deg = 180.0 / std::f64::consts::PI;
    vec![
        first,
        Panel {
            title: "(b) end-effector position error".into(),
            x_label: "t [s]".into(),
            y_label: "|e_p| [m]".into(),
            series: vec![series("|e_p|", run, |s| s.position_error)],
        },
        Panel {
            title: "(c) end-effector orientation error".into(),
            x_label: "t [s]".into(),
            y_label: "angle [deg]".into(),
            series: vec![series("|e_R|", run, |s| s.orientation_error * deg)],
        },
        Panel {
            title: "(d) platform orientation".into(),
            x_label: "t [s]".into(),
            y_label: "[deg]".into(),
            series: vec![
                series("roll", run, |s| s.q[3] * deg),
                series("pitch", run, |s| s.q[4] * deg),
                series("yaw", run, |s| s.q[5] * deg),
            ],
        },
        Panel {
            title: "(e) joint angles".into(),
            x_label: "t [s]".into(),
            y_label: "[rad]".into(),
            series: (6..run.samples.first().map_or(6, |s| s.q.len())).map(|k| series(&format!("q{}", k - 5), run, |s| s.q[k])).collect(),
        },
        last,
    ]
}

fn rotor_panel(run: &Run, title: &str) -> Panel {
    let nu = run.samples.first().map_or(0, |s| s.rotor_speeds.len());
    Panel {
        title: title.into(),
        x_label: "t [s]".into(),
        y_label: "[rad/s]".into(),
        series: (0..nu).map(|k| series(&format!("rotor {}", k + 1), run, |s| s.rotor_speeds[k])).collect(),
    }
}

fn options(scenario: &Scenario, level: bool, obstacles: Vec<Obstacle>, avoid: bool) -> RunOptions {
    RunOptions { level, obstacles, avoid, record_every: 5, stop_at_bounds: false, ..RunOptions::new(scenario.clone()) }
}

/// Experiment II's controller: the paper's inner loop (eq. 8, no disturbance observer of either kind) and a
/// light self-motion damping (`K_N = 8`). The defaults (observer, `K_N = 16`) are tuned for
/// robustness to model errors (experiment III) and make the null space too sluggish to dodge:
/// the damping resists the very self-motion H2 asks for.
fn dodging_controller(c: &mut Settings) {
    c.observer = None;
    c.momentum_observer = None;
    c.redundancy.null_damping = 8.0;
}

fn save(dir: &Path, name: &str, metrics: &impl Serialize) -> Result<(), String> {
    let text = serde_json::to_string_pretty(metrics).map_err(|e| e.to_string())?;
    std::fs::write(dir.join(name), text + "\n").map_err(|e| format!("{}: {e}", dir.join(name).display()))
}

#[derive(Serialize)]
struct Report<'a> {
    #[serde(flatten)]
    with: &'a Metrics,
    /// The same run with the objective under test switched off.
    without: &'a Metrics,
    objective: &'a str,
}

/// Experiment I's model, start and trajectory: a full turn of the end-effector in place.
pub fn experiment1_course(name: &str) -> Result<(Plantable, Vec<f64>, Trajectory), String> {
    let p = model(name)?;
    let q0 = start_state(&p.model, 1.5, &super::setup::bent_arm(&p.model));
    let (position, rotation) = p.end_effector(&q0);
    Ok((p, q0, Trajectory::TurnInPlace { position, rotation, angle: std::f64::consts::TAU, start: 2.0, duration: 10.0 }))
}

/// Experiment I's run options (with H1) for `scenario`.
pub fn experiment1_options(scenario: &Scenario) -> RunOptions {
    options(scenario, true, vec![], false)
}

/// Experiment I into `dir`.
pub fn experiment1(dir: &Path, scenario: &Scenario, name: &str) -> Result<Outcome, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let (p, q0, trajectory) = experiment1_course(name)?;
    let (_, rotation) = p.end_effector(&q0);
    let with = run(&p, &q0, trajectory.clone(), experiment1_options(scenario));
    let single = run(&p, &q0, trajectory.clone(), RunOptions { precision: Precision::F32, ..experiment1_options(scenario) });
    // Without H1 the platform may tip over: stop at the bounds so the figures stay meaningful.
    let without = run(&p, &q0, trajectory.clone(), RunOptions { stop_at_bounds: true, ..options(scenario, false, vec![], false) });
    let deg = 180.0 / std::f64::consts::PI;
    let mut desired: Vec<[f64; 3]> = with.samples.iter().map(|s| euler(&s.desired_rotation)).collect();
    for k in 0..3 {
        let mut col: Vec<f64> = desired.iter().map(|e| e[k]).collect();
        unwrap(&mut col);
        for (d, v) in desired.iter_mut().zip(col) {
            d[k] = v;
        }
    }
    let times: Vec<f64> = with.samples.iter().map(|s| s.t).collect();
    let first = Panel {
        title: "(a) desired end-effector orientation".into(),
        x_label: "t [s]".into(),
        y_label: "[deg]".into(),
        series: {
            let mut all: Vec<Series> = ["roll", "pitch", "yaw"]
                .iter()
                .enumerate()
                .map(|(k, l)| Series { label: (*l).into(), points: times.iter().zip(&desired).map(|(t, e)| (*t, e[k] * deg)).collect() })
                .collect();
            // The turn itself: the angle of R_d(0)^T R_d(t) about y_E, which the Euler angles hide.
            let r0 = with.samples.first().map_or(rotation, |s| s.desired_rotation);
            let mut turn: Vec<f64> = with
                .samples
                .iter()
                .map(|s| {
                    let m = |i: usize, j: usize| (0..3).map(|k| r0[k][i] * s.desired_rotation[k][j]).sum::<f64>();
                    m(0, 2).atan2(m(0, 0))
                })
                .collect();
            unwrap(&mut turn);
            all.push(Series { label: "turn about y_E".into(), points: times.iter().zip(&turn).map(|(t, a)| (*t, a * deg)).collect() });
            all
        },
    };
    let panels = common_panels(&with, first, rotor_panel(&with, "(f) rotor speeds"));
    plot::panels(&dir.join("fig4.png"), "Experiment I: full turn of the end-effector in place (with H1)", &panels, 2)?;
    let lapse = snapshots(&p, &with, 9);
    let ee: Vec<(f64, f64)> = with.samples.iter().map(|s| (s.desired[0], s.desired[2])).collect();
    plot::time_lapse(&dir.join("fig3.png"), "Experiment I: time lapse in the x-z plane (red: arm, black: platform)", &lapse, &[], &ee)?;
    let tilt = |run: &Run, label: &str| series(label, run, |s| s.q[3].abs().max(s.q[4].abs()) * deg);
    let compare = vec![Panel {
        title: "platform tilt max(|roll|, |pitch|)".into(),
        x_label: "t [s]".into(),
        y_label: "[deg]".into(),
        series: vec![tilt(&with, "with H1"), tilt(&without, "without H1")],
    }];
    plot::panels(&dir.join("tilt_with_and_without_h1.png"), "Experiment I: what H1 buys", &compare, 1)?;
    let mut outcome = finish(dir, &p, scenario, [&with, &without], ("I", "H1", "H1 (level platform)"), &[])?;
    let metrics = Metrics::of(&single, scenario, &p, false);
    save(dir, "metrics_f32.json", &metrics)?;
    outcome.single_precision = Some(metrics);
    Ok(outcome)
}

/// Radius of experiment II's ball, m, and how far inside it the platform's nominal path runs.
pub const OBSTACLE_RADIUS: f64 = 0.25;
const OBSTACLE_DEPTH: f64 = 0.01;

/// Experiment II's model, start, trajectory and obstacle: a 2 m translation along x_W at
/// constant orientation, and a ball 0.5 m across that lies in the platform's way. Its place
/// comes from the nominal flight without H2 (the ideal plant, no errors or noise): where the
/// base has covered 1.6 m, the ball's centre sits `OBSTACLE_RADIUS - 1 cm` above the base,
/// so the nominal path runs 1 cm inside the ball and the platform's virtual cylinder would
/// hit it by its half height plus 1 cm (6 cm on the Tilt-Hex) unless it dodges.
pub struct Course2 {
    pub plantable: Plantable,
    pub q0: Vec<f64>,
    pub trajectory: Trajectory,
    pub obstacle: Obstacle,
    /// How close the nominal path comes to the ball's centre, m ([`path_distance`]).
    pub nominal_distance: f64,
}

pub fn experiment2_course(name: &str, scenario: &Scenario) -> Result<Course2, String> {
    let p = model(name)?;
    let q0 = start_state(&p.model, 1.5, &super::setup::bent_arm(&p.model));
    let (position, rotation) = p.end_effector(&q0);
    let trajectory = Trajectory::Translate { position, rotation, offset: [2.0, 0.0, 0.0], start: 1.0, duration: 10.0 };
    let ideal = Scenario { controller: scenario.controller.clone(), ..Scenario::ideal() };
    let nominal = run(
        &p,
        &q0,
        trajectory.clone(),
        RunOptions { configure: Some(dodging_controller), record_every: 1, ..options(&ideal, true, vec![], false) },
    );
    let at = nominal
        .samples
        .iter()
        .find(|s| s.q[0] >= q0[0] + 1.6)
        .ok_or_else(|| format!("{name}: the nominal flight of experiment II never covers 1.6 m ({:?})", nominal.summary.stop))?;
    let obstacle = Obstacle { center: [at.q[0], at.q[1], at.q[2] + OBSTACLE_RADIUS - OBSTACLE_DEPTH], radius: OBSTACLE_RADIUS };
    let nominal_distance = path_distance(&nominal, &obstacle);
    Ok(Course2 { plantable: p, q0, trajectory, obstacle, nominal_distance })
}

/// How close the platform's path in `run` comes to the obstacle's centre, m (below the
/// radius: the path goes through the ball).
pub fn path_distance(run: &Run, obstacle: &Obstacle) -> f64 {
    run.samples.iter().map(|s| (0..3).map(|k| (s.q[k] - obstacle.center[k]).powi(2)).sum::<f64>().sqrt()).fold(f64::INFINITY, f64::min)
}

/// Experiment II into `dir`.
pub fn experiment2(dir: &Path, scenario: &Scenario, name: &str) -> Result<Outcome, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let Course2 { plantable: p, q0, trajectory, obstacle, nominal_distance } = experiment2_course(name, scenario)?;
    let with = run(
        &p,
        &q0,
        trajectory.clone(),
        RunOptions { configure: Some(dodging_controller), ..options(scenario, true, vec![obstacle], true) },
    );
    let without = run(
        &p,
        &q0,
        trajectory.clone(),
        RunOptions { configure: Some(dodging_controller), ..options(scenario, true, vec![obstacle], false) },
    );
    let first = Panel {
        title: "(a) desired end-effector position".into(),
        x_label: "t [s]".into(),
        y_label: "[m]".into(),
        series: ["x", "y", "z"].iter().enumerate().map(|(k, l)| series(l, &with, |s| s.desired[k])).collect(),
    };
    let paths = |run: &Run, who: &str| -> Vec<Series> {
        vec![
            Series {
                label: format!("end-effector ({who})"),
                points: run.samples.iter().map(|s| (s.end_effector[0], s.end_effector[2])).collect(),
            },
            Series { label: format!("platform ({who})"), points: run.samples.iter().map(|s| (s.q[0], s.q[2])).collect() },
        ]
    };
    let mut xz = paths(&with, "with H2");
    xz.extend(paths(&without, "without H2"));
    xz.push(Series {
        label: "obstacle".into(),
        points: (0..=24)
            .map(|k| {
                let a = k as f64 / 24.0 * std::f64::consts::TAU;
                (obstacle.center[0] + obstacle.radius * a.cos(), obstacle.center[2] + obstacle.radius * a.sin())
            })
            .collect(),
    });
    let last = Panel { title: "(f) x-z paths".into(), x_label: "x [m]".into(), y_label: "z [m]".into(), series: xz };
    let mut panels = common_panels(&with, first, last);
    panels[4] = rotor_panel(&with, "(e) rotor speeds");
    plot::panels(&dir.join("fig6.png"), "Experiment II: translation past an obstacle (with H2)", &panels, 2)?;
    let lapse = snapshots(&p, &with, 9);
    let ee: Vec<(f64, f64)> = with.samples.iter().map(|s| (s.desired[0], s.desired[2])).collect();
    plot::time_lapse(
        &dir.join("fig5.png"),
        "Experiment II: time lapse (grey: obstacle, blue: desired end-effector path)",
        &lapse,
        &[(obstacle.center[0], obstacle.center[2], obstacle.radius)],
        &ee,
    )?;
    // The part of the run where H2 acts: clearance below its activation distance.
    let active = p.controller(crate::Precision::F64).settings().redundancy.obstacles.map_or(f64::INFINITY, |h2| h2.activation_distance);
    let clearance = |run: &Run, label: &str| Series {
        label: label.into(),
        points: run.samples.iter().filter(|s| s.clearance < active).map(|s| (s.t, s.clearance)).collect(),
    };
    let compare = vec![Panel {
        title: format!("platform-obstacle clearance below d_0 = {active} m (< 0: contact)"),
        x_label: "t [s]".into(),
        y_label: "[m]".into(),
        series: vec![clearance(&with, "with H2"), clearance(&without, "without H2")],
    }];
    plot::panels(&dir.join("clearance_with_and_without_h2.png"), "Experiment II: what H2 buys", &compare, 1)?;
    let mut outcome = finish(dir, &p, scenario, [&with, &without], ("II", "H2", "H2 (obstacle avoidance)"), &[obstacle])?;
    save(
        dir,
        "obstacle.json",
        &serde_json::json!({"center": obstacle.center, "radius": obstacle.radius, "nominal_path_distance_m": nominal_distance}),
    )?;
    outcome.obstacle = Some((obstacle, nominal_distance));
    Ok(outcome)
}

/// Time series and `metrics.json` of an experiment's two runs (with and without the
/// objective named by `names = (experiment, objective, description)`), the first run's
/// `run.json` beside its time series.
fn finish(
    dir: &Path,
    p: &Plantable,
    scenario: &Scenario,
    [with, without]: [&Run; 2],
    names: (&'static str, &'static str, &str),
    obstacles: &[Obstacle],
) -> Result<Outcome, String> {
    let (name, objective, description) = names;
    let label = format!("experiment {name} (with {objective})");
    RunRecord::of(label, with, scenario, &p.model, obstacles).write_with(dir, with, p.model.nq())?;
    plot_estimation_errors(&dir.join("estimation_errors.png"), with, name)?;
    write_csv(&dir.join(format!("timeseries_without_{}.csv", objective.to_lowercase())), without, p.model.nq())?;
    let outcome = Outcome {
        name,
        with: Metrics::of(with, scenario, p, !obstacles.is_empty()),
        without: Metrics::of(without, scenario, p, !obstacles.is_empty()),
        objective,
        single_precision: None,
        obstacle: None,
    };
    save(dir, "metrics.json", &Report { with: &outcome.with, without: &outcome.without, objective: description })?;
    Ok(outcome)
}

/// The navigation filter's errors against time (nothing without the IMU suite).
fn plot_estimation_errors(path: &Path, run: &Run, name: &str) -> Result<(), String> {
    let errors = estimation_errors(run);
    if errors.is_empty() {
        return Ok(());
    }
    let panel = |k: usize, title: &str, unit: &str| Panel {
        title: title.into(),
        x_label: "t [s]".into(),
        y_label: unit.into(),
        series: vec![Series { label: title.into(), points: errors.iter().map(|(t, e)| (*t, 1e3 * e[k])).collect() }],
    };
    let panels = [
        panel(0, "base position error", "[mm]"),
        panel(1, "largest roll, pitch or yaw error", "[mrad]"),
        panel(2, "base velocity error", "[mm/s]"),
        panel(3, "largest roll, pitch or yaw rate error", "[mrad/s]"),
    ];
    plot::panels(path, &format!("Experiment {name}: the navigation filter's errors"), &panels, 2)
}

/// Experiments I and II on one scenario seed: the runs with the objective, and II without.
#[derive(Clone, Debug, Serialize)]
pub struct SeedOutcome {
    pub seed: u64,
    pub one: Metrics,
    pub two: Metrics,
    pub two_without: Metrics,
}

/// Experiments I and II (no figures) on each of `seeds`, in parallel.
pub fn across_seeds(seeds: &[u64], scenario: &Scenario, name: &str) -> Result<Vec<SeedOutcome>, String> {
    use rayon::prelude::*;
    seeds
        .par_iter()
        .map(|&seed| {
            let scenario = Scenario { seed, ..scenario.clone() };
            let (p, q0, trajectory) = experiment1_course(name)?;
            let one = run(&p, &q0, trajectory, RunOptions { record_every: 0, ..experiment1_options(&scenario) });
            let Course2 { plantable: p2, q0, trajectory, obstacle, .. } = experiment2_course(name, &scenario)?;
            let fly = |avoid: bool| {
                run(
                    &p2,
                    &q0,
                    trajectory.clone(),
                    RunOptions { configure: Some(dodging_controller), record_every: 0, ..options(&scenario, true, vec![obstacle], avoid) },
                )
            };
            let (two, two_without) = (fly(true), fly(false));
            Ok(SeedOutcome {
                seed,
                one: Metrics::of(&one, &scenario, &p, false),
                two: Metrics::of(&two, &scenario, &p2, true),
                two_without: Metrics::of(&two_without, &scenario, &p2, true),
            })
        })
        .collect()
}
