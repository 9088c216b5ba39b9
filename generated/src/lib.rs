//! Closed-form kernels of every model spec, generated at build time by `skyarm-codegen`
//! (see `build.rs`). Each model is a module named after its spec, with `f64` and `f32`
//! submodules of straight-line functions on fixed-size arrays: `mass_matrix`, `coriolis`,
//! `gravity`, `jacobian`, `jacobian_dot`, `allocation`, `end_effector` and the all-in-one
//! `evaluate`. No std, no heap, no panics in the kernels.
//!
//! Each module's `Model` implements [`skyarm_model::Robot`] (sizes, the spec's text, the
//! constants a controller reads) and [`skyarm_model::Kernels`] in both precisions. [`MODELS`]
//! lists the compiled models for run-time selection by name, with adapters on slices in the
//! flat layout of [`Layout`]; [`visit`] hands a model's type to generic code.
//!
//! Depends on skyarm-model (and libm) at run time, on skyarm-spec and skyarm-codegen at build
//! time only.

#![no_std]

include!("models_crate.rs");
