#!/usr/bin/env python3
"""ctest cases for `visforce can dump` / `visforce can play` on the userspace virtual bus.

usage: test_can_cli.py VISFORCE_BINARY CASE
"""
import os
import subprocess
import sys
import tempfile
import time

VISFORCE = sys.argv[1]
CASE = sys.argv[2]

# Every frame kind that must survive play -> dump: standard and extended ids, DLC 0 and 8,
# remote frames with and without a length, error frames.
FRAMES = [
    "123#DEADBEEF",
    "000#",
    "7FF#0102030405060708",
    "1FFFFFFF#AABBCCDDEEFF0011",
    "00000001#",
    "7FF#R",
    "01234567#R5",
    "20000080#0000000000000000",
    "20000204#0008000000006103",
]


def log_lines(frames, t0=1_700_000_000.0, step=0.0001):
    return "".join("(%017.6f) vcan0 %s\n" % (t0 + i * step, f) for i, f in enumerate(frames))


def frames_of(path):
    out = []
    with open(path) as f:
        for line in f:
            parts = line.split()
            if len(parts) >= 3:
                out.append(parts[2])
    return out


def times_of(path):
    with open(path) as f:
        return [float(line.split()[0].strip("()")) for line in f if line.strip()]


def start_dump(bus, out, count=None, timeout=10):
    cmd = [VISFORCE, "can", "dump", "--bus", bus, "--out", out, "--timeout", str(timeout)]
    if count is not None:
        cmd += ["--count", str(count)]
    p = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True)
    line = p.stderr.readline()  # "listening on bus ..." once it has joined the bus
    if "listening on bus" not in line:
        p.kill()
        raise AssertionError("dump did not start: " + line)
    return p


def check(cond, what):
    if not cond:
        print("FAIL:", what)
        sys.exit(1)


def bus_name(tag):
    return "ctest-%s-%d" % (tag, os.getpid())


def case_round_trip(tmp):
    src = os.path.join(tmp, "in.log")
    out = os.path.join(tmp, "out.log")
    with open(src, "w") as f:
        f.write(log_lines(FRAMES))
    bus = bus_name("rt")
    dump = start_dump(bus, out, count=len(FRAMES))
    play = subprocess.run([VISFORCE, "can", "play", src, "--bus", bus, "--no-timing"], capture_output=True, text=True)
    check(play.returncode == 0, "play exit %d: %s" % (play.returncode, play.stderr))
    dump.wait(timeout=15)
    check(dump.returncode == 0, "dump exit %d" % dump.returncode)
    got = frames_of(out)
    check(got == FRAMES, "frames differ:\n  sent %s\n  got  %s" % (FRAMES, got))
    with open(out) as f:
        first = f.readline().split()
    check(first[1] == bus, "interface column is the bus name: %s" % first)


def case_timing(tmp):
    src = os.path.join(tmp, "in.log")
    out = os.path.join(tmp, "out.log")
    with open(src, "w") as f:
        f.write(log_lines(["100#01", "101#02", "102#03"], step=0.25))
    bus = bus_name("tm")
    dump = start_dump(bus, out, count=3)
    play = subprocess.run([VISFORCE, "can", "play", src, "--bus", bus], capture_output=True, text=True)
    check(play.returncode == 0, "play exit %d: %s" % (play.returncode, play.stderr))
    dump.wait(timeout=15)
    t = times_of(out)
    check(len(t) == 3, "three frames dumped")
    # Frame k is sent no earlier than 0.25 s * k after the first; a loaded machine may add delay.
    span = t[2] - t[0]
    check(0.48 <= span <= 1.5, "replayed span %.3f s, logged 0.5 s" % span)
    for gap in (t[1] - t[0], t[2] - t[1]):
        check(0.1 <= gap <= 1.0, "replayed gap %.3f s, logged 0.25 s" % gap)


def case_malformed(tmp):
    src = os.path.join(tmp, "bad.log")
    out = os.path.join(tmp, "out.log")
    good = ["111#11", "222#2222", "333#"]
    lines = [
        "(1700000000.000000) vcan0 111#11\n",
        "this is not a candump line\n",
        "(1700000000.000100) vcan0 222#2222\n",
        "(1700000000.000200) vcan0 12#11\n",
        "(1700000000.0003) vcan0 444#44\n",
        "(1700000000.000400) vcan0 555#5\n",
        "\x00\xff binary junk\n",
        "(1700000000.000500) vcan0 333#\n",
    ]
    with open(src, "w", encoding="latin-1") as f:
        f.write("".join(lines))
    bus = bus_name("mf")
    dump = start_dump(bus, out, count=3)
    play = subprocess.run([VISFORCE, "can", "play", src, "--bus", bus, "--no-timing"], capture_output=True, text=True,
                          errors="replace")
    check(play.returncode == 1, "malformed lines make play exit 1, got %d" % play.returncode)
    for n in (2, 4, 5, 6, 7):
        check("%s:%d: malformed" % (src, n) in play.stderr, "line %d reported: %s" % (n, play.stderr))
    check("3 frame(s) sent" in play.stderr and "5 malformed line(s) skipped" in play.stderr, play.stderr)
    dump.wait(timeout=15)
    check(frames_of(out) == good, "the good lines still arrive: %s" % frames_of(out))


def case_timeout(tmp):
    out = os.path.join(tmp, "quiet.log")
    t0 = time.monotonic()
    r = subprocess.run([VISFORCE, "can", "dump", "--bus", bus_name("to"), "--out", out, "--timeout", "0.3"],
                       capture_output=True, text=True)
    dt = time.monotonic() - t0
    check(r.returncode == 0, "dump exit %d" % r.returncode)
    check(0.25 < dt < 3.0, "stopped after its timeout (%.2f s)" % dt)
    check(os.path.getsize(out) == 0, "nothing on a quiet bus")
    check("0 frame(s) written" in r.stderr, r.stderr)


def case_usage(tmp):
    r = subprocess.run([VISFORCE, "can", "dump", "--out", "x.log"], capture_output=True, text=True)
    check(r.returncode == 2, "missing --bus is a usage error")
    r = subprocess.run([VISFORCE, "can", "play", os.path.join(tmp, "missing.log"), "--bus", "x"], capture_output=True,
                       text=True)
    check(r.returncode == 2 and "cannot read" in r.stderr, r.stderr)
    r = subprocess.run([VISFORCE, "can", "dump", "--bus", "a/b", "--out", "x.log"], capture_output=True, text=True)
    check(r.returncode == 2 and "bad bus name" in r.stderr, r.stderr)
    r = subprocess.run([VISFORCE, "can", "dump", "--bus", "socketcan:visforce-none", "--out",
                        os.path.join(tmp, "k.log"), "--count", "1"], capture_output=True, text=True)
    check(r.returncode == 1 and "cannot open socketcan:visforce-none" in r.stderr, r.stderr)


CASES = {
    "round_trip": case_round_trip,
    "timing": case_timing,
    "malformed": case_malformed,
    "timeout": case_timeout,
    "usage": case_usage,
}

with tempfile.TemporaryDirectory() as d:
    CASES[CASE](d)
print("ok:", CASE)
