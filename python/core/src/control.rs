//! `skyarm.Controller`: the no_std control law of a compiled model (`skyarm_controller`,
//! through the simulator's `Flight`, the same object the simulator flies), its settings a dict
//! of the scenario file's `controller:` block (docs/simulation.md), one `step` per call.

use std::sync::Mutex;

use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use skyarm_controller::Desired;
use skyarm_sim::{ControllerConfig, Flight, Precision};

use crate::model::{Backend, Model};

pyo3::create_exception!(
    skyarm,
    ControlFault,
    PyRuntimeError,
    "The control law could not compute a command at this state (a non-finite input, a singular M): the message says which."
);

/// A controller of one compiled model.
#[pyclass(module = "skyarm._native")]
pub struct Controller {
    law: Mutex<Box<dyn Flight>>,
    nq: usize,
}

/// A dict's `key` as `N` floats (`None` when absent).
fn floats<const N: usize>(d: &Bound<'_, PyDict>, key: &str, what: &str) -> PyResult<Option<[f64; N]>> {
    let Some(v) = d.get_item(key)? else { return Ok(None) };
    let (values, _) = crate::arrays::values::<f64>(d.py(), key, &v)?;
    <[f64; N]>::try_from(values.as_slice())
        .map(Some)
        .map_err(|_| PyValueError::new_err(format!("{what}[{key:?}]: {N} values, not {}", values.len())))
}

/// The desired end-effector motion from a dict: `position` (3) and `rotation` (3 x 3, rows)
/// required; `velocity`, `acceleration`, `angular_velocity`, `angular_acceleration` zero when
/// absent.
pub fn desired(d: &Bound<'_, PyAny>) -> PyResult<Desired> {
    let d = d.cast::<PyDict>().map_err(|_| PyTypeError::new_err("desired: a dict with position (3) and rotation (3 x 3), optionally velocity, acceleration, angular_velocity, angular_acceleration"))?;
    for key in d.keys() {
        let key: String = key.extract()?;
        if !["position", "rotation", "velocity", "acceleration", "angular_velocity", "angular_acceleration"].contains(&key.as_str()) {
            return Err(PyValueError::new_err(format!("desired: unknown key {key:?}")));
        }
    }
    let required = |v: Option<[f64; 3]>, key: &str| v.ok_or_else(|| PyValueError::new_err(format!("desired: {key:?} is required")));
    let position = required(floats::<3>(d, "position", "desired")?, "position")?;
    let r = floats::<9>(d, "rotation", "desired")?.ok_or_else(|| PyValueError::new_err("desired: \"rotation\" is required"))?;
    let zero = |v: Option<[f64; 3]>| v.unwrap_or([0.0; 3]);
    Ok(Desired {
        position,
        velocity: zero(floats::<3>(d, "velocity", "desired")?),
        acceleration: zero(floats::<3>(d, "acceleration", "desired")?),
        rotation: [[r[0], r[1], r[2]], [r[3], r[4], r[5]], [r[6], r[7], r[8]]],
        angular_velocity: zero(floats::<3>(d, "angular_velocity", "desired")?),
        angular_acceleration: zero(floats::<3>(d, "angular_acceleration", "desired")?),
    })
}

/// Settings from the `controller:` block's form (a dict here), checked as a scenario's are.
pub fn config(py: Python<'_>, settings: Option<&Bound<'_, PyAny>>) -> PyResult<ControllerConfig> {
    let Some(settings) = settings.filter(|s| !s.is_none()) else { return Ok(ControllerConfig::default()) };
    let text = crate::json::to_json(py, settings)?;
    let config: ControllerConfig = serde_json::from_str(&text).map_err(|e| PyValueError::new_err(format!("settings: {e}")))?;
    config.validate().map_err(|e| PyValueError::new_err(format!("settings: {e}")))?;
    Ok(config)
}

impl Controller {
    fn law(&self) -> PyResult<std::sync::MutexGuard<'_, Box<dyn Flight>>> {
        self.law.lock().map_err(|_| PyRuntimeError::new_err("controller poisoned by an earlier panic"))
    }

    /// One state's coordinates: shape `(nq,)`.
    fn state(&self, py: Python<'_>, what: &str, x: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
        let (values, shape) = crate::arrays::values::<f64>(py, what, x)?;
        if shape != [self.nq] {
            return Err(PyValueError::new_err(format!("{what}: shape ({},), not {}", self.nq, crate::arrays::shape_text(&shape))));
        }
        Ok(values)
    }
}

