#!/usr/bin/python3
"""Small multiples of the sensitivity study (cmpc-sim sensitivity): each Table II cell against
gait.T_init, one band per tail over the disturbance's start offsets, the moving initial region
dotted, the paper's value dashed.

Usage: /usr/bin/python3 scripts/plots/sensitivity_figure.py --csv sensitivity.csv --out sensitivity.png
                        [--baseline-t-init 0.25]
Needs matplotlib (Debian: python3-matplotlib).
"""
import argparse
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# Quoted from the paper's Table II (../shared/paper/cmpc-bipedal-moving-surface.tex).
PAPER = {
    ("amplitude", "x", "c1"): 0.15, ("amplitude", "x", "c2"): 0.11,
    ("amplitude", "y", "c1"): 0.46, ("amplitude", "y", "c2"): 0.14,
    ("frequency", "x", "c1"): 1.00, ("frequency", "x", "c2"): 0.80,
    ("frequency", "y", "c1"): 1.39, ("frequency", "y", "c2"): 1.05,
}
TAIL_COLOUR = {"hold": "tab:blue", "truncated": "tab:orange"}


def read_rows(path):
    with open(path, newline="") as f:
        lines = [line for line in f if not line.startswith("#")]
    rows = list(csv.DictReader(lines))
    if not rows:
        raise SystemExit(f"sensitivity_figure: {path}: no rows")
    return rows


def value(r):
    # As SensitivityCell::value(): the margin, 0 when the first grid value fails.
    return float(r["margin"]) if r["margin"] else 0.0


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--csv", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--baseline-t-init", type=float, default=0.25)
    a = p.parse_args()
    rows = read_rows(a.csv)
    fig, axes = plt.subplots(2, 4, figsize=(15.0, 7.6), sharex=True)
    for i, kind in enumerate(("amplitude", "frequency")):
        for j, (axis, ctrl) in enumerate((("x", "c1"), ("x", "c2"), ("y", "c1"), ("y", "c2"))):
            ax = axes[i][j]
            sel = [r for r in rows if r["kind"] == kind and r["axis"] == axis and r["controller"] == ctrl]
            for tail in ("hold", "truncated"):
                hull = [r for r in sel if r["tail"] == tail and r["init_region"] == "hull"]
                ts = sorted({float(r["T_init"]) for r in hull})
                if not ts:
                    continue
                lo = [min(value(r) for r in hull if float(r["T_init"]) == t) for t in ts]
                hi = [max(value(r) for r in hull if float(r["T_init"]) == t) for t in ts]
                at0 = [next((value(r) for r in hull if float(r["T_init"]) == t and float(r["start_offset"]) == 0.0),
                            float("nan")) for t in ts]
                ax.fill_between(ts, lo, hi, color=TAIL_COLOUR[tail], alpha=0.18, linewidth=0)
                ax.plot(ts, at0, color=TAIL_COLOUR[tail], lw=1.6, marker="o", ms=3,
                        label=f"hull, {tail}: offset 0 (band: all offsets)")
                mov = sorted(((float(r["T_init"]), value(r)) for r in sel
                              if r["tail"] == tail and r["init_region"] == "moving" and float(r["start_offset"]) == 0.0))
                if mov:
                    ax.plot([m[0] for m in mov], [m[1] for m in mov], color=TAIL_COLOUR[tail], lw=1.0, ls=":",
                            label=f"moving, {tail}, offset 0")
            ax.axhline(PAPER[(kind, axis, ctrl)], color="k", lw=1.2, ls="--", label="paper Table II")
            ax.axvline(a.baseline_t_init, color="0.5", lw=0.8, ls="-.")
            name = "C1" if ctrl == "c1" else "C2"
            ax.set_title(f"{kind} margin, {axis}, {name}", fontsize=10)
            if j == 0:
                ax.set_ylabel("margin (m/s$^2$)" if kind == "amplitude" else "margin (Hz)")
            if i == 1:
                ax.set_xlabel("initial double stance T_init (s)")
            ax.set_ylim(bottom=0.0)
            ax.grid(alpha=0.3)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=5, fontsize=9, frameon=False)
    fig.suptitle("Table II (protocol paper) vs the unstated choices; grey dash-dot: the config's T_init; "
                 "0 = the first grid value fails")
    fig.tight_layout(rect=(0, 0.06, 1, 0.96))
    fig.savefig(a.out, dpi=110)
    plt.close(fig)
    print(f"sensitivity_figure: wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
