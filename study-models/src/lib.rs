//! Closed-form kernels of the models the robustness studies fly on top of the shipped ones
//! (`model-spec/study/`: a spec written as a new user would and random specs nobody tuned
//! the controller on; docs/simulation.md). The same generator and layout as
//! `skyarm-generated`, in a crate of its own so that editing a spec of `model-spec/models/`
//! recompiles only that crate. Only the `skyarm` binary links it.
//!
//! Depends on skyarm-model at run time, on skyarm-spec and skyarm-codegen at build time only.

#![no_std]

include!("../../generated/src/models_crate.rs");
