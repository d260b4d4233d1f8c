#!/usr/bin/python3
"""Proves the committed DBC readable by software this project did not write.

1. `cmpc-can sample` writes a candump log of protocol frames (every signal at its limits, then
   random values); `cmpc-can decode` decodes it with the project's decoder.
2. Debian's python3-canmatrix loads hal/protocol/cmpc.dbc and decodes every frame of the log; every
   signal (Crc and AliveCounter included) must equal the project's value within a millionth of the
   signal's scale. Names, DLC, cycle times and identifiers must match too.
3. Debian's python3-can reads the same log (its candump reader) and must see the same frames as
   the project's reader: the project's logs are readable by python-can. (python-can's reader is
   laxer and raises on odd lines, so the hand-written odd log is the C++ suite's alone.)

Usage: check_dbc_with_canmatrix.py CMPC_CAN DBC WORKDIR. Exit 0 pass, 1 mismatch, 2 setup.
"""
import os
import re
import subprocess
import sys
from decimal import Decimal


def fail(msg, code=1):
    print("check_dbc_with_canmatrix: " + msg, file=sys.stderr)
    sys.exit(code)


# ControllerDiagnostics' pages, as the DBC's Page value table names them (read from the DBC below).
PAGES = {}


def number(text):
    """The number at the front of a decoded value: "0.000019[m]", "2(running)", "20(a|b)" or "7"."""
    m = re.match(r"-?[0-9]+(\.[0-9]+)?", text)
    if not m:
        fail("not a number in the project's decode: " + text)
    return m.group(0)


def main():
    if len(sys.argv) != 4:
        fail("usage: check_dbc_with_canmatrix.py CMPC_CAN DBC WORKDIR", 2)
    tool, dbc_path, workdir = sys.argv[1:]
    try:
        import canmatrix.formats
        import can
    except ImportError as e:
        fail("python3-canmatrix and python3-can are needed (apt-get install python3-canmatrix python3-can): %s" % e, 2)

    os.makedirs(workdir, exist_ok=True)
    log = os.path.join(workdir, "canmatrix_sample.log")
    subprocess.run([tool, "sample", "-o", log, "--seed", "7", "--count", "500"], check=True)
    out = subprocess.run([tool, "decode", log], check=True, capture_output=True, text=True).stdout.splitlines()

    db = canmatrix.formats.loadp_flat(dbc_path)
    if db is None or not db.frames:
        fail("canmatrix read no frames from " + dbc_path)
    diag = db.frame_by_name("ControllerDiagnostics")
    if diag is None or diag.signal_by_name("Page") is None or not diag.signal_by_name("Page").is_multiplexer:
        fail("the DBC has no multiplexed ControllerDiagnostics (Page M)")
    PAGES.update({int(k): v for k, v in diag.signal_by_name("Page").values.items()})

    ours = []  # (id, message, {signal: value})
    for line in out:
        if line.startswith("summary:"):
            continue
        fields = line.split()
        if fields[3] != "ok":
            fail("the project's decoder rejected its own sample frame: " + line)
        values = {k: Decimal(number(v)) for k, v in (f.split("=", 1) for f in fields[5:])}
        if "Page" in values and "Value" in values:  # the DBC names a multiplexed signal per page
            values["Value_" + PAGES[int(values["Page"])]] = values.pop("Value")
        ours.append((int(fields[2], 16), fields[4], values))
    if not ours:
        fail("the sample log decoded to nothing")

    scale = {}
    for frame in db.frames:
        if frame.size != 8:
            fail("%s: DLC %d in the DBC" % (frame.name, frame.size))
        for s in frame.signals:
            scale[(frame.arbitration_id.id, s.name)] = Decimal(str(s.factor))

    # python-can reads the same log as the project's reader does.
    frames = list(can.CanutilsLogReader(log))
    if len(frames) != len(ours):
        fail("python-can read %d frames, the project %d" % (len(frames), len(ours)))

    checked = 0
    for msg, (cid, name, values) in zip(frames, ours):
        if msg.arbitration_id != cid or msg.is_extended_id or msg.dlc != 8:
            fail("python-can frame %r differs from the project's id %03X" % (msg, cid))
        frame = db.frame_by_id(canmatrix.ArbitrationId(cid))
        if frame is None:
            fail("identifier %03X (%s) is not in the DBC" % (cid, name))
        if frame.name != name:
            fail("identifier %03X: DBC name %s, project %s" % (cid, frame.name, name))
        decoded = frame.decode(bytearray(msg.data))
        if set(decoded) != set(values):
            fail("%s: DBC signals %s, project %s" % (name, sorted(decoded), sorted(values)))
        for sig, ref in values.items():
            got = Decimal(str(decoded[sig].phys_value))
            tol = scale[(cid, sig)] * Decimal("1e-6")
            if abs(got - ref) > tol:
                fail("%s.%s: canmatrix %s, project %s (tolerance %s)" % (name, sig, got, ref, tol))
            checked += 1

    cycle = {f.name: int(f.attribute("GenMsgCycleTime", db) or 0) for f in db.frames}
    if cycle.get("ZmpSetpoint") != 10 or cycle.get("ControllerCounters") != 100:
        fail("cycle times in the DBC: %s" % cycle)

    print("check_dbc_with_canmatrix: %d frames, %d signal values agree (canmatrix, python-can)" % (len(ours), checked))


if __name__ == "__main__":
    main()
