//! Spatial algebra on symbolic scalars (Featherstone 2008, ch. 2) and the arm as a chain of
//! links in base coordinates, shared by the recursive derivations (newton_euler.rs,
//! composite_inertia.rs). Kept apart from the numeric reference's own spatial code on
//! purpose: the reference stays an independent implementation.

use skyarm_spec::linalg::{Mat3, Pose, Scalar, Vec3};
use skyarm_spec::{JointKind, Model};

use super::kinematics::{constant_pose, snapped};
use crate::sym::Sym;

#[derive(Clone, Copy)]
pub struct Motion {
    pub w: Vec3<Sym>,
    pub v: Vec3<Sym>,
}

#[derive(Clone, Copy)]
pub struct Force {
    pub n: Vec3<Sym>,
    pub f: Vec3<Sym>,
}

impl Motion {
    pub fn add(self, o: Motion) -> Motion {
        Motion { w: self.w + o.w, v: self.v + o.v }
    }
    pub fn cross_motion(self, m: Motion) -> Motion {
        Motion { w: self.w.cross(m.w), v: self.w.cross(m.v) + self.v.cross(m.w) }
    }
    pub fn cross_force(self, f: Force) -> Force {
        Force { n: self.w.cross(f.n) + self.v.cross(f.f), f: self.w.cross(f.f) }
    }
    pub fn dot(self, f: Force) -> Sym {
        self.w.dot(f.n) + self.v.dot(f.f)
    }
    pub fn scale(self, s: Sym) -> Motion {
        Motion { w: self.w.scale(s), v: self.v.scale(s) }
    }
}

/// Parent-to-child transform of a pose `T_parent_child = (R, p)`: `E = R^T`, `r = p`.
pub struct Stage {
    pub e: Mat3<Sym>,
    pub r: Vec3<Sym>,
}

/// A link's transform as the product of its stages (mount, joint motion, fixed DH part),
/// applied one after the other: a rotation about z by `q` and a constant DH rotation cost a
/// few products each, where their product as one symbolic matrix would cost a full 3x3.
pub struct Transform {
    pub stages: Vec<Stage>,
}

impl Transform {
    /// `T_parent_child = poses[0] * poses[1] * ...`.
    pub fn from_poses(poses: &[Pose<Sym>]) -> Transform {
        Transform { stages: poses.iter().map(Stage::from_pose).collect() }
    }
    pub fn apply(&self, m: Motion) -> Motion {
        self.stages.iter().fold(m, |m, s| s.apply(m))
    }
    pub fn transpose_apply(&self, f: Force) -> Force {
        self.stages.iter().rev().fold(f, |f, s| s.transpose_apply(f))
    }
}

impl Stage {
    pub fn from_pose(p: &Pose<Sym>) -> Stage {
        Stage { e: p.rot.transpose(), r: p.pos }
    }
    pub fn apply(&self, m: Motion) -> Motion {
        Motion { w: self.e.mul_vec(m.w), v: self.e.mul_vec(m.v - self.r.cross(m.w)) }
    }
    pub fn transpose_apply(&self, f: Force) -> Force {
        let force = self.e.tr_mul_vec(f.f);
        Force { n: self.e.tr_mul_vec(f.n) + self.r.cross(force), f: force }
    }
}

/// Rigid-body inertia in body coordinates: `(n, f) = (Ibar w + h x v, m v - h x w)`.
#[derive(Clone, Copy)]
pub struct Inertia {
    pub mass: Sym,
    pub first_moment: Vec3<Sym>,
    pub rotational: Mat3<Sym>,
}

impl Inertia {
    pub fn new(mass: f64, com: Vec3<f64>, about_com: Mat3<f64>) -> Inertia {
        let c = com.0;
        let cc = com.dot(com);
        let shifted = Mat3(std::array::from_fn(|i| {
            std::array::from_fn(|j| about_com.0[i][j] + mass * (if i == j { cc } else { 0.0 } - c[i] * c[j]))
        }));
        Inertia { mass: Sym::constant(mass), first_moment: Vec3::from_f64(com.scale(mass).0), rotational: Mat3::from_f64(shifted.0) }
    }
    pub fn apply(&self, m: Motion) -> Force {
        Force { n: self.rotational.mul_vec(m.w) + self.first_moment.cross(m.v), f: m.v.scale(self.mass) - self.first_moment.cross(m.w) }
    }
}

