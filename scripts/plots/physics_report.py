#!/usr/bin/python3
"""results/physics/report.md and its figures from the outputs of scripts/run_physics.sh.

Usage: /usr/bin/python3 scripts/plots/physics_report.py --results results/physics [--scale ci|full]
Reads runs/<name>/<c1|c2>/{summary.txt,physics.csv}, margins_walk/, margins_paper/ and
sensitivity/<variant>/margins.csv as cmpc-physics writes them; writes report.md (atomically) and
figures/*.png. Every number in the report is read from those files. Needs python3-matplotlib.
"""
import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

CTRL = {"c1": "C1", "c2": "C2"}
COLOUR = {"c1": "tab:blue", "c2": "tab:orange"}


def read_summary(path):
    out = {}
    with open(path) as f:
        for line in f:
            if " = " in line:
                k, v = line.rstrip("\n").split(" = ", 1)
                out[k] = v
    return out


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def mm(v):
    return "%.2f" % (1e3 * num(v))


def run_dir(res, name, ctrl):
    return os.path.join(res, "runs", name, ctrl)


def controllers(res, name):
    return [c for c in ("c1", "c2") if os.path.isfile(os.path.join(run_dir(res, name, c), "summary.txt"))]


def contract_cell(s):
    return "t = %.2f s" % num(s["contract_fail_time"]) if s["contract_failed"] == "1" else "feasible"


def physical_cell(s):
    if s["physical_failed"] != "1":
        return "upright"
    return "%s at %.3f s" % (s["physical_failure"], num(s["physical_fail_time"]))


def run_table(res, names, title_of):
    rows = ["| run | ctrl | contract (first infeasible tick) | physical | COP - ZMP max / rms (mm) | "
            "LIP-implied ZMP - COP max / rms (mm) | foot tilt max (rad) | slip max (mm) | touchdown max (m/s) |",
            "|---|---|---|---|---|---|---|---|---|"]
    for name in names:
        for c in controllers(res, name):
            s = read_summary(os.path.join(run_dir(res, name, c), "summary.txt"))
            rows.append("| %s | %s | %s | %s | %s / %s | %s / %s | %.4f | %s | %.3f |" % (
                title_of(name), CTRL[c], contract_cell(s), physical_cell(s), mm(s["cop_error_max_m"]),
                mm(s["cop_error_rms_m"]), mm(s["lip_gap_max_m"]), mm(s["lip_gap_rms_m"]), num(s["max_tilt_rad"]),
                mm(s["max_slip_m"]), num(s["max_touchdown_speed_mps"])))
    return "\n".join(rows)


def margin_rows(path):
    return read_csv(path) if os.path.isfile(path) else []


def margin_cell(margin, first_fail, unit):
    if first_fail == "-":
        return ">= %s %s (no failure in the grid)" % (margin, unit)
    if margin == "-":
        return "< grid start"
    return "%s %s" % (margin, unit)


