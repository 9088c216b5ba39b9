"""Random states of a model for the comparison: base position within 1 m, roll and pitch
within 0.5 rad (clear of the Euler singularity), yaw and joints within 1.5, velocities
within 1. Writes STATES.json (for `skyarm eval`) and STATES.txt (for the harness)."""
import json
import random
import sys

nq, count, stem = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
rng = random.Random(2026)


def state():
    q = [rng.uniform(-1, 1) for _ in range(3)] + [rng.uniform(-0.5, 0.5) for _ in range(2)]
    q += [rng.uniform(-1.5, 1.5) for _ in range(nq - 5)]
    return q, [rng.uniform(-1, 1) for _ in range(nq)]


states = [state() for _ in range(count)]
json.dump([{"q": q, "qd": qd} for q, qd in states], open(stem + ".json", "w"))
with open(stem + ".txt", "w") as f:
    for q, qd in states:
        f.write(" ".join(repr(x) for x in q + qd) + "\n")
