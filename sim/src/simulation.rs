//! The simulator of Sec. 4.1: the plant is the numeric reference built from a perturbed copy
//! of the spec (the controller keeps the nominal model), integrated by fixed-step RK4 with
//! every effect of the paper switchable and seeded: parameter errors, a communication delay,
//! quantised rotor-speed and joint-torque commands, actuation noise, sensor noise (motion
//! capture for the base, encoders for the joints, `sensors.rs`) and first-order rotor
//! dynamics, and the errors beyond Sec. 4.1 that `perturb.rs` draws.
//! A run that diverges or meets a fault stops cleanly and says what happened and when.
//! The plant is `plant.rs`; here are the loop, the actuators' path and the tally.

use std::collections::VecDeque;

use skyarm_spec::Model;
use skyarm_spec::reference::Reference;
use skyarm_spec::sample::Rng;

use skyarm_controller::ControlFault;

use crate::flight::{Command, Flight};
use crate::perturb::{Draw, perturb};
use crate::plant::{Applied, Plant};
use crate::scenario::{Bounds, Scenario, Stop};
use crate::sensors::{BaseMotion, FlightStack, ImuSuite, Reading, Sensors, frame_state, plant_state_at_rest, quantize};
use crate::trajectory::Trajectory;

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
    /// The law's rotor-speed commands (`sqrt(u)`, rad/s) and whether each input is at a
    /// bound (`skyarm_controller::desaturation::at_bound`): a replay colours those rotors.
    pub rotor_commands: Vec<f64>,
    pub rotor_clamped: Vec<bool>,
    pub clearance: f64,
    /// With the IMU suite: the base as the flight stack estimated it for this step's law.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub estimate: Option<BaseEstimate>,
}

/// The base's `(q, qd)` the law read (the navigation filter's) beside the true `qd` of the
/// base frame (the true `q` is the sample's).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BaseEstimate {
    pub q: [f64; 6],
    pub qd: [f64; 6],
    pub true_qd: [f64; 6],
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
    /// How close the plant's hover speeds come to a rotor bound, as a fraction of the speed
    /// range `[sqrt(u_min), sqrt(u_max)]` (0: at a bound; NaN where `G_w` loses rank): the
    /// room left to the controller for everything else.
    pub hover_margin: f64,
    /// With the IMU suite and samples recorded: every reading the flight stack took, the
    /// alignment's first, in order (a control step follows each `Encoders`), to replay it.
    pub readings: Vec<Reading>,
    /// Each rotor's time constant as the law had identified it at the end, s (`None` unless
    /// the identification is on).
    pub identified_time_constants: Option<Vec<f64>>,
}

/// Position and orientation error of the plant's real end-effector against `desired`.
fn true_errors(pose: &skyarm_spec::linalg::Pose<f64>, desired: &skyarm_controller::Desired) -> (f64, f64) {
    let dp: f64 = (0..3).map(|i| (desired.position[i] - pose.pos.0[i]).powi(2)).sum::<f64>().sqrt();
    let r = pose.rot.0;
    let trace: f64 = (0..3).map(|i| (0..3).map(|k| r[k][i] * desired.rotation[k][i]).sum::<f64>()).sum();
    (dp, ((trace - 1.0) / 2.0).clamp(-1.0, 1.0).acos())
}

