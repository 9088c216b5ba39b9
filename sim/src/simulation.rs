//! The simulator of Sec. 4.1: the plant is the numeric reference built from a perturbed copy
//! of the spec (the controller keeps the nominal model), integrated by fixed-step RK4 with
//! every effect of the paper switchable and seeded: parameter errors, a communication delay,
//! quantised rotor-speed and joint-torque commands, actuation noise, sensor noise (motion
//! capture for the base, encoders for the joints, `sensors.rs`) and first-order rotor
//! dynamics, and the errors beyond Sec. 4.1 that `perturb.rs` draws.
//! A run that diverges or meets a fault stops cleanly and says what happened and when.

use std::collections::VecDeque;

use skyarm_spec::Model;
use skyarm_spec::reference::{Reference, allocation};
use skyarm_spec::sample::Rng;

use skyarm_controller::ControlFault;

use crate::flight::{Command, Flight};
use crate::perturb::{Draw, perturb};
use crate::scenario::{Bounds, Scenario};
use crate::sensors::{Sensors, frame_state, plant_state_at_rest, quantize};
use crate::trajectory::Trajectory;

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

/// One recorded instant.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Sample {
    pub t: f64,
    pub q: Vec<f64>,
    pub end_effector: [f64; 3],
    pub desired: [f64; 3],
    pub desired_rotation: [[f64; 3]; 3],
    pub position_error: f64,
    pub orientation_error: f64,
    pub rotor_speeds: Vec<f64>,
    pub clearance: f64,
}

/// What a run measured.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Summary {
    pub duration: f64,
    pub steps: usize,
    pub max_position_error: f64,
    pub rms_position_error: f64,
    pub max_orientation_error: f64,
    pub max_tilt: f64,
    pub max_pitch: f64,
    pub min_rotor_speed: f64,
    pub max_rotor_speed: f64,
    pub rotor_clamps: usize,
    pub longest_saturation: f64,
    pub min_clearance: f64,
    /// Control steps that met a non-finite measurement and held the previous command, and
    /// when the first was.
    pub rejected_measurements: usize,
    pub first_rejected_measurement: Option<f64>,
    /// Control steps where J was near singular and its inverse damped.
    pub damped_steps: usize,
    pub stop: Option<(f64, Stop)>,
}

/// The plant and its actuators.
struct Plant {
    reference: Reference,
    model: Model,
    /// First-order rotor dynamics on, with these time constants (one per rotor).
    rotor_dynamics: bool,
    rotor_time_constants: Vec<f64>,
    /// Added to each rotor's speed where it makes thrust (noise on the speed reached).
    rotor_noise: Vec<f64>,
    /// The stand holding the base while it lets go (none in free flight).
    support: Option<crate::support::Support>,
    q: Vec<f64>,
    qd: Vec<f64>,
    rotor_speed: Vec<f64>,
    // RK4 scratch
    gw: Vec<f64>,
    tau: Vec<f64>,
}

/// One plant integration step on its own, for benchmarks: the nominal model, first-order
/// rotors, every rotor at `speed`.
pub struct PlantStep {
    plant: Plant,
    command: Applied,
}

impl PlantStep {
    pub fn new(model: &Model, q0: &[f64], speed: f64) -> PlantStep {
        let (nq, nu) = (model.nq(), model.nu());
        let plant = Plant {
            reference: Reference::new(model),
            model: model.clone(),
            rotor_dynamics: true,
            rotor_time_constants: vec![0.025; nu],
            rotor_noise: vec![0.0; nu],
            support: None,
            q: q0.to_vec(),
            qd: vec![0.0; nq],
            rotor_speed: vec![speed; nu],
            gw: vec![0.0; 6 * nu],
            tau: vec![0.0; nq],
        };
        PlantStep { plant, command: Applied { at: 0.0, rotor_speed: vec![speed; nu], joints: vec![0.0; nq - 6] } }
    }

    /// One RK4 step of `dt`; `false` when the state stopped being finite.
    pub fn step(&mut self, dt: f64) -> bool {
        self.plant.step(dt, &self.command).is_ok()
    }

    pub fn q(&self) -> &[f64] {
        &self.plant.q
    }
}

/// Actuator command as it reaches the plant.
#[derive(Clone, Debug)]
struct Applied {
    at: f64,
    rotor_speed: Vec<f64>,
    joints: Vec<f64>,
}

