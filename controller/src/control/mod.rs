//! The end-effector controller of Sec. 3: exact feedback linearisation (inner loop, eq. 8),
//! task-space PD with the pseudo-inverse and null-space projection (outer loop, eq. 11-14),
//! and the redundancy objectives of Sec. 3.2. It runs on the generated kernels of the
//! nominal model.
//!
//! Frames: positions, velocities and `omega` are in W. The orientation error of eq. (14),
//! `e_R = 1/2 [R_e^T R_d - R_d^T R_e]_v`, is in the end-effector frame; it is rotated into W
//! (`R_e e_R`) before it enters eq. (13), where everything else is in W.

pub mod pinv;
pub mod redundancy;
pub mod rotor_lead;

use skyarm_generated::ModelInfo;
use skyarm_spec::Model;
use skyarm_spec::reference::bounded_inputs;

pub use pinv::Damping;
pub use redundancy::{JointLimits, LevelPlatform, Obstacle, ObstacleAvoidance, Redundancy};
pub use rotor_lead::RotorLead;

/// Gains of eq. (12)-(13): each pair defines `s^2 + K_1 s + K_2`, Hurwitz when positive.
/// The defaults are critically damped at 6 rad/s (position) and 9 rad/s (orientation): a
/// body whose true inertia is a fraction of the model's sees the loop gain grow by the
/// inverse of that fraction, and with the 4 ms delay and the 25 ms rotor lag these gains
/// leave room for it. Experiment III at k = 10 over five seeds: 1 of 500 unstable, against
/// 14 at 10 and 15 rad/s (both with the rotor lead), for 10 instead of ~7 mm of error in
/// experiment I (the paper's bound is 20 mm).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Gains {
    /// `K_P2`
    pub position: f64,
    /// `K_P1`
    pub velocity: f64,
    /// `K_omega2`
    pub orientation: f64,
    /// `K_omega1`
    pub angular_velocity: f64,
}

impl Default for Gains {
    fn default() -> Self {
        Gains { position: 36.0, velocity: 12.0, orientation: 81.0, angular_velocity: 18.0 }
    }
}

/// A desired end-effector state, everything in W.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Desired {
    pub position: [f64; 3],
    pub velocity: [f64; 3],
    pub acceleration: [f64; 3],
    pub rotation: [[f64; 3]; 3],
    pub angular_velocity: [f64; 3],
    pub angular_acceleration: [f64; 3],
}

impl Desired {
    /// Holding `position` and `rotation` at rest.
    pub fn at_rest(position: [f64; 3], rotation: [[f64; 3]; 3]) -> Desired {
        Desired {
            position,
            velocity: [0.0; 3],
            acceleration: [0.0; 3],
            rotation,
            angular_velocity: [0.0; 3],
            angular_acceleration: [0.0; 3],
        }
    }
}

/// What one control step produced.
#[derive(Clone, Debug, PartialEq)]
pub struct Command {
    /// Rotor inputs `u` (squared speeds), clamped to the spec's bounds, after the rotor lead.
    pub rotors: Vec<f64>,
    /// Joint torques (forces for prismatic joints).
    pub joints: Vec<f64>,
    /// How many rotor inputs the allocation had to clamp this step with the wrench left
    /// inexact (a saturated wrench; inputs moved to a bound through the null space of a
    /// redundant rotor set do not count, nor does the lead's clamping on a fast change).
    pub clamped: usize,
    pub position_error: f64,
    /// Angle of `R_e^T R_d`, rad.
    pub orientation_error: f64,
    /// Smallest singular value of J and the damping used for `J^+`.
    pub sigma_min: f64,
    pub damping: f64,
    pub clearance: f64,
    pub barrier_saturated: bool,
    /// `|cos theta|` is below [`Controller::singularity_warning`]: roll-pitch-yaw is near its
    /// singularity (`det T = cos theta`, eq. 16), where `M` and `G_w` lose rank.
    pub near_singularity: bool,
}