impl Simulation<'_> {
    /// Runs from rest at `q0` to the end of the trajectory (or the first fault): every
    /// `sim_dt` the sensors record the plant; every control period they are read, the law
    /// steps and its command enters the actuators' delay line (`Actuators`), the true errors
    /// and bounds are tallied (`Tally`); then the plant integrates one step under the command
    /// that has arrived.
    pub fn run(&mut self, q0: &[f64]) -> Run {
        let (mut flow, draw, (hover_clamped, hover_margin)) = self.start(q0);
        let total_steps = (self.trajectory.duration() / flow.s.sim_dt).round() as usize;
        for step in 0..=total_steps {
            if flow.advance(self, step, step == total_steps).is_break() {
                break;
            }
        }
        let identified_time_constants = self.controller.identified_time_constants();
        let ClosedLoop { s, tally, samples, taken, .. } = flow;
        Run { summary: tally.finish(s.sim_dt), samples, draw, hover_clamped, hover_margin, readings: taken, identified_time_constants }
    }

    /// The loop at `t = 0`: the plant at rest at `q0` (and what it drew, and how many of its
    /// hover inputs are past the rotor bounds), its sensors aligned, nothing commanded yet.
    pub(crate) fn start(&mut self, q0: &[f64]) -> (ClosedLoop, Draw, (usize, f64)) {
        let s = self.scenario.clone();
        let root = Rng::new(s.seed);
        let (mut param_rng, sensor_rng, actuation_rng) = (root.fork(1), root.fork(2), root.fork(3));
        let (mut plant, draw) = self.plant(q0, &s, &mut param_rng);
        let com = draw.com_offset;
        let mut imu_suite = s.imu.as_ref().map(|config| {
            let mut suite = ImuSuite::new(&s, config, sensor_rng.fork(7), draw.joint_offsets.clone());
            let settings = ImuSuite::navigation_settings(&s, config);
            let single = self.controller.precision() == crate::flight::Precision::F32;
            let mut stack = FlightStack::new(settings, single, s.control_period, s.velocity_filter_cutoff);
            let aligned = suite.align(&frame_state(&plant.q, &plant.qd, com).0, com, &mut stack);
            (suite, stack, aligned)
        });
        let mut taken = Vec::new();
        if let Some((_, _, aligned)) = imu_suite.as_mut()
            && self.record_every > 0
        {
            taken = std::mem::take(aligned);
        }
        let imu_suite = imu_suite.map(|(suite, stack, _)| (suite, stack));
        let sensors = Sensors::new(sensor_rng, draw.joint_offsets.clone());
        let actuators = Actuators { rng: actuation_rng, queue: VecDeque::new(), applied: None };
        let hover = crate::hover::hover_inputs(&plant.model, &plant.q)
            .map_or((usize::MAX, f64::NAN), |(u, clamped)| (clamped, crate::hover::speed_margin(&plant.model, &u)));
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
        let flow = ClosedLoop {
            s,
            plant,
            com,
            sensors,
            imu_suite,
            readings: Vec::new(),
            taken,
            actuators,
            last_command: None,
            tally: Tally::new(),
            samples: Vec::new(),
            steps_per_control,
        };
        (flow, draw, hover)
    }

    /// The plant at rest at `q0`: the given one, or the controller's model perturbed by the
    /// scenario's errors (`perturb.rs`), with its rotors' lags.
    fn plant(&self, q0: &[f64], s: &Scenario, param_rng: &mut Rng) -> (Plant, Draw) {
        let nominal = self.model;
        let (nq, nu) = (nominal.nq(), nominal.nu());
        let (plant_model, draw) = if let Some(plant) = &self.plant {
            (plant.clone(), Draw::default())
        } else if s.parameter_errors {
            perturb(nominal, &s.errors, s.uncertainty_k, param_rng)
        } else {
            (nominal.clone(), Draw::default())
        };
        let lags = (0..nu).map(|k| s.rotor_time_constant * draw.rotor_lag_factors.get(k).copied().unwrap_or(1.0)).collect();
        let plant = Plant {
            reference: Reference::new(&plant_model),
            model: plant_model,
            rotor_dynamics: s.rotor_dynamics,
            rotor_time_constants: lags,
            rotor_noise: vec![0.0; nu],
            support: None,
            q: plant_state_at_rest(q0, draw.com_offset),
            qd: vec![0.0; nq],
            rotor_speed: vec![0.0; nu],
            gw: vec![0.0; 6 * nu],
            tau: vec![0.0; nq],
        };
        (plant, draw)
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
            rotor_commands: cmd.rotors.iter().map(|u| u.sqrt()).collect(),
            rotor_clamped: cmd
                .rotors
                .iter()
                .map(|&u| skyarm_controller::desaturation::at_bound(u, self.model.u_min, self.model.u_max))
                .collect(),
            clearance: cmd.clearance,
            estimate: None,
        }
    }
}

/// The command path from the law to the plant: quantisation and noise of Sec. 4.1, then the
/// communication delay (a queue of commands stamped with when they arrive).
#[derive(Clone)]
struct Actuators {
    rng: Rng,
    queue: VecDeque<Applied>,
    /// The command the plant runs on (the last to have arrived).
    applied: Option<Applied>,
}

