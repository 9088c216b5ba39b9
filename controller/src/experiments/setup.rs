//! Shared set-up: a compiled model with its nominal spec, the start state, and the run.

use skyarm_generated::ModelInfo;
use skyarm_spec::Model;

use crate::control::{Controller, Obstacle};
use crate::sim::{Bounds, Run, Scenario, Simulation};
use crate::trajectory::Trajectory;

/// A compiled model and its spec.
pub struct Plantable {
    pub info: &'static ModelInfo,
    pub model: Model,
}

/// The compiled model `name` and the spec it was built from.
pub fn model(name: &str) -> Result<Plantable, String> {
    let info = skyarm_generated::find(name).ok_or_else(|| {
        let known: Vec<&str> = skyarm_generated::MODELS.iter().map(|m| m.name).collect();
        format!("unknown model {name:?}: compiled models are {}", known.join(", "))
    })?;
    let model = skyarm_spec::load(info.spec_file).map_err(|e| e.to_string())?;
    if model.hash != info.spec_hash {
        return Err(format!("{}: the spec changed since it was compiled; rebuild", info.spec_file));
    }
    Ok(Plantable { info, model })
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
    pub configure: Option<fn(&mut Controller)>,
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
            plant: None,
        }
    }
}

/// Runs `trajectory` from `q0` on `plantable` with `options`.
pub fn run(plantable: &Plantable, q0: &[f64], trajectory: Trajectory, options: RunOptions) -> Run {
    let mut controller = Controller::new(plantable.info, &plantable.model);
    if let Some(configure) = options.configure {
        configure(&mut controller);
    }
    if !options.level {
        controller.redundancy.level = None;
    }
    let cylinder = controller.redundancy.obstacles.as_ref().map_or((0.0, 0.0), |h2| (h2.cylinder_radius, h2.cylinder_half_height));
    if options.avoid {
        if let Some(h2) = controller.redundancy.obstacles.as_mut() {
            h2.obstacles = options.obstacles.clone();
        }
    } else {
        controller.redundancy.obstacles = None;
    }
    let mut sim = Simulation {
        scenario: options.scenario,
        bounds: options.bounds,
        controller: &mut controller,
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
        let mut m = skyarm_spec::load(skyarm_generated::MODELS[0].spec_file).unwrap();
        m.joints[1].limits = Some([-0.1, 0.2]);
        let q = start_state(&m, 1.5, &[0.0, 0.3]);
        assert_eq!(q[7], 0.2 - 0.1 * 0.3, "clamped to the upper limit less a tenth of the range");
        assert_eq!(q[6], 0.0, "inside its limits: unchanged");
        assert_eq!(q[2], 1.5);
    }
}
