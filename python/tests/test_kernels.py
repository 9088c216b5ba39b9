"""Every kernel of every compiled model from Python equals `skyarm eval --model` (the CLI's
slice adapters, one state per call), for one state and for batches (the batched kernels and
their packing): f64 to 1e-12 relative, f32 bit for bit (both run the same f32 kernels; the
batched lanes equal the single-state kernel bit for bit, README "Batched kernels")."""

import numpy as np
import pytest
import skyarm

from conftest import assert_relative, eval_cli, random_states

# The keys of `skyarm eval` for each kernel's quantities.
KEYS = {
    "mass_matrix": "M",
    "coriolis": "c",
    "gravity": "g",
    "nonlinear_effects": "nle",
    "jacobian": "J",
    "jacobian_dot": "Jdot",
    "allocation": "Gw",
}
EVALUATE = {
    "mass_matrix": "M",
    "coriolis": "c",
    "gravity": "g",
    "jacobian": "J",
    "jacobian_dot": "Jdot",
    "allocation": "Gw",
    "position": "pe",
    "rotation": "Re",
}


def call(m, name, q, qd, **kw):
    if name == "allocation":
        return m.allocation(q[..., 3:6], **kw)
    if name in ("mass_matrix", "gravity", "jacobian", "end_effector"):
        return getattr(m, name)(q, **kw)
    return getattr(m, name)(q, qd, **kw)


@pytest.mark.parametrize("name", skyarm.models())
@pytest.mark.parametrize("f32", [False, True])
def test_every_kernel_equals_the_cli(tmp_path, name, f32):
    m = skyarm.Model(name)
    # 37 states: four full groups of 8 lanes and a remainder run state by state.
    q, qd = random_states(m.nq, 37, seed=hash(name) % 2**32)
    dtype = np.float32 if f32 else np.float64
    q, qd = q.astype(dtype), qd.astype(dtype)
    cli = eval_cli(tmp_path, [{"q": a.tolist(), "qd": b.tolist()} for a, b in zip(q, qd)], model=name, f32=f32)
    bound = 0.0 if f32 else 1e-12
    for kernel, key in KEYS.items():
        batch = call(m, kernel, q, qd)
        assert batch.dtype == dtype and batch.shape[0] == len(q)
        for s in (0, 5, 36):
            expected = np.array(cli[s][key])
            assert_relative(call(m, kernel, q[s], qd[s]), expected, bound, f"{name} {kernel} state {s}")
        for s, row in enumerate(cli):
            assert_relative(batch[s], np.array(row[key]), bound, f"{name} {kernel} batch state {s}")
    poses = m.end_effector(q)
    evaluated = m.evaluate(q, qd)
    for s, row in enumerate(cli):
        assert_relative(poses[0][s], row["pe"], bound, f"{name} end_effector p_e {s}")
        assert_relative(poses[1][s], row["Re"], bound, f"{name} end_effector R_e {s}")
        for quantity, key in EVALUATE.items():
            assert_relative(evaluated[quantity][s], np.array(row[key]), bound, f"{name} evaluate {quantity} {s}")


@pytest.mark.parametrize("name", [n for n in skyarm.models() if skyarm.Model(n).has_derivatives])
@pytest.mark.parametrize("f32", [False, True])
def test_derivative_kernels_equal_the_cli(tmp_path, name, f32):
    m = skyarm.Model(name)
    nw = m.nu + m.nq - 6
    q, qd = random_states(m.nq, 9, seed=7)
    rng = np.random.default_rng(8)
    qdd = rng.normal(size=(9, m.nq))
    w = np.concatenate([rng.uniform(1e5, 3e5, size=(9, m.nu)), rng.normal(scale=0.1, size=(9, m.nq - 6))], axis=1)
    dtype = np.float32 if f32 else np.float64
    q, qd, qdd, w = (x.astype(dtype) for x in (q, qd, qdd, w))
    states = [{"q": a.tolist(), "qd": b.tolist(), "qdd": c.tolist(), "w": d.tolist()} for a, b, c, d in zip(q, qd, qdd, w)]
    cli = eval_cli(tmp_path, states, model=name, f32=f32, derivatives=True)
    id_ = m.rnea_derivatives(q, qd, qdd)
    fd = m.forward_dynamics_derivatives(q, qd, w)
    lin = m.linearize(q[0], qd[0], w[0])
    bound = 0.0 if f32 else 1e-12
    for s, row in enumerate(cli):
        for key in ("dtau_dq", "dtau_dqd"):
            assert_relative(id_[key][s], row[key], bound, f"{name} {key} {s}")
        assert_relative(fd["qdd"][s], row["qdd_fd"], bound, f"{name} qdd {s}")
        for key in ("dqdd_dq", "dqdd_dqd", "dqdd_dw"):
            assert_relative(fd[key][s], row[key], bound, f"{name} {key} {s}")
    assert lin["A"].shape == (2 * m.nq, 2 * m.nq) and lin["B"].shape == (2 * m.nq, nw)
    assert_relative(lin["A"][m.nq :, : m.nq], cli[0]["dqdd_dq"], bound, f"{name} A")
    assert_relative(lin["B"][m.nq :], cli[0]["dqdd_dw"], bound, f"{name} B")
