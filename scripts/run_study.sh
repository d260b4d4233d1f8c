#!/usr/bin/env bash
# The whole study from a fresh Debian 12 machine: installs the packages (scripts/setup.sh), builds
# only what the study runs (cmpc-sim, release preset), then runs `cmpc-sim report` with
# config/paper.toml into results/ (--force: a rerun replaces the previous run's files).
# Usage: scripts/run_study.sh [extra cmpc-sim report options, e.g. --set horizon.tail=truncated]
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)

bash scripts/setup.sh --no-build
cmake --preset host-release > /dev/null
cmake --build --preset host-release --target cmpc-sim
build/host-release/tools/sim/cmpc-sim report --config config/paper.toml --out results --force "$@"

echo "run_study: report at $(pwd)/results/report.md (figures in results/figures/, data in results/*.csv)"
echo "run_study: total $(( $(date +%s) - start )) s"
[ -f results/sensitivity/sensitivity.csv ] ||
  echo "run_study: the sensitivity study is separate: scripts/run_sensitivity.sh (prints its cost before it starts)"
