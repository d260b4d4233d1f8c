#!/usr/bin/python3
"""The plant applied what the firmware sent: every ZMP in the plant's CSVs, from the first tick
that had a setpoint on, equals a ZmpSetpoint of the recorded bus as python3-canmatrix decoded it
(decode_log_canmatrix.py --csv), to half the protocol's 1e-6 m resolution.

Usage: check_plant_vs_log.py DECODED_CSV PLANT_DIR
Exit status: 0 all matched; 1 a tick applied a value never on the bus, or no tick matched; 2 bad input.
"""
import csv
import glob
import os
import sys

TOL = 5e-7  # m: half a quantisation step; both sides come from the same integer on the wire


def main():
    if len(sys.argv) != 3:
        print(__doc__)
        sys.exit(2)
    decoded, plant_dir = sys.argv[1], sys.argv[2]
    sent = {"x": [], "y": []}
    try:
        with open(decoded, newline="") as f:
            for r in csv.DictReader(f):
                if r["frame"] == "ZmpSetpoint" and r["signal"] in ("ZmpX", "ZmpY"):
                    sent["x" if r["signal"] == "ZmpX" else "y"].append(float(r["value"]))
    except (OSError, KeyError, ValueError) as e:
        print(f"plant-vs-log: FAIL: cannot read {decoded}: {e}")
        sys.exit(2)
    files = sorted(glob.glob(os.path.join(plant_dir, "*_*_[xy].csv")))
    if not files or not sent["x"]:
        print(f"plant-vs-log: FAIL: no plant CSVs in {plant_dir} or no ZmpSetpoint in {decoded}")
        sys.exit(2)
    bad = 0
    for path in files:
        axis = path[-5]
        values = sorted(sent[axis])
        with open(path, newline="") as f:
            zmp = [float(r["zmp"]) for r in csv.DictReader(f)]

        def on_bus(z):
            import bisect
            i = bisect.bisect_left(values, z - TOL)
            return i < len(values) and values[i] <= z + TOL

        first = next((k for k, z in enumerate(zmp) if on_bus(z)), None)
        if first is None:
            print(f"plant-vs-log: {os.path.basename(path)}: no tick applied a setpoint from the bus")
            bad += 1
            continue
        missing = [k for k in range(first, len(zmp)) if not on_bus(zmp[k])]
        print(f"plant-vs-log: {os.path.basename(path)}: {len(zmp)} ticks, setpoints from tick {first} on, "
              f"{len(missing)} ticks applied a value not on the bus")
        bad += 1 if missing else 0
    if bad:
        print("plant-vs-log: FAIL")
        sys.exit(1)
    print("plant-vs-log: PASS")


if __name__ == "__main__":
    main()
