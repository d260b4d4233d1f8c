#!/usr/bin/env python3
"""cmpc-replay on mutated logs: a bounded, seeded campaign (issue 22).

From one SIL run's bus.log (its first lines, so that each replay is short) COUNT logs are made by
1-3 random mutations each (bytes flipped, lines dropped, duplicated, swapped or cut, timestamps
moved back, far ahead or made huge, identifiers and data changed, remote / extended / error / FD
frames, garbage and over-long lines, NUL bytes, no final newline). Every replay must end within
--timeout seconds with a documented exit code (0, 1 or 2), one line on stderr for 1 and 2, and no
sanitizer report (a sanitizer's abort is not a documented exit code either). The seed fixes the
campaign; a failure prints the seed and the mutated log's path.

Usage: replay_mutation_campaign.py --sil CMPC_SIL --replay CMPC_REPLAY --config paper.toml
       [--count 2000] [--seed 22] [--timeout 20] [--work DIR]
"""
import argparse
import os
import random
import subprocess
import sys
import tempfile
import time

DOCUMENTED = {0, 1, 2}


def mutate_line(rng, line):
    """One mutation inside a line (bytes)."""
    kind = rng.randrange(9)
    if not line:
        return b"garbage"
    if kind == 0:  # flip a byte
        i = rng.randrange(len(line))
        return line[:i] + bytes([line[i] ^ (1 << rng.randrange(8))]) + line[i + 1:]
    if kind == 1:  # a hex digit of the data changed
        j = line.find(b"#")
        if j >= 0 and j + 2 < len(line):
            i = rng.randrange(j + 1, len(line))
            return line[:i] + rng.choice(b"0123456789ABCDEF").to_bytes(1, "big") + line[i + 1:]
        return line
    if kind == 2:  # the identifier replaced
        j = line.find(b"#")
        k = line.rfind(b" ", 0, j)
        if j > 0 and k > 0:
            ident = rng.choice([b"%03X" % rng.randrange(0x800), b"%08X" % rng.randrange(1 << 32), b"7FF", b"000"])
            return line[:k + 1] + ident + line[j:]
        return line
    if kind == 3:  # a remote, FD or empty-data frame
        j = line.find(b"#")
        if j > 0:
            return line[:j] + rng.choice([b"#R", b"#R8", b"##1" + line[j + 1:], b"#", b"#0011223344556677889900"])
        return line
    if kind == 4:  # the timestamp replaced
        secs = rng.choice([0, 1, 9000000000, 9000000001, 99999999999, rng.randrange(1 << 33)])
        frac = rng.choice([b"000000", b"999999", b"1", b"123456789", b"1234567890", b""])
        j = line.find(b")")
        return b"(%d.%s" % (secs, frac) + (line[j:] if j >= 0 else b") can0 100#00")
    if kind == 5:  # cut short
        return line[:rng.randrange(len(line))]
    if kind == 6:  # NUL or control bytes
        i = rng.randrange(len(line))
        return line[:i] + rng.choice([b"\0", b"\r", b"\t", b"\x7f", b"\xff"]) + line[i:]
    if kind == 7:  # whitespace
        return rng.choice([b"  ", b"\t"]) + line + rng.choice([b" ", b" T", b" R", b" X"])
    return line + b"#00"


