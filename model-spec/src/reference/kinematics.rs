//! Forward kinematics, the geometric Jacobian (paper eq. 9) and its time derivative.
//!
//! Column k of `J` is the motion subspace of the joint of coordinate k, seen at the
//! end-effector in W: `[v_s + w_s x (p_e - p_i); w_s]` with `(w_s, v_s) = R_i S_i` of link i.
//! `Jdot` follows by recursive velocity propagation: `S_i` is fixed in link i, which turns at
//! `Omega_i`, so `d/dt (R_i s) = Omega_i x (R_i s)`, and `d/dt (p_e - p_i)` is the
//! difference of the two points' velocities (no finite differences).

use crate::linalg::{Mat3, Pose, Vec3};

use super::Reference;
use super::spatial::Motion;

impl Reference {
    /// Pose of the end-effector frame E in W.
    pub fn end_effector(&mut self, q: &[f64]) -> Pose<f64> {
        self.update_transforms(q);
        self.workspace.world[self.nq() - 1].compose(self.chain.end_effector)
    }

    /// Poses of every link frame in W (the base is link 5, arm link i is link 5 + i).
    pub fn link_poses(&mut self, q: &[f64]) -> &[Pose<f64>] {
        self.update_transforms(q);
        &self.workspace.world
    }

    /// Link velocities in link coordinates (`v_i = Xup_i v_{i-1} + S_i qd_i`).
    pub(super) fn update_velocities(&mut self, qd: &[f64]) {
        let ws = &mut self.workspace;
        for (i, link) in self.chain.links.iter().enumerate() {
            let parent = if i == 0 { Motion::ZERO } else { ws.velocity[i - 1] };
            ws.velocity[i] = ws.xup[i].apply_motion(parent) + link.subspace.scale(qd[link.coordinate]);
        }
    }

    /// Joint subspace of link i in W as (angular, linear at the link origin).
    fn world_subspace(&self, i: usize) -> (Vec3<f64>, Vec3<f64>) {
        let r = self.workspace.world[i].rot;
        let s = self.chain.links[i].subspace;
        (r.mul_vec(s.angular), r.mul_vec(s.linear))
    }

    /// `J(q)`, row-major `6 x nq`: rows 0-2 linear velocity of E, rows 3-5 angular, in W.
    pub fn jacobian_into(&mut self, jac: &mut [f64], q: &[f64]) {
        let pe = self.end_effector(q).pos;
        let nq = self.nq();
        for i in 0..nq {
            let (w, v) = self.world_subspace(i);
            let lin = v + w.cross(pe - self.workspace.world[i].pos);
            let col = self.chain.links[i].coordinate;
            for r in 0..3 {
                jac[r * nq + col] = lin.0[r];
                jac[(r + 3) * nq + col] = w.0[r];
            }
        }
    }

    /// `Jdot(q, qd)`, row-major `6 x nq`.
    pub fn jacobian_dot_into(&mut self, jac_dot: &mut [f64], q: &[f64], qd: &[f64]) {
        let pe = self.end_effector(q).pos;
        self.update_velocities(qd);
        let nq = self.nq();
        let world_velocity = |ws: &super::Workspace, i: usize| {
            let r: Mat3<f64> = ws.world[i].rot;
            (r.mul_vec(ws.velocity[i].angular), r.mul_vec(ws.velocity[i].linear))
        };
        let (omega_last, v_last) = world_velocity(&self.workspace, nq - 1);
        let pe_dot = v_last + omega_last.cross(pe - self.workspace.world[nq - 1].pos);
        for i in 0..nq {
            let (w, v) = self.world_subspace(i);
            let (omega, pi_dot) = world_velocity(&self.workspace, i);
            let arm = pe - self.workspace.world[i].pos;
            let w_dot = omega.cross(w);
            let lin_dot = omega.cross(v) + w_dot.cross(arm) + w.cross(pe_dot - pi_dot);
            let col = self.chain.links[i].coordinate;
            for r in 0..3 {
                jac_dot[r * nq + col] = lin_dot.0[r];
                jac_dot[(r + 3) * nq + col] = w_dot.0[r];
            }
        }
    }

    pub fn jacobian(&mut self, q: &[f64]) -> Vec<f64> {
        let mut j = vec![0.0; 6 * self.nq()];
        self.jacobian_into(&mut j, q);
        j
    }

    pub fn jacobian_dot(&mut self, q: &[f64], qd: &[f64]) -> Vec<f64> {
        let mut j = vec![0.0; 6 * self.nq()];
        self.jacobian_dot_into(&mut j, q, qd);
        j
    }
}
