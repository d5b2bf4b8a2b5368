#!/usr/bin/env python3
"""Fails when a firmware image contains heap or exception machinery.

Reads the symbol table with nm (demangled) and reports any allocator or exception-runtime
symbol, defined or undefined. A grep of the sources can be fooled by a macro or a library
call; the linked image cannot.
"""
from __future__ import annotations

import argparse
import re
import subprocess
import sys

FORBIDDEN = [
    r"malloc", r"free", r"calloc", r"realloc", r"_malloc_r", r"_free_r", r"_calloc_r",
    r"_realloc_r", r"memalign", r"aligned_alloc", r"posix_memalign", r"_sbrk", r"_sbrk_r",
    r"operator new(\[\])?\(.*\)", r"operator delete(\[\])?\(.*\)",
    r"__cxa_throw", r"__cxa_allocate_exception", r"__cxa_begin_catch", r"__cxa_rethrow",
    r"__gxx_personality_v0", r"_Unwind_Resume", r"__cxa_get_exception_ptr",
    r"typeinfo for .*", r"__dynamic_cast",
]
PATTERN = re.compile(r"^(?:" + "|".join(FORBIDDEN) + r")$")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("elf")
    ap.add_argument("--nm", default="arm-none-eabi-nm")
    args = ap.parse_args()
    out = subprocess.run([args.nm, "-C", args.elf], check=True, capture_output=True,
                         text=True).stdout
    hits = []
    for line in out.splitlines():
        parts = line.split(maxsplit=2)
        if len(parts) == 3:
            _, kind, name = parts
        elif len(parts) == 2:
            kind, name = parts
        else:
            continue
        if PATTERN.match(name):
            hits.append(f"{kind} {name}")
    if hits:
        print(f"check_elf_symbols: {args.elf} must not contain heap or exception symbols:")
        for h in hits:
            print(f"  {h}")
        return 1
    print(f"check_elf_symbols: {args.elf}: no heap or exception symbols")
    return 0


if __name__ == "__main__":
    sys.exit(main())
