#!/usr/bin/python3
"""Scenario acceptance checks of the skills (issue 8): runs `visforce-emu run` in lockstep on a
scenario and checks numbers of its summary.json (and, for some checks, its CSV logs).

  skill_check.py --emu BIN --scenario FILE --out DIR [--set k=v ...]
                 [--expect 'force.max_abs_error_N <= 10' ...] [--special NAME ...]

An --expect is `dotted.key OP number` with OP one of <= < >= > ==, or `dotted.key == "text"`.
A --special is a named check of the logs (see SPECIALS). Prints every number it checks; exits
1 on the first failed check set (after printing all of them), 2 on a usage or run error.
"""
import argparse
import csv
import json
import math
import os
import re
import subprocess
import sys


def lookup(d, key):
    for part in key.split('.'):
        if not isinstance(d, dict) or part not in d:
            raise KeyError(key)
        d = d[part]
    return d


def check_expect(summary, expr):
    m = re.fullmatch(r'\s*([\w.]+)\s*(<=|>=|==|<|>)\s*(.+?)\s*', expr)
    if not m:
        raise ValueError('bad --expect: ' + expr)
    key, op, rhs = m.groups()
    value = lookup(summary, key)
    if rhs.startswith('"'):
        want = rhs.strip('"')
        ok = op == '==' and value == want
    else:
        want = float(rhs)
        if value is None:
            ok = False
        else:
            ok = {'<=': value <= want, '<': value < want, '>=': value >= want, '>': value > want,
                  '==': value == want}[op]
    return ok, f'{key} = {value} (want {op} {rhs})'


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def subtasks_in_order(out, summary):
    """traded_eol: every subtask ran, in program order, and ended by its own until-condition."""
    c = rows(os.path.join(out, 'control.csv'))
    seq = []
    for r in c:
        if r['phase'] != 'running':
            continue
        s = int(r['subtask'])
        if not seq or seq[-1] != s:
            seq.append(s)
    n = summary.get('subtasks', {}).get('count')
    ok = seq == list(range(len(seq))) and (n is None or len(seq) == n)
    fired = summary.get('subtasks', {}).get('ended_by')
    if fired is not None:
        ok = ok and all(f == 'until' for f in fired)
    ok = ok and summary.get('reason') == 'program finished'
    return ok, f'subtask order {seq}, ended by {fired}, reason {summary.get("reason")}'


def corner_taken(out, summary):
    """corner_vision: in the main subtask the corner is detected (event 1) and the planner goes
    slow_down (2) → corner (3) → speed_up (4) → normal (0), in that order."""
    c = rows(os.path.join(out, 'control.csv'))
    main = max(int(r['subtask']) for r in c if r['phase'] == 'running')
    seen = []
    for r in c:
        if int(r['subtask']) != main or not r['events']:
            continue
        for ev in r['events'].split(';'):
            code, value = ev.split(':')
            if code == '1':
                seen.append('detected')
            elif code == '3':
                seen.append({0: 'normal', 1: 'look_ahead', 2: 'slow_down', 3: 'corner', 4: 'speed_up'}[int(float(value))])
    want = ['detected', 'slow_down', 'corner', 'speed_up', 'normal']
    it = iter(seen)
    ok = all(w in it for w in want)
    return ok, 'events ' + ' '.join(seen)


SPECIALS = {'subtasks_in_order': subtasks_in_order, 'corner_taken': corner_taken}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--emu', required=True)
    ap.add_argument('--scenario', required=True)
    ap.add_argument('--out', required=True)
    ap.add_argument('--set', action='append', default=[])
    ap.add_argument('--expect', action='append', default=[])
    ap.add_argument('--special', action='append', default=[])
    a = ap.parse_args()
    cmd = [a.emu, 'run', a.scenario, '--out', a.out]
    for s in a.set:
        cmd += ['--set', s]
    p = subprocess.run(cmd, capture_output=True, text=True)
    print(' '.join(cmd))
    print(p.stdout.strip())
    if p.returncode != 0:
        print(p.stderr, file=sys.stderr)
        return 2
    with open(os.path.join(a.out, 'summary.json')) as f:
        summary = json.load(f)
    failed = 0
    for e in a.expect:
        ok, msg = check_expect(summary, e)
        print(('ok    ' if ok else 'FAIL  ') + msg)
        failed += not ok
    for name in a.special:
        ok, msg = SPECIALS[name](a.out, summary)
        print(('ok    ' if ok else 'FAIL  ') + name + ': ' + msg)
        failed += not ok
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