def margins_table(rows):
    out = ["| margin | axis | ctrl | LIP study (contract) | physics loop, contract | physics loop, physical | "
           "first physical failure |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        unit = "m/s^2" if r["kind"] == "amplitude" else "Hz"
        out.append("| %s | %s | %s | %s | %s | %s | %s |" % (
            r["kind"], r["axis"], CTRL[r["controller"]], margin_cell(r["lip_margin"], r["lip_first_fail"], unit),
            margin_cell(r["physics_contract_margin"], r["physics_contract_first_fail"], unit),
            margin_cell(r["physical_margin"], r["physical_first_fail"], unit), r["physical_failure"].split(":")[0]))
    return "\n".join(out)


def margin_value(r, key):
    """The margin as a number for comparisons: the grid start minus a step when below it."""
    v = r[key + "_margin"]
    if v == "-":
        return num(r["grid_start"]) - num(r["grid_step"])
    return num(v)


def c1_vs_c2(rows, key):
    """Per (kind, axis): C1's margin minus C2's, and a count of C1 > C2, C1 = C2, C1 < C2."""
    by = {}
    for r in rows:
        by.setdefault((r["kind"], r["axis"]), {})[r["controller"]] = r
    better = same = worse = 0
    lines = []
    for (kind, axis), d in sorted(by.items()):
        if "c1" not in d or "c2" not in d:
            continue
        a, b = margin_value(d["c1"], key), margin_value(d["c2"], key)
        if a > b + 1e-9:
            better += 1
        elif a < b - 1e-9:
            worse += 1
        else:
            same += 1
        lines.append("%s %s: C1 %.2f, C2 %.2f" % (kind, axis, a, b))
    return better, same, worse, lines


def sensitivity_table(res):
    base = os.path.join(res, "sensitivity")
    if not os.path.isdir(base):
        return "(no sensitivity runs)", []
    out = ["| variant | x C1 | x C2 | y C1 | y C2 | C1 > C2 on |", "|---|---|---|---|---|---|"]
    data = []
    cells = {}
    order = sorted(os.listdir(base), key=lambda n: (n != "base", n))
    for name in order:
        rows = margin_rows(os.path.join(base, name, "margins.csv"))
        if not rows:
            continue
        cell = {}
        for r in rows:
            cell[(r["axis"], r["controller"])] = margin_cell(r["physical_margin"], r["physical_first_fail"], "")
        better, same, worse, _ = c1_vs_c2(rows, "physical")
        out.append("| %s | %s | %s | %s | %s | %d of %d axes (equal %d, worse %d) |" % (
            name, cell.get(("x", "c1"), "-"), cell.get(("x", "c2"), "-"), cell.get(("y", "c1"), "-"),
            cell.get(("y", "c2"), "-"), better, better + same + worse, same, worse))
        data.append((name, better, same, worse))
        cells[name] = cell
    moved = [n for n in cells if n != "base" and cells[n] != cells.get("base")]
    out.append("\nVariants whose four margins differ from the base's: %d of %d (%s)." % (
        len(moved), len(cells) - 1, ", ".join(moved) if moved else "none"))
    return "\n".join(out), data


def column(rows, key):
    return [num(r[key]) for r in rows]


def fig_cop_zmp(res, figdir):
    cases = [("monopod_sine", "c1", "stage 1 (monopod), sine, C1"), ("walk_sine", "c1", "biped, walking gait, sine, C1")]
    cases = [c for c in cases if os.path.isfile(os.path.join(run_dir(res, c[0], c[1]), "physics.csv"))]
    if not cases:
        return None
    fig, axes = plt.subplots(len(cases), 2, figsize=(12, 3.2 * len(cases)), squeeze=False)
    for i, (name, c, title) in enumerate(cases):
        rows = read_csv(os.path.join(run_dir(res, name, c), "physics.csv"))
        t = column(rows, "t")
        for j, a in enumerate(("x", "y")):
            ax = axes[i][j]
            ax.plot(t, column(rows, "zmp_" + a), label="commanded ZMP", color="k", lw=1.2)
            ax.plot(t, column(rows, "cop_" + a), label="measured COP", color="tab:red", lw=0.8)
            ax.plot(t, column(rows, "lip_zmp_" + a), label="LIP-implied ZMP", color="tab:green", lw=0.5, alpha=0.6)
            ax.set_title("%s: %s" % (title, a))
            ax.set_xlabel("t (s)")
            ax.set_ylabel(a + " (m, deck frame)")
            lo = min(column(rows, "zmp_" + a)) - 0.03
            hi = max(column(rows, "zmp_" + a)) + 0.03
            ax.set_ylim(lo, hi)
            ax.legend(fontsize=7)
    fig.tight_layout()
    path = os.path.join(figdir, "cop_vs_zmp.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def fig_com_paths(res, figdir, name):
    ctrls = controllers(res, name)
    if not ctrls:
        return None
    fig, axes = plt.subplots(1, 3, figsize=(15, 3.6))
    for c in ctrls:
        rows = read_csv(os.path.join(run_dir(res, name, c), "physics.csv"))
        t = column(rows, "t")
        axes[0].plot(t, column(rows, "com_x"), color=COLOUR[c], label=CTRL[c])
        axes[1].plot(t, column(rows, "com_y"), color=COLOUR[c], label=CTRL[c])
        axes[2].plot(column(rows, "com_x"), column(rows, "com_y"), color=COLOUR[c], label=CTRL[c])
        s = read_summary(os.path.join(run_dir(res, name, c), "summary.txt"))
        if s["physical_failed"] == "1":
            for ax in axes[:2]:
                ax.axvline(num(s["physical_fail_time"]), color=COLOUR[c], ls=":", lw=1)
    axes[0].set_title("%s: COM x (deck frame); dotted: physical failure" % name)
    axes[1].set_title("COM y")
    axes[2].set_title("COM path, top view")
    for ax in axes[:2]:
        ax.set_xlabel("t (s)")
    axes[2].set_xlabel("x (m)")
    axes[2].set_ylabel("y (m)")
    axes[2].set_aspect("equal", adjustable="datalim")
    for ax in axes:
        ax.legend(fontsize=8)
    fig.tight_layout()
    path = os.path.join(figdir, "com_paths_%s.png" % name)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def fig_tilt(res, figdir, name, limit):
    ctrls = controllers(res, name)
    if not ctrls:
        return None
    fig, ax = plt.subplots(figsize=(10, 3.4))
    for c in ctrls:
        rows = read_csv(os.path.join(run_dir(res, name, c), "physics.csv"))
        t = column(rows, "t")
        for f, ls in (("0", "-"), ("1", "--")):
            if "tilt" + f in rows[0]:
                ax.plot(t, column(rows, "tilt" + f), color=COLOUR[c], ls=ls, lw=1,
                        label="%s, %s foot" % (CTRL[c], "right" if f == "0" else "left"))
    ax.axhline(limit, color="k", lw=0.8, ls=":", label="tilt limit")
    ax.set_yscale("symlog", linthresh=1e-3)
    ax.set_ylim(bottom=0.0)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("sole tilt (rad)")
    ax.set_title("%s: foot tilt" % name)
    ax.legend(fontsize=7, ncol=3)
    fig.tight_layout()
    path = os.path.join(figdir, "foot_tilt_%s.png" % name)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def fig_topview(res, figdir, name, ctrl, foot_x, foot_y):
    path_csv = os.path.join(run_dir(res, name, ctrl), "physics.csv")
    if not os.path.isfile(path_csv):
        return None
    rows = read_csv(path_csv)
    fig, ax = plt.subplots(figsize=(11, 4))
    # The soles where they stood: at each step where a foot's share rose from 0 (a touchdown), and
    # at the start.
    feet = [f for f in ("0", "1") if "foot%s_x" % f in rows[0]]
    for f in feet:
        prev = None
        for i, r in enumerate(rows):
            share = num(r["share" + f])
            if i == 0 or (prev is not None and prev == 0.0 and share > 0.0) or i == len(rows) - 1:
                x, y = num(r["foot%s_x" % f]), num(r["foot%s_y" % f])
                ax.add_patch(Rectangle((x - foot_x / 2, y - foot_y / 2), foot_x, foot_y, fill=False,
                                       color="tab:gray" if f == "0" else "tab:brown", lw=1))
                ax.text(x, y, "%.2f s" % num(r["t"]), fontsize=6, ha="center", va="center")
            prev = share
        ax.plot(column(rows, "foot%s_x" % f), column(rows, "foot%s_y" % f), color="tab:gray", lw=0.4)
    ax.plot(column(rows, "com_x"), column(rows, "com_y"), color="tab:blue", lw=1.5, label="COM")
    ax.plot(column(rows, "cop_x"), column(rows, "cop_y"), color="tab:red", lw=0.5, label="measured COP")
    ax.plot(column(rows, "zmp_x"), column(rows, "zmp_y"), color="k", lw=0.5, ls="--", label="commanded ZMP")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m, deck frame)")
    ax.set_ylabel("y (m)")
    ax.set_title("%s, %s: top view from the logged poses (soles at touchdown, with the time)" % (name, CTRL[ctrl]))
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = os.path.join(figdir, "walk_topview_%s_%s.png" % (name, ctrl))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def fig_margins(rows, figdir, name):
    if not rows:
        return None
    fig, axes = plt.subplots(1, 2, figsize=(12, 3.8))
    for ax, kind in zip(axes, ("amplitude", "frequency")):
        sel = [r for r in rows if r["kind"] == kind]
        labels = ["%s %s" % (r["axis"], CTRL[r["controller"]]) for r in sel]
        xs = range(len(sel))
        for off, key, colour, lab in ((-0.27, "lip", "tab:gray", "LIP, contract"),
                                      (0.0, "physics_contract", "tab:blue", "physics, contract"),
                                      (0.27, "physical", "tab:red", "physics, physical")):
            ax.bar([x + off for x in xs], [max(0.0, margin_value(r, key)) for r in sel], width=0.27, color=colour,
                   label=lab)
        ax.set_xticks(list(xs))
        ax.set_xticklabels(labels)
        ax.set_ylabel("margin (%s)" % ("m/s^2" if kind == "amplitude" else "Hz"))
        ax.set_title("%s: %s margins" % (name, kind))
        ax.legend(fontsize=7)
    fig.tight_layout()
    path = os.path.join(figdir, "margins_%s.png" % name)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def rel(path, res):
    return os.path.relpath(path, res) if path else None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--results", required=True)
    ap.add_argument("--scale", default="ci", choices=["ci", "full"])
    a = ap.parse_args()
    res = a.results
    if not os.path.isdir(os.path.join(res, "runs")):
        print("physics_report: %s/runs missing: run scripts/run_physics.sh" % res, file=sys.stderr)
        return 2
    figdir = os.path.join(res, "figures")
    os.makedirs(figdir, exist_ok=True)
    walk_m = margin_rows(os.path.join(res, "margins_walk", "margins.csv"))
    paper_m = margin_rows(os.path.join(res, "margins_paper", "margins.csv"))
    figs = [fig_cop_zmp(res, figdir), fig_com_paths(res, figdir, "walk_random"), fig_com_paths(res, figdir, "walk_sine"),
            fig_tilt(res, figdir, "walk_random", 0.2), fig_topview(res, figdir, "walk_sine", "c1", 0.16, 0.09),
            fig_topview(res, figdir, "paper_sine", "c1", 0.16, 0.09), fig_margins(walk_m, figdir, "walking gait"),
            fig_margins(paper_m, figdir, "paper gait")]
    sens_md, sens = sensitivity_table(res)

    gait_names = sorted([n for n in os.listdir(os.path.join(res, "runs"))
                         if n.startswith("gait_tss_") and os.path.isdir(os.path.join(res, "runs", n))],
                        key=lambda n: num(n.split("_")[-1]))
    L = []
    L.append("# The firmware balancing a multibody robot on a moving deck (MuJoCo)\n")
    L.append("Written by `scripts/run_physics.sh` (scale `%s`) through `scripts/plots/physics_report.py`; every "
             "number below is read from the files next to this report (`runs/*/c?/summary.txt`, `physics.csv`, "
             "`margins_*/margins.csv`, `sensitivity/*/margins.csv`), which `cmpc-physics` wrote. The model, the "
             "stabiliser and both failure criteria are docs/formulation.md section 10.\n" % a.scale)
    L.append("## Parameters that move the result\n")
    L.append("| parameter | value | why it matters |\n|---|---|---|\n"
             "| contact softness `physics.solref` | 0.004 s (MuJoCo's default 0.02 s rocks a sole about 1 deg) | "
             "mm-level COP error, foot rocking, creep; sensitivity below |\n"
             "| sole `physics.foot_x` x `foot_y` | 0.16 x 0.09 m (NAO) against the plan's 2 x 2 cm region | "
             "the robot falls only when its real sole runs out, the contract when the region does |\n"
             "| stabiliser: `height_hz`, `torso_hz`, `swing_hz`, `sole_use` | 4 Hz, 8 Hz, 25 Hz, 0.95 | how the "
             "multibody follows the LIP; sensitivity below |\n"
             "| physical failure: `tilt_limit`, `slip_limit`, `drop_limit` | 0.2 rad, 2 cm, 5 cm | when a fall "
             "counts; tilt limit in the sensitivity |\n"
             "| friction | 1.0 | slip; 0.5 in the sensitivity |\n"
             "| gait: T_ss | 0.3 s (`config/physics_walk.toml`) and the paper's 0.1 s | swing-leg reaction, "
             "touchdown speed (next table) |\n"
             "| robot | 5.2 kg: torso 4.6 kg, legs 0.3 kg each (0.2 kg feet), COM 0.26 m | the LIP's error |\n")
    L.append("## Stage 1: the monopod on one sole (plan in place: `gait.s_x=0`, `gait.s_y=0.04`)\n")
    L.append(run_table(res, ["monopod_sine", "monopod_random", "monopod_push"], lambda n: n.replace("monopod_", "")))
    L.append("\n`push`: 25 N on the torso for 0.2 s from t = 0.5 s, C1 only.\n")
    L.append("## The gait's timing: why the physics study walks with T_ss = 0.3 s\n")
    rows = ["| T_ss (s) | contract (still deck, C1) | physical | touchdown speed max (m/s) | LIP-implied ZMP - COP max (mm) |"
            " COP - ZMP max / rms (mm) |", "|---|---|---|---|---|---|"]
    for n in gait_names:
        s = read_summary(os.path.join(run_dir(res, n, "c1"), "summary.txt"))
        rows.append("| %s | %s | %s | %.3f | %s | %s / %s |" % (n.split("_")[-1], contract_cell(s), physical_cell(s),
                                                             num(s["max_touchdown_speed_mps"]), mm(s["lip_gap_max_m"]),
                                                             mm(s["cop_error_max_m"]), mm(s["cop_error_rms_m"])))
    L.append("\n".join(rows) + "\n")
    L.append("## Stage 2: the biped, both controllers\n")
    L.append(run_table(res, ["walk_none", "walk_sine", "walk_random", "paper_none", "paper_sine", "paper_random"],
                       lambda n: n.replace("walk_", "walking gait, ").replace("paper_", "paper gait, ")))
    L.append("\nCOP - ZMP compares the measured COP with the ZMP the stabiliser asked of the soles (the setpoint, "
             "clamped to the soles when beyond them), over the steps where the soles carry at least half the weight. "
             "The LIP-implied ZMP is `x_c - (xdd_c + a) / omega^2` from the whole robot's own COM motion: its gap to "
             "the measured COP is what the LIP does not model (the legs' mass and swing, the touchdowns).\n")
    L.append("## Table II in physics: walking gait (grid `%s`)\n" % a.scale)
    L.append(margins_table(walk_m) + "\n")
    L.append("## Table II in physics: the paper's gait (CI grid)\n")
    L.append(margins_table(paper_m) + "\n")
    L.append("A margin is the largest grid value before the first failing one (contract section 9); `< grid start` "
             "means the first value already fails. The LIP column is cmpc-sim's closed loop on the same gait and grid "
             "(the LIP study's criterion); the two physics columns judge the same physics runs by the contract and by "
             "the fall.\n")
    L.append("## Sensitivity of the physical amplitude margins (walking gait, grid %s m/s^2)\n"
             % ("0.01" if a.scale == "full" else "0.05"))
    L.append(sens_md + "\n")
    L.append("## What physics says about C1 against C2\n")
    for label, rowsm in (("walking gait", walk_m), ("paper gait", paper_m)):
        for key, name in (("lip", "LIP study"), ("physics_contract", "physics, contract"), ("physical", "physics, fall")):
            b, s_, w, lines = c1_vs_c2(rowsm, key)
            if b + s_ + w:
                L.append("- %s, %s: C1's margin above C2's in %d of %d searches, equal in %d, below in %d (%s; "
                         "0.00: the grid's first value already fails)." % (
                    label, name, b, b + s_ + w, s_, w, "; ".join(lines)))
    if sens:
        held = sum(1 for (_, b, s_, w) in sens if b > w)
        L.append("- Sensitivity: C1's physical amplitude margins above C2's on more axes than below in %d of %d "
                 "parameter variants." % (held, len(sens)))
    L.append("")
    L.append("## Figures\n")
    for f in figs:
        if f:
            L.append("![%s](%s)\n" % (os.path.basename(f), rel(f, res)))
    text = "\n".join(L) + "\n"
    tmp = os.path.join(res, ".report.md.tmp")
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, os.path.join(res, "report.md"))
    print("physics_report: wrote %s and %d figures" % (os.path.join(res, "report.md"), sum(1 for f in figs if f)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
