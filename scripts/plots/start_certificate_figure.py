#!/usr/bin/python3
"""Figure of the start certificate (contract section 11): C1's certifiable symmetric amplitude A
(bounds [-A, A]) against the initial double stance T_init and against the start DCM xi_0, both
axes, both tails, with the paper's bounds marked.

Usage: /usr/bin/python3 scripts/plots/start_certificate_figure.py --csv start_certificate.csv
                        --out start_certificate.png [--t-init 0.25]
The CSV is written by `cmpc-sim report` (columns sweep, axis, tail, T_init, xi0, kind, limit,
binding). "unlimited" (every amplitude certifiable) is drawn at the top of the panel, "none" (not
even A = 0) at 0 with a cross. Needs matplotlib (Debian: python3-matplotlib).
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# The paper's bounds per axis (contract section 9; Table II's C1 amplitude margins), m/s^2.
PAPER_BOUNDS = {
    "x": [(0.04, "sine +-0.04"), (0.5, "random +-0.5"), (0.15, "Table II C1 0.15")],
    "y": [(0.22, "sine +-0.22"), (0.75, "random +-0.75"), (0.46, "Table II C1 0.46")],
}
TAIL_STYLE = {"hold": ("tab:red", "-"), "truncated": ("tab:blue", "--")}


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def series(rows, sweep, axis, tail, top):
    xs, ys, none_x = [], [], []
    for r in rows:
        if r["sweep"] != sweep or r["axis"] != axis or r["tail"] != tail:
            continue
        x = float(r["T_init"]) if sweep == "T_init" else float(r["xi0"]) * 1000.0
        if r["kind"] == "limited":
            y = float(r["limit"])
        elif r["kind"] == "unlimited":
            y = top
        else:
            y = 0.0
            none_x.append(x)
        xs.append(x)
        ys.append(min(y, top))
    return xs, ys, none_x


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--csv", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--t-init", type=float, default=0.25, help="the configured T_init, marked")
    a = p.parse_args()
    rows = read(a.csv)
    if not rows:
        print(f"start_certificate_figure: {a.csv} has no rows", file=sys.stderr)
        return 1
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    for col, axis in enumerate(("x", "y")):
        top = 1.2 * max(b for b, _ in PAPER_BOUNDS[axis])
        for row, sweep in enumerate(("T_init", "xi0")):
            ax = axes[row][col]
            for tail, (colour, style) in TAIL_STYLE.items():
                xs, ys, none_x = series(rows, sweep, axis, tail, top)
                ax.plot(xs, ys, style, color=colour, label=f"certifiable A, tail {tail}")
                if none_x:
                    ax.plot(none_x, [0.0] * len(none_x), "x", color=colour, label=f"cannot start ({tail})")
            for value, label in PAPER_BOUNDS[axis]:
                ax.axhline(value, color="0.4", lw=0.8, ls=":")
                ax.text(ax.get_xlim()[0], value, " " + label, va="bottom", fontsize=8, color="0.3")
            ax.axhline(top, color="0.8", lw=0.6)
            ax.text(ax.get_xlim()[1], top, "every A (unlimited) ", va="bottom", ha="right", fontsize=8, color="0.5")
            if sweep == "T_init":
                ax.axvline(a.t_init, color="k", lw=0.8, ls="-.")
                ax.set_xlabel("initial double stance T_init (s), xi_0 = 0")
            else:
                ax.set_xlabel(f"start DCM xi_0 (mm), at rest, T_init = {a.t_init:g} s")
            ax.set_ylim(-0.02 * top, 1.08 * top)
            ax.set_ylabel(f"certifiable amplitude on {axis} (m/s^2)")
            ax.set_title(f"{axis}: C1's tick 0 carries bounds [-A, A] up to")
            ax.grid(alpha=0.3)
            if row == 0 and col == 0:
                ax.legend(fontsize=8, loc="center right")
    fig.suptitle("Start certificate (contract section 11): a_0 = 0, the paper's jerk bounds")
    fig.tight_layout()
    tmp = a.out + ".tmp.png"  # complete or absent: written aside, then renamed
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, a.out)
    print(f"start_certificate_figure: wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
