#!/usr/bin/env python3
"""Source-level rules of the visforce core (firmware/).

The core is static, exception-free and OS-free. This check reads every C/C++ file under the
given folder, strips comments, string and character literals, and reports each forbidden
construct as `file:line:col: error: ...`. Exit status 1 when anything is found.

It is one of two guards: the other inspects the cross-built ELF for allocator and exception
symbols (tools/scripts/check_elf_symbols.py), which a clever macro cannot fool.
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

SUFFIXES = {".hpp", ".cpp", ".h", ".c", ".hh", ".cc", ".ipp", ".inl"}

# (regex on comment/literal-stripped code, message)
RULES: list[tuple[re.Pattern[str], str]] = [
    (re.compile(r"\bEigen\s*::\s*Dynamic\b"), "Eigen::Dynamic: only fixed-size Eigen types in firmware/"),
    (re.compile(r"\b(Matrix|Vector|RowVector|Array)X[ifdc]?\b"), "dynamic-size Eigen type: only fixed-size types in firmware/"),
    (re.compile(r"\b(Matrix|Vector|Array)X[ifdc]\b"), "dynamic-size Eigen type"),
    (re.compile(r"\bnew\b"), "'new': no heap and no placement tricks in firmware/; use static storage"),
    (re.compile(r"\bdelete\b(?!\s*;)"), "'delete' expression: no heap in firmware/"),
    (re.compile(r"\b(malloc|calloc|realloc|free|aligned_alloc|posix_memalign|memalign|alloca)\s*\("),
     "heap allocation call: no heap in firmware/"),
    (re.compile(r"\bstd\s*::\s*(vector|string|wstring|function|map|multimap|unordered_map|set|"
                r"unordered_set|list|forward_list|deque|queue|stack|priority_queue|"
                r"unique_ptr|shared_ptr|weak_ptr|make_unique|make_shared|any|regex|"
                r"thread|jthread|mutex|recursive_mutex|condition_variable|future|promise|"
                r"async|stringstream|ostringstream|istringstream|cout|cerr|printf)\b"),
     "allocating or OS-bound standard library facility in firmware/"),
    (re.compile(r"\bthrow\b"), "'throw': firmware/ is exception-free; return a status"),
    (re.compile(r"\btry\s*\{"), "'try': firmware/ is exception-free"),
    (re.compile(r"\bcatch\s*\("), "'catch': firmware/ is exception-free"),
    (re.compile(r"\btypeid\s*\("), "'typeid': firmware/ is built without RTTI"),
    (re.compile(r"\bdynamic_cast\s*<"), "'dynamic_cast': firmware/ is built without RTTI"),
    (re.compile(r"\b(system_clock|steady_clock|high_resolution_clock)\b"),
     "wall clock inside firmware/: time comes in as an argument"),
    (re.compile(r"\b(printf|sprintf|fprintf|puts|fopen|getenv|exit|abort)\s*\("),
     "C library I/O or process call: go through hal/"),
]

FORBIDDEN_HEADERS = re.compile(
    r"^(pthread\.h|unistd\.h|fcntl\.h|signal\.h|dlfcn\.h|poll\.h|semaphore\.h|termios\.h|"
    r"sys/.*|linux/.*|net/.*|netinet/.*|arpa/.*|windows\.h|"
    r"stdio\.h|cstdio|time\.h|ctime|"
    r"iostream|ostream|istream|fstream|sstream|iomanip|"
    r"thread|mutex|shared_mutex|condition_variable|future|semaphore|stop_token|"
    r"string|vector|map|unordered_map|set|unordered_set|list|forward_list|deque|queue|stack|"
    r"functional|memory|memory_resource|regex|filesystem|any|locale|codecvt|"
    r"exception|stdexcept|typeinfo|chrono)$")

INCLUDE = re.compile(r"^\s*#\s*include\s*[<\"]([^>\"]+)[>\"]")


def strip_comments_and_literals(text: str) -> str:
    """Blank out comments and string/char literals, keeping line and column positions."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        nxt = text[i + 1] if i + 1 < n else ""
        if c == "/" and nxt == "/":
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif c == "/" and nxt == "*":
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("".join("\n" if ch == "\n" else " " for ch in text[i:j]))
            i = j
        elif c == "R" and nxt == '"':
            # raw string literal R"delim( ... )delim"
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            if m:
                end = text.find(")" + m.group(1) + '"', i + m.end())
                end = n if end < 0 else end + len(m.group(1)) + 2
                out.append("".join("\n" if ch == "\n" else " " for ch in text[i:end]))
                i = end
            else:
                out.append(c)
                i += 1
        elif c in "\"'":
            # a digit separator (1'000) is not a character literal
            if c == "'" and i > 0 and text[i - 1].isalnum():
                out.append(c)
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append(c + " " * (j - i - 2) + (c if j - i >= 2 else ""))
            i = j
        else:
            out.append(c)
            i += 1
    return "".join(out)


def check_file(path: Path) -> list[str]:
    raw = path.read_text(encoding="utf-8", errors="replace")
    errors = []
    for lineno, line in enumerate(raw.splitlines(), 1):
        m = INCLUDE.match(line)
        if m and FORBIDDEN_HEADERS.match(m.group(1)):
            col = line.find(m.group(1)) + 1
            errors.append(f"{path}:{lineno}:{col}: error: header <{m.group(1)}> is not allowed in "
                          f"firmware/ (OS, heap or exception facility)")
    code = strip_comments_and_literals(raw)
    for lineno, line in enumerate(code.splitlines(), 1):
        if INCLUDE.match(line) or re.match(r"^\s*#", line):
            continue
        seen = set()
        for rx, msg in RULES:
            for m in rx.finditer(line):
                key = (m.start(), msg)
                if key in seen:
                    continue
                seen.add(key)
                # `= delete;` on special members is fine; '\bdelete\b(?!;)' keeps those out,
                # but `= delete` followed by other tokens (e.g. "= delete  ;") is handled here.
                if m.group(0).startswith("delete") and re.search(r"=\s*delete\b", line):
                    continue
                errors.append(f"{path}:{lineno}:{m.start() + 1}: error: {msg}")
                break
    return errors


def main(argv: list[str]) -> int:
    if len(argv) < 2:
        print("usage: check_firmware_rules.py DIR_OR_FILE...", file=sys.stderr)
        return 2
    files: list[Path] = []
    for arg in argv[1:]:
        p = Path(arg)
        if p.is_dir():
            files.extend(sorted(f for f in p.rglob("*") if f.suffix in SUFFIXES))
        elif p.is_file():
            files.append(p)
        else:
            print(f"check_firmware_rules: no such file or folder: {arg}", file=sys.stderr)
            return 2
    errors = [e for f in files for e in check_file(f)]
    for e in errors:
        print(e)
    if errors:
        print(f"check_firmware_rules: {len(errors)} violation(s) in {len(files)} file(s)")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
