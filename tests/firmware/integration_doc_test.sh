#!/usr/bin/env bash
# Runs the commands of docs/integration.md: every fenced block whose info string is `sh` runs, in
# order, in one bash with `set -e` from a scratch directory that holds the repository's config/
# and the build tree (build/ -> the source tree's build/), with CMPC_BUILD naming the build tree the
# test was configured in. A failing command fails the test. Blocks marked `sh hardware` need a CAN
# controller, root or an RT kernel and cannot run here: each of their cmpc-* commands must use only
# options that tool's --help lists, and every other command must be one of the known system tools.
# Usage: integration_doc_test.sh <doc.md> <source dir> <build dir>
set -u
doc=$1 src=$2 build=$3
fail() { echo "FAIL: $*"; exit 1; }
[ -f "$doc" ] || fail "no $doc"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
ln -s "$src/config" "$dir/config"
mkdir -p "$dir/build"
ln -s "$build" "$dir/build/$(basename "$build")"
ln -s "$src/scripts" "$dir/scripts"

# Blocks out of the document: sh -> run.sh, sh hardware -> hardware.txt.
awk -v run="$dir/run.sh" -v hw="$dir/hardware.txt" '
  /^```sh hardware$/ { mode = "hw"; next }
  /^```sh$/ { mode = "run"; n_run++; print "echo \"== block " n_run "\"" > run; next }
  /^```/ { mode = ""; next }
  mode == "run" { print > run }
  mode == "hw" { print > hw }' "$doc"
[ -s "$dir/run.sh" ] || fail "no sh block in $doc"
blocks=$(grep -c '^echo "== block' "$dir/run.sh")
echo "integration-doc: running $blocks blocks ($(grep -vc '^echo "== block' "$dir/run.sh") commands)"
(cd "$dir" && CMPC_BUILD="build/$(basename "$build")" bash -e "$dir/run.sh") > "$dir/out.txt" 2>&1
rc=$?
cat "$dir/out.txt"
[ $rc -eq 0 ] || fail "a command of $doc failed (exit $rc; its output above)"

# The hardware blocks: the tools' options exist, the rest are known system commands.
export PATH="$build/firmware/linux:$build/tools/sil:$build/tools/can:$PATH"
n_hw=0
while IFS= read -r line; do
  [ -n "$line" ] || continue
  n_hw=$((n_hw + 1))
  for cmd in $(printf '%s\n' "$line" | tr '|&;' '\n\n\n' | awk '{print $1}'); do
    case "$cmd" in
      cmpc-*)
        help=$("$cmd" --help 2>&1) || fail "'$cmd --help' failed"
        for opt in $(printf '%s\n' "$line" | grep -o -- '--[a-z][a-z-]*'); do
          printf '%s\n' "$help" | grep -q -- "$opt" || fail "hardware block: $cmd has no option $opt ($line)"
        done ;;
      ip|candump|cmake|scripts/cross_check.sh) ;;
      *) fail "hardware block: unknown command '$cmd' ($line)" ;;
    esac
  done
done < "$dir/hardware.txt"
echo "integration-doc: PASS ($blocks blocks run; $n_hw hardware lines checked, not run: they need a CAN controller or root)"
