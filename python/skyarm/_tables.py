"""Tables for Python: a list of per-trial dicts and a run's timeseries.csv as columns (a pandas
DataFrame where pandas is installed, else a dict of numpy arrays)."""

from __future__ import annotations

import csv
from typing import Any

import numpy as np


def _frame(columns: dict) -> Any:
    try:
        import pandas
    except ImportError:
        return columns
    return pandas.DataFrame(columns)


def table(rows: list) -> Any:
    """Rows of equal keys as columns; list-valued fields (the drawn factors and offsets, as
    name/value pairs) become one column per name."""
    columns: dict = {}
    for row in rows:
        for key, value in row.items():
            if isinstance(value, list) and all(isinstance(p, list) and len(p) == 2 for p in value):
                for pname, pvalue in value:
                    columns.setdefault(f"{key}.{pname}", []).append(pvalue)
            else:
                columns.setdefault(key, []).append(value)
    arrays = {}
    for key, values in columns.items():
        if any(v is None for v in values) and all(v is None or isinstance(v, (int, float)) for v in values):
            values = [np.nan if v is None else v for v in values]
        arrays[key] = np.asarray(values)
    return _frame(arrays)


def timeseries(path: str) -> Any:
    """A run's timeseries.csv (docs/simulation.md) by column name."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        data = np.array([[float(x) for x in row] for row in reader], dtype=float).reshape(-1, len(header))
    return _frame({name: data[:, i] for i, name in enumerate(header)})
