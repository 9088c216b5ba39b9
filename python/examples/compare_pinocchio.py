"""The same model in Pinocchio and skyarm, from Python: values checked equal, then single calls
and a batch of 1,000 states timed in interleaved rounds (medians), and the bindings' cost over
the Rust batched kernel on the same batch. Prints one JSON line (README, "From Python").

    pip install pin                      # Pinocchio's wheel
    python python/examples/compare_pinocchio.py [--model tilthex_arm4] [--rounds 31]

The Pinocchio model is built from `cargo run --example pinocchio_model` (the description
bench/pinocchio/harness.cpp reads): the base as six one-DoF joints PX PY PZ RZ RY RX, whose
coordinates are skyarm's x y z psi theta phi (docs/spec.md: q[3..6] = phi, theta, psi).
"""

import os

# One thread for numpy's BLAS: its idle workers spin on a core the timed code needs (on two
# cores they took 15 % of the samples), and every figure here is single-threaded.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import json
import statistics
import subprocess
import time

import numpy as np
import pinocchio as pin
import skyarm

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def description(spec: str) -> list:
    command = ["cargo", "run", "-q", "--release", "-p", "skyarm-tests", "--example", "pinocchio_model", "--", spec]
    return subprocess.run(command, cwd=ROOT, check=True, capture_output=True, text=True).stdout.splitlines()


def se3(v):
    return pin.SE3(np.array(v[:9]).reshape(3, 3), np.array(v[9:12]))


def inertia(v):
    return pin.Inertia(v[0], np.array(v[1:4]), np.array(v[4:13]).reshape(3, 3))


def pinocchio_model(lines):
    """harness.cpp's reader in Python."""
    model, parent, ee = pin.Model(), 0, None
    for line in lines:
        tag, *rest = line.split()
        if tag == "gravity":
            model.gravity.linear = np.array([float(x) for x in rest])
        elif tag == "base":
            v = [float(x) for x in rest]
            for name, joint in zip(["x", "y", "z", "psi", "theta", "phi"], [pin.JointModelPX(), pin.JointModelPY(), pin.JointModelPZ(), pin.JointModelRZ(), pin.JointModelRY(), pin.JointModelRX()]):
                parent = model.addJoint(parent, joint, pin.SE3.Identity(), name)
            model.appendBodyToJoint(parent, inertia(v), pin.SE3.Identity())
        elif tag == "joint":
            kind, v = rest[0], [float(x) for x in rest[1:]]
            joint = pin.JointModelRZ() if kind == "RZ" else pin.JointModelPZ()
            parent = model.addJoint(parent, joint, se3(v), f"j{model.njoints}")
            model.appendBodyToJoint(parent, inertia(v[12:]), pin.SE3.Identity())
        elif tag == "tool":
            ee = model.addFrame(pin.Frame("ee", parent, se3([float(x) for x in rest]), pin.FrameType.OP_FRAME))
    return model, ee


def paired(first, second, rounds: int) -> tuple:
    """Median ns of each and the median of their per-round ratio (robust to the machine's
    load drifting between rounds)."""
    a, b = [], []
    for _ in range(rounds):
        for times, f in ((a, first), (b, second)):
            start = time.perf_counter_ns()
            r = f()
            elapsed = time.perf_counter_ns() - start
            times.append(r if isinstance(r, float) else elapsed)
    return statistics.median(a), statistics.median(b), statistics.median(x / y for x, y in zip(a, b))


