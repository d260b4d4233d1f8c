#!/usr/bin/env bash
# CI step for the cross targets (called at the end of scripts/run_tests.sh, after host-release):
#  1. aarch64 Linux: cross-build every suite and run it under qemu-aarch64-static (ctest preset);
#     armhf too when CMPC_CROSS_ARMHF=1.
#  2. The host's `cmpc-sim run` of the sine and random scenarios (the reference traces).
#  3. Bare metal: the Cortex-M7 (double) and Cortex-M4F (float) images under qemu-system-arm with
#     -icount shift=0; tests/cross/baremetal_check.py compares each run with the host, counts
#     instructions per tick, checks the image for heap/exception symbols and unwinding tables,
#     and checks RAM (static + worst-case stack) against its budget. The heap guard must fail to link.
# Writes build/cross-check/report.md. Usage: scripts/cross_check.sh [path/to/cmpc-sim]
# Exit status: 0 all checks passed, 1 a check failed, 2 missing input (cmpc-sim not built).
set -euo pipefail
cd "$(dirname "$0")/.."

sim=${1:-build/host-release/tools/sim/cmpc-sim}
if [ ! -x "$sim" ]; then
  echo "cross_check: $sim is not built (build the host-release preset first)" >&2
  exit 2
fi
jobs=$(nproc 2>/dev/null || echo 2)
out=build/cross-check
rm -rf "$out"
mkdir -p "$out"
start=$SECONDS
timing=()

linux_presets=(aarch64-linux)
[ "${CMPC_CROSS_ARMHF:-0}" = "1" ] && linux_presets+=(armhf-linux)
for preset in "${linux_presets[@]}"; do
  t=$SECONDS
  echo "== ${preset}: configure, build, test under qemu-user"
  cmake --preset "$preset"
  cmake --build --preset "$preset" --parallel "$jobs"
  ctest --preset "$preset" --parallel "$jobs"
  timing+=("${preset}: $((SECONDS - t)) s")
done

t=$SECONDS
echo "== host reference runs (cmpc-sim run, sine and random)"
for scenario in sine random; do
  "$sim" run --set scenario.kind="$scenario" --no-timing --out "$out/host/$scenario" >/dev/null
done
timing+=("host reference: $((SECONDS - t)) s")

status=0
# preset board precision tolerance(m) ram-budget(B) extra checks
targets=(
  "cortex-m7 mps2-an500 double 1e-9 65536 --same-fail --instr-budget 1000000"
  "cortex-m4f mps2-an386 float 1e-4 40960"
)
for spec in "${targets[@]}"; do
  read -r preset board precision tol ram extra <<<"$spec"
  t=$SECONDS
  echo "== ${preset}: build the image, run it on ${board}, compare with the host"
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" --target cmpc-bm
  elf=build/$preset/firmware/baremetal/cmpc-bm.elf
  csv=$out/$preset.csv
  set +e
  timeout 600 qemu-system-arm -M "$board" -nographic -monitor none -serial none \
    -semihosting-config enable=on,target=native,chardev=semihost -chardev file,id=semihost,path="$csv" \
    -icount shift=0 -kernel "$elf"
  rc=$?
  set -e
  if [ "$rc" -ne 0 ]; then
    echo "cross_check: ${preset}: the image exited with status ${rc} (main's return value, or a fault: 254)" >&2
    status=1
  fi
  # shellcheck disable=SC2086  # $extra holds several options
  python3 tests/cross/baremetal_check.py --name "$preset on $board" --csv "$csv" --elf "$elf" \
    --ci-dir "build/$preset/firmware/baremetal" --host-dir "$out/host" --precision "$precision" \
    --tol "$tol" --ram-budget "$ram" --report "$out/$preset.md" $extra || status=1
  timing+=("${preset}: $((SECONDS - t)) s")
done

echo "== heap guard: an image calling malloc must fail to link"
if cmake --build build/cortex-m7 --target cmpc-bm-heap-probe >"$out/heap_probe.log" 2>&1; then
  echo "cross_check: the heap probe linked: the linker script no longer stops heap use" >&2
  status=1
elif ! grep -q "undefined reference to \`_sbrk'" "$out/heap_probe.log"; then
  echo "cross_check: the heap probe failed for another reason:" >&2
  tail -5 "$out/heap_probe.log" >&2
  status=1
else
  echo "heap probe: link failed on the undefined _sbrk, as it must"
fi

{
  echo "# Cross targets: bare-metal runs and budgets"
  echo
  echo "Produced by scripts/cross_check.sh. Times: ${timing[*]}; total $((SECONDS - start)) s."
  echo
  cat "$out"/cortex-m7.md "$out"/cortex-m4f.md 2>/dev/null || true
} >"$out/report.md.tmp"
mv "$out/report.md.tmp" "$out/report.md"
echo "== cross checks $([ $status -eq 0 ] && echo passed || echo FAILED) in $((SECONDS - start)) s (${timing[*]}); report: $out/report.md"
exit $status
