#!/usr/bin/env bash
# Builds one libFuzzer harness with clang (the main build is g++) and runs it for a bounded time
# on a copy of its committed seed corpus. A crash, a missing clang or a missing libFuzzer fails.
# Usage: run_fuzzer.sh HARNESS.cpp CORPUS_DIR WORK_DIR SECONDS SOURCE_ROOT [extra sources...]
set -euo pipefail
harness=$1 corpus=$2 work=$3 seconds=$4 root=$5
shift 5
clangxx=""
for c in clang++-14 clang++; do
  if command -v "$c" >/dev/null 2>&1; then clangxx=$c; break; fi
done
if [ -z "$clangxx" ]; then
  echo "run_fuzzer: clang++ not found: install clang-14 and libclang-rt-14-dev (scripts/setup.sh)" >&2
  exit 1
fi
name=$(basename "$harness" .cpp)
mkdir -p "$work"
bin="$work/$name"
# -O1 with ASan+UBSan: what libFuzzer's documentation suggests; includes as the CMake targets have.
if ! "$clangxx" -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
    -Wall -Wextra -I"$root/hal/include" -I"$root/hal/protocol/include" -I"$root/tools/can/include" -I"$root/tools/common/include" \
    "$harness" "$@" -o "$bin" 2>"$work/$name.build.log"; then
  cat "$work/$name.build.log" >&2
  echo "run_fuzzer: building $name with $clangxx failed (libFuzzer needs libclang-rt-14-dev)" >&2
  exit 1
fi
# New inputs go to the scratch corpus; the committed seeds are read only.
scratch="$work/$name.corpus"
rm -rf "$scratch"
mkdir -p "$scratch"
cd "$work"
"$bin" -max_total_time="$seconds" -max_len=512 -timeout=10 -rss_limit_mb=1024 -print_final_stats=1 \
  "$scratch" "$corpus" 2>"$work/$name.log" || {
  tail -40 "$work/$name.log" >&2
  echo "run_fuzzer: $name found a crash (artifact in $work)" >&2
  exit 1
}
grep -E "stat::number_of_executed_units|Done" "$work/$name.log" || true
