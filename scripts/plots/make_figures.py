#!/usr/bin/python3
"""Figures of the study from cmpc-sim's CSVs (paper Figs. 4-6 and the margin maps).

Usage: /usr/bin/python3 scripts/plots/make_figures.py --runs DIR [--map margin_map.csv]
                        [--limits initial_limit.csv] --out DIR
                        [--plan-sine 1.02] [--plan-random 0.8]
DIR holds <scenario>_<controller>_<axis>.csv and <scenario>_c1_<axis>_plan_<t_k>.csv as written by
`cmpc-sim run` / `cmpc-sim report`. Everything is in the surface frame S, SI units.
Needs matplotlib (Debian: python3-matplotlib); run with /usr/bin/python3.
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

AXIS_COLOUR = {"x": "tab:red", "y": "tab:blue"}
BOX_GREEN = "#2ca02c"


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return rows


def column(rows, name, cast=float):
    return [cast(r[name]) for r in rows]


def trace(runs, scenario, controller, axis):
    path = os.path.join(runs, f"{scenario}_{controller}_{axis}.csv")
    return read_csv(path) if os.path.exists(path) else None


def plan_label(t):
    return f"{t:.4g}"


def first_failure(rows):
    for r in rows:
        if r["feasible"] == "0":
            return float(r["t"])
    return None


def outcome_text(runs, scenario, controller):
    fails = []
    for axis in ("x", "y"):
        rows = trace(runs, scenario, controller, axis)
        if rows:
            t = first_failure(rows)
            if t is not None:
                fails.append((t, axis))
    if not fails:
        return "survived"
    t = min(f[0] for f in fails)
    axes = " and ".join(a for (tt, a) in fails if tt == t)
    return f"failed at t = {t:.2f} s on {axes}"


def fig4(runs, out):
    fig, axes = plt.subplots(2, 1, figsize=(7.0, 5.6), sharex=False)
    for ax, scenario, title in zip(axes, ("sine", "random"), ("(a) sinusoidal", "(b) random")):
        for axis in ("x", "y"):
            rows = trace(runs, scenario, "c1", axis) or trace(runs, scenario, "c2", axis)
            if not rows:
                continue
            ax.plot(column(rows, "t"), column(rows, "surface_acc"), color=AXIS_COLOUR[axis],
                    label=f"$\\ddot{{{axis}}}_s$")
        ax.set_title(f"{title} surface acceleration")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("acceleration (m/s$^2$)")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left")
    fig.tight_layout()
    path = os.path.join(out, "fig4_disturbances.png")
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def read_plan(runs, scenario, axis, t_k):
    path = os.path.join(runs, f"{scenario}_c1_{axis}_plan_{plan_label(t_k)}.csv")
    if not os.path.exists(path):
        return None
    return read_csv(path)


def step_xy(t, u, dt):
    """Zero-order-hold staircase of a plan: slice i holds u[i] on [t_i, t_i + dt)."""
    xs, ys = [], []
    for ti, ui in zip(t, u):
        xs += [ti, ti + dt]
        ys += [ui, ui]
    return xs, ys


def fig5(runs, out, scenario, t_k):
    px, py = read_plan(runs, scenario, "x", t_k), read_plan(runs, scenario, "y", t_k)
    if not px or not py:
        print(f"make_figures: no C1 plans for {scenario} at t_k = {t_k}", file=sys.stderr)
        return None
    fig, axes = plt.subplots(1, 3, figsize=(15.0, 5.2))
    notes = []
    for ax, rows, axis in ((axes[0], px, "x"), (axes[1], py, "y")):
        t = column(rows, "t")
        dt = t[1] - t[0] if len(t) > 1 else 0.01
        lo, hi = column(rows, "region_lo"), column(rows, "region_hi")
        bx, blo = step_xy(t, lo, dt)
        _, bhi = step_xy(t, hi, dt)
        ax.fill_between(bx, blo, bhi, color=BOX_GREEN, alpha=0.18, linewidth=0)
        ax.plot(bx, blo, color=BOX_GREEN, lw=1.0, label="ZMP box")
        ax.plot(bx, bhi, color=BOX_GREEN, lw=1.0)
        sx, su = step_xy(t, column(rows, "U_u"), dt)
        _, sl = step_xy(t, column(rows, "U_l"), dt)
        ax.plot(sx, su, color="tab:red", lw=1.4, label=f"$U^u$ (upper envelope $\\ddot{{{axis}}}_s^u$)")
        ax.plot(sx, sl, color="tab:blue", lw=1.4, ls="--", label=f"$U^l$ (lower envelope $\\ddot{{{axis}}}_s^l$)")
        ax.set_xlabel("t (s)")
        ax.set_ylabel(f"{axis} ZMP (m)")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2, fontsize=8, frameon=False)
        if rows[0]["feasible"] == "0":
            notes.append(axis)
    # x-y: each slice's box, the plans of both branches.
    ax = axes[2]
    boxes = {}
    for rx, ry in zip(px, py):
        key = (round(float(rx["region_lo"]), 9), round(float(rx["region_hi"]), 9),
               round(float(ry["region_lo"]), 9), round(float(ry["region_hi"]), 9))
        boxes[key] = boxes.get(key, 0) + 1
    for (xl, xh, yl, yh), count in boxes.items():
        steady = count >= 3  # a stance box (held for many slices), not a double-stance transit
        ax.add_patch(Rectangle((xl, yl), xh - xl, yh - yl, fill=steady, facecolor=BOX_GREEN,
                               alpha=0.25 if steady else 0.5, edgecolor=BOX_GREEN,
                               lw=1.2 if steady else 0.4))
    ax.plot(column(px, "U_u"), column(py, "U_u"), color="tab:red", lw=1.4, marker=".", ms=3, label="$U^u$")
    ax.plot(column(px, "U_l"), column(py, "U_l"), color="tab:blue", lw=1.4, ls="--", marker=".", ms=3,
            label="$U^l$")
    ax.plot([float(px[0]["U_u"])], [float(py[0]["U_u"])], "k*", ms=10, label="applied $U[0]$")
    ax.add_patch(Rectangle((0, 0), 0, 0, facecolor=BOX_GREEN, alpha=0.25, edgecolor=BOX_GREEN, label="ZMP boxes"))
    ax.set_xlabel("x ZMP (m)")
    ax.set_ylabel("y ZMP (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=4, fontsize=8, frameon=False)
    title = f"C1 predicted ZMP over one horizon, {scenario} disturbance, $t_k$ = {t_k:g} s"
    if notes:
        title += f"  (hard QP infeasible on {' and '.join(notes)}: fallback plan shown)"
    fig.suptitle(title)
    fig.tight_layout()
    path = os.path.join(out, f"fig5_{scenario}.png")
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def region_boxes(rx, ry):
    """Footprint boxes of the executed walk: x and y boxes of slice 0 at each tick, deduplicated."""
    boxes = {}
    for a, b in zip(rx, ry):
        key = (round(float(a["region_lo"]), 9), round(float(a["region_hi"]), 9),
               round(float(b["region_lo"]), 9), round(float(b["region_hi"]), 9))
        boxes[key] = boxes.get(key, 0) + 1
    return boxes


def fig6(runs, out):
    fig, axes = plt.subplots(2, 2, figsize=(12.0, 7.4))
    for row, scenario in enumerate(("sine", "random")):
        for col, controller in enumerate(("c1", "c2")):
            ax = axes[row][col]
            rx, ry = trace(runs, scenario, controller, "x"), trace(runs, scenario, controller, "y")
            if not rx or not ry:
                ax.set_visible(False)
                continue
            for (xl, xh, yl, yh), count in region_boxes(rx, ry).items():
                steady = count >= 3
                ax.add_patch(Rectangle((xl, yl), xh - xl, yh - yl, fill=steady, facecolor=BOX_GREEN,
                                       alpha=0.2 if steady else 0.4, edgecolor=BOX_GREEN, lw=0.8 if steady else 0.3))
            zx, zy = column(rx, "zmp"), column(ry, "zmp")
            cx, cy = column(rx, "com"), column(ry, "com")
            ax.plot(zx, zy, color="tab:blue", lw=1.2, label="ZMP")
            ax.plot(cx, cy, color="tab:red", lw=1.2, label="COM")
            fails = [t for t in (first_failure(rx), first_failure(ry)) if t is not None]
            if fails:
                k = int(round(min(fails) / (float(rx[1]["t"]) - float(rx[0]["t"]))))
                ax.plot([cx[k]], [cy[k]], "kx", ms=9, mew=2, label="first infeasible tick")
            # Keep the walk readable when the COM diverges after a failure.
            xlo = min(float(r["region_lo"]) for r in rx) - 0.05
            xhi = max(float(r["region_hi"]) for r in rx) + 0.05
            ylo = min(float(r["region_lo"]) for r in ry) - 0.05
            yhi = max(float(r["region_hi"]) for r in ry) + 0.05
            ax.set_xlim(xlo, xhi)
            ax.set_ylim(ylo, yhi)
            name = "C1 (CMPC)" if controller == "c1" else "C2 (regular MPC)"
            ax.set_title(f"{name}, {scenario}: {outcome_text(runs, scenario, controller)}", fontsize=10)
            ax.set_xlabel("x (m)")
            ax.set_ylabel("y (m)")
            ax.grid(alpha=0.3)
            ax.legend(loc="upper left", fontsize=8)
    fig.suptitle("Executed ZMP (blue) and COM (red) in the surface frame; green: ZMP boxes")
    fig.tight_layout()
    path = os.path.join(out, "fig6_zmp_com.png")
    fig.savefig(path, dpi=130)
    plt.close(fig)

    fig, axes = plt.subplots(4, 2, figsize=(12.0, 11.0), sharex=True)
    for r_i, (scenario, axis) in enumerate((("sine", "x"), ("sine", "y"), ("random", "x"), ("random", "y"))):
        for col, controller in enumerate(("c1", "c2")):
            ax = axes[r_i][col]
            rows = trace(runs, scenario, controller, axis)
            if not rows:
                ax.set_visible(False)
                continue
            t = column(rows, "t")
            lo, hi = column(rows, "region_lo"), column(rows, "region_hi")
            ax.fill_between(t, lo, hi, color=BOX_GREEN, alpha=0.2, step="post", label="ZMP box")
            ax.plot(t, column(rows, "zmp"), color="tab:blue", lw=1.2, drawstyle="steps-post", label="ZMP")
            ax.plot(t, column(rows, "com"), color="tab:red", lw=1.2, label="COM")
            ax.plot(t, column(rows, "dcm"), color="0.4", lw=0.8, ls=":", label="DCM")
            tf = first_failure(rows)
            if tf is not None:
                ax.axvline(tf, color="k", lw=1.0, ls="--", label=f"first infeasible ({tf:.2f} s)")
            ax.set_ylim(min(lo) - 0.04, max(hi) + 0.04)
            name = "C1" if controller == "c1" else "C2"
            ax.set_title(f"{name}, {scenario}, {axis}", fontsize=10)
            ax.set_ylabel(f"{axis} (m)")
            ax.grid(alpha=0.3)
            ax.legend(loc="upper left", fontsize=7, ncol=2)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    fig.suptitle("ZMP, COM and DCM over time (surface frame); after a failure the run continues on the fallback")
    fig.tight_layout()
    path2 = os.path.join(out, "fig6_time.png")
    fig.savefig(path2, dpi=110)
    plt.close(fig)
    return path


def read_limits(path):
    """initial_limit.csv of cmpc-sim report: C1's t = 0 amplitude limit per (axis, tail)."""
    if not path or not os.path.exists(path):
        return {}
    return {(r["axis"], r["tail"]): float(r["limit"]) for r in read_csv(path) if r["limit"]}


