//! Fixed joints merged into the body before them (the parallel-axis theorem):
//!
//! `m = m_1 + m_2`, `c = (m_1 c_1 + m_2 c_2) / m`,
//! `I = sum_k R_k I_k R_k^T + m_k (|d_k|^2 1 - d_k d_k^T)`, `d_k = c_k - c`,
//!
//! with each body first carried into the frame of the body it joins (`R_k`, `c_k`). Both spec
//! forms (a joint list with fixed joints, a URDF chain) become a [`FrameJoint`] list, and
//! [`assemble`] turns it into the moving joints of a [`Model`](crate::Model): the fixed
//! transforms fold into the next joint's `origin` (or the tool), the fixed links' inertia
//! into the link (or base) they hang from.

use crate::linalg::{Mat3, Pose, Vec3, symmetric_eigenvalues};
use crate::model::{Dh, Joint, JointKind};

/// A rigid body: mass, centre of mass and inertia about it, in some frame's coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body {
    pub mass: f64,
    pub com: Vec3<f64>,
    pub inertia: Mat3<f64>,
}

impl Body {
    pub const NONE: Body = Body { mass: 0.0, com: Vec3([0.0; 3]), inertia: Mat3([[0.0; 3]; 3]) };

    /// The same body seen from the parent of `pose`.
    pub fn moved(&self, pose: Pose<f64>) -> Body {
        let rot = pose.rot;
        Body { mass: self.mass, com: pose.apply(self.com), inertia: rot.mul_mat(self.inertia).mul_mat(rot.transpose()) }
    }

    /// Two bodies in one frame as one.
    pub fn merged(&self, other: &Body) -> Body {
        let mass = self.mass + other.mass;
        if mass == 0.0 {
            return Body::NONE;
        }
        let com = (self.com.scale(self.mass) + other.com.scale(other.mass)).scale(1.0 / mass);
        let about = |b: &Body| {
            let d = b.com - com;
            let dd = d.dot(d);
            b.inertia + Mat3(std::array::from_fn(|i| std::array::from_fn(|j| b.mass * (if i == j { dd } else { 0.0 } - d.0[i] * d.0[j]))))
        };
        Body { mass, com, inertia: about(self) + about(other) }
    }
}

/// One joint of a spec before fixed joints are merged: `T(q) = origin * Z(q) * after` as in
/// [`Joint`], `kind: None` for a fixed joint (`Z = 1`), and the link after it.
#[derive(Clone, Debug)]
pub struct FrameJoint {
    pub name: String,
    pub kind: Option<JointKind>,
    pub origin: Pose<f64>,
    pub after: Pose<f64>,
    pub dh: Option<Dh>,
    pub limits: Option<[f64; 2]>,
    pub damping: f64,
    /// The link after the joint, in the link's frame.
    pub body: Body,
}

/// The base, the mount, the moving joints and the tool of an arm whose joint list may hold
/// fixed joints: `base` is in R, `mount` is frame 0 in R, `tool` is in the last link's frame.
pub struct Assembled {
    pub base: Body,
    pub mount: Pose<f64>,
    pub joints: Vec<Joint>,
    pub tool: Pose<f64>,
}

pub fn assemble(base: Body, mount: Pose<f64>, chain: Vec<FrameJoint>, tool: Pose<f64>) -> Assembled {
    let mut base = base;
    let mut joints: Vec<Joint> = Vec::new();
    // The current frame in the last moving link's frame (in frame 0 before the first).
    let mut here = Pose::identity();
    for j in chain {
        match j.kind {
            None => {
                here = here.compose(j.origin).compose(j.after);
                let body = j.body.moved(here);
                match joints.last_mut() {
                    Some(link) => {
                        let merged = Body { mass: link.mass, com: link.com, inertia: link.inertia }.merged(&body);
                        (link.mass, link.com, link.inertia) = (merged.mass, merged.com, merged.inertia);
                    }
                    None => base = base.merged(&body.moved(mount)),
                }
            }
            Some(kind) => {
                // A DH row keeps its identity origin (bit for bit the kernels of a DH spec).
                let origin = if here.is_identity() { j.origin } else { here.compose(j.origin) };
                joints.push(Joint {
                    name: j.name,
                    kind,
                    origin,
                    after: j.after,
                    dh: j.dh,
                    limits: j.limits,
                    damping: j.damping,
                    mass: j.body.mass,
                    com: j.body.com,
                    inertia: j.body.inertia,
                });
                here = Pose::identity();
            }
        }
    }
    let tool = if here.is_identity() { tool } else { here.compose(tool) };
    Assembled { base, mount, joints, tool }
}

