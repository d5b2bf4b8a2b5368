#!/usr/bin/env python3
"""Processor-in-the-loop tests on QEMU's Cortex-M7 (semihosting-echo.elf), two modes.

--mode echo (default): the PIL transport, the same kernel on the Cortex-M7 and on the host.

1. Writes a recorded-style input file: `--records` control cycles at 100 Hz of a raw F/T wrench
   (approach, contact at about 30 N with a 1.3 Hz ripple, seeded noise) and joint angles moving
   through the workspace, 12 little-endian doubles per record (pil_kernel.hpp).
2. Runs semihosting-echo.elf under qemu-system-arm with -icount, which reads the file through
   semihosting and writes its results; runs pil-reference (host build of the same source) on
   the same file.
3. Compares: outputs 0-5 (plain arithmetic, -ffp-contract=off on both sides) must be identical
   to the bit; outputs 6-11 (library code with fused multiply-adds on the target, sin/cos of
   newlib and glibc) within a relative tolerance of --tolerance of each channel's range.
4. Reports the Thumb-2 instructions per record (SysTick ticks under -icount) and, with
   --valgrind, the host's x86-64 instructions per record for the conversion in docs/timing.md.

--mode steps: the Thumb-2 instruction count of every kernel of test/timing/step_kernels.hpp,
next to its x86-64 count in test/timing/instruction_budgets.json (--budgets), written to
<work>/step_counts.json. Fails when a kernel is missing or counts nothing.
"""
from __future__ import annotations

import argparse
import json
import math
import random
import re
import struct
import subprocess
import sys
from pathlib import Path

N_IN = 12
N_OUT = 12
ICOUNT_SHIFT = 0  # 2^0 ns of virtual time per instruction


def make_input(path: Path, records: int, seed: int = 361) -> None:
    rnd = random.Random(seed)
    q0 = [0.3, 0.4, 1.0, -0.2, 0.6, 0.5]
    amp = [0.4, 0.2, 0.3, 0.5, 0.4, 0.8]
    freq = [0.05, 0.08, 0.06, 0.11, 0.09, 0.13]
    with path.open("wb") as f:
        for k in range(records):
            t = k / 100.0
            contact = 0.0 if t < 0.5 else 30.0 * (1.0 - math.exp(-(t - 0.5) / 0.15))
            ripple = 3.0 * math.sin(2 * math.pi * 1.3 * t) if t >= 0.5 else 0.0
            W = [
                1.0 + 0.4 * math.sin(0.7 * t) + rnd.gauss(0, 0.35),
                -2.0 + contact + ripple + rnd.gauss(0, 0.35),
                11.8 + 0.2 * contact + rnd.gauss(0, 0.35),
                650.0 + 12.0 * contact + rnd.gauss(0, 20),
                -80.0 + 3.0 * ripple + rnd.gauss(0, 20),
                5.0 + rnd.gauss(0, 20),
            ]
            q = [q0[i] + amp[i] * math.sin(2 * math.pi * freq[i] * t) for i in range(6)]
            f.write(struct.pack(f"<{N_IN}d", *W, *q))


def read_records(path: Path, n: int) -> list[tuple[float, ...]]:
    data = path.read_bytes()
    size = 8 * n
    if len(data) % size:
        raise ValueError(f"{path}: {len(data)} bytes is not a whole number of records")
    return [struct.unpack(f"<{n}d", data[i:i + size]) for i in range(0, len(data), size)]


def ulps(a: float, b: float) -> int:
    ia = struct.unpack("<q", struct.pack("<d", a))[0]
    ib = struct.unpack("<q", struct.pack("<d", b))[0]
    if ia < 0:
        ia = -(ia & 0x7FFFFFFFFFFFFFFF)
    if ib < 0:
        ib = -(ib & 0x7FFFFFFFFFFFFFFF)
    return abs(ia - ib)


def callgrind_per_record(valgrind: str, reference: Path, work: Path, full: Path, records: int) -> float:
    one = work / "one_record.bin"
    one.write_bytes(full.read_bytes()[: 8 * N_IN])
    totals = []
    for inp in (full, one):
        out = work / f"callgrind.{inp.stem}.out"
        subprocess.run([valgrind, "--tool=callgrind", f"--callgrind-out-file={out}", str(reference),
                        str(inp), str(work / "ignored.bin")], check=True, capture_output=True)
        line = next(ln for ln in out.read_text().splitlines() if ln.startswith(("summary:", "totals:")))
        totals.append(int(line.split()[1]))
    return (totals[0] - totals[1]) / (records - 1)


def run_qemu(args, append: str) -> str | None:
    cmd = [args.qemu, "-M", args.machine, "-nographic", "-monitor", "none", "-serial", "null",
           "-semihosting-config", "enable=on,target=native", "-icount", f"shift={ICOUNT_SHIFT}",
           "-kernel", str(args.elf.resolve()), "-append", append]
    print("+", " ".join(cmd), flush=True)
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=args.timeout, cwd=args.work)
    except subprocess.TimeoutExpired:
        print(f"run_pil_echo: QEMU did not exit within {args.timeout} s", file=sys.stderr)
        return None
    console = (r.stdout + r.stderr).replace("\r\n", "\n")
    print(console.strip())
    if r.returncode != 0:
        print(f"run_pil_echo: QEMU exited with status {r.returncode}", file=sys.stderr)
        return None
    return console


def run_target(args, append: str, pattern: str, what: str):
    """Runs QEMU and returns the match of `pattern` in its console, or None (reported)."""
    console = run_qemu(args, append)
    if console is None:
        return None
    m = re.search(pattern, console)
    if not m:
        print(f"run_pil_echo: {what}", file=sys.stderr)
        return None
    return console, m


