//! Recursive Newton-Euler inverse dynamics (Featherstone 2008, Table 5.1; `ID.m`):
//! `tau = M(q) qdd + c(q, qd) + g(q)`. Gravity enters as a fictitious upward acceleration
//! of the root, so `g(q) = RNEA(q, 0, 0)`, and `c(q, qd) = RNEA(q, qd, 0) - g(q)`, computed
//! as RNEA without gravity so that no cancellation against `g` spoils its relative accuracy.
//! Damping `d(qd)` is not part of it (docs/spec.md keeps it separate).

use super::Reference;
use super::chain::Link;
use super::dual::Real;
use super::spatial::{Force, Motion, Transform};
use crate::linalg::Vec3;

/// The two passes of RNEA over given parent-to-link transforms, on any scalar (`f64` for the
/// reference, dual numbers for its derivatives, `derivatives.rs`), into caller-owned buffers.
pub(super) struct Passes<'a, T> {
    pub xup: &'a [Transform<T>],
    pub velocity: &'a mut [Motion<T>],
    pub acceleration: &'a mut [Motion<T>],
    pub force: &'a mut [Force<T>],
}

impl<T: Real> Passes<'_, T> {
    /// `tau = RNEA(q, qd, qdd)` with gravity `gravity` (zero: the Coriolis forces alone).
    pub fn run(self, links: &[Link], gravity: Vec3<f64>, qd: &[T], qdd: &[T], tau: &mut [T]) {
        let a_root = Motion { angular: Vec3::zero(), linear: -Vec3::<T>::from_f64(gravity.0) };
        for (i, link) in links.iter().enumerate() {
            let s = link.subspace.lift::<T>();
            let vj = s.scale(qd[link.coordinate]);
            let (v_parent, a_parent) = if i == 0 { (Motion::zero(), a_root) } else { (self.velocity[i - 1], self.acceleration[i - 1]) };
            let x = &self.xup[i];
            let v = x.apply_motion(v_parent) + vj;
            let a = x.apply_motion(a_parent) + s.scale(qdd[link.coordinate]) + v.cross_motion(vj);
            self.velocity[i] = v;
            self.acceleration[i] = a;
            self.force[i] = link.inertia.apply(a) + v.cross_force(link.inertia.apply(v));
        }
        for (i, link) in links.iter().enumerate().rev() {
            tau[link.coordinate] = link.subspace.lift::<T>().dot(self.force[i]);
            if i > 0 {
                let to_parent = self.xup[i].transpose_apply_force(self.force[i]);
                self.force[i - 1] = self.force[i - 1] + to_parent;
            }
        }
    }
}

impl Reference {
    /// `tau = M qdd + c + g`, written into `tau` (length nq).
    pub fn inverse_dynamics_into(&mut self, tau: &mut [f64], q: &[f64], qd: &[f64], qdd: &[f64]) {
        self.newton_euler(tau, q, qd, qdd, true);
    }

    /// RNEA proper; without gravity when `with_gravity` is false.
    fn newton_euler(&mut self, tau: &mut [f64], q: &[f64], qd: &[f64], qdd: &[f64], with_gravity: bool) {
        self.update_transforms(q);
        let gravity = if with_gravity { self.chain.model.gravity } else { Vec3::zero() };
        let ws = &mut self.workspace;
        let passes = Passes { xup: &ws.xup, velocity: &mut ws.velocity, acceleration: &mut ws.acceleration, force: &mut ws.force };
        passes.run(&self.chain.links, gravity, qd, qdd, tau);
    }

    pub fn inverse_dynamics(&mut self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
        let mut tau = vec![0.0; self.nq()];
        self.inverse_dynamics_into(&mut tau, q, qd, qdd);
        tau
    }

    /// `g(q) = dV/dq = RNEA(q, 0, 0)`.
    pub fn gravity_into(&mut self, g: &mut [f64], q: &[f64]) {
        let zeros = std::mem::take(&mut self.workspace.zeros);
        self.inverse_dynamics_into(g, q, &zeros, &zeros);
        self.workspace.zeros = zeros;
    }

    /// `c(q, qd) + g(q) = RNEA(q, qd, 0)`: the bias force of forward dynamics.
    pub fn bias_into(&mut self, bias: &mut [f64], q: &[f64], qd: &[f64]) {
        let zeros = std::mem::take(&mut self.workspace.zeros);
        self.inverse_dynamics_into(bias, q, qd, &zeros);
        self.workspace.zeros = zeros;
    }

    /// `c(q, qd) = RNEA(q, qd, 0) - RNEA(q, 0, 0)`, i.e. RNEA with gravity off.
    pub fn coriolis_into(&mut self, c: &mut [f64], q: &[f64], qd: &[f64]) {
        let zeros = std::mem::take(&mut self.workspace.zeros);
        self.newton_euler(c, q, qd, &zeros, false);
        self.workspace.zeros = zeros;
    }

    pub fn gravity(&mut self, q: &[f64]) -> Vec<f64> {
        let mut g = vec![0.0; self.nq()];
        self.gravity_into(&mut g, q);
        g
    }

    pub fn coriolis(&mut self, q: &[f64], qd: &[f64]) -> Vec<f64> {
        let mut c = vec![0.0; self.nq()];
        self.coriolis_into(&mut c, q, qd);
        c
    }
}
