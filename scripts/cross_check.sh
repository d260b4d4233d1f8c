#!/usr/bin/env bash
# CI step for the cross targets (called at the end of scripts/run_tests.sh, after host-release):
#  1. aarch64 Linux: cross-build every suite and run it under qemu-aarch64-static (ctest preset);
#     armhf too when CMPC_CROSS_ARMHF=1 (none with CMPC_CROSS_SKIP_LINUX=1).
#  2. The host's `cmpc-sim run` of the sine and random scenarios (the reference traces).
#  3. Bare metal: the Cortex-M7 (double) and Cortex-M4F (float) test images (tests/cross/baremetal),
#     core (cmpc-bm) and firmware loop (cmpc-bm-loop), under qemu-system-arm with
#     -icount shift=0; tests/cross/baremetal_check.py compares each run with the host, counts
#     instructions per tick, checks the image for heap/exception symbols and unwinding tables,
#     and checks RAM (static + worst-case stack) against its budget. The heap guard must fail to link.
#  4. The aarch64 board: cmpc-sil built for aarch64 (preset aarch64-linux-tools) in the emulated
#     arm64 Linux board (tests/vm/run_vm_test.sh --arch arm64) under qemu-system-aarch64 -icount
#     shift=0, where the thread CPU time it reports per loop tick counts instructions; a calibration
#     loop of 4,000,000 instructions checks that reading (within 2 %). Skipped, and said so in the
#     report, when Debian's arm64 kernel cannot be fetched.
#  5. The board images (firmware/baremetal/boards/mps2: loop + port + constexpr configuration, no
#     plant), both targets: built, not run (a board loops forever), checked for flash, RAM (static
#     + the call graph's worst-case stack), heap/exception symbols and unwinding tables; the same
#     image without its port must fail to link on the missing port functions.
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
[ "${CMPC_CROSS_SKIP_LINUX:-0}" = "1" ] && linux_presets=()  # bare metal only (development)
for preset in ${linux_presets[@]+"${linux_presets[@]}"}; do
  t=$SECONDS
  echo "== ${preset}: configure, build, test under qemu-user"
  cmake --preset "$preset"
  # Only the suites the test preset runs (its filter leaves some out): not the tools, fuzzers or
  # excluded suites. A registered test here is a suite executable of the same name, or a stub that
  # reports a skip (tests/physics without MuJoCo for this target), which has nothing to build.
  mapfile -t registered < <(ctest --preset "$preset" -N | awk '/Test +#/ {print $3}')
  mapfile -t suites < <(comm -12 <(printf '%s\n' "${registered[@]}" | sort) \
    <(ninja -C "build/$preset" -t targets all | sed -n 's/^\([A-Za-z0-9_.-]*\): .*/\1/p' | sort -u))
  if [ "${#suites[@]}" -eq 0 ]; then
    echo "cross_check: ${preset}: the test preset lists no test" >&2
    exit 1
  fi
  cmake --build --preset "$preset" --parallel "$jobs" --target "${suites[@]}"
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
# Tolerances against the host: double 1e-9 m (measured: bit-identical but for one 1.4e-17);
# float 1e-4 m: single precision carries 7 digits, the float solver's scaled KKT residuals are
# accepted up to 1e-4 (tests/solver float suite), measured 3.6e-6 m at most over the 1040 lines, so
# 1e-4 m (0.1 mm, ~30x the measured) is tight enough to catch a wrong formula and loose enough
# for rounding; the firmware loop 2e-5 m: the CAN protocol's 1 um quanta (tests/firmware's SIL
# tolerance, same reasoning); the float loop image (float controllers, double plant and protocol)
# 1e-4 m, the float core image's tolerance, which covers the protocol's 2e-5 m too (measured
# 6.8e-6 m at most, up to each run's first infeasible tick). Every image's RAM
# budget and no-unwind check are strict (the loop keeps a target-sized compute histogram and
# divides nothing in 64 bits).
loop_targets="--indirect-targets=(BareMetalCanBus|BareMetalClock|InstructionClock|_GLOBAL__sub_I)"
# preset image board precision tolerance(m) ram-budget(B) extra checks
targets=(
  "cortex-m7 cmpc-bm mps2-an500 double 1e-9 65536 --same-fail --instr-budget 1000000"
  "cortex-m4f cmpc-bm mps2-an386 float 1e-4 40960"
  "cortex-m7 cmpc-bm-loop mps2-an500 double 2e-5 65536 --same-fail --until-fail $loop_targets"
  "cortex-m4f cmpc-bm-loop mps2-an386 float 1e-4 40960 --until-fail $loop_targets"
)
reports=()
for spec in "${targets[@]}"; do
  read -r preset image board precision tol ram extra <<<"$spec"
  t=$SECONDS
  echo "== ${preset}: build ${image}, run it on ${board}, compare with the host"
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" --target "$image"
  elf=build/$preset/tests/cross/baremetal/$image.elf
  ci_libs=""
  [ "$image" = cmpc-bm-loop ] && for d in firmware/CMakeFiles/cmpc_firmware.dir hal/baremetal/CMakeFiles/cmpc_hal_baremetal.dir \
    hal/protocol/CMakeFiles/cmpc_can_protocol.dir; do ci_libs+=" --ci-dir build/$preset/$d"; done
  csv=$out/$preset-$image.csv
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
  python3 tests/cross/baremetal_check.py --name "$image on $preset ($board)" --csv "$csv" --elf "$elf" \
    --ci-dir "build/$preset/tests/cross/baremetal/CMakeFiles/$image.dir" $ci_libs --host-dir "$out/host" \
    --precision "$precision" --tol "$tol" --ram-budget "$ram" --report "$out/$preset-$image.md" $extra || status=1
  reports+=("$out/$preset-$image.md")
  timing+=("${preset} ${image}: $((SECONDS - t)) s")
