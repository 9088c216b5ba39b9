"""The studies from Python: a short Monte Carlo equals the CLI's summary.json (the same
trials, pooled the same way), and experiment I's metrics and time series come back."""

import json
import os

import numpy as np
import skyarm

from conftest import cli


def test_montecarlo_equals_the_cli(tmp_path):
    args = dict(model="tilthex_arm4", k=[0, 3], trials=3, seeds=[1001, 1002], threads=2)
    calls = []
    result = skyarm.montecarlo(**args, out=str(tmp_path / "py"), progress=lambda done, total: calls.append((done, total)))
    cli("montecarlo", "--model", "tilthex_arm4", "--k", "0,3", "--trials", "3", "--seed", "1001,1002", "--threads", "2", "--out", str(tmp_path / "cli"))
    expected = json.load(open(tmp_path / "cli" / "montecarlo" / "summary.json"))
    assert result["summary"] == expected
    assert json.load(open(tmp_path / "py" / "montecarlo" / "summary.json")) == expected
    trials = result["trials"]
    assert len(trials["k"]) == 12 and sorted(calls)[-1] == (12, 12) and len(calls) == 12
    stable = np.asarray(trials["stable"])
    unstable = sum(c["unstable"] for c in expected["conditions"])
    assert int((~stable.astype(bool)).sum()) == unstable


def test_experiment_one(tmp_path):
    result = skyarm.experiment(1, model="tilthex_arm2", scenario={"sensor_noise": False}, out=str(tmp_path))
    assert result["name"] and result["with"]["stop"] is None, result["with"]
    series = result["timeseries"]
    assert len(series["t"]) > 100 and np.all(np.diff(np.asarray(series["t"])) > 0)
    assert os.path.isfile(os.path.join(result["dir"], "replay.html"))


def test_progress_without_tqdm_is_a_line_on_stderr(tmp_path, capsys, monkeypatch):
    import builtins

    real_import = builtins.__import__

    def no_tqdm(name, *args, **kwargs):
        if name.startswith("tqdm"):
            raise ImportError(name)
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_tqdm)
    skyarm.montecarlo(model="tilthex_arm4", k=[0], trials=2, out=str(tmp_path), progress=True)
    err = capsys.readouterr().err
    assert "2/2 trials" in err
    skyarm.montecarlo(model="tilthex_arm4", k=[0], trials=2, out=str(tmp_path), progress=False)
    assert capsys.readouterr().err == ""
