//! Coriolis and centrifugal forces by a symbolic floating-base recursive Newton-Euler
//! algorithm (Featherstone 2008, Sec. 9.3, in base coordinates). The base moves with
//! `nu = (omega_b, u)`; `c` does not depend on `p_dot` (see coriolis.rs), so `u = 0` and
//! the base's bias acceleration is `(d/dt omega_b, 0)` at `qdd = 0`. Outward:
//! `v_i = X_i v_p + S_i qd_i`, `a_i = X_i a_p + v_i x S_i qd_i`,
//! `f_i = I_i a_i + v_i x* I_i v_i`; inward: `f_p += X_i^T f_i`, `tau_i = S_i . f_i`; the base
//! wrench `(n, f)` in R gives `c_p = R_r f`, `c_eta = W^T n`.
//!
//! The same quantity as coriolis.rs by a recursive route: O(n) instead of O(n^2) products,
//! so fewer operations for longer arms. `derive` keeps whichever emits fewer.

use std::collections::HashMap;

use skyarm_spec::linalg::{Mat3, Pose, Scalar, Vec3};
use skyarm_spec::{JointKind, Model};

use super::{Kinematics, time_derivative};
use crate::sym::Sym;

#[derive(Clone, Copy)]
struct Motion {
    w: Vec3<Sym>,
    v: Vec3<Sym>,
}

#[derive(Clone, Copy)]
struct Force {
    n: Vec3<Sym>,
    f: Vec3<Sym>,
}

impl Motion {
    fn add(self, o: Motion) -> Motion {
        Motion { w: self.w + o.w, v: self.v + o.v }
    }
    fn cross_motion(self, m: Motion) -> Motion {
        Motion { w: self.w.cross(m.w), v: self.w.cross(m.v) + self.v.cross(m.w) }
    }
    fn cross_force(self, f: Force) -> Force {
        Force { n: self.w.cross(f.n) + self.v.cross(f.f), f: self.w.cross(f.f) }
    }
    fn dot(self, f: Force) -> Sym {
        self.w.dot(f.n) + self.v.dot(f.f)
    }
    fn scale(self, s: Sym) -> Motion {
        Motion { w: self.w.scale(s), v: self.v.scale(s) }
    }
}

/// Parent-to-child transform of a pose `T_parent_child = (R, p)`: `E = R^T`, `r = p`.
struct Transform {
    e: Mat3<Sym>,
    r: Vec3<Sym>,
}

impl Transform {
    fn from_pose(p: &Pose<Sym>) -> Transform {
        Transform { e: p.rot.transpose(), r: p.pos }
    }
    fn apply(&self, m: Motion) -> Motion {
        Motion { w: self.e.mul_vec(m.w), v: self.e.mul_vec(m.v - self.r.cross(m.w)) }
    }
    fn transpose_apply(&self, f: Force) -> Force {
        let force = self.e.tr_mul_vec(f.f);
        Force { n: self.e.tr_mul_vec(f.n) + self.r.cross(force), f: force }
    }
}

/// Rigid-body inertia in body coordinates: `(n, f) = (Ibar w + h x v, m v - h x w)`.
struct Inertia {
    mass: Sym,
    first_moment: Vec3<Sym>,
    rotational: Mat3<Sym>,
}

impl Inertia {
    fn new(mass: f64, com: Vec3<f64>, about_com: Mat3<f64>) -> Inertia {
        let c = com.0;
        let cc = com.dot(com);
        let shifted = Mat3(std::array::from_fn(|i| {
            std::array::from_fn(|j| about_com.0[i][j] + mass * (if i == j { cc } else { 0.0 } - c[i] * c[j]))
        }));
        Inertia { mass: Sym::constant(mass), first_moment: Vec3::from_f64(com.scale(mass).0), rotational: Mat3::from_f64(shifted.0) }
    }
    fn apply(&self, m: Motion) -> Force {
        Force { n: self.rotational.mul_vec(m.w) + self.first_moment.cross(m.v), f: m.v.scale(self.mass) - self.first_moment.cross(m.w) }
    }
}

pub fn coriolis(kin: &Kinematics, model: &Model) -> Vec<Sym> {
    let n = model.joints.len();
    let omega_b = kin.body_rate();
    let mut memo = HashMap::new();
    let alpha_b = Vec3(omega_b.0.map(|x| time_derivative(x, &mut memo)));
    let base_inertia = Inertia::new(model.base_mass, Vec3::zero(), model.base_inertia);
    let mut velocity = vec![Motion { w: omega_b, v: Vec3::zero() }];
    let mut acceleration = vec![Motion { w: alpha_b, v: Vec3::zero() }];
    let mut forces = vec![base_inertia.apply(acceleration[0]).add_force(velocity[0].cross_force(base_inertia.apply(velocity[0])))];
    let mut transforms = Vec::with_capacity(n);
    let mut subspaces = Vec::with_capacity(n);
    for (i, joint) in model.joints.iter().enumerate() {
        let k = 6 + i;
        let motion = match joint.kind {
            JointKind::Revolute => Pose { rot: Mat3::rotation(2, Sym::sin(k), Sym::cos(k)), pos: Vec3::zero() },
            JointKind::Prismatic => Pose { rot: Mat3::identity(), pos: Vec3::new(Sym::zero(), Sym::zero(), Sym::coordinate(k)) },
        };
        let before: Pose<Sym> = if i == 0 { Pose::from_f64(model.mount.rot, model.mount.pos) } else { Pose::identity() };
        let fixed = skyarm_spec::model::dh_transform(joint, 0.0);
        let pose = before.compose(motion).compose(Pose::from_f64(fixed.rot, fixed.pos));
        // S in link coordinates: the joint's z axis seen through the fixed DH part.
        let after = Transform::from_pose(&Pose::from_f64(fixed.rot, fixed.pos));
        let along_z = match joint.kind {
            JointKind::Revolute => Motion { w: Vec3::unit(2), v: Vec3::zero() },
            JointKind::Prismatic => Motion { w: Vec3::zero(), v: Vec3::unit(2) },
        };
        let s = after.apply(along_z);
        let x = Transform::from_pose(&pose);
        let vj = s.scale(kin.joint_velocity(i));
        let v = x.apply(velocity[i]).add(vj);
        let a = x.apply(acceleration[i]).add(v.cross_motion(vj));
        let inertia = Inertia::new(joint.mass, joint.com, joint.inertia);
        forces.push(inertia.apply(a).add_force(v.cross_force(inertia.apply(v))));
        velocity.push(v);
        acceleration.push(a);
        transforms.push(x);
        subspaces.push(s);
    }
    let mut tau = vec![Sym::zero(); n];
    for i in (0..n).rev() {
        tau[i] = subspaces[i].dot(forces[i + 1]);
        let up = transforms[i].transpose_apply(forces[i + 1]);
        forces[i] = forces[i].add_force(up);
    }
    let p = kin.base.rotation.mul_vec(forces[0].f);
    let eta = kin.base.body_rates.tr_mul_vec(forces[0].n);
    p.0.into_iter().chain(eta.0).chain(tau).collect()
}

impl Force {
    fn add_force(self, o: Force) -> Force {
        Force { n: self.n + o.n, f: self.f + o.f }
    }
}
