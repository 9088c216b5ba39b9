//! skyarm's code generator: a small symbolic engine (expr.rs, sym.rs), the closed-form
//! derivations of every model quantity (derive/), operation counts (stats.rs) and Rust
//! emission (emit.rs).

pub mod derive;
pub mod expr;
pub mod sym;

pub use derive::{Derivation, derive};