impl Force {
    pub fn add_force(self, o: Force) -> Force {
        Force { n: self.n + o.n, f: self.f + o.f }
    }
}

impl Inertia {
    /// `X^T I X`: this inertia (in child coordinates) in the parent's, with
    /// `h' = R h + m p` and `Ibar' = R Ibar R^T + (2 h''.p + m |p|^2) 1 - (h'' p^T + p h''^T) - m p p^T`,
    /// `h'' = R h` (the parallel-axis theorem for a first moment off the origin).
    pub fn in_parent(self, x: &Transform) -> Inertia {
        x.stages.iter().rev().fold(self, |i, s| i.through(s))
    }

    fn through(self, x: &Stage) -> Inertia {
        let rot = x.e.transpose();
        let p = x.r;
        let h = rot.mul_vec(self.first_moment);
        let rotated = rot.mul_mat(self.rotational).mul_mat(x.e);
        let diagonal = Sym::constant(2.0) * h.dot(p) + self.mass * p.dot(p);
        // Symmetric: the upper triangle, mirrored (its lower entries are other expressions of
        // the same values, which the graph would not merge).
        let upper = |i: usize, j: usize| {
            let d = if i == j { diagonal } else { Sym::zero() };
            rotated.0[i][j] + d - (h.0[i] * p.0[j] + p.0[i] * h.0[j]) - self.mass * p.0[i] * p.0[j]
        };
        let rotational = Mat3(std::array::from_fn(|i| std::array::from_fn(|j| if j >= i { upper(i, j) } else { upper(j, i) })));
        Inertia { mass: self.mass, first_moment: h + p.scale(self.mass), rotational }
    }

    pub fn add(&self, o: &Inertia) -> Inertia {
        Inertia { mass: self.mass + o.mass, first_moment: self.first_moment + o.first_moment, rotational: self.rotational + o.rotational }
    }
}

/// The arm as links in base coordinates: `X_i` from the parent (the base for link 1),
/// the joint's motion subspace `S_i` in link coordinates, each link's inertia.
///
/// A link's coordinates are its joint's frame after the joint's motion (`origin * Z(q)`,
/// docs/spec.md "Joint frames"), not the link frame after `after`: there `S_i` is the unit z
/// axis, so `S_i qd_i`, `S_i . f` and `I S_i` cost nothing, `after_{i-1} * origin_i` is one
/// constant stage between two joints, and the last `after` never appears (the link's
/// inertia is carried into the joint's frame once, in `f64`).
pub struct Chain {
    pub transforms: Vec<Transform>,
    pub subspaces: Vec<Motion>,
    pub inertias: Vec<Inertia>,
    pub base_inertia: Inertia,
}

impl Chain {
    pub fn new(model: &Model) -> Chain {
        let (mut transforms, mut subspaces, mut inertias) = (Vec::new(), Vec::new(), Vec::new());
        let mut previous_after = model.mount;
        for (i, joint) in model.joints.iter().enumerate() {
            let k = 6 + i;
            let motion = match joint.kind {
                JointKind::Revolute => Pose { rot: Mat3::rotation(2, Sym::sin(k), Sym::cos(k)), pos: Vec3::zero() },
                JointKind::Prismatic => Pose { rot: Mat3::identity(), pos: Vec3::new(Sym::zero(), Sym::zero(), Sym::coordinate(k)) },
            };
            let before: Pose<Sym> = constant_pose(previous_after.compose(joint.origin));
            subspaces.push(match joint.kind {
                JointKind::Revolute => Motion { w: Vec3::unit(2), v: Vec3::zero() },
                JointKind::Prismatic => Motion { w: Vec3::zero(), v: Vec3::unit(2) },
            });
            transforms.push(Transform::from_poses(&[before, motion]));
            // The link's centre of mass and inertia in the joint's frame: `after` maps link
            // coordinates to it.
            let after = snapped(joint.after);
            let about_com = after.rot.mul_mat(joint.inertia).mul_mat(after.rot.transpose());
            inertias.push(Inertia::new(joint.mass, after.apply(joint.com), about_com));
            previous_after = joint.after;
        }
        Chain { transforms, subspaces, inertias, base_inertia: Inertia::new(model.base_mass, model.base_com, model.base_inertia) }
    }
}
