//! The skyarm model spec (SPEC.md): the YAML schema, validation with located errors, the
//! validated [`Model`], and the numeric rigid-body reference every generated kernel is
//! checked against.

pub mod error;
pub mod linalg;
pub mod model;
pub mod raw;
pub mod reference;
mod validate;

pub use error::{SpecError, SpecErrors};
pub use model::{Joint, JointKind, Model, Rotor};
pub use validate::{allocation_singular_values, fnv1a, load, parse_str};
