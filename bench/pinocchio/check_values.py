"""Pinocchio's values against `skyarm eval --spec` on the same states: the largest error of
M, nle, g and J, relative to each quantity's largest entry at that state. Exits 1 above the
tolerance (round-off of two double-precision implementations: 1e-12)."""
import json
import sys

TOLERANCE = 1e-12


def flat(x):
    if isinstance(x, list):
        return [v for item in x for v in flat(item)]
    return [x]


def main(pinocchio_path, skyarm_path):
    pin = json.load(open(pinocchio_path))
    sky = json.load(open(skyarm_path))
    if len(pin) != len(sky):
        sys.exit(f"{len(pin)} Pinocchio states against {len(sky)} of skyarm")
    worst = {}
    for p, s in zip(pin, sky):
        for key in ["M", "nle", "g", "J"]:
            a, b = flat(p[key]), flat(s[key])
            if len(a) != len(b):
                sys.exit(f"{key}: {len(a)} entries against {len(b)}")
            scale = max(1.0, max(abs(v) for v in b))
            err = max(abs(x - y) for x, y in zip(a, b)) / scale
            worst[key] = max(worst.get(key, 0.0), err)
    print(json.dumps({"states": len(pin), "max_relative_error": worst, "tolerance": TOLERANCE}))
    if any(v > TOLERANCE for v in worst.values()):
        sys.exit(f"Pinocchio's model differs from skyarm's beyond {TOLERANCE}: {worst}; not timing")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