def steps(args) -> int:
    found = run_target(args, "steps", r"steps done, cpu_hz=(\d+)", "the step counts did not finish")
    if found is None:
        return 1
    console, m = found
    per_tick = 1e9 / int(m.group(1)) / (1 << ICOUNT_SHIFT)
    host = json.loads(args.budgets.read_text())["steps"] if args.budgets else {}
    counts = {}
    failures = []
    print(f"{'step':<18}{'Cortex-M7':>12}{'x86-64':>10}{'ratio':>8}")
    for name, n, many, one in re.findall(r"step (\w+) n=(\d+) ticks_n1=(\d+) ticks_1=(\d+)", console):
        thumb = (int(many) - int(one)) * per_tick / int(n)
        x86 = host.get(name, {}).get("measured")
        counts[name] = {"thumb2": round(thumb), "x86_64": x86}
        ratio = f"{thumb / x86:8.2f}" if x86 else f"{'-':>8}"
        print(f"{name:<18}{thumb:>12.0f}{(x86 or 0):>10}{ratio}")
        if thumb <= 0:
            failures.append(f"{name}: no instructions counted")
    if not counts:
        failures.append("no step counts in the console output")
    missing = sorted(set(args.expect_steps or []) - set(counts))
    failures += [f"{name}: not counted on the target" for name in missing]
    (args.work / "step_counts.json").write_text(json.dumps(counts, indent=2) + "\n")
    for f in failures:
        print(f"run_pil_echo: {f}", file=sys.stderr)
    return 1 if failures else 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--qemu", default="qemu-system-arm")
    ap.add_argument("--machine", default="mps2-an500")
    ap.add_argument("--elf", required=True, type=Path)
    ap.add_argument("--reference", type=Path)
    ap.add_argument("--records", type=int, default=1000)
    ap.add_argument("--work", required=True, type=Path)
    ap.add_argument("--tolerance", type=float, default=1e-12,
                    help="relative to each channel's largest magnitude, for outputs 6-11")
    ap.add_argument("--valgrind", default=None)
    ap.add_argument("--timeout", type=float, default=90.0)
    ap.add_argument("--mode", choices=("echo", "steps"), default="echo")
    ap.add_argument("--budgets", type=Path, help="instruction_budgets.json (steps mode)")
    ap.add_argument("--expect-steps", nargs="*", help="steps that must be counted (steps mode)")
    args = ap.parse_args()

    args.work.mkdir(parents=True, exist_ok=True)
    if args.mode == "steps":
        return steps(args)
    if args.reference is None:
        ap.error("--reference is required in echo mode")
    inp = args.work / "input.bin"
    target_out = args.work / "target.bin"
    host_out = args.work / "host.bin"
    for p in (target_out, host_out):
        p.unlink(missing_ok=True)
    make_input(inp, args.records)

    subprocess.run([str(args.reference), str(inp), str(host_out)], check=True)
    found = run_target(args, f"in={inp.name} out={target_out.name}",
                       r"records=(\d+) refused=(\d+) kernel_ticks=(\d+) cpu_hz=(\d+)",
                       "no result line from the target")
    if found is None:
        return 1
    records, refused, ticks, cpu_hz = map(int, found[1].groups())

    target = read_records(target_out, N_OUT)
    host = read_records(host_out, N_OUT)
    failures = []
    if records != args.records or len(target) != args.records or len(host) != args.records:
        failures.append(f"record counts: target reported {records}, wrote {len(target)}, host {len(host)}, "
                        f"expected {args.records}")
    if refused:
        failures.append(f"the target's force pipeline refused {refused} records")
    n = min(len(target), len(host))
    identical = sum(1 for k in range(n) for i in range(6)
                    if struct.pack("<d", target[k][i]) == struct.pack("<d", host[k][i]))
    if identical != 6 * n:
        first = next((k, i) for k in range(n) for i in range(6)
                     if struct.pack("<d", target[k][i]) != struct.pack("<d", host[k][i]))
        k, i = first
        failures.append(f"filter outputs not bit-identical: {identical} of {6 * n}; first at record {k} "
                        f"channel {i}: target {target[k][i]!r} host {host[k][i]!r}")
    worst_rel = 0.0
    worst_ulps = 0
    same_pipeline = 0
    for i in range(6, 12):
        scale = max(max(abs(host[k][i]) for k in range(n)), 1e-300)
        for k in range(n):
            d = abs(target[k][i] - host[k][i])
            worst_rel = max(worst_rel, d / scale)
            worst_ulps = max(worst_ulps, ulps(target[k][i], host[k][i]))
            same_pipeline += target[k][i] == host[k][i]
    if worst_rel > args.tolerance:
        failures.append(f"force pipeline outputs differ by {worst_rel:.3g} of their range "
                        f"(tolerance {args.tolerance:g})")

    instructions = ticks * (1e9 / cpu_hz) / (1 << ICOUNT_SHIFT)
    print(f"filter (outputs 0-5): {identical} of {6 * n} values bit-identical")
    print(f"force pipeline (outputs 6-11): {same_pipeline} of {6 * n} values bit-identical; largest "
          f"difference {worst_rel:.3g} of the channel's range ({worst_ulps} ulp)")
    print(f"Cortex-M7: {instructions / max(records, 1):.0f} Thumb-2 instructions per record "
          f"(SysTick under -icount shift={ICOUNT_SHIFT}, {1e9 / cpu_hz:.0f} instructions per tick)")
    if args.valgrind:
        x86 = callgrind_per_record(args.valgrind, args.reference, args.work, inp, args.records)
        print(f"host x86-64: {x86:.0f} instructions per record (callgrind); "
              f"Thumb-2 / x86-64 = {instructions / max(records, 1) / x86:.2f}")
    for f in failures:
        print(f"run_pil_echo: {f}", file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
