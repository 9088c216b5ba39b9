//! Symbolic forward kinematics in the base frame R (docs/spec.md, "Arm"): each arm link's
//! orientation `R_Ri(q_m)`, origin and centre of mass, the joint axes `z_{i-1}` in R, and the
//! end-effector pose; plus the base's trigonometry, `R_r = Rz(psi) Ry(theta) Rx(phi)`,
//! `T(eta)` (omega in W) and `W(eta) = R_r^T T(eta)` (body rates).

use skyarm_spec::linalg::{Mat3, Pose, Scalar, Vec3};
use skyarm_spec::{JointKind, Model};

use std::collections::HashMap;

use super::partial;
use crate::sym::Sym;

/// A rigid body of the robot, seen from the base frame R.
#[derive(Clone, Debug)]
pub struct Body {
    pub mass: f64,
    /// Inertia about the CoM in the body's own axes (a constant of the spec).
    pub inertia: Mat3<f64>,
    /// Orientation of the body frame in R.
    pub rotation: Mat3<Sym>,
    /// Centre of mass in R.
    pub com: Vec3<Sym>,
    /// For each arm joint j: the body-frame angular velocity per unit `qd_j`
    /// (`R_Rb^T z_{j-1}` for a revolute joint at or before this body, else zero).
    pub joint_rates: Vec<Vec3<Sym>>,
    /// For each arm joint j: `d com / dq_j` in R.
    pub com_rates: Vec<Vec3<Sym>>,
}

/// Trigonometric matrices of the base attitude.
#[derive(Clone, Debug)]
pub struct BaseTrig {
    /// `R_r`
    pub rotation: Mat3<Sym>,
    /// `T(eta)`: `omega_r = T eta_dot` in W.
    pub euler_rates: Mat3<Sym>,
    /// `W(eta) = R_r^T T(eta)`: `omega_b = W eta_dot` in R.
    pub body_rates: Mat3<Sym>,
}

#[derive(Clone, Debug)]
pub struct Kinematics {
    pub nq: usize,
    pub joints: Vec<JointKind>,
    pub base: BaseTrig,
    /// The base first, then arm link 1..n.
    pub bodies: Vec<Body>,
    /// Joint axes `z_{j-1}` in R, one per arm joint.
    pub axes: Vec<Vec3<Sym>>,
    /// A point of each joint's axis in R: its frame's origin before the joint's motion.
    pub origins: Vec<Vec3<Sym>>,
    /// End-effector frame in R.
    pub end_effector: Pose<Sym>,
}

/// A constant pose as symbols, with the round-off of trigonometry removed: `cos(pi/2)` comes
/// out of `f64` as 6.1e-17, not 0, and every such entry would cost a multiplication in every
/// kernel. Rotation entries within 1e-15 of 0 or +-1 and offsets below 1e-15 m are made exact
/// (a change of the model far below any tolerance, and what the spec's author meant).
pub fn constant_pose(p: Pose<f64>) -> Pose<Sym> {
    let p = snapped(p);
    Pose::from_f64(p.rot, p.pos)
}

/// The pose [`constant_pose`] makes symbols of, still in `f64`.
pub fn snapped(p: Pose<f64>) -> Pose<f64> {
    let snap = |x: f64, units: &[f64]| units.iter().copied().find(|u| (x - u).abs() < 1e-15).unwrap_or(x);
    let rot = Mat3(p.rot.0.map(|row| row.map(|x| snap(x, &[0.0, 1.0, -1.0]))));
    let pos = Vec3(p.pos.0.map(|x| snap(x, &[0.0])));
    Pose { rot, pos }
}

impl Kinematics {
    pub fn new(model: &Model) -> Kinematics {
        let base = base_trig();
        let n = model.joints.len();
        let mut bodies = vec![Body {
            mass: model.base_mass,
            inertia: model.base_inertia,
            rotation: Mat3::identity(),
            com: Vec3::from_f64(model.base_com.0),
            joint_rates: vec![Vec3::zero(); n],
            com_rates: vec![Vec3::zero(); n],
        }];
        let mut axes = Vec::with_capacity(n);
        let mut origins = Vec::with_capacity(n);
        let mut frame = constant_pose(model.mount);
        for (i, joint) in model.joints.iter().enumerate() {
            let k = 6 + i;
            // A DH joint's origin is the identity: composing it would be the same expressions.
            if !joint.origin.is_identity() {
                frame = frame.compose(constant_pose(joint.origin));
            }
            axes.push(frame.rot.column(2));
            origins.push(frame.pos);
            // T_{i-1,i} = origin * [Rz(q) | Tz(q)] * after, the motion about the joint frame's z.
            let motion = match joint.kind {
                JointKind::Revolute => Pose { rot: Mat3::rotation(2, Sym::sin(k), Sym::cos(k)), pos: Vec3::zero() },
                JointKind::Prismatic => Pose { rot: Mat3::identity(), pos: Vec3::new(Sym::zero(), Sym::zero(), Sym::coordinate(k)) },
            };
            frame = frame.compose(motion).compose(constant_pose(joint.after));
            let joint_rates = (0..n)
                .map(|j| match model.joints[j].kind {
                    JointKind::Revolute if j <= i => frame.rot.tr_mul_vec(axes[j]),
                    _ => Vec3::zero(),
                })
                .collect();
            let com = frame.apply(Vec3::from_f64(joint.com.0));
            bodies.push(Body { mass: joint.mass, inertia: joint.inertia, rotation: frame.rot, com, joint_rates, com_rates: Vec::new() });
        }
        for j in 0..n {
            let mut memo = HashMap::new();
            for body in &mut bodies[1..] {
                let rate = Vec3(body.com.0.map(|x| partial(x, 6 + j, &mut memo)));
                body.com_rates.push(rate);
            }
        }
        let end_effector = frame.compose(constant_pose(model.tool));
        Kinematics { nq: model.nq(), joints: model.joints.iter().map(|j| j.kind).collect(), base, bodies, axes, origins, end_effector }
    }

    pub fn n_joints(&self) -> usize {
        self.joints.len()
    }

    /// `omega_b = W(eta) eta_dot`.
    pub fn body_rate(&self) -> Vec3<Sym> {
        self.base.body_rates.mul_vec(Vec3::new(Sym::velocity(3), Sym::velocity(4), Sym::velocity(5)))
    }

    /// Arm joint rates `qd_6 .. qd_{5+n}`.
    pub fn joint_velocity(&self, j: usize) -> Sym {
        Sym::velocity(6 + j)
    }
}

fn base_trig() -> BaseTrig {
    let (sphi, cphi) = (Sym::sin(3), Sym::cos(3));
    let (stheta, ctheta) = (Sym::sin(4), Sym::cos(4));
    let (spsi, cpsi) = (Sym::sin(5), Sym::cos(5));
    let rotation = Mat3::rotation(2, spsi, cpsi).mul_mat(Mat3::rotation(1, stheta, ctheta)).mul_mat(Mat3::rotation(0, sphi, cphi));
    let (o, z) = (Sym::one(), Sym::zero());
    let euler_rates = Mat3([[cpsi * ctheta, -spsi, z], [spsi * ctheta, cpsi, z], [-stheta, z, o]]);
    let body_rates = Mat3([[o, z, -stheta], [z, cphi, sphi * ctheta], [z, -sphi, cphi * ctheta]]);
    BaseTrig { rotation, euler_rates, body_rates }
}
