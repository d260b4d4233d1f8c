#!/usr/bin/env bash
# The sensitivity study of Table II (cmpc-sim sensitivity; takes a few minutes on 2 cores, its
# estimate is printed before it starts), then the main report again so that results/report.md
# includes it. Assumes the release build of scripts/setup.sh (run scripts/run_study.sh once first).
# Usage: scripts/run_sensitivity.sh [extra cmpc-sim sensitivity options, e.g. --t-init 0.25 0.5]
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
B=build/host-release/tools/sim/cmpc-sim
[ -x "$B" ] || { echo "run_sensitivity: $B missing: run scripts/run_study.sh (or scripts/setup.sh) first" >&2; exit 2; }

"$B" sensitivity --config config/paper.toml --out results/sensitivity --force "$@"
"$B" report --config config/paper.toml --out results --force

echo "run_sensitivity: results/sensitivity/sensitivity.md, results/report.md"
echo "run_sensitivity: total $(( $(date +%s) - start )) s"
