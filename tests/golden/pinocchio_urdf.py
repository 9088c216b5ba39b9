"""Golden values for a robot from a URDF, by Pinocchio's own URDF parser (independent of
skyarm's): model-spec/models/tilthex_arm7_urdf.urdf loaded with pinocchio.buildModelFromUrdf
under the spec's floating base (PX PY PZ RZ RY RX, a composite root joint), the joints off the
base-to-tool0 chain (the propellers) locked at zero, then M, c, g, nle, J (tool0,
LOCAL_WORLD_ALIGNED, linear rows first), pe and Re at random states, in the spec's coordinates
(docs/spec.md). Writes urdf_states.json and urdf_expected.json beside this file.

Jdot is left out: under this composite root joint, Pinocchio 4.1's
getFrameJacobianTimeVariation (LOCAL_WORLD_ALIGNED, or WORLD converted) differs from central
differences of Pinocchio's own frame Jacobian along qd by 0.3-0.7 relative, while skyarm's
Jdot equals those differences to 2e-10 (h = 1e-6); skyarm's Jdot is checked against finite
differences of J in model-spec/tests/reference_physics.rs instead.

    python3 -m venv venv && venv/bin/pip install pin   # Pinocchio 4.1
    venv/bin/python tests/golden/pinocchio_urdf.py
"""
import json
import os

import numpy as np
import pinocchio as pin

here = os.path.dirname(os.path.abspath(__file__))
urdf = os.path.join(here, "..", "..", "model-spec", "models", "tilthex_arm7_urdf.urdf")
root = pin.JointModelComposite()
for j in [pin.JointModelPX(), pin.JointModelPY(), pin.JointModelPZ(), pin.JointModelRZ(), pin.JointModelRY(), pin.JointModelRX()]:
    root.addJoint(j)
full = pin.buildModelFromUrdf(urdf, root)
arm = [f"j{k}" for k in range(1, 8)]
locked = [full.getJointId(n) for n in full.names[1:] if n not in arm and n != "root_joint"]
model = pin.buildReducedModel(full, locked, pin.neutral(full))
data = model.createData()
tool = model.getFrameId("tool0")
model.gravity.linear = np.array([0.0, 0.0, -9.81])

rng = np.random.default_rng(20261215)
states, expected = [], []
nv = 13
# Spec order [x y z phi theta psi q1..q7] <- Pinocchio's v order [x y z psi theta phi q1..q7].
perm = [0, 1, 2, 5, 4, 3] + list(range(6, 13))
for s in range(6):
    q_spec = np.concatenate([rng.uniform(-2, 2, 3), rng.uniform(-1.2, 1.2, 2), rng.uniform(-3, 3, 1), rng.uniform(-2.0, 2.0, 7)])
    qd_spec = rng.uniform(-2, 2, nv)
    q = np.zeros(model.nq)
    v = np.zeros(model.nv)
    q[:6] = q_spec[perm[:6]]
    v[:6] = qd_spec[perm[:6]]
    for k, name in enumerate(arm):
        jid = model.getJointId(name)
        iq, iv, nqj = model.joints[jid].idx_q, model.joints[jid].idx_v, model.joints[jid].nq
        angle = q_spec[6 + k]
        q[iq:iq + nqj] = [np.cos(angle), np.sin(angle)] if nqj == 2 else [angle]
        v[iv] = qd_spec[6 + k]
    # The arm's v indices in Pinocchio's order, to read rows and columns in the spec's.
    vidx = list(range(6))
    vidx = [vidx[i] for i in [0, 1, 2, 5, 4, 3]] + [model.joints[model.getJointId(n)].idx_v for n in arm]
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    g = pin.computeGeneralizedGravity(model, data, q)
    nle = pin.nonLinearEffects(model, data, q, v)
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    J = pin.getFrameJacobian(model, data, tool, pin.LOCAL_WORLD_ALIGNED)
    pose = data.oMf[tool]
    pick = lambda m: m[np.ix_(vidx, vidx)] if m.ndim == 2 else m[vidx]
    states.append({"q": q_spec.tolist(), "qd": qd_spec.tolist()})
    expected.append({
        "M": pick(M).tolist(),
        "c": pick(nle - g).tolist(),
        "g": pick(g).tolist(),
        "nle": pick(nle).tolist(),
        "J": J[:, vidx].tolist(),
        "pe": pose.translation.tolist(),
        "Re": pose.rotation.tolist(),
    })
json.dump(states, open(os.path.join(here, "urdf_states.json"), "w"), indent=1)
json.dump(expected, open(os.path.join(here, "urdf_expected.json"), "w"), indent=1)
print(f"wrote {len(states)} states; model nq {model.nq} nv {model.nv}, locked {len(locked)} joints")
