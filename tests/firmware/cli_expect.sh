# Sourced by the CLI test scripts: expect WANT CMD... runs CMD, requires exit status WANT and, for a
# failure, exactly one line on stderr; names TEXT requires TEXT in that line. $dir is the scratch
# directory (out.txt, err.txt).
fail() { echo "FAIL: $*"; exit 1; }
expect() {
  want=$1; shift
  "$@" > "$dir/out.txt" 2> "$dir/err.txt"
  rc=$?
  [ $rc -eq "$want" ] || fail "exit $rc (want $want) for: $* -> $(cat "$dir/err.txt")"
  [ "$want" -eq 0 ] || [ "$(wc -l < "$dir/err.txt")" -eq 1 ] || fail "not one line on stderr for: $* -> $(cat "$dir/err.txt")"
}
names() { grep -q -- "$1" "$dir/err.txt" || fail "'$1' is not named: $(cat "$dir/err.txt")"; }
