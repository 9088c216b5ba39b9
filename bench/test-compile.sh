#!/usr/bin/env bash
# The edit-test loop's compile: in a fresh target directory (argument 1, default
# target/test-compile; removed first), `cargo build --release`, then the README's test
# command's compile (`cargo test --workspace --release --no-run`), each timed. Prints the
# times and, as its last line, one JSON object. Run it on two commits one right after the
# other to compare them (the machines vary more from day to day than such differences).
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${1:-target/test-compile}"
rm -rf "$dir"
export CARGO_TARGET_DIR="$dir"
t0=$(date +%s.%N)
cargo build --release -q
t1=$(date +%s.%N)
cargo test --workspace --release --no-run -q 2>/dev/null
t2=$(date +%s.%N)
build=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }')
tests=$(awk -v a="$t1" -v b="$t2" 'BEGIN { printf "%.1f", b - a }')
echo "cargo build --release: $build s; then cargo test --workspace --release compiles for $tests s"
echo "{\"build_seconds\": $build, \"test_compile_seconds\": $tests}"
