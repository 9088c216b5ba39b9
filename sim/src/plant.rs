//! The plant: the numeric reference of the (perturbed) spec with the rotors' first-order
//! lag, integrated by fixed-step RK4 on `[q, qd, w]` with the actuators' command held over a
//! step. `tau = [G_w(eta) w^2; tau_m]` (eq. 6, squared speeds per rotor plus any speed noise),
//! `qdd` by the reference's forward dynamics, `w_dot = (w_cmd - w) / T_k` per rotor.

use skyarm_spec::Model;
use skyarm_spec::reference::{Reference, allocation};

use crate::scenario::Stop;

/// The plant and its actuators.
#[derive(Clone)]
pub(crate) struct Plant {
    pub(crate) reference: Reference,
    pub(crate) model: Model,
    /// First-order rotor dynamics on, with these time constants (one per rotor).
    pub(crate) rotor_dynamics: bool,
    pub(crate) rotor_time_constants: Vec<f64>,
    /// Added to each rotor's speed where it makes thrust (noise on the speed reached).
    pub(crate) rotor_noise: Vec<f64>,
    /// The stand holding the base while it lets go (none in free flight).
    pub(crate) support: Option<crate::support::Support>,
    pub(crate) q: Vec<f64>,
    pub(crate) qd: Vec<f64>,
    pub(crate) rotor_speed: Vec<f64>,
    // RK4 scratch
    pub(crate) gw: Vec<f64>,
    pub(crate) tau: Vec<f64>,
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
pub(crate) struct Applied {
    pub(crate) at: f64,
    pub(crate) rotor_speed: Vec<f64>,
    pub(crate) joints: Vec<f64>,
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

    /// `qdd` at the present state under `command` (what an accelerometer feels).
    pub(crate) fn acceleration(&mut self, command: &Applied) -> Result<Vec<f64>, Stop> {
        let (q, qd, w) = (self.q.clone(), self.qd.clone(), self.rotor_speed.clone());
        let mut qdd = vec![0.0; q.len()];
        let mut wd = vec![0.0; w.len()];
        self.derivative(&q, &qd, &w, command, &mut qdd, &mut wd)?;
        Ok(qdd)
    }

    /// One RK4 step of `[q, qd, w]` with the command held.
    pub(crate) fn step(&mut self, dt: f64, command: &Applied) -> Result<(), Stop> {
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
