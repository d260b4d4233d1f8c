#!/usr/bin/python3
"""Checks one bare-metal run (tests/cross/baremetal's cmpc-bm.elf or cmpc-bm-loop.elf under
qemu-system-arm) and its image; with --no-run, a board image that is not run (firmware/baremetal's
cmpc-board-<board>.elf: it loops forever on its bus), checked for its memory and symbols only.

- The closed loop: every (scenario, controller, axis) trace against the host's `cmpc-sim run` CSV
  of the same scenario: same ticks, |zmp - host| <= --tol, same first infeasible tick (--same-fail;
  without it the first infeasible ticks are reported only).
- Instructions per tick (both axes' controller ticks, SysTick under -icount shift=0): median and
  maximum per scenario and controller; C1's worst tick <= --instr-budget when given; the SysTick
  conversion must have reproduced the calibration loop.
- Fixed memory: no malloc/free/realloc/calloc/_sbrk, operator new/delete, __cxa_*/_Unwind_* or
  personality symbol (arm-none-eabi-nm), no .ARM.exidx/.ARM.extab section (readelf).
- Memory: text, data, bss (arm-none-eabi-size -A; the .stack region counted apart); worst-case
  stack from the -fcallgraph-info=su graphs (.ci) along the call graph from the reset handler,
  against the painted-stack high-water mark; static RAM + worst-case stack <= --ram-budget, flash
  (text, vector table, rodata) <= --flash-budget when given.
Writes a Markdown report (--report) and exits 1 on any failed check, 2 on bad input.
"""
import argparse
import csv
import glob
import os
import re
import statistics
import subprocess
import sys

# operator delete is not listed: the deleting destructors of classes with virtual destructors (the
# HAL's) name it, and firmware/baremetal/boards/mps2/no_delete.cpp defines it as a fault; with no operator
# new and no heap in the image nothing can reach it. It is reported when present.
FORBIDDEN = re.compile(r"^(malloc|free|realloc|calloc|_malloc_r|_free_r|_realloc_r|_calloc_r|_sbrk|_sbrk_r|"
                       r"_Znwj|_Znaj|_ZnwjRKSt9nothrow_t|_ZnajRKSt9nothrow_t|__cxa_.*|_Unwind_.*|"
                       r"__gxx_personality_v0|__aeabi_unwind_cpp_pr[0-9])$")


def fail_input(msg):
    print(f"baremetal_check: {msg}", file=sys.stderr)
    sys.exit(2)


def read_target_csv(path):
    meta, rows = {}, []
    try:
        with open(path) as f:
            lines = f.read().splitlines()
    except OSError as e:
        fail_input(f"cannot read {path}: {e}")
    data = [l for l in lines if not l.startswith("#")]
    for l in lines:
        if l.startswith("# "):
            parts = l[2:].split(",")
            meta[parts[0]] = parts[1:]
    if not data or data[0] != "scenario,t,axis,controller,zmp,feasible,instructions":
        fail_input(f"{path}: missing CSV header")
    for r in csv.DictReader(data):
        rows.append(r)
    if not rows:
        fail_input(f"{path}: no ticks")
    return meta, rows


def read_host(host_dir, scenario, controller, axis):
    path = os.path.join(host_dir, scenario, f"{scenario}_{controller}_{axis}.csv")
    try:
        with open(path) as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        fail_input(f"cannot read host trace {path}: {e}")
    if not rows:
        fail_input(f"{path}: empty host trace")
    return rows


def first_infeasible(feasible_flags):
    for k, v in enumerate(feasible_flags):
        if v != "1":
            return k
    return -1


def tool(name, *args):
    return subprocess.run([name, *args], check=True, capture_output=True, text=True).stdout


def section_sizes(elf):
    sizes = {}
    for line in tool("arm-none-eabi-size", "-A", elf).splitlines():
        m = re.match(r"^(\.\S+)\s+(\d+)\s+(\d+)", line)
        if m:
            sizes[m.group(1)] = int(m.group(2))
    return sizes


