#!/usr/bin/env bash
# The physics check of the study (tools/physics, docs/formulation.md section 10): installs the
# packages (scripts/setup.sh, libmujoco-dev among them), builds cmpc-physics (release preset), runs
# stage 1 (the monopod, in place) and the biped on the walking gait (config/physics_walk.toml) and
# on the paper's, the Table II margin searches in physics with both failure criteria beside the
# LIP's, a sensitivity study of the physical amplitude margins, then writes
# results/physics/report.md with its figures (results/physics/figures/).
# Usage: scripts/run_physics.sh [--scale ci|full]   (ci, the default: margin grids of 0.1 m/s^2 and
#        0.25 Hz; full: the LIP study's 0.01 m/s^2 and 0.01 Hz for the walking gait's searches)
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
scale=ci
while [ $# -gt 0 ]; do
  case "$1" in
    --scale) scale=${2:-}; shift 2 ;;
    *) echo "run_physics: unknown option $1 (usage: scripts/run_physics.sh [--scale ci|full])" >&2; exit 2 ;;
  esac
done
[ "$scale" = ci ] || [ "$scale" = full ] || { echo "run_physics: --scale must be ci or full" >&2; exit 2; }

bash scripts/setup.sh --no-build
cmake --preset host-release > /dev/null
cmake --build --preset host-release --target cmpc-physics
P=build/host-release/tools/physics/cmpc-physics
[ -x "$P" ] || { echo "run_physics: $P was not built (MuJoCo not found by CMake?)" >&2; exit 1; }
out=results/physics
mkdir -p "$out"
# Everything of a previous run goes first, so that nothing old is mistaken for this run's.
rm -rf "$out/runs" "$out/margins_walk" "$out/margins_paper" "$out/sensitivity" "$out/figures" "$out/report.md"
echo "run_physics: scale $scale; about 1-2 min (ci) or 4-8 min (full) on 2 shared cores"

run() {  # run NAME CONFIG [--set ...]
  local name=$1 cfg=$2
  shift 2
  "$P" run --config "$cfg" "$@" --out "$out/runs/$name" > "$out/runs/$name.txt"
}
mkdir -p "$out/runs"
mono=(--set physics.model=monopod --set gait.s_x=0 --set gait.s_y=0.04)
for sc in sine random; do
  run "monopod_$sc" config/paper.toml "${mono[@]}" --set scenario.kind=$sc
  run "walk_$sc" config/physics_walk.toml --set scenario.kind=$sc
  run "paper_$sc" config/paper.toml --set scenario.kind=$sc
done
run walk_none config/physics_walk.toml --set scenario.kind=none
run paper_none config/paper.toml --set scenario.kind=none
run monopod_push config/paper.toml "${mono[@]}" --set scenario.kind=none --set controller.kind=c1 \
  --set physics.push_x=25 --set physics.push_start=0.5 --set physics.push_duration=0.2
for g in 0.1 0.15 0.2 0.25 0.3 0.4; do
  run "gait_tss_$g" config/paper.toml --set scenario.kind=none --set controller.kind=c1 --set gait.T_ss=$g
done
echo "run_physics: runs done ($(( $(date +%s) - start )) s)"

"$P" margins --config config/physics_walk.toml --scale "$scale" --out "$out/margins_walk" > /dev/null
"$P" margins --config config/paper.toml --scale ci --out "$out/margins_paper" > /dev/null
echo "run_physics: margins done ($(( $(date +%s) - start )) s)"

# Sensitivity of the physical amplitude margins (walking gait) to the parameters that
# might move them: contact softness, the sole, the stabiliser's gains, the tilt limit, friction,
# accelerometer noise, and the controller's ZMP region against the sole.
# The grid: 0.05 m/s^2 (ci; the margin tables' 0.1 m/s^2 moves with none of them) or 0.01 (full).
step=0.05
[ "$scale" = full ] && step=0.01
sens() {  # sens NAME --set ...
  local name=$1
  shift
  "$P" margins --config config/physics_walk.toml --scale full --kinds amplitude \
    --set margins.amplitude_start=$step --set margins.amplitude_step=$step "$@" --out "$out/sensitivity/$name" > /dev/null
}
sens base
sens solref_0.002 --set physics.solref=0.002
sens solref_0.01 --set physics.solref=0.01
sens sole_12x7 --set physics.foot_x=0.12 --set physics.foot_y=0.07
sens sole_20x11 --set physics.foot_x=0.20 --set physics.foot_y=0.11
sens torso_hz_4 --set physics.torso_hz=4
sens torso_hz_16 --set physics.torso_hz=16
sens height_hz_2 --set physics.height_hz=2
sens height_hz_8 --set physics.height_hz=8
sens tilt_0.1 --set physics.tilt_limit=0.1
sens tilt_0.4 --set physics.tilt_limit=0.4
sens friction_0.5 --set physics.friction=0.5
sens noise_0.02 --set plant.noise=0.02
# The controller's ZMP region against the sole: a larger region, and one larger than a small sole.
sens region_4cm --set gait.d_x=0.04 --set gait.d_y=0.04
sens region_8cm --set gait.d_x=0.08 --set gait.d_y=0.08
sens region_8cm_sole_12x7 --set gait.d_x=0.08 --set gait.d_y=0.08 --set physics.foot_x=0.12 --set physics.foot_y=0.07
echo "run_physics: sensitivity done ($(( $(date +%s) - start )) s)"

/usr/bin/python3 scripts/plots/physics_report.py --results "$out" --scale "$scale"
echo "run_physics: report at $(pwd)/$out/report.md (figures in $out/figures/)"
echo "run_physics: total $(( $(date +%s) - start )) s"
