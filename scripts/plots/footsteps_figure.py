#!/usr/bin/python3
"""A planner run from above (issue 18): the footsteps the controller accepted (rectangles of the
foot's size, rotated by their yaw; the plan's first feet grey), the ZMP admissible regions the
controller used (the active region at every tick, light), and the ZMP and COM paths.

Usage: /usr/bin/python3 scripts/plots/footsteps_figure.py --run DIR --out footsteps.png
                        [--foot 0.02 0.02] [--title TEXT]
DIR is a cmpc-sil --out directory of a planner run: plan_steps.csv (every step of every plan sent,
with the plan's answer), plan_ticks.csv (per tick: ZMP setpoint and applied ZMP, COM, the active
region and the stance feet). A step drawn is the last accepted version of its index; refused plans'
steps are drawn dashed red. Needs matplotlib (Debian: python3-matplotlib).
"""
import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Polygon, Rectangle  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def foot_corners(x, y, yaw, dx, dy):
    c, s = math.cos(yaw), math.sin(yaw)
    pts = []
    for ux, uy in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
        px, py = ux * dx / 2.0, uy * dy / 2.0
        pts.append((x + c * px - s * py, y + s * px + c * py))
    return pts


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--run", required=True, help="cmpc-sil --out directory of a planner run")
    p.add_argument("--out", required=True)
    p.add_argument("--foot", type=float, nargs=2, default=(0.02, 0.02), metavar=("D_X", "D_Y"),
                   help="foot size, m (the gait's d_x, d_y)")
    p.add_argument("--title", default="")
    a = p.parse_args()
    steps_path = os.path.join(a.run, "plan_steps.csv")
    ticks_path = os.path.join(a.run, "plan_ticks.csv")
    for path in (steps_path, ticks_path):
        if not os.path.isfile(path):
            print(f"footsteps_figure.py: {path}: no such file (a cmpc-sil run with planner.scenario set)", file=sys.stderr)
            return 2
    steps = read(steps_path)
    ticks = read(ticks_path)
    if not ticks:
        print(f"footsteps_figure.py: {ticks_path}: no tick", file=sys.stderr)
        return 2
    dx, dy = a.foot
    accepted = {}
    refused = []
    for s in steps:
        if s["answer"] == "accepted":
            accepted[int(s["index"])] = s
        else:
            refused.append(s)

    fig, ax = plt.subplots(figsize=(7.5, 6.5))
    # The regions the controller used (x and y intervals: an axis-aligned box), each distinct one
    # once: the stance feet's boxes, the double stances' moving boxes, the standing box.
    seen = set()
    for t in ticks:
        box = tuple(round(float(t[k]), 6) for k in ("region_x_lo", "region_x_hi", "region_y_lo", "region_y_hi"))
        if box in seen:
            continue
        seen.add(box)
        x0, x1, y0, y1 = box
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, facecolor="tab:green", edgecolor="tab:green",
                               lw=0.3, alpha=0.12))
    ax.plot([], [], color="tab:green", alpha=0.4, lw=6, label="active ZMP region (each tick's)")
    # The first stance feet (before the plan's first step).
    first = ticks[0]
    for side in ("left", "right"):
        ax.add_patch(Polygon(foot_corners(float(first[side + "_x"]), float(first[side + "_y"]), 0.0, dx, dy),
                             closed=True, facecolor="0.85", edgecolor="0.4", lw=0.8))
    for idx in sorted(accepted):
        s = accepted[idx]
        colour = "tab:blue" if s["foot"] == "left" else "tab:orange"
        ax.add_patch(Polygon(foot_corners(float(s["x"]), float(s["y"]), float(s["yaw"]), dx, dy), closed=True,
                             facecolor=colour, edgecolor="k", lw=0.6, alpha=0.55))
    for s in refused:
        ax.add_patch(Polygon(foot_corners(float(s["x"]), float(s["y"]), float(s["yaw"]), dx, dy), closed=True,
                             fill=False, edgecolor="tab:red", ls="--", lw=0.8))
    ax.plot([], [], color="tab:blue", alpha=0.55, lw=6, label="left foot")
    ax.plot([], [], color="tab:orange", alpha=0.55, lw=6, label="right foot")
    if refused:
        ax.plot([], [], color="tab:red", ls="--", label="refused plan's steps")
    ax.plot([float(t["zmp_x"]) for t in ticks], [float(t["zmp_y"]) for t in ticks], color="tab:red", lw=1.0,
            label="ZMP (setpoint)")
    ax.plot([float(t["com_x"]) for t in ticks], [float(t["com_y"]) for t in ticks], color="k", lw=1.4,
            label="COM")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m, surface frame)")
    ax.set_ylabel("y (m)")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    if a.title:
        ax.set_title(a.title, fontsize=10)
    fig.tight_layout()
    tmp = a.out + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, a.out)  # complete or absent
    return 0


if __name__ == "__main__":
    sys.exit(main())
