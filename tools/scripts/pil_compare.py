#!/usr/bin/env python3
"""Compares the outputs of two replays (or a replay and the recording) of the same recorded I/O.

Each folder holds control_out.bin and vision_out.bin (hal/replay/out_fields.hpp): a header with
the field names, then one record per step: group index, time, and the values in the order the
step produced them (the HAL outputs as called, then the partition's published state, then the
replay's checks replay_mismatches and pil_late).

  pil_compare.py --reference HOST_DIR --candidate BOARD_DIR [--tolerance 1e-9]
                 [--min-control 1000] [--min-vision 250] [--json result.json]

Rules: both files must have the same records with the same fields in the same order; integer
values (phases, CAN frames, counters, time stamps) must be equal; doubles must be equal to the
bit, or within |a - b| <= tolerance * range, where range is the largest |value| the field takes
in the reference over the whole run (the channel's range, so that a value that is a small
difference of large terms, like a moment, is judged on the scale of its channel; a field that
is always 0 in the reference must stay 0). docs/timing.md gives the reason for a tolerance
across compilers and C libraries. replay_mismatches and pil_late must be 0 in every
record of both. Prints how many doubles were bit-identical and the largest deviations; exit 0
when everything holds, 1 otherwise, 2 for unreadable input.
"""
from __future__ import annotations

import argparse
import json
import math
import struct
import sys
from pathlib import Path

OUTPUT_MAGIC = b"VFPILOU1"
RECORD_MAGIC = 0x43455256


class Outputs:
    def __init__(self, path: Path):
        data = path.read_bytes()
        if data[:8] != OUTPUT_MAGIC:
            raise ValueError(f"{path}: not a replay output file")
        version, nfields = struct.unpack_from("<II", data, 8)
        pos = 16
        self.names: list[str] = []
        for _ in range(nfields):
            end = data.index(b"\0", pos)
            self.names.append(data[pos:end].decode())
            pos = end + 1
        self.records: list[tuple[int, int, list[tuple[int, int, bytes]]]] = []
        while pos < len(data):
            if len(data) - pos < 20:
                raise ValueError(f"{path}: truncated record at byte {pos}")
            magic, index, t, count = struct.unpack_from("<IIqI", data, pos)
            if magic != RECORD_MAGIC:
                raise ValueError(f"{path}: bad record magic at byte {pos}")
            pos += 20
            values = []
            for _ in range(count):
                field, kind = struct.unpack_from("<HB", data, pos)
                values.append((field, kind, data[pos + 4:pos + 12]))
                pos += 12
            self.records.append((index, t, values))
        self.version = version

    def name(self, field: int) -> str:
        return self.names[field] if field < len(self.names) else f"field{field}"


def as_float(raw: bytes) -> float:
    return struct.unpack("<d", raw)[0]


def as_int(raw: bytes) -> int:
    return struct.unpack("<q", raw)[0]


