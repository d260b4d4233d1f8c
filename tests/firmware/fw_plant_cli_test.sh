#!/usr/bin/env bash
# cmpc-fw, cmpc-fw-lockstep and cmpc-plant refuse what they cannot run with one line on stderr: a
# bad option or configuration (exit 2), a CAN interface that does not exist (exit 3). cmpc-fw and
# cmpc-fw-lockstep read the firmware's file (robot-nao.toml), cmpc-plant the simulator's
# (paper.toml). The live two-process run over vcan is the virtual-CAN suite's (tests/vm).
# Usage: fw_plant_cli_test.sh <cmpc-fw> <cmpc-plant> <paper.toml> <robot-nao.toml> <cmpc-fw-lockstep>
set -u
fw=$1 plant=$2 cfg=$3 robot=$4 lockstep=$5
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
. "$(dirname "$0")/cli_expect.sh"
for tool in "$fw" "$lockstep"; do
  expect 2 "$tool" --config "$robot"                                                       # no --can
  expect 2 "$tool" --can cmpcnone0 --config "$dir/missing.toml"
  names "$dir/missing.toml"
  expect 2 "$tool" --can cmpcnone0 --config "$robot" --set safety.overrun_limit=-1
  names safety.overrun_limit
  expect 2 "$tool" --can cmpcnone0 --config "$robot" --frobnicate
  expect 2 "$tool" --can cmpcnone0 --config "$cfg"                 # the simulator's file is not the firmware's
  names "$cfg"
  expect 2 "$tool" --can cmpcnone0 --config "$robot" --set horizon.N=50    # not built for it
  names horizon.N
  expect 3 "$tool" --can cmpcnone0 --config "$robot"
  names cmpcnone0
done
expect 2 "$fw" --can cmpcnone0 --config "$robot" --cpu -2
expect 2 "$fw" --can cmpcnone0 --config "$robot" --priority 0
expect 2 "$fw" --can cmpcnone0 --config "$robot" --priority 100
expect 2 "$fw" --can cmpcnone0 --config "$robot" --duration -1
expect 2 "$lockstep" --can cmpcnone0 --config "$robot" --lockstep-timeout-ms 0
extra=(--out "$dir/p")
expect 2 "$plant" --config "$cfg" --set controller.kind=c1 "${extra[@]}"                      # no --can
expect 2 "$plant" --can cmpcnone0 --config "$dir/missing.toml" --set controller.kind=c1 "${extra[@]}"
expect 2 "$plant" --can cmpcnone0 --config "$cfg" --set controller.kind=c1 --set firmware.overrun_limit=-1 "${extra[@]}"
expect 2 "$plant" --can cmpcnone0 --config "$cfg" --set controller.kind=c1 --frobnicate "${extra[@]}"
expect 3 "$plant" --can cmpcnone0 --config "$cfg" --set controller.kind=c1 "${extra[@]}"
names cmpcnone0
echo ok
