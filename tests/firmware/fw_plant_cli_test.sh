#!/usr/bin/env bash
# cmpc-fw and cmpc-plant refuse what they cannot run with one line on stderr: a bad option or
# config (exit 2), a CAN interface that does not exist (exit 3). The live two-process run over
# vcan is the virtual-CAN suite's (tests/vm).
# Usage: fw_plant_cli_test.sh <cmpc-fw> <cmpc-plant> <paper.toml>
set -u
fw=$1 plant=$2 cfg=$3
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
expect() {
  want=$1; shift
  "$@" > "$dir/out.txt" 2> "$dir/err.txt"
  rc=$?
  [ $rc -eq "$want" ] || fail "exit $rc (want $want) for: $* -> $(cat "$dir/err.txt")"
  [ "$(wc -l < "$dir/err.txt")" -eq 1 ] || fail "not one line on stderr for: $* -> $(cat "$dir/err.txt")"
}
for tool in "$fw" "$plant"; do
  extra=()
  [ "$tool" = "$plant" ] && extra=(--out "$dir/p")
  expect 2 "$tool" --config "$cfg" --set controller.kind=c1 "${extra[@]}"                      # no --can
  expect 2 "$tool" --can cmpcnone0 --config "$dir/missing.toml" --set controller.kind=c1 "${extra[@]}"
  expect 2 "$tool" --can cmpcnone0 --config "$cfg" --set controller.kind=c1 --set firmware.overrun_limit=-1 "${extra[@]}"
  expect 2 "$tool" --can cmpcnone0 --config "$cfg" --set controller.kind=c1 --frobnicate "${extra[@]}"
  expect 3 "$tool" --can cmpcnone0 --config "$cfg" --set controller.kind=c1 "${extra[@]}"
  grep -q "cmpcnone0" "$dir/err.txt" || fail "the interface is not named: $(cat "$dir/err.txt")"
done
expect 2 "$fw" --can cmpcnone0 --config "$cfg" --set controller.kind=c1 --cpu -2
expect 2 "$fw" --can cmpcnone0 --config "$cfg" --set controller.kind=c1 --set horizon.N=50
echo ok
