#!/usr/bin/env bash
# cmpc-sil with a planner scenario as a user meets it (issue 18): a bad planner key or a gait the
# plan messages cannot carry is one line naming the key (exit 2); a firmware file whose gait does
# not come from the planner is refused naming planner.scenario; a start policy other than none is
# refused naming start.policy; a run writes plan.csv, plan_steps.csv and plan_ticks.csv (listed in
# the manifest) with every plan answered as its kind must be; footsteps_figure.py draws it (a PNG)
# and says which file is missing for a run without a planner (exit 2).
# cmpc-replay of a planner run's bus.log (the plans are on it) reproduces its setpoints exactly.
# Usage: planner_cli_test.sh <cmpc-sil> <robot-nao.toml> <footsteps_figure.py> <cmpc-replay>
set -u
sil=$1 robot=$2 plot=$3 replay=$4
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
. "$(dirname "$0")/cli_expect.sh"

for kv in "planner.scenario=sideways:planner.scenario" "planner.turn_radius=0.01:planner.turn_radius" \
          "planner.steps=0:planner.steps" "planner.event_at=-1:planner.event_at" "planner.restart_lead=0:planner.restart_lead"; do
  expect 2 "$sil" --set "${kv%%:*}" --out "$dir/bad"
  names "${kv##*:}"
done
expect 2 "$sil" --set planner.scenario=turn --set gait.T_ss=0.1005 --out "$dir/bad"
names "gait.T_ss: must be a whole number of ms"
expect 2 "$sil" --set planner.scenario=start_stop --set planner.pause=0.5 --out "$dir/bad"
names "planner.pause: must be longer than planner.restart_lead"
expect 2 "$sil" --set planner.scenario=turn --set start.policy=wait --out "$dir/bad"
names "start.policy: must be none with gait.source = planner"
expect 2 "$sil" --fw-config "$robot" --set planner.scenario=turn --out "$dir/bad"
names "planner.scenario: straight_walk in"
[ ! -e "$dir/bad" ] || [ -z "$(ls -A "$dir/bad")" ] || fail "a refused run wrote into --out"

# The overlap scenario: every plan answered as expected (the refused one in_single_stance).
expect 0 "$sil" --set planner.scenario=overlap --set controller.kind=c1 --no-timing --out "$dir/run"
for f in plan.csv plan_steps.csv plan_ticks.csv; do
  [ -s "$dir/run/$f" ] || fail "no $f"
  grep -qx "$f" "$dir/run/.cmpc-files" || fail "$f not in the manifest"
done
awk -F, 'NR > 1 && $9 != $11 { bad = 1; print "plan " $1 " " $2 ": " $9 " (expected " $11 ")" } END { exit bad }' \
  "$dir/run/plan.csv" || fail "a plan got an answer other than its kind's"
grep -q ',overlap,.*,in_single_stance,' "$dir/run/plan.csv" || fail "no refused overlap plan in plan.csv"
grep -q "planner: .* answers accepted [0-9]*, in_single_stance 1;" "$dir/out.txt" || fail "no planner line: $(cat "$dir/out.txt")"
[ "$(wc -l < "$dir/run/plan_ticks.csv")" -eq 261 ] || fail "plan_ticks.csv: not a row per tick (260)"

expect 0 "$replay" "$dir/run/bus.log" --set planner.scenario=overlap --set controller.kind=c1 --out "$dir/replay"
grep -q "260 setpoints replayed, 260 in the log, 260 compared, 0 unmatched: largest difference 0 m" "$dir/out.txt" ||
  fail "the replay differs: $(cat "$dir/out.txt")"

expect 0 /usr/bin/python3 "$plot" --run "$dir/run" --out "$dir/run.png"
[ "$(head -c 8 "$dir/run.png" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] || fail "not a PNG"
expect 0 "$sil" --no-timing --out "$dir/noplan"
expect 2 /usr/bin/python3 "$plot" --run "$dir/noplan" --out "$dir/noplan.png"
names "plan_steps.csv: no such file"
[ ! -e "$dir/noplan.png" ] || fail "a figure without its data"
echo "planner CLI: ok"