def parse_ci(ci_dirs):
    """Per-function stack bytes and call edges of every .ci file under ci_dirs; every object file
    there must have its .ci (a compiler cache that restores objects only would hide frames)."""
    files = []
    for d in ci_dirs:
        found = glob.glob(os.path.join(d, "**", "*.ci"), recursive=True)
        objs = glob.glob(os.path.join(d, "**", "*.obj"), recursive=True)
        if not found:
            fail_input(f"no .ci files under {d}")
        missing = [o for o in objs if not os.path.exists(o[:-len(".obj")] + ".ci")]
        if missing:
            fail_input(f"objects without a .ci call graph (rebuild without ccache): {missing}")
        files += found
    defined = {}   # assembler name -> list of (tu, bytes, qualifier)
    edges = {}     # (tu, name) -> set of callee names
    node_re = re.compile(r'^node: \{ title: "([^"]*)" label: "([^"]*)"')
    edge_re = re.compile(r'^edge: \{ sourcename: "([^"]*)" targetname: "([^"]*)"')
    for ci in files:
        tu = ci
        with open(ci) as f:
            for line in f:
                m = node_re.match(line)
                if m:
                    title, label = m.groups()
                    name = title.split(":")[-1]
                    s = re.search(r"\\n(\d+) bytes \(([^)]*)\)$", label)
                    if s:
                        defined.setdefault(name, []).append((tu, int(s.group(1)), s.group(2)))
                    continue
                m = edge_re.match(line)
                if m:
                    src, dst = m.groups()
                    edges.setdefault((tu, src.split(":")[-1]), set()).add(dst.split(":")[-1])
    return defined, edges


def worst_stack(defined, edges, root, indirect=None):
    """Longest path (bytes) from root; functions without a .ci node count 0 and are listed. An
    indirect call (GCC's __indirect_call node) costs the deepest of the functions matching
    `indirect` (the virtual overrides it can reach), 0 when none is given."""
    external, dynamic = set(), set()
    memo, on_path = {}, set()

    def resolve(name, tu_hint):
        d = defined.get(name)
        if not d:
            # Calls name the complete-object constructor/destructor (C1/D1), which GCC emits as an
            # alias of the base-object one (C2/D2) that the graph lists.
            alias = re.sub(r"(C|D)1E", r"\g<1>2E", name)
            d = defined.get(alias)
        if not d:
            return None
        for entry in d:
            if entry[0] == tu_hint:
                return entry
        return d[0]

    def visit(name, tu_hint):
        if name == "__indirect_call" and indirect is not None:
            best, best_path = 0, []
            for cand in sorted(n for n in defined if indirect.search(n)):
                b, p = visit(cand, None)
                if b > best:
                    best, best_path = b, p
            return best, ["<indirect>"] + best_path
        entry = resolve(name, tu_hint)
        if entry is None:
            external.add(name)
            return 0, [name + " (no .ci: 0)"]
        tu, size, qual = entry
        if qual != "static":
            dynamic.add(f"{name} ({qual})")
        key = (tu, name)
        if key in memo:
            return memo[key]
        if key in on_path:
            fail_input(f"recursion through {name}: no static stack bound")
        on_path.add(key)
        best, best_path = 0, []
        for callee in sorted(edges.get(key, ())):
            b, p = visit(callee, tu)
            if b > best:
                best, best_path = b, p
        on_path.discard(key)
        memo[key] = (size + best, [f"{name} ({size})"] + best_path)
        return memo[key]

    total, path = visit(root, None)
    return total, path, sorted(external), sorted(dynamic)


def largest_static(elf, count=6):
    """The largest objects of .data and .bss as (bytes, demangled name), largest first: where the
    static RAM goes (the report's breakdown; the stack is the graph's)."""
    objs = []
    for line in tool("arm-none-eabi-nm", "--size-sort", "-S", "-C", elf).splitlines():
        parts = line.split(maxsplit=3)
        if len(parts) == 4 and parts[2] in "bBdD":
            objs.append((int(parts[1], 16), parts[3]))
    return sorted(objs, reverse=True)[:count]


