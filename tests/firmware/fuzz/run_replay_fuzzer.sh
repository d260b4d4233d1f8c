#!/usr/bin/env bash
# Builds the libFuzzer harness over cmpc-replay's whole path (fuzz_replay.cpp: log text -> candump
# reader -> protocol receiver -> firmware loop) with clang (the main build is g++), object by
# object through ccache when it is installed (the firmware and simulator sources it links are
# template-heavy), and runs it for a bounded time with a memory and a per-input time limit on a
# copy of the seed corpus (a SIL run's bus.log cut into short logs). A crash, a sanitizer report,
# a timeout, the memory limit, or clang/libFuzzer missing fails.
# Usage: run_replay_fuzzer.sh SOURCE_ROOT WORK_DIR SECONDS CMPC_SIL
set -euo pipefail
root=$1 work=$2 seconds=$3 sil=$4
clangxx=""
for c in clang++-14 clang++; do
  if command -v "$c" >/dev/null 2>&1; then clangxx=$c; break; fi
done
[ -n "$clangxx" ] || { echo "run_replay_fuzzer: clang++ not found: install clang-14 and libclang-rt-14-dev" >&2; exit 1; }
launcher=$(command -v ccache || true)
mkdir -p "$work/obj"
flags=(-std=c++17 -g -O1 -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
       -DTOML_HEADER_ONLY=0 -DTOML_SHARED_LIB=1 -isystem /usr/include/eigen3)
for d in hal/include hal/memory/include hal/protocol/include core/include firmware/include firmware/linux/include \
         tools/common/include tools/can/include tools/sim/include tools/sil/include tools/qp/include; do
  flags+=(-I"$root/$d")
done
sources=(tests/firmware/fuzz/fuzz_replay.cpp tools/sil/src/replay.cpp tools/sil/src/host_config.cpp
         tools/can/src/candump.cpp tools/sim/src/sim_config.cpp tools/sim/src/surface_motion.cpp
         tools/sim/src/closed_loop.cpp tools/sim/src/closed_loop_n20.cpp tools/sim/src/closed_loop_n50.cpp
         tools/sim/src/closed_loop_n100.cpp tools/sim/src/closed_loop_n200.cpp tools/sim/src/run_cost.cpp
         tools/sim/src/start_policy.cpp
         firmware/linux/src/fw_config.cpp firmware/src/fusion.cpp hal/protocol/src/can_protocol.cpp
         hal/protocol/src/protocol_filters.cpp hal/protocol/src/plan_assembler.cpp core/src/core_instantiations.cpp)
objs=()
for s in "${sources[@]}"; do
  o="$work/obj/$(echo "$s" | tr '/' '_').o"
  objs+=("$o")
  if ! $launcher "$clangxx" "${flags[@]}" -c "$root/$s" -o "$o" 2>"$o.log"; then
    cat "$o.log" >&2
    echo "run_replay_fuzzer: compiling $s with $clangxx failed" >&2
    exit 1
  fi
done
bin="$work/fuzz_replay"
"$clangxx" -fsanitize=fuzzer,address,undefined "${objs[@]}" -ltomlplusplus -o "$bin" 2>"$work/link.log" || {
  cat "$work/link.log" >&2
  echo "run_replay_fuzzer: linking failed (libFuzzer needs libclang-rt-14-dev)" >&2
  exit 1
}
# Seeds: short pieces of a SIL run's log (the first byte of an input picks clocked 0 / lock-step 1).
seeds="$work/seeds"
rm -rf "$seeds" "$work/corpus"
mkdir -p "$seeds" "$work/corpus"
"$sil" --config "$root/config/paper.toml" --set controller.kind=c1 --set scenario.kind=sine --out "$work/sil" \
  --no-timing --force > /dev/null
for n in 8 30 60 120; do
  { printf '0'; head -n "$n" "$work/sil/bus.log"; } > "$seeds/clocked_$n.log"
  { printf '1'; head -n "$n" "$work/sil/bus.log"; } > "$seeds/lockstep_$n.log"
done
cd "$work"
"$bin" -max_total_time="$seconds" -max_len=8192 -timeout=10 -rss_limit_mb=1024 -print_final_stats=1 \
  -artifact_prefix="$work/" "$work/corpus" "$seeds" 2>"$work/fuzz_replay.log" || {
  tail -40 "$work/fuzz_replay.log" >&2
  echo "run_replay_fuzzer: fuzz_replay failed (artifact in $work)" >&2
  exit 1
}
grep -E "stat::number_of_executed_units|stat::peak_rss_mb|Done" "$work/fuzz_replay.log" || true
