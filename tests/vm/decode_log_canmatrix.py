#!/usr/bin/python3
"""Decodes a candump -l/-L log with the project's DBC through python3-canmatrix (software this
project did not write), so that a recorded bus is proven readable by the usual tools.

Usage: decode_log_canmatrix.py --dbc FILE --log FILE [--csv OUT]
Every frame whose identifier the DBC knows is decoded; frames it does not know are counted.
--csv writes time,frame,signal,value rows (temp file, then rename).
Exit status: 0 decoded; 1 a known frame failed to decode or nothing was decoded; 2 bad input.
"""
import argparse
import os
import re
import sys

LINE = re.compile(r"^\s*\((\d+\.\d+)\)\s+(\S+)\s+([0-9A-Fa-f]+)#(R?)([0-9A-Fa-f]*)\s*$")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dbc", required=True)
    ap.add_argument("--log", required=True)
    ap.add_argument("--csv")
    a = ap.parse_args()
    for p in (a.dbc, a.log):
        if not os.path.isfile(p):
            print(f"decode: FAIL: no file {p}")
            sys.exit(2)
    import logging
    logging.disable(logging.WARNING)  # canmatrix announces its optional formats
    import canmatrix
    import canmatrix.formats
    db = canmatrix.formats.loadp_flat(a.dbc)
    if db is None or not db.frames:
        print(f"decode: FAIL: canmatrix found no frames in {a.dbc}")
        sys.exit(2)
    counts, unknown, bad_lines, failures, rows = {}, 0, 0, [], []
    with open(a.log) as f:
        for n, line in enumerate(f, 1):
            m = LINE.match(line)
            if not m:
                bad_lines += 1
                continue
            t, ident, remote, data = float(m.group(1)), m.group(3), m.group(4), m.group(5)
            frame = db.frame_by_id(canmatrix.ArbitrationId(int(ident, 16), extended=len(ident) == 8))
            if frame is None or remote:
                unknown += 1
                continue
            try:
                decoded = frame.decode(bytes.fromhex(data))
            except Exception as e:  # canmatrix raises plain exceptions on short data
                failures.append(f"line {n}: {frame.name}: {e}")
                continue
            counts[frame.name] = counts.get(frame.name, 0) + 1
            for name, sig in decoded.items():
                rows.append(f"{t:.6f},{frame.name},{name},{sig.phys_value}")
    for name in sorted(counts):
        print(f"decode: {name}: {counts[name]} frames")
    print(f"decode: {sum(counts.values())} frames decoded, {unknown} not in the DBC, {bad_lines} lines not frames")
    if a.csv:
        tmp = a.csv + ".tmp"
        with open(tmp, "w") as out:
            out.write("time,frame,signal,value\n")
            out.write("\n".join(rows) + "\n")
        os.replace(tmp, a.csv)
    if failures:
        print(f"decode: FAIL: {len(failures)} frames did not decode, first: {failures[0]}")
        sys.exit(1)
    if not counts:
        print("decode: FAIL: no frame of the log is in the DBC")
        sys.exit(1)
    print("decode: PASS")


if __name__ == "__main__":
    main()