#[pymethods]
impl Controller {
    /// The controller of compiled model `model` with its default settings, changed by
    /// `settings` (the scenario file's `controller:` block as a dict); `dtype=numpy.float32`
    /// for the f32 law on the f32 kernels (what a Cortex-M4F runs).
    #[new]
    #[pyo3(signature = (model, settings = None, *, dtype = None))]
    fn new(py: Python<'_>, model: &Model, settings: Option<&Bound<'_, PyAny>>, dtype: Option<&Bound<'_, PyAny>>) -> PyResult<Controller> {
        let Backend::Compiled(entry) = &model.backend else {
            return Err(PyTypeError::new_err(
                "Controller: the control law runs on generated kernels; this model was loaded by skyarm.load (the reference): skyarm.compile(path) builds its kernels",
            ));
        };
        let precision = match crate::arrays::precision(py, dtype, &[])? {
            crate::arrays::Precision::F64 => Precision::F64,
            crate::arrays::Precision::F32 => Precision::F32,
        };
        let mut law = entry.controller(precision);
        let mut s = *law.settings();
        config(py, settings)?.apply(&mut s, model.spec.rotor_reach());
        law.set_settings(s);
        Ok(Controller { law: Mutex::new(law), nq: model.nq() })
    }

    /// One control step at the measured state `measurement = {"q": (nq,), "qd": (nq,)}`
    /// towards `desired`; returns the rotor inputs `u` (squared speeds), the joint torques and
    /// the step's report. Raises `skyarm.ControlFault` where the law cannot compute one.
    fn step<'py>(&self, py: Python<'py>, measurement: &Bound<'py, PyAny>, desired: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        let m = measurement.cast::<PyDict>().map_err(|_| PyTypeError::new_err("measurement: a dict with q and qd (nq each)"))?;
        let state = |key: &str| -> PyResult<Vec<f64>> {
            let v = m.get_item(key)?.ok_or_else(|| PyValueError::new_err(format!("measurement: {key:?} is required")))?;
            self.state(py, &format!("measurement[{key:?}]"), &v)
        };
        let (q, qd) = (state("q")?, state("qd")?);
        let desired = self::desired(desired)?;
        let command = { self.law()?.step(&q, &qd, &desired).map_err(|e| ControlFault::new_err(e.to_string()))? };
        let d = PyDict::new(py);
        d.set_item("rotors", numpy::PyArray1::from_vec(py, command.rotors))?;
        d.set_item("joints", numpy::PyArray1::from_vec(py, command.joints))?;
        d.set_item("clamped", command.clamped)?;
        d.set_item("lead_clamped", command.lead_clamped)?;
        d.set_item("bounded", command.bounded)?;
        d.set_item("unallocated", numpy::PyArray1::from_vec(py, command.unallocated.to_vec()))?;
        d.set_item("position_error", command.position_error)?;
        d.set_item("orientation_error", command.orientation_error)?;
        d.set_item("sigma_min", command.sigma_min)?;
        d.set_item("damping", command.damping)?;
        d.set_item("clearance", command.clearance)?;
        d.set_item("barrier_saturated", command.barrier_saturated)?;
        d.set_item("near_singularity", command.near_singularity)?;
        Ok(d)
    }

    /// The end-effector pose `(p_e, R_e)` by the law's own kernels.
    fn end_effector<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let q = self.state(py, "q", q)?;
        let (p, r) = self.law()?.end_effector(&q);
        let r: Vec<f64> = r.iter().flatten().copied().collect();
        crate::arrays::tuple(py, vec![crate::arrays::array(py, p.to_vec(), None, &[3])?, crate::arrays::array(py, r, None, &[3, 3])?])
    }

    /// The disturbance estimate (generalized acceleration, nq) the law carries.
    #[getter]
    fn disturbance(&self) -> PyResult<Vec<f64>> {
        Ok(self.law()?.disturbance())
    }

    /// The base's centre of mass the law uses (m in R; estimated in flight when on).
    #[getter]
    fn base_com(&self) -> PyResult<[f64; 3]> {
        Ok(self.law()?.base_com())
    }

    /// "float64" or "float32".
    #[getter]
    fn dtype(&self) -> PyResult<&'static str> {
        let law = self.law()?;
        Ok(if law.precision() == Precision::F32 { "float32" } else { "float64" })
    }
}
