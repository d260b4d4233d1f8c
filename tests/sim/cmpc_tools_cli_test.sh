#!/usr/bin/env bash
# Bad input gets a clear error, and nothing is lost: one CTest test per class of issue 12.
# Usage: cmpc_tools_cli_test.sh CMPC_SIM CMPC_QP CLASS
# Each check runs a command and requires its exit code and ONE stderr line matching a pattern.
set -u
sim=$1 qp=$2 class=$3
work=$(mktemp -d "${TMPDIR:-/tmp}/cmpc_cli_${class}.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
failures=0

# expect CODE REGEX CMD...: exit code CODE, exactly one stderr line, matching REGEX.
expect() {
  local code=$1 regex=$2
  shift 2
  "$@" > out.txt 2> err.txt
  local rc=$?
  local lines
  lines=$(grep -c '' err.txt)
  if [ "$rc" -ne "$code" ] || [ "$lines" -ne 1 ] || ! grep -Eq -- "$regex" err.txt; then
    echo "FAIL: $* -> exit $rc (want $code), $lines stderr lines (want 1), want /$regex/:"
    sed 's/^/    /' err.txt | head -5
    failures=$((failures + 1))
  else
    echo "ok (exit $rc): $*: $(cat err.txt)"
  fi
}
# absent PATH: a refused command left nothing behind.
absent() {
  if [ -e "$1" ]; then
    echo "FAIL: $1 exists after a refused command"
    failures=$((failures + 1))
  fi
}
fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}