impl Actuators {
    /// Calls `f` on every command on its way and the one applied.
    fn visit_states(&mut self, f: &mut dyn FnMut(&mut f64)) {
        for a in self.queue.iter_mut().chain(self.applied.as_mut()) {
            a.rotor_speed.iter_mut().chain(a.joints.iter_mut()).for_each(&mut *f);
        }
    }

    /// The law's `cmd` at `t` as the actuators will apply it `delay` later: rotor speeds
    /// `sqrt(u)` quantised and with noise on the command or on the speed reached, joint torques
    /// quantised and with noise. At the first step the rotors already spin at it (the run
    /// starts in hover).
    fn command(&mut self, s: &Scenario, cmd: &Command, t: f64, first: bool, plant: &mut Plant) {
        let speeds: Vec<f64> = cmd
            .rotors
            .iter()
            .map(|u| {
                let w = u.sqrt();
                let w = if s.quantization { quantize(w, s.rotor_speed_step) } else { w };
                if s.actuation_noise && !s.rotor_noise_on_reached_speed {
                    (w + s.rotor_speed_noise * self.rng.gaussian()).max(0.0)
                } else {
                    w
                }
            })
            .collect();
        if s.actuation_noise && s.rotor_noise_on_reached_speed {
            plant.rotor_noise.iter_mut().for_each(|n| *n = s.rotor_speed_noise * self.rng.gaussian());
        }
        let joints: Vec<f64> = cmd
            .joints
            .iter()
            .map(|&tq| {
                let tq = if s.quantization { quantize(tq, s.torque_step) } else { tq };
                if s.actuation_noise { tq + s.torque_noise * self.rng.gaussian() } else { tq }
            })
            .collect();
        if first {
            plant.rotor_speed.copy_from_slice(&speeds);
        }
        self.queue.push_back(Applied { at: t + s.delay, rotor_speed: speeds, joints });
    }

    /// The commands due by `t` arrive; before the first delayed one does, the actuators hold
    /// the first command.
    fn arrive(&mut self, t: f64, first: bool) {
        while self.queue.front().is_some_and(|c| c.at <= t + 1e-12) {
            self.applied = self.queue.pop_front();
        }
        if first && self.applied.is_none() {
            self.applied = self.queue.front().cloned();
        }
    }
}

/// What a run carries from one integration step to the next: the plant, the sensors and the
/// flight stack's sensing, the actuators' delay line, the tally and what is recorded.
#[derive(Clone)]
pub(crate) struct ClosedLoop {
    pub(crate) s: Scenario,
    pub(crate) plant: Plant,
    com: [f64; 3],
    sensors: Sensors,
    imu_suite: Option<(ImuSuite, FlightStack)>,
    readings: Vec<Reading>,
    taken: Vec<Reading>,
    actuators: Actuators,
    last_command: Option<Command>,
    tally: Tally,
    samples: Vec<Sample>,
    pub(crate) steps_per_control: usize,
}

impl ClosedLoop {
    /// Calls `f` on every number the loop carries from one control period to the next but
    /// the law's: the plant's `q`, `qd` and rotor speeds, the commands on their way, the
    /// sensors' memory (with the IMU suite, its frames and reports in flight and the flight
    /// stack's: the navigation filter's newest states, `ImuSuite::fix_reach` of them).
    pub(crate) fn visit_states(&mut self, f: &mut dyn FnMut(&mut f64)) {
        let p = &mut self.plant;
        p.q.iter_mut().chain(p.qd.iter_mut()).chain(p.rotor_speed.iter_mut()).for_each(&mut *f);
        self.actuators.visit_states(f);
        self.sensors.visit_states(f);
        if let Some((suite, stack)) = self.imu_suite.as_mut() {
            suite.visit_states(f);
            stack.visit_states(suite.fix_reach(), f);
        }
    }

    /// Why and when the run stopped, if it did.
    pub(crate) fn stop(&self) -> Option<String> {
        self.tally.summary.stop.as_ref().map(|(t, stop)| match stop {
            Stop::ControlFault(fault) => format!("{} at {t:.3} s ({fault})", stop.label()),
            _ => format!("{} at {t:.3} s", stop.label()),
        })
    }