impl Plant {
    fn derivative(
        &mut self,
        q: &[f64],
        qd: &[f64],
        w: &[f64],
        command: &Applied,
        out_qdd: &mut [f64],
        out_wd: &mut [f64],
    ) -> Result<(), Stop> {
        let nu = self.model.nu();
        allocation(&self.model, [q[3], q[4], q[5]], &mut self.gw);
        let rotor_dynamics = self.rotor_dynamics;
        let speeds = if rotor_dynamics { w } else { &command.rotor_speed };
        for r in 0..6 {
            self.tau[r] = (0..nu)
                .map(|k| {
                    let speed = (speeds[k] + self.rotor_noise[k]).max(0.0);
                    self.gw[r * nu + k] * speed * speed
                })
                .sum();
        }
        self.tau[6..].copy_from_slice(&command.joints);
        if let Some(support) = &self.support {
            support.add_wrench(q, qd, &mut self.tau[..6]);
        }
        // A stage of a step that has already blown up (an earlier stage's rates overflowed)
        // cannot be factored either: that is divergence, not a plant without inertia.
        self.reference.forward_dynamics_into(out_qdd, q, qd, &self.tau).map_err(|_| {
            if q.iter().chain(qd).any(|x| !x.is_finite()) { Stop::NonFiniteState } else { Stop::InertiaNotPositiveDefinite }
        })?;
        for k in 0..nu {
            out_wd[k] = if rotor_dynamics { (command.rotor_speed[k] - w[k]) / self.rotor_time_constants[k] } else { 0.0 };
        }
        Ok(())
    }

    /// One RK4 step of `[q, qd, w]` with the command held.
    fn step(&mut self, dt: f64, command: &Applied) -> Result<(), Stop> {
        let (n, nu) = (self.q.len(), self.model.nu());
        let x0: Vec<f64> = self.q.iter().chain(&self.qd).chain(&self.rotor_speed).copied().collect();
        let mut k = [vec![0.0; x0.len()], vec![0.0; x0.len()], vec![0.0; x0.len()], vec![0.0; x0.len()]];
        let mut x = x0.clone();
        for stage in 0..4 {
            if stage > 0 {
                let h = if stage == 3 { dt } else { 0.5 * dt };
                for i in 0..x.len() {
                    x[i] = x0[i] + h * k[stage - 1][i];
                }
            }
            let (q, rest) = x.split_at(n);
            let (qd, w) = rest.split_at(n);
            let (kq, krest) = k[stage].split_at_mut(n);
            kq.copy_from_slice(qd);
            let (kqd, kw) = krest.split_at_mut(n);
            self.derivative(q, qd, w, command, kqd, kw)?;
        }
        for i in 0..x0.len() {
            x[i] = x0[i] + dt / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
        }
        if x.iter().any(|v| !v.is_finite()) {
            return Err(Stop::NonFiniteState);
        }
        self.q.copy_from_slice(&x[..n]);
        self.qd.copy_from_slice(&x[n..2 * n]);
        self.rotor_speed.copy_from_slice(&x[2 * n..2 * n + nu]);
        Ok(())
    }
}

/// A closed-loop simulation: plant, controller, trajectory, effects.
pub struct Simulation<'a> {
    pub scenario: Scenario,
    pub bounds: Bounds,
    pub controller: &'a mut dyn Flight,
    /// The controller's (nominal) model.
    pub model: &'a Model,
    pub trajectory: Trajectory,
    /// Record a sample every this many control steps (0: none).
    pub record_every: usize,
    /// Stop at the bounds (Monte Carlo) or only record them (experiments).
    pub stop_at_bounds: bool,
    /// Obstacles in the world, whether or not the controller avoids them, and the platform's
    /// cylinder (radius, half height): the true clearance is measured on the plant.
    pub obstacles: Vec<skyarm_controller::Obstacle>,
    pub cylinder: (f64, f64),
    /// The plant, when not a perturbed copy of the controller's model.
    pub plant: Option<Model>,
}

/// A run: its summary, samples and the parameter factors of its plant.
pub struct Run {
    pub summary: Summary,
    pub samples: Vec<Sample>,
    pub draw: Draw,
    /// How many of the plant's hover inputs at the start state are past the rotor bounds
    /// (`hover.rs`; `usize::MAX` where its `G_w` loses rank): nonzero, no controller flies it.
    pub hover_clamped: usize,
}

/// Position and orientation error of the plant's real end-effector against `desired`.
fn true_errors(pose: &skyarm_spec::linalg::Pose<f64>, desired: &skyarm_controller::Desired) -> (f64, f64) {
    let dp: f64 = (0..3).map(|i| (desired.position[i] - pose.pos.0[i]).powi(2)).sum::<f64>().sqrt();
    let r = pose.rot.0;
    let trace: f64 = (0..3).map(|i| (0..3).map(|k| r[k][i] * desired.rotation[k][i]).sum::<f64>()).sum();
    (dp, ((trace - 1.0) / 2.0).clamp(-1.0, 1.0).acos())
}

