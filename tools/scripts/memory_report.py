#!/usr/bin/env python3
"""Static memory of a firmware image per module, from the GNU ld map file.

Every input section the linker placed (the "Linker script and memory map" part of a map made
with -Wl,-Map) is attributed to a module by the object file it came from:

    firmware/<module>/...            firmware/<module>
    hal/<part>/..., libvisforce_hal_<part>.a   hal/<part> (hal/board/<board> for board code)
    libc*.a, libm.a, libg*.a          libc/libm
    libstdc++*, libsupc++*, libgcc*, crt*.o   libstdc++/libgcc
    anything else                      its directory (e.g. test/target)

and counted by output section: text (.isr_vector, .text, .init_array, .ARM.*), rodata, data,
bss and extram. Flash holds text + rodata + data (the initial image of .data), RAM holds data +
bss + the stack, EXTRAM the .extram buffers. The table ends with each region against the
board's limit (--region NAME=ORIGIN:LENGTH, as size_report.py takes them).

Exit status 0 when the report was written (budgets are enforced by size_report.py), 1 when the
map cannot be read or the attributed bytes do not add up to the output sections.
"""
from __future__ import annotations

import argparse
import re
import sys
from collections import defaultdict
from pathlib import Path

COLUMNS = ("text", "rodata", "data", "bss", "extram")
OUTPUT_KIND = {
    ".isr_vector": "text", ".text": "text", ".init_array": "text", ".fini_array": "text",
    ".ARM.extab": "text", ".ARM.exidx": "text", ".rodata": "rodata", ".data": "data",
    ".bss": "bss", ".extram": "extram",
}
# Output sections that take space but hold no module's code or data.
RESERVED = {".stack": "bss"}

OUT_SECTION = re.compile(r"^(\.[\w.]+)\s+(0x[0-9a-fA-F]+)\s+(0x[0-9a-fA-F]+)")
OUT_SECTION_NAME_ONLY = re.compile(r"^(\.[\w.]+)\s*$")
ADDR_SIZE = re.compile(r"^\s+(0x[0-9a-fA-F]+)\s+(0x[0-9a-fA-F]+)(?:\s+(\S.*))?$")
INPUT = re.compile(r"^ (\*fill\*|[.\w][^\s]*|COMMON)\s+(0x[0-9a-fA-F]+)\s+(0x[0-9a-fA-F]+)(?:\s+(\S.*))?$")
INPUT_NAME_ONLY = re.compile(r"^ ([.\w][^\s]*|COMMON)\s*$")


def module_of(obj: str) -> str:
    """The module an object file (as the map names it) belongs to."""
    path = obj.replace("\\", "/")
    member = re.match(r"^(.*?)\(([^)]*)\)$", path)
    archive = member.group(1) if member else path
    base = archive.rsplit("/", 1)[-1]
    if re.match(r"^lib(c|c_nano|m|g|g_nano|nosys)\.a$", base):
        return "libc/libm"
    if re.match(r"^lib(stdc\+\+|stdc\+\+_nano|supc\+\+|supc\+\+_nano|gcc)\.a$", base) or \
            re.match(r"^crt\w*\.o$", base):
        return "libstdc++/libgcc"
    m = re.search(r"(?:^|/)firmware/(\w+)/", archive)
    if m:
        return f"firmware/{m.group(1)}"
    m = re.search(r"(?:^|/)hal/board/(\w+)/", archive) or re.search(r"visforce_board_(\w+)\.dir", archive)
    if m:
        return f"hal/board/{m.group(1)}"
    m = re.search(r"libvisforce_hal_(\w+?)(?:_logic)?\.a$", base)
    if m:
        part = m.group(1)
        return "hal/include" if part == "interfaces" else (f"hal/board/{part}" if part.startswith("stm32") else f"hal/{part}")
    m = re.search(r"(?:^|/)hal/(\w+)/", archive)
    if m:
        return f"hal/{m.group(1)}"
    m = re.search(r"libvisforce_(\w+)\.a$", base)
    if m:
        return f"firmware/{m.group(1)}"
    # An object of the image's own target: CMake puts it in <dir>/CMakeFiles/<target>.dir/.
    m = re.match(r"^(.*?)/?CMakeFiles/", archive)
    if m:
        return m.group(1) or "(image)"
    return archive.rsplit("/", 1)[0] if "/" in archive else "(other)"


