//! The `skyarm` Python bindings over a set of compiled models: `skyarm.Model` (the generated
//! kernels on numpy arrays, or the numeric reference of a spec loaded at run time),
//! `skyarm.load`, `skyarm.check`, `skyarm.SpecError`, `skyarm.Controller` and the
//! experiments. An extension module (the package's `skyarm._native`, or one that
//! `skyarm.compile` builds for one spec) installs its models and calls [`register`]
//! (docs/python.md).
//!
//! Depends on skyarm-model, skyarm-spec, skyarm-controller, skyarm-sim and skyarm-cli; never
//! on the generated kernels (the extension module brings them).

pub mod arrays;
pub mod control;
pub mod derivatives;
pub mod json;
pub mod model;
pub mod reference;
pub mod spec;
pub mod states;
pub mod studies;
pub mod timing;
pub mod transpose;

use pyo3::prelude::*;

/// The package's classes and functions into `module`; the compiled models must be installed
/// first (`skyarm_sim::install_compiled_models!`).
pub fn register(module: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = module.py();
    module.add_class::<model::Model>()?;
    module.add_class::<control::Controller>()?;
    module.add("SpecError", py.get_type::<spec::SpecError>())?;
    module.add("ControlFault", py.get_type::<control::ControlFault>())?;
    module.add_function(wrap_pyfunction!(spec::models, module)?)?;
    module.add_function(wrap_pyfunction!(spec::load, module)?)?;
    module.add_function(wrap_pyfunction!(spec::check, module)?)?;
    module.add_function(wrap_pyfunction!(studies::experiment, module)?)?;
    module.add_function(wrap_pyfunction!(studies::montecarlo, module)?)?;
    module.add_function(wrap_pyfunction!(timing::batched_kernel_time, module)?)?;
    module.add("SKYARM_VERSION", env!("CARGO_PKG_VERSION"))?;
    // Where `skyarm.compile` finds the sources to build a spec's extension against.
    module.add("SOURCE_DIR", concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))?;
    Ok(())
}
