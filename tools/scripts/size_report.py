#!/usr/bin/env python3
"""Size report of a firmware ELF against the board's memory budget.

Prints text/data/bss (as `size` does) and, for each memory region given with
--region NAME=ORIGIN:LENGTH, the bytes used and the percentage of the budget. Initialised data
(.data) counts twice: in RAM where it lives and in FLASH where its initial image is stored.
Exit status 1 when a region is over its budget.
"""
from __future__ import annotations

import argparse
import re
import subprocess
import sys

SECTION = re.compile(
    r"^\s*\[\s*\d+\]\s+(?P<name>\S+)\s+(?P<type>\S+)\s+(?P<addr>[0-9a-f]+)\s+(?P<off>[0-9a-f]+)\s+"
    r"(?P<size>[0-9a-f]+)\s+\S+\s+(?P<flags>[A-Z]*)")


def parse_region(text: str) -> tuple[str, int, int]:
    name, rest = text.split("=", 1)
    origin, length = rest.split(":", 1)
    return name, int(origin, 0), int(length, 0)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--elf", required=True)
    ap.add_argument("--readelf", default="arm-none-eabi-readelf")
    ap.add_argument("--region", action="append", default=[], type=parse_region)
    ap.add_argument("--out", help="also write the report to this file")
    args = ap.parse_args()

    out = subprocess.run([args.readelf, "-S", "-W", args.elf], check=True, capture_output=True,
                         text=True).stdout
    text = data = bss = 0
    used = {name: 0 for name, _, _ in args.region}
    flash_name = next((n for n, _, _ in args.region if n.upper().startswith("FLASH")), None)

    def region_of(addr: int):
        for name, origin, length in args.region:
            if origin <= addr < origin + length:
                return name
        return None

    for line in out.splitlines():
        m = SECTION.match(line)
        if not m or "A" not in m.group("flags"):
            continue
        size = int(m.group("size"), 16)
        addr = int(m.group("addr"), 16)
        if size == 0:
            continue
        nobits = m.group("type") == "NOBITS"
        writable = "W" in m.group("flags")
        if nobits:
            bss += size
        elif writable:
            data += size
            if flash_name:
                used[flash_name] += size  # load image of initialised data
        else:
            text += size
        region = region_of(addr)
        if region is None:
            print(f"size_report: section {m.group('name')} at 0x{addr:08x} lies in no region",
                  file=sys.stderr)
            return 1
        used[region] += size

    lines = [f"{args.elf}", f"  text {text:>10}  data {data:>8}  bss {bss:>10}  (bytes)"]
    over = False
    for name, origin, length in args.region:
        pct = 100.0 * used[name] / length if length else 0.0
        flag = "  OVER BUDGET" if used[name] > length else ""
        over |= used[name] > length
        lines.append(f"  {name:<7} {used[name]:>10} / {length:>10} bytes  {pct:6.2f} %{flag}")
    report = "\n".join(lines)
    print(report)
    if args.out:
        with open(args.out, "w", encoding="utf-8") as f:
            f.write(report + "\n")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
