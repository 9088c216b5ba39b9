"""Shared helpers: the `skyarm` binary (the CLI is the independent path the bindings are
checked against), random states, relative comparison."""

import json
import os
import subprocess

import numpy as np
import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
MODELS = os.path.join(ROOT, "model-spec", "models")


def skyarm_bin() -> str:
    path = os.environ.get("SKYARM_BIN") or os.path.join(ROOT, "target", "release", "skyarm")
    if not os.path.isfile(path):
        pytest.fail(f"the skyarm binary is needed at {path} (cargo build --release) or $SKYARM_BIN")
    return path


def cli(*args: str) -> str:
    result = subprocess.run([skyarm_bin(), *args], capture_output=True, text=True)
    assert result.returncode == 0, f"skyarm {' '.join(args)} failed:\n{result.stderr}"
    return result.stdout


def eval_cli(tmp_path, states, *, model=None, spec=None, f32=False, derivatives=False):
    """`skyarm eval` at `states` (a list of dicts of lists)."""
    path = tmp_path / f"states_{len(os.listdir(tmp_path))}.json"
    path.write_text(json.dumps(states))
    args = ["eval", "--states", str(path)]
    args += ["--model", model] if model else ["--spec", spec]
    if f32:
        args.append("--f32")
    if derivatives:
        args.append("--derivatives")
    return json.loads(cli(*args))


def random_states(nq: int, n: int, seed: int):
    """States spread over every angle's range and beyond (the trigonometry's reduction),
    velocities of a few rad/s."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-3.5, 3.5, size=(n, nq))
    q[:, :3] = rng.uniform(-2.0, 2.0, size=(n, 3))
    qd = rng.normal(scale=2.0, size=(n, nq))
    return q, qd


def assert_relative(actual, expected, bound: float, what: str):
    """Each entry within `bound` of the quantity's largest magnitude (relative to the
    quantity, so that an entry that is round-off of zero is judged at the quantity's scale)."""
    actual, expected = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    assert actual.shape == expected.shape, f"{what}: shape {actual.shape} != {expected.shape}"
    scale = max(np.max(np.abs(expected)), 1e-300)
    error = np.max(np.abs(actual - expected)) / scale
    assert error <= bound, f"{what}: relative error {error:.3e} > {bound:.0e}"
