"""A spec loaded at run time (the numeric reference) equals the same spec's compiled kernels
to 1e-10 relative (two independent derivations: RNEA/CRBA against the generator's symbolic
recursions; their agreement is round-off, 1e-13 in the Rust tests), and its errors are
located: `SpecError` with the file, line and field."""

import os

import numpy as np
import pytest
import skyarm

from conftest import MODELS, assert_relative, random_states

SHIPPED = [n for n in ("tilthex_arm2", "tilthex_arm4", "tilthex_arm7_urdf") if n in skyarm.models()]


@pytest.mark.parametrize("name", SHIPPED)
def test_reference_equals_compiled(name):
    compiled = skyarm.Model(name)
    reference = skyarm.load(os.path.join(MODELS, f"{name}.yaml"))
    assert not reference.compiled and compiled.compiled
    assert reference.spec_hash == compiled.spec_hash and reference.nq == compiled.nq
    q, qd = random_states(compiled.nq, 12, seed=11)
    for kernel in ("mass_matrix", "gravity", "jacobian"):
        assert_relative(getattr(reference, kernel)(q), getattr(compiled, kernel)(q), 1e-10, f"{name} {kernel}")
    for kernel in ("coriolis", "nonlinear_effects", "jacobian_dot"):
        assert_relative(getattr(reference, kernel)(q, qd), getattr(compiled, kernel)(q, qd), 1e-10, f"{name} {kernel}")
    assert_relative(reference.allocation(q[:, 3:6]), compiled.allocation(q[:, 3:6]), 1e-10, f"{name} allocation")
    r, c = reference.evaluate(q, qd), compiled.evaluate(q, qd)
    assert r.keys() == c.keys()
    for key in r:
        assert_relative(r[key], c[key], 1e-10, f"{name} evaluate {key}")
    if compiled.has_derivatives:
        rng = np.random.default_rng(3)
        w = np.concatenate([rng.uniform(1e5, 3e5, size=(12, compiled.nu)), rng.normal(scale=0.1, size=(12, compiled.nq - 6))], axis=1)
        a, b = reference.forward_dynamics_derivatives(q, qd, w), compiled.forward_dynamics_derivatives(q, qd, w)
        for key in a:
            assert_relative(a[key], b[key], 1e-10, f"{name} {key}")


def test_reference_refuses_f32():
    reference = skyarm.load(os.path.join(MODELS, "tilthex_arm4.yaml"))
    with pytest.raises(ValueError, match="float64 only"):
        reference.mass_matrix(np.zeros(reference.nq, dtype=np.float32))


def test_controller_needs_compiled_kernels():
    reference = skyarm.load(os.path.join(MODELS, "tilthex_arm4.yaml"))
    with pytest.raises(TypeError, match="skyarm.compile"):
        skyarm.Controller(reference)


def broken_spec(tmp_path, old, new):
    text = open(os.path.join(MODELS, "tilthex_arm4.yaml")).read()
    assert old in text
    text = text.replace(old, new, 1)
    path = tmp_path / "broken.yaml"
    path.write_text(text)
    line = text[: text.index(new)].count("\n") + 1
    return str(path), line


@pytest.mark.parametrize(
    "old,new,field",
    [
        ("  mass: 2.3", "  mass: -2.3", "base.mass"),
        ("tilt: 0.349", "tilt: 0.0", "rotors.star.tilt"),
        ("      mass: 0.12", "      mass: heavy", "arm.joints[1].mass"),
    ],
)
def test_spec_error_is_located(tmp_path, old, new, field):
    path, line = broken_spec(tmp_path, old, new)
    for call in (skyarm.load, skyarm.check):
        with pytest.raises(skyarm.SpecError) as info:
            call(path)
        e = info.value
        assert e.file == path and e.line == line and e.field == field, (e.file, e.line, e.field, str(e))
        assert f"{path}:{line}:" in str(e)
    assert issubclass(skyarm.SpecError, ValueError)


def test_missing_file_is_a_spec_error(tmp_path):
    with pytest.raises(skyarm.SpecError) as info:
        skyarm.load(str(tmp_path / "absent.yaml"))
    assert info.value.line == 0 and "absent.yaml" in str(info.value)


def test_check_summary():
    facts = skyarm.check(os.path.join(MODELS, "tilthex_arm4.yaml"))
    assert facts["name"] == "tilthex_arm4" and facts["nq"] == 10 and facts["nu"] == 6
    assert [j["name"] for j in facts["joints"]] == skyarm.Model("tilthex_arm4").joints
    assert facts["hover_within_bounds"] is True and len(facts["hover_inputs"]) == 6
    assert 0 < facts["tilt_envelope"] < np.pi / 2


def test_parameters_and_names_are_the_spec():
    m = skyarm.Model("tilthex_arm4")
    facts = skyarm.check(os.path.join(MODELS, "tilthex_arm4.yaml"))
    p = m.parameters
    assert p["base_mass"] == facts["base_mass"] and p["total_mass"] == facts["total_mass"]
    assert len(p["rotor_positions"]) == m.nu and len(p["damping"]) == m.nq and len(p["limits"]) == m.nq
    assert p["limits"][:6] == [None] * 6 and p["u_min"] == facts["u_min"]
    assert m.spec == open(os.path.join(MODELS, "tilthex_arm4.yaml")).read()
    assert m.name in repr(m) and "compiled" in repr(m)
