#!/usr/bin/env python3
"""Instruction-count budget of one step, measured with valgrind's callgrind.

Runs a fixed-count driver twice under `valgrind --tool=callgrind`, with N+1 and with 1
iterations, and takes the difference of the two instruction totals divided by N: the cost of
one step, free of start-up, static initialisation and exit (which both runs share). Callgrind
counts instructions (Ir), not time, so the figure is the same on every run of the same binary:
a budget can be enforced exactly, on any machine load.

    callgrind_budget.py --budgets test/timing/instruction_budgets.json --step fk \
        [--iterations 200] [--valgrind valgrind] [--update] -- build/host/bin/callgrind_core fk {n}

`{n}` in the command is replaced by the iteration count. The step must exist in the budget file
(step name -> {"budget": Ir, "measured": Ir, "date": ..., "what": ...}). Prints

    fk: 1 734 / 2 170 instructions per step (80 % of budget)

and exits 1 when the measurement is over budget, 77 (ctest's SKIP_RETURN_CODE) when valgrind
is missing. --update writes the measurement, today's date and a new budget of measured x 1.25
(rounded up to three significant digits) into the file, for a deliberate change of cost.
"""
from __future__ import annotations

import argparse
import datetime
import json
import math
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

SKIP = 77
BUDGET_FACTOR = 1.25
# A measurement this far under its budget is reported: the budget no longer protects the step.
SLACK_NOTE = 1.6


def budget_for(measured: float) -> int:
    """measured x 1.25, rounded up to three significant digits."""
    raw = measured * BUDGET_FACTOR
    if raw <= 0:
        return 0
    step = 10 ** max(0, int(math.floor(math.log10(raw))) - 2)
    return int(math.ceil(raw / step) * step)


def read_total(out_file: Path) -> int:
    """The Ir total of a callgrind output file ("summary:" or "totals:" line)."""
    totals = None
    for line in out_file.read_text().splitlines():
        if line.startswith("summary:") or line.startswith("totals:"):
            totals = int(line.split()[1])
    if totals is None:
        raise RuntimeError(f"{out_file}: no summary/totals line")
    return totals


def run_once(valgrind: str, command: list[str], n: int, workdir: Path) -> int:
    out = workdir / f"callgrind.{n}.out"
    cmd = [valgrind, "--tool=callgrind", f"--callgrind-out-file={out}"]
    cmd += [a.replace("{n}", str(n)) for a in command]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.stderr.write(r.stdout + r.stderr)
        raise RuntimeError(f"command failed with status {r.returncode}: {' '.join(cmd)}")
    return read_total(out)


def group(n: float) -> str:
    return f"{n:,.0f}".replace(",", " ")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--budgets", required=True, type=Path)
    ap.add_argument("--step", required=True)
    ap.add_argument("--iterations", type=int, default=200, help="N (the runs use N+1 and 1)")
    ap.add_argument("--valgrind", default="valgrind")
    ap.add_argument("--update", action="store_true", help="record the measurement as the new budget basis")
    ap.add_argument("command", nargs=argparse.REMAINDER, help="-- driver and arguments, with {n}")
    args = ap.parse_args()

    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if not command or not any("{n}" in a for a in command):
        ap.error("give the driver command after --, with {n} where the iteration count goes")
    if args.iterations < 1:
        ap.error("--iterations must be at least 1")
    if shutil.which(args.valgrind) is None:
        print(f"SKIPPED: {args.valgrind} not found; install valgrind to measure instruction counts")
        return SKIP

    data = json.loads(args.budgets.read_text())
    steps = data.get("steps", {})
    if args.step not in steps and not args.update:
        print(f"callgrind_budget: step '{args.step}' has no budget in {args.budgets}", file=sys.stderr)
        return 2

    with tempfile.TemporaryDirectory(prefix="callgrind_budget.") as tmp:
        work = Path(tmp)
        many = run_once(args.valgrind, command, args.iterations + 1, work)
        one = run_once(args.valgrind, command, 1, work)
    per_step = (many - one) / args.iterations
    if per_step <= 0:
        print(f"callgrind_budget: {args.step}: no instructions per step measured "
              f"({many} at N+1, {one} at 1): does the driver honour {{n}}?", file=sys.stderr)
        return 1

    if args.update:
        entry = steps.setdefault(args.step, {})
        entry["measured"] = round(per_step)
        entry["budget"] = budget_for(entry["measured"])
        entry["date"] = datetime.date.today().isoformat()
        data["steps"] = dict(sorted(steps.items()))
        args.budgets.write_text(json.dumps(data, indent=2, ensure_ascii=False) + "\n")
        print(f"{args.step}: measured {group(per_step)}, budget set to {group(entry['budget'])}")
        return 0

    entry = steps[args.step]
    budget = entry["budget"]
    share = 100.0 * per_step / budget
    print(f"{args.step}: {group(per_step)} / {group(budget)} instructions per step ({share:.0f} % of budget)"
          f"; recorded {group(entry.get('measured', 0))} on {entry.get('date', '?')}")
    if per_step > budget:
        print(f"callgrind_budget: {args.step} is OVER its instruction budget by "
              f"{group(per_step - budget)} ({share - 100:.0f} %)", file=sys.stderr)
        return 1
    if per_step * SLACK_NOTE < budget:
        print(f"note: {args.step} uses less than {100 / SLACK_NOTE:.0f} % of its budget; "
              f"consider --update to tighten it")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except RuntimeError as e:
        print(f"callgrind_budget: {e}", file=sys.stderr)
        sys.exit(1)