done

# The board images: not run (a board's main loops forever on its bus); memory and symbols. Budgets:
# the RAM of the boards the test images use (64 KiB M7, 40 KiB M4F); flash 128 KiB, the smallest
# flash of the Cortex-M4F/M7 parts a robot board would carry this on (measured use below).
boards=(
  "cortex-m7 cmpc-board-mps2 double 65536 131072"
  "cortex-m4f cmpc-board-mps2 float 40960 131072"
)
board_libs="firmware/CMakeFiles/cmpc_firmware.dir hal/baremetal/CMakeFiles/cmpc_hal_baremetal.dir hal/protocol/CMakeFiles/cmpc_can_protocol.dir"
for spec in "${boards[@]}"; do
  read -r preset image precision ram flash <<<"$spec"
  t=$SECONDS
  echo "== ${preset}: build the board image ${image} (no plant), check its budgets"
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" --target "$image"
  ci_args=(--ci-dir "build/$preset/firmware/baremetal/CMakeFiles/$image.dir")
  for d in $board_libs; do ci_args+=(--ci-dir "build/$preset/$d"); done
  python3 tests/cross/baremetal_check.py --no-run --name "$image on $preset (not run)" \
    --elf "build/$preset/firmware/baremetal/$image.elf" "${ci_args[@]}" --precision "$precision" --tol 0 \
    --ram-budget "$ram" --flash-budget "$flash" --report "$out/$preset-$image.md" \
    "--indirect-targets=(BareMetalCanBus|BareMetalClock)" || status=1
  reports+=("$out/$preset-$image.md")
  timing+=("${preset} ${image}: $((SECONDS - t)) s")
done

# expect_link_failure TARGET SYMBOL WHAT: TARGET must fail to link, on an undefined SYMBOL.
expect_link_failure() {
  local target=$1 symbol=$2 what=$3 log="$out/$1.log"
  if cmake --build build/cortex-m7 --target "$target" >"$log" 2>&1; then
    echo "cross_check: $target linked: $what" >&2
    status=1
  elif ! grep -q "undefined reference to \`$symbol'" "$log"; then
    echo "cross_check: $target failed for another reason:" >&2
    tail -5 "$log" >&2
    status=1
  else
    echo "$target: link failed on the undefined $symbol, as it must"
  fi
}
echo "== port guard: the board image without its port must fail to link on the port functions"
expect_link_failure cmpc-board-port-probe cmpc_port_can_init "hal/baremetal has port defaults again (review I3: they hang)"
t=$SECONDS
echo "== aarch64 board: the loop tick in instructions (cmpc-sil in the arm64 VM, -icount shift=0)"
board_md=$out/aarch64-board.md
cmake --preset aarch64-linux-tools >/dev/null
cmake --build --preset aarch64-linux-tools --parallel "$jobs" --target cmpc-sil
aarch64-linux-gnu-gcc -O2 -static -o "$out/icount_calibration" tests/vm/icount_calibration.c
mkdir -p "$out/arm64-icount/stage"
cp config/paper.toml "$out/arm64-icount/stage/config.toml"
set +e
bash tests/vm/run_vm_test.sh --arch arm64 --icount --memory 512 --timeout 900 --cache build/host-release/vm-cache \
  --work "$out/arm64-icount/vm" --artifacts "$out/arm64-icount/out" --hook tests/vm/icount_guest.sh \
  --hook-file "$out/icount_calibration" --hook-file build/aarch64-linux-tools/tools/sil/cmpc-sil \
  --hook-file "$out/arm64-icount/stage/config.toml" >"$out/arm64-icount.log" 2>&1
rc=$?
set -e
tail -n 3 "$out/arm64-icount.log"
if [ "$rc" -eq 77 ]; then
  printf '## aarch64 board (emulated)\n\nSkipped: %s\n\n' "$(grep -m1 'vm-test: SKIP' "$out/arm64-icount.log")" >"$board_md"
elif [ "$rc" -ne 0 ] || ! python3 tests/cross/aarch64_board_report.py "$out/arm64-icount/out/icount.txt" >"$board_md"; then
  echo "cross_check: the aarch64 board's instruction count failed (log: $out/arm64-icount.log)" >&2
  status=1
fi
reports+=("$board_md")
timing+=("aarch64 board: $((SECONDS - t)) s")

echo "== heap guard: an image calling malloc must fail to link"
expect_link_failure cmpc-bm-heap-probe _sbrk "the linker script no longer stops heap use"

{
  echo "# Cross targets: bare-metal runs and budgets"
  echo
  echo "Produced by scripts/cross_check.sh. Times: ${timing[*]}; total $((SECONDS - start)) s."
  echo
  cat "${reports[@]}" 2>/dev/null || true
} >"$out/report.md.tmp"
mv "$out/report.md.tmp" "$out/report.md"
echo "== cross checks $([ $status -eq 0 ] && echo passed || echo FAILED) in $((SECONDS - start)) s (${timing[*]}); report: $out/report.md"
exit $status
