#!/usr/bin/env python3
"""`cmpc-can monitor` on a terminal: the view refreshes in place while frames come.

A cmpc-sil run's candump log is fed to `cmpc-can monitor -` in five parts with 0.3 s pauses,
its stdout a pseudo-terminal. Checks: the output is a sequence of views, each starting with
cursor-home + clear (ESC[H ESC[2J) and one screen long (< 40 lines); a view appears while the
frames still come (at least one per part), the frame count grows from view to view, the state
moves from "no status yet"/waiting to running; the last view is what `cmpc-can monitor LOG`
prints at the end off a terminal.
Usage: can_monitor_tty_test.py <cmpc-sil> <cmpc-can> <paper.toml>
"""
import os
import pty
import re
import select
import subprocess
import sys
import tempfile
import time

CLEAR = b"\x1b[H\x1b[2J"


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def read_available(fd, out, wait_s):
    end = time.monotonic() + wait_s
    while True:
        left = end - time.monotonic()
        if left <= 0:
            return
        r, _, _ = select.select([fd], [], [], left)
        if not r:
            return
        try:
            chunk = os.read(fd, 65536)
        except OSError:  # the child closed the terminal
            return
        if not chunk:
            return
        out.extend(chunk)


def main():
    sil, can, cfg = sys.argv[1:4]
    with tempfile.TemporaryDirectory() as d:
        r = subprocess.run([sil, "--config", cfg, "--set", "controller.kind=c1", "--set", "scenario.kind=sine",
                            "--out", d + "/sil", "--no-timing"], stdout=subprocess.DEVNULL)
        if r.returncode != 0:
            fail("cmpc-sil exit code %d" % r.returncode)
        log = d + "/sil/bus.log"
        with open(log, "rb") as f:
            lines = f.readlines()
        if len(lines) < 100:
            fail("bus.log has %d lines" % len(lines))
        plain = subprocess.run([can, "monitor", log], stdout=subprocess.PIPE, check=False)
        if plain.returncode != 0 or CLEAR in plain.stdout:
            fail("monitor LOG off a terminal: exit %d, terminal codes %s" % (plain.returncode, CLEAR in plain.stdout))

        master, slave = pty.openpty()
        p = subprocess.Popen([can, "monitor", "-"], stdin=subprocess.PIPE, stdout=slave, stderr=subprocess.PIPE)
        os.close(slave)
        out = bytearray()
        parts = 5
        views_after_part = []
        for i in range(parts):
            part = lines[len(lines) * i // parts: len(lines) * (i + 1) // parts]
            p.stdin.write(b"".join(part))
            p.stdin.flush()
            read_available(master, out, 0.3)
            views_after_part.append(out.count(CLEAR))
        p.stdin.close()
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()
            fail("monitor - did not end after its input ended")
        read_available(master, out, 0.5)
        os.close(master)
        if p.returncode != 0:
            fail("monitor - on a terminal: exit %d: %s" % (p.returncode, p.stderr.read().decode(errors="replace")))

    text = bytes(out).replace(b"\r\n", b"\n")
    if not text.startswith(CLEAR):
        fail("the output does not start with cursor-home + clear: %r" % text[:40])
    views = [v.decode() for v in text.split(CLEAR)[1:]]
    # A view while each part was still being read: the refresh is live, not only at the end.
    for i in range(1, parts):
        if views_after_part[i] <= views_after_part[i - 1]:
            fail("no new view during part %d (views so far: %s)" % (i + 1, views_after_part))
    frames = []
    for v in views:
        if len(v.splitlines()) >= 40:
            fail("a view is not one screen (%d lines)" % len(v.splitlines()))
        m = re.match(r"cmpc-can monitor: (\d+) frames", v)
        if not m:
            fail("a view does not start with the frame count: %r" % v[:60])
        frames.append(int(m.group(1)))
    if any(b < a for a, b in zip(frames, frames[1:])) or frames[0] >= frames[-1]:
        fail("the frame count does not grow from view to view: %s" % frames)
    if frames[-1] != len(lines):
        fail("the last view counts %d frames of the log's %d" % (frames[-1], len(lines)))
    if "state    running" not in views[-1]:
        fail("the last view is not running: %r" % views[-1][:200])
    if views[-1] != plain.stdout.decode():
        fail("the last view differs from `monitor LOG`'s")
    print("ok: %d views, frame counts %d .. %d" % (len(views), frames[0], frames[-1]))


if __name__ == "__main__":
    main()
