"""skyarm.Controller steps equal the Rust controller's (`skyarm control`, the same law through
the CLI's own JSON path) bit for bit, over a sequence of steps (the law's state carried
between them), with default and changed settings, f64 and f32."""

import json

import numpy as np
import pytest
import skyarm

from conftest import cli

SETTINGS = {"null_damping": 20.0, "gains": {"position": 30.0}, "momentum_observer": {"enabled": True, "bandwidth": 60.0}}


def course(m, steps: int, seed: int):
    """Measured states drifting about hover with the desired pose on a slow circle."""
    rng = np.random.default_rng(seed)
    q0 = np.zeros(m.nq)
    q0[2] = 1.5
    q0[6:] = rng.uniform(-0.6, 0.6, size=m.nq - 6)
    p, r = m.end_effector(q0)
    out = []
    for i in range(steps):
        q = q0 + rng.normal(scale=0.01, size=m.nq)
        qd = rng.normal(scale=0.05, size=m.nq)
        desired = {"position": (p + [0.02 * np.sin(0.1 * i), 0.02 * np.cos(0.1 * i) - 0.02, 0.0]).tolist(), "rotation": r.tolist(), "velocity": [0.002 * np.cos(0.1 * i), 0.0, 0.0]}
        out.append({"q": q.tolist(), "qd": qd.tolist(), "desired": desired})
    return out


@pytest.mark.parametrize("name", ["tilthex_arm4", "user_arm3"])
@pytest.mark.parametrize("settings", [None, SETTINGS])
@pytest.mark.parametrize("f32", [False, True])
def test_steps_equal_the_rust_controller(tmp_path, name, settings, f32):
    m = skyarm.Model(name)
    steps = course(m, 40, seed=5)
    path = tmp_path / "steps.json"
    path.write_text(json.dumps({"settings": settings or {}, "steps": steps}))
    expected = json.loads(cli("control", "--model", name, "--steps", str(path), *(["--f32"] if f32 else [])))
    c = skyarm.Controller(m, settings, dtype=np.float32 if f32 else None)
    assert c.dtype == ("float32" if f32 else "float64")
    for i, (step, want) in enumerate(zip(steps, expected)):
        got = c.step({"q": np.array(step["q"]), "qd": np.array(step["qd"])}, {k: np.array(v) for k, v in step["desired"].items()})
        assert "fault" not in want, want
        for key, value in want.items():
            # `skyarm control` writes a non-finite number as its name ("inf", "NaN").
            value = [float(x) for x in value] if isinstance(value, list) else float(value) if isinstance(value, str) else value
            if isinstance(value, bool):
                assert got[key] is value, f"step {i} {key}"
            else:
                assert np.array_equal(np.asarray(got[key], dtype=float), np.asarray(value, dtype=float), equal_nan=True), f"step {i} {key}: {got[key]} != {value}"


def test_bad_settings_and_inputs_are_refused():
    m = skyarm.Model("tilthex_arm4")
    with pytest.raises(ValueError, match="unknown field"):
        skyarm.Controller(m, {"gainz": {}})
    with pytest.raises(ValueError, match="settings"):
        skyarm.Controller(m, {"null_damping": -5.0})
    c = skyarm.Controller("tilthex_arm4")
    p, r = m.end_effector(np.zeros(m.nq))
    with pytest.raises(ValueError, match="required"):
        c.step({"q": np.zeros(m.nq)}, {"position": p, "rotation": r})
    with pytest.raises(ValueError, match="shape"):
        c.step({"q": np.zeros(3), "qd": np.zeros(m.nq)}, {"position": p, "rotation": r})
    with pytest.raises(ValueError, match="unknown key"):
        c.step({"q": np.zeros(m.nq), "qd": np.zeros(m.nq)}, {"position": p, "rotation": r, "speed": 1})
    with pytest.raises(skyarm.ControlFault):
        c.step({"q": np.full(m.nq, np.nan), "qd": np.zeros(m.nq)}, {"position": p, "rotation": r})
