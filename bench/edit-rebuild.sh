#!/usr/bin/env bash
# Edit and rebuild: for each shipped spec, change one number (`k_f:` gets a
# digit, e.g. 3.29e-5 -> 3.291e-5), run `cargo build --release` and time it, three times
# (alternating the edit and its undo, each a change); prints the times and, as its last
# line, one JSON object with the median per model. The spec is restored on exit. Arguments
# go to every `cargo build` (`--features batched`: the binary with the batched kernels).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q "$@"
results=()
for spec in model-spec/models/*.yaml; do
  backup="$(mktemp)"
  cp "$spec" "$backup"
  trap 'cp "$backup" "$spec"' EXIT
  line=$(grep -n -m1 "k_f:" "$spec" | cut -d: -f1)
  times=()
  for run in 1 2 3; do
    if [ $((run % 2)) -eq 1 ]; then sed -i "${line}s/\(k_f: [0-9.]*\)/\11/" "$spec"; else cp "$backup" "$spec"; fi
    start=$(date +%s.%N)
    cargo build --release -q "$@"
    times+=("$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }')")
  done
  cp "$backup" "$spec"
  cargo build --release -q "$@"
  trap - EXIT
  rm -f "$backup"
  name=$(basename "$spec" .yaml)
  median=$(printf '%s\n' "${times[@]}" | sort -g | sed -n 2p)
  echo "$name: ${times[*]} s (median $median s)"
  results+=("\"$name\": $median")
done
(IFS=,; echo "{\"edit_rebuild_seconds_median\": {${results[*]}}}")
