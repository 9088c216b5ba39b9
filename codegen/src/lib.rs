//! skyarm's code generator: a small symbolic engine (expr.rs, sym.rs), the closed-form
//! derivations of every model quantity (derive/), operation counts (stats.rs) and Rust
//! emission (emit/, from the kernel table of `skyarm_model::kernel_table`). Std; depends on
//! skyarm-spec (the validated model) and skyarm-model (the quantity and kernel lists) only.

pub mod derive;
pub mod emit;
pub mod expr;
pub mod stats;
pub mod sym;

pub use derive::{Derivation, derive};
pub use emit::{EmitOptions, emit_module};

/// A generated module and what it took.
#[derive(Debug, Clone)]
pub struct Generated {
    pub source: String,
    pub derivation: Derivation,
    /// Wall-clock time of derivation plus emission.
    pub seconds: f64,
}

/// Derives and emits the module of `model` (with the derivative kernels when its spec asks,
/// `kernels: {derivatives: true}`).
pub fn generate(model: &skyarm_spec::Model, options: EmitOptions) -> Generated {
    let start = std::time::Instant::now();
    let derivation = derive(model, model.derivative_kernels);
    let source = emit_module(model, &derivation, options);
    Generated { source, derivation, seconds: start.elapsed().as_secs_f64() }
}
