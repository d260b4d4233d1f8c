#!/usr/bin/python3
"""Compares two directories of simulator-format run CSVs (<scenario>_<controller>_<axis>.csv):
same files, same ticks, ZMP within a tolerance, and the same first infeasible tick.

Usage: compare_runs.py REF_DIR RUN_DIR --zmp-tol METRES
Exit status: 0 match, 1 mismatch, 2 bad input (missing directory or file, no CSVs, bad columns).
One line per file and a final "compare: PASS" or "compare: FAIL ..." line.
"""
import argparse
import csv
import glob
import math
import os
import sys


def fail_input(msg):
    print(f"compare: FAIL: {msg}")
    sys.exit(2)


def read_run(path):
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        fail_input(f"cannot read {path}: {e.strerror}")
    if not rows:
        fail_input(f"{path} has no ticks")
    for key in ("t", "zmp", "feasible"):
        if key not in rows[0]:
            fail_input(f"{path} has no '{key}' column")
    out = []
    for i, r in enumerate(rows):
        try:
            t, zmp, feasible = float(r["t"]), float(r["zmp"]), int(r["feasible"])
        except ValueError:
            fail_input(f"{path} row {i + 2}: t/zmp/feasible not numbers")
        if not (math.isfinite(t) and math.isfinite(zmp)):
            fail_input(f"{path} row {i + 2}: non-finite value")
        out.append((t, zmp, feasible))
    return out


def first_infeasible(run):
    return next((i for i, (_, _, feasible) in enumerate(run) if feasible == 0), None)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("ref")
    ap.add_argument("run")
    ap.add_argument("--zmp-tol", type=float, required=True)
    a = ap.parse_args()
    for d in (a.ref, a.run):
        if not os.path.isdir(d):
            fail_input(f"no directory {d}")
    names = sorted(os.path.basename(p) for p in glob.glob(os.path.join(a.ref, "*_*_*.csv")) if "_plan_" not in p)
    if not names:
        fail_input(f"no run CSVs in {a.ref}")
    bad = []
    for name in names:
        other = os.path.join(a.run, name)
        if not os.path.isfile(other):
            fail_input(f"{name} is in {a.ref} but not in {a.run}")
        ref, run = read_run(os.path.join(a.ref, name)), read_run(other)
        problems = []
        if len(ref) != len(run):
            problems.append(f"{len(ref)} vs {len(run)} ticks")
        n = min(len(ref), len(run))
        if any(abs(ref[i][0] - run[i][0]) > 1e-9 for i in range(n)):
            problems.append("tick times differ")
        dz = max(abs(ref[i][1] - run[i][1]) for i in range(n))
        if dz > a.zmp_tol:
            problems.append(f"zmp differs by {dz:.3g} m")
        fi_ref, fi_run = first_infeasible(ref), first_infeasible(run)
        if fi_ref != fi_run:
            problems.append(f"first infeasible tick {fi_ref} vs {fi_run}")
        print(f"compare: {name}: {n} ticks, max |dzmp| {dz:.3g} m (tol {a.zmp_tol:g}), "
              f"first infeasible tick {fi_ref} / {fi_run}" + (f" -- {'; '.join(problems)}" if problems else ""))
        if problems:
            bad.append(name)
    if bad:
        print(f"compare: FAIL: {len(bad)} of {len(names)} runs differ: {' '.join(bad)}")
        sys.exit(1)
    print(f"compare: PASS ({len(names)} runs)")


if __name__ == "__main__":
    main()
