//! What `skyarm bench` times, and each timed kernel on slices with its output length: one
//! list for the single-state figures (`bench.rs`) and the batched ones (`batched.rs`).

use serde::Serialize;
use skyarm_model::registry::{DerivativeKernel, DerivativeKernels, FlatKernel, ModelInfo, SliceKernels};

/// What the bench times, in the order of the report.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Timed {
    MassMatrix,
    Coriolis,
    Gravity,
    NonlinearEffects,
    Jacobian,
    JacobianDot,
    Allocation,
    All,
    RneaDerivatives,
    ForwardDynamicsDerivatives,
    Linearize,
}

/// The derivative kernels, timed where the model has them.
pub(crate) const DERIVATIVES: [Timed; 3] = [Timed::RneaDerivatives, Timed::ForwardDynamicsDerivatives, Timed::Linearize];

pub(crate) const QUANTITIES: [Timed; 8] = [
    Timed::MassMatrix,
    Timed::Coriolis,
    Timed::Gravity,
    Timed::NonlinearEffects,
    Timed::Jacobian,
    Timed::JacobianDot,
    Timed::Allocation,
    Timed::All,
];

/// The flat kernel of `quantity` and its output length.
pub(crate) fn kernel<T>(k: &SliceKernels<T>, info: &ModelInfo, quantity: Timed) -> (FlatKernel<T>, usize) {
    let layout = info.layout();
    match quantity {
        Timed::MassMatrix => (k.mass_matrix, layout.mass_matrix().len()),
        Timed::Coriolis => (k.coriolis, layout.coriolis().len()),
        Timed::Gravity => (k.gravity, layout.gravity().len()),
        Timed::NonlinearEffects => (k.nonlinear_effects, layout.coriolis().len()),
        Timed::Jacobian => (k.jacobian, layout.jacobian().len()),
        Timed::JacobianDot => (k.jacobian_dot, layout.jacobian_dot().len()),
        Timed::Allocation => (k.allocation, layout.allocation().len()),
        Timed::All => (k.evaluate, layout.len()),
        Timed::RneaDerivatives | Timed::ForwardDynamicsDerivatives | Timed::Linearize => {
            unreachable!("a derivative kernel is not a slice kernel of evaluate's family")
        }
    }
}

/// The derivative kernel of `quantity` on slices and its output length.
pub(crate) fn derivative_kernel<T>(k: &DerivativeKernels<T>, info: &ModelInfo, quantity: Timed) -> (DerivativeKernel<T>, usize) {
    let (nq, nw) = (info.nq, info.nu + info.nq - 6);
    match quantity {
        Timed::RneaDerivatives => (k.rnea_derivatives, 2 * nq * nq),
        Timed::ForwardDynamicsDerivatives => (k.forward_dynamics_derivatives, nq * (1 + 2 * nq + nw)),
        Timed::Linearize => (k.linearize, 2 * nq * (2 * nq + nw)),
        _ => unreachable!("not a derivative kernel"),
    }
}

/// Nanoseconds per call of each quantity.
#[derive(Clone, Debug, Default, Serialize)]
#[allow(non_snake_case)]
pub struct Times {
    pub M: f64,
    pub c: f64,
    pub g: f64,
    /// `c + g` in one call (the reference: RNEA at `qdd = 0`).
    pub nle: f64,
    pub J: f64,
    pub Jdot: f64,
    pub Gw: f64,
    pub all: f64,
    /// The derivative kernels (README, "Linearization for MPC"); null for a model whose
    /// spec does not ask for them.
    pub rnea_derivatives: Option<f64>,
    pub forward_dynamics_derivatives: Option<f64>,
    pub linearize: Option<f64>,
}

impl Times {
    pub(crate) fn set(&mut self, quantity: Timed, value: f64) {
        let field = match quantity {
            Timed::MassMatrix => &mut self.M,
            Timed::Coriolis => &mut self.c,
            Timed::Gravity => &mut self.g,
            Timed::NonlinearEffects => &mut self.nle,
            Timed::Jacobian => &mut self.J,
            Timed::JacobianDot => &mut self.Jdot,
            Timed::Allocation => &mut self.Gw,
            Timed::All => &mut self.all,
            Timed::RneaDerivatives => return self.rnea_derivatives = Some(value),
            Timed::ForwardDynamicsDerivatives => return self.forward_dynamics_derivatives = Some(value),
            Timed::Linearize => return self.linearize = Some(value),
        };
        *field = value;
    }
}
