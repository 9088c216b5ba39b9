//! The skyarm model spec (docs/spec.md): the YAML schema, validation with located errors, the
//! validated [`Model`], and the numeric rigid-body reference every generated kernel is
//! checked against.
//!
//! Depends on no skyarm crate (serde, serde-saphyr, roxmltree): every other desktop crate
//! starts here.

// `!(x > 0.0)` is how these checks refuse NaN along with the non-positive numbers.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod assemble;
pub mod error;
pub mod export;
pub mod indentation;
pub mod linalg;
pub mod model;
pub mod raw;
pub mod reference;
pub mod sample;
pub mod source;
pub mod urdf;
mod validate;

pub use error::{SpecError, SpecErrors};
pub use model::{Joint, JointKind, Model, Rotor};
pub use source::{MAX_FILE_BYTES, fnv1a};
pub use validate::{RESERVED_NAMES, allocation_singular_values, load, parse_compiled, parse_str};