def short_name(name):
    """A demangled name without template arguments, parameters and clone suffixes."""
    out, depth = [], 0
    for ch in name.replace("(anonymous namespace)::", "").split(" [clone")[0]:
        if ch in "<(":
            depth += 1
        elif ch in ">)":
            depth -= 1
        elif depth == 0:
            out.append(ch)
    return "".join(out).replace(" const", "").strip().split(" ")[-1]


def demangle(names):
    try:
        out = subprocess.run(["c++filt"], input="\n".join(names), capture_output=True, text=True, check=True).stdout
        return out.splitlines()
    except (OSError, subprocess.CalledProcessError):
        return names


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--name", required=True)
    ap.add_argument("--csv", help="the run's semihosting output (required unless --no-run)")
    ap.add_argument("--no-run", action="store_true", help="an image that is not run: memory and symbols only")
    ap.add_argument("--flash-budget", type=int, default=0, help="largest text + vector table, bytes")
    ap.add_argument("--elf", required=True)
    ap.add_argument("--ci-dir", required=True, action="append", help="object directory with .ci files (repeatable)")
    ap.add_argument("--host-dir", help="the host's reference runs (required unless --no-run)")
    ap.add_argument("--precision", choices=["double", "float"], required=True)
    ap.add_argument("--tol", type=float, required=True)
    ap.add_argument("--same-fail", action="store_true")
    ap.add_argument("--until-fail", action="store_true",
                    help="compare zmp only before the host's first infeasible tick (the fallback path after it "
                         "amplifies quantisation differences)")
    ap.add_argument("--ram-budget", type=int, required=True)
    ap.add_argument("--instr-budget", type=int, default=0)
    ap.add_argument("--report", required=True)
    ap.add_argument("--indirect-targets", default="",
                    help="regex of the functions an indirect call may reach (virtual overrides)")
    ap.add_argument("--advisory-memory", action="store_true",
                    help="RAM budget and unwinding sections reported, not failed (code outside this image's owner)")
    a = ap.parse_args()

    failures = []
    advisories = []
    if a.no_run:
        meta, rows = {}, []
    else:
        if not a.csv or not a.host_dir:
            fail_input("--csv and --host-dir are required unless --no-run")
        meta, rows = read_target_csv(a.csv)
    lines = [f"## {a.name} ({a.precision})", ""]
    if not a.no_run:

        if meta.get("precision", [""])[0] != a.precision:
            failures.append(f"image precision {meta.get('precision')} is not {a.precision}")
        if meta.get("exit_status", ["?"])[0] != "0":
            failures.append(f"image exit status {meta.get('exit_status')}")
        cal = meta.get("calibration")
        if not cal or len(cal) != 4:
            failures.append("no SysTick calibration line")
        else:
            expected, measured = int(cal[1]), int(cal[3])
            lines.append(f"SysTick conversion (25 MHz, 40 instructions per count) on a loop of {expected} "
                         f"instructions: measured {measured}.")
            if abs(measured - expected) > 160:
                failures.append(f"SysTick calibration: {measured} for {expected} instructions")

        # Closed loop against the host.
        groups = {}
        for r in rows:
            groups.setdefault((r["scenario"], r["controller"], r["axis"]), []).append(r)
        expected_groups = {(s, c, x) for s in ("sine", "random") for c in ("c1", "c2") for x in ("x", "y")}
        if set(groups) != expected_groups:
            failures.append(f"runs in the image's output: {sorted(groups)}")
        lines += ["", "| scenario | controller | axis | ticks | max abs zmp diff (m) | first infeasible tick target / host |",
                  "|---|---|---|---|---|---|"]
        max_diff_all = 0.0
        for key in sorted(groups):
            tgt = groups[key]
            host = read_host(a.host_dir, *key)
            if len(tgt) != len(host):
                failures.append(f"{key}: {len(tgt)} ticks on the target, {len(host)} on the host")
                continue
            diff = 0.0
            fh = first_infeasible([r["feasible"] for r in host])
            upto = fh if (a.until_fail and fh >= 0) else len(host)
            for t_row, h_row in list(zip(tgt, host))[:upto]:
                if abs(float(t_row["t"]) - float(h_row["t"])) > 1e-12:
                    failures.append(f"{key}: tick times differ ({t_row['t']} vs {h_row['t']})")
                    break
                diff = max(diff, abs(float(t_row["zmp"]) - float(h_row["zmp"])))
            max_diff_all = max(max_diff_all, diff)
            ft = first_infeasible([r["feasible"] for r in tgt])
            lines.append(f"| {key[0]} | {key[1]} | {key[2]} | {len(tgt)} | {diff:.3g} | {ft} / {fh} |")
            if not diff <= a.tol:
                failures.append(f"{key}: zmp differs from the host by {diff:.3g} m > {a.tol:g}")
            if a.same_fail and ft != fh:
                failures.append(f"{key}: first infeasible tick {ft} on the target, {fh} on the host")
        lines.append("")
        lines.append(f"Largest |zmp - host| over all runs: {max_diff_all:.3g} m (tolerance {a.tol:g} m"
                     + (", up to each run's first infeasible tick)." if a.until_fail else ")."))

        # Instructions per tick: both axes' controller ticks of one tick.
        lines += ["", "| scenario | controller | instructions per tick: median | max |", "|---|---|---|---|"]
        per_tick = {}
        for r in rows:
            per_tick.setdefault((r["scenario"], r["controller"]), {}).setdefault(r["t"], 0)
            per_tick[(r["scenario"], r["controller"])][r["t"]] += int(r["instructions"])
        c1_max = 0
        for key in sorted(per_tick):
            v = list(per_tick[key].values())
            lines.append(f"| {key[0]} | {key[1]} | {int(statistics.median(v))} | {max(v)} |")
            if key[1] == "c1":
                c1_max = max(c1_max, max(v))
        if a.instr_budget:
            lines.append(f"\nC1 worst tick (both axes): {c1_max} instructions, budget {a.instr_budget}.")
            if c1_max > a.instr_budget:
                failures.append(f"C1 worst tick {c1_max} instructions > {a.instr_budget}")

    # Fixed memory.
    nm_lines = [l.split() for l in tool("arm-none-eabi-nm", a.elf).splitlines() if l.strip()]
    syms = [l[-1] for l in nm_lines]
    bad = sorted({s for s in syms if FORBIDDEN.match(s)})
    deletes = sorted({l[-1] for l in nm_lines if re.match(r"^_Zd[la]Pv", l[-1])})
    undefined = sorted({l[-1] for l in nm_lines if len(l) >= 2 and l[-2] == "U"})
    if undefined:
        failures.append(f"undefined symbols in the image: {undefined}")
    sections = section_sizes(a.elf)
    unwind = [s for s in sections if s.startswith(".ARM.exidx") or s.startswith(".ARM.extab")]
    lines.append("")
    lines.append(f"Heap/exception symbols (arm-none-eabi-nm): {', '.join(bad) if bad else 'none'}; "
                 f"unwinding sections: {', '.join(unwind) if unwind else 'none'}.")
    if deletes:
        lines.append(f"operator delete present as the trap stub of no_delete.cpp (deleting destructors): {', '.join(deletes)}.")
    if bad:
        failures.append(f"forbidden symbols in the image: {bad}")
    if unwind:
        (advisories if a.advisory_memory else failures).append(f"unwinding sections in the image: {unwind}")

    # Memory (section sizes and the stack bound; nm_lines from the symbol check above).
    text = sum(v for k, v in sections.items() if k in (".isr_vector", ".text"))
    data = sections.get(".data", 0)
    bss = sections.get(".bss", 0)
    stack_region = sections.get(".stack", 0)
    defined, edges = parse_ci(a.ci_dir)
    roots = ["cmpc_bm_init", "main"]  # called in turn by Reset_Handler (no frame); main never returns
    indirect = re.compile(a.indirect_targets) if a.indirect_targets else None
    # Without a target list the only indirect call allowed is the empty static-constructor loop.
    nm_addr = {l[-1]: l[0] for l in nm_lines if len(l) == 3}
    if indirect is None and nm_addr.get("__init_array_start") != nm_addr.get("__init_array_end"):
        failures.append("static constructors present: their indirect calls are not in the stack bound")
    worst, worst_path, worst_root = -1, [], ""
    externals, dynamics = set(), set()
    for root in roots:
        b, p, ext, dyn = worst_stack(defined, edges, root, indirect)
        externals.update(ext)
        dynamics.update(dyn)
        if b > worst:
            worst, worst_path, worst_root = b, p, root
    tick_roots = sorted({n for n in defined if re.match(r"_ZN4cmpc15AxisControllerT.*4tick", n)})
    tick_lines = []
    for n in tick_roots:
        b, _, _, _ = worst_stack(defined, edges, n, indirect)
        tick_lines.append(f"{demangle([n])[0]}: {b} bytes")
    hwm = int(meta.get("stack_high_water_bytes", ["-1"])[0])
    stack = max(worst, hwm)
    ram = data + bss + stack
    lines += ["", f"Flash (text, with the vector table): {text} B"
              + (f" (with .data's load image {text + data} B, budget {a.flash_budget} B)" if a.flash_budget else "")
              + f"; RAM: data {data} B + bss {bss} B (the "
              f"{stack_region} B .stack region counted apart).",
              f"Worst-case stack from the call graph (-fcallgraph-info=su, root {worst_root}): {worst} B; "
              + (f"painted-stack high-water mark after the run: {hwm} B." if not a.no_run else
               "not run: no high-water mark, the graph's bound alone."),
              "Deepest path (bytes per frame): " + " -> ".join(
                  f"{short_name(n)} {p.rsplit('(', 1)[-1].rstrip(')')}" if "(" in p else p
                  for n, p in zip(demangle([p.split(' (')[0] for p in worst_path]), worst_path)) + ".",
              f"Library routines without a .ci graph (counted 0): {', '.join(sorted(externals))}.",
              "Largest static objects (arm-none-eabi-nm --size-sort -S, .data/.bss): "
              + ", ".join(f"{n} {b} B" for b, n in largest_static(a.elf)) + "."]
    if tick_lines:  # an axis tick compiled out of line (else it is inlined into the loop's)
        lines.insert(len(lines) - 2, "Tick alone: " + "; ".join(tick_lines) + ".")
    if "sizes" in meta:
        v = meta["sizes"]
        lines.append("Sizes on the target (the image's `# sizes` line, sizeof): "
                     + ", ".join(f"{v[i]} {v[i + 1]} B" for i in range(0, len(v) - 1, 2)) + ".")
    lines += [
              f"RAM = data + bss + max(graph, high-water) = {ram} B ({ram / 1024:.1f} KiB), budget "
              f"{a.ram_budget} B ({a.ram_budget / 1024:.0f} KiB)."]
    if dynamics:
        failures.append(f"functions with non-static stack: {sorted(dynamics)}")
    if a.flash_budget and text + data > a.flash_budget:
        failures.append(f"flash {text + data} B (text + vector table + .data's load image) > budget {a.flash_budget} B")
    if a.no_run:
        pass
    elif hwm < 0:
        failures.append("no stack high-water mark in the output")
    elif hwm > worst + 256:
        failures.append(f"high-water mark {hwm} B exceeds the call-graph bound {worst} B by more than the "
                        "256 B allowed for library routines without .ci graphs")
    if ram > a.ram_budget:
        (advisories if a.advisory_memory else failures).append(f"RAM {ram} B > budget {a.ram_budget} B")
    if stack_region < stack:
        failures.append(f"stack region {stack_region} B < worst-case stack {stack} B")

    lines.append("")
    if advisories:
        lines.append("Advisory (reported, not failed): " + "; ".join(advisories) + ".")
    lines.append("Result: " + ("PASS" if not failures else "FAIL: " + "; ".join(failures)))
    with open(a.report + ".tmp", "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(a.report + ".tmp", a.report)
    print("\n".join(lines))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
