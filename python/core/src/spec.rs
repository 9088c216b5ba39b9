//! Specs from Python: the compiled models by name, a spec loaded at run time (evaluated by
//! the reference), `check`'s summary as a dict, and the spec's located errors as
//! `skyarm.SpecError` (`file`, `line`, `field`; the rustc-style text as the message).

use pyo3::exceptions::{PyKeyError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use skyarm_spec::{JointKind, SpecErrors};

use crate::model::{Backend, Model};
use crate::reference::ReferenceModel;

pyo3::create_exception!(
    skyarm,
    SpecError,
    PyValueError,
    "A spec that does not validate: `file`, `line` (1-based, 0 for the whole file) and `field` (dotted path) of its first fault; the message lists every fault with its source line."
);

/// `errors` as a `SpecError` located at its first fault.
pub fn spec_error(py: Python<'_>, errors: &SpecErrors) -> PyErr {
    let err = SpecError::new_err(errors.to_string());
    let first = errors.first();
    let value = err.value(py);
    let located = value
        .setattr("file", &first.file)
        .and(value.setattr("line", first.line))
        .and(value.setattr("column", first.column))
        .and(value.setattr("field", &first.field))
        .and(value.setattr("errors", errors.0.len()));
    match located {
        Ok(()) => err,
        Err(e) => e,
    }
}

/// A spec file (YAML, or a spec that refers to a URDF) validated.
pub fn read(py: Python<'_>, path: &str) -> PyResult<skyarm_spec::Model> {
    skyarm_spec::load(std::path::Path::new(path)).map_err(|e| spec_error(py, &e))
}

/// The spec at `path` as a model evaluated by the numeric reference (f64).
#[pyfunction]
pub fn load(py: Python<'_>, path: &str) -> PyResult<Model> {
    let spec = read(py, path)?;
    Ok(Model { backend: Backend::Reference(Box::new(ReferenceModel::new(&spec))), spec })
}

/// The compiled models' names.
#[pyfunction]
pub fn models() -> Vec<&'static str> {
    skyarm_sim::registry::all().iter().map(|m| m.info().name).collect()
}

/// `skyarm check`'s summary of the spec at `path`, as a dict.
#[pyfunction]
pub fn check<'py>(py: Python<'py>, path: &str) -> PyResult<Bound<'py, PyAny>> {
    let spec = read(py, path)?;
    let facts = skyarm_cli::check::facts(&spec);
    crate::json::to_python(py, &facts)
}

#[pymethods]
impl Model {
    /// The compiled model `name` (`skyarm.models()` lists them).
    #[new]
    fn new(name: &str) -> PyResult<Model> {
        let entry = skyarm_sim::registry::find(name).map_err(PyKeyError::new_err)?;
        Ok(Model::of_compiled(entry))
    }

    #[getter]
    fn name(&self) -> &str {
        &self.spec.name
    }

    /// Generalized coordinates: 6 for the base (x, y, z, phi, theta, psi), one per joint.
    #[getter(nq)]
    fn py_nq(&self) -> usize {
        self.nq()
    }

    /// Rotors (inputs `u`, squared speeds).
    #[getter(nu)]
    fn py_nu(&self) -> usize {
        self.nu()
    }

    /// The arm's joints' names, in coordinate order (after the base's six).
    #[getter]
    fn joints(&self) -> Vec<String> {
        self.spec.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// The spec's text.
    #[getter]
    fn spec(&self) -> &str {
        &self.spec.text
    }

    /// FNV-1a hash of the spec (and the URDF it refers to), as the generated `SPEC_HASH`.
    #[getter]
    fn spec_hash(&self) -> u64 {
        self.spec.hash
    }

    /// True for generated kernels, False for the numeric reference of `skyarm.load`.
    #[getter(compiled)]
    fn is_compiled(&self) -> bool {
        matches!(self.backend, Backend::Compiled(_))
    }

    /// Whether the derivative kernels exist (always for the reference).
    #[getter]
    fn has_derivatives(&self) -> bool {
        self.info().is_none_or(|info| info.derivatives_f64.is_some())
    }

    /// The spec's numbers a controller reads, SI units, frames of docs/spec.md.
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        parameters(py, &self.spec)
    }

    fn __repr__(&self) -> String {
        let kind = if self.is_compiled() { "compiled" } else { "reference" };
        format!("skyarm.Model({:?}, nq={}, nu={}, {kind})", self.spec.name, self.nq(), self.nu())
    }
}

/// [`skyarm_model::Parameters`] of a spec, as a dict (lists for vectors and matrices).
fn parameters<'py>(py: Python<'py>, m: &skyarm_spec::Model) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("gravity", m.gravity.0.to_vec())?;
    d.set_item("base_mass", m.base_mass)?;
    d.set_item("base_com", m.base_com.0.to_vec())?;
    d.set_item("base_inertia", m.base_inertia.0.iter().map(|r| r.to_vec()).collect::<Vec<_>>())?;
    d.set_item("total_mass", m.total_mass())?;
    d.set_item("damping", m.damping())?;
    let limits = PyList::empty(py);
    for _ in 0..6 {
        limits.append(py.None())?;
    }
    for j in &m.joints {
        limits.append(j.limits.map(|l| l.to_vec()))?;
    }
    d.set_item("limits", limits)?;
    d.set_item(
        "joint_kinds",
        m.joints.iter().map(|j| if j.kind == JointKind::Revolute { "revolute" } else { "prismatic" }).collect::<Vec<_>>(),
    )?;
    d.set_item("link_masses", m.joints.iter().map(|j| j.mass).collect::<Vec<_>>())?;
    d.set_item("k_f", m.k_f)?;
    d.set_item("k_d", m.k_d)?;
    d.set_item("u_min", m.u_min)?;
    d.set_item("u_max", m.u_max)?;
    d.set_item("rotor_positions", m.rotors.iter().map(|r| r.position.0.to_vec()).collect::<Vec<_>>())?;
    d.set_item("rotor_axes", m.rotors.iter().map(|r| r.axis.0.to_vec()).collect::<Vec<_>>())?;
    d.set_item("rotor_spins", m.rotors.iter().map(|r| r.spin).collect::<Vec<_>>())?;
    Ok(d)
}
