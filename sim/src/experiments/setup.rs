//! Shared set-up: a compiled model with its nominal spec, the start state, and the run.

use skyarm_model::registry::ModelInfo;
use skyarm_spec::Model;

use skyarm_controller::rotor_identification::RotorIdentification;
use skyarm_controller::{ComEstimation, Desaturation, Estimator, LevelPlatform, MomentumObserver, Obstacle, Obstacles, Settings};

use crate::flight::{Flight, Precision};
use crate::registry::CompiledModel;
use crate::trajectory::Trajectory;
use crate::{Bounds, Run, Scenario, Simulation};

/// A compiled model (its registry entry) and its spec.
pub struct Plantable {
    pub compiled: &'static dyn CompiledModel,
    pub model: Model,
}

/// The compiled model `name` and the spec it was built from (compiled in).
pub fn model(name: &str) -> Result<Plantable, String> {
    let compiled = crate::registry::find(name)?;
    Ok(Plantable { compiled, model: crate::compiled_model(compiled.info()) })
}

impl Plantable {
    pub fn info(&self) -> &'static ModelInfo {
        self.compiled.info()
    }

    /// The model's controller with its default settings.
    pub fn controller(&self, precision: Precision) -> Box<dyn Flight> {
        self.compiled.controller(precision)
    }

    /// The end-effector pose at `q` from the compiled kernels.
    pub fn end_effector(&self, q: &[f64]) -> ([f64; 3], [[f64; 3]; 3]) {
        self.controller(Precision::F64).end_effector(q)
    }
}

/// The start state: hovering level at `height` with the arm at `joints` (zeros when short),
/// each joint kept inside the inner 80 % of its limits: a start past a limit puts H3's
/// barrier at its saturated push, which no plant follows.
pub fn start_state(model: &Model, height: f64, joints: &[f64]) -> Vec<f64> {
    let mut q = vec![0.0; model.nq()];
    q[2] = height;
    for (i, joint) in model.joints.iter().enumerate() {
        let x = joints.get(i).copied().unwrap_or(0.0);
        q[6 + i] = match joint.limits {
            Some([lower, upper]) => {
                let margin = 0.1 * (upper - lower);
                x.clamp(lower + margin, upper - margin)
            }
            None => x,
        };
    }
    q
}

/// The arm posture experiments and studies start from: the second joint bent by 0.3 (rad or
/// m), the others at zero; [`start_state`] keeps it inside each joint's limits.
pub fn bent_arm(model: &Model) -> Vec<f64> {
    (0..model.joints.len()).map(|i| if i == 1 { 0.3 } else { 0.0 }).collect()
}

/// Options of one closed-loop run.
pub struct RunOptions {
    pub scenario: Scenario,
    pub bounds: Bounds,
    /// H1 on.
    pub level: bool,
    /// Obstacles in the world.
    pub obstacles: Vec<Obstacle>,
    /// H2 on.
    pub avoid: bool,
    pub record_every: usize,
    pub stop_at_bounds: bool,
    /// Experiment-specific controller settings, applied after the defaults.
    pub configure: Option<fn(&mut Settings)>,
    /// The precision the control law runs in.
    pub precision: Precision,
    /// The plant to fly instead of a perturbed copy of the controller's model (the
    /// scenario's parameter errors then do not apply).
    pub plant: Option<Model>,
}

impl RunOptions {
    /// An unattended run: the default bounds, stopping at them, H1 on, no obstacles, nothing
    /// recorded, the default controller.
    pub fn new(scenario: Scenario) -> RunOptions {
        RunOptions {
            scenario,
            bounds: Bounds::default(),
            level: true,
            obstacles: vec![],
            avoid: false,
            record_every: 0,
            stop_at_bounds: true,
            configure: None,
            precision: Precision::F64,
            plant: None,
        }
    }
}

/// Runs `trajectory` from `q0` on `plantable` with `options`.
pub fn run(plantable: &Plantable, q0: &[f64], trajectory: Trajectory, options: RunOptions) -> Run {
    let (mut controller, cylinder) = configured(plantable, &options);
    fly(plantable, q0, trajectory, options, controller.as_mut(), cylinder)
}

