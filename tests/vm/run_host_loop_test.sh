#!/usr/bin/env bash
# Issue 8's host-side loop on real SocketCAN: cmpc-plant and the firmware loop (cmpc-fw-lockstep) on vcan0 (in the test VM, or
# natively when this kernel has CAN) running the paper's sine scenario at 100 Hz with candump
# recording; then on the build machine: the plant's CSVs against cmpc-sil's, the log decoded with
# the project's DBC through python3-canmatrix, and replayed through cmpc-replay.
#
# Usage: run_host_loop_test.sh --fw BIN --fw-lockstep BIN --plant BIN --sil BIN --replay BIN
#          --config FILE --fw-config FILE --dbc FILE --cache DIR --work DIR --artifacts DIR
#          [--timeout S] [--zmp-tol M] [--set k=v ...] [--fw-set k=v ...]
#          [--arch amd64|arm64]   (arm64: --fw-lockstep and --plant are the aarch64 cross builds, run
#                                 in the emulated arm64 board; --fw, --sil and --replay stay this
#                                 machine's)
#          [--can-controllers 2]  (the loop on two kvaser_pci cards, can0 and can1, configured as
#                                 on a board: see host_loop_guest.sh)
# --config is the simulator's file (the plant, cmpc-sil's plant side); --fw-config the firmware's
# (config/robot-nao.toml): this machine's `cmpc-fw --print-config` (--fw) with the rig's --fw-set
# keys writes the file that cmpc-fw-lockstep (the firmware's loop behind the lock-step harness),
# cmpc-sil --fw-config and cmpc-replay --fw-config all run with.
# Exit status 77 (a CTest skip) when run_vm_test.sh cannot fetch the guest's kernel.
# The artifacts directory keeps the run: bus.log, plant/, sil/, replay/, bus_decoded.csv, fw.txt.
# Pass/fail: both processes exit 0 in lock-step (cmpc-plant --lockstep, cmpc-fw-lockstep: the
# plant starts on the firmware's first status frame and steps on its status for each period, the
# firmware releases each tick on the plant's frames, so both count the same ticks from the same
# origin however slow a tick is under emulation); the bus was recorded; the log decodes with the
# DBC through canmatrix; every ZMP the plant applied is a setpoint of the log; the plant's CSVs
# match cmpc-sil's (same ticks, ZMP within --zmp-tol, same first infeasible tick); cmpc-replay
# --lockstep of the log reproduces every logged setpoint (tolerance 0, bit for bit).
# With a planner scenario (--set planner.scenario=... and --fw-set gait.source=planner: cmpc-plant's
# planner node sends the gait as footstep plans) also check_planner_log.py: the planner's frames
# on the bus are cmpc-sil's byte for byte, the controller's PlanStatus are cmpc-sil's tick for
# tick, and the plant's plan.csv and plan_steps.csv (the plans, their answers and the ticks that
# answered) are cmpc-sil's.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
fw="" fw_lockstep="" plant="" sil="" replay="" config="" fw_config="" dbc="" cache="" work="" art="" timeout_s=180 zmp_tol=""
arch=amd64 controllers=0
# The paper's sine scenario with C1 (the simulator's keys, for the plant and cmpc-sil).
sets=(scenario.kind=sine controller.kind=c1)
# The rig's firmware keys over the robot file: the rig has no supervisor, so setpoints flow from the
# start (never on a robot). Under emulation a tick can take tens of ms: overruns must not end the
# run in the safe stop (overrun_limit 0 only counts them), nor a late state (1 s, not 50 ms); in
# lock-step both are on the tick's nominal time and stay unused, set for a run without it.
fw_sets=(safety.start_enabled=true safety.overrun_limit=0 safety.safe_after_stale_ms=1000)
while [ $# -gt 0 ]; do
  case "$1" in
    --fw) fw=$2; shift 2 ;;
    --fw-lockstep) fw_lockstep=$2; shift 2 ;;
    --fw-config) fw_config=$2; shift 2 ;;
    --fw-set) fw_sets+=("$2"); shift 2 ;;
    --plant) plant=$2; shift 2 ;;
    --sil) sil=$2; shift 2 ;;
    --replay) replay=$2; shift 2 ;;
    --config) config=$2; shift 2 ;;
    --dbc) dbc=$2; shift 2 ;;
    --cache) cache=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    --artifacts) art=$2; shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    --zmp-tol) zmp_tol=$2; shift 2 ;;
    --set) sets+=("$2"); shift 2 ;;
    --arch) arch=$2; shift 2 ;;
    --can-controllers) controllers=$2; shift 2 ;;
    *) echo "host-loop: FAIL: unknown argument '$1'"; exit 1 ;;
  esac
done
fail() { echo "host-loop: FAIL: $*"; exit 1; }
build_hint="build it first"
[ "$arch" = arm64 ] && build_hint="build it first: cmake --preset aarch64-linux-tools && cmake --build --preset aarch64-linux-tools --target cmpc-fw-lockstep cmpc-plant"
for v in fw_lockstep plant; do [ -x "${!v}" ] || fail "--${v/_/-} '${!v}' missing or not executable ($build_hint)"; done
for v in fw sil replay; do [ -x "${!v}" ] || fail "--$v '${!v}' missing or not executable (build it first)"; done
for v in config fw_config dbc; do [ -f "${!v}" ] || fail "--${v/_/-} '${!v}' missing"; done
[ -n "$cache" ] && [ -n "$work" ] && [ -n "$art" ] || fail "--cache, --work and --artifacts are required"
# The tolerance on ZMP. In lock-step both runs feed the same quantised frames at the same ticks
# through the same code, so they agree bit for bit (measured: 0 m). The one difference allowed is
# one step of the setpoint's own quantisation (1e-6 m, hal/protocol/messages.md): a last-ulp
# difference of the guest's libm (QEMU's CPU model lacks the host's FMA/AVX2, so glibc may pick
# other sin/cos variants for the scenario) rounding one setpoint to the neighbouring step. A
# difference in a state or acceleration frame's rounding moves the controller's output by more
# and fails the test, as it should: the runs would then no longer be the same experiment.
[ -n "$zmp_tol" ] || zmp_tol=1e-6

