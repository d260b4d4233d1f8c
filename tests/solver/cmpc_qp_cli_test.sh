#!/usr/bin/env bash
# The cmpc-qp tool end to end: gen -> solve/check/bench output formats, an infeasible instance
# reported (not a crash), and bad input refused with one line on stderr and exit code 2.
# Usage: cmpc_qp_cli_test.sh <path to cmpc-qp>
set -u
tool=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$tool" gen -o "$dir/r.qp" --count 60 --seed 3 --n-min 3 --n-max 30 --p-infeasible 0.3 --solve || fail "gen"
out=$("$tool" solve "$dir/r.qp") || fail "solve exit code $?"
summary=$(echo "$out" | tail -n 1)
echo "$summary" | grep -Eq '^summary: instances 60 optimal [0-9]+ infeasible [1-9][0-9]* other 0 max_kkt [0-9.e+-]+ max_dist [0-9.e+-]+$' \
  || fail "solve summary: $summary"
[ "$(echo "$out" | grep -c '^instance .* status infeasible ')" -ge 1 ] || fail "no instance reported infeasible"
"$tool" check "$dir/r.qp" | tail -n 1 | grep -Eq '^check: instances 60 compared [0-9]+ mismatched 0 ' || fail "check"

# A wrong reference is caught by check (exit 1).
awk '/^x /{ $2 = $2 + 0.5 } { print }' "$dir/r.qp" > "$dir/bad_ref.qp"
"$tool" check "$dir/bad_ref.qp" > /dev/null; [ $? -eq 1 ] || fail "check did not flag a wrong reference"

# Without references max_dist is nan.
"$tool" gen -o "$dir/noref.qp" --count 5 --seed 4 --n-max 10 || fail "gen noref"
"$tool" solve "$dir/noref.qp" | tail -n 1 | grep -Eq 'max_dist nan$' || fail "max_dist should be nan"

"$tool" gen -o "$dir/sine.qp" --sine x --horizon 20 || fail "gen --sine"
bench=$("$tool" bench "$dir/sine.qp" --repeats 5 | tail -n 1)
echo "$bench" | grep -Eq '^bench: instances 26 sequences 1 warm 25 warm_median_us [0-9.e+-]+ warm_p99_us [0-9.e+-]+ warm_max_us [0-9.e+-]+ cold_median_us [0-9.e+-]+ cold_max_us [0-9.e+-]+ iters_median [0-9]+ iters_max [0-9]+$' \
  || fail "bench line: $bench"
# Two sequences in one file (as a simulator dump holds the x axis's ticks, then the y axis's): each
# starts cold, and only the warm-started solves count as warm.
{ head -n -1 "$dir/sine.qp"; tail -n +2 "$dir/sine.qp" | head -n -1; echo "count 52"; } > "$dir/two.qp"
bench=$("$tool" bench "$dir/two.qp" --repeats 5 | tail -n 1)
echo "$bench" | grep -Eq '^bench: instances 52 sequences 2 warm 50 ' || fail "two-sequence bench line: $bench"
"$tool" solve "$dir/sine.qp" --float | tail -n 1 | grep -q '^summary: instances 26 optimal 26 ' || fail "float solve"

# Bad input: one line on stderr, exit 2.
expect_refusal() {  # <file> <message fragment>
  "$tool" solve "$1" > /dev/null 2> "$dir/err"
  local rc=$?
  [ $rc -eq 2 ] || fail "$1: exit code $rc, expected 2"
  [ "$(wc -l < "$dir/err")" -eq 1 ] || fail "$1: stderr is not one line: $(cat "$dir/err")"
  grep -q "$2" "$dir/err" || fail "$1: stderr lacks '$2': $(cat "$dir/err")"
}
printf 'cmpc-qp 1\ninstance 0 n 2 meq 1 t 0\nP 1\n0 0 x\n' > "$dir/garbage.qp"
expect_refusal "$dir/garbage.qp" "garbage.qp:4: expected a P entry"
expect_refusal "$dir/missing.qp" "cannot open"
sed '0,/^q /s/^q \([^ ]*\) [^ ]* /q \1 7 /' "$dir/noref.qp" > "$dir/notcmpc.qp"   # q at U[1] != 0
expect_refusal "$dir/notcmpc.qp" "is not a CMPC tick QP"
"$tool" > /dev/null 2>&1; [ $? -eq 2 ] || fail "no subcommand should exit 2"
echo "cmpc-qp CLI: all checks passed"