/// The controller `options` ask for, and the platform's virtual cylinder (radius, half
/// height) by which the true clearance is measured.
pub fn configured(plantable: &Plantable, options: &RunOptions) -> (Box<dyn Flight>, (f64, f64)) {
    let mut controller = plantable.controller(options.precision);
    let mut settings = *controller.settings();
    settings.period = options.scenario.control_period;
    if let Some(configure) = options.configure {
        configure(&mut settings);
    }
    // A flight stack knows its sensors: without a velocity sensor (velocities differentiated
    // from the positions) it estimates them, told the motion capture's latency. With the IMU
    // suite the navigation filter has taken the latency out of the base, and the estimator
    // runs on its positions and the encoders' (on tuning seeds 1 and 2 at k = 1 it loses 11
    // of 200 trials, against 20 with the filter's velocities and the velocity observer:
    // docs/simulation.md, "The IMU suite").
    if options.scenario.velocity_filter_cutoff > 0.0 && settings.estimator.is_none() {
        settings.estimator = Some(match &options.scenario.imu {
            None => Estimator { base_latency: options.scenario.motion_capture_latency, ..Estimator::default() },
            Some(imu) => {
                // The filter's positions are smooth at the IMU's rate: the estimator can follow
                // at 70 rad/s (base and joints alike: unequal bandwidths lose every trial), the
                // disturbance is taken out by the momentum observer at 20 rad/s, and the rotor
                // lead leaves 3 ms of lag instead of 8. On tuning seed 1 at k = 1, 2 and 3 this
                // (at 50 and 80 rad/s then) lost 0, 2 and 23 of 100 trials against 5, 49 and
                // more with the estimator at 25 rad/s alone. With the bound and the
                // desaturation, on tuning seeds 1 and 2 at k = 5 (300 trials each): the observer
                // at 10, 20, 30, 50 and 80 rad/s loses 38, 33, 35, 37 and 44 of 600 with the
                // estimator at 50; the estimator at 35, 50, 70 and 80 rad/s 69, 33, 15 and 17
                // with the observer at 20; the observer at 10 and 40 with the estimator at 70
                // 20 and 19; none at k = 1, 2, 3 (docs/simulation.md, "What limits experiment
                // III"). A faster residual feeds back more of a plant lighter or heavier than
                // the model (the acceleration loop's gain `alpha - 1`).
                settings.momentum_observer = Some(MomentumObserver { bandwidth: 20.0, ..MomentumObserver::default() });
                // A wrench the rotors cannot give keeps the thrust and the attitude and gives
                // up lateral force, and H1 holds the attitude's self-motion critically damped
                // by the estimator's K_N (past the tilt envelope, `skyarm check`, the platform
                // cannot hover): on tuning seed 1 at k = 3 and 5 this loses 3 and 38 of 100
                // trials against 23 and 78 (docs/simulation.md, "What limits experiment III").
                settings.desaturation = Some(Desaturation::default());
                // The base's centre of mass estimated in flight from the momentum residual's
                // moment: the offset's moment the observer takes out anyway, but its inertia
                // and translation-rotation coupling (2.1 and 0.47 times the model's at k = 5)
                // only a model with the offset has. On tuning seeds 1 and 2 at k = 3 and 5
                // this loses 3 and 25, 3 and 23 of 100 against 6 and 42, 3 and 30
                // (time constants 0.1 / 0.2 / 0.5 / 2 s on seed 1: 13 and 53, 7 and 38,
                // 5 and 26, 2 and 31; docs/simulation.md, "What limits experiment III").
                settings.com_estimation = Some(ComEstimation::default());
                let estimator = Estimator { base_latency: 0.0, base_bandwidth: 70.0, joint_bandwidth: 70.0, ..Estimator::default() };
                if let Some(h1) = settings.redundancy.level.as_mut() {
                    *h1 = LevelPlatform::critically_damped(estimator.null_damping, h1.max_tilt);
                }
                if let Some(lead) = settings.rotor_lead.as_mut() {
                    lead.target = 0.003;
                }
                // With the ESCs' reports, each rotor's lag is identified in flight and the lead's
                // zero put at it, told the link's delay (docs/simulation.md, "What limits
                // experiment III").
                if imu.rotor_telemetry.is_some() {
                    settings.rotor_identification =
                        Some(RotorIdentification { delay: options.scenario.delay, ..RotorIdentification::default() });
                }
                estimator
            }
        });
    }
    // The scenario's own settings last: what a user wrote wins over an experiment's choice.
    options.scenario.controller.apply(&mut settings, plantable.model.rotor_reach());
    let redundancy = &mut settings.redundancy;
    if !options.level {
        redundancy.level = None;
    }
    let cylinder = redundancy.obstacles.as_ref().map_or((0.0, 0.0), |h2| (h2.cylinder_radius, h2.cylinder_half_height));
    if options.avoid {
        if let Some(h2) = redundancy.obstacles.as_mut() {
            // More obstacles than the controller holds: it avoids the first ones (the world
            // still has them all, and the clearance is measured against all).
            let n = options.obstacles.len().min(skyarm_controller::redundancy::MAX_OBSTACLES);
            h2.obstacles = Obstacles::from_slice(&options.obstacles[..n]).unwrap_or_default();
        }
    } else {
        redundancy.obstacles = None;
    }
    controller.set_settings(settings);
    (controller, cylinder)
}

/// Flies `controller` (from [`configured`], or a wrapper of it) as [`run`] does.
pub fn fly(
    plantable: &Plantable,
    q0: &[f64],
    trajectory: Trajectory,
    options: RunOptions,
    controller: &mut dyn Flight,
    cylinder: (f64, f64),
) -> Run {
    let mut sim = Simulation {
        scenario: options.scenario,
        bounds: options.bounds,
        controller,
        model: &plantable.model,
        trajectory,
        record_every: options.record_every,
        stop_at_bounds: options.stop_at_bounds,
        obstacles: options.obstacles,
        cylinder,
        plant: options.plant,
    };
    sim.run(q0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_start_stays_inside_the_joint_limits() {
        let mut m = crate::compiled_model(&skyarm_generated::MODELS[0]);
        m.joints[1].limits = Some([-0.1, 0.2]);
        let q = start_state(&m, 1.5, &[0.0, 0.3]);
        assert_eq!(q[7], 0.2 - 0.1 * 0.3, "clamped to the upper limit less a tenth of the range");
        assert_eq!(q[6], 0.0, "inside its limits: unchanged");
        assert_eq!(q[2], 1.5);
    }
}