def margin_maps(map_csv, out, limits_csv=None):
    import numpy as np

    rows = read_csv(map_csv)
    limits = read_limits(limits_csv)
    paths = []
    for tail in ("hold", "truncated"):
        sel = [r for r in rows if r["tail"] == tail]
        if not sel:
            continue
        fs = sorted({float(r["f"]) for r in sel})
        accs = sorted({float(r["acc_amplitude"]) for r in sel})
        fig, axes = plt.subplots(2, 2, figsize=(11.0, 8.4), sharex=True, sharey=True)
        mesh = None
        for i, axis in enumerate(("x", "y")):
            for j, controller in enumerate(("c1", "c2")):
                ax = axes[i][j]
                grid = np.full((len(accs), len(fs)), np.nan)
                for r in sel:
                    if r["axis"] != axis or r["controller"] != controller:
                        continue
                    a_i, f_i = accs.index(float(r["acc_amplitude"])), fs.index(float(r["f"]))
                    grid[a_i, f_i] = float(r["fail_time"]) if r["passed"] == "0" else np.nan
                survived = sum(1 for r in sel if r["axis"] == axis and r["controller"] == controller and r["passed"] == "1")
                total = sum(1 for r in sel if r["axis"] == axis and r["controller"] == controller)
                df = (fs[1] - fs[0]) if len(fs) > 1 else 0.1
                da = (accs[1] - accs[0]) if len(accs) > 1 else 0.1
                edges_f = [f - df / 2 for f in fs] + [fs[-1] + df / 2]
                edges_a = [a - da / 2 for a in accs] + [accs[-1] + da / 2]
                ax.set_facecolor("white")
                mesh = ax.pcolormesh(edges_f, edges_a, np.ma.masked_invalid(grid), cmap="magma", vmin=0.0,
                                     vmax=max(float(r["fail_time"] or 0) for r in sel if r["passed"] == "0")
                                     if any(r["passed"] == "0" for r in sel) else 1.0, shading="flat")
                lim = limits.get((axis, tail))
                if controller == "c1" and lim is not None and accs[0] <= lim <= accs[-1]:
                    ax.axhline(lim, color="tab:cyan", lw=1.6, ls="--")
                    ax.text(fs[-1], lim, f" t = 0 limit A* = {lim:.4f} m/s$^2$ ", color="tab:cyan", ha="right",
                            va="bottom", fontsize=9, fontweight="bold")
                name = "C1 (CMPC)" if controller == "c1" else "C2 (regular MPC)"
                ax.set_title(f"{name}, {axis} axis: {survived}/{total} cells survive", fontsize=10)
                if i == 1:
                    ax.set_xlabel("surface frequency f (Hz)")
                if j == 0:
                    ax.set_ylabel("acceleration amplitude $A(2\\pi f)^2$ (m/s$^2$)")
                ax.grid(alpha=0.2)
        if mesh is not None:
            cbar = fig.colorbar(mesh, ax=axes, shrink=0.85)
            cbar.set_label("time of the first infeasible tick (s); white: survived the run")
        fig.suptitle(f"Stability margin map, tail {tail}")
        path = os.path.join(out, f"margin_map_{tail}.png")
        fig.savefig(path, dpi=120)
        plt.close(fig)
        paths.append(path)
    return paths


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs", required=True, help="directory of the run CSVs")
    p.add_argument("--map", help="margin_map.csv")
    p.add_argument("--limits", help="initial_limit.csv (C1's t = 0 limit, drawn on the maps)")
    p.add_argument("--out", required=True, help="directory for the PNGs")
    p.add_argument("--plan-sine", type=float, default=1.02)
    p.add_argument("--plan-random", type=float, default=0.8)
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    made = [fig4(a.runs, a.out), fig5(a.runs, a.out, "sine", a.plan_sine), fig5(a.runs, a.out, "random", a.plan_random),
            fig6(a.runs, a.out)]
    if a.map and os.path.exists(a.map):
        made += margin_maps(a.map, a.out, a.limits)
    for m in made:
        if m:
            print(f"make_figures: wrote {m}")
    return 0 if all(made) else 1


if __name__ == "__main__":
    sys.exit(main())
