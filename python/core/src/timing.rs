//! What the bindings cost over the kernels: the Rust batched kernel alone on a batch already
//! in its structure-of-arrays layout, timed here so that a Python benchmark can interleave it
//! with the same batch through the bindings (python/examples/compare_pinocchio.py).

use numpy::PyArrayMethods;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use skyarm_model::Simd;

use crate::model::{Backend, Model, batched_f64};

/// ns for one pass of the f64 batched kernel `kernel` over the states `q`, `qd` (N x nq
/// each), packed beforehand (untimed) at the width the bindings use (or `lanes`), each group's output kept
/// in a buffer of the whole batch's; the last partial group is left out (the bindings run it
/// state by state), so N should be a multiple of 8.
#[pyfunction]
#[pyo3(signature = (model, kernel, q, qd, lanes = None))]
pub fn batched_kernel_time(
    py: Python<'_>,
    model: &Model,
    kernel: &str,
    q: &Bound<'_, PyAny>,
    qd: &Bound<'_, PyAny>,
    lanes: Option<usize>,
) -> PyResult<f64> {
    let Backend::Compiled(entry) = &model.backend else { return Err(PyValueError::new_err("a compiled model")) };
    let info = entry.info();
    let field = batched_f64(kernel).ok_or_else(|| PyValueError::new_err(format!("{kernel} has no batched kernel")))?;
    let width = match lanes {
        None => crate::model::batched_width(info.batched_f64),
        Some(n) => info.batched_f64.iter().find(|w| w.lanes == n),
    }
    .ok_or_else(|| PyValueError::new_err("no batched kernels of that width"))?;
    let run = field(width);
    let (lanes, nq) = (width.lanes, info.nq);
    let (q, qd) = (crate::arrays::contiguous::<f64>(py, "q", q)?, crate::arrays::contiguous::<f64>(py, "qd", qd)?);
    let (q, qd) = (q.readonly(), qd.readonly());
    let (q, qd) =
        (q.as_slice().map_err(|e| PyValueError::new_err(e.to_string()))?, qd.as_slice().map_err(|e| PyValueError::new_err(e.to_string()))?);
    let groups = q.len() / nq / lanes;
    let pack = |x: &[f64]| -> Vec<Vec<f64>> {
        (0..groups)
            .map(|g| {
                let mut soa = vec![0.0; nq * lanes];
                for l in 0..lanes {
                    for i in 0..nq {
                        soa[i * lanes + l] = x[(g * lanes + l) * nq + i];
                    }
                }
                soa
            })
            .collect()
    };
    let (bq, bqd) = (pack(q), pack(qd));
    let kernel_entry = skyarm_model::kernel_table::KERNELS.iter().find(|k| k.name == kernel).expect("a row");
    // Every group's output kept, as a caller of the batched kernel on a batch keeps them (in
    // the kernels' structure of arrays), in memory written once before the clock starts.
    let block = kernel_entry.output.entries(info.nq, info.nu) * lanes;
    let mut out = vec![0.0; block * groups];
    let simd = Simd::detect();
    let start = std::time::Instant::now();
    for (g, o) in out.chunks_exact_mut(block).enumerate() {
        let r = run(simd, std::hint::black_box(&bq[g]), std::hint::black_box(&bqd[g]), o);
        std::hint::black_box(&r);
    }
    std::hint::black_box(&out);
    Ok(start.elapsed().as_nanos() as f64)
}