/// Why a step could not produce a command.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ControlFault {
    #[error("non-finite measurement: {0}[{1}]")]
    NonFiniteMeasurement(&'static str, usize),
    #[error("the task Jacobian could not be inverted (non-finite kernel output)")]
    Jacobian,
    #[error("the allocation matrix is singular at this attitude")]
    Allocation,
    #[error("pitch {pitch:.4} rad is at the roll-pitch-yaw singularity (cos theta = {cos:.1e}, eq. 16)")]
    EulerSingularity { pitch: f64, cos: f64 },
}

/// An extended-state observer per coordinate (Han 2009, "From PID to active disturbance
/// rejection control"): it estimates the generalized acceleration `w` that the model misses
/// (parameter errors, actuator lag, delay) from the measured velocities. The inner loop asks
/// the plant for `a = u_q - w_hat`, `M a + c + d + g`, and the plant does `a + w`; the
/// observer integrates that model, `v_hat' = a + w_hat + l1 (qd - v_hat)`,
/// `w_hat' = l2 (qd - v_hat)`, so `w_hat -> w` and the plant does `u_q`. With the observer
/// off the inner loop is exactly eq. (8). Not part of the paper: the PD of eq. (12)-(13) acts
/// on the end-effector only and the attitude is held in the null space alone, so a constant
/// moment the model misses (rotors misplaced, a centre of mass off) tilts the platform
/// until something cancels it.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Observer {
    /// Bandwidth `omega_o` (rad/s): `l1 = 2 omega_o`, `l2 = omega_o^2`.
    pub bandwidth: f64,
    /// Bound on each `|w_hat|` (rad/s^2 or m/s^2), so that a fault cannot wind it up.
    pub limit: f64,
}

impl Default for Observer {
    fn default() -> Self {
        Observer { bandwidth: 8.0, limit: 50.0 }
    }
}

/// The controller and its buffers (allocated once).
pub struct Controller {
    kernels: &'static ModelInfo,
    model: Model,
    pub gains: Gains,
    pub redundancy: Redundancy,
    pub damping: Damping,
    /// `None`: the inner loop is the paper's eq. (8) alone.
    pub observer: Option<Observer>,
    /// `None`: rotor speeds are commanded as allocated (the paper's controller ignores the
    /// rotors' lag).
    pub rotor_lead: Option<RotorLead>,
    /// Control period (s), for the observer's integration.
    pub period: f64,
    /// `|cos theta|` below which commands are flagged `near_singularity` (0.1: 84 deg).
    pub singularity_warning: f64,
    /// `|cos theta|` below which no command is computed (1e-3: 89.94 deg).
    pub singularity_limit: f64,
    quantities: Vec<f64>,
    gradient: Vec<f64>,
    velocity_estimate: Vec<f64>,
    disturbance: Vec<f64>,
    /// The acceleration the last step asked the plant for, `u_q - w_hat`.
    last_applied: Option<Vec<f64>>,
    rotor_lead_state: rotor_lead::RotorLeadState,
}

fn vee_of_skew_part(a: [[f64; 3]; 3]) -> [f64; 3] {
    [0.5 * (a[2][1] - a[1][2]), 0.5 * (a[0][2] - a[2][0]), 0.5 * (a[1][0] - a[0][1])]
}

fn mat_tr_mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut out = [[0.0; 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = (0..3).map(|k| a[k][i] * b[k][j]).sum();
        }
    }
    out
}

impl Controller {
    /// A controller for `model` using its compiled kernels `kernels`.
    pub fn new(kernels: &'static ModelInfo, model: &Model) -> Controller {
        Controller {
            kernels,
            model: model.clone(),
            gains: Gains::default(),
            redundancy: Redundancy::for_model(model),
            damping: Damping::default(),
            observer: Some(Observer::default()),
            rotor_lead: Some(RotorLead::default()),
            period: 0.002,
            singularity_warning: 0.1,
            singularity_limit: 1e-3,
            quantities: vec![0.0; kernels.layout().len()],
            gradient: vec![0.0; kernels.nq],
            velocity_estimate: vec![0.0; kernels.nq],
            disturbance: vec![0.0; kernels.nq],
            last_applied: None,
            rotor_lead_state: rotor_lead::RotorLeadState::default(),
        }
    }

