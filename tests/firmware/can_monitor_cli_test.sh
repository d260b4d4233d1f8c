#!/usr/bin/env bash
# What a person reads of the controller's bus, from a cmpc-sil run's candump log:
# `cmpc-can decode` prints each value at its signal's resolution with its unit and the states
# and fault bits by name; `cmpc-can monitor LOG` (and `-` for stdin) shows the state, the
# faults and the diagnostics pages' counters; bad use gives one line on stderr and exit 2 or 3.
# Usage: can_monitor_cli_test.sh <cmpc-sil> <cmpc-can> <paper.toml>
set -u
sil=$1 can=$2 cfg=$3
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$sil" --config "$cfg" --set controller.kind=c1 --set scenario.kind=sine --out "$dir/sil" --no-timing > /dev/null \
  || fail "cmpc-sil exit code $?"
log=$dir/sil/bus.log

"$can" decode "$log" > "$dir/decode.txt" || fail "decode exit code $?"
# Positions at 1 um: at most six decimals and the unit, never a float's 17 digits.
grep -q ' RobotStateX ' "$dir/decode.txt" || fail "no RobotStateX decoded"
if grep -Eq 'ComPosition=-?[0-9]+\.[0-9]{7,}' "$dir/decode.txt"; then fail "more digits than the resolution"; fi
grep -Eq 'ComPosition=-?[0-9]+(\.[0-9]{1,6})?\[m\]' "$dir/decode.txt" || fail "ComPosition not in m at 1 um"
grep -Eq 'AccelY=-?[0-9]+(\.[0-9]{1,5})?\[m/s\^2\]' "$dir/decode.txt" || fail "AccelY not at 1e-5 m/s^2"
grep -q ' ControllerStatus .* State=2(running) FaultFlags=0() Latched=0()' "$dir/decode.txt" || fail "state by name"
grep -q ' SupervisorHeartbeat .* EnableRequest=1(on)' "$dir/decode.txt" || fail "heartbeat by name"
grep -q ' ControllerDiagnostics .* Page=0(ticks) Value=' "$dir/decode.txt" || fail "diagnostics page by name"

"$can" monitor "$log" > "$dir/monitor.txt" || fail "monitor exit code $?"
grep -q '^state    running' "$dir/monitor.txt" || fail "monitor state: $(head -5 "$dir/monitor.txt")"
grep -q '^faults   -' "$dir/monitor.txt" || fail "monitor faults"
grep -Eq 'ticks +[0-9]+' "$dir/monitor.txt" || fail "monitor: no diagnostics counters"
grep -Eq 'e2e_wrong_sequence +0' "$dir/monitor.txt" || fail "monitor: no E2E page"
grep -q 'supervisor heartbeat enable requested' "$dir/monitor.txt" || fail "monitor: heartbeat"
[ "$(wc -l < "$dir/monitor.txt")" -lt 40 ] || fail "monitor: not one screen"
"$can" monitor - < "$log" > "$dir/stdin.txt" || fail "monitor - exit code $?"
cmp -s "$dir/monitor.txt" "$dir/stdin.txt" || fail "monitor - differs from monitor LOG"

expect() {
  want=$1; shift
  "$@" > /dev/null 2> "$dir/err.txt"
  rc=$?
  [ $rc -eq "$want" ] || fail "exit $rc (want $want) for: $* -> $(cat "$dir/err.txt")"
  [ "$(wc -l < "$dir/err.txt")" -eq 1 ] || fail "not one line on stderr for: $* -> $(cat "$dir/err.txt")"
}
expect 2 "$can" monitor
expect 2 "$can" monitor "$log" --can vcan0
expect 2 "$can" monitor "$dir/missing.log"
expect 3 "$can" monitor --can cmpcnone0 --duration 1
expect 2 "$can" monitor "$log" --period-ms 0
echo ok
