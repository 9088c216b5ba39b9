//! numpy arrays in and out: an input becomes one state (shape `(n,)`) or a batch (shape
//! `(N, n)`) of one precision, copied only when it is not already a C-contiguous array of
//! that dtype; outputs are fresh arrays of the kernel's shape with the batch axis first.

use numpy::{Element, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple};

/// A precision of the kernels as numpy sees it; the reference computes in f64 and is
/// narrowed only where a caller asks for f32 (never: the bindings refuse f32 there).
pub trait Real: Element + Copy + Default + Send + Sync + Into<f64> + 'static {
    fn narrow(x: f64) -> Self;
}

impl Real for f64 {
    fn narrow(x: f64) -> f64 {
        x
    }
}

impl Real for f32 {
    fn narrow(x: f64) -> f32 {
        x as f32
    }
}

/// The precision a call computes in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    F64,
    F32,
}

/// The precision `dtype` names (`numpy.float64`, `"float32"`, a `numpy.dtype`), or, when it
/// is `None`, f32 when every input is already a float32 array and f64 otherwise.
pub fn precision(py: Python<'_>, dtype: Option<&Bound<'_, PyAny>>, inputs: &[&Bound<'_, PyAny>]) -> PyResult<Precision> {
    let Some(dtype) = dtype.filter(|d| !d.is_none()) else {
        let all_f32 = !inputs.is_empty()
            && inputs.iter().all(|x| x.cast::<PyUntypedArray>().is_ok_and(|a| a.dtype().is_equiv_to(&numpy::dtype::<f32>(py))));
        return Ok(if all_f32 { Precision::F32 } else { Precision::F64 });
    };
    let named = numpy(py)?.call_method1("dtype", (dtype,)).map_err(|_| PyTypeError::new_err(format!("dtype: not a dtype: {dtype}")))?;
    let name: String = named.getattr("name")?.extract()?;
    match name.as_str() {
        "float64" => Ok(Precision::F64),
        "float32" => Ok(Precision::F32),
        other => Err(PyValueError::new_err(format!("dtype: the kernels compute in float64 or float32, not {other}"))),
    }
}

/// The `numpy` module, imported once.
pub fn numpy(py: Python<'_>) -> PyResult<&Bound<'_, PyModule>> {
    static NUMPY: PyOnceLock<Py<PyModule>> = PyOnceLock::new();
    NUMPY.get_or_try_init(py, || py.import("numpy").map(Bound::unbind)).map(|m| m.bind(py))
}

/// An input as a C-contiguous array of `T`: itself when it is one, else a copy
/// (`numpy.ascontiguousarray`); a complex array is refused rather than silently cut to its
/// real part.
pub fn contiguous<'py, T: Element>(py: Python<'py>, name: &str, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    if x.is_none() {
        return Err(PyTypeError::new_err(format!("{name}: an array of numbers is needed, not None")));
    }
    if let Ok(a) = x.cast::<PyArrayDyn<T>>()
        && a.is_c_contiguous()
    {
        return Ok(a.clone());
    }
    if let Ok(a) = x.cast::<PyUntypedArray>() {
        let kind: String = a.dtype().getattr("kind")?.extract()?;
        if !matches!(kind.as_str(), "f" | "i" | "u" | "b") {
            return Err(PyTypeError::new_err(format!("{name}: an array of real numbers is needed, not of dtype {}", a.dtype())));
        }
    }
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", numpy::dtype::<T>(py))?;
    let copied = numpy(py)?.call_method("ascontiguousarray", (x,), Some(&kwargs)).map_err(|e| {
        let kind = if e.is_instance_of::<PyTypeError>(py) { "TypeError" } else { "ValueError" };
        let message = format!("{name}: not an array of numbers ({})", e.value(py));
        if kind == "TypeError" { PyTypeError::new_err(message) } else { PyValueError::new_err(message) }
    })?;
    Ok(copied.cast_into::<PyArrayDyn<T>>()?)
}

/// The inputs `(name, length of one state, value)` as C-contiguous arrays of `T`, borrowed
/// for reading, and how many states they hold ([`batch_size`]).
pub fn inputs<'py, T: Element>(
    py: Python<'py>,
    named: &[(&str, usize, &Bound<'py, PyAny>)],
) -> PyResult<(Vec<PyReadonlyArrayDyn<'py, T>>, Option<usize>)> {
    let arrays: Vec<_> = named.iter().map(|&(name, _, x)| contiguous::<T>(py, name, x)).collect::<PyResult<_>>()?;
    let shapes: Vec<Vec<usize>> = arrays.iter().map(|a| a.shape().to_vec()).collect();
    let described: Vec<(&str, usize, &[usize])> = named.iter().zip(&shapes).map(|(&(name, n, _), s)| (name, n, s.as_slice())).collect();
    let batch = batch_size(&described)?;
    Ok((arrays.iter().map(|a| a.readonly()).collect(), batch))
}

/// The read views' values (C-contiguous by [`contiguous`]).
pub fn slices<'a, T: Element>(views: &'a [PyReadonlyArrayDyn<'_, T>]) -> PyResult<Vec<&'a [T]>> {
    views.iter().map(|v| v.as_slice()).collect::<Result<_, _>>().map_err(|e| PyValueError::new_err(e.to_string()))
}

/// One input's values (copied) and shape.
pub fn values<T: Element + Copy>(py: Python<'_>, name: &str, x: &Bound<'_, PyAny>) -> PyResult<(Vec<T>, Vec<usize>)> {
    let a = contiguous::<T>(py, name, x)?;
    let view = a.readonly();
    let values = view.as_slice().map_err(|e| PyValueError::new_err(e.to_string()))?.to_vec();
    Ok((values, a.shape().to_vec()))
}

/// A flat output (per state, each part's values row-major, one part after the other) as one
/// array per part of shape `dims`, the batch axis first.
pub fn split<'py, T: Element + Copy>(
    py: Python<'py>,
    out: &[T],
    batch: Option<usize>,
    parts: &[Vec<usize>],
) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let states = batch.unwrap_or(1);
    let total: usize = parts.iter().map(|d| d.iter().product::<usize>()).sum();
    let mut start = 0;
    parts
        .iter()
        .map(|dims| {
            let n: usize = dims.iter().product();
            let values: Vec<T> = (0..states).flat_map(|s| out[s * total + start..s * total + start + n].iter().copied()).collect();
            start += n;
            array(py, values, batch, dims)
        })
        .collect()
}

/// How many states the inputs hold: `None` for one state (every input of shape `(n,)`),
/// `Some(N)` for a batch (every input of shape `(N, n)`, the same `N`).
pub fn batch_size(inputs: &[(&str, usize, &[usize])]) -> PyResult<Option<usize>> {
    let mut batch: Option<Option<usize>> = None;
    for &(name, n, shape) in inputs {
        let this = match shape {
            [m] if *m == n => None,
            [b, m] if *m == n => Some(*b),
            _ => {
                return Err(PyValueError::new_err(format!(
                    "{name}: shape ({n},) for one state or (N, {n}) for a batch of N, not {}",
                    shape_text(shape)
                )));
            }
        };
        match batch {
            None => batch = Some(this),
            Some(b) if b != this => {
                return Err(PyValueError::new_err(format!(
                    "{name}: shape {} does not match the other inputs' (one state each, or batches of the same N)",
                    shape_text(shape)
                )));
            }
            Some(_) => {}
        }
    }
    Ok(batch.flatten())
}

pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!("({})", shape.iter().map(usize::to_string).collect::<Vec<_>>().join(", ")),
    }
}

/// `values` (row-major, `batch` states of `dims` each) as an array of shape
/// `(batch, *dims)`, or `dims` alone for one state.
pub fn array<'py, T: Element>(py: Python<'py>, values: Vec<T>, batch: Option<usize>, dims: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    let shape: Vec<usize> = batch.into_iter().chain(dims.iter().copied()).collect();
    Ok(numpy::PyArray1::from_vec(py, values).reshape(shape)?.into_any())
}

/// A tuple of arrays.
pub fn tuple<'py>(py: Python<'py>, items: Vec<Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyTuple::new(py, items)?.into_any())
}