    /// The base frame's offset from the plant's (its centre of mass), m in R.
    pub(crate) fn set_com(&mut self, com: [f64; 3]) {
        self.com = com;
    }

    /// Integration step `step` of `sim`'s run (`last`: the run's final instant, recorded but
    /// not integrated past): every `sim_dt` the sensors record the plant; every control
    /// period they are read, the law steps and its command enters the actuators' delay line,
    /// the true errors and bounds are tallied; then the plant integrates one step under the
    /// command that has arrived. `Break` when the run ends here.
    pub(crate) fn advance(&mut self, sim: &mut Simulation, step: usize, last: bool) -> std::ops::ControlFlow<()> {
        use std::ops::ControlFlow::{Break, Continue};
        let s = &self.s;
        let (plant, tally, actuators) = (&mut self.plant, &mut self.tally, &mut self.actuators);
        let com = self.com;
        let t = step as f64 * s.sim_dt;
        let (frame_q, frame_qd) = frame_state(&plant.q, &plant.qd, com);
        self.sensors.record(t, frame_q.clone(), frame_qd.clone(), s.motion_capture_latency);
        let dropout = s.sensor_dropouts.iter().any(|w| t >= w[0] && t <= w[1]);
        if let Some((suite, stack)) = self.imu_suite.as_mut() {
            // The accelerometer feels the command that drove the plant up to `t`.
            let qdd = match actuators.applied.clone() {
                Some(command) if step > 0 => match plant.acceleration(&command) {
                    Ok(qdd) => qdd,
                    Err(stop) => {
                        tally.summary.stop = Some((t, stop));
                        return Break(());
                    }
                },
                _ => vec![0.0; plant.q.len()],
            };
            let motion = BaseMotion::from_coordinates(&plant.q, &plant.qd, &qdd, com);
            suite.base_readings(step, t, &frame_q, &motion, &mut self.readings);
            // The rotors spin at the first command from the first step on (`Actuators::command`):
            // before it, there is nothing for the ESCs to report.
            if step > 0 && step.is_multiple_of(self.steps_per_control) {
                suite.rotor_readings(t, &plant.rotor_speed, &mut self.readings);
            }
            if step.is_multiple_of(self.steps_per_control) {
                self.readings.push(suite.encoders(&plant.q));
            }
            // A dropout silences every sensor.
            for reading in self.readings.drain(..) {
                if !dropout || matches!(reading, Reading::Encoders(_)) {
                    stack.read(&reading);
                    if sim.record_every > 0 {
                        self.taken.push(reading);
                    }
                }
            }
        }
        if step.is_multiple_of(self.steps_per_control) {
            if let Some((suite, stack)) = self.imu_suite.as_mut()
                && let Some((stamp, speeds)) = stack.rotor_speeds.take()
            {
                let age = (suite.stamp(t).saturating_sub(stamp) as f64 / (s.control_period * 1e6)).round() as usize;
                sim.controller.rotor_report(age, &speeds);
            }
            let (mut qm, mut qdm) = match self.imu_suite.as_mut() {
                Some((_, stack)) => stack.measure(),
                None => self.sensors.measure(t, s),
            };
            let six = |x: &[f64]| -> [f64; 6] { core::array::from_fn(|k| x[k]) };
            let mut estimated = self.imu_suite.as_ref().map(|_| BaseEstimate { q: six(&qm), qd: six(&qdm), true_qd: six(&frame_qd) });
            if dropout {
                qm.fill(f64::NAN);
                qdm.fill(f64::NAN);
            }
            let desired = sim.trajectory.at(t);
            if let Some(support) = &plant.support {
                sim.controller.set_landed(support.holds());
            }
            match sim.controller.step(&qm, &qdm, &desired) {
                Ok(cmd) => {
                    actuators.command(s, &cmd, t, step == 0, plant);
                    self.last_command = Some(cmd);
                }
                Err(ControlFault::NonFiniteMeasurement(..)) => tally.rejected(t),
                Err(fault) => {
                    tally.summary.stop = Some((t, Stop::ControlFault(fault.to_string())));
                    return Break(());
                }
            }
            // The true errors, from the plant's own kinematics (the controller only sees its
            // nominal model and noisy sensors), and the bounds.
            let pose = plant.reference.end_effector(&plant.q);
            if let Some(cmd) = self.last_command.as_mut() {
                (cmd.position_error, cmd.orientation_error) = true_errors(&pose, &desired);
                cmd.clearance = skyarm_controller::redundancy::clearance(&frame_q, sim.cylinder.0, sim.cylinder.1, &sim.obstacles);
            }
            if let Some(cmd) = &self.last_command {
                tally.control(t, cmd);
                if sim.record_every > 0 && tally.control_steps % sim.record_every == 1 % sim.record_every.max(1) {
                    let mut sample = sim.sample(t, plant, &frame_q, pose.pos.0, &desired, cmd);
                    sample.estimate = estimated.take();
                    self.samples.push(sample);
                }
                if let Some(stop) = sim.bound_violation(&tally.summary, plant, cmd) {
                    tally.summary.stop = Some((t, stop));
                    if sim.stop_at_bounds {
                        return Break(());
                    }
                }
            }
        }
        actuators.arrive(t, step == 0);
        tally.plant(plant, actuators, s.rotor_dynamics);
        if last {
            return Break(());
        }
        if let Some(support) = plant.support.as_mut() {
            support.at(t);
        }
        let Some(command) = actuators.applied.clone() else { return Continue(()) };
        if let Err(stop) = plant.step(s.sim_dt, &command) {
            tally.summary.stop = Some((t, stop));
            return Break(());
        }
        tally.summary.steps = step + 1;
        Continue(())
    }
}

