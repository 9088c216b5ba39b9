//! The validated, immutable model every other part of skyarm works from (docs/spec.md).
//! Shorthands are expanded (the rotor `star`, default gravity, mount and tool), axes are
//! unit length, inertia tensors are matrices. Build one with [`crate::load`] or
//! [`crate::parse_str`]; the fields are public so that the simulator can perturb a copy.

use crate::linalg::{Mat3, Pose, Vec3};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Adds its variable to the DH `theta`.
    Revolute,
    /// Adds its variable to the DH `d`.
    Prismatic,
}

/// One arm joint and the link that follows it (link i is rigid with DH frame i).
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    /// Standard DH: `T_{i-1,i} = Rz(theta) Tz(d) Tx(a) Rx(alpha)`, plus the joint variable.
    pub a: f64,
    pub alpha: f64,
    pub d: f64,
    pub theta: f64,
    /// `[lower, upper]` of the joint variable; `None` turns (or slides) without limit.
    pub limits: Option<[f64; 2]>,
    pub damping: f64,
    pub mass: f64,
    /// Centre of mass in frame i.
    pub com: Vec3<f64>,
    /// Inertia about the centre of mass, in frame-i axes.
    pub inertia: Mat3<f64>,
}

/// One rotor: thrust `k_f u n`, drag moment `spin k_d u n` (docs/spec.md, eq. 3-5).
#[derive(Clone, Debug, PartialEq)]
pub struct Rotor {
    /// In the base frame R, relative to the base centre of mass.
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
    pub gravity: Vec3<f64>,
    pub base_mass: f64,
    pub base_inertia: Mat3<f64>,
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
    /// The largest horizontal distance of a rotor from the centre of mass (in R), as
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
    /// force and moment about the CoM per unit input, in R. `G_w(eta)` of docs/spec.md rotates
    /// these into W (see `reference::allocation`).
    pub fn body_wrench_per_input(&self, i: usize) -> (Vec3<f64>, Vec3<f64>) {
        let r = &self.rotors[i];
        let force = r.axis.scale(self.k_f * r.thrust_factor);
        let moment = r.position.cross(force) + r.axis.scale(r.spin * self.k_d * r.drag_factor);
        (force, moment)
    }
}

/// The DH transform of joint `j` at joint value `q` (docs/spec.md, "Arm").
pub fn dh_transform(j: &Joint, q: f64) -> Pose<f64> {
    let (theta, d) = match j.kind {
        JointKind::Revolute => (j.theta + q, j.d),
        JointKind::Prismatic => (j.theta, j.d + q),
    };
    let rz = Mat3::rotation(2, theta.sin(), theta.cos());
    let rx = Mat3::rotation(0, j.alpha.sin(), j.alpha.cos());
    Pose { rot: rz.mul_mat(rx), pos: Vec3::new(j.a * theta.cos(), j.a * theta.sin(), d) }
}
