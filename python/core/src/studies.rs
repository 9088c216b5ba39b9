//! The simulator's experiments from Python: experiment I or II and the Monte Carlo study
//! (experiment III), run by the same functions as `skyarm experiment` and `skyarm
//! montecarlo`, into the same files; the results come back as plain data (the Python layer
//! makes tables of them).

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use skyarm_sim::Scenario;
use skyarm_sim::experiments::montecarlo::{Progress, run_study_with_trials};

/// A scenario: `None` (the defaults), a path to a scenario file, or a dict of its fields.
fn scenario(py: Python<'_>, scenario: Option<&Bound<'_, PyAny>>) -> PyResult<Scenario> {
    let Some(s) = scenario.filter(|s| !s.is_none()) else { return Ok(Scenario::default()) };
    if s.cast::<PyDict>().is_ok() {
        let text = crate::json::to_json(py, s)?;
        return skyarm_cli::scenario::parse(&text, "scenario (dict)").map_err(PyValueError::new_err);
    }
    let path: std::path::PathBuf = s.extract()?;
    skyarm_cli::scenario::load(Some(&path.to_string_lossy())).map_err(PyValueError::new_err)
}

/// Experiment `number` (1 or 2) of the paper on compiled model `model` into `out`
/// (`out/experimentN/`, as `skyarm experiment` writes it); returns its metrics.
#[pyfunction]
#[pyo3(signature = (number, model, scenario = None, out = "results"))]
pub fn experiment<'py>(
    py: Python<'py>,
    number: u8,
    model: &str,
    scenario: Option<&Bound<'py, PyAny>>,
    out: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let scenario = self::scenario(py, scenario)?;
    let dir = std::path::Path::new(out).join(format!("experiment{number}"));
    let run = |dir: &std::path::Path| match number {
        1 => skyarm_sim::experiments::paper::experiment1(dir, &scenario, model),
        2 => skyarm_sim::experiments::paper::experiment2(dir, &scenario, model),
        _ => Err(format!("experiment {number}: the paper's experiments are 1 and 2 (3 is skyarm.montecarlo)")),
    };
    let outcome = py.detach(|| run(&dir)).map_err(PyValueError::new_err)?;
    skyarm_cli::replay::replay(&dir, None, None).map_err(PyValueError::new_err)?;
    let d = PyDict::new(py);
    d.set_item("name", outcome.name)?;
    d.set_item("objective", outcome.objective)?;
    d.set_item("with", crate::json::to_python(py, &outcome.with)?)?;
    d.set_item("without", crate::json::to_python(py, &outcome.without)?)?;
    d.set_item("single_precision", crate::json::to_python(py, &outcome.single_precision)?)?;
    d.set_item("dir", dir.to_string_lossy())?;
    Ok(d)
}

/// The Monte Carlo study on compiled model `model` into `out/montecarlo/` (as `skyarm
/// montecarlo` writes it); returns `(summary, trials)`: `summary.json`'s content and one dict
/// per trial. `progress(done, total)` is called after each trial (from the thread that flew
/// it, with the GIL taken).
#[pyfunction]
#[pyo3(signature = (model, k, trials, seeds, scenario = None, threads = 0, out = "results", progress = None))]
#[allow(clippy::too_many_arguments)]
pub fn montecarlo<'py>(
    py: Python<'py>,
    model: String,
    k: Vec<f64>,
    trials: usize,
    seeds: Vec<u64>,
    scenario: Option<&Bound<'py, PyAny>>,
    threads: usize,
    out: &str,
    progress: Option<Py<PyAny>>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let scenario = self::scenario(py, scenario)?;
    let study = skyarm_cli::run::study(model, trials, k, seeds, threads, scenario).map_err(PyValueError::new_err)?;
    let dir = std::path::Path::new(out).join("montecarlo");
    let tell = |done: usize, total: usize| {
        if let Some(callback) = &progress {
            // A display that fails (an interrupted notebook) does not stop the study.
            Python::attach(|py| drop(callback.call1(py, (done, total))));
        }
    };
    let (summary, trials) = py.detach(|| run_study_with_trials(&study, &dir, Progress::Each(&tell))).map_err(PyValueError::new_err)?;
    Ok((crate::json::to_python(py, &summary)?, crate::json::to_python(py, &trials)?))
}
