//! The validated, immutable model every other part of skyarm works from (docs/spec.md).
//! Shorthands are expanded (the rotor `star`, default gravity, mount and tool), axes are
//! unit length, inertia tensors are matrices. Build one with [`crate::load`] or
//! [`crate::parse_str`]; the fields are public so that the simulator can perturb a copy.

use crate::linalg::{Mat3, Pose, Vec3};
use crate::reference::dual::Real;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Turns about the z axis of its joint frame (a DH joint adds its variable to `theta`).
    Revolute,
    /// Slides along that z axis (a DH joint adds its variable to `d`).
    Prismatic,
}

/// Standard DH parameters: `T_{i-1,i} = Rz(theta) Tz(d) Tx(a) Rx(alpha)`, plus the joint variable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dh {
    pub a: f64,
    pub alpha: f64,
    pub d: f64,
    pub theta: f64,
}

impl Dh {
    /// `Rz(theta) Tz(d) Tx(a) Rx(alpha)`: the joint's transform at zero joint value.
    pub fn transform(&self) -> Pose<f64> {
        // At zero the two kinds are the same row.
        self.pose(JointKind::Revolute, 0.0)
    }

    /// The row as it reads at joint value `q`, `Rz(theta + q) Tz(d) Tx(a) Rx(alpha)` (or
    /// `d + q`): equal to `Z(q) * transform()` but in the operation order the reference has
    /// always used, so that the simulator's plant of a DH spec stays the same to the last bit.
    pub fn pose<T: Real>(&self, kind: JointKind, q: T) -> Pose<T> {
        let c = T::constant;
        let (theta, d) = match kind {
            JointKind::Revolute => (c(self.theta) + q, c(self.d)),
            JointKind::Prismatic => (c(self.theta), c(self.d) + q),
        };
        let rz = Mat3::rotation(2, theta.sin(), theta.cos());
        let rx = Mat3::rotation(0, c(self.alpha).sin(), c(self.alpha).cos());
        Pose { rot: rz.mul_mat(rx), pos: Vec3::new(c(self.a) * theta.cos(), c(self.a) * theta.sin(), d) }
    }
}

/// One arm joint and the link that follows it, in the general form every joint is stored in
/// (docs/spec.md, "Joint frames"): `T_{i-1,i}(q) = origin * Z(q) * after`, where `Z(q)` turns
/// about (revolute) or slides along (prismatic) the z axis of the joint frame. A DH joint has
/// `origin = 1`, `after = Rz(theta) Tz(d) Tx(a) Rx(alpha)`; a URDF-form joint with axis `a` has
/// `origin = T(xyz, rpy) Q`, `after = Q^T` with `Q e_z = a` ([`axis_frame`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    /// The joint frame in the previous link's frame (the arm mount comes before joint 1).
    pub origin: Pose<f64>,
    /// Link i's frame in the moved joint frame.
    pub after: Pose<f64>,
    /// The DH row this joint was written as, if it was (the length errors of the simulator
    /// scale its `a`; nothing else reads it).
    pub dh: Option<Dh>,
    /// `[lower, upper]` of the joint variable; `None` turns (or slides) without limit.
    pub limits: Option<[f64; 2]>,
    pub damping: f64,
    pub mass: f64,
    /// Centre of mass in frame i.
    pub com: Vec3<f64>,
    /// Inertia about the centre of mass, in frame-i axes.
    pub inertia: Mat3<f64>,
}

impl Joint {
    /// `Z(q)`: the joint's own motion about or along z (over `f64`, or dual numbers).
    pub fn motion<T: Real>(&self, q: T) -> Pose<T> {
        match self.kind {
            JointKind::Revolute => Pose { rot: Mat3::rotation(2, q.sin(), q.cos()), pos: Vec3::zero() },
            JointKind::Prismatic => Pose { rot: Mat3::identity(), pos: Vec3::new(T::zero(), T::zero(), q) },
        }
    }

    /// `T_{i-1,i}(q) = origin * Z(q) * after`.
    pub fn transform(&self, q: f64) -> Pose<f64> {
        self.origin.compose(self.motion(q)).compose(self.after)
    }
}

