#!/usr/bin/env bash
# Builds a libFuzzer target with clang (the project's build is g++) and runs it for a bounded time.
# Usage: run_fuzz.sh SOURCE_DIR WORK_DIR config|qp SECONDS
# Skips (exit 0 with a note) when clang++-14 or libFuzzer is missing, so a g++-only machine builds.
set -euo pipefail
src=$1 work=$2 target=$3 seconds=$4
cxx=$(command -v clang++-14 || command -v clang++ || true)
if [ -z "$cxx" ]; then echo "run_fuzz: no clang++; skipped"; exit 0; fi
mkdir -p "$work"
flags=(-std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
       -I"$src/core/include" -I"$src/tools/common/include" -I"$src/tools/sim/include"
       -I"$src/tools/qp/include" -isystem /usr/include/eigen3 -DEIGEN_NO_MALLOC)
case $target in
  config)
    sources=("$src/tests/sim/fuzz_config.cpp" "$src/tools/sim/src/sim_config.cpp" "$src/tools/sim/src/surface_motion.cpp")
    # As the tools link it: the system's compiled toml++ (its header-only mode asserts on inputs
    # that the compiled library reports as syntax errors).
    flags+=(-DTOML_HEADER_ONLY=0 -DTOML_SHARED_LIB=1)
    libs=(-ltomlplusplus)
    seeds=("$src/config/"*.toml)
    ;;
  qp)
    sources=("$src/tests/solver/fuzz_qp_reader.cpp" "$src/tools/qp/src/qp_text_format.cpp")
    libs=()
    seeds=()
    ;;
  *) echo "unknown target $target"; exit 2 ;;
esac
exe=$work/fuzz_$target
"$cxx" "${flags[@]}" "${sources[@]}" "${libs[@]}" -o "$exe"
corpus=$work/corpus_$target
mkdir -p "$corpus"
for s in "${seeds[@]}"; do [ -f "$s" ] && cp "$s" "$corpus/"; done
if [ "$target" = qp ]; then
  printf 'cmpc-qp 2\ninstance 0 n 1 meq 1 t 0\nP 1\n0 0 2\nq 1\nAeq 1\n0 0 1\nbeq 0.5\nlb -1\nub 1\nend\ncount 1\n' > "$corpus/seed1.qp"
fi
# -rss_limit_mb bounds memory (a reader without caps fails here); -timeout catches a hang.
"$exe" "$corpus" -artifact_prefix="$work/" -max_total_time="$seconds" -rss_limit_mb=1024 -timeout=10 -max_len=65536 \
  -print_final_stats=1 2>&1 | tail -n 15