mkdir -p "$work/stage" || fail "cannot create '$work/stage'"
stage=$work/stage
fw_set_args=()
for kv in "${fw_sets[@]}"; do fw_set_args+=(--set "$kv"); done
"$fw" --config "$fw_config" "${fw_set_args[@]}" --print-config >"$stage/fw.toml" 2>"$work/fw_config.err" ||
  fail "cmpc-fw --print-config refused $fw_config: $(cat "$work/fw_config.err")"
cp "$fw_lockstep" "$stage/cmpc-fw-lockstep" && cp "$plant" "$stage/cmpc-plant" && cp "$config" "$stage/config.toml" ||
  fail "cannot stage the host-loop files"
printf '%s\n' "${sets[@]}" >"$stage/host_loop.args"
# An upper limit only: the guest stops the firmware once the plant has run its scenario.
echo 10 >"$stage/host_loop.duration"

# 512 MiB: a sanitised (host-debug) cmpc-fw and cmpc-plant with libasan do not fit in 256.
t_start=${EPOCHREALTIME}
bash "$here/run_vm_test.sh" --cache "$cache" --work "$work/vm" --timeout "$timeout_s" --memory 512 --arch "$arch" --can-controllers "$controllers" \
  --hook "$here/host_loop_guest.sh" --artifacts "$art" \
  --hook-file "$stage/cmpc-fw-lockstep" --hook-file "$stage/cmpc-plant" --hook-file "$stage/config.toml" \
  --hook-file "$stage/fw.toml" \
  --hook-file "$stage/host_loop.args" --hook-file "$stage/host_loop.duration" | tee "$work/vm.txt"
vm_status=${PIPESTATUS[0]}
[ "$vm_status" -eq 77 ] && exit 77
[ "$vm_status" -eq 0 ] || fail "the loop on the VM's bus failed (output above)"
where="native"
grep '^vm-test: path: QEMU VM' "$work/vm.txt" >/dev/null && where="under emulation: not performance figures"
[ -s "$art/bus.log" ] || fail "no candump log came back from the run"
ls "$art"/plant/*.csv >/dev/null 2>&1 || fail "the plant wrote no CSVs"
grep -h . "$art/fw.txt" | tail -n 1 | sed "s/^/host-loop: firmware summary ($where): /"
# The plant's summary line, and with a planner the planner node's after it.
grep -h '^cmpc-plant' "$art/plant.txt" | sed "s/^/host-loop: plant summary ($where): /"
grep -h '^vm-test: boot' "$work/vm.txt" | sed 's/^vm-test: /host-loop: VM /'

set_args=()
planner=0
for kv in "${sets[@]}"; do
  set_args+=(--set "$kv")
  case "$kv" in planner.scenario=none) planner=0 ;; planner.scenario=*) planner=1 ;; esac
done
/usr/bin/python3 "$here/decode_log_canmatrix.py" --dbc "$dbc" --log "$art/bus.log" --csv "$art/bus_decoded.csv" ||
  fail "the candump log does not decode with $dbc"
/usr/bin/python3 "$here/check_plant_vs_log.py" "$art/bus_decoded.csv" "$art/plant" ||
  fail "the plant applied ZMP values that are not the firmware's setpoints on the bus"

"$sil" --config "$config" "${set_args[@]}" --fw-config "$stage/fw.toml" --out "$art/sil" --no-timing >"$art/sil.txt" 2>&1 ||
  fail "cmpc-sil failed: $(tail -n 1 "$art/sil.txt")"
/usr/bin/python3 "$here/compare_runs.py" "$art/sil" "$art/plant" --zmp-tol "$zmp_tol" ||
  fail "the plant on vcan does not match cmpc-sil (ZMP tolerance $zmp_tol m, same first infeasible tick)"
if [ $planner -eq 1 ]; then
  /usr/bin/python3 "$here/check_planner_log.py" --dbc "$dbc" --log "$art/bus.log" --ref-log "$art/sil/bus.log" \
    --plant "$art/plant" --sil "$art/sil" ||
    fail "the planner's run on the bus does not equal cmpc-sil's (its frames, PlanStatus or plan.csv)"
fi
if "$replay" "$art/bus.log" --lockstep --config "$config" "${set_args[@]}" --fw-config "$stage/fw.toml" --out "$art/replay" >"$art/replay.txt" 2>&1; then
  tail -n 1 "$art/replay.txt" | sed 's/^/host-loop: replay: /'
else
  sed 's/^/host-loop: replay: /' "$art/replay.txt"
  fail "cmpc-replay --lockstep does not reproduce the recorded setpoints"
fi
echo "host-loop: PASS (whole test $(awk -v a="$t_start" -v b="${EPOCHREALTIME}" 'BEGIN { printf "%.1f", b - a }') s; artifacts in $art)"