/// What a run measures as it goes: the [`Summary`] and the sums behind its means.
#[derive(Clone)]
struct Tally {
    summary: Summary,
    saturated_since: Option<f64>,
    sum_sq: f64,
    control_steps: usize,
}

impl Tally {
    fn new() -> Tally {
        let summary = Summary {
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
        Tally { summary, saturated_since: None, sum_sq: 0.0, control_steps: 0 }
    }

    /// A control step that met a non-finite measurement and held the previous command.
    fn rejected(&mut self, t: f64) {
        self.summary.rejected_measurements += 1;
        self.summary.first_rejected_measurement.get_or_insert(t);
    }

    /// A control step's command with its true errors.
    fn control(&mut self, t: f64, cmd: &Command) {
        let summary = &mut self.summary;
        self.control_steps += 1;
        self.sum_sq += cmd.position_error * cmd.position_error;
        summary.max_position_error = summary.max_position_error.max(cmd.position_error);
        summary.max_orientation_error = summary.max_orientation_error.max(cmd.orientation_error);
        summary.rotor_clamps += cmd.clamped + cmd.lead_clamped;
        summary.min_clearance = summary.min_clearance.min(cmd.clearance);
        summary.damped_steps += usize::from(cmd.damping > 0.0);
        if cmd.clamped + cmd.lead_clamped > 0 {
            let since = *self.saturated_since.get_or_insert(t);
            summary.longest_saturation = summary.longest_saturation.max(t - since);
        } else {
            self.saturated_since = None;
        }
    }

    /// The plant's tilt and rotor speeds (reached, or commanded without rotor dynamics) at an
    /// integration step.
    fn plant(&mut self, plant: &Plant, actuators: &Actuators, rotor_dynamics: bool) {
        let summary = &mut self.summary;
        let tilt = plant.q[3].abs().max(plant.q[4].abs());
        summary.max_tilt = summary.max_tilt.max(tilt);
        summary.max_pitch = summary.max_pitch.max(plant.q[4].abs());
        let speeds = if rotor_dynamics {
            plant.rotor_speed.clone()
        } else {
            actuators.applied.as_ref().map(|a| a.rotor_speed.clone()).unwrap_or_default()
        };
        for w in speeds {
            summary.min_rotor_speed = summary.min_rotor_speed.min(w);
            summary.max_rotor_speed = summary.max_rotor_speed.max(w);
        }
    }

    fn finish(mut self, sim_dt: f64) -> Summary {
        self.summary.duration = self.summary.steps as f64 * sim_dt;
        self.summary.rms_position_error = if self.control_steps > 0 { (self.sum_sq / self.control_steps as f64).sqrt() } else { 0.0 };
        self.summary
    }
}
