//! The derivative kernels on numpy arrays (docs/spec.md, "Derivatives"):
//! `rnea_derivatives(q, qd, qdd)` -> `dtau_dq`, `dtau_dqd`;
//! `forward_dynamics_derivatives(q, qd, w)` -> `qdd`, `dqdd_dq`, `dqdd_dqd`, `dqdd_dw`;
//! `linearize(q, qd, w)` -> `A`, `B` of `xdot = [qd; qdd]`, `w = [u; tau_m]`.
//! The generated kernels where the spec asks for them (`kernels: {derivatives: true}`), the
//! reference's dual-number derivatives for a spec loaded at run time; per state in Rust.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use skyarm_model::registry::{DerivativeKernel, DerivativeKernels};

use crate::arrays::{self, Precision};
use crate::model::{Backend, Model};

/// Which derivative kernel, its outputs' names and shapes (row-major, one after the other).
#[derive(Clone, Copy)]
enum Which {
    Rnea,
    ForwardDynamics,
    Linearize,
}

impl Which {
    fn outputs(self, nq: usize, nw: usize) -> Vec<(&'static str, Vec<usize>)> {
        match self {
            Which::Rnea => vec![("dtau_dq", vec![nq, nq]), ("dtau_dqd", vec![nq, nq])],
            Which::ForwardDynamics => {
                vec![("qdd", vec![nq]), ("dqdd_dq", vec![nq, nq]), ("dqdd_dqd", vec![nq, nq]), ("dqdd_dw", vec![nq, nw])]
            }
            Which::Linearize => vec![("A", vec![2 * nq, 2 * nq]), ("B", vec![2 * nq, nw])],
        }
    }

    fn third(self) -> &'static str {
        if matches!(self, Which::Rnea) { "qdd" } else { "w" }
    }

    fn kernel<T>(self, k: &DerivativeKernels<T>) -> DerivativeKernel<T> {
        match self {
            Which::Rnea => k.rnea_derivatives,
            Which::ForwardDynamics => k.forward_dynamics_derivatives,
            Which::Linearize => k.linearize,
        }
    }
}

#[pymethods]
impl Model {
    /// `dtau/dq` and `dtau/dqd` of `tau = M qdd + c + g + D qd` at `(q, qd, qdd)`.
    #[pyo3(signature = (q, qd, qdd, *, dtype = None))]
    fn rnea_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        dtype: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        self.derivatives(py, Which::Rnea, [q, qd, qdd], dtype)
    }

    /// `qdd = M^-1 (B w - c - g - D qd)` and its partials at `(q, qd, w)`.
    #[pyo3(signature = (q, qd, w, *, dtype = None))]
    fn forward_dynamics_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        w: &Bound<'py, PyAny>,
        dtype: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        self.derivatives(py, Which::ForwardDynamics, [q, qd, w], dtype)
    }

    /// `A = df/dx`, `B = df/dw` of `xdot = f(x, w) = [qd; qdd]` at `(q, qd, w)`.
    #[pyo3(signature = (q, qd, w, *, dtype = None))]
    fn linearize<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        w: &Bound<'py, PyAny>,
        dtype: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        self.derivatives(py, Which::Linearize, [q, qd, w], dtype)
    }
}

impl Model {
    fn nw(&self) -> usize {
        self.nu() + self.nq() - 6
    }

    fn derivatives<'py>(
        &self,
        py: Python<'py>,
        which: Which,
        inputs: [&Bound<'py, PyAny>; 3],
        dtype: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let precision = arrays::precision(py, dtype, &inputs)?;
        if let Some(info) = self.info()
            && info.derivatives_f64.is_none()
        {
            return Err(PyValueError::new_err(format!(
                "model {} was compiled without derivative kernels: add `kernels: {{derivatives: true}}` to its spec (or skyarm.load it for the reference's)",
                info.name
            )));
        }
        match precision {
            Precision::F64 => self.derivatives_in::<f64>(py, which, inputs, |info| info.derivatives_f64),
            Precision::F32 if matches!(self.backend, Backend::Reference(_)) => Err(PyValueError::new_err(
                "dtype=float32: a model loaded from a spec is evaluated by the numeric reference, in float64 only",
            )),
            Precision::F32 => self.derivatives_in::<f32>(py, which, inputs, |info| info.derivatives_f32),
        }
    }

    fn derivatives_in<'py, T: arrays::Real>(
        &self,
        py: Python<'py>,
        which: Which,
        inputs: [&Bound<'py, PyAny>; 3],
        kernels: fn(&skyarm_model::registry::ModelInfo) -> Option<DerivativeKernels<T>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (nq, nw) = (self.nq(), self.nw());
        let names = ["q", "qd", which.third()];
        let lengths = [nq, nq, if matches!(which, Which::Rnea) { nq } else { nw }];
        let named: Vec<_> = (0..3).map(|i| (names[i], lengths[i], inputs[i])).collect();
        let (views, batch) = arrays::inputs::<T>(py, &named)?;
        let slices = arrays::slices(&views)?;
        let outputs = which.outputs(nq, nw);
        let entries: usize = outputs.iter().map(|(_, d)| d.iter().product::<usize>()).sum();
        let states = batch.unwrap_or(1);
        let mut out = vec![T::default(); states * entries];
        let state = |i: usize, s: usize| &slices[i][s * lengths[i]..(s + 1) * lengths[i]];
        let result: Result<(), String> = match &self.backend {
            Backend::Compiled(entry) => {
                let k = which.kernel(&kernels(entry.info()).expect("checked above"));
                py.detach(|| {
                    out.chunks_exact_mut(entries)
                        .enumerate()
                        .try_for_each(|(s, o)| k(state(0, s), state(1, s), state(2, s), o).map_err(|e| format!("state {s}: {e}")))
                })
            }
            Backend::Reference(reference) => {
                let mut r = reference.lock()?;
                let wide = |i: usize, s: usize| -> Vec<f64> { state(i, s).iter().map(|&x| x.into()).collect() };
                out.chunks_exact_mut(entries).enumerate().try_for_each(|(s, o)| {
                    let (q, qd, third) = (wide(0, s), wide(1, s), wide(2, s));
                    let parts: Vec<Vec<f64>> = match which {
                        Which::Rnea => {
                            let d = r.inverse_dynamics_derivatives(&q, &qd, &third);
                            vec![d.dtau_dq, d.dtau_dqd]
                        }
                        Which::ForwardDynamics => {
                            let d = r.forward_dynamics_derivatives(&q, &qd, &third).map_err(|e| format!("state {s}: {e}"))?;
                            vec![d.qdd, d.dqdd_dq, d.dqdd_dqd, d.dqdd_dw]
                        }
                        Which::Linearize => {
                            let d = r.linearize(&q, &qd, &third).map_err(|e| format!("state {s}: {e}"))?;
                            vec![d.a, d.b]
                        }
                    };
                    for (o, x) in o.iter_mut().zip(parts.concat()) {
                        *o = T::narrow(x);
                    }
                    Ok(())
                })
            }
        };
        result.map_err(PyValueError::new_err)?;
        let d = PyDict::new(py);
        let dims: Vec<Vec<usize>> = outputs.iter().map(|(_, dims)| dims.clone()).collect();
        for ((name, _), part) in outputs.iter().zip(arrays::split(py, &out, batch, &dims)?) {
            d.set_item(*name, part)?;
        }
        Ok(d)
    }
}