def compare(side: str, ref: Outputs, cand: Outputs, tol: float) -> dict:
    res = {"side": side, "records_reference": len(ref.records), "records_candidate": len(cand.records),
           "records_compared": 0, "ints": 0, "doubles": 0, "doubles_bit_identical": 0,
           "max_abs_deviation": 0.0, "max_rel_deviation": 0.0, "worst": None, "errors": [],
           "deviating_fields": {}}
    errors = res["errors"]

    def err(msg: str) -> None:
        if len(errors) < 20:
            errors.append(msg)

    if ref.names != cand.names:
        err("the field tables differ (different builds of out_fields.hpp)")
        return res
    checks = {ref.names.index("replay_mismatches"), ref.names.index("pil_late")}
    for which, outs in (("reference", ref), ("candidate", cand)):
        for index, t, values in outs.records:
            for field, kind, raw in values:
                if field in checks and as_int(raw) != 0:
                    err(f"{which} step {index} (t = {t} us): {outs.name(field)} = {as_int(raw)}")
    ranges: dict[int, float] = {}
    for _, _, values in ref.records:
        for field, kind, raw in values:
            if kind == 1:
                v = abs(as_float(raw))
                if math.isfinite(v) and v > ranges.get(field, 0.0):
                    ranges[field] = v
    n = min(len(ref.records), len(cand.records))
    if len(ref.records) != len(cand.records):
        err(f"{len(ref.records)} reference records but {len(cand.records)} candidate records; comparing the first {n}")
    for i in range(n):
        ri, rt, rv = ref.records[i]
        ci, ct, cv = cand.records[i]
        where = f"step {ri} (t = {rt} us)"
        if (ri, rt) != (ci, ct):
            err(f"record {i}: reference step {ri} at {rt} us, candidate step {ci} at {ct} us")
            continue
        if [(f, k) for f, k, _ in rv] != [(f, k) for f, k, _ in cv]:
            err(f"{where}: different outputs (reference {len(rv)} values, candidate {len(cv)})")
            continue
        res["records_compared"] += 1
        occurrence: dict[int, int] = {}
        for (field, kind, a_raw), (_, _, b_raw) in zip(rv, cv):
            k = occurrence.get(field, 0)
            occurrence[field] = k + 1
            label = f"{ref.name(field)}[{k}]"
            if kind == 0:
                res["ints"] += 1
                if a_raw != b_raw:
                    err(f"{where}: {label}: {as_int(a_raw)} != {as_int(b_raw)}")
                continue
            res["doubles"] += 1
            if a_raw == b_raw:
                res["doubles_bit_identical"] += 1
                continue
            a, b = as_float(a_raw), as_float(b_raw)
            if math.isnan(a) and math.isnan(b):
                res["doubles_bit_identical"] += 1
                continue
            d = abs(a - b)
            scale = ranges.get(field, 0.0)
            rel = d / scale if scale > 0.0 else math.inf
            name = ref.name(field)
            res["deviating_fields"][name] = res["deviating_fields"].get(name, 0) + 1
            if d > res["max_abs_deviation"]:
                res["max_abs_deviation"] = d
            if rel > res["max_rel_deviation"]:
                res["max_rel_deviation"] = rel
                res["worst"] = {"step": ri, "t_us": rt, "field": label, "reference": a, "candidate": b}
            if not (rel <= tol):
                err(f"{where}: {label}: {a!r} vs {b!r} (deviation {rel:.3g} of the field's range {scale:.6g} > {tol:g})")
    return res


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--reference", required=True, type=Path)
    ap.add_argument("--candidate", required=True, type=Path)
    ap.add_argument("--tolerance", type=float, default=1e-9)
    ap.add_argument("--min-control", type=int, default=0, help="control steps that must have been compared")
    ap.add_argument("--min-vision", type=int, default=0, help="vision steps that must have been compared")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    results = []
    try:
        for side in ("control", "vision"):
            ref = Outputs(args.reference / f"{side}_out.bin")
            cand = Outputs(args.candidate / f"{side}_out.bin")
            results.append(compare(side, ref, cand, args.tolerance))
    except (OSError, ValueError) as e:
        print(f"pil_compare: {e}", file=sys.stderr)
        return 2
    ok = True
    for r, need in zip(results, (args.min_control, args.min_vision)):
        steps = max(r["records_compared"] - 1, 0)  # record 0: the construction
        identical = r["doubles_bit_identical"]
        line = (f"{r['side']}: {steps} steps compared, {r['ints']} integers equal, {identical} of {r['doubles']} doubles "
                f"bit-identical")
        if r["doubles"] != identical:
            w = r["worst"]
            line += (f"; max deviation {r['max_abs_deviation']:.3g}, largest relative to its field's range "
                     f"{r['max_rel_deviation']:.3g} ({w['field']} at step {w['step']})")
            fields = ", ".join(f"{k} {v}" for k, v in sorted(r["deviating_fields"].items(), key=lambda kv: -kv[1])[:8])
            line += f"; deviating values by field: {fields}"
        print(line)
        if steps < need:
            r["errors"].append(f"only {steps} {r['side']} steps compared, {need} required")
        for e in r["errors"]:
            print(f"  {r['side']}: {e}")
        ok = ok and not r["errors"]
    if args.json:
        args.json.write_text(json.dumps({"tolerance": args.tolerance, "ok": ok, "sides": results}, indent=2) + "\n")
    print("pil_compare: " + ("PASS" if ok else "FAIL"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
