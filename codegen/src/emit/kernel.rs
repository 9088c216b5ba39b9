//! The kernels a model's module has: one per row of the kernel table
//! (`skyarm_model::kernel_table::KERNELS`), its outputs taken from the derivation, and the
//! derivative kernels' symbolic parts where the spec asks for them.

use proc_macro2::TokenStream;
use quote::quote;
use skyarm_model::kernel_table::{KERNELS, Output};

use crate::derive::{Derivation, Quantity};

/// What a kernel reads.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(super) enum Inputs {
    /// `q` only.
    Position,
    /// `q` and `qd`.
    State,
    /// `eta = [phi, theta, psi]` only (the allocation matrix).
    Attitude,
    /// `q`, `qd` and `qdd` (the inverse dynamics' derivatives).
    Accelerated,
}

impl Inputs {
    /// From a kernel table row's argument names.
    fn of(names: &[&str]) -> Inputs {
        match names {
            ["q"] => Inputs::Position,
            ["q", "qd"] => Inputs::State,
            ["eta"] => Inputs::Attitude,
            ["q", "qd", "qdd"] => Inputs::Accelerated,
            other => panic!("the kernel table has inputs {other:?}, which the emitter does not know"),
        }
    }

    /// A single-state kernel's parameters.
    pub fn params(self) -> TokenStream {
        match self {
            Inputs::Position => quote!(q: &[Real; NQ]),
            Inputs::State => quote!(q: &[Real; NQ], qd: &[Real; NQ]),
            Inputs::Attitude => quote!(eta: &[Real; 3]),
            Inputs::Accelerated => quote!(q: &[Real; NQ], qd: &[Real; NQ], qdd: &[Real; NQ]),
        }
    }

    /// The same as arguments.
    pub fn args(self) -> TokenStream {
        match self {
            Inputs::Position => quote!(q),
            Inputs::State => quote!(q, qd),
            Inputs::Attitude => quote!(eta),
            Inputs::Accelerated => quote!(q, qd, qdd),
        }
    }
}

/// How a kernel returns its outputs.
#[derive(Clone)]
pub(super) enum Shape {
    /// A kernel table output.
    Table(Output),
    /// A struct whose fields are named as the quantities (the derivative kernels').
    Aggregate(TokenStream),
}

pub(super) struct Kernel<'a> {
    pub name: &'a str,
    pub doc: &'a str,
    pub inputs: Inputs,
    pub outputs: Vec<&'a Quantity>,
    pub shape: Shape,
    /// Whether the module's `batched` has it.
    pub batched: bool,
}

/// Every kernel of `derivation`'s module: the table's rows, then the derivative kernels'
/// closed-form parts when it has them.
pub(super) fn kernels(derivation: &Derivation) -> Vec<Kernel<'_>> {
    let mut kernels: Vec<Kernel> = KERNELS
        .iter()
        .map(|row| Kernel {
            name: row.name,
            doc: row.doc,
            inputs: Inputs::of(&row.inputs.iter().map(|(name, _)| *name).collect::<Vec<_>>()),
            outputs: row.quantities.iter().map(|&kind| derivation.quantity(kind)).collect(),
            shape: Shape::Table(row.output),
            batched: row.batched,
        })
        .collect();
    if let Some(d) = &derivation.derivatives {
        kernels.push(Kernel {
            name: "rnea_derivatives",
            doc: "The partials of the inverse dynamics `tau = M(q) qdd + c(q, qd) + g(q) + D qd` at `(q, qd, qdd)`: `dtau_dq[i][k] = d tau_i / d q_k`, `dtau_dqd[i][k] = d tau_i / d qd_k` (docs/spec.md, \"Derivatives\").",
            inputs: Inputs::Accelerated,
            outputs: vec![&d.dtau_dq, &d.dtau_dqd],
            shape: Shape::Aggregate(quote!(::skyarm_model::derivatives::InverseDynamicsDerivatives)),
            batched: false,
        });
        kernels.push(Kernel {
            name: "allocation_derivative",
            doc: "`dG_w / d eta_j` for `j = phi, theta, psi`, stacked: row `6 j + r` is row `r` of `dG_w / d eta_j`.",
            inputs: Inputs::Attitude,
            outputs: vec![&d.allocation],
            shape: Shape::Table(Output::Matrix(skyarm_model::kernel_table::Dim::Fixed(18), skyarm_model::kernel_table::Dim::Nu)),
            batched: false,
        });
    }
    kernels
}
