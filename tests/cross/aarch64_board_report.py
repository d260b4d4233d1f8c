#!/usr/bin/python3
"""The aarch64 board's loop tick in instructions, from tests/vm/icount_guest.sh's icount.txt
(cmpc-sil for aarch64 in the arm64 VM under qemu-system-aarch64 -icount shift=0: 1 ns of the
guest's clocks is one instruction). Checks the calibration loop (4,000,000 instructions) reads
within 2 % and that both runs printed their tick compute, and writes a markdown section.

Usage: aarch64_board_report.py ICOUNT_TXT > section.md
Exit status: 0 written, 1 a check failed (one line on stderr), 2 bad input.
"""
import re
import sys


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    try:
        text = open(sys.argv[1]).read()
    except OSError as e:
        print(f"aarch64 board: cannot read {sys.argv[1]}: {e.strerror}", file=sys.stderr)
        sys.exit(2)
    cal = re.search(r"icount-calibration: (\d+) instructions, (\d+) ns", text)
    if not cal:
        print("aarch64 board: no calibration line", file=sys.stderr)
        sys.exit(1)
    n, ns = int(cal.group(1)), int(cal.group(2))
    err = (ns - n) / n
    rows = []
    for run in ("sine", "random"):
        m = re.search(rf"^{run}: [Cc]1: (\d+) ticks; tick compute \(([^)]*)\) median ([\d.]+) us, p99 ([\d.]+) us, "
                      rf"max ([\d.]+) us", text, re.M)
        if not m:
            print(f"aarch64 board: no tick compute line for the {run} run", file=sys.stderr)
            sys.exit(1)
        ticks, clock = int(m.group(1)), m.group(2)
        med, p99, mx = (round(float(m.group(i)) * 1000) for i in (3, 4, 5))
        rows.append(f"| C1 {run} | {ticks} | {med:,} | {p99:,} | {mx:,} |")
    if abs(err) > 0.02:
        print(f"aarch64 board: the calibration loop of {n} instructions read {ns} ns ({err:+.2%}): the clock is not "
              "an instruction count", file=sys.stderr)
        sys.exit(1)
    print("## aarch64 board (emulated): instructions per loop tick\n")
    print("`cmpc-sil` built for aarch64 (preset aarch64-linux-tools: the firmware loop and the plant in lock-step over")
    print("the in-memory bus, N = 100, both axes) in the arm64 Linux VM (`qemu-system-aarch64 -M virt -cpu cortex-a53")
    print("-icount shift=0`, Debian's arm64 kernel): its tick compute is the thread's CPU time, which counts one ns per")
    print(f"instruction here ({clock} clock, 1 us bins: 1,000 instructions), kernel work interrupting the tick included.")
    print(f"Calibration: a loop of {n:,} instructions read {ns:,} ns ({err:+.2%}). Instructions per whole loop tick")
    print("(decode, fuse, both axes, encode; compare with `cmpc-bm-loop` above):\n")
    print("| run | ticks | median | p99 | max |")
    print("|---|---|---|---|---|")
    print("\n".join(rows))
    print()


if __name__ == "__main__":
    main()
