//! `skyarm._native`: the Python package's extension module with every compiled model of
//! skyarm-generated (model-spec/models/, or `$SKYARM_MODELS`, at build time) and the study
//! models (skyarm_cli::study_models), bound by skyarm-python-core (docs/python.md).

use pyo3::prelude::*;

#[pymodule]
fn _native(module: &Bound<'_, PyModule>) -> PyResult<()> {
    skyarm_sim::install_compiled_models!(skyarm_generated, extra: skyarm_cli::study_models());
    skyarm_python_core::register(module)
}
