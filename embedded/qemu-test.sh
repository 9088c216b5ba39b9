#!/usr/bin/env bash
# The controller on an emulated Cortex-M4F (QEMU mps2-an386, thumbv7em-none-eabihf, f32 on
# the FPU), checked against the host's f64 on the same inputs:
#  1. `skyarm gen model-spec/models/$MODEL.yaml --crate embedded/robot`: the model as a user
#     gets it, a standalone no_std crate the firmware depends on;
#  2. a host flight (figure eight, every Sec. 4.1 effect on) records STEPS control inputs;
#  3. the firmware (embedded/src/main.rs) runs the f32 kernels on the first 16 of them and
#     the f32 controller on all, and the f32 navigation filter on the IMU samples and
#     motion-capture fixes of a flight sensed by the IMU suite, printing every output bit
#     for bit over semihosting;
#  4. the host replays the inputs through its f64 kernels and controller and prints one JSON
#     line (errors, flash, stack) as its last line, exiting non-zero beyond the tolerances
#     that sim/examples/firmware_io.rs states and justifies.
# Installs what it needs (the target, qemu-system-arm, llvm-tools) on a fresh machine.
# QEMU counts no cycles: no timing is reported.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(dirname "$here")"
MODEL="${MODEL:-tilthex_arm4}"
STEPS="${STEPS:-1000}"
cd "$root"

rustup target add thumbv7em-none-eabihf >/dev/null 2>&1 || rustup target list --installed | grep -q thumbv7em-none-eabihf \
  || { echo "error: cannot install the thumbv7em-none-eabihf target" >&2; exit 1; }
if ! command -v qemu-system-arm >/dev/null; then
  echo "installing qemu-system-arm" >&2
  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq qemu-system-arm) >/dev/null \
    || { echo "error: cannot install qemu-system-arm (apt-get)" >&2; exit 1; }
fi
rustup component add llvm-tools >/dev/null 2>&1 || true
sysroot="$(rustc --print sysroot)"
nm="$(ls "$sysroot"/lib/rustlib/*/bin/llvm-nm 2>/dev/null | head -1 || true)"
if [ -z "$nm" ]; then
  command -v arm-none-eabi-nm >/dev/null || (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq binutils-arm-none-eabi) >/dev/null
  nm="$(command -v arm-none-eabi-nm)" || { echo "error: no llvm-nm or arm-none-eabi-nm" >&2; exit 1; }
fi

cargo run -q --release -p skyarm -- gen "model-spec/models/$MODEL.yaml" --crate "$here/robot"
# The firmware names its model crate; another model needs its name there.
grep -q "package = \"$MODEL\"" "$here/Cargo.toml" || { echo "error: embedded/Cargo.toml does not depend on $MODEL" >&2; exit 1; }
cargo run -q --release -p skyarm-sim --example firmware_io -- record "$MODEL" "$STEPS" "$here/io"

(cd "$here" && cargo build -q --release)
elf="$here/target/thumbv7em-none-eabihf/release/skyarm-firmware"
log="$here/io/firmware.log"
timeout 300 qemu-system-arm -M mps2-an386 -nographic -monitor none -serial none \
  -semihosting-config enable=on,target=native -kernel "$elf" >"$log" 2>"$here/io/qemu.err" \
  || { echo "error: the firmware failed under QEMU (exit $?):" >&2; tail -5 "$here/io/qemu.err" "$log" >&2; exit 1; }

# Flash by crate: text symbols of the model's crate and the firmware's `kernels` wrapper
# (kernels), of the controller and model-trait crates and the firmware's `control_step`
# wrapper (controller); code inlined into a caller counts with the caller.
sizes="$("$nm" --demangle --print-size -t d "$elf")"
bytes() { echo "$sizes" | awk -v pat="$1" '$3 ~ /^[tT]$/ { name = $4; for (i = 5; i <= NF; i++) name = name " " $i; if (name ~ pat) s += $2 } END { print s + 0 }'; }
kernels=$(bytes "^($MODEL::|skyarm_firmware::kernels)")
# The navigation filter's own (its module's path and the firmware's `navigation_update`
# wrapper), counted apart from the controller's.
estimator=$(bytes "^(<)?(skyarm_controller::navigation::|skyarm_firmware::navigation_update)")
filter_in_controller=$(bytes "^(<)?skyarm_controller::navigation::")
controller=$(( $(bytes "^(<)?(skyarm_(controller|model)::|skyarm_firmware::control_step)") - filter_in_controller ))
total=$(bytes ".")
# The f32 path must not run emulated double precision (the M4F's FPU is single precision):
# no call from the kernels, the controller or the step to a soft-double routine.
objdump="$(dirname "$nm")/llvm-objdump"
if [ -x "$objdump" ]; then
  doubles=$("$objdump" -d --demangle "$elf" | awk -v pat="^<($MODEL::|skyarm_controller::|skyarm_firmware::(kernels|control_step|navigation_update))" '
    /^[0-9a-f]+ <.*>:$/ { inside = ($2 ~ pat) }
    inside && /\tbl\t/ && /<(__aeabi_d|__(add|sub|mul|div)df3|__aeabi_f2d|libm::math::[a-z0-9_]+::[a-z0-9_]*[^f]::)/ { n++ }
    END { print n + 0 }')
else
  doubles=null
fi
[ "$doubles" = "0" ] || [ "$doubles" = "null" ] || { echo "error: the f32 step calls $doubles soft-double routines" >&2; exit 1; }
cargo run -q --release -p skyarm-sim --example firmware_io -- compare "$MODEL" "$here/io" "$log" \
  "flash_kernels_bytes=$kernels" "flash_controller_bytes=$controller" "flash_estimator_bytes=$estimator" "flash_text_total_bytes=$total" "double_precision_calls=$doubles"
