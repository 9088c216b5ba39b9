"""The harness's timing runs (one JSON line each, read from stdin) as one: the median of each
figure over the runs (the machines are shared: one process can land on a slow core or a
noisy neighbour), the ratios recomputed from those medians, and, given count_ops.py's output
for the CRBA, RNEA and frame-Jacobian libraries (in that order) as the argument, their
arithmetic. Prints one JSON line."""
import json
import os
import statistics
import sys

runs = [json.loads(line) for line in sys.stdin if line.startswith("{")]
if not runs:
    sys.exit("no timing runs")
out = {k: runs[0][k] for k in ["model", "nq", "states", "rounds"]}
out["processes"] = len(runs)
# Which of skyarm's kernels the C library was built with (run.sh's SKYARM_FUSED).
out["skyarm_kernels"] = "portable" if os.environ.get("SKYARM_FUSED", "1") == "0" else "fused"

for group in ["pinocchio_numeric", "pinocchio_codegen", "skyarm_f64"]:
    out[group] = {k: round(statistics.median(r[group][k] for r in runs), 1) for k in runs[0][group]}
n, c, s = out["pinocchio_numeric"], out["pinocchio_codegen"], out["skyarm_f64"]
out["ratios"] = {
    "M": round(c["M"] / s["M"], 2),
    "nle": round(c["nle"] / s["nle"], 2),
    "J": round(c["J"] / s["J"], 2),
    "evaluate_vs_codegen_M_nle_J": round(c["M_nle_J"] / s["evaluate"], 2),
    "evaluate_vs_numeric_all": round(n["all_separate"] / s["evaluate"], 2),
}
out["ratios_per_process"] = [r["ratios"] for r in runs]
if len(sys.argv) > 1:
    counts = [json.loads(line) for line in open(sys.argv[1]) if line.startswith("{")]
    out["pinocchio_codegen_ops"] = dict(zip(["M", "nle", "J"], counts))
print(json.dumps(out))