def parse_map(text: str):
    """Returns (per-module column sums, output section sizes per column, reserved sizes).

    Bytes an output section holds beyond its input sections (padding from `. = ALIGN(n)` in the
    linker script, which the map does not list as *fill*) count as "(alignment fill)"; a gap
    larger than alignment can explain means the map was misread (ValueError)."""
    start = text.find("Linker script and memory map")
    if start < 0:
        raise ValueError("no 'Linker script and memory map' part: not a GNU ld map file")
    lines = text[start:].splitlines()
    per_module: dict[str, dict[str, int]] = defaultdict(lambda: dict.fromkeys(COLUMNS, 0))
    out_sizes: dict[str, int] = defaultdict(int)
    reserved: dict[str, int] = defaultdict(int)
    kind = None
    pending_out = None
    pending_in = None
    sections: list[list] = []  # [name, kind, size, attributed, end address of the last input]

    def set_output(name: str, size: int):
        if name in RESERVED:
            reserved[name] += size
            return None
        k = OUTPUT_KIND.get(name)
        if k is not None:
            out_sizes[k] += size
            sections.append([name, k, size, 0, 0])
        return k

    def add(k: str, addr: int, size: int, obj: str | None) -> None:
        # Merged string sections (SHF_MERGE, "size before relaxing") may be listed with their
        # size before merging at an address the next input section shares: count only the
        # bytes beyond what the previous inputs already cover.
        end = sections[-1][4]
        if addr < end:
            size = max(0, addr + size - end)
        sections[-1][4] = max(end, addr + size)
        if size == 0:
            return
        per_module["(alignment fill)" if obj is None else module_of(obj.strip())][k] += size
        sections[-1][3] += size

    for line in lines:
        if pending_out is not None:
            m = ADDR_SIZE.match(line)
            name, pending_out = pending_out, None
            if m:
                kind = set_output(name, int(m.group(2), 16))
                continue
        m = OUT_SECTION.match(line)
        if m:
            kind = set_output(m.group(1), int(m.group(3), 16))
            continue
        m = OUT_SECTION_NAME_ONLY.match(line)
        if m:
            pending_out = m.group(1)
            kind = None
            continue
        if line and not line.startswith(" "):
            kind = None  # another output section (discarded, debug, ...) or a symbol assignment
            continue
        if kind is None:
            continue
        if pending_in is not None:
            m = ADDR_SIZE.match(line)
            name, pending_in = pending_in, None
            if m and m.group(3):
                add(kind, int(m.group(1), 16), int(m.group(2), 16), m.group(3))
                continue
        m = INPUT.match(line)
        if m:
            if m.group(1) == "*fill*":
                add(kind, int(m.group(2), 16), int(m.group(3), 16), None)
            elif m.group(4):
                add(kind, int(m.group(2), 16), int(m.group(3), 16), m.group(4))
            continue
        m = INPUT_NAME_ONLY.match(line)
        if m:
            pending_in = m.group(1)
    for name, k, size, attributed, _end in sections:
        gap = size - attributed
        if gap < 0 or gap > max(64, size // 100):
            raise ValueError(f"output section {name}: {size} bytes, {attributed} attributed to input "
                             f"sections (the map was misread)")
        if gap:
            per_module["(alignment fill)"][k] += gap
    return per_module, out_sizes, reserved


def parse_region(text: str) -> tuple[str, int, int]:
    name, rest = text.split("=", 1)
    origin, length = rest.split(":", 1)
    return name, int(origin, 0), int(length, 0)


def human(n: int) -> str:
    for unit, scale in (("MiB", 1 << 20), ("KiB", 1 << 10)):
        if n >= scale and n % scale == 0:
            return f"{n // scale} {unit}"
    return f"{n} B"


def report(image: str, per_module, out_sizes, reserved, regions) -> str:
    rows = sorted(per_module.items(), key=lambda kv: (kv[0].startswith("("), kv[0]))
    head = f"{'module':<24}" + "".join(f"{c:>9}" for c in COLUMNS) + f"{'flash':>10}{'RAM':>9}"
    lines = [f"{image}: static memory per module, bytes (from the linker map)", head, "-" * len(head)]
    total = dict.fromkeys(COLUMNS, 0)
    for name, cols in rows:
        for c in COLUMNS:
            total[c] += cols[c]
        flash = cols["text"] + cols["rodata"] + cols["data"]
        ram = cols["data"] + cols["bss"]
        lines.append(f"{name:<24}" + "".join(f"{cols[c]:>9}" for c in COLUMNS) + f"{flash:>10}{ram:>9}")
    stack = sum(reserved.values())
    lines.append(f"{'(stack)':<24}" + "".join(f"{(stack if c == 'bss' else 0):>9}" for c in COLUMNS)
                 + f"{0:>10}{stack:>9}")
    lines.append("-" * len(head))
    flash = total["text"] + total["rodata"] + total["data"]
    ram = total["data"] + total["bss"] + stack
    lines.append(f"{'total':<24}" + "".join(f"{(total[c] + (stack if c == 'bss' else 0)):>9}" for c in COLUMNS)
                 + f"{flash:>10}{ram:>9}")
    used = {"FLASH": flash, "RAM": ram, "EXTRAM": total["extram"]}
    if regions:
        lines.append("")
        lines.append("region     used / limit (the production board's budget)")
        for name, _, length in regions:
            u = used.get(name.upper(), 0)
            pct = 100.0 * u / length if length else 0.0
            lines.append(f"  {name:<7} {u:>10} / {length:>10} bytes ({human(length)})  {pct:6.2f} %")
    return "\n".join(lines)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--map", required=True, type=Path)
    ap.add_argument("--region", action="append", default=[], type=parse_region)
    ap.add_argument("--out", type=Path, help="also write the report to this file")
    ap.add_argument("--image", help="name for the heading (default: the map's stem)")
    args = ap.parse_args()
    try:
        per_module, out_sizes, reserved = parse_map(args.map.read_text(errors="replace"))
    except (OSError, ValueError) as e:
        print(f"memory_report: {args.map}: {e}", file=sys.stderr)
        return 1
    text = report(args.image or args.map.stem, per_module, out_sizes, reserved, args.region)
    print(text)
    if args.out:
        args.out.write_text(text + "\n", encoding="utf-8")
    # The attribution must account for every byte of the output sections it knows.
    for c in COLUMNS:
        attributed = sum(cols[c] for cols in per_module.values())
        if attributed != out_sizes.get(c, 0):
            print(f"memory_report: {c}: {attributed} bytes attributed to modules, but the output "
                  f"sections hold {out_sizes.get(c, 0)}", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