def mutate(rng, lines):
    """1-3 mutations of the log (a list of lines without newline); returns (lines, final_newline)."""
    lines = list(lines)
    final_newline = True
    for _ in range(rng.randint(1, 3)):
        kind = rng.randrange(12)
        i = rng.randrange(len(lines)) if lines else 0
        if not lines:
            lines = [b"(1.000000) can0 100#00"]
        elif kind <= 3:
            lines[i] = mutate_line(rng, lines[i])
        elif kind == 4:
            del lines[i]
        elif kind == 5:
            lines.insert(i, lines[i])
        elif kind == 6:
            j = rng.randrange(len(lines))
            lines[i], lines[j] = lines[j], lines[i]
        elif kind == 7:  # time shifted from here on (a gap, or backwards)
            shift = rng.choice([-5, -1, 1, 30, 59, 61, 3600, 100000, 9000000000])
            for k in range(i, len(lines)):
                ln = lines[k]
                if ln.startswith(b"(") and b"." in ln[:12]:
                    try:
                        secs = int(ln[1:ln.index(b".")])
                        lines[k] = b"(%010d" % max(0, secs + shift) + ln[ln.index(b"."):]
                    except ValueError:
                        pass
        elif kind == 8:  # an over-long or garbage line
            lines.insert(i, rng.choice([b"x" * rng.randint(250, 600), bytes(rng.randrange(256) for _ in range(rng.randint(1, 80))).replace(b"\n", b""),
                                        b"", b"   ", b"(1.0) can0 100#00"]))
        elif kind == 9:
            lines = lines[:i]
        elif kind == 10:
            final_newline = False
        else:  # an error frame or extended identifier
            lines.insert(i, rng.choice([b"(0000000001.000000) can0 20000080#0000000000000000",
                                        b"(0000000001.000000) can0 00000100#00", b"(0000000001.000000) can0 100#R"]))
    return lines, final_newline


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sil", required=True)
    ap.add_argument("--replay", required=True)
    ap.add_argument("--config", required=True)
    ap.add_argument("--count", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=22)
    ap.add_argument("--timeout", type=float, default=20.0)
    ap.add_argument("--lines", type=int, default=80, help="lines of the base log kept")
    ap.add_argument("--work")
    a = ap.parse_args()
    work = a.work or tempfile.mkdtemp(prefix="replay_campaign_")
    os.makedirs(work, exist_ok=True)
    sets = ["--config", a.config, "--set", "controller.kind=c1", "--set", "scenario.kind=sine"]
    base_dir = os.path.join(work, "base")
    if not os.path.exists(os.path.join(base_dir, "bus.log")):
        subprocess.run([a.sil, *sets, "--out", base_dir, "--no-timing", "--force"], check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(base_dir, "bus.log"), "rb") as f:
        base = f.read().split(b"\n")[: a.lines]
    rng = random.Random(a.seed)
    codes = {}
    start = time.monotonic()
    slowest = 0.0
    for n in range(a.count):
        lines, nl = mutate(rng, base)
        text = b"\n".join(lines) + (b"\n" if nl else b"")
        path = os.path.join(work, "mutated.log")
        with open(path, "wb") as f:
            f.write(text)
        t0 = time.monotonic()
        try:
            p = subprocess.run([a.replay, path, *sets, "--out", os.path.join(work, "rep")], stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, timeout=a.timeout)
        except subprocess.TimeoutExpired:
            keep = os.path.join(work, "failed_%d.log" % n)
            os.replace(path, keep)
            print("FAIL: mutated log %d (seed %d) did not end within %.0f s: %s" % (n, a.seed, a.timeout, keep))
            return 1
        slowest = max(slowest, time.monotonic() - t0)
        err = p.stderr.decode(errors="replace")
        bad = None
        if p.returncode not in DOCUMENTED:
            bad = "exit %d is not a documented exit code" % p.returncode
        elif "Sanitizer" in err or "runtime error" in err:
            bad = "sanitizer report"
        elif p.returncode != 0 and err.count("\n") != 1:
            bad = "not one line on stderr"
        if bad:
            keep = os.path.join(work, "failed_%d.log" % n)
            os.replace(path, keep)
            print("FAIL: mutated log %d (seed %d): %s: %s\n%s" % (n, a.seed, bad, keep, err[-2000:]))
            return 1
        codes[p.returncode] = codes.get(p.returncode, 0) + 1
    print("ok: %d mutated logs (seed %d) in %.1f s, slowest %.2f s; exit codes %s" %
          (a.count, a.seed, time.monotonic() - start, slowest, dict(sorted(codes.items()))))
    return 0


if __name__ == "__main__":
    sys.exit(main())