def interleaved(contenders: dict, rounds: int) -> dict:
    """ns per call of each contender, median over rounds that run them all in turn; a
    contender that returns a float has timed itself (the Rust kernel, packing excluded)."""
    times = {name: [] for name in contenders}
    for _ in range(rounds):
        for name, f in contenders.items():
            start = time.perf_counter_ns()
            r = f()
            elapsed = time.perf_counter_ns() - start
            times[name].append(r if isinstance(r, float) else elapsed)
    return {name: statistics.median(t) for name, t in times.items()}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--model", default="tilthex_arm4")
    parser.add_argument("--rounds", type=int, default=31)
    parser.add_argument("--batch", type=int, default=1000)
    args = parser.parse_args()
    m = skyarm.Model(args.model)
    spec = os.path.join(ROOT, "model-spec", "models", f"{args.model}.yaml")
    pm, ee = pinocchio_model(description(spec))
    data = pm.createData()
    nq = m.nq
    # Pinocchio's coordinates: skyarm's with phi and psi swapped (PX PY PZ RZ RY RX).
    perm = [0, 1, 2, 5, 4, 3] + list(range(6, nq))
    rng = np.random.default_rng(2026)
    q = rng.uniform(-np.pi, np.pi, size=(args.batch, nq))
    qd = rng.normal(size=(args.batch, nq))
    qp, qdp = np.ascontiguousarray(q[:, perm]), np.ascontiguousarray(qd[:, perm])

    # The same numbers first (refuse to time two different models).
    for s in range(20):
        M = pin.crba(pm, data, qp[s])
        M = np.triu(M) + np.triu(M, 1).T
        nle = pin.nonLinearEffects(pm, data, qp[s], qdp[s])
        J = pin.computeFrameJacobian(pm, data, qp[s], ee, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        for what, ours, theirs in [("M", m.mass_matrix(q[s])[np.ix_(perm, perm)], M), ("nle", m.nonlinear_effects(q[s], qd[s])[perm], nle), ("J", m.jacobian(q[s])[:, perm], J)]:
            error = np.max(np.abs(ours - theirs)) / max(np.max(np.abs(theirs)), 1e-300)
            if error > 1e-12:
                raise SystemExit(f"{what} differs from Pinocchio's by {error:.2e} relative at state {s}: not timing")

    one = {
        "skyarm_M": lambda: m.mass_matrix(q[0]),
        "pinocchio_M": lambda: pin.crba(pm, data, qp[0]),
        "skyarm_nle": lambda: m.nonlinear_effects(q[0], qd[0]),
        "pinocchio_nle": lambda: pin.nonLinearEffects(pm, data, qp[0], qdp[0]),
        "skyarm_J": lambda: m.jacobian(q[0]),
        "pinocchio_J": lambda: pin.computeFrameJacobian(pm, data, qp[0], ee, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED),
    }
    # Single calls are short: time 100 in a row per round.
    single = interleaved({k: (lambda f=f: [f() for _ in range(100)]) for k, f in one.items()}, args.rounds)
    single = {k: v / 100 for k, v in single.items()}

    rows = range(args.batch)
    batch = interleaved(
        {
            "skyarm_M": lambda: m.mass_matrix(q),
            "pinocchio_M": lambda: [pin.crba(pm, data, qp[s]) for s in rows],
            "skyarm_nle": lambda: m.nonlinear_effects(q, qd),
            "pinocchio_nle": lambda: [pin.nonLinearEffects(pm, data, qp[s], qdp[s]) for s in rows],
            "skyarm_J": lambda: m.jacobian(q),
            "pinocchio_J": lambda: [pin.computeFrameJacobian(pm, data, qp[s], ee, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED) for s in rows],
        },
        args.rounds,
    )
    per_state = {k: v / args.batch for k, v in batch.items()}
    # The bindings against the Rust batched kernel on the same batch: each pair in rounds of
    # its own (the kernel times itself, its inputs packed beforehand, each group's output
    # kept), so that neither follows Pinocchio's loop through a cold cache.
    kernel = {"M": "mass_matrix", "nle": "nonlinear_effects", "J": "jacobian"}
    ratios = {}
    for k, name in kernel.items():
        call = (lambda: m.mass_matrix(q)) if k == "M" else (lambda: m.nonlinear_effects(q, qd)) if k == "nle" else (lambda: m.jacobian(q))
        python, rust, ratio = paired(call, lambda name=name: skyarm._native.batched_kernel_time(m, name, q, qd), args.rounds)
        per_state[f"python_pair_{k}"] = python / args.batch
        per_state[f"rust_batched_{k}"] = rust / args.batch
        ratios[k] = round(ratio, 3)
    result = {
        "model": args.model,
        "batch": args.batch,
        "rounds": args.rounds,
        "pinocchio_version": pin.__version__,
        "single_call_ns": {k: round(v, 1) for k, v in single.items()},
        "batch_per_state_ns": {k: round(v, 2) for k, v in per_state.items()},
        "python_batch_over_rust_batched": ratios,
        "pinocchio_over_skyarm_single": {k: round(single[f"pinocchio_{k}"] / single[f"skyarm_{k}"], 2) for k in kernel},
        "pinocchio_over_skyarm_batch": {k: round(per_state[f"pinocchio_{k}"] / per_state[f"skyarm_{k}"], 2) for k in kernel},
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
