//! Closed-form derivation of every quantity of a model (docs/spec.md), one derivation per file.
//!
//! The floating base is handled in base-frame quasi-velocities `nu = S(eta) qd` with
//! `S = blockdiag(R_r^T, W(eta), I_n)`: `u = R_r^T p_dot`, `omega_b = W eta_dot` (body rates)
//! and the joint rates. In these coordinates the kinetic energy depends only on the arm
//! joints, `T = 1/2 nu^T M_R(q_m) nu`, so `M(q) = S^T M_R S` (mass_matrix.rs), and the base
//! translation block is the constant `m_total I` exactly. The bias `c` follows from
//! d'Alembert's principle with the same Jacobians (coriolis.rs), `g` is the gradient of the
//! potential energy (gravity.rs), `J` differentiates the end-effector position or sums the
//! joints' screws, and `Jdot` is the directional derivative of `J` along `qd` (jacobian.rs). None of it shares code
//! with the numeric reference (RNEA, CRBA), which stays an independent check.

mod allocation;
mod composite_inertia;
mod coriolis;
mod derivatives;
mod gravity;
mod jacobian;
mod kinematics;
mod mass_matrix;
mod newton_euler;
mod spatial;

use std::collections::HashMap;

use skyarm_model::Quantity as Kind;
use skyarm_spec::Model;

use crate::expr::{Graph, Id, Node};
use crate::sym::{Sym, graph, with_graph};

pub use kinematics::{BaseTrig, Body, Kinematics};

/// Every quantity of a model as nodes of one graph (row-major matrices).
#[derive(Debug, Clone)]
pub struct Derivation {
    pub graph: Graph,
    pub nq: usize,
    pub nu: usize,
    pub quantities: Vec<Quantity>,
    /// `c + g` for its kernel: one recursion with gravity as a base acceleration when that
    /// emits fewer operations than the sum of `c` and `g`.
    pub fused_nonlinear_effects: Quantity,
    /// The derivative kernels' symbolic parts (derivatives.rs), when asked for.
    pub derivatives: Option<Derivatives>,
}

/// What the derivative kernels compute in closed form: `dtau_dq` and `dtau_dqd` (in terms
/// of the acceleration leaves) and `dG_w / d eta`.
#[derive(Debug, Clone)]
pub struct Derivatives {
    pub dtau_dq: Quantity,
    pub dtau_dqd: Quantity,
    pub allocation: Quantity,
}

/// One output of the generated code, e.g. `M` with its `nq x nq` entries.
#[derive(Debug, Clone)]
pub struct Quantity {
    pub kind: skyarm_model::Quantity,
    pub name: &'static str,
    pub rows: usize,
    pub cols: usize,
    pub entries: Vec<Id>,
}

impl Derivation {
    pub fn quantity(&self, kind: skyarm_model::Quantity) -> &Quantity {
        // `derive` makes every kind of `Quantity::ALL`, in that order, and c + g apart.
        self.quantities.get(kind as usize).unwrap_or(&self.fused_nonlinear_effects)
    }
}

