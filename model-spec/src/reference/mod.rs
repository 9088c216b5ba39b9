//! The numeric reference: the model evaluated by textbook recursive algorithms at run time,
//! for any spec loaded at run time. It is the independent check of the generated kernels and
//! the plant of the simulator. Construction allocates; evaluation reuses its workspace.
//!
//! Layouts: matrices are row-major slices (`M` is `nq x nq`, `J` and `Jdot` are `6 x nq`,
//! `G_w` is `6 x nu`), coordinates in the order of docs/spec.md.

mod allocation;
mod chain;
mod crba;
pub mod derivatives;
pub mod dual;
mod energy;
pub mod forward_dynamics;
mod kinematics;
mod rnea;
pub mod spatial;

pub use allocation::{allocation, base_rotation, euler_rate_matrix, minimum_norm_inputs};
pub use chain::{Chain, Link, Motor};
pub use forward_dynamics::{NotPositiveDefinite, cholesky_solve};

use crate::linalg::Pose;
use crate::model::Model;
use spatial::{Force, Motion, RigidInertia, Transform};

/// The numeric model and its scratch space.
#[derive(Clone, Debug)]
pub struct Reference {
    pub chain: Chain,
    workspace: Workspace,
}

#[derive(Clone, Debug)]
struct Workspace {
    /// `Xup[i]`, parent-to-link transforms.
    xup: Vec<Transform>,
    /// Link poses in W.
    world: Vec<Pose<f64>>,
    velocity: Vec<Motion>,
    acceleration: Vec<Motion>,
    force: Vec<Force>,
    composite: Vec<RigidInertia>,
    zeros: Vec<f64>,
    bias: Vec<f64>,
    mass_matrix: Vec<f64>,
}

impl Reference {
    pub fn new(model: &Model) -> Reference {
        let chain = Chain::new(model);
        let nb = chain.links.len();
        let workspace = Workspace {
            xup: vec![Transform::from_pose(Pose::identity()); nb],
            world: vec![Pose::identity(); nb],
            velocity: vec![Motion::ZERO; nb],
            acceleration: vec![Motion::ZERO; nb],
            force: vec![Force::ZERO; nb],
            composite: vec![RigidInertia::ZERO; nb],
            zeros: vec![0.0; nb],
            bias: vec![0.0; nb],
            mass_matrix: vec![0.0; nb * nb],
        };
        Reference { chain, workspace }
    }

    pub fn model(&self) -> &Model {
        &self.chain.model
    }

    pub fn nq(&self) -> usize {
        self.chain.links.len()
    }

    /// `Xup[i]` and the link poses in W at `q` (the first step of every algorithm).
    fn update_transforms(&mut self, q: &[f64]) {
        let ws = &mut self.workspace;
        for (i, link) in self.chain.links.iter().enumerate() {
            let pose = self.chain.joint_pose(i, q[link.coordinate]);
            ws.xup[i] = Transform::from_pose(pose);
            ws.world[i] = if i == 0 { pose } else { ws.world[i - 1].compose(pose) };
        }
    }
}
