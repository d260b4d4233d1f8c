#!/usr/bin/env bash
# The project's test command: set-up (Debian packages), then for each host preset a configure,
# a build and its CTest run. host-debug builds with ASan + UBSan; both build with -Werror.
# Usage: scripts/run_tests.sh            Exit status: non-zero on the first failing step.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh --no-build

jobs=$(nproc 2>/dev/null || echo 2)
start=$SECONDS
# The emulated arm64 board (host-release's vm_arm64_host_loop, tests/vm) runs the aarch64 cross
# builds of cmpc-fw and cmpc-plant: built first, so that the host trees' CTest finds them.
echo "== aarch64-linux-tools: cmpc-fw and cmpc-plant for the arm64 board VM"
cmake --preset aarch64-linux-tools
cmake --build --preset aarch64-linux-tools --parallel "${jobs}" --target cmpc-fw cmpc-fw-lockstep cmpc-plant cmpc-sil
for preset in host-debug host-release; do
  echo "== ${preset}: configure, build, test"
  cmake --preset "${preset}"
  cmake --build --preset "${preset}" --parallel "${jobs}"
  ctest --preset "${preset}" --parallel "${jobs}"
done
echo "== all presets passed in $((SECONDS - start)) s"

# == Cross targets (toolchain/README.md): aarch64 suites under qemu-user, the bare-metal Cortex-M7
# (double) and Cortex-M4F (float) images under qemu-system-arm compared with host-release's
# cmpc-sim, and the flash/RAM/stack/instruction budgets. Report: build/cross-check/report.md.
bash scripts/cross_check.sh build/host-release/tools/sim/cmpc-sim
