#!/usr/bin/env bash
# scripts/plots/physics_report.py on a small results tree made the way scripts/run_physics.sh makes
# it (two runs, margin searches on a two-value grid, one sensitivity variant): report.md holds the
# tables with the runs' own numbers and its figures exist; without runs/ it says so and exits 2.
# Usage: physics_report_test.sh <cmpc-physics> <repo root>
set -u
phys=$1 root=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
res=$dir/physics
mkdir -p "$res/runs"
"$phys" run --config "$root/config/paper.toml" --set physics.model=monopod --set gait.s_x=0 --set gait.s_y=0.04 \
  --set scenario.kind=sine --out "$res/runs/monopod_sine" > /dev/null || fail "monopod run"
"$phys" run --config "$root/config/physics_walk.toml" --set scenario.kind=sine --set gait.steps=2 \
  --out "$res/runs/walk_sine" > /dev/null || fail "walk run"
small=(--set margins.amplitude_max=0.2 --set margins.frequency_max=0.5 --set gait.steps=2)
"$phys" margins --config "$root/config/physics_walk.toml" "${small[@]}" --out "$res/margins_walk" > /dev/null 2>&1 \
  || fail "margins"
"$phys" margins --config "$root/config/physics_walk.toml" --kinds amplitude "${small[@]}" \
  --out "$res/sensitivity/base" > /dev/null 2>&1 || fail "sensitivity margins"
[ "$(wc -l < "$res/sensitivity/base/margins.csv")" = 5 ] || fail "--kinds amplitude: 4 searches expected"
/usr/bin/python3 "$root/scripts/plots/physics_report.py" --results "$res" > "$dir/out.txt" || fail "report: $(cat "$dir/out.txt")"
r=$res/report.md
[ -s "$r" ] || fail "no report.md"
for h in "## Stage 1" "## Stage 2" "## Table II in physics: walking gait" "## Sensitivity" "## What physics says"; do
  grep -q "^$h" "$r" || fail "missing section $h"
done
# The stage 1 row carries the run's own COP error (summary.txt, in mm).
cop=$(awk -F' = ' '$1 == "cop_error_max_m" { printf "%.2f", 1000 * $2 }' "$res/runs/monopod_sine/c1/summary.txt")
grep -q "| sine | C1 | .* | $cop / " "$r" || fail "stage 1 row without the run's COP error $cop"
[ -s "$res/figures/cop_vs_zmp.png" ] || fail "no COP figure"
[ -s "$res/figures/walk_topview_walk_sine_c1.png" ] || fail "no top view"
/usr/bin/python3 "$root/scripts/plots/physics_report.py" --results "$dir/none" > /dev/null 2>&1
[ $? -eq 2 ] || fail "a missing results tree must exit 2"
echo "ok"
