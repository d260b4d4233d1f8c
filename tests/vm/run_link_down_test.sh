#!/usr/bin/env bash
# The loop's behaviour when its controller's link goes down and comes back, on the real driver
# (two kvaser_pci cards in the test VM; link_down_guest.sh runs the processes). Checked here from
# the firmware's summary line and the plant side's candump log:
#  - the firmware saw the outage: FaultFlags bit 0x0080 (bus off / down: recovery attempted), at
#    least one recovery, and the bus active again at exit;
#  - the robot was stopped while it could not be controlled: the stale state latched the loop's safe
#    stop (the summary's safe-stop entries >= 1; safety.safe_after_stale_ms=200 here; overruns
#    only counted);
#  - the outage is on the bus: the plant side's log has a gap of at least 0.5 s in the firmware's
#    ZmpSetpoint frames, and ZmpSetpoint and ControllerStatus frames after it (the loop resumed by
#    itself, in the safe mode it latched; only a supervisor ResetFaults leaves that).
# Usage: run_link_down_test.sh --fw BIN --plant BIN --config FILE --fw-config FILE --cache DIR
#          --work DIR --artifacts DIR [--timeout S]
# --config is the plant's (the simulator's file), --fw-config the firmware's (config/robot-nao.toml,
# with the rig's keys over it through cmpc-fw --print-config).
# Exit status 0 pass, 1 fail, 77 skip (the kernel package cannot be fetched).
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
fw="" plant="" config="" fw_config="" cache="" work="" art="" timeout_s=180
while [ $# -gt 0 ]; do
  case "$1" in
    --fw) fw=$2; shift 2 ;;
    --plant) plant=$2; shift 2 ;;
    --config) config=$2; shift 2 ;;
    --fw-config) fw_config=$2; shift 2 ;;
    --cache) cache=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    --artifacts) art=$2; shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    *) echo "link-down: FAIL: unknown argument '$1'"; exit 1 ;;
  esac
done
fail() { echo "link-down: FAIL: $*"; exit 1; }
for v in fw plant; do [ -x "${!v}" ] || fail "--$v '${!v}' missing or not executable (build it first)"; done
[ -f "$config" ] || fail "--config '$config' missing"
[ -f "$fw_config" ] || fail "--fw-config '$fw_config' missing"
[ -n "$cache" ] && [ -n "$work" ] && [ -n "$art" ] || fail "--cache, --work and --artifacts are required"
stage=$work/stage
mkdir -p "$stage" || fail "cannot create '$stage'"
cp "$fw" "$stage/cmpc-fw" && cp "$plant" "$stage/cmpc-plant" && cp "$config" "$stage/config.toml" || fail "cannot stage"
# 3.25 s of walk (the study's sustained protocol); overruns under emulation only counted; the rig
# has no supervisor (setpoints from the start).
printf '%s\n' scenario.kind=sine controller.kind=c1 gait.steps=20 >"$stage/host_loop.args"
"$fw" --config "$fw_config" --set gait.steps=20 --set safety.overrun_limit=0 --set safety.safe_after_stale_ms=200 \
  --set safety.start_enabled=true --print-config >"$stage/fw.toml" 2>"$work/fw_config.err" ||
  fail "cmpc-fw --print-config refused $fw_config: $(cat "$work/fw_config.err")"
bash "$here/run_vm_test.sh" --cache "$cache" --work "$work/vm" --timeout "$timeout_s" --memory 512 --can-controllers 2 \
  --hook "$here/link_down_guest.sh" --artifacts "$art" --hook-file "$stage/cmpc-fw" --hook-file "$stage/cmpc-plant" \
  --hook-file "$stage/config.toml" --hook-file "$stage/fw.toml" --hook-file "$stage/host_loop.args" | tee "$work/vm.txt"
status=${PIPESTATUS[0]}
[ "$status" -eq 77 ] && exit 77
[ "$status" -eq 0 ] || fail "the run in the VM failed (output above)"
summary=$(grep '^cmpc-fw: ticks' "$art/fw.txt" | tail -n 1)
[ -n "$summary" ] || fail "cmpc-fw printed no summary"
echo "link-down: firmware summary (under emulation): $summary"
# cmpc-fw runs with --rt as a robot's would: as root in the VM each step applies, so no warning.
if grep -q 'not applied' "$art/fw.txt"; then fail "cmpc-fw --rt: $(grep 'not applied' "$art/fw.txt" | head -n 3)"; fi
grep -q '^cmpc-fw: real-time: SCHED_FIFO priority [0-9]*, memory locked, stack prefaulted$' "$art/fw.txt" ||
  fail "cmpc-fw --rt did not say that SCHED_FIFO and the memory lock applied"
flags=$(sed -n 's/.*(flags 0x\([0-9a-f]*\)).*/\1/p' <<<"$summary")
[ -n "$flags" ] || fail "no flags in the summary"
(( (16#$flags & 0x0080) != 0 )) || fail "FaultFlags 0x$flags: no bus off / down (0x0080) although can0 went down"
# "safe-mode entries" before the loop's state machine, "safe-stop entries" since.
entries=$(sed -n 's/.*safe-\(mode\|stop\) entries \([0-9]*\).*/\2/p' <<<"$summary")
[ "${entries:-0}" -ge 1 ] || fail "the loop never entered its safe stop although its robot state went stale"
recoveries=$(sed -n 's/.*recoveries \([0-9]*\) (\([0-9]*\) attempts).*/\1/p' <<<"$summary")
[ "${recoveries:-0}" -ge 1 ] || fail "the bus was never recovered"
grep -q 'bus can0 active' <<<"$summary" || fail "can0 is not active at exit"
# The plant side's log: (time) can1 ID#DATA. The firmware's frames at the protocol's base 0x100.
/usr/bin/python3 - "$art/can1.log" <<'PY' || fail "the plant side's log does not show the outage and the resumption"
import sys
zmp, status = [], []
for line in open(sys.argv[1]):
    p = line.split()
    if len(p) != 3 or "#" not in p[2]:
        continue
    t = float(p[0].strip("()"))
    cid = int(p[2].split("#")[0], 16)
    (zmp if cid == 0x120 else status if cid == 0x128 else []).append(t)
if len(zmp) < 2:
    print("link-down: fewer than two ZmpSetpoint frames on can1"); sys.exit(1)
gaps = [(b - a, i) for i, (a, b) in enumerate(zip(zmp, zmp[1:]))]
gap, i = max(gaps)
after = len(zmp) - (i + 1)
status_after = sum(1 for t in status if t > zmp[i + 1])
print(f"link-down: can1 log: {len(zmp)} setpoints, largest gap {gap:.3f} s, then {after} setpoints and {status_after} status frames")
sys.exit(0 if gap >= 0.5 and after >= 20 and status_after >= 20 else 1)
PY
echo "link-down: PASS (artifacts in $art)"