/// What is wrong with an inertia tensor about the CoM, if anything: it must be symmetric
/// positive definite (semi-definite, all zero allowed, for a `point_mass`), and its diagonal
/// obey the triangle inequality `ixx + iyy >= izz` (and cyclic), as given in link axes.
/// The diagonal form is the one URDF and CAD tools check; it admits the flat and rod-like
/// bodies (equality) that real arms are made of.
pub(crate) fn inertia_fault(m: &Mat3<f64>, point_mass: bool) -> Option<String> {
    let mut a: Vec<f64> = m.0.iter().flatten().copied().collect();
    let e = symmetric_eigenvalues(&mut a, 3);
    // Round-off of the eigen-solver is ~1e-16 of the largest moment (all zero passes as
    // semi-definite: a point mass).
    let definite = e[0] > 1e-12 * e[2].abs();
    let semi_definite = e[0] >= -1e-12 * e[2].abs();
    if !(definite || (point_mass && semi_definite)) {
        let kind = if point_mass { "positive semi-definite" } else { "positive definite" };
        return Some(format!("inertia tensor must be {kind}; principal moments are {:.6e}, {:.6e}, {:.6e}", e[0], e[1], e[2]));
    }
    let [[xx, _, _], [_, yy, _], [_, _, zz]] = m.0;
    for (p, q, r, names) in [(xx, yy, zz, "ixx + iyy >= izz"), (yy, zz, xx, "iyy + izz >= ixx"), (zz, xx, yy, "izz + ixx >= iyy")] {
        // Equality (a plate, a thin rod) is physical; allow it to round-off of the sum.
        if p + q < r * (1.0 - 1e-12) {
            return Some(format!("breaks the triangle inequality {names}: {p:e} + {q:e} < {r:e} (no real body has this inertia)"));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rod(mass: f64, length: f64) -> Body {
        let i = mass * length * length / 12.0;
        Body { mass, com: Vec3::zero(), inertia: Mat3::from_inertia([i, i, 0.0, 0.0, 0.0, 0.0]) }
    }

    /// Two point masses at +-l/2 on z make a thin rod's `m l^2 / 12`... about their centre: each
    /// `m/2 (l/2)^2`, so `m l^2 / 4` in all; a rod of length l beside a moved copy the same.
    #[test]
    fn the_parallel_axis_theorem() {
        let point = |z: f64| Body { mass: 0.5, com: Vec3::new(0.0, 0.0, z), inertia: Mat3([[0.0; 3]; 3]) };
        let both = point(0.3).merged(&point(-0.3));
        assert_eq!(both.mass, 1.0);
        assert!(both.com.norm() < 1e-16);
        assert!((both.inertia.0[0][0] - 0.09).abs() < 1e-16 && both.inertia.0[2][2] == 0.0);
        // A rod along z turned onto x (Ry(pi/2)) and moved by 1 m along y.
        let turned =
            rod(2.0, 0.6).moved(Pose { rot: Mat3([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]), pos: Vec3::new(0.0, 1.0, 0.0) });
        assert_eq!(turned.com.0, [0.0, 1.0, 0.0]);
        assert_eq!(turned.inertia.0[0][0], 0.0);
        assert!((turned.inertia.0[2][2] - 0.06).abs() < 1e-16);
    }

    /// A fixed joint between two moving ones folds into the next origin; one at the end into
    /// the tool; its body into the link before it, about the merged centre of mass.
    #[test]
    fn fixed_joints_fold_into_their_neighbours() {
        let shift = |x: f64| Pose { rot: Mat3::identity(), pos: Vec3::new(x, 0.0, 0.0) };
        let joint = |name: &str, kind, origin, body| FrameJoint {
            name: name.into(),
            kind,
            origin,
            after: Pose::identity(),
            dh: None,
            limits: None,
            damping: 0.0,
            body,
        };
        let point = Body { mass: 1.0, com: Vec3::zero(), inertia: Mat3([[0.0; 3]; 3]) };
        let chain = vec![
            joint("fixed_base", None, shift(0.1), point),
            joint("a", Some(JointKind::Revolute), shift(0.2), point),
            joint("f", None, shift(0.5), point),
            joint("b", Some(JointKind::Revolute), shift(0.25), Body::NONE),
            joint("tip", None, shift(0.05), Body::NONE),
        ];
        let base = Body { mass: 2.0, com: Vec3::zero(), inertia: Mat3::identity() };
        let out = assemble(base, shift(1.0), chain, Pose::identity());
        assert_eq!(out.joints.len(), 2);
        assert_eq!(out.base.mass, 3.0);
        assert!((out.base.com.0[0] - 1.1 / 3.0).abs() < 1e-15);
        assert!((out.joints[1].origin.pos.0[0] - 0.75).abs() < 1e-15);
        assert_eq!(out.joints[0].mass, 2.0);
        assert!((out.joints[0].com.0[0] - 0.25).abs() < 1e-15);
        assert!((out.tool.pos.0[0] - 0.05).abs() < 1e-15);
        assert_eq!(out.joints[1].mass, 0.0);
    }
}
