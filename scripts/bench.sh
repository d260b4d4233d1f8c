#!/usr/bin/env bash
# Benchmarks of the tick QP solver; writes results/bench/summary.md (and the raw outputs beside it).
#   1. builds the release preset (benchmarks on),
#   2. the paper's sine run's QPs (C1, N = 100, both axes) from `cmpc-sim run --dump-qp`
#      (or, if the simulator is not built, from `cmpc-qp gen --sine x`),
#   3. Google Benchmark: C1 ticks (assembly + solve) warm/cold, double/float; scaling over N;
#      the file's QPs,
#   4. `cmpc-qp bench` on that file (per-solve median / p99 / max, minimum of repeats),
#   5. instructions per tick under callgrind (one dump per tick), median and maximum.
# Usage: scripts/bench.sh [--quick]      (--quick: shorter Google Benchmark runs)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
min_time=0.5
[ "${1:-}" = "--quick" ] && min_time=0.1

cmake --preset host-release -DCMPC_BUILD_BENCH=ON > /dev/null
cmake --build --preset host-release
build=build/host-release
out=results/bench
mkdir -p "$out"
qp_tool=$build/tools/qp/cmpc-qp
sim=$build/tools/sim/cmpc-sim
for exe in "$qp_tool" "$build/bench/cmpc-bench-solver"; do
  [ -x "$exe" ] || { echo "bench.sh: $exe was not built (CLI11 / Google Benchmark missing?)" >&2; exit 2; }
done

# ---- 2. the QP sequence -------------------------------------------------------------------------
qpfile=$out/sine_c1_n100.qp
if [ -x "$sim" ]; then
  source_cmd="cmpc-sim run --config config/paper.toml --set controller.kind=c1 --set scenario.kind=sine --no-timing --dump-qp $qpfile"
  "$sim" run --config config/paper.toml --set controller.kind=c1 --set scenario.kind=sine --no-timing \
    --out "$out/sim" --force --dump-qp "$qpfile" > "$out/sim.log"
else
  source_cmd="cmpc-qp gen --sine x --horizon 100 --solve -o $qpfile"
  "$qp_tool" gen --sine x --horizon 100 --solve -o "$qpfile"
fi
instances=$(grep -c '^instance ' "$qpfile")

# ---- 3. Google Benchmark ------------------------------------------------------------------------
CMPC_BENCH_QP_FILE=$qpfile "$build/bench/cmpc-bench-solver" --benchmark_min_time="$min_time" \
  --benchmark_out="$out/benchmark.json" --benchmark_out_format=json > "$out/benchmark.txt" 2> "$out/benchmark.err"
sizes=$(grep '^sizeof:' "$out/benchmark.err" || true)

# ---- 4. cmpc-qp bench ---------------------------------------------------------------------------
"$qp_tool" bench "$qpfile" --repeats 7 > "$out/cmpc_qp_bench_double.txt"
"$qp_tool" bench "$qpfile" --repeats 7 --float > "$out/cmpc_qp_bench_float.txt"
"$qp_tool" solve "$qpfile" > "$out/cmpc_qp_solve.txt"

# ---- 5. callgrind -------------------------------------------------------------------------------
cg_dir=$out/callgrind
rm -rf "$cg_dir"
mkdir -p "$cg_dir"
cg_line="callgrind not run (valgrind or cmpc-bench-callgrind missing)"
if command -v valgrind > /dev/null && [ -x "$build/bench/cmpc-bench-callgrind" ]; then
  valgrind --tool=callgrind --instr-atstart=no --callgrind-out-file="$cg_dir/cg.%p" \
    "$build/bench/cmpc-bench-callgrind" > "$cg_dir/driver.log" 2> "$cg_dir/valgrind.log"
  cg_line=ok
fi

# ---- summary ------------------------------------------------------------------------------------
/usr/bin/python3 - "$out" "$qpfile" "$instances" "$source_cmd" "$sizes" "$cg_line" <<'PY'
import glob, json, os, re, statistics, sys
out, qpfile, instances, source_cmd, sizes, cg_line = sys.argv[1:7]

def bench_line(path):
    line = [l for l in open(path) if l.startswith("bench:")][-1].split()
    return dict(zip(line[1::2], line[2::2]))

