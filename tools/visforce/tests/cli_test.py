#!/usr/bin/env python3
"""CLI tests for `visforce fk` and `visforce filter butterworth`.

Usage: cli_test.py CASE VISFORCE_BINARY. Each case runs the binary and checks exit code, stdout
and stderr. The forward kinematics is checked against a numpy product of the (A.16) matrices of
Table A.1, written out here independently of the C++ code.
"""
from __future__ import annotations

import math
import random
import subprocess
import sys

import numpy as np

PI = math.pi
# Table A.1: (theta offset, joint, factor, d, a, alpha); 5a and 5b are both driven by q5.
TABLE_A1 = [
    (0.0, 0, 1, 1020.0, 0.0, -PI / 2),
    (-PI / 2, 1, 1, 0.0, 480.0, 0.0),
    (PI / 2, 2, 1, 0.0, 0.0, PI / 2),
    (PI / 2, 3, 1, 645.0, 0.0, PI / 6),
    (0.0, 4, 1, 0.0, 0.0, -PI / 3),
    (0.0, 4, -1, 0.0, 0.0, PI / 6),
    (-PI / 2, 5, 1, 120.0, 0.0, 0.0),
]

# scipy 1.10.1, scipy.signal.butter(2, fc, fs=100), '%.17g'
SCIPY = {
    2.5: [0.0055427172102806808, 0.011085434420561362, 0.0055427172102806808,
          -1.7786317778245846, 0.80080264666570733],
    5.0: [0.020083365564211236, 0.040166731128422471, 0.020083365564211236,
          -1.5610180758007182, 0.64135153805756306],
    10.0: [0.067455273889071923, 0.13491054777814385, 0.067455273889071923,
           -1.1429805025399011, 0.41280159809618877],
}


def dh(theta, d, a, alpha):  # (A.16)
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct],
                     [st, ct * ca, -ct * sa, a * st],
                     [0.0, sa, ca, d],
                     [0.0, 0.0, 0.0, 1.0]])


def reference_fk(q):  # (A.17)
    T = np.eye(4)
    for off, j, f, d, a, alpha in TABLE_A1:
        T = T @ dh(f * q[j] + off, d, a, alpha)
    return T


def run(binary, *args):
    p = subprocess.run([binary, *args], capture_output=True, text=True, timeout=30)
    return p.returncode, p.stdout, p.stderr


def expect(cond, what):
    if not cond:
        raise AssertionError(what)


def parse_matrix(out):
    rows = [line.split() for line in out.strip().splitlines()]
    expect(len(rows) == 4 and all(len(r) == 4 for r in rows), f"not 4 rows of 4 numbers:\n{out}")
    return np.array([[float(x) for x in r] for r in rows])


def fk_of(binary, q, *flags):
    code, out, err = run(binary, "fk", *flags, *[repr(float(x)) for x in q])
    expect(code == 0, f"fk {q} exited {code}: {err}")
    return parse_matrix(out)


def case_fk_zero(binary):
    T = fk_of(binary, [0] * 6)
    want = np.eye(4)
    want[2, 3] = 2265.0  # the upright arm: 1020 + 480 + 645 + 120 mm
    expect(np.allclose(T, want, atol=1e-9), f"zero pose:\n{T}")


def case_fk_matches_numpy(binary):
    rng = random.Random(7)
    for _ in range(25):
        q = [rng.uniform(-PI, PI) for _ in range(6)]
        T = fk_of(binary, q)
        want = reference_fk(q)
        expect(np.max(np.abs(T - want)) < 2e-9, f"fk {q}:\n{T}\nwant\n{want}")


def case_fk_sign_options(binary):
    q = [0.3, -0.4, 0.9, 0.5, -0.7, 1.1]
    comrade = fk_of(binary, q, "--comrade-signs")
    want = reference_fk([q[0], q[1], q[2], -q[3], -q[4], -q[5]])
    expect(np.max(np.abs(comrade - want)) < 2e-9, "--comrade-signs inverts q4..q6")
    orocos = fk_of(binary, q, "--orocos-signs")
    want = reference_fk([-q[0], q[1], q[2], -q[3], q[4], -q[5]])
    expect(np.max(np.abs(orocos - want)) < 2e-9, "--orocos-signs applies [-1 1 1 -1 1 -1]")
    code, _, err = run(binary, "fk", "--comrade-signs", "--orocos-signs", *["0"] * 6)
    expect(code == 2 and err, f"both sign options: exit {code}")


def case_fk_wrong_count(binary):
    for args in ([], ["0"] * 5, ["0"] * 7):
        code, out, err = run(binary, "fk", *args)
        expect(code == 2, f"fk with {len(args)} values exited {code}")
        expect("6 joint values" in err and not out, f"message for {len(args)} values: {err!r}")


def case_fk_not_a_number(binary):
    for bad in ("abc", "0.5x", "nan", "inf", "1e999", ""):
        code, out, err = run(binary, "fk", "0", "0", bad, "0", "0", "0")
        expect(code == 2, f"fk with {bad!r} exited {code}")
        expect("Q3" in err and not out, f"message for {bad!r}: {err!r}")


def case_filter_book_coefficients(binary):
    for fc, want in SCIPY.items():
        code, out, err = run(binary, "filter", "butterworth", "--fs", "100", "--fc", str(fc))
        expect(code == 0, f"fc {fc}: exit {code} {err}")
        lines = out.strip().splitlines()
        expect(len(lines) == 1, f"one line expected: {out!r}")
        got = [float(x) for x in lines[0].split()]
        expect(len(got) == 5, f"five numbers b0 b1 b2 a1 a2 expected: {out!r}")
        expect(all(abs(g - w) < 1e-12 for g, w in zip(got, want)), f"fc {fc}: {got} vs {want}")


def case_filter_bad_arguments(binary):
    cases = [
        (["--fs", "100", "--fc", "50"], "fs/2"),
        (["--fs", "100", "--fc", "0"], "fc"),
        (["--fs", "-100", "--fc", "5"], "fs"),
        (["--fs", "100", "--fc", "abc"], ""),
        (["--fs", "100"], "fc"),
        ([], ""),
    ]
    for args, word in cases:
        code, out, err = run(binary, "filter", "butterworth", *args)
        expect(code == 2, f"filter butterworth {args} exited {code}")
        expect(err.strip() and word in err and not out, f"message for {args}: {err!r}")
    code, _, err = run(binary, "filter")
    expect(code == 2 and err, "filter without a filter type")


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    case, binary = sys.argv[1], sys.argv[2]
    fn = globals().get("case_" + case)
    if fn is None:
        print(f"unknown case {case}", file=sys.stderr)
        return 2
    fn(binary)
    print(f"{case}: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
