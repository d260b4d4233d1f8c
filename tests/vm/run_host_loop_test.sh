#!/usr/bin/env bash
# Issue 8's host-side loop on real SocketCAN: cmpc-plant and cmpc-fw on vcan0 (in the test VM, or
# natively when this kernel has CAN) running the paper's sine scenario at 100 Hz with candump
# recording; then on the build machine: the plant's CSVs against cmpc-sil's, the log decoded with
# the project's DBC through python3-canmatrix, and replayed through cmpc-replay.
#
# Usage: run_host_loop_test.sh --fw BIN --plant BIN --sil BIN --replay BIN --config FILE --dbc FILE
#          --cache DIR --work DIR --artifacts DIR [--timeout S] [--zmp-tol M] [--set k=v ...]
# The artifacts directory keeps the run: bus.log, plant/, sil/, replay/, bus_decoded.csv, fw.txt.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
fw="" plant="" sil="" replay="" config="" dbc="" cache="" work="" art="" timeout_s=180 zmp_tol=""
sets=(scenario.kind=sine)
while [ $# -gt 0 ]; do
  case "$1" in
    --fw) fw=$2; shift 2 ;;
    --plant) plant=$2; shift 2 ;;
    --sil) sil=$2; shift 2 ;;
    --replay) replay=$2; shift 2 ;;
    --config) config=$2; shift 2 ;;
    --dbc) dbc=$2; shift 2 ;;
    --cache) cache=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    --artifacts) art=$2; shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    --zmp-tol) zmp_tol=$2; shift 2 ;;
    --set) sets+=("$2"); shift 2 ;;
    *) echo "host-loop: FAIL: unknown argument '$1'"; exit 1 ;;
  esac
done
fail() { echo "host-loop: FAIL: $*"; exit 1; }
for v in fw plant sil replay; do [ -x "${!v}" ] || fail "--$v '${!v}' missing or not executable (build it first)"; done
for v in config dbc; do [ -f "${!v}" ] || fail "--$v '${!v}' missing"; done
[ -n "$cache" ] && [ -n "$work" ] && [ -n "$art" ] || fail "--cache, --work and --artifacts are required"
# The protocol's ZMP resolution (hal protocol table) bounds the plant-vs-SIL difference; both runs
# pass the same quantised frames, so the default is one resolution step.
[ -n "$zmp_tol" ] || zmp_tol=1e-6

mkdir -p "$work/stage" || fail "cannot create '$work/stage'"
stage=$work/stage
cp "$fw" "$stage/cmpc-fw" && cp "$plant" "$stage/cmpc-plant" && cp "$config" "$stage/config.toml" ||
  fail "cannot stage the host-loop files"
printf '%s\n' "${sets[@]}" >"$stage/host_loop.args"
# Long enough for the scenario at 100 Hz plus start-up; the plant ends the scenario itself.
echo 3 >"$stage/host_loop.duration"

bash "$here/run_vm_test.sh" --cache "$cache" --work "$work/vm" --timeout "$timeout_s" \
  --hook "$here/host_loop_guest.sh" --artifacts "$art" \
  --hook-file "$stage/cmpc-fw" --hook-file "$stage/cmpc-plant" --hook-file "$stage/config.toml" \
  --hook-file "$stage/host_loop.args" --hook-file "$stage/host_loop.duration" ||
  fail "the loop on vcan0 failed (output above)"
[ -s "$art/bus.log" ] || fail "no candump log came back from the run"
ls "$art"/plant/*.csv >/dev/null 2>&1 || fail "the plant wrote no CSVs"
grep -h . "$art/fw.txt" | tail -n 1 | sed 's/^/host-loop: firmware summary: /'

set_args=()
for kv in "${sets[@]}"; do set_args+=(--set "$kv"); done
"$sil" --config "$config" "${set_args[@]}" --out "$art/sil" >"$art/sil.txt" 2>&1 ||
  fail "cmpc-sil failed: $(tail -n 1 "$art/sil.txt")"
/usr/bin/python3 "$here/compare_runs.py" "$art/sil" "$art/plant" --zmp-tol "$zmp_tol" || fail "plant on vcan differs from cmpc-sil"
/usr/bin/python3 "$here/decode_log_canmatrix.py" --dbc "$dbc" --log "$art/bus.log" --csv "$art/bus_decoded.csv" ||
  fail "the candump log does not decode with $dbc"
"$replay" "$art/bus.log" --config "$config" "${set_args[@]}" --out "$art/replay" >"$art/replay.txt" 2>&1 ||
  fail "cmpc-replay does not reproduce the recorded setpoints: $(tail -n 1 "$art/replay.txt")"
tail -n 1 "$art/replay.txt" | sed 's/^/host-loop: replay: /'
echo "host-loop: PASS (artifacts in $art)"
