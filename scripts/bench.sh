#!/usr/bin/env bash
# Benchmarks of the tick QP solver; writes results/bench/summary.md (and the raw outputs beside it).
#   1. builds the release preset (benchmarks on),
#   2. the paper's sine run's QPs (C1, N = 100, both axes) from `cmpc-sim run --dump-qp`
#      (or, if the simulator is not built, from `cmpc-qp gen --sine x`),
#   3. Google Benchmark: C1 ticks (assembly + solve) warm/cold, double/float; scaling over N;
#      the file's QPs,
#   4. `cmpc-qp bench` on that file (per-solve median / p99 / max, minimum of repeats),
#   5. the flight tick (AxisControllerT::tick) replayed over the paper's sine and random runs (C1 and
#      C2, both axes, N = 100, double, recorded by `cmpc-sim run`), current solver and, built beside
#      it, the baseline of bench/baseline/ (the solver and controller before issue 13): wall time
#      per tick (minimum of 7 repeats) and instructions per tick under callgrind (one dump per tick),
#      before and after side by side.
# Usage: scripts/bench.sh [--quick]      (--quick: shorter Google Benchmark runs)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
min_time=0.5
[ "${1:-}" = "--quick" ] && min_time=0.1

cmake --preset host-release -DCMPC_BUILD_BENCH=ON > /dev/null
cmake --build --preset host-release --target cmpc-sim cmpc-qp cmpc-bench-solver cmpc-bench-ticks cmpc-bench-ticks-baseline
build=build/host-release
out=results/bench
mkdir -p "$out"
qp_tool=$build/tools/qp/cmpc-qp
sim=$build/tools/sim/cmpc-sim
for exe in "$qp_tool" "$sim" "$build/bench/cmpc-bench-solver"; do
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
# C2's QPs of the same run (the baseline of the paper), per solve likewise.
qpfile_c2=$out/sine_c2_n100.qp
if [ -x "$sim" ]; then
  "$sim" run --config config/paper.toml --set controller.kind=c2 --set scenario.kind=sine --no-timing \
    --out "$out/sim_c2" --force --dump-qp "$qpfile_c2" > "$out/sim_c2.log"
  "$qp_tool" bench "$qpfile_c2" --repeats 7 > "$out/cmpc_qp_bench_c2_double.txt"
fi

# ---- 5. the flight tick over recorded runs, baseline and current ---------------------------------
runs_dir=$out/runs
mkdir -p "$runs_dir"
run_files=()
for scenario in sine random; do
  for ctrl in c1 c2; do
    "$sim" run --config config/paper.toml --set controller.kind=$ctrl --set scenario.kind=$scenario --no-timing \
      --out "$runs_dir/$scenario-$ctrl" --force > /dev/null
    run_files+=("$runs_dir/$scenario-$ctrl/${scenario}_${ctrl}_x.csv" "$runs_dir/$scenario-$ctrl/${scenario}_${ctrl}_y.csv")
  done
done
cg_line="callgrind not run (valgrind or cmpc-bench-ticks missing)"
for variant in baseline current; do
  exe=$build/bench/cmpc-bench-ticks
  [ $variant = baseline ] && exe=$build/bench/cmpc-bench-ticks-baseline
  [ -x "$exe" ] || continue
  "$exe" --time 7 "${run_files[@]}" > "$out/ticks_time_$variant.txt"
  cg_dir=$out/callgrind_$variant
  rm -rf "$cg_dir"
  mkdir -p "$cg_dir"
  if command -v valgrind > /dev/null; then
    valgrind --tool=callgrind --instr-atstart=no --callgrind-out-file="$cg_dir/cg.%p" \
      "$exe" "${run_files[@]}" > "$cg_dir/driver.log" 2> "$cg_dir/valgrind.log"
    cg_line=ok
  fi
done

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

configure_ir = {"baseline": {}, "current": {}}
def callgrind(variant):
    ticks = {}
    for f in glob.glob(os.path.join(out, "callgrind_" + variant, "cg.*")):
        text = open(f, errors="replace").read()
        m = re.search(r"^desc: Trigger: Client Request: run (\S+) tick (\d+) iterations (\d+)", text, re.M)
        c = re.search(r"^desc: Trigger: Client Request: run (\S+) configure", text, re.M)
        t = re.search(r"^totals: (\d+)", text, re.M)
        if m and t:
            ticks.setdefault(m.group(1), []).append((int(t.group(1)), int(m.group(2)), int(m.group(3))))
        elif c and t:
            configure_ir[variant][c.group(1)] = int(t.group(1))
    return ticks

def tick_times(variant):
    res = {}
    path = os.path.join(out, f"ticks_time_{variant}.txt")
    if not os.path.exists(path):
        return res
    for l in open(path):
        if l.startswith("ticks: run "):
            w = l.split()
            res[w[2]] = dict(zip(w[3::2], w[4::2]))
    return res

cg = {v: callgrind(v) for v in ("baseline", "current")}
tt = {v: tick_times(v) for v in ("baseline", "current")}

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
L.append("Warm: the solves warm-started from their predecessor in the file's sequence (the dump holds two, "
         "the x axis's ticks and the y axis's, each starting cold); cold: every instance.\n")
