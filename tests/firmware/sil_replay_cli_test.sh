#!/usr/bin/env bash
# cmpc-sil and cmpc-replay end to end: the SIL run writes the simulator's CSVs (same names and
# header as cmpc-sim run) and a candump log; replaying that log with the same config reproduces
# every setpoint (difference 0, exit 0); with another config the difference is reported and the
# exit code is 1; bad options, configs and logs give one line on stderr and exit code 2.
# Usage: sil_replay_cli_test.sh <cmpc-sil> <cmpc-replay> <cmpc-sim> <paper.toml>
set -u
sil=$1 replay=$2 simtool=$3 cfg=$4
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$sil" --config "$cfg" --set controller.kind=c1 --set scenario.kind=sine --out "$dir/sil" --no-timing > "$dir/sil.txt" \
  || fail "cmpc-sil exit code $?"
grep -Eq '^c1: 130 ticks; tick compute \(cpu\) median [0-9.]+ us, p99 [0-9.]+ us, max [0-9.]+ us; iteration-cap hits 0$' "$dir/sil.txt" \
  || fail "summary: $(cat "$dir/sil.txt")"
"$simtool" run --config "$cfg" --set controller.kind=c1 --set scenario.kind=sine --out "$dir/sim" --no-timing > /dev/null \
  || fail "cmpc-sim"
for f in sine_c1_x.csv sine_c1_y.csv; do
  [ -f "$dir/sil/$f" ] || fail "missing $f"
  [ "$(head -n 1 "$dir/sil/$f")" = "$(head -n 1 "$dir/sim/$f")" ] || fail "$f header differs from cmpc-sim run's"
  [ "$(wc -l < "$dir/sil/$f")" = "$(wc -l < "$dir/sim/$f")" ] || fail "$f rows differ from cmpc-sim run's"
done
[ -s "$dir/sil/bus.log" ] || fail "no bus.log"

out=$("$replay" "$dir/sil/bus.log" --config "$cfg" --set controller.kind=c1 --set scenario.kind=sine --out "$dir/rep") \
  || fail "replay exit code $?: $out"
echo "$out" | grep -Eq '^130 setpoints replayed, 130 in the log, 130 compared, 0 unmatched: largest difference 0 m' || fail "replay: $out"
[ "$(wc -l < "$dir/rep/setpoints.csv")" = 131 ] || fail "setpoints.csv rows"

# Another controller (w_prev) replays to other setpoints: reported, exit 1.
"$replay" "$dir/sil/bus.log" --config "$cfg" --set controller.kind=c1 --set horizon.w_prev=5 --out "$dir/rep2" \
  > /dev/null 2> "$dir/err.txt"
[ $? -eq 1 ] || fail "a different controller must exit 1"
grep -q 'setpoints differ' "$dir/err.txt" || fail "difference not reported: $(cat "$dir/err.txt")"

# Bad inputs: one line, exit 2.
expect2() {
  "$@" > /dev/null 2> "$dir/err.txt"
  rc=$?
  [ $rc -eq 2 ] || fail "exit $rc for: $*"
  [ "$(wc -l < "$dir/err.txt")" -eq 1 ] || fail "not one line for: $* -> $(cat "$dir/err.txt")"
}
echo "garbage" > "$dir/bad.log"
expect2 "$replay" "$dir/bad.log" --config "$cfg" --set controller.kind=c1 --out "$dir/x"
expect2 "$replay" "$dir/missing.log" --config "$cfg" --set controller.kind=c1 --out "$dir/x"
expect2 "$sil" --config "$cfg" --set firmware.accel_sources=9 --out "$dir/x"
expect2 "$sil" --config "$cfg" --set firmware.nonsense=1 --out "$dir/x"
expect2 "$sil" --config "$cfg" --fault explode=5 --out "$dir/x"
expect2 "$sil" --config "$cfg" --bogus
echo "ok"