impl Simulation<'_> {
    /// Runs from rest at `q0` to the end of the trajectory (or the first fault).
    pub fn run(&mut self, q0: &[f64]) -> Run {
        let s = self.scenario.clone();
        let nominal = self.model.clone();
        let (nq, nu) = (nominal.nq(), nominal.nu());
        let root = Rng::new(s.seed);
        let (mut param_rng, sensor_rng, mut actuation_rng) = (root.fork(1), root.fork(2), root.fork(3));
        let (plant_model, draw) = if let Some(plant) = &self.plant {
            (plant.clone(), Draw::default())
        } else if s.parameter_errors {
            perturb(&nominal, &s.errors, s.uncertainty_k, &mut param_rng)
        } else {
            (nominal.clone(), Draw::default())
        };
        let com = draw.com_offset;
        let lags = (0..nu).map(|k| s.rotor_time_constant * draw.rotor_lag_factors.get(k).copied().unwrap_or(1.0)).collect();
        let mut sensors = Sensors::new(sensor_rng, draw.joint_offsets.clone());
        let mut plant = Plant {
            reference: Reference::new(&plant_model),
            model: plant_model,
            rotor_dynamics: s.rotor_dynamics,
            rotor_time_constants: lags,
            rotor_noise: vec![0.0; nu],
            support: None,
            q: plant_state_at_rest(q0, com),
            qd: vec![0.0; nq],
            rotor_speed: vec![0.0; nu],
            gw: vec![0.0; 6 * nu],
            tau: vec![0.0; nq],
        };
        let hover_clamped = crate::hover::hover_inputs(&plant.model, &plant.q).map_or(usize::MAX, |(_, clamped)| clamped);
        if s.release > 0.0 {
            let mut reference = Reference::new(&plant.model);
            plant.support = Some(crate::support::Support::new(&mut reference, &plant.q, s.release));
        }
        if s.controller_knows_com {
            let mut settings = *self.controller.settings();
            settings.base_com = com;
            self.controller.set_settings(settings);
        }
        let steps_per_control = ((s.control_period / s.sim_dt).round() as usize).max(1);
        let total_steps = (self.trajectory.duration() / s.sim_dt).round() as usize;
        let mut queue: VecDeque<Applied> = VecDeque::new();
        let mut applied: Option<Applied> = None;
        let mut last_command: Option<Command> = None;
        let mut summary = Summary {
            duration: 0.0,
            steps: 0,
            max_position_error: 0.0,
            rms_position_error: 0.0,
            max_orientation_error: 0.0,
            max_tilt: 0.0,
            max_pitch: 0.0,
            min_rotor_speed: f64::INFINITY,
            max_rotor_speed: 0.0,
            rotor_clamps: 0,
            longest_saturation: 0.0,
            min_clearance: f64::INFINITY,
            rejected_measurements: 0,
            first_rejected_measurement: None,
            damped_steps: 0,
            stop: None,
        };
        let mut samples = Vec::new();
        let mut saturated_since: Option<f64> = None;
        let mut sum_sq = 0.0;
        let mut control_steps = 0usize;
        for step in 0..=total_steps {
            let t = step as f64 * s.sim_dt;
            let (frame_q, frame_qd) = frame_state(&plant.q, &plant.qd, com);
            sensors.record(t, frame_q.clone(), frame_qd, s.motion_capture_latency);
            if step % steps_per_control == 0 {
                let (mut qm, mut qdm) = sensors.measure(t, &s);
                if s.sensor_dropouts.iter().any(|w| t >= w[0] && t <= w[1]) {
                    qm.fill(f64::NAN);
                    qdm.fill(f64::NAN);
                }
                let desired = self.trajectory.at(t);
                match self.controller.step(&qm, &qdm, &desired) {
                    Ok(cmd) => {
                        let speeds: Vec<f64> = cmd
                            .rotors
                            .iter()
                            .map(|u| {
                                let w = u.sqrt();
                                let w = if s.quantization { quantize(w, s.rotor_speed_step) } else { w };
                                if s.actuation_noise && !s.rotor_noise_on_reached_speed {
                                    (w + s.rotor_speed_noise * actuation_rng.gaussian()).max(0.0)
                                } else {
                                    w
                                }
                            })
                            .collect();
                        if s.actuation_noise && s.rotor_noise_on_reached_speed {
                            plant.rotor_noise.iter_mut().for_each(|n| *n = s.rotor_speed_noise * actuation_rng.gaussian());
                        }
                        let joints: Vec<f64> = cmd
                            .joints
                            .iter()
                            .map(|&tq| {
                                let tq = if s.quantization { quantize(tq, s.torque_step) } else { tq };
                                if s.actuation_noise { tq + s.torque_noise * actuation_rng.gaussian() } else { tq }
                            })
                            .collect();
                        if step == 0 {
                            // The run starts in hover: the rotors already spin at the first command.
                            plant.rotor_speed.copy_from_slice(&speeds);
                        }
                        queue.push_back(Applied { at: t + s.delay, rotor_speed: speeds, joints });
                        last_command = Some(cmd);
                    }
                    Err(ControlFault::NonFiniteMeasurement(..)) => {
                        summary.rejected_measurements += 1;
                        summary.first_rejected_measurement.get_or_insert(t);
                    }
                    Err(fault) => {
                        summary.stop = Some((t, Stop::ControlFault(fault.to_string())));
                        break;
                    }
                }
                // The true errors, from the plant's own kinematics (the controller only sees its
                // nominal model and noisy sensors), and the bounds.
                let pose = plant.reference.end_effector(&plant.q);
                let truth = true_errors(&pose, &desired);
                let true_clearance = skyarm_controller::redundancy::clearance(&frame_q, self.cylinder.0, self.cylinder.1, &self.obstacles);
                if let Some(cmd) = last_command.as_mut() {
                    (cmd.position_error, cmd.orientation_error) = truth;
                    cmd.clearance = true_clearance;
                }
                if let Some(cmd) = &last_command {
                    control_steps += 1;
                    sum_sq += cmd.position_error * cmd.position_error;
                    summary.max_position_error = summary.max_position_error.max(cmd.position_error);
                    summary.max_orientation_error = summary.max_orientation_error.max(cmd.orientation_error);
                    summary.rotor_clamps += cmd.clamped + cmd.lead_clamped;
                    summary.min_clearance = summary.min_clearance.min(cmd.clearance);
                    summary.damped_steps += usize::from(cmd.damping > 0.0);
                    if cmd.clamped + cmd.lead_clamped > 0 {
                        let since = *saturated_since.get_or_insert(t);
                        summary.longest_saturation = summary.longest_saturation.max(t - since);
                    } else {
                        saturated_since = None;
                    }
                    if self.record_every > 0 && control_steps % self.record_every == 1 % self.record_every.max(1) {
                        samples.push(self.sample(t, &plant, &frame_q, pose.pos.0, &desired, cmd));
                    }
                    if let Some(stop) = self.bound_violation(&summary, &plant, cmd) {
                        summary.stop = Some((t, stop));
                        if self.stop_at_bounds {
                            break;
                        }
                    }
                }
            }
            while queue.front().is_some_and(|c| c.at <= t + 1e-12) {
                applied = queue.pop_front();
            }
            if step == 0 && applied.is_none() {
                // Before the first delayed command arrives, the actuators hold the first command.
                applied = queue.front().cloned();
            }
            let tilt = plant.q[3].abs().max(plant.q[4].abs());
            summary.max_tilt = summary.max_tilt.max(tilt);
            summary.max_pitch = summary.max_pitch.max(plant.q[4].abs());
            let speeds = if s.rotor_dynamics {
                plant.rotor_speed.clone()
            } else {
                applied.as_ref().map(|a| a.rotor_speed.clone()).unwrap_or_default()
            };
            for w in speeds {
                summary.min_rotor_speed = summary.min_rotor_speed.min(w);
                summary.max_rotor_speed = summary.max_rotor_speed.max(w);
            }
            if step == total_steps {
                break;
            }
            if let Some(support) = plant.support.as_mut() {
                support.at(t);
            }
            let Some(command) = applied.clone() else { continue };
            if let Err(stop) = plant.step(s.sim_dt, &command) {
                summary.stop = Some((t, stop));
                break;
            }
            summary.steps = step + 1;
        }
        summary.duration = summary.steps as f64 * s.sim_dt;
        summary.rms_position_error = if control_steps > 0 { (sum_sq / control_steps as f64).sqrt() } else { 0.0 };
        Run { summary, samples, draw, hover_clamped }
    }

    fn bound_violation(&self, summary: &Summary, plant: &Plant, cmd: &Command) -> Option<Stop> {
        if summary.stop.is_some() {
            return None;
        }
        if cmd.position_error > self.bounds.position_error {
            return Some(Stop::PositionErrorBound);
        }
        if plant.q[3].abs().max(plant.q[4].abs()) > self.bounds.tilt {
            return Some(Stop::TiltBound);
        }
        if summary.longest_saturation > self.bounds.saturation {
            return Some(Stop::SaturationBound);
        }
        None
    }

    fn sample(
        &self,
        t: f64,
        plant: &Plant,
        q: &[f64],
        end_effector: [f64; 3],
        desired: &skyarm_controller::Desired,
        cmd: &Command,
    ) -> Sample {
        Sample {
            t,
            q: q.to_vec(),
            end_effector,
            desired: desired.position,
            desired_rotation: desired.rotation,
            position_error: cmd.position_error,
            orientation_error: cmd.orientation_error,
            rotor_speeds: if self.scenario.rotor_dynamics {
                plant.rotor_speed.clone()
            } else {
                cmd.rotors.iter().map(|u| u.sqrt()).collect()
            },
            clearance: cmd.clearance,
        }
    }
}