def pct(v, p):
    v = sorted(v)
    return v[max(1, -(-int(p * len(v) * 1000) // 1000)) - 1] if v else float("nan")

bj = json.load(open(os.path.join(out, "benchmark.json")))
rows = {b["name"]: b for b in bj["benchmarks"]}
def us(name, key):
    b = rows.get(name)
    return "n/a" if b is None or key not in b else f"{b[key] * 1e6:.2f}"

ticks = {}
for f in glob.glob(os.path.join(out, "callgrind", "cg.*")):
    text = open(f).read()
    m = re.search(r"^desc: Trigger: Client Request: axis (\w) tick (\d+) iterations (\d+)", text, re.M)
    t = re.search(r"^totals: (\d+)", text, re.M)
    if m and t:
        ticks.setdefault(m.group(1), []).append((int(t.group(1)), int(m.group(2)), int(m.group(3))))

d = bench_line(os.path.join(out, "cmpc_qp_bench_double.txt"))
fl = bench_line(os.path.join(out, "cmpc_qp_bench_float.txt"))
solve_summary = [l for l in open(os.path.join(out, "cmpc_qp_solve.txt")) if l.startswith("summary:")][-1].strip()
L = []
L.append("# Solver benchmark summary\n")
L.append("Produced by `scripts/bench.sh` (release preset, `-O2`), on: " + bj["context"].get("host_name", "?") +
         f", {bj['context'].get('num_cpus', '?')} CPUs at {bj['context'].get('mhz_per_cpu', '?')} MHz, "
         f"{bj['context'].get('date', '')}.\n")
L.append(f"QP sequence: `{source_cmd}` -> {instances} QPs (C1, N = 100, n = 1, the paper's sine run; "
         "the simulator's dump holds the x axis's ticks, then the y axis's).\n")
L.append("## Per solve, `cmpc-qp bench` (each QP's time is the minimum of 7 repeats)\n")
L.append("| | warm median | warm p99 | warm max | cold median | cold max | iterations median / max (warm) |")
L.append("|---|---|---|---|---|---|---|")
for name, b in (("double", d), ("float", fl)):
    L.append(f"| {name} | {b['warm_median_us']} us | {b['warm_p99_us']} us | {b['warm_max_us']} us | "
             f"{b['cold_median_us']} us | {b['cold_max_us']} us | {b['iters_median']} / {b['iters_max']} |")
L.append(f"\n`cmpc-qp solve` on the file: `{solve_summary}`\n")
L.append("## One C1 tick, assembly + solve (Google Benchmark, mean over the 130 ticks of the x run)\n")
L.append("| | warm | cold |")
L.append("|---|---|---|")
for t in ("double", "float"):
    L.append(f"| {t} | {us(f'BM_C1Tick<{t}, true>', 'per_tick')} us | {us(f'BM_C1Tick<{t}, false>', 'per_tick')} us |")
L.append("\n## Scaling over N (sine x run at each N; solve only)\n")
L.append("| N | cold: per solve | cold: per iteration | warm: per solve | warm: per iteration | iterations cold / warm |")
L.append("|---|---|---|---|---|---|")
per_iter = {}
for n in (25, 50, 100, 200):
    c, w = rows.get(f"BM_Scaling<{n}, false>"), rows.get(f"BM_Scaling<{n}, true>")
    if not c or not w:
        continue
    per_iter[n] = c["per_iter"]
    L.append(f"| {n} | {c['per_solve']*1e6:.2f} us | {c['per_iter']*1e9:.0f} ns | {w['per_solve']*1e6:.2f} us | "
             f"{w['per_iter']*1e9:.0f} ns | {c['iters']:.2f} / {w['iters']:.2f} |")
if 25 in per_iter and 200 in per_iter:
    L.append(f"\nCold time per iteration, N = 200 vs N = 25: x{per_iter[200] / per_iter[25]:.2f} for x8 in N "
             "(linear or better).\n")
L.append("## Instructions per controller tick (callgrind, C1, N = 100, double)\n")
if ticks:
    L.append("| axis | ticks | median Ir | max Ir (tick, iterations) |")
    L.append("|---|---|---|---|")
    for axis in sorted(ticks):
        v = ticks[axis]
        worst = max(v)
        L.append(f"| {axis} | {len(v)} | {int(statistics.median([x[0] for x in v])):,} | "
                 f"{worst[0]:,} (tick {worst[1]}, {worst[2]} iterations) |")
    L.append("\nOne dump per `AxisController::tick()` (assembly, closed-form feasibility, solve, fallback), "
             "via `valgrind --tool=callgrind --instr-atstart=no` and CALLGRIND_START/STOP_INSTRUMENTATION around "
             "each tick (`bench/callgrind_ticks.cpp`).\n")
else:
    L.append(cg_line + "\n")
L.append("## Memory\n")
L.append((sizes.replace("sizeof: ", "`sizeof`: ") if sizes else "n/a") + " (`workspace_bytes()` is the solver's sizeof).\n")
L.append("Raw outputs: `benchmark.txt`/`benchmark.json` (Google Benchmark), `cmpc_qp_bench_*.txt`, `callgrind/`.")
open(os.path.join(out, "summary.md"), "w").write("\n".join(L) + "\n")
print("\n".join(L))
PY
echo "bench.sh: wrote $root/$out/summary.md"
