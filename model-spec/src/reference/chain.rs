//! The aerial manipulator as a serial chain of one-DoF joints (Featherstone's `jcalc`):
//! the floating base as x, y, z translations, then yaw, pitch, roll rotations (so that
//! `R_r = Rz(psi) Ry(theta) Rx(phi)` and the generalized forces are those of docs/spec.md),
//! with the base body rigid to the roll joint; then the arm's joints, each
//! `T_{i-1,i}(q) = origin * Z(q) * after` (docs/spec.md, "Joint frames").

use crate::linalg::{Mat3, Pose, Vec3};
use crate::model::{JointKind, Model};

use super::dual::Real;
use super::spatial::{Motion, RigidInertia, Transform};

/// What one chain joint does: rotate about or slide along an axis of its joint frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Motor {
    /// Floating-base joint: rotate or slide about body axis `axis` (0 = x, 1 = y, 2 = z).
    Base { axis: usize, revolute: bool },
    /// Arm joint: `Z(q) * after` of `Model::joints[index]` (its `origin` is in `Link::before`).
    Arm { index: usize },
}

/// One body of the chain and the joint that carries it.
#[derive(Clone, Debug)]
pub struct Link {
    pub motor: Motor,
    /// Index of the joint variable in `q = [x, y, z, phi, theta, psi, q_1..q_n]`.
    pub coordinate: usize,
    /// Transform from the parent body frame to this joint's frame (the arm mount and the
    /// joint's origin; identity for the base's joints).
    pub before: Pose<f64>,
    /// Motion subspace `S` in this body's coordinates (constant).
    pub subspace: Motion,
    /// Spatial inertia in this body's coordinates (zero for the massless base joints).
    pub inertia: RigidInertia,
}

/// The chain built from a model: links in order, each the parent of the next.
#[derive(Clone, Debug)]
pub struct Chain {
    pub model: Model,
    pub links: Vec<Link>,
    /// The end-effector frame E in the last link's frame: `tool`, or `mount * tool` when the
    /// arm has no joints (E is then fixed to frame 0 of the arm, docs/spec.md).
    pub end_effector: Pose<f64>,
}

impl Chain {
    pub fn new(model: &Model) -> Chain {
        let mut links = Vec::with_capacity(model.nq());
        let zero = RigidInertia::ZERO;
        // x, y, z, then psi (coordinate 5) about z, theta (4) about y, phi (3) about x.
        for (axis, coordinate, revolute) in [(0, 0, false), (1, 1, false), (2, 2, false), (2, 5, true), (1, 4, true), (0, 3, true)] {
            let e = Vec3::unit(axis);
            let subspace = if revolute { Motion { angular: e, linear: Vec3::zero() } } else { Motion { angular: Vec3::zero(), linear: e } };
            links.push(Link { motor: Motor::Base { axis, revolute }, coordinate, before: Pose::identity(), subspace, inertia: zero });
        }
        links[5].inertia = RigidInertia::new(model.base_mass, model.base_com, model.base_inertia);
        for (index, joint) in model.joints.iter().enumerate() {
            let before = if index == 0 { model.mount.compose(joint.origin) } else { joint.origin };
            // The joint acts about z of its joint frame, so in frame i its subspace is
            // `after` applied to e_z.
            let after = Transform::from_pose(joint.after);
            let along_z = match joint.kind {
                JointKind::Revolute => Motion { angular: Vec3::unit(2), linear: Vec3::zero() },
                JointKind::Prismatic => Motion { angular: Vec3::zero(), linear: Vec3::unit(2) },
            };
            links.push(Link {
                motor: Motor::Arm { index },
                coordinate: 6 + index,
                before,
                subspace: after.apply_motion(along_z),
                inertia: RigidInertia::new(joint.mass, joint.com, joint.inertia),
            });
        }
        let end_effector = if model.joints.is_empty() { model.mount.compose(model.tool) } else { model.tool };
        Chain { model: model.clone(), links, end_effector }
    }

    /// `T_parent_child(q)`: the pose of link `i`'s frame in its parent's at joint value `q`.
    pub fn joint_pose<T: Real>(&self, i: usize, q: T) -> Pose<T> {
        let link = &self.links[i];
        let lift = |p: Pose<f64>| Pose::<T>::from_f64(p.rot, p.pos);
        let motion = match link.motor {
            Motor::Base { axis, revolute: true } => Pose { rot: Mat3::rotation(axis, q.sin(), q.cos()), pos: Vec3::zero() },
            Motor::Base { axis, revolute: false } => Pose { rot: Mat3::identity(), pos: Vec3::unit(axis).scale(q) },
            Motor::Arm { index } => {
                let joint = &self.model.joints[index];
                match &joint.dh {
                    Some(dh) => dh.pose(joint.kind, q),
                    None => joint.motion(q).compose(lift(joint.after)),
                }
            }
        };
        lift(link.before).compose(motion)
    }
}
