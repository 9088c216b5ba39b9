"""skyarm.compile of a spec written here: its generated kernels equal the reference of the
same spec (skyarm.load) to 1e-10 relative, the model flies the controller and a study like a
compiled-in one, and a second call imports the cached module instead of building again."""

import os

import numpy as np
import pytest
import skyarm

from conftest import MODELS, assert_relative, random_states


@pytest.fixture(scope="module")
def spec(tmp_path_factory):
    text = open(os.path.join(MODELS, "tilthex_arm4.yaml")).read()
    text = text.replace("name: tilthex_arm4", "name: written_by_test").replace("      mass: 0.12", "      mass: 0.137", 1)
    text = text.replace("dh: {a: 0.15, alpha: 0.0, d: 0.0, theta: 0.0}", "dh: {a: 0.15, alpha: 0.3, d: 0.02, theta: 0.1}", 1)
    path = tmp_path_factory.mktemp("spec") / "written_by_test.yaml"
    path.write_text(text)
    return str(path)


@pytest.fixture(scope="module")
def cache():
    return os.environ.get("SKYARM_CACHE") or None


def test_compiled_kernels_equal_the_reference(spec, cache):
    m = skyarm.compile(spec, cache_dir=cache)
    reference = skyarm.load(spec)
    assert m.compiled and m.name == "written_by_test" and m.spec_hash == reference.spec_hash
    q, qd = random_states(m.nq, 21, seed=4)
    for kernel in ("mass_matrix", "gravity", "jacobian"):
        assert_relative(getattr(m, kernel)(q), getattr(reference, kernel)(q), 1e-10, kernel)
    for kernel in ("coriolis", "nonlinear_effects", "jacobian_dot"):
        assert_relative(getattr(m, kernel)(q, qd), getattr(reference, kernel)(q, qd), 1e-10, kernel)
    evaluated, expected = m.evaluate(q, qd), reference.evaluate(q, qd)
    for key in expected:
        assert_relative(evaluated[key], expected[key], 1e-10, f"evaluate {key}")
    assert m.mass_matrix(q.astype(np.float32)).dtype == np.float32


def test_compiled_model_flies(spec, cache, tmp_path):
    m = skyarm.compile(spec, cache_dir=cache)
    c = skyarm.Controller(m, {"null_damping": 20.0})
    q = np.zeros(m.nq)
    q[2] = 1.0
    p, r = m.end_effector(q)
    out = c.step({"q": q, "qd": np.zeros(m.nq)}, {"position": p, "rotation": r})
    assert out["rotors"].shape == (m.nu,) and np.all(out["rotors"] > 0)
    study = skyarm.montecarlo(m, k=[0], trials=2, out=str(tmp_path), progress=False)
    assert study["summary"]["model"] == "written_by_test" and study["summary"]["conditions"][0]["trials"] == 2


def test_second_call_uses_the_cache(spec, cache):
    first = skyarm.compile(spec, cache_dir=cache)
    libraries = [os.path.join(d, f) for d, _, fs in os.walk(cache or os.path.expanduser("~/.cache/skyarm")) for f in fs if f.endswith(".abi3.so")]
    stamps = {p: os.stat(p).st_mtime_ns for p in libraries}
    second = skyarm.compile(spec, cache_dir=cache)
    assert type(second) is type(first)
    assert {p: os.stat(p).st_mtime_ns for p in libraries} == stamps


def test_broken_spec_raises_before_building(tmp_path, cache):
    path = tmp_path / "broken.yaml"
    path.write_text(open(os.path.join(MODELS, "tilthex_arm4.yaml")).read().replace("tilt: 0.349", "tilt: 0.0"))
    with pytest.raises(skyarm.SpecError) as info:
        skyarm.compile(str(path), cache_dir=cache)
    assert info.value.field == "rotors.star.tilt"


def test_no_toolchain_is_said_clearly(spec, tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(RuntimeError, match="needs a Rust toolchain"):
        skyarm.compile(spec, cache_dir=str(tmp_path / "cache"))
