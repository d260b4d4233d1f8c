#!/usr/bin/python3
"""A planner run on the bus equals cmpc-sil's run with the same keys (the host-loop test with a
planner scenario): the messages by their names in the project's DBC, decoded with python3-canmatrix.

Usage: check_planner_log.py --dbc FILE --log BUS_LOG --ref-log SIL_BUS_LOG --plant DIR --sil DIR
  - the planner's frames (FootstepPlanHeader, FootstepPlacement, FootstepTiming, PlannerHeartbeat)
    of --log are cmpc-sil's, in the same order, byte for byte (each message at least once);
  - the controller's PlanStatus frames of --log, less their Crc and AliveCounter, are cmpc-sil's
    tick for tick: the log's first is the lock-step start handshake's tick (cmpc-sil has none; its
    counters shift the firmware's alive counters by one), and one more at the end is the tick the
    firmware may run on being stopped (the answers they carry are printed);
  - the plant's plan.csv and plan_steps.csv (the plans sent, their answers and the controller's
    tick that answered) are cmpc-sil's, line for line.
Exit status: 0 equal; 1 a difference, or nothing to compare; 2 bad input.
"""
import argparse
import os
import re
import sys

LINE = re.compile(r"^\s*\((\d+\.\d+)\)\s+(\S+)\s+([0-9A-Fa-f]+)#(R?)([0-9A-Fa-f]*)\s*$")
PLANNER = ("FootstepPlanHeader", "FootstepPlacement", "FootstepTiming", "PlannerHeartbeat")
STATUS = "PlanStatus"
E2E = ("Crc", "AliveCounter")


def fail_input(msg):
    print(f"planner-log: FAIL: {msg}")
    sys.exit(2)


def read_log(path, ids):
    """The frames of `path` whose identifier is one of `ids` (name by id): [(name, bytes)]."""
    out = []
    try:
        with open(path) as f:
            for line in f:
                m = LINE.match(line)
                if not m or m.group(4) or len(m.group(3)) == 8:
                    continue
                name = ids.get(int(m.group(3), 16))
                if name:
                    out.append((name, bytes.fromhex(m.group(5))))
    except OSError as e:
        fail_input(f"cannot read {path}: {e.strerror}")
    return out


def read_lines(path):
    try:
        with open(path) as f:
            lines = f.read().splitlines()
    except OSError as e:
        fail_input(f"cannot read {path}: {e.strerror}")
    if len(lines) < 2:
        fail_input(f"{path} has no rows")
    return lines


def main():
    ap = argparse.ArgumentParser()
    for opt in ("--dbc", "--log", "--ref-log", "--plant", "--sil"):
        ap.add_argument(opt, required=True)
    a = ap.parse_args()
    for p in (a.dbc, a.log, a.ref_log):
        if not os.path.isfile(p):
            fail_input(f"no file {p}")
    import logging
    logging.disable(logging.WARNING)  # canmatrix announces its optional formats
    import canmatrix.formats
    db = canmatrix.formats.loadp_flat(a.dbc)
    if db is None or not db.frames:
        fail_input(f"canmatrix found no frames in {a.dbc}")
    frames = {f.name: f for f in db.frames}
    for name in PLANNER + (STATUS,):
        if name not in frames:
            fail_input(f"{a.dbc} has no message {name}")
    ids = {frames[n].arbitration_id.id: n for n in PLANNER + (STATUS,)}
    run, ref = read_log(a.log, ids), read_log(a.ref_log, ids)
    bad = []

    # The planner's frames: the same bytes in the same order.
    run_p = [f for f in run if f[0] in PLANNER]
    ref_p = [f for f in ref if f[0] in PLANNER]
    counts = {n: sum(1 for f in run_p if f[0] == n) for n in PLANNER}
    print("planner-log: planner frames on the bus: " + ", ".join(f"{n} {counts[n]}" for n in PLANNER) +
          f" (cmpc-sil: {len(ref_p)} in all)")
    if any(c == 0 for c in counts.values()):
        bad.append("a planner message is missing from the bus")
    if run_p != ref_p:
        i = next((k for k in range(min(len(run_p), len(ref_p))) if run_p[k] != ref_p[k]), min(len(run_p), len(ref_p)))
        bad.append(f"the planner's frames differ from cmpc-sil's: {len(run_p)} vs {len(ref_p)}, first difference at "
                   f"planner frame {i}")

    # PlanStatus, decoded, without the end-to-end protection.
    def decoded(fs):
        out = []
        for _, data in fs:
            try:
                sig = frames[STATUS].decode(data)
            except Exception as e:  # canmatrix raises plain exceptions on short data
                fail_input(f"a PlanStatus frame does not decode: {e}")
            out.append(tuple((k, float(v.phys_value)) for k, v in sorted(sig.items()) if k not in E2E))
        return out

    run_s = decoded([f for f in run if f[0] == STATUS])
    ref_s = decoded([f for f in ref if f[0] == STATUS])
    extra = len(run_s) - 1 - len(ref_s)
    answers = sorted({dict(s)["Answer"] for s in ref_s})
    print(f"planner-log: PlanStatus frames: {len(run_s)} on the bus, {len(ref_s)} in cmpc-sil's run "
          f"(the handshake tick's first, {extra} after the last tick); answers seen {answers}")
    if not ref_s:
        bad.append("cmpc-sil's run has no PlanStatus")
    elif extra not in (0, 1):
        bad.append(f"{len(run_s)} PlanStatus frames on the bus for cmpc-sil's {len(ref_s)} ticks")
    elif run_s[1:1 + len(ref_s)] != ref_s:
        k = next(k for k in range(len(ref_s)) if run_s[1 + k] != ref_s[k])
        bad.append(f"PlanStatus differs from cmpc-sil's at tick {k}: {dict(run_s[1 + k])} vs {dict(ref_s[k])}")

    # The plans and their answers.
    for name in ("plan.csv", "plan_steps.csv"):
        got, want = read_lines(os.path.join(a.plant, name)), read_lines(os.path.join(a.sil, name))
        if got != want:
            k = next((i for i in range(min(len(got), len(want))) if got[i] != want[i]), min(len(got), len(want)))
            bad.append(f"{name} differs from cmpc-sil's at line {k + 1}")
        else:
            print(f"planner-log: {name}: {len(got) - 1} rows, equal to cmpc-sil's")
    for row in read_lines(os.path.join(a.plant, "plan.csv"))[1:]:
        print(f"planner-log: plan {row}")
    if bad:
        print("planner-log: FAIL: " + "; ".join(bad))
        sys.exit(1)
    print("planner-log: PASS")


if __name__ == "__main__":
    main()
