"""skyarm from Python: the compiled kernels, the numeric reference, the controller and the
studies of fully actuated aerial manipulators (docs/python.md).

    import numpy as np, skyarm
    m = skyarm.Model("tilthex_arm4")
    q = np.zeros(m.nq)
    M = m.mass_matrix(q)                   # (nq, nq)
    Ms = m.mass_matrix(np.zeros((1000, m.nq)))  # (1000, nq, nq), batched kernels, GIL released
"""

from __future__ import annotations

import os
import tempfile
from typing import Any, Callable, Iterable, Optional, Sequence, Union

from . import _native
from ._native import ControlFault, Model, SpecError, check, load, models
from ._compile import compile  # noqa: A004 - the name the issue and docs give it
from ._tables import table, timeseries

__all__ = [
    "Model",
    "Controller",
    "SpecError",
    "ControlFault",
    "models",
    "load",
    "check",
    "compile",
    "experiment",
    "montecarlo",
    "timeseries",
]

__version__ = _native.SKYARM_VERSION


def _native_of(model: Any):
    """The extension module that owns `model` (the package's, or one skyarm.compile built)."""
    from ._compile import _modules

    return _modules.get(type(model), _native)


def _name_of(model: Any) -> tuple[str, Any]:
    if isinstance(model, str):
        return model, _native
    native = _native_of(model)
    if not model.compiled:
        raise TypeError("the simulator flies compiled models; skyarm.compile(path) builds one from a spec")
    return model.name, native


def Controller(model, settings: Optional[dict] = None, *, dtype=None):
    """The control law of compiled `model` (a Model or a model's name), its settings the
    scenario file's `controller:` block as a dict (docs/simulation.md)."""
    if isinstance(model, str):
        model = Model(model)
    return _native_of(model).Controller(model, settings, dtype=dtype)


def _progress(progress: Union[bool, Callable[[int, int], None]], total_hint: str):
    """A callback (done, total) for the study: tqdm where installed (a notebook's widget in
    Jupyter), a line on stderr otherwise; None when silenced."""
    if progress is False or progress is None:
        return None, lambda: None
    if callable(progress):
        return progress, lambda: None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        tqdm = None
    state: dict = {}

    def tell(done: int, total: int) -> None:
        if tqdm is not None:
            bar = state.get("bar")
            if bar is None:
                bar = state["bar"] = tqdm(total=total, desc=total_hint, unit="trial")
            bar.update(done - bar.n)
        elif done == total or done % max(1, total // 20) == 0:
            import sys

            print(f"\r{total_hint}: {done}/{total} trials", end="\n" if done == total else "", file=sys.stderr, flush=True)

    def close() -> None:
        if state.get("bar") is not None:
            state["bar"].close()

    return tell, close


def experiment(number: int, model: Any = "tilthex_arm2", scenario: Any = None, out: Optional[str] = None) -> dict:
    """Experiment I or II of the paper (as `skyarm experiment N`) into `out/experimentN/`
    (a temporary directory when `out` is None): its metrics with and without the objective,
    and the first run's time series (`timeseries`, a dict of arrays or a DataFrame)."""
    name, native = _name_of(model)
    out = out if out is not None else tempfile.mkdtemp(prefix="skyarm-")
    result = native.experiment(number, name, _scenario(scenario), out)
    result["timeseries"] = timeseries(os.path.join(result["dir"], "timeseries.csv"))
    return result


def montecarlo(
    model: Any = "tilthex_arm4",
    k: Sequence[float] = (0, 1, 2, 3, 5, 10, 15),
    trials: int = 100,
    seeds: Iterable[int] = (1001,),
    scenario: Any = None,
    threads: int = 0,
    out: Optional[str] = None,
    progress: Union[bool, Callable[[int, int], None]] = True,
) -> dict:
    """The Monte Carlo study (experiment III, as `skyarm montecarlo`) into `out/montecarlo/`:
    `summary` (summary.json's content) and `trials` (one row per trial: a DataFrame where
    pandas is installed, else a dict of numpy arrays)."""
    name, native = _name_of(model)
    out = out if out is not None else tempfile.mkdtemp(prefix="skyarm-")
    tell, close = _progress(progress, f"{name} Monte Carlo")
    try:
        summary, trials_list = native.montecarlo(
            name, [float(x) for x in k], int(trials), [int(s) for s in seeds], _scenario(scenario), int(threads), out, tell
        )
    finally:
        close()
    return {"summary": summary, "trials": table(trials_list), "dir": os.path.join(out, "montecarlo")}


def _scenario(scenario: Any) -> Any:
    if scenario is None or isinstance(scenario, dict):
        return scenario
    return os.fspath(scenario)
