#!/usr/bin/env bash
# cmpc-physics end to end: a run writes cmpc-sil's CSVs, bus.log, physics.csv and summary.txt;
# cmpc-replay of that bus.log with the same config reproduces every setpoint the firmware sent to
# the physics node (the node speaks the project's protocol, the loop ran unchanged); bad options,
# keys and directories give one line on stderr and exit 2.
# Usage: physics_cli_test.sh <cmpc-physics> <cmpc-replay> <paper.toml>
set -u
phys=$1 replay=$2 cfg=$3
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
common=(--config "$cfg" --set controller.kind=c1 --set scenario.kind=sine --set gait.s_x=0 --set gait.s_y=0.04)

"$phys" run "${common[@]}" --set physics.model=monopod --out "$dir/run" > "$dir/run.txt" || fail "cmpc-physics exit $?"
grep -Eq '^c1: 130 of 130 ticks; contract: feasible at every tick; physics: upright, no physical failure$' "$dir/run.txt" \
  || fail "summary: $(cat "$dir/run.txt")"
for f in sine_c1_x.csv sine_c1_y.csv bus.log physics.csv summary.txt; do
  [ -s "$dir/run/c1/$f" ] || fail "missing $f"
done
[ "$(wc -l < "$dir/run/c1/sine_c1_x.csv")" = 131 ] || fail "sine_c1_x.csv rows"
[ "$(wc -l < "$dir/run/c1/physics.csv")" = 1301 ] || fail "physics.csv rows (1 ms steps)"
grep -q '^physical_failed = 0$' "$dir/run/c1/summary.txt" || fail "summary.txt"

out=$("$replay" "$dir/run/c1/bus.log" "${common[@]}" --out "$dir/rep") || fail "replay exit $?: $out"
echo "$out" | grep -Eq '^130 setpoints replayed, 130 in the log, 130 compared, 0 unmatched: largest difference 0 m' \
  || fail "replay: $out"

expect2() {
  "$@" > /dev/null 2> "$dir/err.txt"
  rc=$?
  [ $rc -eq 2 ] || fail "exit $rc for: $*"
  [ "$(wc -l < "$dir/err.txt")" -eq 1 ] || fail "not one line for: $* -> $(cat "$dir/err.txt")"
}
expect2 "$phys" run "${common[@]}" --out "$dir/run"                      # not empty, no --force
expect2 "$phys" run "${common[@]}" --set physics.nonsense=1 --out "$dir/x"
expect2 "$phys" run "${common[@]}" --set physics.model=tripod --out "$dir/x"
expect2 "$phys" run "${common[@]}" --set physics.solref=0.001 --out "$dir/x"   # below 2 dt
expect2 "$phys" run "${common[@]}" --set physics.dt=0.003 --out "$dir/x"       # not a divisor of 10 ms
expect2 "$phys" run "${common[@]}" --set physics.foot_x=nan --out "$dir/x"
expect2 "$phys" margins "${common[@]}" --scale huge --out "$dir/x"
expect2 "$phys" --bogus
echo "ok"