/// Derives M, c, g, J, Jdot, G_w, p_e and R_e of `model`, and with `with_derivatives` the
/// symbolic parts of the derivative kernels.
pub fn derive(model: &Model, with_derivatives: bool) -> Derivation {
    let ((quantities, fused_nonlinear_effects, derivatives), graph) = with_graph(|| {
        let kin = Kinematics::new(model);
        let (nq, nu) = (model.nq(), model.nu());
        let quantity = |kind: Kind, entries: Vec<Sym>| {
            let (rows, cols) = kind.shape(nq, nu);
            assert_eq!(entries.len(), rows * cols, "{} has {rows} x {cols} entries", kind.name());
            Quantity { kind, name: kind.name(), rows, cols, entries: entries.into_iter().map(|s| s.0).collect() }
        };
        let (jacobian, jacobian_dot) = jacobian::jacobian_and_derivative(&kin);
        let (position, rotation) = jacobian::end_effector_pose(&kin);
        let mut entries = [Some(jacobian), Some(jacobian_dot), Some(position), Some(rotation)];
        let coriolis = fewest_operations(coriolis::coriolis(&kin), newton_euler::coriolis(&kin, model));
        let gravity = gravity::gravity(&kin, model);
        // c + g: the sum of the two (sharing them in `evaluate`) or one recursion with gravity
        // as a base acceleration, whichever a kernel of its own emits in fewer operations.
        let summed: Vec<Sym> = coriolis.iter().zip(&gravity).map(|(c, g)| *c + *g).collect();
        let fused = quantity(Kind::NonlinearEffects, fewest_operations(summed, newton_euler::nonlinear_effects(&kin, model)));
        let (mut coriolis, mut gravity) = (Some(coriolis), Some(gravity));
        let quantities = Kind::ALL
            .map(|kind| {
                let derived = match kind {
                    Kind::MassMatrix => {
                        let by_energy = mass_matrix::mass_matrix(&kin, &mass_matrix::quasi_velocity_mass_matrix(&kin));
                        let by_composites = mass_matrix::mass_matrix(&kin, &composite_inertia::quasi_velocity_mass_matrix(model));
                        fewest_operations(by_energy, by_composites)
                    }
                    Kind::Coriolis => coriolis.take().unwrap_or_default(),
                    Kind::Gravity => gravity.take().unwrap_or_default(),
                    Kind::NonlinearEffects | Kind::InverseDynamicsPosition | Kind::InverseDynamicsVelocity | Kind::AllocationDerivative => {
                        unreachable!("not in evaluate's layout (Quantity::ALL)")
                    }
                    Kind::Jacobian => entries[0].take().unwrap_or_default(),
                    Kind::JacobianDot => entries[1].take().unwrap_or_default(),
                    Kind::Allocation => allocation::allocation(&kin, model),
                    Kind::Position => entries[2].take().unwrap_or_default(),
                    Kind::Rotation => entries[3].take().unwrap_or_default(),
                };
                quantity(kind, derived)
            })
            .to_vec();
        let derivatives = with_derivatives.then(|| {
            let sym = |q: &Quantity| q.entries.iter().map(|&id| Sym(id)).collect::<Vec<_>>();
            let m = sym(&quantities[Kind::MassMatrix as usize]);
            let (dtau_dq, dtau_dqd) = derivatives::rnea_derivatives(&kin, model, &m, &sym(&fused));
            let dgw = derivatives::allocation_derivative(&sym(&quantities[Kind::Allocation as usize]), nu);
            Derivatives {
                dtau_dq: quantity(Kind::InverseDynamicsPosition, dtau_dq),
                dtau_dqd: quantity(Kind::InverseDynamicsVelocity, dtau_dqd),
                allocation: quantity(Kind::AllocationDerivative, dgw),
            }
        });
        (quantities, fused, derivatives)
    });
    Derivation { graph, nq: model.nq(), nu: model.nu(), quantities, fused_nonlinear_effects, derivatives }
}

/// Of two derivations of the same quantity, the one whose emitted code is shorter.
pub(super) fn fewest_operations(a: Vec<Sym>, b: Vec<Sym>) -> Vec<Sym> {
    if operations(&b) < operations(&a) { b } else { a }
}

/// The operations of the code that computes `v`.
pub(super) fn operations(v: &[Sym]) -> f64 {
    graph(|g| crate::stats::after(g, &v.iter().map(|s| s.0).collect::<Vec<_>>()).total())
}

/// `de/dq_k`, sharing work with earlier calls through `memo` (one memo per `k`).
pub(crate) fn partial(e: Sym, k: usize, memo: &mut HashMap<Id, Id>) -> Sym {
    partial_by(e, Node::Coordinate(k as u16), memo)
}

/// `de/dqd_k`, sharing work with earlier calls through `memo` (one memo per `k`).
pub(crate) fn partial_velocity(e: Sym, k: usize, memo: &mut HashMap<Id, Id>) -> Sym {
    partial_by(e, Node::Velocity(k as u16), memo)
}

/// `de/d leaf` for one leaf (every other held constant).
fn partial_by(e: Sym, variable: Node, memo: &mut HashMap<Id, Id>) -> Sym {
    Sym(graph(|g| g.derivative(e.0, &mut |g, leaf| g.constant(if leaf == variable { 1.0 } else { 0.0 }), memo)))
}

/// `de/dt` at zero acceleration: `sum_k de/dq_k qd_k` (velocities held constant).
pub(crate) fn time_derivative(e: Sym, memo: &mut HashMap<Id, Id>) -> Sym {
    Sym(graph(|g| {
        g.derivative(
            e.0,
            &mut |g, leaf| match leaf {
                Node::Coordinate(j) => g.velocity(j as usize),
                _ => g.constant(0.0),
            },
            memo,
        )
    }))
}
