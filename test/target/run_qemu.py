#!/usr/bin/env python3
"""Boots a firmware image under qemu-system-arm with semihosting and checks its console.

Passes `cycles=N` on the semihosting command line, waits for the firmware to exit through
semihosting, and requires every --expect string in the console output and exit status 0.
"""
import argparse
import subprocess
import sys


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--qemu", default="qemu-system-arm")
    ap.add_argument("--machine", default="mps2-an500")
    ap.add_argument("--elf", required=True)
    ap.add_argument("--cycles", type=int, default=50)
    ap.add_argument("--timeout", type=float, default=90.0)
    ap.add_argument("--expect", action="append", default=[])
    args = ap.parse_args()
    cmd = [args.qemu, "-M", args.machine, "-nographic", "-monitor", "none", "-serial", "stdio",
           "-semihosting-config", "enable=on,target=native", "-kernel", args.elf,
           "-append", f"cycles={args.cycles}"]
    print("+", " ".join(cmd), flush=True)
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=args.timeout)
    except subprocess.TimeoutExpired as e:
        print(f"run_qemu: no exit within {args.timeout} s\n{e.stdout or ''}", file=sys.stderr)
        return 1
    out = r.stdout.replace("\r\n", "\n")
    print(out)
    if r.stderr:
        print(r.stderr, file=sys.stderr)
    missing = [e for e in args.expect if e not in out]
    for e in missing:
        print(f"run_qemu: expected console text not seen: {e!r}", file=sys.stderr)
    if r.returncode != 0:
        print(f"run_qemu: qemu exited with status {r.returncode}", file=sys.stderr)
    return 0 if not missing and r.returncode == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