    /// The observer's current estimate of the unmodelled generalized acceleration.
    pub fn disturbance(&self) -> &[f64] {
        &self.disturbance
    }

    /// Advances the observer by one period with the measured velocities.
    fn observe(&mut self, qd: &[f64]) {
        let Some(obs) = self.observer else { return };
        let Some(applied) = &self.last_applied else {
            self.velocity_estimate.copy_from_slice(qd);
            return;
        };
        let (l1, l2, h) = (2.0 * obs.bandwidth, obs.bandwidth * obs.bandwidth, self.period);
        for k in 0..qd.len() {
            let e = qd[k] - self.velocity_estimate[k];
            self.velocity_estimate[k] += h * (applied[k] + self.disturbance[k] + l1 * e);
            self.disturbance[k] = (self.disturbance[k] + h * l2 * e).clamp(-obs.limit, obs.limit);
        }
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The end-effector pose at `q` from the kernels (for initialising trajectories).
    pub fn end_effector(&mut self, q: &[f64]) -> ([f64; 3], [[f64; 3]; 3]) {
        let zeros = vec![0.0; q.len()];
        let layout = self.kernels.layout();
        let _ = (self.kernels.f64.evaluate)(q, &zeros, &mut self.quantities);
        let p = &self.quantities[layout.position()];
        let r = &self.quantities[layout.rotation()];
        ([p[0], p[1], p[2]], [[r[0], r[1], r[2]], [r[3], r[4], r[5]], [r[6], r[7], r[8]]])
    }

    /// One control step at the measured state `(q, qd)`.
    pub fn step(&mut self, q: &[f64], qd: &[f64], desired: &Desired) -> Result<Command, ControlFault> {
        let (nq, nu) = (self.kernels.nq, self.kernels.nu);
        for (name, v) in [("q", q), ("qd", qd)] {
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                return Err(ControlFault::NonFiniteMeasurement(name, k));
            }
        }
        let cos_pitch = q[4].cos().abs();
        if cos_pitch < self.singularity_limit {
            return Err(ControlFault::EulerSingularity { pitch: q[4], cos: cos_pitch });
        }
        self.observe(qd);
        let layout = self.kernels.layout();
        (self.kernels.f64.evaluate)(q, qd, &mut self.quantities).map_err(|_| ControlFault::Jacobian)?;
        let all = &self.quantities;
        let (m, c, g) = (&all[layout.mass_matrix()], &all[layout.coriolis()], &all[layout.gravity()]);
        let (jac, jac_dot, gw) = (&all[layout.jacobian()], &all[layout.jacobian_dot()], &all[layout.allocation()]);
        let pe = &all[layout.position()];
        let re = &all[layout.rotation()];
        let re = [[re[0], re[1], re[2]], [re[3], re[4], re[5]], [re[6], re[7], re[8]]];
        let row_dot = |mat: &[f64], r: usize, x: &[f64]| -> f64 { (0..nq).map(|k| mat[r * nq + k] * x[k]).sum() };
        let ve: Vec<f64> = (0..6).map(|r| row_dot(jac, r, qd)).collect();

        // Eq. (12)-(14): task-space accelerations.
        let gains = self.gains;
        let mut task = [0.0; 6];
        let mut position_error = 0.0;
        for i in 0..3 {
            let e = desired.position[i] - pe[i];
            position_error += e * e;
            task[i] = desired.acceleration[i] + gains.velocity * (desired.velocity[i] - ve[i]) + gains.position * e;
        }
        let e_rotation = vee_of_skew_part(mat_tr_mul(&re, &desired.rotation));
        let e_world: Vec<f64> = (0..3).map(|i| (0..3).map(|k| re[i][k] * e_rotation[k]).sum()).collect();
        for i in 0..3 {
            task[3 + i] = desired.angular_acceleration[i]
                + gains.angular_velocity * (desired.angular_velocity[i] - ve[3 + i])
                + gains.orientation * e_world[i];
        }
        let relative = mat_tr_mul(&re, &desired.rotation);
        let trace = relative[0][0] + relative[1][1] + relative[2][2];
        let orientation_error = ((trace - 1.0) / 2.0).clamp(-1.0, 1.0).acos();

        // Eq. (11): u_q = J^+ (u_e - Jdot qd) + (I - J^+ J) z.
        let residual: Vec<f64> = (0..6).map(|r| task[r] - row_dot(jac_dot, r, qd)).collect();
        let pinv = pinv::damped_pseudo_inverse(jac, 6, nq, self.damping).ok_or(ControlFault::Jacobian)?;
        let objectives = self.redundancy.gradient(&self.model, q, &mut self.gradient);
        let z: Vec<f64> = (0..nq).map(|k| -self.gradient[k] - self.redundancy.null_damping * qd[k]).collect();
        let jz: Vec<f64> = (0..6).map(|r| row_dot(jac, r, &z)).collect();
        let uq: Vec<f64> = (0..nq).map(|k| (0..6).map(|r| pinv.inverse[k * 6 + r] * (residual[r] - jz[r])).sum::<f64>() + z[k]).collect();

        // Eq. (8): [u; tau_arm] = K^-1 (M u_q + c + d + g), K = blockdiag(G_w, I).
        let damping = self.model.damping();
        let compensated: Vec<f64> = (0..nq).map(|k| uq[k] - if self.observer.is_some() { self.disturbance[k] } else { 0.0 }).collect();
        let tau: Vec<f64> = (0..nq).map(|i| row_dot(m, i, &compensated) + c[i] + damping[i] * qd[i] + g[i]).collect();
        // Minimum-norm allocation (the inverse when nu = 6) within the rotor bounds: with more
        // than six rotors, inputs that leave their bounds are fixed there and the rest
        // redistributed over the allocation's null space.
        let (u_min, u_max) = (self.model.u_min, self.model.u_max);
        let (rotors, clamped) = bounded_inputs(gw, nu, &tau[..6], u_min, u_max).map_err(|_| ControlFault::Allocation)?;
        let rotors = match &self.rotor_lead {
            Some(lead) => {
                let speeds: Vec<f64> = rotors.iter().map(|u| u.sqrt()).collect();
                let (low, high) = (u_min.sqrt(), u_max.sqrt());
                self.rotor_lead_state.filter(lead, self.period, &speeds, low, high).iter().map(|w| w * w).collect()
            }
            None => rotors,
        };
        self.last_applied = Some(compensated);
        Ok(Command {
            rotors,
            joints: tau[6..].to_vec(),
            clamped,
            position_error: position_error.sqrt(),
            orientation_error,
            sigma_min: pinv.sigma_min,
            damping: pinv.lambda,
            clearance: objectives.clearance,
            barrier_saturated: objectives.barrier_saturated,
            near_singularity: cos_pitch < self.singularity_warning,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plant that does the asked acceleration plus a constant `w`: the estimate must reach
    /// `w` itself (an observer fed `u_q` instead of what was asked settles at `w / 2`). The
    /// error decays as `exp(-omega_o t)`: after 5 s at 8 rad/s it is ~e^-40 of `w`, so the
    /// bound is round-off of the 2,500 steps.
    #[test]
    fn observer_estimates_the_whole_disturbance() {
        let info = &skyarm_generated::MODELS[0];
        let model = skyarm_spec::load(info.spec_file).unwrap();
        let mut c = Controller::new(info, &model);
        let nq = info.nq;
        let applied: Vec<f64> = (0..nq).map(|k| 0.3 * k as f64 - 1.0).collect();
        let w: Vec<f64> = (0..nq).map(|k| 2.0 - 0.45 * k as f64).collect();
        let mut qd = vec![0.1; nq];
        c.observe(&qd);
        c.last_applied = Some(applied.clone());
        for _ in 0..2500 {
            for k in 0..nq {
                qd[k] += c.period * (applied[k] + w[k]);
            }
            c.observe(&qd);
        }
        for (k, (estimate, truth)) in c.disturbance().iter().zip(&w).enumerate() {
            assert!((estimate - truth).abs() < 1e-9, "coordinate {k}: {estimate} vs {truth}");
        }
    }
}
