//! Plain data between Rust and Python through JSON (`json.loads` / `json.dumps`): summaries,
//! metrics and settings are small, and their serde forms are the CLI's files, key for key.

use pyo3::prelude::*;

/// A serde value as the Python object `json.loads` makes of it.
pub fn to_python<'py, T: serde::Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// A Python object (dicts, lists, numbers, strings; numpy arrays and scalars through their
/// `tolist()`) as JSON text.
pub fn to_json(py: Python<'_>, value: &Bound<'_, PyAny>) -> PyResult<String> {
    let default = py.eval(c"lambda o: o.tolist()", None, None)?;
    let kwargs = pyo3::types::PyDict::new(py);
    kwargs.set_item("default", default)?;
    py.import("json")?.call_method("dumps", (value,), Some(&kwargs))?.extract()
}