/// A frame-form (URDF) joint `T(q) = origin * Rot(axis, q)` in the stored form: `Rot(a, q) =
/// Q Rz(q) Q^T`, so `(origin * Q, Q^T)`; a fixed joint (`axis: None`) is `(origin, 1)`.
pub fn joint_frames(origin: Pose<f64>, axis: Option<Vec3<f64>>) -> (Pose<f64>, Pose<f64>) {
    match axis {
        Some(a) => {
            let q = Pose { rot: axis_frame(a), pos: Vec3::zero() };
            (origin.compose(q), q.inverse())
        }
        None => (origin, Pose::identity()),
    }
}

/// A rotation `Q` with `Q e_z = axis` (unit): exact signed permutations for the coordinate
/// axes (what URDF files use), else the shortest rotation (Rodrigues) from `e_z` to `axis`.
pub fn axis_frame(axis: Vec3<f64>) -> Mat3<f64> {
    let [x, y, z] = axis.0;
    let exact = |v: f64, t: f64| v == t;
    match (x, y, z) {
        _ if exact(z, 1.0) => Mat3::identity(),
        _ if exact(z, -1.0) => Mat3([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]),
        // Ry(+-pi/2) and Rx(-+pi/2), written out.
        _ if exact(x, 1.0) => Mat3([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]),
        _ if exact(x, -1.0) => Mat3([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]),
        _ if exact(y, 1.0) => Mat3([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]),
        _ if exact(y, -1.0) => Mat3([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]),
        // Far below the xy plane: through the exact flip diag(1, -1, -1), to keep 1 + a_z away from 0.
        _ if z < 0.0 => {
            let flip = Mat3([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]);
            flip.mul_mat(axis_frame(Vec3([x, -y, -z])))
        }
        _ => {
            // About k = e_z x a by the angle whose cosine is a_z (a_z >= 0 here).
            let c = z;
            let (kx, ky) = (-y, x);
            let f = 1.0 / (1.0 + c);
            Mat3([[c + kx * kx * f, kx * ky * f, ky], [kx * ky * f, c + ky * ky * f, -kx], [-ky, kx, c]])
        }
    }
}

/// One rotor: thrust `k_f u n`, drag moment `spin k_d u n` (docs/spec.md, eq. 3-5).
#[derive(Clone, Debug, PartialEq)]
pub struct Rotor {
    /// In the base frame R, from its origin (the base centre of mass when `base_com` is zero).
    pub position: Vec3<f64>,
    /// Unit thrust axis in R.
    pub axis: Vec3<f64>,
    /// +1 or -1.
    pub spin: f64,
    /// This rotor's thrust and drag constants relative to the spec's `k_f` and `k_d`: 1 in
    /// every spec (they have one pair); a simulated plant draws its own per rotor.
    pub thrust_factor: f64,
    pub drag_factor: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    pub name: String,
    /// FNV-1a 64 of the spec's text, so generated code can name the exact file it came from.
    pub hash: u64,
    /// The spec's whole text (compiled into the generated module, so that a binary can
    /// rebuild this model without the file).
    pub text: String,
    /// The file the model was read from (for messages and generated headers).
    pub source: String,
    /// The URDF file the spec refers to, when it does (its text is part of the model).
    pub urdf: Option<UrdfSource>,
    pub gravity: Vec3<f64>,
    pub base_mass: f64,
    /// About the base's centre of mass, in R axes.
    pub base_inertia: Mat3<f64>,
    /// The base's centre of mass in R (`base.com`; zero unless given): `q[0..3]` is the
    /// position of R's origin, not of the centre of mass.
    pub base_com: Vec3<f64>,
    pub base_damping: [f64; 6],
    pub k_f: f64,
    pub k_d: f64,
    /// Bounds on the rotor inputs (squared speeds); 0 and +inf when the spec gives none.
    pub u_min: f64,
    pub u_max: f64,
    pub rotors: Vec<Rotor>,
    /// Arm frame 0 in R.
    pub mount: Pose<f64>,
    /// End-effector frame E in the last frame.
    pub tool: Pose<f64>,
    pub joints: Vec<Joint>,
    /// `kernels.derivatives`: generate the derivative kernels (`rnea_derivatives`,
    /// `forward_dynamics_derivatives`, `linearize`) too. Off by default: they multiply a
    /// model's code several times over, and with it the edit-rebuild time.
    pub derivative_kernels: bool,
}