L.append("| | warm median | warm p99 | warm max | cold median | cold max | iterations median / max (warm) |")
L.append("|---|---|---|---|---|---|---|")
rows_qp = [("C1 double", d), ("C1 float", fl)]
c2_path = os.path.join(out, "cmpc_qp_bench_c2_double.txt")
if os.path.exists(c2_path):
    rows_qp.append(("C2 double (sine_c2_n100.qp)", bench_line(c2_path)))
for name, b in rows_qp:
    L.append(f"| {name} ({b.get('warm', '?')} warm of {b['instances']}) | {b['warm_median_us']} us | "
             f"{b['warm_p99_us']} us | {b['warm_max_us']} us | "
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
             "(x8 is linear; wall times on a shared machine drift by tens of percent).\n")
L.append("## The flight tick, before / after (`AxisControllerT::tick`, N = 100, double, replayed over the runs of `cmpc-sim run`)\n")
L.append("Before: `cmpc-bench-ticks-baseline` (bench/baseline/: the solver and controller before issue 13); "
         "after: `cmpc-bench-ticks` (the current core). Same inputs, same run.\n")
if cg["current"]:
    L.append("### Instructions per tick (callgrind, one dump per tick)\n")
    L.append("| run | ticks | median Ir before | after | mean Ir before | after | max Ir before (tick) | after (tick) |")
    L.append("|---|---|---|---|---|---|---|---|")
    for run in sorted(cg["current"]):
        a, b = cg["current"][run], cg["baseline"].get(run, [])
        med = lambda v: f"{int(statistics.median([x[0] for x in v])):,}" if v else "n/a"
        mean = lambda v: f"{int(statistics.mean([x[0] for x in v])):,}" if v else "n/a"
        mx = lambda v: (lambda w: f"{w[0]:,} ({w[1]})")(max(v)) if v else "n/a"
        L.append(f"| {run} | {len(a)} | {med(b)} | {med(a)} | {mean(b)} | {mean(a)} | {mx(b)} | {mx(a)} |")
    L.append("\nvia `valgrind --tool=callgrind --instr-atstart=no` with CALLGRIND_START/STOP_INSTRUMENTATION around each "
             "tick (`bench/callgrind_ticks.cpp`).\n")
    if configure_ir["current"]:
        L.append("`configure()` (start-up, not a tick; it ends in `reset()`, which in the current core solves the undisturbed "
                 "plan cold so that tick 0 warm-starts from its active set), instructions:\n")
        L.append("| run | before | after |")
        L.append("|---|---|---|")
        for run in sorted(configure_ir["current"]):
            bv = configure_ir["baseline"].get(run)
            L.append(f"| {run} | {bv:,} | {configure_ir['current'][run]:,} |" if bv is not None else
                     f"| {run} | n/a | {configure_ir['current'][run]:,} |")
        L.append("")
else:
    L.append(cg_line + "\n")
if cg["current"]:
    L.append("### Against the targets of issue 13 (C1: both axes pooled)\n")
    L.append("| measure | target | before | after |")
    L.append("|---|---|---|---|")
    def pooled(v, prefix):
        return [x[0] for r, t in cg[v].items() if r.startswith(prefix) for x in t]
    for label, target, prefix, fn in (
            ("C1 sine: median Ir per tick", "<= 75,000", "sine_c1", statistics.median),
            ("C1 sine and random: worst tick Ir (tick 0 included)", "<= 200,000", "", None),
            ("C1 random: mean Ir per tick", "<= 110,000", "random_c1", statistics.mean)):
        cells = []
        for v in ("baseline", "current"):
            if fn is None:
                vals = [x for r in cg[v] if "_c1_" in r for x in [t[0] for t in cg[v][r]]]
                cells.append(f"{max(vals):,}" if vals else "n/a")
            else:
                vals = pooled(v, prefix)
                cells.append(f"{int(fn(vals)):,}" if vals else "n/a")
        L.append(f"| {label} | {target} | {cells[0]} | {cells[1]} |")
    L.append("")
if tt["current"]:
    L.append("### Wall time per tick, us (each tick the minimum of 7 repeats from the same controller state)\n")
    L.append("| run | warm median before | after | warm p99 before | after | warm max before | after | cold median before | after | cold max before | after |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|")
    for run in sorted(tt["current"]):
        a, b = tt["current"][run], tt["baseline"].get(run, {})
        cells = []
        for k in ("warm_median_us", "warm_p99_us", "warm_max_us", "cold_median_us", "cold_max_us"):
            cells += [b.get(k, "n/a"), a.get(k, "n/a")]
        L.append(f"| {run} | " + " | ".join(cells) + " |")
    L.append("")
L.append("## Memory\n")
L.append((sizes.replace("sizeof: ", "`sizeof`: ") if sizes else "n/a") + " (`workspace_bytes()` is the solver's sizeof).\n")
L.append("Raw outputs: `benchmark.txt`/`benchmark.json` (Google Benchmark), `cmpc_qp_bench_*.txt`, `ticks_time_*.txt`, `callgrind_baseline/`, `callgrind_current/`, `runs/`.")
open(os.path.join(out, "summary.md"), "w").write("\n".join(L) + "\n")
print("\n".join(L))
PY
echo "bench.sh: wrote $root/$out/summary.md"