case $class in
  grid_bounds)  # grids and counts computed wide and bounded; an empty grid is an error
    expect 2 'config error: margins\.frequency_step: gives a grid of' "$sim" margins --set margins.frequency_step=1e-300 --out a
    expect 2 'config error: margins\.amplitude_step: gives a grid of' "$sim" margins --set margins.amplitude_max=1e12 --out a
    expect 2 'config error: scenario\.knot_dt: gives .* knots' "$sim" run --set scenario.knot_dt=1e-300 --out a
    expect 2 'config error: margins\.amplitude_start: must be <= margins\.amplitude_max' "$sim" margins --set margins.amplitude_start=5 --out a
    absent a
    ;;
  int_range)  # integer keys range-checked, never narrowed; config_used.toml reloads
    expect 2 'config error: gait\.steps: must be in 1\.\.[0-9]+, got 4294967297' "$sim" run --set gait.steps=4294967297 --out a
    expect 2 'config error: solver\.max_iterations: must be in 0\.\.[0-9]+, got 2147483648' "$sim" run --set solver.max_iterations=2147483648 --out a
    expect 2 'config error: map\.f_count: must be in 1\.\.[0-9]+, got 4294967296' "$sim" map --set map.f_count=4294967296 --out a
    absent a
    "$sim" run --set scenario.kind=none --set gait.steps=1 --set solver.max_iterations=1000 --out b > /dev/null 2>&1 || fail "valid run"
    "$sim" run --config b/config_used.toml --out c > /dev/null 2> err.txt || fail "config_used.toml does not reload: $(cat err.txt)"
    ;;
  cost_limit)  # cost estimated up front, refused beyond the limit with the key and the override
    expect 2 'config error: horizon\.T_c: the run would take .*; change horizon\.T_c or pass --allow-large' "$sim" run --set horizon.T_c=1e-5 --out a
    expect 2 'config error: map\.(f|acc)_count: the run would take .*--allow-large' "$sim" map --set map.f_count=10000 --set map.acc_count=10000 --out a
    expect 2 'config error: horizon\.T_c: gives .* ticks per run; at most' "$sim" run --set horizon.T_c=1e-8 --out a
    expect 2 'config error: gait\.steps: must be in' "$sim" run --set gait.steps=10000000 --out a
    absent a
    # A long run announces its estimate and shows progress (the announce level lowered for the test).
    CMPC_SIM_ANNOUNCE_SECONDS=0.01 "$sim" run --set scenario.kind=none --set controller.kind=c2 --set horizon.N=20 --set gait.steps=6000 --out p > /dev/null 2> err.txt || fail "announced run"
    grep -q 'estimated .* ticks' err.txt || fail "no estimate announced: $(cat err.txt)"
    grep -q '^run: c2 x: ' err.txt || fail "no progress shown: $(cat err.txt)"
    ;;
  output_atomic)  # complete or absent; a write error exits non-zero
    expect 1 'error writing /dev/full' "$sim" run --set scenario.kind=sine --set controller.kind=c1 --dump-qp /dev/full --out a
    expect 3 'error writing /dev/full' "$qp" gen -o /dev/full --count 3
    expect 3 'cannot write .*is a directory' "$qp" gen -o "$work" --count 3
    "$qp" gen -o g.qp --count 3 > /dev/null 2>&1 || fail "gen"
    ls ./*.tmp-* > /dev/null 2>&1 && fail "temporary files left: $(ls ./*.tmp-*)"
    [ "$(tail -n 1 g.qp)" = "count 3" ] || fail "gen wrote no count line"
    ;;
  output_dir)  # one run owns its output directory
    "$sim" run --set scenario.kind=sine --set controller.kind=c1 --out d > /dev/null 2>&1 || fail "first run"
    expect 2 'd: output directory is not empty; pass --force' "$sim" run --set scenario.kind=sine --set controller.kind=c2 --out d
    "$sim" run --set scenario.kind=sine --set controller.kind=c2 --out d --force > /dev/null 2>&1 || fail "forced run"
    ls d/sine_c1_* > /dev/null 2>&1 && fail "the previous run's files are left: $(ls d)"
    [ -f d/sine_c2_x.csv ] || fail "the forced run wrote no sine_c2_x.csv"
    grep -qx 'sine_c2_x.csv' d/.cmpc-files || fail "manifest does not list this run's files"
    "$sim" run --set scenario.kind=none --set gait.steps=3000 --out busy > /dev/null 2>&1 &
    bg=$!
    for _ in $(seq 50); do [ -e busy/.cmpc-lock ] && break; sleep 0.05; done
    expect 3 'busy: output directory in use by another run' "$sim" run --set scenario.kind=none --out busy --force
    kill "$bg" 2> /dev/null  # our own long run: only its lock was needed
    wait "$bg" 2> /dev/null
    ;;
  exit_codes)  # usage 2 with one line; refusals name the key; config files named
    expect 2 '^cmpc-sim: usage error: .*--bogus' "$sim" run --bogus
    expect 2 '^cmpc-sim: usage error: a subcommand is required' "$sim"
    expect 2 '^cmpc-sim: usage error: --set' "$sim" run --set
    expect 2 '^cmpc-qp: usage error: ' "$qp" solve
    expect 2 'config error: x\.a_min: core refuses the disturbance bounds' "$sim" run --set x.a_min=1 --set scenario.kind=sine --out a
    expect 2 'config error: /nonexistent\.toml: cannot read the configuration file: no such file' "$sim" run --config /nonexistent.toml --out a
    expect 2 "config error: $work: cannot read the configuration file: it is a directory" "$sim" run --config "$work" --out a
    expect 2 'config error: /dev/zero: cannot read the configuration file: not a regular file' "$sim" run --config /dev/zero --out a
    absent a
    "$sim" --help > /dev/null 2>&1 || fail "--help must exit 0"
    ;;
  vacuous)  # checks that cannot pass vacuously
    expect 2 'config error: run\.duration: gives a run of no tick' "$sim" run --set run.duration=1e-6 --out a
    absent a
    "$qp" gen -o noref.qp --count 2 > /dev/null 2>&1 || fail "gen"
    expect 1 'check: no instance has a reference solution' "$qp" check noref.qp
    "$qp" gen -o ref.qp --count 3 --solve > /dev/null 2>&1 || fail "gen --solve"
    "$qp" check ref.qp > /dev/null 2>&1 || fail "check of a file with references"
    cut_at=$(grep -n '^instance' ref.qp | sed -n 3p | cut -d: -f1)
    head -n $((cut_at - 1)) ref.qp > cut.qp
    expect 2 "without its 'count' line \(cut short\?\)" "$qp" solve cut.qp
    sed '$d' ref.qp | sed '$a count 5' > miscount.qp
    expect 2 'the count line says 5 instances, the file has 3' "$qp" solve miscount.qp
    sed '1s/.*/cmpc-qp 1/; $d' ref.qp > v1.qp
    expect 0 'warning: v1\.qp: format version 1 has no count line' "$qp" check v1.qp
    ;;
  size_caps)  # lines and files capped with a clear message
    expect 2 '/dev/zero:1: line longer than [0-9]+ bytes' "$qp" solve /dev/zero
    head -c 2000000 /dev/zero | tr '\0' '#' > big.toml
    expect 2 'config error: big\.toml: configuration file of 2000000 bytes; at most' "$sim" run --config big.toml --out a
    absent a
    ;;
  *)
    echo "unknown class $class"
    exit 2
    ;;
esac

if [ "$failures" -ne 0 ]; then
  echo "$class: $failures failure(s)"
  exit 1
fi
echo "$class: all checks passed"