/// A URDF a spec refers to (`urdf.file`), as read when the spec was.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfSource {
    /// As written in the spec (relative to the spec's directory).
    pub path: String,
    /// Where it was read from, for messages and the build's rerun-if-changed.
    pub file: String,
    pub text: String,
    /// Joints off the chain from the base link to the tip link (a propeller, a second
    /// finger): held at zero, their links fixed to the link they hang from.
    pub held: Vec<String>,
}

impl Model {
    /// Generalized coordinates `[x, y, z, phi, theta, psi, q_1 .. q_n]`.
    pub fn nq(&self) -> usize {
        6 + self.joints.len()
    }
    /// Rotor count.
    pub fn nu(&self) -> usize {
        self.rotors.len()
    }
    /// The largest horizontal distance of a rotor from R's origin, as
    /// `skyarm_model::Parameters::rotor_reach` has it.
    pub fn rotor_reach(&self) -> f64 {
        self.rotors.iter().map(|r| r.position.0[0].hypot(r.position.0[1])).fold(0.0, f64::max)
    }
    pub fn total_mass(&self) -> f64 {
        self.base_mass + self.joints.iter().map(|j| j.mass).sum::<f64>()
    }
    /// Viscous damping per generalized coordinate: `d(qdot) = diag(damping) qdot`.
    pub fn damping(&self) -> Vec<f64> {
        self.base_damping.iter().copied().chain(self.joints.iter().map(|j| j.damping)).collect()
    }
    /// Column i of the body-frame allocation `[k_f n_i; k_f p_i x n_i + s_i k_d n_i]`:
    /// force and moment about R's origin per unit input, in R. `G_w(eta)` of docs/spec.md rotates
    /// these into W (see `reference::allocation`).
    pub fn body_wrench_per_input(&self, i: usize) -> (Vec3<f64>, Vec3<f64>) {
        let r = &self.rotors[i];
        let force = r.axis.scale(self.k_f * r.thrust_factor);
        let moment = r.position.cross(force) + r.axis.scale(r.spin * self.k_d * r.drag_factor);
        (force, moment)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_frames_turn_e_z_onto_the_axis() {
        let axes = [
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.6, 0.0, 0.8],
            [0.36, -0.48, -0.8],
            [0.0, 0.6, -0.8],
        ];
        for a in axes {
            let q = axis_frame(Vec3(a));
            assert!((q.column(2) - Vec3(a)).norm() < 1e-15, "{a:?}");
            let qtq = q.transpose().mul_mat(q);
            for i in 0..3 {
                for j in 0..3 {
                    assert!((qtq.0[i][j] - f64::from(i == j)).abs() < 1e-15, "{a:?}: not orthonormal");
                }
            }
            let det = q.column(0).cross(q.column(1)).dot(q.column(2));
            assert!((det - 1.0).abs() < 1e-15, "{a:?}: det {det}");
        }
    }

    /// The DH form `Rz(theta + q) Tz(d) Tx(a) Rx(alpha)` equals `Z(q) * after`.
    #[test]
    fn dh_joints_are_the_general_form() {
        let dh = Dh { a: 0.3, alpha: -0.7, d: 0.12, theta: 0.4 };
        for kind in [JointKind::Revolute, JointKind::Prismatic] {
            let j = Joint {
                name: "j".into(),
                kind,
                origin: Pose::identity(),
                after: dh.transform(),
                dh: Some(dh),
                limits: None,
                damping: 0.0,
                mass: 1.0,
                com: Vec3::zero(),
                inertia: Mat3::identity(),
            };
            let q = 0.9;
            let (theta, d) = if kind == JointKind::Revolute { (dh.theta + q, dh.d) } else { (dh.theta, dh.d + q) };
            let direct = Dh { theta, d, ..dh }.transform();
            let general = j.transform(q);
            assert!((general.pos - direct.pos).norm() < 1e-15);
            for k in 0..3 {
                assert!((general.rot.column(k) - direct.rot.column(k)).norm() < 1e-15);
            }
        }
    }
}
